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

TEST(ParaView, OpensTheCollectionAndRendersIt) {
  const fs::path pvpython = fs::path(TALUS_SOURCE_DIR) / ".." / "shared" / "tools" / "pvpython";
  if (!fs::exists(pvpython))
    GTEST_SKIP() << "no ParaView wrapper at " << pvpython << ": ParaView check skipped";
  const auto setup = testing::run_command("PVPYTHON_SETUP_ONLY=1 " + pvpython.string());
  if (setup.status != 0)
    GTEST_SKIP() << "ParaView could not be prepared (" << setup.output << "): ParaView check skipped";

  // Rendering needs an X display: the test's own (xvfb-run, from Debian's xvfb) when none is set.
  std::string display_prefix;
  if (std::getenv("DISPLAY") == nullptr) {
    if (testing::run_command("command -v xvfb-run").status != 0)
      GTEST_SKIP() << "no X display and no xvfb-run (Debian package xvfb): ParaView check skipped";
    display_prefix = "xvfb-run -a ";
  }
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
  const std::string command = display_prefix + pvpython.string() + " " + TALUS_SOURCE_DIR +
                              "/tests/output/pvpython/check_collection.py " + (dir / "grains.pvd").string() +
                              " " + png.string();
  // A virtual X server that failed to come up (seen under heavy load) is retried, not blamed on
  // the files.
  auto result = testing::run_command(command);
  for (int attempt = 0; attempt < 2 && result.status != 0 && !display_prefix.empty() &&
                        result.output.find("bad X server connection") != std::string::npos;
       ++attempt)
    result = testing::run_command(command);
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

}  // namespace
}  // namespace talus
