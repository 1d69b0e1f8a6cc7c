// Regression: a small dry collapse (a = 1, ~400 grains) keeps its outcome and its energy budget,
// and gives the same result to the last bit with one and with two threads.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "support/shell.h"

namespace {

namespace fs = std::filesystem;

std::string run_case(int threads, const std::string& out) {
  const auto result =
      talus::testing::run_command(std::string("cd ") + TALUS_SOURCE_DIR +
                                  "/tests/scripts/data && OMP_NUM_THREADS=" + std::to_string(threads) + " " +
                                  TALUS_BINARY + " -in in.small_collapse -log none -var out " + out);
  EXPECT_EQ(result.status, 0) << result.output;
  return result.output;
}

std::string slurp(const std::string& path) {
  std::ifstream stream(path);
  std::stringstream text;
  text << stream.rdbuf();
  return text.str();
}

TEST(CollapseRegression, RunoutAndBitwiseThreadIndependence) {
  const fs::path dir = fs::temp_directory_path() / ("talus_regression_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string one = (dir / "one.data").string(), two = (dir / "two.data").string();
  const std::string output = run_case(1, one);
  std::smatch match;
  ASSERT_TRUE(std::regex_search(output, match,
                                std::regex(R"(RESULT grains=(\d+) xcm=(\S+) front=(\S+) runout=(\S+))")))
      << output;
  // Stored values for this case (Talus 0.1.0). The grain count is exact (the random stream is
  // portable). The flow is chaotic: over four packing seeds the centre of mass varied by 3 %
  // and the 95th-percentile front by 3 %, while the farthest grain moved by 8 %, so the test
  // checks the centre of mass within 5 % and the 95th-percentile front within 6 %.
  EXPECT_EQ(std::stoi(match[1]), 392);
  EXPECT_NEAR(std::stod(match[2]), 7.636428e-03, 0.05 * 7.636428e-03);
  // The diagnostics of the same run (compute energy, deposit, front), against the paper where it
  // gives a value for a = 1 and against the stored values otherwise. Over three packing seeds
  // (99, 7, 123): dE_p/E_0 0.406 to 0.442, eps_x 0.020 to 0.024, deposit runout 1.20 to 1.50,
  // h_f/l_i 0.69 to 0.80.
  std::smatch diagnostics;
  ASSERT_TRUE(std::regex_search(
      output, diagnostics,
      std::regex(R"(DIAGNOSTICS dep=(\S+) ekx=(\S+) eky=(\S+) ed=(\S+) epsx=(\S+) runout=(\S+) hf=(\S+))")))
      << output;
  const double released = std::stod(diagnostics[1]), dissipated = std::stod(diagnostics[4]);
  EXPECT_NEAR(released, 0.40, 0.06);           // Jing et al. Sec. V B: a = 1 releases about 40 % of E_0
  EXPECT_LT(std::stod(diagnostics[2]), 0.10);  // kinetic peaks under 10 % of E_0 (Fig. 11)
  EXPECT_LT(std::stod(diagnostics[3]), 0.10);
  EXPECT_GT(dissipated, 0.0);  // at rest nearly all the released energy is dissipated
  EXPECT_NEAR(dissipated, released, 0.01);
  EXPECT_NEAR(std::stod(diagnostics[5]), 0.02251, 0.2 * 0.02251);
  EXPECT_NEAR(std::stod(diagnostics[6]), 1.4695, 0.25 * 1.4695);
  EXPECT_NEAR(std::stod(diagnostics[7]), 0.81, 0.15 * 0.81);  // Eq. (2): h_f/l_i = 0.81 a^0.33
  std::vector<double> x;
  std::istringstream data(slurp(one));
  std::string line, section;
  while (std::getline(data, line)) {
    if (line.rfind("Atoms", 0) == 0 || line.rfind("Velocities", 0) == 0) {
      section = line.substr(0, line.find_first_of(" #"));
      continue;
    }
    std::istringstream words(line);
    std::size_t count = 0;
    for (std::string word; words >> word;) ++count;
    if (section != "Atoms" || count != 7) continue;
    std::istringstream numbers(line);
    double id, type, diameter, density, px;
    numbers >> id >> type >> diameter >> density >> px;
    if (type == 1.0) x.push_back(px);
  }
  ASSERT_EQ(x.size(), 392u);
  std::sort(x.begin(), x.end());
  const double p95 = x[static_cast<std::size_t>(0.95 * (x.size() - 1))];
  EXPECT_NEAR(p95, 0.01815, 0.06 * 0.01815);
  run_case(2, two);
  const std::string a = slurp(one), b = slurp(two);
  EXPECT_GT(a.size(), 10000u);
  EXPECT_TRUE(a == b) << "one and two threads gave different final states";
  fs::remove_all(dir);
}

}  // namespace
