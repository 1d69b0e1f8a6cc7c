// compute energy: the hand sum over a known set of particles, a free fall (no dissipation,
// eps_y and the peak in closed form), and eps_x of a particle moving at constant speed.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "core/simulation.h"
#include "support/dem_fixture.h"
#include "support/script_runner.h"
#include "support/thread_count.h"

namespace talus {
namespace {

using ::testing::HasSubstr;
using testing::ScriptRunner;

constexpr double kDiameter = 1e-3, kDensity = 2650.0, kG = 9.81;
const double kMass = kDensity * std::numbers::pi / 6.0 * kDiameter * kDiameter * kDiameter;
const std::string kBox =
    "units si\natom_style sphere\nboundary f f p\nregion box block 0 0.1 0 0.5 0 0.01\ncreate_box 1 box\n";

double value(ScriptRunner& runner, const std::string& expression) {
  return runner.interpreter().evaluator().evaluate(expression);
}

// A pile of 2,400 grains collapsing, on one thread and on two (the kinetic sums of every step
// split between them in blocks): the same bits, and the kinetic energy of the hand sum.
TEST(ComputeEnergy, TwoThreadsGiveTheBitsOfOne) {
  std::vector<std::vector<double>> results;
  for (const int threads : {1, 2}) {
    const testing::ThreadCount thread_count(threads);
    ScriptRunner runner;
    runner.run(testing::two_thread_pile_script() +
               "fix move all nve/sphere\ncompute e all energy\nunfix front\nrun 400\n");
    const ParticleStore& p = runner.interpreter().simulation().particles;
    double kinetic = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) kinetic += 0.5 * p.mass[i] * norm2(p.v[i]);
    EXPECT_GT(kinetic, 0.0);
    EXPECT_NEAR(value(runner, "c_e[ekp]"), kinetic, 1e-12 * kinetic) << threads << " thread(s)";
    results.push_back({value(runner, "c_e[ekxp]"), value(runner, "c_e[ekyp]"), value(runner, "c_e[epsx]"),
                       value(runner, "c_e[epsy]"), value(runner, "c_e[ekxp_max]"), value(runner, "c_e[ed]")});
  }
  EXPECT_EQ(results[0], results[1]);
}

// Four particles at known heights and velocities: every entry against the sum by hand.
TEST(ComputeEnergy, KnownParticlesMatchTheHandSum) {
  ScriptRunner runner;
  const double y[4] = {0.01, 0.02, 0.035, 0.05};
  const double v[4][3] = {{0.1, -0.2, 0.05}, {0.0, -0.5, 0.0}, {-0.4, 0.0, 0.1}, {0.2, 0.2, -0.2}};
  const double w[4] = {10.0, 0.0, -5.0, 2.0};
  std::string script = kBox;
  for (int k = 0; k < 4; ++k) {
    char line[256];
    std::snprintf(line, sizeof line,
                  "create_particles 1 single %g %g 0.005 diameter constant 0.001 density 2650\n"
                  "set atom %d vx %g vy %g vz %g omega 0 0 %g\n",
                  0.01 + 0.01 * k, y[k], k + 1, v[k][0], k == 1 ? 0.3 : v[k][1], v[k][2], w[k]);
    script += line;
  }
  script +=
      "fix g all gravity 9.81 vector 0 -1 0\ncompute e all energy base 0.005\n"
      "set atom 2 vy -0.5\n";  // after the definition: E_0 stays, the kinetic parts follow
  runner.run(script);
  double ep = 0, kx = 0, ky = 0, kz = 0, rot = 0;
  const double inertia = 0.4 * kMass * 0.25 * kDiameter * kDiameter;
  for (int k = 0; k < 4; ++k) {
    ep += kMass * kG * (y[k] - 0.005);
    kx += 0.5 * kMass * v[k][0] * v[k][0];
    ky += 0.5 * kMass * v[k][1] * v[k][1];
    kz += 0.5 * kMass * v[k][2] * v[k][2];
    rot += 0.5 * inertia * w[k] * w[k];
  }
  const double tol = 1e-12;
  EXPECT_NEAR(value(runner, "c_e[ep]"), ep, tol * ep);
  EXPECT_NEAR(value(runner, "c_e[e0]"), ep, tol * ep);
  EXPECT_NEAR(value(runner, "c_e[dep]"), 0.0, tol * ep);
  EXPECT_NEAR(value(runner, "c_e[ekxp]"), kx, tol * kx);
  EXPECT_NEAR(value(runner, "c_e[ekyp]"), ky, tol * ky);
  EXPECT_NEAR(value(runner, "c_e[ekzp]"), kz, tol * kz);
  EXPECT_NEAR(value(runner, "c_e[ekp]"), kx + ky + kz, tol * kx);
  EXPECT_NEAR(value(runner, "c_e[erot]"), rot, tol * rot);
  EXPECT_NEAR(value(runner, "c_e[ed]"), -(kx + ky + kz), tol * kx);
  EXPECT_EQ(value(runner, "c_e[ekf]"), 0.0);           // no fluid
  EXPECT_NEAR(value(runner, "c_e[5]"), kx, tol * kx);  // index 5 = ekxp
  // Reduced potential with rho_f = 1000: m g' h with g' = (rho_p - rho_f) g / rho_p.
  runner.run("compute wet all energy base 0.005 fluid_density 1000 normalize yes\n");
  EXPECT_NEAR(value(runner, "c_wet[epr]"), (kDensity - 1000.0) / kDensity, 1e-12);
  EXPECT_NEAR(value(runner, "c_wet[ekxp]"), kx / ep, 1e-12);
}

// A sphere falling from rest under gravity: velocity Verlet is exact for a constant force, so
// E_p + E_k stays E_0 (E_d = 0), dE_p = E_ky = m g^2 t^2 / 2, eps_y = <E_ky>/E_0 = g t^2 / (6 h) and
// the peak of E_ky is the last value.
TEST(ComputeEnergy, FreeFallDissipatesNothing) {
  ScriptRunner runner;
  const double h = 0.4, dt = 1e-5;
  const int steps = 20000;  // t = 0.2 s, a fall of 0.196 m
  runner.run(kBox +
             "create_particles 1 single 0.05 0.4 0.005 diameter constant 0.001 density 2650\n"
             "fix g all gravity 9.81 vector 0 -1 0\nfix nve all nve/sphere\ntimestep 1e-5\nthermo 0\n"
             "compute e all energy\nrun " +
             std::to_string(steps) + "\n");
  const double t = dt * steps, e0 = kMass * kG * h;
  EXPECT_NEAR(value(runner, "c_e[e0]"), e0, 1e-12 * e0);
  EXPECT_NEAR(value(runner, "c_e[ed]"), 0.0, 1e-9 * e0);
  EXPECT_NEAR(value(runner, "c_e[dep]"), 0.5 * kMass * kG * kG * t * t, 1e-9 * e0);
  EXPECT_NEAR(value(runner, "c_e[epsy]"), kG * t * t / (6.0 * h), 1e-6 * kG * t * t / (6.0 * h));
  EXPECT_NEAR(value(runner, "c_e[epsx]"), 0.0, 1e-15);
  EXPECT_NEAR(value(runner, "c_e[ekyp_max]"), 0.5 * kMass * kG * kG * t * t, 1e-9 * e0);
  EXPECT_NEAR(value(runner, "c_e[ekyp_tmax]"), t, 1e-9);
  EXPECT_NEAR(value(runner, "c_e[t]"), t, 1e-9);
}

// Tilted gravity (an inclined flume, 30 degrees): heights count along g, so a free fall still
// conserves E_p + E_k and dissipates nothing.
TEST(ComputeEnergy, TiltedGravityFreeFallDissipatesNothing) {
  ScriptRunner runner;
  runner.run(kBox +
             "create_particles 1 single 0.02 0.4 0.005 diameter constant 0.001 density 2650\n"
             "fix g all gravity 9.81 vector 0.5 -0.8660254037844386 0\nfix nve all nve/sphere\n"
             "timestep 1e-5\nthermo 0\ncompute e all energy\nrun 5000\n");
  const double e0 = value(runner, "c_e[e0]");
  // E_0 = m g (-g^ . x): x = (0.02, 0.4) from a base at y = 0.
  EXPECT_NEAR(e0, kMass * kG * (-0.5 * 0.02 + 0.8660254037844386 * 0.4), 1e-12 * e0);
  EXPECT_NEAR(value(runner, "c_e[ed]"), 0.0, 1e-9 * e0);
  EXPECT_GT(value(runner, "c_e[ekxp]"), 0.0);  // the fall has a component along x
}

// A particle gliding at constant speed u (no gravity fix; g given for E_0): eps_x = E_kx / E_0
// = u^2 / (2 g h) at every time; compute_modify reset starts the average again.
TEST(ComputeEnergy, EffectiveRestitutionOfAConstantSpeed) {
  ScriptRunner runner;
  const double u = 0.3, h = 0.02;
  runner.run(kBox +
             "create_particles 1 single 0.01 0.02 0.005 diameter constant 0.001 density 2650\n"
             "set atom 1 vx 0.3\nfix nve all nve/sphere\ntimestep 1e-5\nthermo 0\n"
             "compute e all energy gravity 9.81\nrun 5000\n");
  EXPECT_NEAR(value(runner, "c_e[epsx]"), u * u / (2.0 * kG * h), 1e-9);
  EXPECT_NEAR(value(runner, "c_e[epsy]"), 0.0, 1e-15);
  runner.run("set atom 1 vx 0.6\ncompute_modify e reset\nrun 1000\n");
  EXPECT_NEAR(value(runner, "c_e[epsx]"), 0.36 / (2.0 * kG * h), 1e-9);
  EXPECT_NEAR(value(runner, "c_e[t]"), 0.01, 1e-12);
}

// Gravity along +y: heights count downwards from the top of the box (the lower bound against
// gravity), so E_p stays positive and falls as the particle falls.
TEST(ComputeEnergy, HeightsCountAgainstGravity) {
  ScriptRunner runner;
  runner.run(kBox +
             "create_particles 1 single 0.05 0.4 0.005 diameter constant 0.001 density 2650\n"
             "fix g all gravity 9.81 vector 0 1 0\ncompute e all energy\n");
  EXPECT_NEAR(value(runner, "c_e[ep]"), kMass * kG * 0.1, 1e-12 * kMass * kG);
}

TEST(ComputeEnergy, ErrorsNameTheProblem) {
  ScriptRunner runner;
  runner.run(kBox + "create_particles 1 single 0.01 0.02 0.005 diameter constant 0.001 density 2650\n");
  EXPECT_THAT(runner.error_of("compute e all energy\n"), HasSubstr("no fix gravity is defined"));
  EXPECT_THAT(runner.error_of("compute e all energy gravity 9.81 direction y vertical y\n"),
              HasSubstr("must differ"));
  EXPECT_THAT(runner.error_of("compute e all energy gravity 9.81 fluid_density 3000\n"),
              HasSubstr("not below the particle density"));
  EXPECT_THAT(runner.error_of("group none id 5\ncompute e none energy gravity 9.81\n"),
              HasSubstr("group 'none' has no particles"));
  EXPECT_THAT(runner.error_of("compute e all enrgy\n"), HasSubstr("did you mean 'energy'"));
  runner.run("compute e all energy gravity 9.81\n");
  EXPECT_THAT(runner.error_of("compute e all energy gravity 9.81\n"), HasSubstr("already used"));
  runner.run("group top id 1\ncompute t top energy gravity 9.81\n");
  EXPECT_THAT(runner.error_of("group top delete\n"), HasSubstr("used by compute t; uncompute it first"));
  EXPECT_THAT(runner.error_of("print \"$(c_e[ekx])\"\n"), HasSubstr("unknown entry of compute energy 'ekx'"));
  EXPECT_THAT(runner.error_of("print \"$(c_e[99])\"\n"), HasSubstr("entries 1 to 21"));
  EXPECT_THAT(runner.error_of("print \"$(c_e)\"\n"), HasSubstr("has no scalar"));
  EXPECT_THAT(runner.error_of("print \"$(c_x[ep])\"\n"), HasSubstr("unknown compute ID 'x'"));
  EXPECT_THAT(runner.error_of("uncompute x\n"), HasSubstr("unknown compute ID 'x'"));
  EXPECT_THAT(runner.error_of("compute_modify e rest\n"), HasSubstr("reset"));
  runner.run("uncompute e\n");
  EXPECT_THAT(runner.error_of("print \"$(c_e[ep])\"\n"), HasSubstr("unknown compute ID 'e'"));
  EXPECT_THAT(
      runner.error_of("compute z all energy base 0.02 gravity 9.81 normalize yes\nprint \"$(c_z[ep])\"\n"),
      HasSubstr("E_0 is zero"));
}

}  // namespace
}  // namespace talus
