#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>

#include "core/error.h"
#include "script/expression.h"
#include "script/variables.h"

namespace talus {
namespace {

using ::testing::HasSubstr;

class VariablesTest : public ::testing::Test {
 protected:
  VariablesTest() : store(evaluator) {
    evaluator.set_variable_lookup([this](const std::string& name) { return store.number(name); });
  }
  std::string error_of(const std::vector<std::string>& arguments) {
    try {
      store.define(arguments);
    } catch (const ScriptError& error) {
      return error.what();
    }
    return {};
  }
  Evaluator evaluator;
  VariableStore store;
};

TEST_F(VariablesTest, IndexStepsThroughValuesAndIsDeletedWhenExhausted) {
  store.define({"a", "index", "0.5", "1", "2"});
  EXPECT_EQ(store.text("a"), "0.5");
  EXPECT_DOUBLE_EQ(store.number("a"), 0.5);
  EXPECT_FALSE(store.next({"a"}));
  EXPECT_EQ(store.text("a"), "1");
  EXPECT_FALSE(store.next({"a"}));
  EXPECT_TRUE(store.next({"a"}));
  EXPECT_FALSE(store.exists("a"));
}

TEST_F(VariablesTest, ExistingIndexVariableIsKept) {
  store.define_index("a", {"8"});  // as -var a 8 does
  store.define({"a", "index", "0.5", "1"});
  EXPECT_EQ(store.text("a"), "8");
}

TEST_F(VariablesTest, LoopCountsAndPads) {
  store.define({"i", "loop", "3"});
  EXPECT_EQ(store.text("i"), "1");
  store.next({"i"});
  store.next({"i"});
  EXPECT_EQ(store.text("i"), "3");
  EXPECT_TRUE(store.next({"i"}));

  store.define({"j", "loop", "8", "12", "pad"});
  EXPECT_EQ(store.text("j"), "08");
  EXPECT_DOUBLE_EQ(store.number("j"), 8.0);
  store.next({"j"});
  store.next({"j"});
  EXPECT_EQ(store.text("j"), "10");
}

TEST_F(VariablesTest, EqualIsEvaluatedAtEachUse) {
  store.define({"l", "string", "0.02"});
  store.define({"h", "equal", "v_l*4"});
  EXPECT_DOUBLE_EQ(store.number("h"), 0.08);
  store.define({"l", "string", "0.01"});
  EXPECT_DOUBLE_EQ(store.number("h"), 0.04);
  EXPECT_EQ(store.text("h"), "0.04");
  store.define({"h", "equal", "1/3"});  // equal may be redefined
  EXPECT_EQ(store.text("h"), "0.333333333333333");
}

TEST_F(VariablesTest, FormatAppliesItsFormatToAnEqualVariable) {
  store.define({"x", "equal", "2/3"});
  store.define({"fx", "format", "x", "%.3f"});
  EXPECT_EQ(store.text("fx"), "0.667");
  EXPECT_NEAR(store.number("fx"), 2.0 / 3.0, 1e-15);
  EXPECT_THAT(error_of({"bad", "format", "x", "%s"}), HasSubstr("must contain one conversion"));
}

TEST_F(VariablesTest, GetenvReadsTheEnvironmentAtUse) {
  ::setenv("TALUS_TEST_VALUE", "water", 1);
  store.define({"medium", "getenv", "TALUS_TEST_VALUE"});
  EXPECT_EQ(store.text("medium"), "water");
  ::unsetenv("TALUS_TEST_VALUE");
  EXPECT_EQ(store.text("medium"), "");
}

TEST_F(VariablesTest, DeleteRemoves) {
  store.define({"s", "string", "x"});
  store.define({"s", "delete"});
  EXPECT_FALSE(store.exists("s"));
}

TEST_F(VariablesTest, ErrorsAreClear) {
  EXPECT_THAT(error_of({"a", "indx", "1"}),
              HasSubstr("unknown variable style 'indx'; did you mean 'index'?"));
  EXPECT_THAT(error_of({"a"}), HasSubstr("expected 'variable NAME STYLE"));
  EXPECT_THAT(error_of({"a", "index"}), HasSubstr("needs at least one value"));
  EXPECT_THAT(error_of({"a", "equal", "1", "2"}), HasSubstr("equal FORMULA"));
  EXPECT_THAT(error_of({"a-b", "string", "1"}), HasSubstr("only letters, digits"));
  EXPECT_THAT(error_of({"n", "loop", "x"}), HasSubstr("must be an integer"));
  EXPECT_THAT(error_of({"n", "loop", "5", "2"}), HasSubstr("the end is before the start"));
  store.define({"s", "string", "abc"});
  EXPECT_THAT(error_of({"s", "equal", "1"}), HasSubstr("cannot redefine string variable 's' as equal"));
  EXPECT_THROW(static_cast<void>(store.number("s")), ScriptError);
  EXPECT_THROW(static_cast<void>(store.text("nothing")), ScriptError);
  EXPECT_THROW(store.next({"s"}), ScriptError);
}

}  // namespace
}  // namespace talus
