#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/error.h"
#include "script/expression.h"

namespace talus {
namespace {

using ::testing::HasSubstr;

class ExpressionTest : public ::testing::Test {
 protected:
  double eval(const std::string& text) { return evaluator.evaluate(text); }
  std::string error_of(const std::string& text) {
    try {
      evaluator.evaluate(text);
    } catch (const ScriptError& error) {
      return error.what();
    }
    return {};
  }
  Evaluator evaluator;
};

TEST_F(ExpressionTest, Arithmetic) {
  EXPECT_DOUBLE_EQ(eval("1 + 2 * 3"), 7.0);
  EXPECT_DOUBLE_EQ(eval("(1 + 2) * 3"), 9.0);
  EXPECT_DOUBLE_EQ(eval("7 % 3"), 1.0);
  EXPECT_DOUBLE_EQ(eval("2^10"), 1024.0);
  EXPECT_DOUBLE_EQ(eval("1.5e3/3"), 500.0);
  EXPECT_DOUBLE_EQ(eval("10 - 4 - 3"), 3.0);
  EXPECT_DOUBLE_EQ(eval("2*PI"), 2.0 * std::numbers::pi);
}

TEST_F(ExpressionTest, LammpsPrecedenceForUnaryMinusAndPower) {
  EXPECT_DOUBLE_EQ(eval("-2^2"), 4.0);    // unary minus binds tighter than ^ (LAMMPS rule)
  EXPECT_DOUBLE_EQ(eval("2^3^2"), 64.0);  // ^ is evaluated left to right
  EXPECT_DOUBLE_EQ(eval("2^-1"), 0.5);
  EXPECT_DOUBLE_EQ(eval("3 - -1"), 4.0);
}

TEST_F(ExpressionTest, ComparisonsAndLogic) {
  EXPECT_EQ(eval("1 < 2"), 1.0);
  EXPECT_EQ(eval("2 <= 1"), 0.0);
  EXPECT_EQ(eval("3 == 3 && 2 != 2"), 0.0);
  EXPECT_EQ(eval("3 == 3 || 2 != 2"), 1.0);
  EXPECT_EQ(eval("!0"), 1.0);
  EXPECT_EQ(eval("!(1 > 0)"), 0.0);
  EXPECT_EQ(eval("1 |^ 1"), 0.0);
  EXPECT_EQ(eval("1 + 1 > 1"), 1.0);  // arithmetic before comparison
}

TEST_F(ExpressionTest, Functions) {
  EXPECT_DOUBLE_EQ(eval("sqrt(16)"), 4.0);
  EXPECT_DOUBLE_EQ(eval("exp(0)"), 1.0);
  EXPECT_DOUBLE_EQ(eval("ln(exp(2))"), 2.0);
  EXPECT_DOUBLE_EQ(eval("log(1000)"), 3.0);
  EXPECT_DOUBLE_EQ(eval("abs(-3)"), 3.0);
  EXPECT_NEAR(eval("sin(PI/2)"), 1.0, 1e-15);
  EXPECT_NEAR(eval("cos(PI)"), -1.0, 1e-15);
  EXPECT_NEAR(eval("tan(PI/4)"), 1.0, 1e-15);
  EXPECT_NEAR(eval("asin(1)"), std::numbers::pi / 2, 1e-15);
  EXPECT_NEAR(eval("acos(0)"), std::numbers::pi / 2, 1e-15);
  EXPECT_NEAR(eval("atan(1)"), std::numbers::pi / 4, 1e-15);
  EXPECT_NEAR(eval("atan2(1, -1)"), 3 * std::numbers::pi / 4, 1e-15);
  EXPECT_DOUBLE_EQ(eval("floor(-1.5)"), -2.0);
  EXPECT_DOUBLE_EQ(eval("ceil(1.2)"), 2.0);
  EXPECT_DOUBLE_EQ(eval("round(2.5)"), 3.0);
  EXPECT_DOUBLE_EQ(eval("min(3, max(1, 2))"), 2.0);
}

TEST_F(ExpressionTest, VariableReferences) {
  evaluator.set_variable_lookup([](const std::string& name) {
    if (name == "a") return 2.0;
    throw ScriptError("undefined variable '" + name + "'");
  });
  EXPECT_DOUBLE_EQ(eval("v_a * 10"), 20.0);
  EXPECT_THAT(error_of("v_b"), HasSubstr("undefined variable 'b'"));
}

TEST_F(ExpressionTest, ExtensionsAddKeywordsReferencesAndFunctions) {
  evaluator.add_keyword("step", [] { return 100.0; });
  evaluator.add_reference("c_", [](const std::string& id, const std::string& index) {
    return id == "ke" ? (index.empty() ? 1.0 : std::stod(index) * 10.0) : -1.0;
  });
  evaluator.add_function("count", {1, 1, [](Evaluator&, const std::vector<std::string>& args) {
                                     return args[0] == "all" ? 42.0 : 0.0;
                                   }});
  EXPECT_DOUBLE_EQ(eval("step/4"), 25.0);
  EXPECT_DOUBLE_EQ(eval("c_ke + c_ke[3]"), 31.0);
  EXPECT_DOUBLE_EQ(eval("count(all) + 1"), 43.0);
  evaluator.reset_extensions();
  EXPECT_THAT(error_of("step"), HasSubstr("unknown name 'step'"));
}

TEST_F(ExpressionTest, ErrorsNameTheProblem) {
  EXPECT_THAT(error_of("1/0"), HasSubstr("division by zero"));
  EXPECT_THAT(error_of("5 % 0"), HasSubstr("modulo by zero"));
  EXPECT_THAT(error_of("sqrt(-1)"), HasSubstr("argument must be x >= 0"));
  EXPECT_THAT(error_of("ln(0)"), HasSubstr("x > 0"));
  EXPECT_THAT(error_of("acos(2)"), HasSubstr("-1 <= x <= 1"));
  EXPECT_THAT(error_of("(-8)^0.5"), HasSubstr("fractional power"));
  EXPECT_THAT(error_of("0^-1"), HasSubstr("negative power"));
  EXPECT_THAT(error_of("exp(1000)"), HasSubstr("not finite"));
  EXPECT_THAT(error_of("1 +"), HasSubstr("a value is missing"));
  EXPECT_THAT(error_of("(1 + 2"), HasSubstr("missing ')'"));
  EXPECT_THAT(error_of("1 2"), HasSubstr("unexpected '2'"));
  EXPECT_THAT(error_of("sqr(4)"), HasSubstr("did you mean 'sqrt()'?"));
  EXPECT_THAT(error_of("atan2(1)"), HasSubstr("takes 2 argument(s), got 1"));
  EXPECT_THAT(error_of("foo"), HasSubstr("unknown name 'foo'"));
  EXPECT_THAT(error_of("1 & 2"), HasSubstr("unexpected '&'"));
  EXPECT_THAT(error_of("1.2.3"), HasSubstr("malformed number"));
  EXPECT_THAT(error_of(""), HasSubstr("a value is missing"));
}

TEST_F(ExpressionTest, SelfReferenceIsCaughtNotAStackOverflow) {
  evaluator.set_variable_lookup([this](const std::string&) { return evaluator.evaluate("v_x + 1"); });
  EXPECT_THAT(error_of("v_x"), HasSubstr("refer to itself"));
}

}  // namespace
}  // namespace talus
