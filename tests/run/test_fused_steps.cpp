// When nothing reads the state at the end of a step (no thermo line, dump, restart file, compute
// or fix acting there: their acts_at_step_end), the run does the next step's drift together with
// this step's second half kick, in the pair loop's parallel region (run.cpp,
// Fix::final_then_initial_rows). The results must be the bits of the steps done one after the
// other, on one and on two threads, and whatever reads the state must see it at the end of its
// step.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/simulation.h"
#include "fix/fix.h"
#include "support/dem_fixture.h"
#include "support/files.h"
#include "support/thread_count.h"

namespace talus {
namespace {

/// Keeps every particle's position and velocity (in id order) at the end of each step that is a
/// multiple of `every`. One that does not say it acts per particle makes the run take the fixes'
/// own loops, where no step is fused.
class RecordingFix : public Fix {
 public:
  explicit RecordingFix(long long every, bool per_particle = true)
      : Fix("recording", "all", 1u), every_(every), per_particle_(per_particle) {}
  const char* style() const override { return "recording"; }
  bool modifies_forces() const override { return false; }
  bool acts_per_particle(const Simulation&) const override { return per_particle_; }
  bool acts_at_step_end(const Simulation& sim) const override { return sim.step % every_ == 0; }
  void end_of_step(Simulation& sim) override {
    if (!acts_at_step_end(sim)) return;
    steps.push_back(sim.step);
    for (long long id = 1; id <= static_cast<long long>(sim.particles.size()); ++id) {
      const std::size_t i = testing::index_of(sim, id);
      states.push_back(sim.particles.x[i]);
      states.push_back(sim.particles.v[i]);
    }
  }
  std::vector<long long> steps;
  std::vector<Vec3> states;

 private:
  long long every_;
  bool per_particle_;
};

/// Symplectic Euler without rotation, v += dt/2 F/m twice a step and x += dt v, written for
/// this test: it counts how often the run asks it for each hook.
class CountingIntegrator : public Fix {
 public:
  CountingIntegrator() : Fix("euler", "all", 1u) {}
  const char* style() const override { return "counting integrator"; }
  bool modifies_forces() const override { return false; }
  bool integrates() const override { return true; }
  bool acts_per_particle(const Simulation&) const override { return true; }
  bool fuses_steps() const override { return true; }
  void initial_integrate(Simulation& sim) override {
    initial_calls.fetch_add(1);
    for (std::size_t i = 0; i < sim.particles.size(); ++i) first_half(sim, i);
  }
  void final_integrate(Simulation& sim) override {
    final_integrate_rows(sim, 0, static_cast<std::ptrdiff_t>(sim.particles.size()));
  }
  void final_integrate_rows(Simulation& sim, std::ptrdiff_t begin, std::ptrdiff_t end) override {
    for (auto i = static_cast<std::size_t>(begin); i < static_cast<std::size_t>(end); ++i) kick(sim, i);
  }
  void final_then_initial_rows(Simulation& sim, std::ptrdiff_t begin, std::ptrdiff_t end,
                               DriftFollowUp& follow_up, const std::vector<KineticTally*>&) override {
    fused_calls.fetch_add(1);
    fused_rows.fetch_add(static_cast<std::size_t>(end - begin));
    for (auto i = static_cast<std::size_t>(begin); i < static_cast<std::size_t>(end); ++i) {
      kick(sim, i);
      first_half(sim, i);
    }
    follow_up.apply(sim.particles.x.data(), begin, end);
  }
  std::atomic<std::size_t> initial_calls{0}, fused_calls{0}, fused_rows{0};

 private:
  static void kick(Simulation& sim, std::size_t i) {
    ParticleStore& p = sim.particles;
    if (!p.frozen[i]) p.v[i] += (0.5 * sim.dt * p.inv_mass[i]) * p.f[i];
  }
  static void first_half(Simulation& sim, std::size_t i) {
    ParticleStore& p = sim.particles;
    kick(sim, i);
    if (!p.frozen[i]) p.x[i] += sim.dt * p.v[i];
  }
};

bool same_bits(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
}

struct PileRun {
  std::vector<long long> recorded_steps;
  std::vector<Vec3> recorded, x, v, omega;
  std::string thermo, dump;  ///< the thermo lines, the dump file
};

/// The thermo lines (those that start with a step number) of a run's screen output.
std::string thermo_lines(const std::string& output) {
  std::string lines;
  std::size_t start = 0;
  while (start < output.size()) {
    std::size_t end = output.find('\n', start);
    if (end == std::string::npos) end = output.size();
    const std::string line = output.substr(start, end - start);
    const std::size_t first = line.find_first_not_of(' ');
    if (first != std::string::npos && line[first] >= '0' && line[first] <= '9') lines += line + "\n";
    start = end + 1;
  }
  return lines;
}

/// 300 steps of nve/sphere with a recording every 7 steps, thermo output every 11 and a dump
/// every 13; with `unfused`, a second recorder that does not act per particle, so that no two
/// steps are fused.
PileRun run_nve(int threads, bool unfused) {
  const testing::ThreadCount thread_count(threads);
  testing::ScriptRunner runner;
  runner.run(testing::two_thread_pile_script() + "fix move all nve/sphere\nrun 100\n");
  Simulation& sim = runner.interpreter().simulation();
  auto recorder = std::make_unique<RecordingFix>(7);
  RecordingFix* recording = recorder.get();
  sim.fixes.push_back(std::move(recorder));
  if (unfused) sim.fixes.push_back(std::make_unique<RecordingFix>(1, false));
  const auto dir = testing::fresh_dir("fused_steps");
  const std::string output = runner.run(
      "thermo_style custom step ke erot\nthermo 11\n"
      "dump d all custom 13 " +
      (dir / "pile.dump").string() + " id x y z vx vy vz\ndump_modify d precision 17\nrun 300\nundump d\n");
  std::string dump = testing::slurp(dir / "pile.dump");
  std::filesystem::remove_all(dir);
  return {recording->steps,    recording->states,    sim.particles.x, sim.particles.v,
          sim.particles.omega, thermo_lines(output), std::move(dump)};
}

TEST(FusedSteps, NveSphereGivesTheBitsOfStepsDoneOneAfterTheOther) {
  const PileRun reference = run_nve(1, true);
  // Thermo lines at 100 (the run's first state), at the 27 multiples of 11 from 110 to 396, and at 400.
  EXPECT_EQ(std::count(reference.thermo.begin(), reference.thermo.end(), '\n'), 29);
  EXPECT_GT(reference.dump.size(), 23u * 2400u * 100u);  // 23 snapshots of 2400 particles
  // Steps 101 to 400: multiples of 7 from 105 to 399.
  ASSERT_EQ(reference.recorded_steps.size(), 43u);
  EXPECT_EQ(reference.recorded_steps.front(), 105);
  for (const int threads : {1, 2}) {
    const PileRun fused = run_nve(threads, false);
    const std::string how = std::to_string(threads) + " thread(s)";
    EXPECT_EQ(fused.recorded_steps, reference.recorded_steps) << how;
    EXPECT_TRUE(same_bits(fused.recorded, reference.recorded)) << "recorded states differ, " << how;
    EXPECT_TRUE(same_bits(fused.x, reference.x)) << "positions differ, " << how;
    EXPECT_TRUE(same_bits(fused.v, reference.v)) << "velocities differ, " << how;
    EXPECT_TRUE(same_bits(fused.omega, reference.omega)) << "spins differ, " << how;
    EXPECT_EQ(fused.thermo, reference.thermo) << how;
    EXPECT_TRUE(fused.dump == reference.dump) << "dump files differ, " << how;
  }
}

struct CountedRun {
  std::size_t initial_calls = 0, fused_calls = 0, fused_rows = 0, particles = 0;
  std::vector<Vec3> recorded, x, v;
};

/// 20 steps of the counting integrator, a recording every 5 steps (with `unfused`, also one at
/// every step that does not act per particle).
CountedRun run_counted(int threads, bool unfused) {
  const testing::ThreadCount thread_count(threads);
  testing::ScriptRunner runner;
  runner.run(testing::two_thread_pile_script() + "fix move all nve/sphere\nrun 100\n");
  Simulation& sim = runner.interpreter().simulation();
  runner.run("unfix move\n");
  auto integrator = std::make_unique<CountingIntegrator>();
  CountingIntegrator* counting = integrator.get();
  sim.fixes.push_back(std::move(integrator));
  auto recorder = std::make_unique<RecordingFix>(5);
  RecordingFix* recording = recorder.get();
  sim.fixes.push_back(std::move(recorder));
  if (unfused) sim.fixes.push_back(std::make_unique<RecordingFix>(1, false));
  runner.run("run 20\n");
  return {counting->initial_calls.load(),
          counting->fused_calls.load(),
          counting->fused_rows.load(),
          sim.particles.size(),
          recording->states,
          sim.particles.x,
          sim.particles.v};
}

TEST(FusedSteps, StepsAreFusedOnlyWhereNothingReadsTheStateBetweenThem) {
  const CountedRun reference = run_counted(1, true);
  EXPECT_EQ(reference.initial_calls, 20u);  // the fixes' own loops: never fused
  EXPECT_EQ(reference.fused_calls, 0u);
  for (const int threads : {1, 2}) {
    const CountedRun run = run_counted(threads, false);
    const std::string how = std::to_string(threads) + " thread(s)";
    // Steps 101 to 120: read after 105, 110, 115 and 120, and the run's last step is not fused
    // with a step after it. So 101, 106, 111 and 116 drift on their own and the other 16 with
    // the step before, on each thread's rows in one piece (one thread) or up to three (its
    // interior first, then the border particles other threads read), covering every particle
    // once.
    EXPECT_EQ(run.initial_calls, 4u) << how;
    EXPECT_GE(run.fused_calls, 16u * static_cast<std::size_t>(threads)) << how;
    EXPECT_LE(run.fused_calls, 16u * static_cast<std::size_t>(threads == 1 ? 1 : 3 * threads)) << how;
    EXPECT_EQ(run.fused_rows, 16u * run.particles) << how;
    EXPECT_TRUE(same_bits(run.recorded, reference.recorded)) << "recorded states differ, " << how;
    EXPECT_TRUE(same_bits(run.x, reference.x)) << "positions differ, " << how;
    EXPECT_TRUE(same_bits(run.v, reference.v)) << "velocities differ, " << how;
  }
}

/// 300 steps of nve/sphere with compute energy (which samples at every step); with `unfused`, a
/// fix that keeps the run from fusing steps. The energy's values and the final state.
std::vector<double> run_with_energy(int threads, bool unfused, std::vector<Vec3>& x) {
  const testing::ThreadCount thread_count(threads);
  testing::ScriptRunner runner;
  runner.run(testing::two_thread_pile_script() + "fix move all nve/sphere\nrun 100\n");
  Simulation& sim = runner.interpreter().simulation();
  if (unfused) sim.fixes.push_back(std::make_unique<RecordingFix>(1, false));
  runner.run("compute e all energy\nunfix front\nrun 300\n");
  x = sim.particles.x;
  std::vector<double> values;
  for (const char* name : {"epsx", "epsy", "ekxp_max", "ekyp_max", "ekxp_tmax", "ekyp_tmax", "ekp", "ed"})
    values.push_back(runner.interpreter().evaluator().evaluate(std::string("c_e[") + name + "]"));
  return values;
}

// compute energy samples E_kx^p and E_ky^p at the end of every step: in fused steps nve/sphere
// sums them between the two halves (Fix::tallies_kinetic), in the blocks of the compute's own
// sums, so the time integrals and peaks are those of steps done one after the other.
TEST(FusedSteps, ComputeEnergyTakesItsSamplesFromTheIntegrator) {
  std::vector<Vec3> reference_x;
  const std::vector<double> reference = run_with_energy(1, true, reference_x);
  EXPECT_GT(reference[0], 0.0);  // the pile moved: eps_x > 0
  for (const int threads : {1, 2}) {
    std::vector<Vec3> x;
    const std::vector<double> fused = run_with_energy(threads, false, x);
    EXPECT_EQ(fused, reference) << threads << " thread(s)";
    EXPECT_TRUE(same_bits(x, reference_x)) << "positions differ, " << threads << " thread(s)";
  }
}

// An integrator that cannot sum the tally (the counting one) keeps a run with compute energy
// from fusing steps.
TEST(FusedSteps, NoFusionWithComputeEnergyWhenTheIntegratorCannotTally) {
  testing::ScriptRunner runner;
  runner.run(testing::two_thread_pile_script() + "fix move all nve/sphere\nrun 100\nunfix move\n");
  Simulation& sim = runner.interpreter().simulation();
  auto integrator = std::make_unique<CountingIntegrator>();
  CountingIntegrator* counting = integrator.get();
  sim.fixes.push_back(std::move(integrator));
  runner.run("compute e all energy\nrun 20\n");
  EXPECT_EQ(counting->initial_calls.load(), 20u);
  EXPECT_EQ(counting->fused_calls.load(), 0u);
}

}  // namespace
}  // namespace talus
