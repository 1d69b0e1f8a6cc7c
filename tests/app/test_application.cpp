#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "app/application.h"
#include "support/shell.h"

namespace talus {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

/// Runs the real `talus` binary in `directory` and captures its output and status.
using ProgramRun = testing::CommandResult;

ProgramRun run_binary(const std::string& arguments, const std::string& directory) {
  return testing::run_command("cd '" + directory + "' && " + TALUS_BINARY + " " + arguments);
}

class ApplicationTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / ("talus_app_" + std::to_string(::getpid()) + "_" +
                                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  std::string write(const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  }
  std::string read(const std::string& name) {
    std::ifstream stream(dir / name);
    return {std::istreambuf_iterator<char>(stream), std::istreambuf_iterator<char>()};
  }
  fs::path dir;
};

TEST_F(ApplicationTest, RunsAFileGivenWithInOrPositionally) {
  write("in.a", "print \"hello ${x}\"\n");
  ProgramRun run = run_binary("-in in.a -var x world", dir.string());
  EXPECT_EQ(run.status, 0);
  EXPECT_THAT(run.output, HasSubstr("hello world"));
  run = run_binary("in.a -var x again", dir.string());
  EXPECT_THAT(run.output, HasSubstr("hello again"));
}

TEST_F(ApplicationTest, ReadsStandardInputWithoutAFile) {
  ProgramRun run = run_binary("< /dev/null", dir.string());
  EXPECT_EQ(run.status, 0);
  write("in.stdin", "print \"$(2+2)\"\n");
  run = run_binary("-log none < in.stdin", dir.string());
  EXPECT_THAT(run.output, HasSubstr("\n4\n"));
}

TEST_F(ApplicationTest, LogGetsEverythingTheScreenGets) {
  write("in.a", "print one\nprint two\n");
  const ProgramRun run = run_binary("-in in.a", dir.string());
  const std::string log = read("log.talus");
  EXPECT_THAT(run.output, HasSubstr("one\ntwo\n"));
  // Every screen line is in the log, in order (the log also echoes the commands by default).
  std::istringstream screen(run.output);
  std::size_t position = 0;
  for (std::string line; std::getline(screen, line);) {
    position = log.find(line + "\n", position);
    ASSERT_NE(position, std::string::npos) << "missing from log: " << line;
  }
  EXPECT_THAT(log, HasSubstr("print one\none\n"));
  run_binary("-in in.a -log custom.log -echo none", dir.string());
  EXPECT_THAT(read("custom.log"), HasSubstr("one\ntwo\n"));
  EXPECT_THAT(read("custom.log"), Not(HasSubstr("print one")));
}

TEST_F(ApplicationTest, EchoAndScreenSwitches) {
  write("in.a", "print one\n");
  ProgramRun run = run_binary("-in in.a -echo screen -log none", dir.string());
  EXPECT_THAT(run.output, HasSubstr("print one\none\n"));
  run = run_binary("-in in.a -screen none -log none", dir.string());
  EXPECT_EQ(run.output, "");
  run = run_binary("-in in.a -screen screen.txt -log none", dir.string());
  EXPECT_THAT(read("screen.txt"), HasSubstr("one\n"));
}

TEST_F(ApplicationTest, ErrorsExitNonZeroNameTheLineAndFlushTheLog) {
  write("in.bad", "print \"before the error\"\nvariable x equal 1/0\nprint ${x}\n");
  const ProgramRun run = run_binary("-in in.bad", dir.string());
  EXPECT_EQ(run.status, 1);
  EXPECT_THAT(run.output, HasSubstr("ERROR: in.bad:3: print: in expression '1/0': division by zero"));
  const std::string log = read("log.talus");
  EXPECT_THAT(log, HasSubstr("before the error"));
  EXPECT_THAT(log, HasSubstr("ERROR: in.bad:3"));
}

TEST_F(ApplicationTest, ErrorGoesToStandardErrorWhenTheScreenIsOff) {
  write("in.bad", "nonsense\n");
  const ProgramRun run = run_binary("-in in.bad -screen none -log none", dir.string());
  EXPECT_EQ(run.status, 1);
  EXPECT_THAT(run.output, HasSubstr("ERROR: in.bad:1: nonsense: unknown command"));
}

TEST_F(ApplicationTest, CommandLineErrors) {
  ProgramRun run = run_binary("-in does_not_exist", dir.string());
  EXPECT_EQ(run.status, 1);
  EXPECT_THAT(run.output, HasSubstr("ERROR: command line: -in: cannot open input file 'does_not_exist'"));
  run = run_binary("-bogus", dir.string());
  EXPECT_EQ(run.status, 1);
  EXPECT_THAT(run.output, HasSubstr("unknown option '-bogus'"));
  run = run_binary("-var x", dir.string());
  EXPECT_THAT(run.output, HasSubstr("needs at least one value"));
  run = run_binary("-echo loud", dir.string());
  EXPECT_THAT(run.output, HasSubstr("-echo must be none, screen, log or both"));
}

TEST_F(ApplicationTest, HelpAndVersion) {
  ProgramRun run = run_binary("-help", dir.string());
  EXPECT_EQ(run.status, 0);
  EXPECT_THAT(run.output, HasSubstr("-var NAME VALUE"));
  EXPECT_THAT(run.output, HasSubstr("variable"));
  run = run_binary("-version", dir.string());
  EXPECT_THAT(run.output, HasSubstr(std::string("Talus ") + kVersion));
}

TEST_F(ApplicationTest, QuitStatusBecomesTheExitStatus) {
  write("in.q", "print a\nquit 4\n");
  EXPECT_EQ(run_binary("-in in.q", dir.string()).status, 4);
}

TEST_F(ApplicationTest, IndexVariableFromTheCommandLineOverridesTheScript) {
  write("in.a", "variable a index 0.5 1\nprint \"a=${a}\"\n");
  const ProgramRun run = run_binary("-in in.a -var a 8", dir.string());
  EXPECT_THAT(run.output, HasSubstr("a=8"));
  EXPECT_THAT(run.output, Not(HasSubstr("a=0.5")));
}

}  // namespace
}  // namespace talus
