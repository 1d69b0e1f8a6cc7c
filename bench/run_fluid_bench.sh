#!/usr/bin/env bash
# Fluid benchmark: cell-steps per second of the fluid solver on the grids of the paper's a = 1
# and a = 8 cases (cells of 2 mm, W = 10 d: 60 x 20 x 5 and 200 x 100 x 5 cells), with 1 and 2
# threads, in the same run. Water enters at x = 0 at 5 cm/s, leaves at the far end, and flows
# round a frozen heap of grains on the floor, so that every fluid step solves a real pressure
# field. The time counted is the coupling time fix fluid/couple reports (fluid steps and the
# exchange with the grains).
#   bench/run_fluid_bench.sh [STEPS]      (default 500 fluid steps)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
talus=${TALUS:-$root/build/talus}
steps=${1:-500}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
case_input() {  # length height
  cat <<INPUT
atom_style sphere
boundary f f p
region box block 0 $1 0 $2 0 0.01
create_box 1 box
region heap block 0.01 0.03 0 0.01 0 0.01
create_particles 1 lattice heap diameter constant 0.001 density 2650
fix glue all freeze
timestep 1e-5
thermo 0
fluid_grid uniform cell 0.002
fluid_boundary xlo inflow 0.05 0 0 xhi outflow 0 yhi slip
fix cfd all fluid/couple every 1
run $steps
INPUT
}
case_input 0.12 0.04 > in.a1
case_input 0.4 0.2 > in.a8
coupling() { grep -o "coupling time [0-9.e+-]*" "$1" | awk '{print $3}'; }
rate() { awk -v c="$1" -v s="$steps" -v t="$2" 'BEGIN { printf "%.4g", c * s / t }'; }
echo "fluid steps: $steps"
for grid in a1 a8; do
  cells=$([ $grid = a1 ] && echo 6000 || echo 100000)
  declare -A best=()
  for rep in 1 2; do
    for threads in 1 2; do
      OMP_NUM_THREADS=$threads "$talus" -in in.$grid -log none > $grid.$threads.out
      t=$(coupling $grid.$threads.out)
      if [ -z "${best[$threads]:-}" ] || awk -v a="$t" -v b="${best[$threads]}" 'BEGIN { exit !(a < b) }'; then
        best[$threads]=$t
      fi
    done
  done
  echo "$grid grid ($cells cells): 1 thread ${best[1]} s ($(rate $cells "${best[1]}") cell-steps/s), 2 threads ${best[2]} s ($(rate $cells "${best[2]}") cell-steps/s), 2/1 $(awk -v a="${best[1]}" -v b="${best[2]}" 'BEGIN { printf "%.2f", a / b }')"
  unset best
done
