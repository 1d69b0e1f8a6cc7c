// compute front: detached particles are left out of x_f, attached ones kept; y_t of a known
// column; u_f of a front moving at constant speed; the stoppage time of a resting mass.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "support/script_runner.h"

namespace talus {
namespace {

using ::testing::HasSubstr;
using testing::ScriptRunner;

const std::string kBox =
    "units si\natom_style sphere\nboundary f f p\nregion box block 0 0.2 0 0.1 0 0.004\ncreate_box 1 box\n";

std::string particle(double x, double y, double z = 0.002) {
  char line[160];
  std::snprintf(line, sizeof line,
                "create_particles 1 single %.12g %.12g %.12g diameter constant 0.001 density 2650\n", x, y,
                z);
  return line;
}

double value(ScriptRunner& runner, const std::string& expression) {
  return runner.interpreter().evaluator().evaluate(expression);
}

// A row of 10 touching grains on y = 0.5 mm from x = 0; one grain 3 mm ahead of the row
// (detached: gap 2 mm > d) and, in the second case, one 0.5 mm ahead (attached: gap < d).
TEST(ComputeFront, DetachedParticlesAreExcludedAttachedOnesKept) {
  std::string row = kBox;
  for (int k = 0; k < 10; ++k) row += particle(0.0005 + 0.001 * k, 0.0005);
  {
    ScriptRunner runner;
    runner.run(row + particle(0.0125, 0.0005) + "compute f all front gravity 9.81\n");
    EXPECT_NEAR(value(runner, "c_f[xf]"), 0.010, 1e-12);  // the leading edge of the row
  }
  {
    ScriptRunner runner;
    runner.run(row + particle(0.0110, 0.0005) + "compute f all front gravity 9.81\n");
    EXPECT_NEAR(value(runner, "c_f[xf]"), 0.0115, 1e-12);
  }
  {  // spreading towards -x from an origin at x = 0.2: the row's far edge is 0.2 m away.
    ScriptRunner runner;
    runner.run(row + "compute f all front gravity 9.81 direction -x origin 0.2\n");
    EXPECT_NEAR(value(runner, "c_f[xf]"), 0.2, 1e-12);
  }
}

// A column of 12 grains stacked at x = 0.5 mm, base at y = 0: y_t = 12 d. A grain flying 5 mm
// above it is not part of the bulk; a taller column beside it (centres at x = 1.8 mm, joined to
// the first) lies outside a strip of 1.5 mm.
TEST(ComputeFront, TopHeightOfAKnownColumn) {
  ScriptRunner runner;
  std::string script = kBox;
  for (int k = 0; k < 12; ++k) script += particle(0.0005, 0.0005 + 0.001 * k);
  script += particle(0.0005, 0.0175);
  for (int k = 0; k < 14; ++k) script += particle(0.0018, 0.0005 + 0.001 * k);
  runner.run(script + "compute f all front gravity 9.81 strip 0.0015 initial 0.003 0.012\n");
  EXPECT_NEAR(value(runner, "c_f[yt]"), 0.012, 1e-12);
  EXPECT_NEAR(value(runner, "c_f[ytn]"), 1.0, 1e-12);
  runner.run("compute g all front gravity 9.81 base 0.001 strip 0.0015\n");  // heights from y = 1 mm
  EXPECT_NEAR(value(runner, "c_g[yt]"), 0.011, 1e-12);
  runner.run("compute h all front gravity 9.81\n");  // the default strip, 2 d, takes in the taller column
  EXPECT_NEAR(value(runner, "c_h[yt]"), 0.014, 1e-12);
}

// A row gliding at u = 0.25 m/s without gravity (g given only for the scales): u_f = u, and
// the normalised values follow from l_i, h_i and g' (fluid density 1000 with rho_p = 2650).
TEST(ComputeFront, VelocityAndNormalisedValues) {
  ScriptRunner runner;
  std::string script = kBox;
  for (int k = 0; k < 5; ++k) script += particle(0.0005 + 0.001 * k, 0.0005);
  runner.run(script +
             "set group all vx 0.25\nfix nve all nve/sphere\ntimestep 1e-5\nthermo 0\n"
             "compute f all front gravity 9.81 every 10 initial 0.005 0.01 fluid_density 1000\nrun 1000\n");
  const double u = 0.25, t = 0.01, li = 0.005, hi = 0.01, g = 9.81, gr = g * 1650.0 / 2650.0;
  const double xf = li + u * t;
  EXPECT_NEAR(value(runner, "c_f[uf]"), u, 1e-9);
  EXPECT_NEAR(value(runner, "c_f[xf]"), xf, 1e-12);
  EXPECT_NEAR(value(runner, "c_f[xfl]"), (xf - li) / li, 1e-9);
  EXPECT_NEAR(value(runner, "c_f[xfh]"), (xf - li) / hi, 1e-9);
  EXPECT_NEAR(value(runner, "c_f[tn]"), t / std::sqrt(hi / g), 1e-9);
  EXPECT_NEAR(value(runner, "c_f[tnr]"), t / std::sqrt(hi / gr), 1e-9);
  EXPECT_NEAR(value(runner, "c_f[ufn]"), u / std::sqrt(gr * hi), 1e-9);
  EXPECT_EQ(value(runner, "c_f[stopped]"), 0.0);
  EXPECT_EQ(value(runner, "c_f[tstop]"), -1.0);
}

// Grains at rest: x_f never changes, so the front stops at t = 0 once the window has passed.
TEST(ComputeFront, RestingMassStopsAfterTheWindow) {
  ScriptRunner runner;
  std::string script = kBox;
  for (int k = 0; k < 5; ++k) script += particle(0.0005 + 0.001 * k, 0.0005);
  runner.run(script +
             "fix nve all nve/sphere\ntimestep 1e-4\nthermo 0\n"
             "compute f all front gravity 9.81 every 10 window 0.05 initial 0.005 0.01\nrun 400\n");
  EXPECT_EQ(value(runner, "c_f[stopped]"), 0.0);  // t = 0.04 < window
  const std::string out = runner.run("run 200\n");
  EXPECT_EQ(value(runner, "c_f[stopped]"), 1.0);
  EXPECT_EQ(value(runner, "c_f[tstop]"), 0.0);
  EXPECT_THAT(out, HasSubstr("stopped at t_stop = 0 s"));
}

TEST(ComputeFront, ErrorsNameTheProblem) {
  ScriptRunner runner;
  runner.run(kBox + particle(0.0005, 0.0005) + "compute f all front gravity 9.81\n");
  EXPECT_THAT(runner.error_of("print \"$(c_f[xfl])\"\n"),
              HasSubstr("needs the initial column: keyword 'initial L H'"));
  EXPECT_THAT(runner.error_of("compute g all front gravity 9.81 direction w\n"),
              HasSubstr("spreading direction must be x, y or z, got 'w'"));
  EXPECT_THAT(runner.error_of("compute g all front gravity 9.81 every 0\n"), HasSubstr(">= 1"));
  EXPECT_THAT(runner.error_of("compute g all front gravity 9.81 strip\n"), HasSubstr("strip width"));
  EXPECT_THAT(runner.error_of("compute g all front gravity 9.81 colour red\n"),
              HasSubstr("compute front keyword"));
}

}  // namespace
}  // namespace talus
