/// \brief `compute ID GROUP deposit`: the deposit of a collapse (Jing et al. 2018, Fig. 1(d),
/// Sec. IV C, D): the free-surface profile h(x) on bins along the spreading direction, the final
/// length l_f (leading edge of the main cluster), the height h_f at x = 0 and h_f^m at
/// x = 0.5 l_f, and with `initial L H` the ratios (l_f - l_i)/l_i, h_f/l_i, h_f^m/l_i and a = h_i/l_i.
///
/// Free surface of one bin: the bin (width dx along the spreading direction, the whole box across
/// it) is cut into layers of height dy; phi_k is the solid fraction of layer k (exact sphere-layer
/// volumes of the main-cluster particles whose centre is in the bin). The surface lies in the
/// highest layer K with phi_K >= threshold, at h = y_K + dy min(1, phi_K / phi_{K-1}): a layer
/// filled to a fraction f of its height by a packing as dense as the layer below gives f.
/// A lone grain on top fills a layer far below the threshold and does not count.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "compute/collapse_frame.h"
#include "compute/compute.h"
#include "core/error.h"
#include "core/simulation.h"
#include "core/strings.h"
#include "script/interpreter.h"

namespace talus {
namespace {

class ComputeDeposit : public Compute {
 public:
  explicit ComputeDeposit(ComputeContext& c) : Compute(c.id, c.group, c.group_bit) {
    FrameKeywords given;
    double bin = -1.0, layer = -1.0;
    while (!c.args.done()) {
      const std::string keyword = c.args.keyword(
          "compute deposit keyword",
          {"bin", "layer", "threshold", "file", "direction", "vertical", "origin", "base", "gap", "initial"});
      if (keyword == "bin")
        bin = c.args.positive("bin width");
      else if (keyword == "layer")
        layer = c.args.positive("layer height");
      else if (keyword == "threshold")
        threshold_ = c.args.number_in("solid fraction threshold", 1e-6, 1.0);
      else if (keyword == "file") {
        file_ = c.args.word("profile file name");
        c.interpreter.require_unsafe("compute deposit file");
      } else
        parse_frame_keyword(keyword, c.args, frame_, given);
    }
    // g is not needed for a deposit: a box without gravity is fine.
    if (!given.gravity) {
      bool have_gravity = false;
      for (const auto& fix : c.sim.fixes) have_gravity = have_gravity || fix->gravity().has_value();
      if (!have_gravity) {
        frame_.gravity = 1.0;
        given.gravity = true;
      }
    }
    resolve_frame(frame_, given, c.sim, group_bit(), group());
    bin_ = bin > 0.0 ? bin : frame_.mean_diameter;
    layer_ = layer > 0.0 ? layer : 0.5 * frame_.mean_diameter;
    width_ = c.sim.domain.length(3 - frame_.direction - frame_.vertical);
  }
  const char* style() const override { return "deposit"; }

  const std::vector<std::string>& names() const override {
    static const std::vector<std::string> names{"lf",   "hf", "hfm", "runout", "hfl",
                                                "hfml", "a",  "li",  "hi",     "bins"};
    return names;
  }

  double value(Simulation& sim, std::size_t k) override {
    const Profile& d = current(sim);
    const std::string& name = names()[k];
    if (name == "lf") return d.length;
    if (name == "hf") return d.height;
    if (name == "hfm") return d.middle_height;
    if (name == "bins") return static_cast<double>(d.heights.size());
    frame_.require_initial("c_" + id() + "[" + name + "]");
    const double li = frame_.initial_length, hi = frame_.initial_height;
    if (name == "runout") return (d.length - li) / li;
    if (name == "hfl") return d.height / li;
    if (name == "hfml") return d.middle_height / li;
    if (name == "a") return hi / li;
    if (name == "li") return li;
    return hi;  // "hi"
  }

  void end_of_run(Simulation& sim, std::vector<std::string>& summary) override {
    const Profile& d = current(sim);
    if (!file_.empty()) write_profile(d);
    char line[320];
    summary.emplace_back("deposit (compute " + id() + ", group " + group() + "):");
    if (frame_.has_initial()) {
      const double li = frame_.initial_length, hi = frame_.initial_height;
      std::snprintf(line, sizeof line, "  initial column l_i = %.6g m, h_i = %.6g m, a = h_i/l_i = %.4g", li,
                    hi, hi / li);
      summary.emplace_back(line);
      std::snprintf(line, sizeof line, "  final length l_f = %.6g m, runout (l_f - l_i)/l_i = %.4f", d.length,
                    (d.length - li) / li);
      summary.emplace_back(line);
      std::snprintf(line, sizeof line, "  h_f = %.6g m (h_f/l_i = %.4f), h_f^m = %.6g m (h_f^m/l_i = %.4f)",
                    d.height, d.height / li, d.middle_height, d.middle_height / li);
    } else {
      std::snprintf(line, sizeof line, "  final length l_f = %.6g m, h_f = %.6g m, h_f^m = %.6g m", d.length,
                    d.height, d.middle_height);
    }
    summary.emplace_back(line);
    if (!file_.empty()) summary.push_back("  profile h(x) written to " + file_);
  }

 private:
  struct Profile {
    std::vector<double> heights;  ///< h of each bin (centre (k + 1/2) dx)
    double length = 0.0, height = 0.0, middle_height = 0.0;
  };

  const Profile& current(const Simulation& sim) {
    if (cached_version_ == sim.state_version) return cache_;  // every change of the particles advances it
    const std::vector<std::uint8_t> bulk = main_cluster(sim, group_bit(), frame_.gap);
    const ParticleStore& p = sim.particles;
    Profile d;
    d.length = leading_edge(sim, frame_, bulk);
    const double bin_count = std::max(1.0, std::ceil(d.length / bin_));
    double top = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (bulk[i]) top = std::max(top, frame_.height(p.x[i][frame_.vertical]) + p.radius[i]);
    if (bin_count > kMaxCells || top / layer_ > kMaxCells ||
        bin_count * std::ceil(top / layer_) > 10.0 * kMaxCells)
      throw ScriptError("compute deposit " + id() + ": the deposit spans " + format_default(bin_count) +
                        " bins and " + format_default(std::ceil(top / layer_)) + " layers, more than " +
                        format_default(kMaxCells) +
                        " (or 1e7 bin layers in all): choose a larger bin or layer");
    const auto bins = static_cast<std::size_t>(bin_count);
    std::vector<std::vector<double>> volume(bins);
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (!bulk[i]) continue;
      const double along = frame_.along(p.x[i][frame_.direction]);
      if (along < 0.0) continue;
      const auto b = std::min(bins - 1, static_cast<std::size_t>(along / bin_));
      const double y = frame_.height(p.x[i][frame_.vertical]), r = p.radius[i];
      if (y + r <= 0.0) continue;
      const auto first = static_cast<std::size_t>(std::max(0.0, std::floor((y - r) / layer_)));
      const auto last = static_cast<std::size_t>(std::floor((y + r) / layer_));
      if (volume[b].size() <= last) volume[b].resize(last + 1, 0.0);
      for (std::size_t k = first; k <= last; ++k)
        volume[b][k] +=
            sphere_slab_volume(y, r, static_cast<double>(k) * layer_, static_cast<double>(k + 1) * layer_);
    }
    const double cell_volume = bin_ * layer_ * width_;
    d.heights.assign(bins, 0.0);
    for (std::size_t b = 0; b < bins; ++b) {
      const std::vector<double>& v = volume[b];
      for (std::size_t k = v.size(); k-- > 0;) {
        const double phi = v[k] / cell_volume;
        if (phi < threshold_) continue;
        const double below = k > 0 ? v[k - 1] / cell_volume : phi;
        d.heights[b] =
            static_cast<double>(k) * layer_ + layer_ * std::min(1.0, below > 0.0 ? phi / below : 1.0);
        break;
      }
    }
    d.height = d.heights[0];
    d.middle_height = height_at(d.heights, 0.5 * d.length);
    cache_ = std::move(d);
    cached_version_ = sim.state_version;
    return cache_;
  }

  /// h at distance x, linear between bin centres (constant beyond the first and last centre).
  double height_at(const std::vector<double>& heights, double x) const {
    const double position = x / bin_ - 0.5;
    if (position <= 0.0) return heights.front();
    const auto k = static_cast<std::size_t>(position);
    if (k + 1 >= heights.size()) return heights.back();
    const double w = position - static_cast<double>(k);
    return (1.0 - w) * heights[k] + w * heights[k + 1];
  }

  void write_profile(const Profile& d) const {
    std::ofstream out(file_);
    if (!out) throw ScriptError("compute deposit: cannot write the profile file '" + file_ + "'");
    out << "x,h\n";
    char row[96];
    for (std::size_t b = 0; b < d.heights.size(); ++b) {
      std::snprintf(row, sizeof row, "%.9g,%.9g\n", (static_cast<double>(b) + 0.5) * bin_, d.heights[b]);
      out << row;
    }
    if (!out.flush()) throw ScriptError("compute deposit: writing '" + file_ + "' failed");
  }

  static constexpr double kMaxCells = 1e6;  ///< bins, and layers per bin, of one profile
  CollapseFrame frame_;
  double bin_ = 0.0, layer_ = 0.0, width_ = 0.0, threshold_ = 0.3;
  std::string file_;
  Profile cache_;
  long long cached_version_ = -1;
};

}  // namespace

std::unique_ptr<Compute> make_compute_deposit(ComputeContext& context) {
  return std::make_unique<ComputeDeposit>(context);
}

}  // namespace talus
