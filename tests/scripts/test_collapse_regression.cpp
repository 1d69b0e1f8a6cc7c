// Regression: a small dry collapse (a = 1, ~400 grains) keeps its outcome, and gives the same
// result to the last bit with one and with two threads.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

std::string run_case(int threads, const std::string& out) {
  const std::string command = std::string("cd ") + TALUS_SOURCE_DIR + "/tests/scripts/data && OMP_NUM_THREADS=" +
                              std::to_string(threads) + " " + TALUS_BINARY +
                              " -in in.small_collapse -log none -var out " + out + " 2>&1";
  std::string output;
  FILE* pipe = ::popen(command.c_str(), "r");
  char buffer[4096];
  std::size_t count = 0;
  while ((count = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) output.append(buffer, count);
  EXPECT_EQ(::pclose(pipe), 0) << output;
  return output;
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
  ASSERT_TRUE(std::regex_search(output, match, std::regex(R"(RESULT grains=(\d+) xcm=(\S+) front=(\S+) runout=(\S+))")))
      << output;
  // Stored values from the first run of this case (Talus 0.1.0). The grain count is exact (the
  // random stream is portable); the centre of mass within 2 %; the front, which a single
  // rolling grain can move, within 10 %. The paper's Eq. (1) gives 1.29 for a wider column
  // (W = 10 d, l_i = 20 d); this 4 d wide, 10 d long column runs further.
  EXPECT_EQ(std::stoi(match[1]), 392);
  EXPECT_NEAR(std::stod(match[2]), 7.788317e-03, 0.02 * 7.788317e-03);
  EXPECT_NEAR(std::stod(match[3]), 2.913569e-02, 0.10 * 2.913569e-02);
  run_case(2, two);
  const std::string a = slurp(one), b = slurp(two);
  EXPECT_GT(a.size(), 10000u);
  EXPECT_TRUE(a == b) << "one and two threads gave different final states";
  fs::remove_all(dir);
}

}  // namespace
