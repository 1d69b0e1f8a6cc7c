// The LIGGGHTS benchmark script (../shared/peers/liggghts/in.bench_collapse) runs unchanged in
// Talus and gives the physics LIGGGHTS 3.8 gives: after 1e5 steps (0.1 s) of the dry
// collapse, the column's centre of mass, its 90th-percentile front and its mean speed match
// the values LIGGGHTS 3.8 produced for the same input (measured with `liggghts -in` and a
// final `dump custom` on 2026-12-15).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

namespace {

namespace fs = std::filesystem;

TEST(LiggghtsPeer, BenchmarkScriptRunsUnchangedAndMatchesLiggghts) {
  const fs::path peers = fs::path(TALUS_SOURCE_DIR) / ".." / "shared" / "peers" / "liggghts";
  if (!fs::exists(peers / "in.bench_collapse"))
    GTEST_SKIP() << "no ../shared/peers/liggghts beside the checkout";
  const fs::path dir = fs::temp_directory_path() / ("talus_peer_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  fs::copy(peers / "in.bench_collapse", dir / "in.bench_collapse");
  fs::copy(peers / "collapse_a1.data", dir / "collapse_a1.data");
  // The peer script is included untouched; the wrapper only writes the final state.
  std::ofstream(dir / "in.wrapper") << "include in.bench_collapse\nwrite_data final.data\n";
  const std::string command =
      "cd '" + dir.string() + "' && " + TALUS_BINARY + " -in in.wrapper -log none > out.txt 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << std::ifstream(dir / "out.txt").rdbuf();

  // Read the column particles (type 1) back from the data file.
  std::ifstream data(dir / "final.data");
  std::string line;
  std::string section;
  std::vector<std::pair<long long, std::vector<double>>> atom_rows, velocity_rows;
  while (std::getline(data, line)) {
    std::istringstream words(line);
    std::vector<double> values;
    std::string first;
    if (!(words >> first)) continue;
    if (first == "Atoms" || first == "Velocities") {
      section = first;
      continue;
    }
    if (section.empty()) continue;
    values.push_back(std::stod(first));
    for (double v; words >> v;) values.push_back(v);
    (section == "Atoms" ? atom_rows : velocity_rows).emplace_back(static_cast<long long>(values[0]), values);
  }
  ASSERT_EQ(atom_rows.size(), 4117u);
  ASSERT_EQ(velocity_rows.size(), 4117u);
  double total_mass = 0.0, mx = 0.0, my = 0.0, speed_sum = 0.0;
  std::vector<double> fronts;
  for (std::size_t k = 0; k < atom_rows.size(); ++k) {
    const auto& a = atom_rows[k].second;
    if (a[1] != 1.0) continue;
    const auto& v = velocity_rows[k].second;
    ASSERT_EQ(atom_rows[k].first, velocity_rows[k].first);
    const double m = a[3] * a[2] * a[2] * a[2];
    total_mass += m;
    mx += m * a[4];
    my += m * a[5];
    speed_sum += std::sqrt(v[1] * v[1] + v[2] * v[2] + v[3] * v[3]);
    fronts.push_back(a[4]);
  }
  ASSERT_EQ(fronts.size(), 2802u);
  std::sort(fronts.begin(), fronts.end());
  const double p90 = fronts[static_cast<std::size_t>(0.9 * (fronts.size() - 1))];
  // LIGGGHTS 3.8 values for the same input. Tolerances: the flow is chaotic, so single grains
  // differ, but the bulk must agree: 1 % on the centre of mass, 2 % on the front, 3 % on speed.
  EXPECT_NEAR(mx / total_mass, 1.353411e-02, 0.01 * 1.353411e-02);
  EXPECT_NEAR(my / total_mass, 6.488213e-03, 0.01 * 6.488213e-03);
  EXPECT_NEAR(p90, 2.71898e-02, 0.02 * 2.71898e-02);
  EXPECT_NEAR(speed_sum / fronts.size(), 4.39780e-02, 0.03 * 4.39780e-02);
  fs::remove_all(dir);
}

}  // namespace
