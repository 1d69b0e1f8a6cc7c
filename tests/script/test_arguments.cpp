#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "script/arguments.h"

namespace talus {
namespace {

using ::testing::HasSubstr;

template <class F>
std::string error_of(F&& function) {
  try {
    function();
  } catch (const ScriptError& error) {
    return error.what();
  }
  return {};
}

TEST(Arguments, ReadsTypedValuesInOrder) {
  Arguments args("cmd", {"box", "1.5", "7", "in", "yes"});
  EXPECT_EQ(args.word("id"), "box");
  EXPECT_DOUBLE_EQ(args.number("length"), 1.5);
  EXPECT_EQ(args.integer("count"), 7);
  EXPECT_EQ(args.keyword("side", {"in", "out"}), "in");
  EXPECT_TRUE(args.yes_no("flag"));
  EXPECT_NO_THROW(args.finish());
}

TEST(Arguments, BadValuesGetMessagesNamingTheArgument) {
  Arguments a("cmd", {"abc"});
  EXPECT_THAT(error_of([&] { a.number("restitution"); }),
              HasSubstr("restitution must be a number, got 'abc'"));
  Arguments b("cmd", {"1.7"});
  EXPECT_THAT(error_of([&] { b.number_in("restitution", 0.0, 1.0); }),
              HasSubstr("must be in [0, 1], got 1.7"));
  Arguments c("cmd", {});
  EXPECT_THAT(error_of([&] { c.word("region ID"); }), HasSubstr("missing argument: region ID"));
  Arguments d("cmd", {"sideways"});
  EXPECT_THAT(error_of([&] { d.keyword("side", {"in", "out"}); }), HasSubstr("side must be one of in, out"));
  Arguments e("cmd", {"1", "extra"});
  e.integer("n");
  EXPECT_THAT(error_of([&] { e.finish(); }), HasSubstr("unexpected extra argument(s): extra"));
  Arguments f("cmd", {"-1"});
  EXPECT_THAT(error_of([&] { f.positive("diameter"); }), HasSubstr("diameter must be > 0"));
  Arguments g("cmd", {"2.5"});
  EXPECT_THAT(error_of([&] { g.integer("steps"); }), HasSubstr("steps must be an integer"));
  Arguments h("cmd", {"nan"});
  EXPECT_THAT(error_of([&] { h.number("x"); }), HasSubstr("x must be a number"));
}

}  // namespace
}  // namespace talus
