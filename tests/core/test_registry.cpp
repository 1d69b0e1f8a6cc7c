#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <memory>

#include "core/registry.h"

namespace talus {
namespace {

using ::testing::HasSubstr;

struct Shape {
  virtual ~Shape() = default;
  virtual double area() const = 0;
};
struct Square : Shape {
  explicit Square(double side) : side(side) {}
  double area() const override { return side * side; }
  double side;
};
struct Disc : Shape {
  explicit Disc(double radius) : radius(radius) {}
  double area() const override { return 3.0 * radius * radius; }
  double radius;
};

Registry<Shape, double> make_registry() {
  Registry<Shape, double> registry("shape style");
  registry.add("square",
               [](double size) -> std::unique_ptr<Shape> { return std::make_unique<Square>(size); });
  registry.add("disc", [](double size) -> std::unique_ptr<Shape> { return std::make_unique<Disc>(size); });
  return registry;
}

TEST(Registry, CreatesTheNamedStyleWithItsArguments) {
  const auto registry = make_registry();
  EXPECT_DOUBLE_EQ(registry.create("square", 2.0)->area(), 4.0);
  EXPECT_DOUBLE_EQ(registry.create("disc", 2.0)->area(), 12.0);
  EXPECT_EQ(registry.names(), (std::vector<std::string>{"disc", "square"}));
}

TEST(Registry, UnknownNameListsKnownOnesAndSuggestsClosest) {
  const auto registry = make_registry();
  try {
    registry.create("sqare", 1.0);
    FAIL() << "expected an error";
  } catch (const ScriptError& error) {
    EXPECT_THAT(error.what(), HasSubstr("unknown shape style 'sqare'"));
    EXPECT_THAT(error.what(), HasSubstr("did you mean 'square'?"));
    EXPECT_THAT(error.what(), HasSubstr("known: disc, square"));
  }
}

TEST(Registry, DuplicateRegistrationIsAProgrammingError) {
  auto registry = make_registry();
  EXPECT_THROW(registry.add("disc", [](double) -> std::unique_ptr<Shape> { return nullptr; }),
               std::logic_error);
}

}  // namespace
}  // namespace talus
