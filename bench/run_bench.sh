#!/usr/bin/env bash
# Collapse benchmark: Talus against LIGGGHTS 3.8 on the same input, in the same run, as ratios.
# Case: ../shared/peers/liggghts (4117 particles, 1315 frozen; Hertz, e = mu = 0.5; dt = 1e-6 s).
#   bench/run_bench.sh [STEPS]        (default 20000 steps; the peer input runs 100000)
#   REPS=N bench/run_bench.sh ...      (interleaved repetitions, best taken; default 2: raise it
#                                       on a machine whose speed changes from minute to minute)
# Prints particle-steps per second of each program, the ratios (best against best, and round by
# round; under water / dry also from the coupling timer inside each underwater run), the
# two-thread speed-up (dry, under water, and on the 4x case), the cost per particle-step of a 4x larger case,
# memory per particle, whether one and two threads give the same final state to the last bit,
# and what two threads gain on this machine for plain floating-point work, and how much time the
# host takes from each virtual CPU and from either (bench/core_pair_check.cpp).
# The one-thread runs of the dry case run on each core in turn (taskset), and the time of a cache
# line between the cores and back is measured next to them, so that each round's two-thread
# speed-up can be read against where the host put the two virtual CPUs and how fast each was.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
talus=${TALUS:-$root/build/talus}
peers=${PEERS:-$root/../shared/peers/liggghts}
steps=${1:-20000}
reps=${REPS:-2}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp "$peers"/* "$work"/
cd "$work"
sed "s/^run 100000/run $steps/" in.bench_collapse > in.bench
# The same case with a final dump, for the bitwise thread comparison.
sed "s/^run 100000/dump final all custom $steps final_*.dump id x y z vx vy vz\nrun $steps/" in.bench_collapse > in.bench_dump
# The same collapse under water: fluid cells of 2 mm, a free-slip lid, coupling every 10 steps.
sed "s/^run 100000/fluid_grid uniform cell 0.002\nfluid_boundary yhi slip\nfix cfd all fluid\/couple every 10\nrun $steps/" in.bench_collapse > in.bench_wet
# 4x case: the column and base replicated four times along the periodic z direction.
awk -v copies=4 '
  /zlo zhi/ { printf "%s %.10g zlo zhi\n", $1, $2 * copies; next }
  / atoms$/ { n = $1; printf "%d atoms\n", n * copies; next }
  /^Atoms/ { print; getline; print; atoms = 1; next }
  atoms && NF == 7 { line[++k] = $0; if (k == n) { for (c = 0; c < copies; c++) for (i = 1; i <= n; i++) {
      split(line[i], f, " "); printf "%d %s %s %s %s %s %.10g\n", f[1] + c * n, f[2], f[3], f[4], f[5], f[6], f[7] + c * 0.01 } atoms = 0 }
    next }
  { print }' collapse_a1.data > collapse_a1_x4.data
sed "s/collapse_a1.data/collapse_a1_x4.data/" in.bench > in.bench_x4
# With the diagnostics of examples/collapse/in.collapse on the column (type 1).
sed "s/^run 100000/group col type 1\n\
compute energy col energy base 0.001 normalize yes\n\
compute front col front base 0.001 initial 0.04 0.04\n\
compute deposit col deposit base 0.001 initial 0.04 0.04\n\
fix series all ave\/time 100 1 1000 c_front[tn] c_front[tnr] c_front[xfl] c_front[xfh] c_front[ufn] c_front[ytn] c_energy[ekp] c_energy[ekxp] c_energy[ekyp] c_energy[ekf] c_energy[ekxf] c_energy[ekyf] c_energy[dep] c_energy[depr] c_energy[ed] file series.csv\n\
variable rest equal (c_front[tnr]>2)*((c_front[stopped]==1)||(c_energy[ekp]<1e-6))\n\
fix rest all halt 1000 v_rest == 1 error continue message no\n\
run $steps/" in.bench_collapse > in.bench_study

loop_time() { grep -m1 "Loop time of" "$1" | awk '{print $4}'; }
rss_kb() { awk '/Maximum resident/ {print $6}' "$1"; }
run_talus() {  # threads input label [cpu]
  local pin=()
  if [ -n "${4:-}" ]; then pin=(taskset -c "$4"); fi
  OMP_NUM_THREADS=$1 "${pin[@]}" /usr/bin/time -v "$talus" -in "$2" -log none > "$3.out" 2> "$3.time"
  echo "$(loop_time "$3.out") $(rss_kb "$3.time")"
}
# The round trip of a cache line between two threads, in ns (empty without a compiler).
have_check=0
if ${CXX:-c++} -O2 -fno-tree-vectorize -pthread "$here/core_pair_check.cpp" -o core_pair_check 2> /dev/null; then
  have_check=1
fi
round_trip() { if [ $have_check = 1 ]; then ./core_pair_check trip; else echo "?"; fi; }
have_pin=0
if command -v taskset > /dev/null && [ "$(nproc)" -ge 2 ]; then have_pin=1; fi
faster() { printf '%s\n%s\n' "$1" "$2" | sort -g | head -1; }  # of two "time rss" entries
run_liggghts() {
  /usr/bin/time -v liggghts -in in.bench -log none > "$1.out" 2> "$1.time"
  echo "$(loop_time "$1.out") $(rss_kb "$1.time")"
}

have_liggghts=0
command -v liggghts > /dev/null && have_liggghts=1
declare -a lig t1 t2 w1 w2 x4 x4_2 s1 s2 t1_cpu0 t1_cpu1 trips
for rep in $(seq "$reps"); do  # interleaved, so that machine load affects all alike
  if [ $have_liggghts = 1 ]; then lig+=("$(run_liggghts lig$rep)"); fi
  if [ $have_pin = 1 ]; then  # one thread on each core; the faster counts
    t1_cpu0+=("$(run_talus 1 in.bench t1_cpu0_$rep 0)")
    t1_cpu1+=("$(run_talus 1 in.bench t1_cpu1_$rep 1)")
    t1+=("$(faster "${t1_cpu0[-1]}" "${t1_cpu1[-1]}")")
  else
    t1+=("$(run_talus 1 in.bench t1_$rep)")
  fi
  trips+=("$(round_trip)")
  t2+=("$(run_talus 2 in.bench t2_$rep)")
  w1+=("$(run_talus 1 in.bench_wet w1_$rep)")
  w2+=("$(run_talus 2 in.bench_wet w2_$rep)")
  x4+=("$(run_talus 1 in.bench_x4 x4_$rep)")  # in the rounds too: the 4x ratio is best against best
  x4_2+=("$(run_talus 2 in.bench_x4 x4_2_$rep)")
  s1+=("$(run_talus 1 in.bench_study s1_$rep)")
  s2+=("$(run_talus 2 in.bench_study s2_$rep)")
done
OMP_NUM_THREADS=1 "$talus" -in in.bench_dump -log none > /dev/null; mv "final_$steps.dump" one.dump
OMP_NUM_THREADS=2 "$talus" -in in.bench_dump -log none > /dev/null; mv "final_$steps.dump" two.dump

best() { printf '%s\n' "$@" | awk '{print $1}' | sort -g | head -1; }
n=4117
t1_best=$(best "${t1[@]}"); t2_best=$(best "${t2[@]}"); w1_best=$(best "${w1[@]}"); w2_best=$(best "${w2[@]}")
rate() { awk -v n="$1" -v s="$steps" -v t="$2" 'BEGIN { printf "%.4g", n * s / t }'; }
echo "steps: $steps, particles: $n (4x case: $((4 * n)))"
echo "best of $reps loop times (s):"
if [ $have_liggghts = 1 ]; then
  lig_best=$(best "${lig[@]}")
  echo "  LIGGGHTS 3.8, 1 proc : $lig_best   ($(rate $n "$lig_best") particle-steps/s)"
fi
echo "  Talus, 1 thread      : $t1_best   ($(rate $n "$t1_best") particle-steps/s$([ $have_pin = 1 ] && echo ", the faster core"))"
echo "  Talus, 2 threads     : $t2_best   ($(rate $n "$t2_best") particle-steps/s)"
echo "  Talus, 1 thread, wet : $w1_best   ($(rate $n "$w1_best") particle-steps/s)"
echo "  Talus, 2 threads, wet: $w2_best   ($(rate $n "$w2_best") particle-steps/s)"
x4_time=$(best "${x4[@]}")
echo "  Talus, 1 thread, 4x  : $x4_time   ($(rate $((4 * n)) "$x4_time") particle-steps/s)"
x4_2_time=$(best "${x4_2[@]}")
echo "  Talus, 2 threads, 4x : $x4_2_time   ($(rate $((4 * n)) "$x4_2_time") particle-steps/s)"
s1_best=$(best "${s1[@]}"); s2_best=$(best "${s2[@]}")
echo "  Talus, 1 thread, with the study's computes : $s1_best   ($(rate $n "$s1_best") particle-steps/s)"
echo "  Talus, 2 threads, with the study's computes: $s2_best   ($(rate $n "$s2_best") particle-steps/s)"
echo "ratios:"
if [ $have_liggghts = 1 ]; then
  echo "  Talus 1 thread / LIGGGHTS : $(awk -v a="$lig_best" -v b="$t1_best" 'BEGIN { printf "%.2f", a / b }')"
  echo "  Talus 2 threads / LIGGGHTS: $(awk -v a="$lig_best" -v b="$t2_best" 'BEGIN { printf "%.2f", a / b }')"
fi
echo "  under water / dry, 1 thread: $(awk -v a="$w1_best" -v b="$t1_best" 'BEGIN { printf "%.2f", a / b }')"
# Round by round: the two runs of a round are seconds apart (best against best may pair a quick
# minute with a slow one).
round_ratios() {  # numerator-array-name denominator-array-name
  local -n top=$1 bottom=$2
  local out=()
  for rep in $(seq 0 $((reps - 1))); do
    out+=("$(awk -v a="${top[$rep]%% *}" -v b="${bottom[$rep]%% *}" 'BEGIN { printf "%.2f", a / b }')")
  done
  echo "${out[*]}"
}
echo "  under water / dry, 1 thread, round by round: $(round_ratios w1 t1)"
# The same ratio from inside each underwater run: the coupling and the DEM alternate every 10
# steps, so their times there see the same host, minute by minute (separate runs do not). It
# takes the rest of the run (DEM, output, the per-step force add) to cost what the dry run does.
coupling_ratio() {
  awk '/Loop time of/ { t = $4 } /coupling time/ { for (i = 2; i < NF; ++i) if ($(i - 1) == "coupling" && $i == "time") c = $(i + 1) }
       END { if (c > 0 && t > c) printf "%.2f", 1 + c / (t - c) }' "$1"
}
by_timer=()
for rep in $(seq "$reps"); do by_timer+=("$(coupling_ratio "w1_$rep.out")"); done
echo "  under water / dry, 1 thread, by the coupling timer of each underwater run (1 + coupling / rest): ${by_timer[*]}"
echo "  Talus 2 threads / 1 thread: $(awk -v a="$t1_best" -v b="$t2_best" 'BEGIN { printf "%.2f", a / b }')"
echo "  Talus 2 threads / 1 thread, round by round: $(round_ratios t1 t2)"
if [ $have_pin = 1 ]; then
  echo "  2 threads / 1 thread by round, with where the host put the cores (the round trip of a cache"
  echo "  line between them) and how fast each ran one thread; 'of both cores' is 2 threads against"
  echo "  the two single-thread speeds added (1.0: nothing lost to sharing the work):"
  for rep in $(seq 0 $((reps - 1))); do
    awk -v a="${t1_cpu0[$rep]%% *}" -v b="${t1_cpu1[$rep]%% *}" -v c="${t2[$rep]%% *}" -v trip="${trips[$rep]}" -v r=$((rep + 1)) \
      'BEGIN { fast = a < b ? a : b; printf "    round %d: round trip %s ns, 1 thread %.3f s on cpu0 and %.3f s on cpu1, 2 threads %.3f s: %.2fx the faster core, %.2f of both cores\n", r, trip, a, b, c, fast / c, (1 / c) / (1 / a + 1 / b) }'
  done
fi
echo "  under water, 2 threads / 1 thread: $(awk -v a="$w1_best" -v b="$w2_best" 'BEGIN { printf "%.2f", a / b }')"
echo "  with the study's computes, 2 threads / 1 thread: $(awk -v a="$s1_best" -v b="$s2_best" 'BEGIN { printf "%.2f", a / b }')"
echo "  with the study's computes / without, 1 thread: $(awk -v a="$s1_best" -v b="$t1_best" 'BEGIN { printf "%.2f", a / b }')"
echo "  cost per particle-step, 4x case / 1x case: $(awk -v a="$x4_time" -v b="$t1_best" 'BEGIN { printf "%.2f", a / (4 * b) }')"
echo "  4x case, 2 threads / 1 thread: $(awk -v a="$x4_time" -v b="$x4_2_time" 'BEGIN { printf "%.2f", a / b }')"
rss1=${t1[0]#* }; rss4=${x4[0]#* }
echo "memory: $(awk -v a="$rss1" -v b="$rss4" -v n=$n 'BEGIN { printf "%.0f", (b - a) * 1024 / (3 * n) }') bytes per particle (max RSS, 4x minus 1x, over 3 n)"
if cmp -s one.dump two.dump; then echo "bitwise: 1 and 2 threads give identical final states"; else echo "bitwise: 1 and 2 threads DIFFER"; fi
# What two threads can gain on this machine at all (SMT siblings share the FP units).
if [ $have_check = 1 ]; then ./core_pair_check; fi
