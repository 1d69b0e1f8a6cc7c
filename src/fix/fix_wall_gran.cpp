#include "fix/fix_wall_gran.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "contact/contact_law.h"
#include "contact/pair_granular.h"
#include "core/error.h"
#include "core/parallel.h"
#include "core/serialize.h"
#include "core/simulation.h"
#include "core/strings.h"

namespace talus {
namespace {

/// LIGGGHTS: `wall/gran model hertz tangential history [rolling_friction M] primitive type T
/// xplane|yplane|zplane POS`; native: `wall/gran xplane|yplane|zplane POS [type T]`.
class FixWallGran : public Fix {
 public:
  explicit FixWallGran(FixContext& c) : Fix(c.id, c.group, c.group_bit) {
    bool have_plane = false;
    while (!c.args.done()) {
      const std::string keyword =
          c.args.keyword("wall/gran keyword", {"model", "tangential", "rolling_friction", "cohesion",
                                               "surface", "primitive", "type", "xplane", "yplane", "zplane"});
      if (keyword == "model") {
        const std::string model = c.args.keyword("wall model", {"hertz", "hooke"});
        model_ = model == "hertz" ? NormalModel::Hertz : NormalModel::Hooke;
        have_model_ = true;
      } else if (keyword == "tangential") {
        c.args.keyword("wall tangential model (only history is offered)", {"history"});
      } else if (keyword == "rolling_friction") {
        rolling_ = parse_rolling(c.args.word("wall rolling_friction model"));
        have_rolling_ = true;
      } else if (keyword == "cohesion") {
        c.args.keyword("wall cohesion model (only off is offered)", {"off"});
      } else if (keyword == "surface") {
        c.args.keyword("wall surface model (only default is offered)", {"default"});
      } else if (keyword == "primitive") {
        c.args.keyword("primitive keyword", {"type"});
        wall_type_ = static_cast<int>(c.args.integer_at_least("wall material type", 1));
      } else if (keyword == "type") {
        wall_type_ = static_cast<int>(c.args.integer_at_least("wall material type", 1));
      } else {
        if (have_plane) throw ScriptError("wall/gran takes one plane per fix");
        axis_ = keyword[0] - 'x';
        position_ = c.args.number(keyword + " position");
        have_plane = true;
      }
    }
    if (!have_plane) throw ScriptError("wall/gran needs a plane: xplane, yplane or zplane POSITION");
    if (wall_type_ > c.sim.domain.ntypes)
      throw ScriptError("wall material type " + std::to_string(wall_type_) + " is out of range 1.." +
                        std::to_string(c.sim.domain.ntypes));
  }
  const char* style() const override { return "wall/gran"; }

  void setup(Simulation& sim) override {
    if (!sim.pair) throw ScriptError("fix wall/gran needs a pair_style (its contact law) before the run");
    const ContactSettings& pair = sim.pair->settings();
    if (have_model_ && model_ != pair.normal)
      throw ScriptError("fix " + id() +
                        ": wall model differs from the pair style's; Talus uses one contact law per run");
    if (have_rolling_ && rolling_ != pair.rolling)
      throw ScriptError("fix " + id() + ": wall rolling_friction differs from the pair style's");
    settings_ = pair;
    const int ntypes = sim.materials.ntypes();
    coefficients_.clear();
    for (int t = 1; t <= ntypes; ++t)
      coefficients_.push_back(sim.pair->wall_coefficients(sim.materials, t, wall_type_));
    reorder(sim);
  }

  /// The wall history of every particle, by id.
  std::string save_state(const Simulation&) const override {
    StateWriter out;
    out.put_vector(owner_);
    out.put_vector(shear_);
    out.put_vector(roll_);
    out.put(total_normal_force());  // f_ID of the saved step, until the next force evaluation
    return out.bytes();
  }
  void restore_state(Simulation&, const std::string& bytes) override {
    StateReader in(bytes, "the state of fix " + id() + " in the restart file");
    owner_ = in.get_vector<ParticleStore::Id>();
    shear_ = in.get_vector<Vec3>(owner_.size());
    roll_ = in.get_vector<Vec3>();
    restored_normal_force_ = in.get<double>();
    in.finish();
    if (!roll_.empty() && roll_.size() != owner_.size()) in.corrupt();
  }

  /// Carries each particle's wall history over by id (particles added, removed or moved).
  void reorder(Simulation& sim) override {
    const ParticleStore& p = sim.particles;
    // The rolling spring history exists only with the epsd model.
    const bool epsd = settings_.rolling == RollingModel::ElasticPlastic;
    std::vector<Vec3> shear(p.size()), roll(epsd ? p.size() : 0);
    for (std::size_t k = 0; k < owner_.size(); ++k) {
      const long long i = p.local_index(owner_[k]);
      if (i < 0) continue;
      shear[i] = shear_[k];
      if (epsd && k < roll_.size()) roll[i] = roll_[k];
    }
    shear_ = std::move(shear);
    roll_ = std::move(roll);
    owner_ = p.id;
    candidates_build_ = -1;  // particles may have changed: refresh the candidate list
  }

  void post_force(Simulation& sim) override {
    before_rows(sim);
    dispatch(sim, 0, static_cast<std::ptrdiff_t>(candidates_.size()), true);
  }
  bool acts_per_particle(const Simulation&) const override { return true; }
  void before_rows(Simulation& sim) override {
    restored_normal_force_.reset();
    update_candidates(sim);
  }
  /// The candidates among particles [begin, end) (candidates_ is in memory order).
  void post_force_rows(Simulation& sim, std::ptrdiff_t begin, std::ptrdiff_t end) override {
    const auto from =
        std::lower_bound(candidates_.begin(), candidates_.end(), static_cast<std::uint32_t>(begin));
    const auto to = std::lower_bound(from, candidates_.end(), static_cast<std::uint32_t>(end));
    dispatch(sim, from - candidates_.begin(), to - candidates_.begin(), false);
  }

  /// f_ID: total normal force the wall exerts on the particles (N), summed in a fixed order.
  std::optional<double> scalar(const Simulation&) const override {
    if (restored_normal_force_) return restored_normal_force_;
    return total_normal_force();
  }

 private:
  [[nodiscard]] double total_normal_force() const {
    double total = 0.0;
    for (double f : normal_force_) total += f;
    return total;
  }

  /// The contacts of candidates [first, last) (split over the team when `parallel`), with the
  /// run's contact law.
  void dispatch(Simulation& sim, std::ptrdiff_t first, std::ptrdiff_t last, bool parallel) {
    switch (settings_.normal) {
      case NormalModel::Hertz: dispatch_rolling<NormalModel::Hertz>(sim, first, last, parallel); break;
      case NormalModel::Hooke: dispatch_rolling<NormalModel::Hooke>(sim, first, last, parallel); break;
    }
  }
  template <NormalModel Normal>
  void dispatch_rolling(Simulation& sim, std::ptrdiff_t first, std::ptrdiff_t last, bool parallel) {
    switch (settings_.rolling) {
      case RollingModel::None: apply<Normal, RollingModel::None>(sim, first, last, parallel); break;
      case RollingModel::ConstantTorque:
        apply<Normal, RollingModel::ConstantTorque>(sim, first, last, parallel);
        break;
      case RollingModel::ElasticPlastic:
        apply<Normal, RollingModel::ElasticPlastic>(sim, first, last, parallel);
        break;
    }
  }

  /// Particles of the group within r + skin of the plane, refreshed with the neighbour list
  /// (between rebuilds no particle moves more than skin/2).
  void update_candidates(const Simulation& sim) {
    if (sim.neighbors.builds() == candidates_build_ && candidates_size_ == sim.particles.size()) return;
    const ParticleStore& p = sim.particles;
    const double skin = sim.neighbor_settings.skin;
    candidates_.clear();
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (!(p.mask[i] & group_bit()) || p.frozen[i]) continue;
      if (std::fabs(p.x[i][axis_] - position_) < p.radius[i] + skin) {
        candidates_.push_back(static_cast<std::uint32_t>(i));
      } else {
        shear_[i] = Vec3{};
        if (!roll_.empty()) roll_[i] = Vec3{};
      }
    }
    normal_force_.assign(candidates_.size(), 0.0);
    candidates_build_ = sim.neighbors.builds();
    candidates_size_ = p.size();
  }

  template <NormalModel Normal, RollingModel Rolling>
  void apply(Simulation& sim, std::ptrdiff_t first, std::ptrdiff_t last, bool parallel) {
    ParticleStore& p = sim.particles;
    const double dt = sim.dt;
    auto contact = [&](std::ptrdiff_t k) {
      const std::uint32_t i = candidates_[k];
      const double gap = p.x[i][axis_] - position_;
      const double distance = std::fabs(gap);
      normal_force_[k] = 0.0;
      if (distance >= p.radius[i]) {
        shear_[i] = Vec3{};
        if (!roll_.empty()) roll_[i] = Vec3{};
        return;
      }
      ContactState s;
      s.n = Vec3{};
      s.n[axis_] = gap >= 0.0 ? 1.0 : -1.0;
      s.delta = p.radius[i] - distance;
      s.r_eff = p.radius[i];
      s.m_eff = p.mass[i];
      s.rolling_inertia = 1.4 * p.mass[i] * p.radius[i] * p.radius[i];
      s.v_rel = p.v[i];
      s.w_sum = p.radius[i] * p.omega[i];
      s.w_rel = p.omega[i];
      Vec3 no_rolling_history;
      Vec3& roll = Rolling == RollingModel::ElasticPlastic ? roll_[i] : no_rolling_history;
      const ContactResult result = evaluate_contact<Normal, Rolling>(
          s, coefficients_[p.type[i] - 1], settings_.characteristic_velocity, dt, shear_[i], roll);
      p.f[i] += result.force;
      p.torque[i] += p.radius[i] * result.lever;
      if constexpr (Rolling != RollingModel::None) p.torque[i] += result.rolling_torque;
      normal_force_[k] = dot(result.force, s.n);
    };
    if (parallel) {
      parallel_for(last - first, kParallelMinimum, [&](std::ptrdiff_t k) { contact(first + k); });
    } else {
      for (std::ptrdiff_t k = first; k < last; ++k) contact(k);
    }
  }

  int axis_ = 0;
  double position_ = 0.0;
  int wall_type_ = 1;
  bool have_model_ = false, have_rolling_ = false;
  NormalModel model_ = NormalModel::Hertz;
  RollingModel rolling_ = RollingModel::None;
  ContactSettings settings_;
  std::vector<PairCoefficients> coefficients_;
  std::vector<Vec3> shear_, roll_;
  std::vector<ParticleStore::Id> owner_;
  std::vector<std::uint32_t> candidates_;
  long long candidates_build_ = -1;
  std::size_t candidates_size_ = 0;
  std::vector<double> normal_force_;
  std::optional<double> restored_normal_force_;  ///< from a restart file, before the first step
};

}  // namespace

std::unique_ptr<Fix> make_wall_gran(FixContext& context) {
  return std::make_unique<FixWallGran>(context);
}

}  // namespace talus
