// ParaView opens a dump vtk collection: pvpython (../shared/tools/pvpython, ParaView unpacked
// beside VTK 9.1) reads the .pvd, finds every time step, the particles and their arrays, and
// renders a PNG (under xvfb-run when there is no display). Skipped, with the reason, where the
// wrapper is not there or cannot run, or there is neither a display nor xvfb-run.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <regex>

#include "support/dem_fixture.h"
#include "support/shell.h"

namespace talus {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

/// The pvpython command line (with xvfb-run when there is no display), or the reason it cannot run.
struct PvPython {
  std::string command;
  std::string skip_reason;
};

PvPython find_pvpython() {
  const fs::path pvpython = fs::path(TALUS_SOURCE_DIR) / ".." / "shared" / "tools" / "pvpython";
  if (!fs::exists(pvpython)) return {"", "no ParaView wrapper at " + pvpython.string()};
  const auto setup = testing::run_command("PVPYTHON_SETUP_ONLY=1 " + pvpython.string());
  if (setup.status != 0) return {"", "ParaView could not be prepared (" + setup.output + ")"};
  // Rendering needs an X display: the test's own (xvfb-run, from Debian's xvfb) when none is set.
  if (std::getenv("DISPLAY") != nullptr) return {pvpython.string(), ""};
  if (testing::run_command("command -v xvfb-run").status != 0)
    return {"", "no X display and no xvfb-run (Debian package xvfb)"};
  return {"xvfb-run -a " + pvpython.string(), ""};
}

/// Runs a pvpython command, retrying when a virtual X server failed to come up (seen under
/// heavy load), which is not the files' fault.
testing::CommandResult run_pvpython(const std::string& command) {
  auto result = testing::run_command(command);
  for (int attempt = 0; attempt < 2 && result.status != 0 &&
                        result.output.find("bad X server connection") != std::string::npos;
       ++attempt)
    result = testing::run_command(command);
  return result;
}

TEST(ParaView, OpensTheCollectionAndRendersIt) {
  const PvPython pvpython = find_pvpython();
  if (pvpython.command.empty()) GTEST_SKIP() << pvpython.skip_reason << ": ParaView check skipped";
  const fs::path dir = fs::temp_directory_path() / ("talus_paraview_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::string script = testing::glass_preamble("0 0.01 0 0.01 0 0.004", "f f p", 0.5, 0.5);
  for (int k = 0; k < 8; ++k)
    script += "create_particles 1 single " + std::to_string(0.001 + 0.00105 * k) +
              " 0.002 0.002 diameter constant 0.001 density 2650\n";
  script +=
      "set group all vx 0.05\nfix g all gravity 9.81 vector 0 -1 0\nfix floor all wall/gran yplane 0 type 1\n"
      "fix move all nve/sphere\ntimestep 1e-6\ndump v all vtk 100 " +
      (dir / "grains_*.vtp").string() + "\nrun 400\n";
  testing::ScriptRunner runner;
  runner.run(script);

  const fs::path png = dir / "grains.png";
  const auto result =
      run_pvpython(pvpython.command + " " + TALUS_SOURCE_DIR + "/tests/output/pvpython/check_collection.py " +
                   (dir / "grains.pvd").string() + " " + png.string());
  ASSERT_EQ(result.status, 0) << result.output;
  std::smatch match;
  ASSERT_TRUE(std::regex_search(result.output, match, std::regex(R"(TIMESTEPS (\d+) ([^\n]+))")))
      << result.output;
  EXPECT_EQ(std::stoi(match[1]), 5);
  EXPECT_THAT(match[2].str(), HasSubstr("0.0004"));  // the last time, 400 steps of 1e-6 s
  EXPECT_THAT(result.output, HasSubstr("POINTS 8"));
  EXPECT_THAT(result.output, HasSubstr("ARRAYS diameter,force,id,omega,type,velocity"));
  ASSERT_TRUE(std::regex_search(result.output, match, std::regex(R"(SPEED (\S+) (\S+))"))) << result.output;
  EXPECT_GT(std::stod(match[2]), 0.04);  // the grains move at about 0.05 m/s
  ASSERT_TRUE(fs::exists(png));
  EXPECT_GT(fs::file_size(png), 2000u);  // a rendered image, not an empty file
  fs::remove_all(dir);
}

// The fluid of an underwater run, as ParaView sees it: the fluid collection's time steps, its
// 24 cells and five arrays, water set moving by a falling grain, hydrostatic pressure, and a
// rendered slice with arrows.
TEST(ParaView, OpensTheFluidCollectionAndRendersASlice) {
  const PvPython pvpython = find_pvpython();
  if (pvpython.command.empty()) GTEST_SKIP() << pvpython.skip_reason << ": ParaView check skipped";
  const fs::path dir = fs::temp_directory_path() / ("talus_paraview_fluid_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  testing::ScriptRunner runner;
  runner.run(
      "atom_style sphere\nboundary p f f\nregion box block 0 0.004 0 0.006 0 0.008\ncreate_box 1 box\n"
      "create_particles 1 single 0.002 0.003 0.006 diameter constant 0.001 density 2650\n"
      "fix g all gravity 9.81 vector 0 0 -1\nfix move all nve/sphere\ntimestep 1e-5\nthermo 0\n"
      "fluid_grid uniform cell 0.002\nfix cfd all fluid/couple\ndump d all vtk 100 " +
      (dir / "tank_*.vtp").string() + "\nrun 300\n");
  const fs::path png = dir / "fluid.png";
  const auto result =
      run_pvpython(pvpython.command + " " + TALUS_SOURCE_DIR + "/tests/output/pvpython/check_fluid.py " +
                   (dir / "tank_fluid.pvd").string() + " " + png.string());
  ASSERT_EQ(result.status, 0) << result.output;
  std::smatch match;
  ASSERT_TRUE(std::regex_search(result.output, match, std::regex(R"(TIMESTEPS (\d+) ([^\n]+))")))
      << result.output;
  EXPECT_EQ(std::stoi(match[1]), 4);
  EXPECT_THAT(match[2].str(), HasSubstr("0.003"));  // the last time, 300 steps of 1e-5 s
  EXPECT_THAT(result.output, HasSubstr("CELLS 24"));
  EXPECT_THAT(result.output, HasSubstr("ARRAYS exchange,particle_velocity,pressure,velocity,void_fraction"));
  ASSERT_TRUE(std::regex_search(result.output, match, std::regex(R"(SPEED (\S+) (\S+))"))) << result.output;
  EXPECT_GT(std::stod(match[2]), 1e-5);  // the grain drags the water
  ASSERT_TRUE(std::regex_search(result.output, match, std::regex(R"(PRESSURE (\S+) (\S+))")))
      << result.output;
  // Cell centres at depths 1 to 7 mm: rho g depth from 9.81 to 68.7 Pa, plus the small dynamic part.
  EXPECT_NEAR(std::stod(match[1]), 9.81, 0.5);
  EXPECT_NEAR(std::stod(match[2]), 68.67, 0.5);
  ASSERT_TRUE(fs::exists(png));
  EXPECT_GT(fs::file_size(png), 2000u);
  // tools/render_snapshot.py draws the grains by speed with the fluid's arrows.
  const fs::path snapshot = dir / "snapshot.png";
  const auto rendered =
      run_pvpython(pvpython.command + " " + TALUS_SOURCE_DIR + "/tools/render_snapshot.py " +
                   (dir / "tank_300.vtp").string() + " " + (dir / "tank_fluid_300.vti").string() + " " +
                   snapshot.string() + " --width 600");
  ASSERT_EQ(rendered.status, 0) << rendered.output;
  EXPECT_THAT(rendered.output, HasSubstr("PNG " + snapshot.string()));
  ASSERT_TRUE(fs::exists(snapshot));
  EXPECT_GT(fs::file_size(snapshot), 2000u);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace talus
