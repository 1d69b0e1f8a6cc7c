// DEM checks with known answers (../shared/reference/validation.md, "Contacts"), run through
// scripts as a user would write them. Material: Y = 5 GPa, nu = 0.24, rho = 2650, d = 1 mm.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "support/dem_fixture.h"

namespace talus {
namespace {

using testing::glass_preamble;
using testing::index_of;
using testing::ScriptRunner;

constexpr double kDiameter = 1e-3;
constexpr double kDensity = 2650.0;
const double kMass = kDensity * std::numbers::pi / 6.0 * kDiameter * kDiameter * kDiameter;

/// Head-on impact of two equal spheres at relative speed v; returns the measured restitution.
double measured_restitution(double restitution, double speed) {
  ScriptRunner runner;
  const double gap = 0.5 * kDiameter + 1e-6;  // surfaces 2 um apart
  char script[2048];
  std::snprintf(script, sizeof script,
                "create_particles 1 single %.10g 0 0 diameter constant 0.001 density 2650\n"
                "create_particles 1 single %.10g 0 0 diameter constant 0.001 density 2650\n"
                "set atom 1 vx %.10g\nset atom 2 vx %.10g\n"
                "fix 1 all nve/sphere\ntimestep 1e-8\nrun %d\n",
                -gap, gap, 0.5 * speed, -0.5 * speed, static_cast<int>(2e-6 / (speed * 1e-8)) + 6000);
  runner.run(glass_preamble("-0.01 0.01 -0.01 0.01 -0.01 0.01", "f f f", restitution, 0.5) + script);
  const Simulation& sim = runner.interpreter().simulation();
  const double v1 = sim.particles.v[index_of(sim, 1)].x, v2 = sim.particles.v[index_of(sim, 2)].x;
  EXPECT_EQ(sim.neighbors.touching_count(), 0u) << "still in contact at the end";
  return (v2 - v1) / speed;
}

// Check 1: measured restitution equals the input within 2 % for e = 0.1, 0.5, 0.9, 0.01..1 m/s.
TEST(DemValidation, RestitutionMatchesInputAtAllSpeeds) {
  for (double e : {0.1, 0.5, 0.9}) {
    for (double v : {0.01, 0.1, 1.0}) {
      const double measured = measured_restitution(e, v);
      EXPECT_NEAR(measured, e, 0.02 * e) << "e = " << e << ", v = " << v;
    }
  }
}

// Check 2: contact duration for e = 1 equals t_c = 2.868 (m*^2 / (R* Y*^2 v))^(1/5) within 3 %.
TEST(DemValidation, HertzContactDuration) {
  for (double v : {0.05, 0.5}) {
    ScriptRunner runner;
    const double gap = 0.5 * kDiameter + 1e-7;
    char script[2048];
    std::snprintf(script, sizeof script,
                  "create_particles 1 single %.10g 0 0 diameter constant 0.001 density 2650\n"
                  "create_particles 1 single %.10g 0 0 diameter constant 0.001 density 2650\n"
                  "set atom 1 vx %.10g\nset atom 2 vx %.10g\nfix 1 all nve/sphere\ntimestep 1e-9\n",
                  -gap, gap, 0.5 * v, -0.5 * v);
    runner.run(glass_preamble("-0.01 0.01 -0.01 0.01 -0.01 0.01", "f f f", 1.0, 0.0) + script);
    // Count the steps in contact.
    long long in_contact = 0;
    for (int chunk = 0; chunk < 400; ++chunk) {
      runner.run("run 100\n");
      in_contact += runner.interpreter().simulation().neighbors.touching_count() > 0 ? 100 : 0;
    }
    const double measured = in_contact * 1e-9;
    const double y_star = 5e9 / (2.0 * (1.0 - 0.24 * 0.24));
    const double m_eff = 0.5 * kMass, r_eff = 0.25 * kDiameter;
    const double expected = 2.868 * std::pow(m_eff * m_eff / (r_eff * y_star * y_star * v), 0.2);
    EXPECT_NEAR(measured, expected, 0.03 * expected) << "v = " << v;
  }
}

// Check 3: a sphere sliding without spin on a flat wall (mu = 0.5) ends rolling at 5/7 v0.
TEST(DemValidation, SlidingSphereEndsRollingAtFiveSevenths) {
  ScriptRunner runner;
  const double y_star = 1.0 / (2.0 * (1.0 - 0.24 * 0.24) / 5e9);
  // Start at the static Hertz overlap under gravity: m g = 4/3 Y* sqrt(R) delta^(3/2).
  const double delta = std::pow(3.0 * kMass * 9.81 / (4.0 * y_star * std::sqrt(0.5 * kDiameter)), 2.0 / 3.0);
  const double v0 = 0.1;
  char script[2048];
  std::snprintf(script, sizeof script,
                "create_particles 1 single 0 %.12g 0 diameter constant 0.001 density 2650\n"
                "set atom 1 vx %g\n"
                "fix g all gravity 9.81 vector 0 -1 0\n"
                "fix floor all wall/gran yplane 0 type 1\n"
                "fix 1 all nve/sphere\ntimestep 2e-7\nrun 60000\n",
                0.5 * kDiameter - delta, v0);
  runner.run(glass_preamble("-0.05 0.05 -0.005 0.005 -0.005 0.005", "f f f", 0.5, 0.5) + script);
  const Simulation& sim = runner.interpreter().simulation();
  const Vec3& v = sim.particles.v[0];
  const Vec3& w = sim.particles.omega[0];
  EXPECT_NEAR(v.x, 5.0 / 7.0 * v0, 0.01 * 5.0 / 7.0 * v0);
  EXPECT_NEAR(-w.z * 0.5 * kDiameter, v.x, 0.01 * v.x);  // rolling without slip: v = -w_z r
}

// Check 4: e = 1, mu = 0, no gravity: total energy (kinetic + elastic) drifts < 1e-4 over 1e5 steps.
TEST(DemValidation, ElasticGasConservesEnergy) {
  ScriptRunner runner;
  runner.run(glass_preamble("0 0.006 0 0.006 0 0.006", "p p p", 1.0, 0.0) +
             "create_particles 1 random 40 4 box diameter constant 0.001 density 2650\n"
             "variable i loop 40\nlabel give\n"
             "set atom $i vx $(0.3*sin(v_i)) vy $(0.3*cos(3*v_i)) vz $(0.2*sin(7*v_i))\n"
             "next i\njump SELF give\n"
             "fix 1 all nve/sphere\ntimestep 1e-7\nrun 0\n");
  Simulation& sim = runner.interpreter().simulation();
  auto total_energy = [&] {
    double e = 0.0;
    for (std::size_t k = 0; k < sim.particles.size(); ++k) {
      e += 0.5 * sim.particles.mass[k] * norm2(sim.particles.v[k]);
      e += 0.5 * norm2(sim.particles.omega[k]) / sim.particles.inv_inertia[k];
    }
    return e + sim.pair->elastic_energy(sim);
  };
  const double initial = total_energy();
  runner.run("run 100000\n");
  const double final_energy = total_energy();
  EXPECT_GT(sim.neighbors.builds(), 10) << "the particles should have moved and collided";
  EXPECT_NEAR(final_energy, initial, 1e-4 * initial);
}

// Check 5: a sphere resting on a frozen base particle feels a contact force m g within 1e-6.
TEST(DemValidation, SphereAtRestOnFrozenBase) {
  ScriptRunner runner;
  const double y_star = 1.0 / (2.0 * (1.0 - 0.24 * 0.24) / 5e9);
  const double r_eff = 0.25 * kDiameter;  // against an equal sphere
  const double delta = std::pow(3.0 * kMass * 9.81 / (4.0 * y_star * std::sqrt(r_eff)), 2.0 / 3.0);
  char script[2048];
  std::snprintf(script, sizeof script,
                "create_particles 1 single 0 0 0 diameter constant 0.001 density 2650\n"
                "create_particles 1 single 0 %.12g 0 diameter constant 0.001 density 2650\n"
                "group base id 1\ngroup grain id 2\n"
                "fix g grain gravity 9.81 vector 0 -1 0\n"
                "fix 1 all nve/sphere\nfix frozen base freeze\ntimestep 1e-7\nrun 20000\n",
                kDiameter - 0.9 * delta);
  runner.run(glass_preamble("-0.005 0.005 -0.005 0.005 -0.005 0.005", "f f f", 0.5, 0.5) + script);
  Simulation& sim = runner.interpreter().simulation();
  const double force = *sim.find_fix("frozen")->scalar(sim);
  EXPECT_NEAR(force, kMass * 9.81, 1e-6 * kMass * 9.81);
  EXPECT_EQ(sim.particles.x[index_of(sim, 1)].y, 0.0);  // the base never moves
}

// A frozen particle is skipped by the integrator only while it is frozen: held through a run
// under gravity (x and v exactly unchanged), then, once the freeze is unfixed, it falls freely
// from rest: velocity Verlet is exact for a constant force, v = -g t and y = -g t^2 / 2 (to
// rounding). Two free grains beside it (memory: frozen first within the slab, then moving)
// fall all along.
TEST(DemValidation, FrozenParticleFallsOnceUnfixed) {
  ScriptRunner runner;
  runner.run(glass_preamble("-0.01 0.01 -0.01 0.01 -0.01 0.01", "f f f", 0.5, 0.5) +
             "create_particles 1 single 0.004 0.008 0 diameter constant 0.001 density 2650\n"
             "create_particles 1 single 0 0.008 0 diameter constant 0.001 density 2650\n"
             "create_particles 1 single -0.004 0.008 0 diameter constant 0.001 density 2650\n"
             "group base id 2\n"
             "fix g all gravity 9.81 vector 0 -1 0\n"
             "fix 1 all nve/sphere\nfix frozen base freeze\ntimestep 1e-6\nrun 1000\n");
  Simulation& sim = runner.interpreter().simulation();
  const double g = 9.81, t = 1000 * 1e-6;
  EXPECT_EQ(sim.particles.x[index_of(sim, 2)].y, 0.008);
  EXPECT_EQ(sim.particles.v[index_of(sim, 2)].y, 0.0);
  for (const int id : {1, 3}) {
    EXPECT_NEAR(sim.particles.v[index_of(sim, id)].y, -g * t, 1e-12);
    EXPECT_NEAR(sim.particles.x[index_of(sim, id)].y, 0.008 - 0.5 * g * t * t, 1e-12);
  }
  runner.run("unfix frozen\nrun 1000\n");
  EXPECT_NEAR(sim.particles.v[index_of(sim, 2)].y, -g * t, 1e-12);
  EXPECT_NEAR(sim.particles.x[index_of(sim, 2)].y, 0.008 - 0.5 * g * t * t, 1e-12);
  EXPECT_NEAR(sim.particles.v[index_of(sim, 1)].y, -g * 2.0 * t, 1e-12);
}

// Two touching particles rolling over each other keep their tangential history when the pair
// crosses a periodic boundary: the run matches the same run away from the boundary.
TEST(DemValidation, PeriodicCrossingKeepsContacts) {
  auto run_pair = [](double x0) {
    ScriptRunner runner;
    char script[2048];
    std::snprintf(script, sizeof script,
                  "create_particles 1 single %.12g 0 0 diameter constant 0.001 density 2650\n"
                  "create_particles 1 single %.12g 0.00099 0 diameter constant 0.001 density 2650\n"
                  "set atom 1 vx 0.2 vy 0.001\nset atom 2 vx 0.1 vy -0.001\n"
                  "fix 1 all nve/sphere\ntimestep 1e-7\nrun 2000\n",
                  x0, x0 + 0.0001);
    runner.run(glass_preamble("0 0.004 -0.002 0.002 -0.002 0.002", "p f f", 0.9, 0.5) + script);
    const Simulation& sim = runner.interpreter().simulation();
    const std::size_t a = index_of(sim, 1), b = index_of(sim, 2);
    return std::vector<double>{sim.particles.v[a].x,
                               sim.particles.v[a].y,
                               sim.particles.v[b].x,
                               sim.particles.v[b].y,
                               sim.particles.omega[a].z,
                               sim.particles.omega[b].z,
                               sim.domain.minimum_image(sim.particles.x[b] - sim.particles.x[a]).y};
  };
  const auto crossing = run_pair(0.0037);  // crosses x = 0.004 during the run
  const auto inside = run_pair(0.0010);    // stays inside
  ASSERT_EQ(crossing.size(), inside.size());
  EXPECT_NE(crossing[4], 0.0) << "friction must have spun the particles";
  for (std::size_t k = 0; k < crossing.size(); ++k)
    EXPECT_NEAR(crossing[k], inside[k], 1e-9 * (std::fabs(inside[k]) + 1e-3)) << "component " << k;
}

}  // namespace
}  // namespace talus

namespace talus {
namespace {

// Hooke with history (LIGGGHTS `model hooke` with characteristicVelocity): the linear
// spring-dashpot with gamma_n = sqrt(4 m* k_n / (1 + (pi/ln e)^2)) restitutes exactly e.
TEST(DemValidation, HookeRestitutionThroughTheLiggghtsForm) {
  for (double e : {0.3, 0.8}) {
    testing::ScriptRunner runner;
    char script[4096];
    std::snprintf(
        script, sizeof script,
        "units si\natom_style granular\nboundary f f f\nregion box block -0.01 0.01 -0.01 0.01 -0.01 0.01\n"
        "create_box 1 box\n"
        "fix m1 all property/global youngsModulus peratomtype 5.e9\n"
        "fix m2 all property/global poissonsRatio peratomtype 0.24\n"
        "fix m3 all property/global coefficientRestitution peratomtypepair 1 %g\n"
        "fix m4 all property/global coefficientFriction peratomtypepair 1 0.5\n"
        "fix m5 all property/global characteristicVelocity scalar 0.5\n"
        "pair_style gran model hooke tangential history\npair_coeff * *\n"
        "create_particles 1 single -0.000501 0 0 diameter constant 0.001 density 2650\n"
        "create_particles 1 single 0.000501 0 0 diameter constant 0.001 density 2650\n"
        "set atom 1 vx 0.25\nset atom 2 vx -0.25\nfix 1 all nve/sphere\ntimestep 1e-8\nrun 8000\n",
        e);
    runner.run(script);
    const Simulation& sim = runner.interpreter().simulation();
    EXPECT_EQ(sim.neighbors.touching_count(), 0u);
    const double measured =
        (sim.particles.v[testing::index_of(sim, 2)].x - sim.particles.v[testing::index_of(sim, 1)].x) / 0.5;
    EXPECT_NEAR(measured, e, 0.01 * e) << "e = " << e;
  }
}

}  // namespace
}  // namespace talus
