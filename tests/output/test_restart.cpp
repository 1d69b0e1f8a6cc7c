// Restart files: a run stopped at step K and continued from its restart file ends in the same
// state to the last bit as the uninterrupted run (particles, forces, contact and wall history,
// compute averages); corrupt, truncated and wrong-version files give clear errors; `restart N`
// keeps the last two files.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "support/files.h"
#include "support/script_runner.h"

namespace talus {
namespace {

using ::testing::HasSubstr;
using testing::ScriptRunner;
namespace fs = std::filesystem;

// What both scripts define after the particles exist (or were read back): the contact law,
// walls, gravity, integrator, diagnostics.
const std::string kDefinitions =
    "material * youngs 5e9 poisson 0.24\ncontact * * restitution 0.5 friction 0.5\n"
    "pair_style hertz/history\nneighbor 0.0002 bin\ntimestep 1e-6\nthermo 0\n"
    "group base type 2\nfix glue base freeze\nfix g all gravity 9.81 vector 0 -1 0\n"
    "fix back all wall/gran xplane 0 type 1\nfix move all nve/sphere\n";

// A close-packed column of grains on a frozen lattice base, collapsing away from a back wall.
std::string pile_script() {
  return "units si\natom_style sphere\nboundary f f p\nregion box block 0 0.02 0 0.03 0 0.004\n"
         "create_box 2 box\nregion base block 0 0.02 0 0.001 0 0.004\n"
         "create_particles 2 lattice base diameter constant 0.001 density 2650\n"
         "region column block 0 0.006 0.001 0.011 0 0.004\n"
         "create_particles 1 lattice column diameter constant 0.001 density 2650\n" +
         kDefinitions +
         "compute e all energy base 0.001\ncompute f all front base 0.001 every 10 initial 0.006 0.01\n";
}

std::string final_output(const fs::path& dir, const std::string& name) {
  return "write_data " + (dir / (name + ".data")).string() + "\ndump s all custom 1 " +
         (dir / (name + ".dump")).string() +
         " id x y z vx vy vz omegax omegay omegaz fx fy fz tqx tqy tqz\ndump_modify s precision 17\nrun 0\n"
         "print \"DIAG $(c_e[epsx]:%.17g) $(c_e[ekxp_max]:%.17g) $(c_f[xf]:%.17g) $(c_f[uf]:%.17g)\"\n";
}

TEST(Restart, ContinuedRunMatchesTheUninterruptedOneToTheLastBit) {
  const fs::path dir = testing::fresh_dir("restart_exact");
  const std::string restart = (dir / "pile.restart").string();
  ScriptRunner whole;
  const std::string out_a = whole.run(pile_script() + "run 3000\nwrite_restart " + restart + "\nrun 3000\n" +
                                      final_output(dir, "a"));
  ScriptRunner continued;
  const std::string out_b =
      continued.run("units si\natom_style sphere\nread_restart " + restart + "\n" + kDefinitions +
                    "compute e all energy base 0.001\n"
                    "compute f all front base 0.001 every 10 initial 0.006 0.01\n"
                    "run 3000\n" +
                    final_output(dir, "b"));
  EXPECT_THAT(out_b, HasSubstr("Read restart file"));
  EXPECT_GT(continued.interpreter().simulation().neighbors.touching_count(), 100u);  // a packed pile
  EXPECT_EQ(continued.interpreter().simulation().step, 6000);
  const std::string data_a = testing::slurp(dir / "a.data"), data_b = testing::slurp(dir / "b.data");
  EXPECT_GT(data_a.size(), 5000u);
  EXPECT_TRUE(data_a == data_b) << "write_data differs";
  EXPECT_TRUE(testing::slurp(dir / "a.dump") == testing::slurp(dir / "b.dump"))
      << "positions, spins, forces or torques differ";
  const auto diag = [](const std::string& out) { return out.substr(out.rfind("DIAG")); };
  EXPECT_EQ(diag(out_a), diag(out_b));
  fs::remove_all(dir);
}

// A periodic restart file written in the middle of a run: continuing from it repeats the rest of
// the run exactly, particle by particle.
TEST(Restart, MidRunFileContinuesExactly) {
  const fs::path dir = testing::fresh_dir("restart_midrun");
  const std::string pattern = (dir / "pile.*.restart").string();
  ScriptRunner whole;
  const std::string out_a = whole.run(pile_script() + "restart 1700 " + pattern + "\nrun 3400\n" +
                                      final_output(dir, "a") + "print \"KE $(ke:%.17g)\"\n");
  ASSERT_TRUE(fs::exists(dir / "pile.1700.restart"));
  ScriptRunner continued;
  const std::string out_b = continued.run("units si\natom_style sphere\nread_restart " +
                                          (dir / "pile.1700.restart").string() + "\n" + kDefinitions +
                                          "compute e all energy base 0.001\ncompute f all front base 0.001 "
                                          "every 10 initial 0.006 0.01\nrun 1700\n" +
                                          final_output(dir, "b") + "print \"KE $(ke:%.17g)\"\n");
  // The continued run builds its neighbour list (and so may sort the particles in memory) at other
  // steps than the uninterrupted one: the states are compared particle by particle, by id.
  const auto by_id = [](const std::string& text) {
    std::vector<std::string> lines;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    std::sort(lines.begin(), lines.end());
    return lines;
  };
  const std::string dump_a = testing::slurp(dir / "a.dump");
  EXPECT_GT(dump_a.size(), 20000u);
  EXPECT_TRUE(by_id(dump_a) == by_id(testing::slurp(dir / "b.dump")))
      << "positions, spins, forces or torques differ";
  EXPECT_TRUE(by_id(testing::slurp(dir / "a.data")) == by_id(testing::slurp(dir / "b.data")));
  // Sums over particles in memory order (kinetic energy, compute energy) agree to rounding.
  std::smatch ma, mb;
  const std::regex numbers(R"(DIAG (\S+) (\S+) (\S+) (\S+)\nKE (\S+))");
  ASSERT_TRUE(std::regex_search(out_a, ma, numbers)) << out_a;
  ASSERT_TRUE(std::regex_search(out_b, mb, numbers)) << out_b;
  for (int k = 1; k <= 5; ++k)
    EXPECT_NEAR(std::stod(ma[k]), std::stod(mb[k]), 1e-12 * std::fabs(std::stod(ma[k])) + 1e-300) << k;
  fs::remove_all(dir);
}

// fix ave/time continues its windows from the restart file, and a dump vtk defined again keeps
// the earlier files in its ParaView collection.
TEST(Restart, AveragesAndCollectionContinue) {
  const fs::path dir = testing::fresh_dir("restart_series");
  const std::string restart = (dir / "pile.restart").string();
  const std::string outputs = "variable k equal ke\nfix a all ave/time 10 10 100 v_k file " +
                              (dir / "FILE").string() + "\ndump v all vtk 500 " +
                              (dir / "vtk_*.vtp").string() + "\n";
  auto with_file = [&](std::string text, const std::string& name) {
    text.replace(text.find("FILE"), 4, name);
    return text;
  };
  ScriptRunner whole;
  whole.run(pile_script() + with_file(outputs, "a.csv") + "run 1050\nwrite_restart " + restart +
            "\nrun 950\n");
  ScriptRunner continued;
  continued.run(
      "units si\natom_style sphere\nread_restart " + restart + "\n" + kDefinitions +
      "compute e all energy base 0.001\ncompute f all front base 0.001 every 10 initial 0.006 0.01\n" +
      with_file(outputs, "b.csv") + "run 950\n");
  std::vector<std::string> a, b;
  {
    std::istringstream in(testing::slurp(dir / "a.csv"));
    for (std::string line; std::getline(in, line);) a.push_back(line);
  }
  {
    std::istringstream in(testing::slurp(dir / "b.csv"));
    for (std::string line; std::getline(in, line);) b.push_back(line);
  }
  ASSERT_EQ(a.size(), 21u);  // header, steps 100 to 2000 (the first whole window ends at 100)
  ASSERT_EQ(b.size(), 11u);  // header, steps 1100 to 2000
  for (std::size_t k = 1; k < b.size(); ++k) {
    const auto cells_a = a[k + 10].substr(0, a[k + 10].find(',')), cells_b = b[k].substr(0, b[k].find(','));
    EXPECT_EQ(cells_a, cells_b);
    EXPECT_NEAR(std::stod(a[k + 10].substr(a[k + 10].rfind(',') + 1)),
                std::stod(b[k].substr(b[k].rfind(',') + 1)),
                1e-12 * std::fabs(std::stod(b[k].substr(b[k].rfind(',') + 1))));
  }
  const std::string pvd = testing::slurp(dir / "vtk.pvd");
  for (int step : {0, 500, 1000, 1500, 2000})
    EXPECT_NE(pvd.find("vtk_" + std::to_string(step) + ".vtp"), std::string::npos) << step << "\n" << pvd;
  fs::remove_all(dir);
}

// A restart written between two runs, with commands in between that change nothing, and one
// read into a script that changes the particles afterwards: the forces are recomputed then.
TEST(Restart, ChangedParticlesAfterReadRecomputeForces) {
  const fs::path dir = testing::fresh_dir("restart_changed");
  const std::string restart = (dir / "pile.restart").string();
  ScriptRunner first;
  first.run(pile_script() + "run 500\nwrite_restart " + restart + "\n");
  ScriptRunner second;
  second.run("units si\natom_style sphere\nread_restart " + restart + "\n" + kDefinitions +
             "set atom 200 vx 0.01\nrun 0\n");
  EXPECT_FALSE(second.interpreter().simulation().have_restored_forces);
  fs::remove_all(dir);
}

// A wall reports the force of the saved step until the continued run computes its own.
TEST(Restart, WallForceIsThatOfTheSavedStep) {
  const fs::path dir = testing::fresh_dir("restart_wall");
  const std::string restart = (dir / "pile.restart").string();
  ScriptRunner first;
  first.run(pile_script() + "run 500\nwrite_restart " + restart + "\n");
  const double saved = first.interpreter().evaluator().evaluate("f_back");
  EXPECT_GT(saved, 0.0);
  ScriptRunner second;
  second.run("units si\natom_style sphere\nread_restart " + restart + "\n" + kDefinitions);
  EXPECT_EQ(second.interpreter().evaluator().evaluate("f_back"), saved);
  fs::remove_all(dir);
}

TEST(Restart, BadFilesGiveClearErrors) {
  const fs::path dir = testing::fresh_dir("restart_bad");
  const std::string good = (dir / "good.restart").string();
  ScriptRunner writer;
  writer.run(pile_script() + "run 10\nwrite_restart " + good + "\n");
  const std::string bytes = testing::slurp(good);
  auto write = [&](const std::string& name, const std::string& content) {
    std::ofstream(dir / name, std::ios::binary) << content;
    return (dir / name).string();
  };
  const std::string truncated = write("truncated", bytes.substr(0, bytes.size() / 2));
  std::string flipped_bytes = bytes;
  flipped_bytes[bytes.size() / 2] ^= 0x40;
  const std::string flipped = write("flipped", flipped_bytes);
  std::string version_bytes = bytes;
  version_bytes[8] = 7;
  const std::string version = write("version", version_bytes);
  const std::string text = write("text", "ITEM: TIMESTEP\n0\n");
  const std::string header_only = write("header", bytes.substr(0, 20));
  auto error = [](const std::string& path) {
    ScriptRunner reader;
    return reader.error_of("units si\natom_style sphere\nread_restart " + path + "\n");
  };
  EXPECT_THAT(error(truncated), HasSubstr("is truncated or corrupt (size mismatch)"));
  EXPECT_THAT(error(flipped), HasSubstr("is corrupt (checksum mismatch)"));
  EXPECT_THAT(error(version), HasSubstr("has format version 7; this Talus reads version 2"));
  EXPECT_THAT(error(text), HasSubstr("is not a Talus restart file"));
  EXPECT_THAT(error(header_only), HasSubstr("is truncated or corrupt"));
  EXPECT_THAT(error((dir / "missing").string()), HasSubstr("cannot open the restart file"));
  EXPECT_THAT(writer.error_of("read_restart " + good + "\n"), HasSubstr("needs a script without a box"));
  // A failed read leaves no box behind: the script can go on and read a good file.
  ScriptRunner reader;
  reader.error_of("read_restart " + truncated + "\n");
  EXPECT_FALSE(reader.interpreter().simulation().domain.created);
  reader.run("read_restart " + good + "\n");
  EXPECT_EQ(reader.interpreter().simulation().step, 10);
  fs::remove_all(dir);
}

// restart 100 FILE.*: files at steps 100..500, the last two kept; no temporary file is left.
TEST(Restart, PeriodicFilesKeepTheLastTwo) {
  const fs::path dir = testing::fresh_dir("restart_periodic");
  ScriptRunner runner;
  runner.run(pile_script() + "restart 100 " + (dir / "pile.*.restart").string() + "\nrun 500\n");
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"pile.400.restart", "pile.500.restart"}));
  ScriptRunner reader;
  reader.run("read_restart " + (dir / "pile.500.restart").string() + "\n");
  EXPECT_EQ(reader.interpreter().simulation().step, 500);
  EXPECT_THAT(runner.error_of("restart 100\n"), HasSubstr("restart file name"));
  runner.run("restart 0\nrun 200\n");  // off: nothing more is written
  EXPECT_FALSE(fs::exists(dir / "pile.600.restart"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace talus
