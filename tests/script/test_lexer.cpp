#include <gtest/gtest.h>

#include <sstream>

#include "core/error.h"
#include "script/lexer.h"

namespace talus {
namespace {

using Words = std::vector<std::string>;

std::vector<std::pair<int, std::string>> read_all(const std::string& text) {
  std::istringstream stream(text);
  CommandReader reader(stream);
  std::vector<std::pair<int, std::string>> commands;
  std::string command;
  int line = 0;
  while (reader.next(command, line)) commands.emplace_back(line, command);
  return commands;
}

TEST(Lexer, SplitsOnWhiteSpace) {
  EXPECT_EQ(split_words("  region  box block 0 1\t0 1 "),
            (Words{"region", "box", "block", "0", "1", "0", "1"}));
  EXPECT_TRUE(split_words("   ").empty());
}

TEST(Lexer, QuotesKeepWordsTogetherAndAreRemoved) {
  EXPECT_EQ(split_words("print \"hello world\" 'a b' \"\"\"x \"y\" z\"\"\""),
            (Words{"print", "hello world", "a b", "x \"y\" z"}));
  EXPECT_EQ(split_words("print \"\""), (Words{"print", ""}));
}

TEST(Lexer, QuoteInsideAWordIsLiteral) {
  EXPECT_EQ(split_words("a'b c\"d"), (Words{"a'b", "c\"d"}));
}

TEST(Lexer, UnbalancedQuotesAreAnError) {
  EXPECT_THROW(split_words("print \"hello"), ScriptError);
  EXPECT_THROW(split_words("print 'hello"), ScriptError);
  EXPECT_THROW(split_words("print \"\"\"hello\""), ScriptError);
  EXPECT_THROW(split_words("print \"a\"b"), ScriptError);
}

TEST(Lexer, CommentStartsAtUnquotedHash) {
  EXPECT_EQ(strip_comment("run 100 # the run"), "run 100 ");
  EXPECT_EQ(strip_comment("print \"# not a comment\" # comment"), "print \"# not a comment\" ");
  EXPECT_EQ(strip_comment("# whole line"), "");
}

TEST(Lexer, AmpersandContinuesAndLinesAreCounted) {
  const auto commands = read_all("a 1 &\n  2 &\n  3\n\nb\n");
  ASSERT_EQ(commands.size(), 3u);
  EXPECT_EQ(commands[0].first, 1);
  EXPECT_EQ(split_words(commands[0].second), (Words{"a", "1", "2", "3"}));
  EXPECT_EQ(commands[1].first, 4);
  EXPECT_EQ(commands[2].first, 5);
  EXPECT_EQ(commands[2].second, "b");
}

TEST(Lexer, AmpersandInsideACommentDoesNotContinue) {
  const auto commands = read_all("a # note &\nb\n");
  ASSERT_EQ(commands.size(), 2u);
  EXPECT_EQ(commands[1].second, "b");
}

TEST(Lexer, TripleQuotesSpanLines) {
  const auto commands = read_all("print \"\"\"first\nsecond\"\"\"\nnext\n");
  ASSERT_EQ(commands.size(), 2u);
  EXPECT_EQ(split_words(commands[0].second), (Words{"print", "first\nsecond"}));
  EXPECT_EQ(commands[1].first, 3);
}

TEST(Lexer, WindowsLineEndingsAreAccepted) {
  const auto commands = read_all("a 1\r\nb 2\r\n");
  ASSERT_EQ(commands.size(), 2u);
  EXPECT_EQ(commands[0].second, "a 1");
}

std::string substitute_test(const std::string& text) {
  bool changed = false;
  return substitute(
      text, [](const std::string& name) { return name == "a" ? std::string("2") : "<" + name + ">"; },
      [](const std::string& expression, const std::string& format) {
        return "[" + expression + "|" + format + "]";
      },
      changed);
}

TEST(Lexer, SubstitutesAllThreeForms) {
  EXPECT_EQ(substitute_test("x $a ${long_name} $(v_a*2) $(1/3:%.3f)"), "x 2 <long_name> [v_a*2|] [1/3|%.3f]");
  EXPECT_EQ(substitute_test("$aa"), "2a");  // $x is a one-character name, as in LAMMPS
  EXPECT_EQ(substitute_test("$(max(1,(2+3)))"), "[max(1,(2+3))|]");
}

TEST(Lexer, NoSubstitutionInsideQuotes) {
  EXPECT_EQ(substitute_test("print \"$a ${b}\" $a"), "print \"$a ${b}\" 2");
  EXPECT_EQ(substitute_test("print '$a'"), "print '$a'");
}

TEST(Lexer, MalformedReferencesAreErrors) {
  EXPECT_THROW(substitute_test("x ${abc"), ScriptError);
  EXPECT_THROW(substitute_test("x $(1+2"), ScriptError);
  EXPECT_THROW(substitute_test("x $"), ScriptError);
  EXPECT_THROW(substitute_test("x ${}"), ScriptError);
  EXPECT_THROW(substitute_test("x $ y"), ScriptError);
}

}  // namespace
}  // namespace talus
