// A run whose fixes all act per particle does their post_force and final_integrate on each
// thread's rows inside the Hertz pair loop's parallel region (run.cpp, FixRows); one fix that
// does not makes the run take the fixes' own loops. Both give the same bits, on one and on two
// threads: positions, velocities, spins, forces, and the totals of fix freeze (which is the
// base's total contact force) and fix wall/gran.
#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "core/simulation.h"
#include "fix/fix.h"
#include "support/dem_fixture.h"
#include "support/thread_count.h"

namespace talus {
namespace {

/// Does nothing, and counts the calls of its row hooks.
class CountingFix : public Fix {
 public:
  explicit CountingFix(bool per_particle) : Fix("counting", "all", 1u), per_particle_(per_particle) {}
  const char* style() const override { return "counting"; }
  bool modifies_forces() const override { return false; }
  bool acts_per_particle(const Simulation&) const override { return per_particle_; }
  void post_force_rows(Simulation&, std::ptrdiff_t begin, std::ptrdiff_t end) override {
    rows_.fetch_add(static_cast<std::size_t>(end - begin));
    calls_.fetch_add(1);
  }
  [[nodiscard]] std::size_t calls() const { return calls_.load(); }
  [[nodiscard]] std::size_t rows() const { return rows_.load(); }

 private:
  bool per_particle_;
  std::atomic<std::size_t> calls_{0}, rows_{0};
};

/// A pile of 2,400 grains (enough for two threads) on a frozen base between two walls, with a
/// viscous drag on part of it, 300 steps after it was built.
struct RunResult {
  std::vector<Vec3> x, v, omega, f;
  double freeze_force = 0.0, wall_force = 0.0;
  double base_force = 0.0;  ///< |total contact force on the frozen base|, from the pairs' results
  std::size_t row_calls = 0, rows = 0;
};

RunResult run_pile(int threads, bool per_particle) {
  testing::ScriptRunner runner;
  const testing::ThreadCount thread_count(threads);
  runner.run(testing::two_thread_pile_script() +
             "region top block INF INF 0.012 INF INF INF\ngroup top region top\n"
             "fix drag top viscous 1e-5\nfix move all nve/sphere\nrun 200\n");
  Simulation& sim = runner.interpreter().simulation();
  auto counting = std::make_unique<CountingFix>(per_particle);
  CountingFix* counter = counting.get();
  sim.fixes.push_back(std::move(counting));
  runner.run("run 300\n");
  RunResult result{sim.particles.x, sim.particles.v, sim.particles.omega, sim.particles.f};
  for (auto& fix : sim.fixes) {
    if (fix->id() == "glue") result.freeze_force = fix->scalar(sim).value_or(-1.0);
    if (fix->id() == "back") result.wall_force = fix->scalar(sim).value_or(-1.0);
  }
  // The base's total force summed from the pairs' results, in another order than fix freeze's
  // blocks: the pair loop keeps the force on each pair's first particle.
  const NeighborList& list = sim.neighbors;
  Vec3 total;
  for (std::size_t p = 0; p < list.pair_count(); ++p) {
    if (sim.particles.frozen[list.first[p]]) total += list.result_of(p).force;
    if (sim.particles.frozen[list.second[p]]) total -= list.result_of(p).force;
  }
  result.base_force = norm(total);
  result.row_calls = counter->calls();
  result.rows = counter->rows();
  return result;
}

bool same_bits(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
}

TEST(FixRows, RowsInThePairLoopGiveTheBitsOfTheFixesOwnLoops) {
  const RunResult reference = run_pile(1, false);
  EXPECT_EQ(reference.row_calls, 0u);  // a fix that is not per particle: the fixes' own loops
  EXPECT_GT(reference.freeze_force, 0.0);
  // f_ID of fix freeze (summed in blocks of 32 particles) is the base's total contact force.
  EXPECT_NEAR(reference.freeze_force, reference.base_force, 1e-12 * reference.base_force);
  EXPECT_GT(reference.wall_force, 0.0);
  for (const int threads : {1, 2})
    for (const bool per_particle : {true, false}) {
      if (threads == 1 && !per_particle) continue;
      const RunResult result = run_pile(threads, per_particle);
      const std::string how =
          std::to_string(threads) + " thread(s), " + (per_particle ? "rows" : "own loops");
      // 300 steps, each calling the row hooks once per thread, the threads' rows covering
      // every particle once.
      const std::size_t expected_calls = per_particle ? 300u * static_cast<std::size_t>(threads) : 0u;
      EXPECT_EQ(result.row_calls, expected_calls) << how;
      EXPECT_EQ(result.rows, per_particle ? 300u * result.x.size() : 0u) << how;
      EXPECT_TRUE(same_bits(result.x, reference.x)) << "positions differ, " << how;
      EXPECT_TRUE(same_bits(result.v, reference.v)) << "velocities differ, " << how;
      EXPECT_TRUE(same_bits(result.omega, reference.omega)) << "spins differ, " << how;
      EXPECT_TRUE(same_bits(result.f, reference.f)) << "forces differ, " << how;
      EXPECT_EQ(result.freeze_force, reference.freeze_force) << how;
      EXPECT_EQ(result.wall_force, reference.wall_force) << how;
    }
}

// Fix freeze before fix gravity (the pile's order) lets the pair loop add m g in gravity's place
// (first_gravity): freeze touches the frozen particles only, which gravity skips. A viscous
// drag on an empty group between them, which touches no force but keeps gravity from being the
// first fix to touch them, makes the run add it in the fix's own loop: the same bits.
TEST(FixRows, GravityAfterFreezeAddedInThePairLoopGivesTheBitsOfTheFix) {
  std::vector<std::vector<Vec3>> states;
  for (const bool drag : {false, true}) {
    testing::ScriptRunner runner;
    std::string script = testing::two_thread_pile_script();
    const std::string gravity = "fix g all gravity 9.81 vector 0 -1 0\n";
    const auto at = script.find(gravity);
    ASSERT_NE(at, std::string::npos);
    if (drag) script.insert(at, "group nobody id 999999\nfix drag nobody viscous 1e-3\n");
    runner.run(script + "fix move all nve/sphere\nunfix front\nrun 300\n");
    const Simulation& sim = runner.interpreter().simulation();
    states.push_back(sim.particles.x);
    states.push_back(sim.particles.v);
    states.push_back(sim.particles.f);
  }
  EXPECT_TRUE(same_bits(states[0], states[3])) << "positions differ";
  EXPECT_TRUE(same_bits(states[1], states[4])) << "velocities differ";
  EXPECT_TRUE(same_bits(states[2], states[5])) << "forces differ";
}

}  // namespace
}  // namespace talus
