// A run killed with SIGTERM (and one with SIGINT) stops between steps with an error naming the
// signal and the step, writes a final restart, and leaves its VTK files, .pvd and restart valid.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>
#include <vtkNew.h>
#include <vtkPolyData.h>
#include <vtkXMLPolyDataReader.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "support/files.h"
#include "support/script_runner.h"
#include "support/shell.h"

namespace talus {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

void kill_a_run(const std::string& signal) {
  const fs::path dir =
      fs::temp_directory_path() / ("talus_kill_" + std::to_string(::getpid()) + "_" + signal);
  fs::remove_all(dir);
  fs::create_directories(dir / "vtk");
  std::ofstream(dir / "in.long")
      << "units si\natom_style sphere\nboundary f f p\nregion box block 0 0.02 0 0.03 0 0.004\n"
         "create_box 2 box\nregion base block 0 0.02 0 0.001 0 0.004\n"
         "create_particles 2 lattice base diameter constant 0.001 density 2650\n"
         "region column block 0 0.006 0.001 0.011 0 0.004\n"
         "create_particles 1 lattice column diameter constant 0.001 density 2650\n"
         "material * youngs 5e9 poisson 0.24\ncontact * * restitution 0.5 friction 0.5\n"
         "pair_style hertz/history\nneighbor 0.0002 bin\ntimestep 1e-6\nthermo 1000\n"
         "group base type 2\nfix glue base freeze\nfix g all gravity 9.81 vector 0 -1 0\n"
         "fix back all wall/gran xplane 0 type 1\nfix front all wall/gran xplane 0.02 type 1\n"
         "fix move all nve/sphere\n"
         "dump v all vtk 200 vtk/grains_*.vtp\nrestart 500 long.*.restart\nrun 100000000\n";
  // Start the run, wait until it has written some output, then send the signal.
  const std::string command =
      "cd " + dir.string() + " && (timeout 300 " + TALUS_BINARY +
      " -in in.long -log log.long > screen.txt 2>&1 & pid=$!; "
      "for k in $(seq 1 600); do [ -e vtk/grains_1000.vtp ] && break; sleep 0.05; done; "
      "kill -" +
      signal + " $pid; wait $pid; echo \"exit=$?\")";
  const auto result = testing::run_command(command);
  std::smatch exit_code;
  ASSERT_TRUE(std::regex_search(result.output, exit_code, std::regex(R"(exit=(\d+))"))) << result.output;
  EXPECT_NE(std::stoi(exit_code[1]), 0);
  const std::string screen = testing::slurp(dir / "screen.txt");
  std::smatch stop;
  ASSERT_TRUE(std::regex_search(screen, stop,
                                std::regex("ERROR: in.long:\\d+: run: interrupted by SIG" + signal +
                                           " at step (\\d+); final restart file (\\S+)")))
      << screen;
  const long long step = std::stoll(stop[1]);
  EXPECT_GE(step, 1000);
  EXPECT_THAT(testing::slurp(dir / "log.long"), HasSubstr("interrupted by SIG" + signal));
  // The final restart reads back at the step of the stop.
  testing::ScriptRunner reader;
  reader.run("read_restart " + (dir / stop[2].str()).string() + "\n");
  EXPECT_EQ(reader.interpreter().simulation().step, step);
  EXPECT_GT(reader.interpreter().simulation().particles.size(), 200u);
  // Every file the collection lists exists and reads with VTK; the last is the latest dump.
  const std::string pvd = testing::slurp(dir / "vtk" / "grains.pvd");
  const std::regex entry(R"re(file="([^"]+)")re");
  std::string last;
  int files = 0;
  for (auto it = std::sregex_iterator(pvd.begin(), pvd.end(), entry); it != std::sregex_iterator(); ++it) {
    last = (*it)[1];
    ++files;
    vtkNew<vtkXMLPolyDataReader> vtp;
    vtp->SetFileName((dir / "vtk" / last).c_str());
    vtp->Update();
    EXPECT_EQ(vtp->GetErrorCode(), 0u) << last;
    EXPECT_GT(vtp->GetOutput()->GetNumberOfPoints(), 200) << last;
  }
  EXPECT_GE(files, 6);
  EXPECT_EQ(last, "grains_" + std::to_string(step / 200 * 200) + ".vtp");
  for (const auto& file : fs::directory_iterator(dir / "vtk"))
    EXPECT_NE(file.path().extension(), ".tmp") << file.path();
  fs::remove_all(dir);
}

TEST(Interrupt, SigtermStopsWithValidOutputs) {
  kill_a_run("TERM");
}
TEST(Interrupt, SigintStopsWithValidOutputs) {
  kill_a_run("INT");
}

}  // namespace
}  // namespace talus
