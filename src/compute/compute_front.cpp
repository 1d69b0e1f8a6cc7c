/// \brief `compute ID GROUP front`: the front of a collapse (Jing et al. 2018, Sec. IV A, B):
/// front position x_f (leading edge of the main cluster: particles detached from the bulk are
/// excluded), front velocity u_f = dx_f/dt between samples, top height y_t in a strip at x = 0,
/// the stoppage time (x_f changes by less than a tolerance over a window), and the normalised
/// forms (x_f - l_i)/l_i, (x_f - l_i)/h_i, t/sqrt(h_i/g), t/sqrt(h_i/g'), u_f/sqrt(g' h_i), y_t/h_i.
#include <cmath>
#include <cstdio>

#include "compute/collapse_frame.h"
#include "compute/compute.h"
#include "core/error.h"
#include "core/serialize.h"
#include "core/simulation.h"
#include "core/strings.h"

namespace talus {
namespace {

class ComputeFront : public Compute {
 public:
  explicit ComputeFront(ComputeContext& c) : Compute(c.id, c.group, c.group_bit), stoppage_(0.0, 0.0) {
    FrameKeywords given;
    double strip = -1.0, tolerance = -1.0, window = 0.02;
    while (!c.args.done()) {
      const std::string keyword = c.args.keyword(
          "compute front keyword", {"strip", "tolerance", "window", "every", "direction", "vertical",
                                    "origin", "base", "gap", "initial", "gravity", "fluid_density"});
      if (keyword == "strip")
        strip = c.args.positive("strip width");
      else if (keyword == "tolerance")
        tolerance = c.args.positive("stoppage tolerance");
      else if (keyword == "window")
        window = c.args.positive("stoppage window");
      else if (keyword == "every")
        every_ = c.args.integer_at_least("sampling interval N", 1);
      else
        parse_frame_keyword(keyword, c.args, frame_, given);
    }
    resolve_frame(frame_, given, c.sim, group_bit(), group());
    strip_ = strip > 0.0 ? strip : 2.0 * frame_.mean_diameter;
    stoppage_ = StoppageDetector(tolerance > 0.0 ? tolerance : 0.01 * frame_.mean_diameter, window);
    reset(c.sim);
  }
  const char* style() const override { return "front"; }

  const std::vector<std::string>& names() const override {
    static const std::vector<std::string> names{"xf",  "uf", "yt",  "tstop", "stopped", "t",     "xfl",
                                                "xfh", "tn", "tnr", "ufn",   "ytn",     "tstopn"};
    return names;
  }

  double value(Simulation& sim, std::size_t k) override {
    const std::string& name = names()[k];
    if (name == "uf") return velocity_;
    if (name == "tstop") return stoppage_.stopped() ? stoppage_.stop_time() : -1.0;
    if (name == "stopped") return stoppage_.stopped() ? 1.0 : 0.0;
    if (name == "t") return sim.time - t0_;
    const Measure& m = current(sim);
    if (name == "xf") return m.front;
    if (name == "yt") return m.top;
    frame_.require_initial("c_" + id() + "[" + name + "]");
    const double li = frame_.initial_length, hi = frame_.initial_height;
    const double g = frame_.gravity, g_reduced = frame_.reduced_gravity();
    if (name == "xfl") return (m.front - li) / li;
    if (name == "xfh") return (m.front - li) / hi;
    if (name == "tn") return (sim.time - t0_) / std::sqrt(hi / g);
    if (name == "tnr") return (sim.time - t0_) / std::sqrt(hi / g_reduced);
    if (name == "ufn") return velocity_ / std::sqrt(g_reduced * hi);
    if (name == "ytn") return m.top / hi;
    return stoppage_.stopped() ? stoppage_.stop_time() / std::sqrt(hi / g_reduced) : -1.0;  // tstopn
  }

  void end_of_step(Simulation& sim) override {
    if (acts_at_step_end(sim)) sample(sim);  // on multiples of N, like thermo and fix ave/time
  }
  bool acts_at_step_end(const Simulation& sim) const override { return sim.step % every_ == 0; }

  void reset(Simulation& sim) override {
    t0_ = sim.time;
    velocity_ = 0.0;
    stoppage_.reset();
    have_sample_ = false;
    sample(sim);
  }

  std::string save_state() const override {
    StateWriter out;
    out.put(t0_);
    out.put(velocity_);
    out.put(last_time_);
    out.put(last_front_);
    out.put<std::uint8_t>(have_sample_);
    const StoppageDetector::State& state = stoppage_.state();  // field by field: no padding bytes
    out.put(state.have_anchor);
    out.put(state.stopped);
    out.put(state.anchor_time);
    out.put(state.anchor_front);
    return out.bytes();
  }
  void restore_state(const std::string& bytes) override {
    StateReader in(bytes, "the state of compute " + id() + " in the restart file");
    t0_ = in.get<double>();
    velocity_ = in.get<double>();
    last_time_ = in.get<double>();
    last_front_ = in.get<double>();
    have_sample_ = in.get<std::uint8_t>() != 0;
    StoppageDetector::State state;
    state.have_anchor = in.get<std::uint8_t>();
    state.stopped = in.get<std::uint8_t>();
    state.anchor_time = in.get<double>();
    state.anchor_front = in.get<double>();
    stoppage_.set_state(state);
    in.finish();
  }

  void end_of_run(Simulation& sim, std::vector<std::string>& summary) override {
    const Measure& m = current(sim);
    char line[320];
    std::snprintf(line, sizeof line,
                  "front (compute %s, group %s): x_f = %.6g m, u_f = %.4g m/s, y_t = %.6g m", id().c_str(),
                  group().c_str(), m.front, velocity_, m.top);
    summary.emplace_back(line);
    if (stoppage_.stopped()) {
      std::string text = "  stopped at t_stop = " + format_number("%.4g", stoppage_.stop_time()) + " s";
      if (frame_.has_initial())
        text += " = " +
                format_number("%.3f", stoppage_.stop_time() /
                                          std::sqrt(frame_.initial_height / frame_.reduced_gravity())) +
                " sqrt(h_i/g')";
      summary.push_back(text);
    } else {
      summary.emplace_back("  not stopped yet: x_f still moves more than the tolerance within the window");
    }
  }

 private:
  struct Measure {
    double front = 0.0;
    double top = 0.0;
  };

  const Measure& current(const Simulation& sim) {
    if (cached_version_ == sim.state_version) return cache_;  // every change of the particles advances it
    const std::vector<std::uint8_t> bulk = main_cluster(sim, group_bit(), frame_.gap);
    const ParticleStore& p = sim.particles;
    Measure m;
    m.front = leading_edge(sim, frame_, bulk);
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (!bulk[i]) continue;
      const double along = frame_.along(p.x[i][frame_.direction]);
      if (along < 0.0 || along > strip_) continue;
      m.top = std::max(m.top, frame_.height(p.x[i][frame_.vertical]) + p.radius[i]);
    }
    cache_ = m;
    cached_version_ = sim.state_version;
    return cache_;
  }

  void sample(const Simulation& sim) {
    const double t = sim.time - t0_;
    const double front = current(sim).front;
    if (have_sample_ && t > last_time_) velocity_ = (front - last_front_) / (t - last_time_);
    last_time_ = t;
    last_front_ = front;
    have_sample_ = true;
    stoppage_.add(t, front);
  }

  CollapseFrame frame_;
  double strip_ = 0.0;
  long long every_ = 100;
  StoppageDetector stoppage_;
  double t0_ = 0.0;
  double velocity_ = 0.0, last_time_ = 0.0, last_front_ = 0.0;
  bool have_sample_ = false;
  Measure cache_;
  long long cached_version_ = -1;
};

}  // namespace

std::unique_ptr<Compute> make_compute_front(ComputeContext& context) {
  return std::make_unique<ComputeFront>(context);
}

}  // namespace talus
