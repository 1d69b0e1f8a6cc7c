// DEM features through scripts: rolling resistance, LIGGGHTS material definitions, data files,
// custom dumps, groups and group functions, and the error contract.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include "support/dem_fixture.h"

namespace talus {
namespace {

using testing::glass_preamble;
using ::testing::HasSubstr;
using testing::index_of;
using testing::ScriptRunner;
namespace fs = std::filesystem;

constexpr double kDiameter = 1e-3;
const double kMass = 2650.0 * std::numbers::pi / 6.0 * kDiameter * kDiameter * kDiameter;
const double kYStar = 1.0 / (2.0 * (1.0 - 0.24 * 0.24) / 5e9);

std::string temp_path(const std::string& name) {
  return (fs::temp_directory_path() / ("talus_feat_" + std::to_string(::getpid()) + "_" + name)).string();
}

// Constant rolling torque M = mu_r r F_n on a sphere rolling without slip on a plane
// decelerates it at a = M / (r m (1 + 2/5)) = 5/7 mu_r g.
TEST(DemFeatures, ConstantTorqueRollingResistanceDecelerates) {
  const double mu_r = 0.05, v0 = 0.1, g = 9.81, t = 0.05;
  const double delta = std::pow(3.0 * kMass * g / (4.0 * kYStar * std::sqrt(0.5 * kDiameter)), 2.0 / 3.0);
  char script[2048];
  std::snprintf(script, sizeof script,
                "create_particles 1 single 0 %.12g 0 diameter constant 0.001 density 2650\n"
                "set atom 1 vx %g omega 0 0 %.12g\n"
                "fix g all gravity 9.81 vector 0 -1 0\nfix floor all wall/gran yplane 0 type 1\n"
                "fix 1 all nve/sphere\ntimestep 1e-6\nrun %d\n",
                0.5 * kDiameter - delta, v0, -v0 / (0.5 * kDiameter), static_cast<int>(t / 1e-6));
  std::string preamble = glass_preamble("-0.05 0.05 -0.005 0.005 -0.005 0.005", "f f f", 0.5, 0.5);
  preamble.replace(preamble.find("pair_style hertz/history"), 24, "pair_style hertz/history rolling cdt");
  preamble += "contact * * rolling_friction " + std::to_string(mu_r) + "\n";
  ScriptRunner runner;
  runner.run(preamble + script);
  const Simulation& sim = runner.interpreter().simulation();
  const double expected = v0 - 5.0 / 7.0 * mu_r * g * t;
  EXPECT_NEAR(sim.particles.v[0].x, expected, 0.02 * (v0 - expected));
}

TEST(DemFeatures, ElasticPlasticRollingRunsAndStopsARollingSphere) {
  const double delta = std::pow(3.0 * kMass * 9.81 / (4.0 * kYStar * std::sqrt(0.5 * kDiameter)), 2.0 / 3.0);
  char script[2048];
  std::snprintf(script, sizeof script,
                "create_particles 1 single 0 %.12g 0 diameter constant 0.001 density 2650\n"
                "set atom 1 vx 0.01 omega 0 0 -20\n"
                "fix g all gravity 9.81 vector 0 -1 0\nfix floor all wall/gran yplane 0 type 1\n"
                "fix 1 all nve/sphere\ntimestep 1e-6\nrun 100000\n",
                0.5 * kDiameter - delta);
  std::string preamble = glass_preamble("-0.05 0.05 -0.005 0.005 -0.005 0.005", "f f f", 0.5, 0.5);
  preamble.replace(preamble.find("pair_style hertz/history"), 24, "pair_style hertz/history rolling epsd");
  preamble += "contact * * rolling_friction 0.2 rolling_damping 0.3\n";
  ScriptRunner runner;
  runner.run(preamble + script);
  // 5/7 mu_r g = 1.4 m/s^2 stops 0.01 m/s within 7 ms; the run lasts 100 ms.
  EXPECT_LT(std::fabs(runner.interpreter().simulation().particles.v[0].x), 1e-4);
}

TEST(DemFeatures, LiggghtsPropertyGlobalSetsTheMaterials) {
  ScriptRunner runner;
  runner.run(
      "region box block 0 1 0 1 0 1\ncreate_box 2 box\n"
      "fix m1 all property/global youngsModulus peratomtype 5.e9 6.e9\n"
      "fix m2 all property/global poissonsRatio peratomtype 0.24 0.3\n"
      "fix m3 all property/global coefficientRestitution peratomtypepair 2 0.5 0.6 0.6 0.7\n"
      "fix m4 all property/global coefficientFriction peratomtypepair 2 0.5 0.4 0.4 0.3\n");
  const MaterialTable& m = runner.interpreter().simulation().materials;
  EXPECT_EQ(m.youngs(2), 6e9);
  EXPECT_EQ(m.poisson(2), 0.3);
  EXPECT_EQ(m.restitution(1, 2), 0.6);
  EXPECT_EQ(m.friction(2, 2), 0.3);
  EXPECT_THAT(
      runner.error_of("fix m5 all property/global coefficientFriction peratomtypepair 2 0.5 0.4 0.3 0.3\n"),
      HasSubstr("matrix must be symmetric"));
  EXPECT_THAT(runner.error_of("fix m6 all property/global youngsModulus peratomtype 5e9\n"),
              HasSubstr("missing argument: youngsModulus of type 2"));
}

TEST(DemFeatures, RestitutionOutOfRangeNamesFileLineAndCommand) {
  ScriptRunner runner;
  runner.run("region box block 0 1 0 1 0 1\ncreate_box 1 box\npair_style hertz/history\n");
  EXPECT_THAT(runner.error_of("\npair_coeff 1 1 restitution 1.7\n", "in.collapse"),
              HasSubstr("ERROR: in.collapse:2: pair_coeff: restitution must be in (0, 1], got 1.7"));
  EXPECT_THAT(runner.error_of("pair_style hertz/histroy\n"),
              HasSubstr("unknown pair style 'hertz/histroy'; did you mean 'hertz/history'?"));
  EXPECT_THAT(runner.error_of("fix 1 all nve/spher\n"), HasSubstr("did you mean 'nve/sphere'?"));
  EXPECT_THAT(runner.error_of("fix 1 nogroup nve/sphere\n"), HasSubstr("unknown group 'nogroup'"));
  EXPECT_THAT(runner.error_of("material 1 youngs -5\n"), HasSubstr("Young's modulus must be > 0"));
  EXPECT_THAT(runner.error_of("material 1 poisson 0.7\n"), HasSubstr("Poisson's ratio must be in (-1, 0.5)"));
}

TEST(DemFeatures, MissingMaterialIsReportedAtRun) {
  ScriptRunner runner;
  runner.run(
      "region box block 0 0.01 0 0.01 0 0.01\ncreate_box 1 box\npair_style hertz/history\n"
      "material 1 youngs 5e9 poisson 0.24\n"
      "create_particles 1 single 0.005 0.005 0.005 diameter constant 0.001\nfix 1 all nve/sphere\n");
  EXPECT_THAT(runner.error_of("run 10\n"), HasSubstr("restitution of type pair 1 1 is not set"));
}

TEST(DemFeatures, ParticleLeavingAFixedBoundaryIsAnErrorOrDeleted) {
  const std::string setup = glass_preamble("0 0.01 0 0.01 0 0.01", "f f f", 0.5, 0.5) +
                            "create_particles 1 single 0.009 0.005 0.005 diameter constant 0.001\n"
                            "set atom 1 vx 1\nfix 1 all nve/sphere\ntimestep 1e-6\n";
  ScriptRunner runner;
  runner.run(setup);
  const std::string error = runner.error_of("run 5000\n");
  EXPECT_THAT(error, HasSubstr("run: particle 1 left the box through the x boundary"));
  EXPECT_THAT(error, HasSubstr("thermo_modify lost ignore"));
  ScriptRunner ignoring;
  ignoring.run(setup + "thermo_modify lost ignore\nrun 5000\n");
  EXPECT_EQ(ignoring.interpreter().simulation().particles.size(), 0u);
  EXPECT_EQ(ignoring.interpreter().simulation().lost, 1);
}

TEST(DemFeatures, BlowUpIsANamedErrorNotANaN) {
  ScriptRunner runner;
  runner.run(glass_preamble("0 0.01 0 0.01 0 0.01", "f f f", 0.5, 0.5) +
             "create_particles 1 single 0.005 0.005 0.005 diameter constant 0.001\n"
             "create_particles 1 single 0.0052 0.005 0.005 diameter constant 0.001\n"  // 80 % overlap
             "fix 1 all nve/sphere\ntimestep 1e-4\n");
  EXPECT_THAT(runner.error_of("run 100\n"),
              ::testing::AnyOf(HasSubstr("non-finite position"), HasSubstr("left the box")));
}

TEST(DemFeatures, DataFileRoundTripAndErrors) {
  const std::string path = temp_path("round.data");
  ScriptRunner writer;
  writer.run(glass_preamble("0 0.01 0 0.01 0 0.01", "f f p", 0.5, 0.5, 2) +
             "create_particles 1 random 20 5 box diameter uniform 0.0008 0.0012 density 2650\n"
             "create_particles 2 single 0.001 0.001 0.001 diameter constant 0.001 density 2500\n"
             "set type 1 vx 0.25 omega 1 2 3\nwrite_data " +
             path + "\n");
  ScriptRunner reader;
  reader.run("boundary f f p\nread_data " + path + "\n");
  const Simulation& a = writer.interpreter().simulation();
  const Simulation& b = reader.interpreter().simulation();
  ASSERT_EQ(b.particles.size(), 21u);
  EXPECT_EQ(b.domain.ntypes, 2);
  EXPECT_TRUE(b.domain.periodic[2]);
  for (std::size_t i = 0; i < a.particles.size(); ++i) {
    const std::size_t j = index_of(b, a.particles.id[i]);
    EXPECT_EQ(a.particles.x[i].x, b.particles.x[j].x);  // %.17g: exact round trip
    EXPECT_EQ(a.particles.radius[i], b.particles.radius[j]);
    EXPECT_EQ(a.particles.v[i].x, b.particles.v[j].x);
    EXPECT_EQ(a.particles.omega[i].z, b.particles.omega[j].z);
    EXPECT_EQ(a.particles.type[i], b.particles.type[j]);
  }
  const std::string bad = temp_path("bad.data");
  std::ofstream(bad) << "title\n\n2 atoms\n1 atom types\n0 1 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\n\nAtoms\n\n"
                        "1 1 0.001 2650 0.5 0.5 0.5\n2 1 0.001 2650 0.5 zero 0.5\n";
  ScriptRunner failing;
  EXPECT_THAT(failing.error_of("read_data " + bad + "\n"),
              HasSubstr(bad + ":12: y must be a number, got 'zero'"));
  std::ofstream(bad) << "title\n\n3 atoms\n1 atom types\n0 1 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\n\nAtoms\n\n"
                        "1 1 0.001 2650 0.5 0.5 0.5\n";
  ScriptRunner truncated;
  EXPECT_THAT(truncated.error_of("read_data " + bad + "\n"), HasSubstr("ends after 1 of 3 atoms"));
  ScriptRunner missing;
  EXPECT_THAT(missing.error_of("read_data /nonexistent.data\n"), HasSubstr("cannot open data file"));
  fs::remove(path);
  fs::remove(bad);
}

TEST(DemFeatures, DumpCustomWritesTheLammpsFormat) {
  const std::string pattern = temp_path("dump_*.txt");
  ScriptRunner runner;
  runner.run(glass_preamble("0 0.01 0 0.01 0 0.01", "f f p", 0.5, 0.5) +
             "create_particles 1 single 0.005 0.005 0.005 diameter constant 0.001\nset atom 1 vy 0.5\n"
             "fix 1 all nve/sphere\ntimestep 1e-6\ndump d all custom 10 " +
             pattern + " id type radius x y vy\nrun 20\n");
  std::ifstream file(temp_path("dump_20.txt"));
  std::stringstream text;
  text << file.rdbuf();
  EXPECT_THAT(text.str(),
              HasSubstr("ITEM: TIMESTEP\n20\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS ff ff pp\n"));
  EXPECT_THAT(text.str(), HasSubstr("ITEM: ATOMS id type radius x y vy\n1 1 0.0005 0.005 0.00501 0.5\n"));
  EXPECT_TRUE(fs::exists(temp_path("dump_0.txt")));
  EXPECT_TRUE(fs::exists(temp_path("dump_10.txt")));
  for (const char* step : {"0", "10", "20"}) fs::remove(temp_path(std::string("dump_") + step + ".txt"));
  EXPECT_THAT(runner.error_of("dump e all custom 10 x.txt id velocity\n"),
              HasSubstr("unknown dump custom field 'velocity'"));
}

TEST(DemFeatures, GroupsAndGroupFunctions) {
  ScriptRunner runner;
  runner.run(
      "region box block 0 1 0 1 0 1\ncreate_box 2 box\n"
      "create_particles 1 single 0.1 0.2 0.3 diameter constant 0.01 density 1000\n"
      "create_particles 2 single 0.5 0.6 0.7 diameter constant 0.02 density 1000\n"
      "create_particles 1 single 0.9 0.2 0.1 diameter constant 0.01 density 1000\n"
      "group small type 1\ngroup first id 1:2\ngroup both intersect small first\n"
      "group rest subtract all first\nregion left block 0 0.4 INF INF INF INF\ngroup west region left\n"
      "set group small vx 2\n");
  auto eval = [&](const std::string& expression) {
    return runner.interpreter().evaluator().evaluate(expression);
  };
  EXPECT_EQ(eval("count(small)"), 2.0);
  EXPECT_EQ(eval("count(both)"), 1.0);
  EXPECT_EQ(eval("count(rest)"), 1.0);
  EXPECT_EQ(eval("count(west)"), 1.0);
  const double m_small = 1000.0 * std::numbers::pi / 6.0 * 1e-6;
  EXPECT_NEAR(eval("mass(small)"), 2.0 * m_small, 1e-15);
  EXPECT_NEAR(eval("xcm(small,x)"), 0.5, 1e-15);
  EXPECT_NEAR(eval("vcm(all,x)"), 2.0 * 2.0 * m_small / eval("mass(all)"), 1e-12);
  EXPECT_EQ(eval("bound(all,zmax)"), 0.7);
  EXPECT_EQ(eval("bound(small,xmin)"), 0.1);
  EXPECT_THAT(runner.error_of("print $(count(nosuch))\n"), HasSubstr("unknown group 'nosuch'"));
  EXPECT_THAT(runner.error_of("print $(bound(all,wmax))\n"), HasSubstr("bound() takes xmin"));
  runner.run("group small delete\n");
  EXPECT_THAT(runner.error_of("print $(count(small))\n"), HasSubstr("unknown group 'small'"));
}

TEST(DemFeatures, HistorySurvivesDeletingOtherParticles) {
  // Two pairs in sliding contact; deleting an unrelated particle between runs reorders memory.
  auto run = [](bool delete_one) {
    ScriptRunner runner;
    std::string script =
        glass_preamble("0 0.02 0 0.02 0 0.02", "f f f", 0.9, 0.5) +
        "create_particles 1 single 0.015 0.01 0.01 diameter constant 0.001\n"
        "create_particles 1 single 0.005 0.01 0.01 diameter constant 0.001\n"
        "create_particles 1 single 0.005999 0.01 0.01 diameter constant 0.001\n"
        "set atom 2 vy 0.05\nset atom 3 vy -0.05\nfix 1 all nve/sphere\ntimestep 1e-7\nrun 300\n";
    // Both variants change the state, so both recompute the forces before the second run;
    // only the first moves particles 2 and 3 in memory.
    script += "group gone id 1\n";
    script += delete_one ? "delete_particles group gone\n" : "set group gone vx 0\n";
    script += "run 300\n";
    runner.run(script);
    const Simulation& sim = runner.interpreter().simulation();
    return sim.particles.omega[index_of(sim, 2)].z;
  };
  const double kept = run(false), deleted = run(true);
  EXPECT_NE(kept, 0.0);
  EXPECT_EQ(kept, deleted);
}

}  // namespace
}  // namespace talus

namespace talus {
namespace {

// A run split in pieces gives the same state to the last bit as one run: forces are kept
// between runs, sums follow global ids, and positions wrap every step, so neither the
// rebuild at each run start nor the spatial sort changes anything.
TEST(DemFeatures, SplitRunsAreBitwiseIdenticalToOneRun) {
  auto final_state = [](const std::string& runs) {
    ScriptRunner runner;
    runner.run(testing::glass_preamble("0 0.008 0 0.012 0 0.004", "f f p", 0.5, 0.5) +
               "create_particles 1 random 60 11 box diameter gaussian 0.001 0.0001 density 2650\n"
               "fix g all gravity 9.81 vector 0 -1 0\nfix floor all wall/gran yplane 0 type 1\n"
               "fix left all wall/gran xplane 0 type 1\nfix right all wall/gran xplane 0.008 type 1\n"
               "fix 1 all nve/sphere\ntimestep 1e-6\n" +
               runs);
    const Simulation& sim = runner.interpreter().simulation();
    std::vector<double> state;
    for (long long id = 1; id <= 60; ++id) {
      const std::size_t i = index_of(sim, id);
      for (int d = 0; d < 3; ++d) state.push_back(sim.particles.x[i][d]);
      for (int d = 0; d < 3; ++d) state.push_back(sim.particles.omega[i][d]);
    }
    return state;
  };
  const auto whole = final_state("run 30000\n");
  const auto split = final_state("run 7000\nrun 11000\nrun 25000 upto\nrun 30000 upto\n");
  ASSERT_EQ(whole.size(), split.size());
  EXPECT_TRUE(whole == split);
}

}  // namespace
}  // namespace talus
