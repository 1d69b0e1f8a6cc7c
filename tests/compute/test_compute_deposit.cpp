// compute deposit: the profile of a triangular heap built on a simple cubic lattice (exact
// heights), robustness to a single grain on top, l_f, h_f, h_f^m, the ratios and the file.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "support/script_runner.h"

namespace talus {
namespace {

using ::testing::HasSubstr;
using testing::ScriptRunner;
namespace fs = std::filesystem;

constexpr double kD = 1e-3;
constexpr int kColumns = 8, kAcross = 4;

double value(ScriptRunner& runner, const std::string& expression) {
  return runner.interpreter().evaluator().evaluate(expression);
}

// Column k (x = (k + 1/2) d) holds 8 - k layers of 4 grains across the periodic width 4 d,
// on a base at y = 2 mm. With layers of d/2 every layer of a column has the solid fraction pi/6,
// so the surface is exactly the top of the column: h_k = (8 - k) d.
std::string heap_script(const std::string& extra) {
  std::string script =
      "units si\natom_style sphere\nboundary f f p\nregion box block 0 0.05 0 0.05 0 0.004\ncreate_box 1 "
      "box\n";
  char line[200];
  for (int k = 0; k < kColumns; ++k)
    for (int j = 0; j < kColumns - k; ++j)
      for (int l = 0; l < kAcross; ++l) {
        std::snprintf(line, sizeof line,
                      "create_particles 1 single %.12g %.12g %.12g diameter constant 0.001 density 2650\n",
                      (k + 0.5) * kD, 0.002 + (j + 0.5) * kD, (l + 0.5) * kD);
        script += line;
      }
  return script + extra;
}

std::string temp_path(const std::string& name) {
  return (fs::temp_directory_path() / ("talus_deposit_" + std::to_string(::getpid()) + "_" + name)).string();
}

TEST(ComputeDeposit, ProfileOfATriangularHeapIsExact) {
  ScriptRunner runner;
  const std::string file = temp_path("profile.csv");
  runner.run(heap_script("compute dep all deposit base 0.002 initial 0.004 0.008 file " + file + "\n"));
  EXPECT_NEAR(value(runner, "c_dep[lf]"), kColumns * kD, 1e-12);
  EXPECT_NEAR(value(runner, "c_dep[hf]"), kColumns * kD, 1e-12);
  // h at x = l_f / 2 = 4 d lies halfway between the centres of bins 3 (5 d) and 4 (4 d).
  EXPECT_NEAR(value(runner, "c_dep[hfm]"), 4.5 * kD, 1e-12);
  EXPECT_NEAR(value(runner, "c_dep[runout]"), (0.008 - 0.004) / 0.004, 1e-9);
  EXPECT_NEAR(value(runner, "c_dep[hfl]"), 2.0, 1e-9);
  EXPECT_NEAR(value(runner, "c_dep[hfml]"), 4.5e-3 / 0.004, 1e-9);
  EXPECT_NEAR(value(runner, "c_dep[a]"), 2.0, 1e-12);
  EXPECT_EQ(value(runner, "c_dep[bins]"), kColumns);
  // The profile file is written at the end of a run: one row per bin.
  runner.run("run 0\n");
  std::ifstream in(file);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "x,h");
  for (int k = 0; k < kColumns; ++k) {
    std::string row;
    ASSERT_TRUE(std::getline(in, row)) << "row " << k;
    std::istringstream cells(row);
    double x = 0, h = 0;
    char comma = 0;
    cells >> x >> comma >> h;
    EXPECT_NEAR(x, (k + 0.5) * kD, 1e-12);
    EXPECT_NEAR(h, (kColumns - k) * kD, 1e-12) << "bin " << k;
  }
  fs::remove(file);
}

// A single grain resting on top of the first column, and one lying detached beyond the toe,
// change neither h_f nor l_f.
TEST(ComputeDeposit, SingleGrainsOnTopAndAheadAreIgnored) {
  ScriptRunner runner;
  runner.run(
      heap_script("create_particles 1 single 0.0005 0.0105 0.0005 diameter constant 0.001 density 2650\n"
                  "create_particles 1 single 0.0150 0.0025 0.0005 diameter constant 0.001 density 2650\n"
                  "compute dep all deposit base 0.002\n"));
  EXPECT_NEAR(value(runner, "c_dep[hf]"), kColumns * kD, 1e-12);
  EXPECT_NEAR(value(runner, "c_dep[lf]"), kColumns * kD, 1e-12);
}

// Half-filled top layer: a column whose top layer of grains sits half a diameter lower gives a
// surface between layers, found by the fraction of the top layer over the layer below.
TEST(ComputeDeposit, CoarseLayersInterpolateTheSurface) {
  ScriptRunner runner;
  runner.run(heap_script("compute dep all deposit base 0.002 layer 0.002\n"));
  // Layers of 2 d: column 1 (7 d high) fills layers 0-2 and half of layer 3.
  EXPECT_NEAR(value(runner, "c_dep[hf]"), 8.0 * kD, 1e-12);
  runner.run("compute bins all deposit base 0.002 layer 0.002 bin 0.002\n");
  // Bins of 2 d average columns 0 and 1 (8 d and 7 d): layer 3 holds 1.5 d of grains out of 2 d.
  EXPECT_NEAR(value(runner, "c_bins[hf]"), 6.0 * kD + 2.0 * kD * (1.5 / 2.0), 1e-12);
}

TEST(ComputeDeposit, ErrorsNameTheProblem) {
  ScriptRunner runner;
  runner.run(heap_script("compute dep all deposit\n"));
  EXPECT_THAT(runner.error_of("print \"$(c_dep[runout])\"\n"), HasSubstr("keyword 'initial L H'"));
  EXPECT_THAT(runner.error_of("compute d2 all deposit threshold 2\n"), HasSubstr("solid fraction threshold"));
  EXPECT_THAT(runner.error_of("compute d2 all deposit bin -1\n"), HasSubstr("bin width"));
  EXPECT_THAT(runner.error_of("compute d4 all deposit bin 1e-12\nprint \"$(c_d4[lf])\"\n"),
              HasSubstr("choose a larger bin or layer"));
  EXPECT_THAT(runner.error_of("compute d5 all deposit layer 1e-12\nprint \"$(c_d5[hf])\"\n"),
              HasSubstr("choose a larger bin or layer"));
  runner.run("uncompute d4\nuncompute d5\n");
  EXPECT_THAT(runner.error_of("compute d3 all deposit file /no/such/dir/p.csv\nrun 0\n"),
              HasSubstr("cannot write the profile file"));
}

}  // namespace
}  // namespace talus
