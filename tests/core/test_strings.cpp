#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/error.h"
#include "core/strings.h"

namespace talus {
namespace {

TEST(Strings, ParseDoubleAcceptsWholeNumbersOnly) {
  EXPECT_DOUBLE_EQ(*parse_double("1.5e-3"), 1.5e-3);
  EXPECT_DOUBLE_EQ(*parse_double("-2"), -2.0);
  EXPECT_DOUBLE_EQ(*parse_double(".5"), 0.5);
  EXPECT_FALSE(parse_double("1.5x"));
  EXPECT_FALSE(parse_double(""));
  EXPECT_FALSE(parse_double(" 1"));
  EXPECT_FALSE(parse_double("nan"));
  EXPECT_FALSE(parse_double("inf"));
  EXPECT_FALSE(parse_double("0x10"));
  EXPECT_FALSE(parse_double("1e999"));
}

TEST(Strings, ParseIntegerRejectsFractionsAndOverflow) {
  EXPECT_EQ(*parse_integer("42"), 42);
  EXPECT_EQ(*parse_integer("-7"), -7);
  EXPECT_FALSE(parse_integer("4.2"));
  EXPECT_FALSE(parse_integer("99999999999999999999999"));
}

TEST(Strings, EditDistanceCountsSingleEdits) {
  EXPECT_EQ(edit_distance("hertz", "hertz"), 0u);
  EXPECT_EQ(edit_distance("hertzz", "hertz"), 1u);
  EXPECT_EQ(edit_distance("hrtz", "hertz"), 1u);
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
}

TEST(Strings, ClosestMatchSuggestsOnlyPlausibleTypos) {
  const std::vector<std::string> names{"hertz", "hooke", "granular"};
  EXPECT_EQ(closest_match("hertzz", names), "hertz");
  EXPECT_EQ(closest_match("granualr", names), "granular");
  EXPECT_EQ(closest_match("zzzzzzzz", names), "");
}

TEST(Strings, FormatNumberAppliesOneConversion) {
  EXPECT_EQ(format_number("%.3f", 3.14159), "3.142");
  EXPECT_EQ(format_number("a=%g mm", 0.5), "a=0.5 mm");
  EXPECT_EQ(format_number("%05d", 41.6), "00042");
  EXPECT_EQ(format_number("%10.2e", 12345.0), "  1.23e+04");
  EXPECT_EQ(format_number("100%% %g", 1.0), "100% 1");
}

TEST(Strings, FormatNumberRejectsUnsafeFormats) {
  EXPECT_THROW(format_number("%s", 1.0), ScriptError);
  EXPECT_THROW(format_number("%n", 1.0), ScriptError);
  EXPECT_THROW(format_number("%f %f", 1.0), ScriptError);
  EXPECT_THROW(format_number("plain", 1.0), ScriptError);
  EXPECT_THROW(format_number("%99999f", 1.0), ScriptError);
  EXPECT_THROW(format_number("%d", 1e30), ScriptError);
}

TEST(Strings, DefaultFormatIsFifteenSignificantDigits) {
  EXPECT_EQ(format_default(4.0), "4");
  EXPECT_EQ(format_default(0.1), "0.1");
  EXPECT_EQ(format_default(1.0 / 3.0), "0.333333333333333");
}

}  // namespace
}  // namespace talus

namespace talus {
namespace {

TEST(Strings, ParseRangeAcceptsTheLammpsForms) {
  using Range = std::pair<long long, long long>;
  EXPECT_EQ(parse_range("3", 1, 9, "type"), (Range{3, 3}));
  EXPECT_EQ(parse_range("*", 1, 9, "type"), (Range{1, 9}));
  EXPECT_EQ(parse_range("2*", 1, 9, "type"), (Range{2, 9}));
  EXPECT_EQ(parse_range("*4", 1, 9, "type"), (Range{1, 4}));
  EXPECT_EQ(parse_range("2*4", 1, 9, "type"), (Range{2, 4}));
  EXPECT_EQ(parse_range("5:7", 1, 9, "id"), (Range{5, 7}));
  EXPECT_THROW(parse_range("", 1, 9, "type"), ScriptError);
  EXPECT_THROW(parse_range("4:2", 1, 9, "type"), ScriptError);
  EXPECT_THROW(parse_range("a", 1, 9, "type"), ScriptError);
}

}  // namespace
}  // namespace talus
