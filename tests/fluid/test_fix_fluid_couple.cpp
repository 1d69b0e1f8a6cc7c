// fix fluid/couple: buoyancy on a fixed grain, the terminal speed of a settling grain against
// the Di Felice value, the momentum balance of the exchange, exact restarts, results that do
// not depend on the thread count, the fluid kinetic energy in compute energy, and each error.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <vector>

#include "core/simulation.h"
#include "fix/fix.h"
#include "support/files.h"
#include "support/script_runner.h"
#include "support/thread_count.h"

namespace talus {
namespace {

using ::testing::HasSubstr;
using testing::ScriptRunner;

constexpr double kPi = std::numbers::pi;

double value_of(ScriptRunner& runner, const std::string& expression) {
  return runner.interpreter().evaluator().evaluate(expression);
}

const std::string kTank =
    "atom_style sphere\nboundary f f f\nregion box block 0 0.016 0 0.016 0 0.048\ncreate_box 1 box\n"
    "fix g all gravity 9.81 vector 0 0 -1\ntimestep 1e-5\nthermo 0\n";

// A grain held still in still water feels rho_f V g upwards (validation.md check 3).
TEST(FixFluidCouple, BuoyancyOnAFixedParticle) {
  ScriptRunner runner;
  runner.run(
      kTank +
      "create_particles 1 single 0.008 0.008 0.02 diameter constant 0.001 density 2650\nfix glue all freeze\n"
      "fluid_grid uniform cell 0.004\nfix cfd all fluid/couple\nrun 100\n");
  const double buoyancy = 1000.0 * kPi * 1e-9 / 6.0 * 9.81;
  EXPECT_NEAR(value_of(runner, "f_cfd[13]") / buoyancy, 1.0, 0.01);
  EXPECT_NEAR(value_of(runner, "f_cfd[11]"), 0.0, 1e-6 * buoyancy);
  EXPECT_NEAR(value_of(runner, "f_cfd[12]"), 0.0, 1e-6 * buoyancy);
}

/// Terminal speed from (1/8) C_d rho_f pi d^2 u^2 = (pi/6) d^3 (rho_p - rho_f) g (check 4).
double di_felice_terminal_speed() {
  const double d = 1e-3, rho = 1000.0, mu = 1e-3, weight = kPi / 6.0 * d * d * d * 1650.0 * 9.81;
  double lo = 1e-4, hi = 1.0;
  for (int i = 0; i < 200; ++i) {
    const double u = 0.5 * (lo + hi), re = rho * d * u / mu;
    const double drag = 0.125 * std::pow(0.63 + 4.8 / std::sqrt(re), 2) * rho * kPi * d * d * u * u;
    (drag > weight ? hi : lo) = u;
  }
  return 0.5 * (lo + hi);
}

// One 1 mm grain of 2650 kg/m3 released in still water (cells of 4 d, so that alpha_f ~ 1).
TEST(FixFluidCouple, TerminalSettlingSpeedIsDiFelices) {
  const double expected = di_felice_terminal_speed();
  EXPECT_NEAR(expected, 0.142, 0.002);
  ScriptRunner runner;
  runner.run(kTank +
             "create_particles 1 single 0.008 0.008 0.042 diameter constant 0.001 density 2650\n"
             "fix move all nve/sphere\nfluid_grid uniform cell 0.004\nfix cfd all fluid/couple every 10\n"
             "run 10000\n");
  const double speed = -runner.interpreter().simulation().particles.v[0].z;
  std::printf("terminal speed %.5g m/s, Di Felice %.5g m/s (ratio %.4f)\n", speed, expected,
              speed / expected);
  EXPECT_NEAR(speed / expected, 1.0, 0.03);
}

// The drag on the particles and its reaction on the fluid cancel to rounding at every coupling
// step (check 6), for a cloud of grains falling through water.
TEST(FixFluidCouple, ExchangeConservesMomentum) {
  ScriptRunner runner;
  runner.run(
      kTank +
      "region cloud block 0.002 0.014 0.002 0.014 0.02 0.04\n"
      "create_particles 1 random 80 5 cloud diameter constant 0.001 density 2650\n"
      "fix move all nve/sphere\nfluid_grid uniform cell 0.002\nfix cfd all fluid/couple every 10\nrun 100\n");
  for (int run = 0; run < 5; ++run) {
    runner.run("run 200\n");
    double scale = 0.0;
    for (int c = 4; c <= 6; ++c) scale += std::abs(value_of(runner, "f_cfd[" + std::to_string(c) + "]"));
    ASSERT_GT(scale, 1e-7);
    for (int c = 0; c < 3; ++c) {
      const double on_particles = value_of(runner, "f_cfd[" + std::to_string(4 + c) + "]");
      const double on_fluid = value_of(runner, "f_cfd[" + std::to_string(7 + c) + "]");
      EXPECT_NEAR(on_particles + on_fluid, 0.0, 1e-12 * scale) << "component " << c;
    }
  }
  // The falling grains set the water moving: compute energy counts its kinetic energy (Eq. 6b).
  runner.run("compute e all energy\nrun 0\n");
  const double fluid = value_of(runner, "f_cfd");
  EXPECT_GT(fluid, 0.0);
  EXPECT_NEAR(value_of(runner, "c_e[ekf]"), fluid, 1e-12 * fluid);
  // Its parts along the spreading (x) and vertical (z, from gravity) axes are parts of it.
  const double parts = value_of(runner, "c_e[ekxf]") + value_of(runner, "c_e[ekyf]");
  EXPECT_GT(parts, 0.0);
  EXPECT_LE(parts, fluid * (1.0 + 1e-12));
}

// What both the whole run and the run continued from a restart file define after the particles.
const std::string kCloudDefinitions =
    "material * youngs 5e7 poisson 0.3\ncontact * * restitution 0.5 friction 0.5\npair_style hertz/history\n"
    "neighbor 0.0002 bin\nfix floor all wall/gran zplane 0.0001 type 1\nfix move all nve/sphere\n"
    "fluid_grid uniform cell 0.002\nfix cfd all fluid/couple every 10\n";
const std::string kCloud =
    "region cloud block 0.002 0.014 0.002 0.014 0.004 0.03\n"
    "create_particles 1 random 150 9 cloud diameter gaussian 0.001 0.0001 density 2650\n" +
    kCloudDefinitions;

/// The particles' positions and velocities in the order of their ids (a run split in two may
/// sort them in memory at other steps), then the fluid's velocity and pressure.
std::string final_state(ScriptRunner& runner) {
  const ParticleStore& p = runner.interpreter().simulation().particles;
  std::vector<std::size_t> by_id(p.size());
  std::iota(by_id.begin(), by_id.end(), std::size_t{0});
  std::sort(by_id.begin(), by_id.end(), [&](std::size_t a, std::size_t b) { return p.id[a] < p.id[b]; });
  std::string bytes;
  for (const std::size_t i : by_id) {
    bytes.append(reinterpret_cast<const char*>(&p.x[i]), sizeof(Vec3));
    bytes.append(reinterpret_cast<const char*>(&p.v[i]), sizeof(Vec3));
  }
  const FluidSnapshot s = runner.interpreter().simulation().fluid->snapshot();
  bytes.append(reinterpret_cast<const char*>(s.velocity.data()), s.velocity.size() * sizeof(Vec3));
  bytes.append(reinterpret_cast<const char*>(s.pressure.data()), s.pressure.size() * sizeof(double));
  return bytes;
}

// A grain cloud settling onto a floor through water, run whole and stopped halfway and continued
// from a restart file: the same particles and fluid to the last bit; and the same on 1 thread.
TEST(FixFluidCouple, RestartAndThreadCountGiveTheSameBits) {
  const auto dir = testing::fresh_dir("fluid_restart");
  const std::string restart = (dir / "cloud.restart").string();
  ScriptRunner whole;
  whole.run(kTank + kCloud + "run 1500\nwrite_restart " + restart + "\nrun 1500\n");
  ScriptRunner continued;
  continued.run("atom_style sphere\nread_restart " + restart +
                "\nfix g all gravity 9.81 vector 0 0 -1\ntimestep 1e-5\nthermo 0\n" + kCloudDefinitions +
                "run 1500\n");
  EXPECT_TRUE(final_state(whole) == final_state(continued));
  ScriptRunner single;
  {
    const testing::ThreadCount thread_count(1);
    single.run(kTank + kCloud + "run 3000\n");
  }
  EXPECT_TRUE(final_state(whole) == final_state(single));
  // The cloud fell: the run did something.
  EXPECT_LT(value_of(whole, "xcm(all,z)"), 0.015);
}

/// Does nothing, and says it does not act per particle: the run then calls every fix's post_force
/// and final_integrate in their own loops.
class OwnLoopsFix : public Fix {
 public:
  OwnLoopsFix() : Fix("own_loops", "all", 1u) {}
  const char* style() const override { return "own loops"; }
  bool modifies_forces() const override { return false; }
};

// Between fluid steps the fix adds the kept forces on the pair loop's rows, and the run fuses
// steps (run.cpp); with a fix that prevents both, the same bits.
TEST(FixFluidCouple, RowsBetweenFluidStepsGiveTheBitsOfItsOwnLoop) {
  ScriptRunner rows;
  rows.run(kTank + kCloud);
  const double z0 = value_of(rows, "xcm(all,z)");
  rows.run("run 1000\n");
  ScriptRunner own;
  own.run(kTank + kCloud);
  own.interpreter().simulation().fixes.push_back(std::make_unique<OwnLoopsFix>());
  own.run("run 1000\n");
  EXPECT_TRUE(final_state(rows) == final_state(own));
  EXPECT_LT(value_of(rows, "xcm(all,z)"), z0 - 1e-4);  // the cloud fell
}

// Grains deleted between runs change the void fraction at once: the next run takes the new void
// fraction as the fluid's, not as a displacement rate, so still water stays still.
TEST(FixFluidCouple, ParticlesRemovedBetweenRunsLeaveStillWaterStill) {
  ScriptRunner runner;
  runner.run(
      kTank +
      "region heap block 0.002 0.014 0.002 0.014 0.0005 0.01\n"
      "create_particles 1 random 100 3 heap diameter constant 0.001 density 2650\nfix glue all freeze\n"
      "fluid_grid uniform cell 0.002\nfix cfd all fluid/couple every 10\nrun 100\n"
      "region half block 0 0.008 INF INF INF INF\ndelete_particles region half\nrun 100\n");
  double fastest = 0.0;
  for (const Vec3& u : runner.interpreter().simulation().fluid->snapshot().velocity)
    fastest = std::max(fastest, norm(u));
  EXPECT_LT(fastest, 1e-9);
}

TEST(FixFluidCouple, ErrorsNameTheProblem) {
  const std::string box =
      "atom_style sphere\nboundary p f f\nregion box block 0 0.01 0 0.01 0 0.02\ncreate_box 1 box\n";
  ScriptRunner runner;
  EXPECT_THAT(runner.error_of(box + "fix cfd all fluid/couple\n"), HasSubstr("define fluid_grid first"));
  EXPECT_THAT(ScriptRunner().error_of(box + "fluid_boundary zhi slip\n"),
              HasSubstr("define fluid_grid first"));
  EXPECT_THAT(ScriptRunner().error_of(box + "fluid_grid uniform cell 0.003\n"),
              HasSubstr("is not a whole number of cells"));
  EXPECT_THAT(ScriptRunner().error_of(box + "fluid_grid uniforn cell 0.002\n"),
              HasSubstr("did you mean 'uniform'"));
  EXPECT_THAT(ScriptRunner().error_of(box + "fluid_grid uniform\n"), HasSubstr("needs 'cell SIZE'"));
  EXPECT_THAT(ScriptRunner().error_of(box + "fluid_grid uniform cell 0.002\nfluid_boundary ylo periodic\n"),
              HasSubstr("periodic needs the particle boundary to be p"));
  EXPECT_THAT(ScriptRunner().error_of(box + "fluid_grid uniform cell 0.002\nfluid_boundary xlo wall\n"),
              HasSubstr("must be periodic there too"));
  EXPECT_THAT(
      ScriptRunner().error_of(box + "fluid_grid uniform cell 0.002\nfluid_boundary zlo inflow 0 0 -1\n"),
      HasSubstr("must point into the box"));
  EXPECT_THAT(
      ScriptRunner().error_of(box + "fluid_grid uniform cell 0.002\nfluid_boundary zlo inflow 0 0 0.01\n"
                                    "fix cfd all fluid/couple\nrun 1\n"),
      HasSubstr("an inflow needs an outflow"));
  EXPECT_THAT(
      ScriptRunner().error_of(box + "fluid_grid uniform cell 0.002\nfix cfd all fluid/couple drag stokes\n"),
      HasSubstr("unknown drag law 'stokes'"));
  EXPECT_THAT(ScriptRunner().error_of(
                  box + "create_particles 1 single 0.005 0.005 0.005 diameter constant 0.003 density 2650\n"
                        "fluid_grid uniform cell 0.002\nfix cfd all fluid/couple\nrun 1\n"),
              HasSubstr("is smaller than the largest particle"));
  EXPECT_THAT(ScriptRunner().error_of(
                  box + "timestep 0.1\nfluid_grid uniform cell 0.002\nfix cfd all fluid/couple\nrun 1\n"),
              HasSubstr("explicit viscous limit"));
  // A grain thrown through the grid at 200 m/s: the fluid it drags exceeds the CFL limit.
  const std::string error = ScriptRunner().error_of(
      box +
          "create_particles 1 single 0.005 0.005 0.01 diameter constant 0.001 density 2650\n"
          "set group all vz 200\nfix move all nve/sphere\ntimestep 1e-6\n"
          "fluid_grid uniform cell 0.002\nfix cfd all fluid/couple every 10 cfl 0.001 0.002\nrun 40\n",
      "in.cfl");
  EXPECT_THAT(error, HasSubstr("in.cfl"));
  EXPECT_THAT(error, HasSubstr("CFL number"));
  // With the CFL limits lifted, an inflow of 2000 m/s through 2 mm cells every 1e-5 s (CFL 10)
  // blows the explicit convection up within a few steps: an error naming the step, not NaN.
  const std::string blown = ScriptRunner().error_of(
      "atom_style sphere\nboundary f f p\nregion box block 0 0.016 0 0.008 0 0.004\ncreate_box 1 box\n"
      "create_particles 1 random 4 7 box diameter constant 0.001 density 2650\n"
      "fix glue all freeze\ntimestep 1e-5\nfluid_grid uniform cell 0.002\n"
      "fluid_boundary xlo inflow 2000 0 0 xhi outflow 0\nfix cfd all fluid/couple every 1 cfl 1e300 1e300\n"
      "run 3000\n",
      "in.blow");
  EXPECT_THAT(blown, HasSubstr("in.blow:11"));
  EXPECT_THAT(blown, ::testing::ContainsRegex("the fluid velocity is not finite at step [0-9]+"));
}

}  // namespace
}  // namespace talus
