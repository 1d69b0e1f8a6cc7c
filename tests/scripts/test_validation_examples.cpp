// Whole-script tests: the validation examples (examples/validation) print their measured
// values next to the analytic ones, within validation.md's tolerances.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <regex>
#include <string>

#include "support/shell.h"

namespace {

std::string run(const std::string& input) {
  const auto result =
      talus::testing::run_command(std::string("cd ") + TALUS_SOURCE_DIR + "/examples/validation && " +
                                  TALUS_BINARY + " -log none -in " + input);
  EXPECT_EQ(result.status, 0) << result.output;
  return result.output;
}

/// The number after "ratio" on the line that starts with `start`.
double ratio_after(const std::string& output, const std::string& start) {
  std::smatch match;
  const std::regex pattern("(^|\\n)" + start + "[^\\n]*ratio ([0-9.]+)");
  if (!std::regex_search(output, match, pattern)) {
    ADD_FAILURE() << "no line '" << start << " ... ratio R' in:\n" << output;
    return 0.0;
  }
  return std::stod(match[2]);
}

TEST(ValidationExamples, SettlingReachesTheDiFeliceTerminalSpeed) {
  EXPECT_NEAR(ratio_after(run("in.settling"), "Terminal speed"), 1.0, 0.03);
}

TEST(ValidationExamples, BedFlowMatchesDiFeliceAndNearsErgun) {
  const std::string output = run("in.bed");
  EXPECT_NEAR(ratio_after(output, "Di Felice"), 1.0, 0.03);
  EXPECT_NEAR(ratio_after(output, "Ergun"), 1.0, 0.20);
}

TEST(ValidationExamples, RestitutionMatchesTheInput) {
  const std::string output = run("in.restitution");
  for (const char* e : {"e = 0.1", "e = 0.5", "e = 0.9"}) EXPECT_NEAR(ratio_after(output, e), 1.0, 0.02) << e;
}

}  // namespace
