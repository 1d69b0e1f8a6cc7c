#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "script/interpreter.h"
#include "support/script_runner.h"

namespace talus {
namespace {

using ::testing::HasSubstr;
using testing::ScriptRunner;
namespace fs = std::filesystem;

/// A scratch directory removed after the test.
class TempDir {
 public:
  TempDir()
      : path_(fs::temp_directory_path() /
              ("talus_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++))) {
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string file(const std::string& name, const std::string& text = {}) const {
    const fs::path path = path_ / name;
    if (!text.empty()) std::ofstream(path) << text;
    return path.string();
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
  static inline int counter_ = 0;
};

std::string read_file(const std::string& path) {
  std::ifstream stream(path);
  return {std::istreambuf_iterator<char>(stream), std::istreambuf_iterator<char>()};
}

TEST(Interpreter, SubstitutesVariablesIntoCommands) {
  ScriptRunner runner;
  EXPECT_EQ(runner.run("variable l equal 0.02\n"
                       "variable a string 2\n"
                       "print \"h = $(v_a*v_l:%.3f) m, a = ${a}, l = $l\"\n"),
            "h = 0.040 m, a = 2, l = 0.02\n");
}

TEST(Interpreter, ImmediateExpressionsOutsideQuotesBecomeWords) {
  ScriptRunner runner;
  EXPECT_EQ(runner.run("variable n equal $(2*3)\nprint ${n}\nprint $(v_n/4)\n"), "6\n1.5\n");
}

TEST(Interpreter, IndexLoopWithJumpSelf) {
  ScriptRunner runner;
  EXPECT_EQ(runner.run("variable a index 0.5 1 2 4\n"
                       "label loop\n"
                       "print \"case a=${a}\"\n"
                       "next a\n"
                       "jump SELF loop\n"
                       "print done\n"),
            "case a=0.5\ncase a=1\ncase a=2\ncase a=4\ndone\n");
}

TEST(Interpreter, LoopVariableWithPadAndNestedIf) {
  ScriptRunner runner;
  EXPECT_EQ(runner.run("variable i loop 9 11 pad\n"
                       "label top\n"
                       "if \"${i} == 10\" then \"print ten\" else \"print ${i}\"\n"
                       "next i\n"
                       "jump SELF top\n"),
            "09\nten\n11\n");
}

TEST(Interpreter, IfElifElseAndStringComparison) {
  ScriptRunner runner;
  const std::string script =
      "variable medium index water\n"
      "if \"${medium} == dry\" then \"print A\" elif \"${medium} == water\" \"print B\" \"print C\" else "
      "\"print D\"\n"
      "if \"2 > 3\" then \"print yes\"\n"
      "if \"2 > 3 || 1\" then \"print or\"\n"
      "if \"${medium} != dry\" then \"print wet\"\n";
  EXPECT_EQ(runner.run(script), "B\nC\nor\nwet\n");
}

TEST(Interpreter, IfMalformedIsAnError) {
  ScriptRunner runner;
  EXPECT_THAT(runner.error_of("if \"1\" \"print a\"\n"), HasSubstr("in.test:1: if: expected 'if"));
  EXPECT_THAT(runner.error_of("if \"1\" then \"print a\" else \"print b\" else \"print c\"\n"),
              HasSubstr("more than one 'else'"));
}

TEST(Interpreter, IncludeRunsAnotherFileAndReturns) {
  TempDir dir;
  const std::string inner = dir.file("in.material", "variable y equal 5e9\nprint \"inside\"\n");
  ScriptRunner runner;
  EXPECT_EQ(runner.run("print before\ninclude " + inner + "\nprint \"Y = ${y}\"\n"),
            "before\ninside\nY = 5000000000\n");
}

TEST(Interpreter, JumpToAnotherFileAndLabel) {
  TempDir dir;
  const std::string other = dir.file("in.other", "print skipped\nlabel here\nprint \"in other\"\n");
  ScriptRunner runner;
  EXPECT_EQ(runner.run("print start\njump " + other + " here\nprint never\n"), "start\nin other\n");
}

TEST(Interpreter, ErrorsInsideIncludeNameTheIncludedFile) {
  TempDir dir;
  const std::string inner = dir.file("in.bad", "print ok\n\nbogus_command 1\n");
  ScriptRunner runner;
  EXPECT_THAT(runner.error_of("include " + inner + "\n"),
              HasSubstr(inner + ":3: bogus_command: unknown command"));
}

TEST(Interpreter, PrintToFileAndAppend) {
  TempDir dir;
  const std::string table = dir.file("results.csv");
  ScriptRunner runner;
  runner.run("print \"a,runout\" file " + table +
             " screen no\n"
             "variable a index 1 2\n"
             "label l\n"
             "print \"${a},$(v_a*1.3)\" append " +
             table +
             " screen no\n"
             "next a\n"
             "jump SELF l\n");
  EXPECT_EQ(read_file(table), "a,runout\n1,1.3\n2,2.6\n");
  EXPECT_EQ(runner.take_output(), "");
}

TEST(Interpreter, ShellMkdirCreatesNestedDirectories) {
  TempDir dir;
  ScriptRunner runner;
  runner.run("shell mkdir " + (dir.path() / "out/a1").string() + "\n");
  EXPECT_TRUE(fs::is_directory(dir.path() / "out/a1"));
}

TEST(Interpreter, LogCommandSwitchesTheLogFile) {
  TempDir dir;
  const std::string log = dir.file("log.case");
  ScriptRunner runner;
  runner.run("log " + log + "\nprint \"to both\"\nlog none\nprint \"screen only\"\n");
  EXPECT_EQ(read_file(log), "to both\n");
}

TEST(Interpreter, EchoCopiesCommandsToTheScreen) {
  ScriptRunner runner;
  EXPECT_EQ(runner.run("echo screen\nvariable x string 1\nprint $x\necho none\nprint 2\n"),
            "variable x string 1\nprint 1\n1\necho none\n2\n");
}

TEST(Interpreter, ClearKeepsVariablesAndResetsTheSimulation) {
  ScriptRunner runner;
  runner.interpreter().evaluator().add_keyword("my_keyword", [] { return 5.0; });
  EXPECT_EQ(runner.run("variable keep string yes\nclear\nprint ${keep}\n"), "yes\n");
  EXPECT_THAT(runner.error_of("print $(my_keyword)\n"), HasSubstr("unknown name 'my_keyword'"));
}

TEST(Interpreter, QuitStopsWithItsStatus) {
  ScriptRunner runner;
  try {
    runner.run("print a\nquit 3\nprint b\n");
    FAIL() << "quit did not stop the script";
  } catch (const QuitRequest& quit) {
    EXPECT_EQ(quit.status(), 3);
  }
  EXPECT_EQ(runner.take_output(), "a\n");
}

TEST(Interpreter, UnitsAcceptsOnlySi) {
  ScriptRunner runner;
  EXPECT_EQ(runner.error_of("units si\n"), "");
  EXPECT_THAT(runner.error_of("\nunits lj\n"),
              HasSubstr("in.test:2: units: unit style 'lj' is not supported"));
}

TEST(Interpreter, ContinuationLinesReportTheFirstLine) {
  ScriptRunner runner;
  EXPECT_THAT(runner.error_of("print ok\nprint &\n  \"a\" &\n  bogus\n"), HasSubstr("in.test:2: print:"));
}

// The error contract: every error names file, line and command, with a clear message.
TEST(InterpreterErrors, UnknownCommandSuggestsTheClosest) {
  ScriptRunner runner;
  const std::string error = runner.error_of("# comment\n\nvarible a index 1\n");
  EXPECT_THAT(error,
              HasSubstr("ERROR: in.test:3: varible: unknown command 'varible'; did you mean 'variable'?"));
  EXPECT_THAT(error, HasSubstr("known: "));
}

TEST(InterpreterErrors, WrongArgumentCountOrType) {
  ScriptRunner runner;
  EXPECT_THAT(runner.error_of("jump\n"), HasSubstr("in.test:1: jump: missing argument: file (or SELF)"));
  EXPECT_THAT(runner.error_of("quit x\n"),
              HasSubstr("in.test:1: quit: exit status must be an integer, got 'x'"));
  EXPECT_THAT(runner.error_of("echo loud\n"),
              HasSubstr("echo: echo mode must be one of none, screen, log, both"));
  EXPECT_THAT(runner.error_of("clear now\n"), HasSubstr("clear: unexpected extra argument(s): now"));
}

TEST(InterpreterErrors, UnbalancedQuotes) {
  ScriptRunner runner;
  EXPECT_THAT(runner.error_of("print \"hello\n"), HasSubstr("in.test:1: print: unbalanced quotes"));
}

TEST(InterpreterErrors, UndefinedVariable) {
  ScriptRunner runner;
  EXPECT_THAT(runner.error_of("variable aspect index 2\nprint ${aspetc}\n"),
              HasSubstr("in.test:2: print: undefined variable 'aspetc'; did you mean 'aspect'?"));
  EXPECT_THAT(runner.error_of("print \"$(v_nothing)\"\n"), HasSubstr("undefined variable 'nothing'"));
}

TEST(InterpreterErrors, DivisionByZero) {
  ScriptRunner runner;
  EXPECT_THAT(runner.error_of("variable z equal 0\nvariable r equal 1/v_z\nprint ${r}\n"),
              HasSubstr("in.test:3: print: in expression '1/v_z': division by zero"));
}

TEST(InterpreterErrors, MissingLabel) {
  ScriptRunner runner;
  EXPECT_THAT(runner.error_of("print a\njump SELF nowhere\n"),
              HasSubstr("in.test:2: jump: label 'nowhere' not found in in.test"));
}

TEST(InterpreterErrors, MissingIncludeFile) {
  ScriptRunner runner;
  EXPECT_THAT(runner.error_of("include /nonexistent/in.file\n"),
              HasSubstr("in.test:1: include: cannot open input file '/nonexistent/in.file'"));
}

TEST(InterpreterErrors, SelfIncludeIsStoppedByTheDepthLimit) {
  TempDir dir;
  const std::string self = dir.file("in.self");
  std::ofstream(self) << "include " << self << "\n";
  ScriptRunner runner;
  EXPECT_THAT(runner.error_of("include " + self + "\n"), HasSubstr("nested deeper than 64 levels"));
}

TEST(InterpreterErrors, NextOnAStringVariable) {
  ScriptRunner runner;
  EXPECT_THAT(runner.error_of("variable s string x\nnext s\n"),
              HasSubstr("in.test:2: next: variable 's' is of style string"));
}

TEST(InterpreterErrors, SafeModeRefusesShellAndFiles) {
  ScriptRunner runner;
  runner.interpreter().set_safe_mode(true);
  EXPECT_THAT(runner.error_of("shell mkdir x\n"), HasSubstr("shell is not allowed in safe mode"));
  EXPECT_THAT(runner.error_of("print a file x\n"), HasSubstr("not allowed in safe mode"));
  EXPECT_THAT(runner.error_of("label a\njump SELF a\n"), HasSubstr("commands in safe mode"));
}

}  // namespace
}  // namespace talus

namespace talus {
namespace {

TEST(Interpreter, UnopenableLogKeepsTheOldLog) {
  TempDir dir;
  const std::string log = dir.file("log.first");
  testing::ScriptRunner runner;
  runner.run("log " + log + "\n");
  EXPECT_THAT(runner.error_of("log /nonexistent/dir/log.x\n"), ::testing::HasSubstr("cannot open log file"));
  runner.run("print \"still logged\"\n");
  runner.interpreter().output().flush();
  EXPECT_THAT(read_file(log), ::testing::HasSubstr("still logged"));
}

}  // namespace
}  // namespace talus
