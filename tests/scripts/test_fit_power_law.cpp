// tools/fit_power_law.py (Debian's python3 with numpy): recovers an exact power law, fits a range
// of x alone as the paper's Eq. (1) does, gives a standard error that covers a known scatter, and
// names a missing column. Skipped where /usr/bin/python3 has no numpy.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>

#include "support/shell.h"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

struct Fit {
  double c = 0, c_error = 0, k = 0, k_error = 0;
  std::string output;
  int status = 0;
};

Fit fit(const std::string& csv, const std::string& options = "") {
  const fs::path table = fs::temp_directory_path() / ("talus_fit_" + std::to_string(::getpid()) + ".csv");
  std::ofstream(table) << csv;
  const auto result =
      talus::testing::run_command("/usr/bin/python3 " + std::string(TALUS_SOURCE_DIR) +
                                  "/tools/fit_power_law.py " + table.string() + " a runout " + options);
  fs::remove(table);
  Fit out;
  out.output = result.output;
  out.status = result.status;
  std::smatch match;
  if (std::regex_search(result.output, match, std::regex(R"(c = (\S+) \+- (\S+))"))) {
    out.c = std::stod(match[1]);
    out.c_error = std::stod(match[2]);
  }
  if (std::regex_search(result.output, match, std::regex(R"(k = (\S+) \+- (\S+))"))) {
    out.k = std::stod(match[1]);
    out.k_error = std::stod(match[2]);
  }
  return out;
}

bool have_numpy() {
  return talus::testing::run_command("/usr/bin/python3 -c 'import numpy'").status == 0;
}

/// Rows a, y for y = c a^k times (1 + noise_i).
std::string table(double c, double k, const std::vector<double>& a, const std::vector<double>& noise) {
  std::string text = "a,runout\n";
  char line[128];
  for (std::size_t i = 0; i < a.size(); ++i) {
    std::snprintf(line, sizeof line, "%.17g,%.17g\n", a[i], c * std::pow(a[i], k) * (1.0 + noise[i]));
    text += line;
  }
  return text;
}

TEST(FitPowerLaw, RecoversEquationOneOverEachRange) {
  if (!have_numpy()) GTEST_SKIP() << "/usr/bin/python3 has no numpy (python3-numpy)";
  const std::vector<double> a{0.5, 0.6, 0.8, 1, 2, 3, 4, 6, 8};
  // Eq. (1): 1.29 a^1.28 below 2.5 and 1.8 a^0.92 above, in one table.
  std::string csv = "a,runout\n";
  char line[128];
  for (double x : a) {
    std::snprintf(line, sizeof line, "%.17g,%.17g\n", x,
                  x < 2.5 ? 1.29 * std::pow(x, 1.28) : 1.8 * std::pow(x, 0.92));
    csv += line;
  }
  const Fit low = fit(csv, "--max 2.5");
  ASSERT_EQ(low.status, 0) << low.output;
  EXPECT_NEAR(low.c, 1.29, 1e-5);
  EXPECT_NEAR(low.k, 1.28, 1e-5);
  EXPECT_THAT(low.output, HasSubstr("over 5 points"));
  const Fit high = fit(csv, "--min 2.5");
  EXPECT_NEAR(high.c, 1.8, 1e-5);
  EXPECT_NEAR(high.k, 0.92, 1e-5);
}

TEST(FitPowerLaw, StandardErrorCoversAKnownScatter) {
  if (!have_numpy()) GTEST_SKIP() << "/usr/bin/python3 has no numpy (python3-numpy)";
  const Fit scattered =
      fit(table(1.8, 0.92, {2, 3, 4, 5, 6, 7, 8}, {0.04, -0.03, 0.05, -0.04, 0.02, -0.05, 0.03}));
  ASSERT_EQ(scattered.status, 0) << scattered.output;
  EXPECT_GT(scattered.k_error, 0.005);  // a few per cent of scatter gives a visible error
  EXPECT_LT(std::abs(scattered.k - 0.92), 3.0 * scattered.k_error);
  EXPECT_LT(std::abs(scattered.c - 1.8), 3.0 * scattered.c_error);
}

TEST(FitPowerLaw, MissingColumnIsNamed) {
  if (!have_numpy()) GTEST_SKIP() << "/usr/bin/python3 has no numpy (python3-numpy)";
  const Fit bad = fit("a,height\n1,2\n2,3\n");
  EXPECT_NE(bad.status, 0);
  EXPECT_THAT(bad.output, HasSubstr("has no column 'runout'"));
}

}  // namespace
