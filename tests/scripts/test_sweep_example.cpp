// Whole-script test: the interpreter example sweeps the aspect ratio the LAMMPS way (index
// variable, label, clear, next, jump SELF) and prints the Eq. (1) runout of Jing et al. (2018).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <regex>
#include <string>

#include "support/shell.h"

namespace {

std::string run(const std::string& arguments) {
  const auto result =
      talus::testing::run_command(std::string("cd ") + TALUS_SOURCE_DIR + "/examples/interpreter && " +
                                  TALUS_BINARY + " -log none " + arguments);
  EXPECT_EQ(result.status, 0) << result.output;
  return result.output;
}

TEST(SweepExample, PrintsOneLinePerAspectRatioWithTheEq1Runout) {
  const std::string output = run("-in in.sweep");
  const std::regex line(
      R"(a = ([0-9.]+): h_i = ([0-9.]+) mm, sqrt\(h_i/g\) = ([0-9.]+) ms, Eq. 1 runout = ([0-9.]+))");
  std::vector<double> aspect, height, runout;
  for (std::sregex_iterator it(output.begin(), output.end(), line), end; it != end; ++it) {
    aspect.push_back(std::stod((*it)[1]));
    height.push_back(std::stod((*it)[2]));
    runout.push_back(std::stod((*it)[4]));
  }
  ASSERT_EQ(aspect, (std::vector<double>{0.5, 1, 2, 4})) << output;
  for (std::size_t i = 0; i < aspect.size(); ++i) {
    EXPECT_NEAR(height[i], aspect[i] * 20.0, 0.05);  // h_i = a * 20 d, d = 1 mm
    const double expected =
        aspect[i] < 2.5 ? 1.29 * std::pow(aspect[i], 1.28) : 1.8 * std::pow(aspect[i], 0.92);
    EXPECT_NEAR(runout[i], expected, 5e-4);  // printed with 3 decimals
  }
  EXPECT_THAT(output, ::testing::HasSubstr("sweep done"));
}

TEST(SweepExample, CommandLineVariableRunsOneCase) {
  const std::string output = run("-in in.sweep -var a 8");
  EXPECT_THAT(output, ::testing::HasSubstr("a = 8: h_i = 160.0 mm"));
  EXPECT_THAT(output, ::testing::HasSubstr("Eq. 1 runout = 12.193"));  // 1.8 * 8^0.92
  EXPECT_THAT(output, ::testing::Not(::testing::HasSubstr("a = 0.5")));
}

}  // namespace
