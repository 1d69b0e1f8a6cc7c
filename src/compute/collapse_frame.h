/// \brief The geometry a collapse is measured in, shared by compute energy, front and deposit:
/// the spreading direction and its origin (the gate), the vertical axis and its base height,
/// the initial column (l_i, h_i), gravity g and the reduced gravity g' = (rho_p - rho_f) g / rho_p
/// (Jing et al. 2018, Sec. IV A). Also the pieces of geometry they use: the main connected
/// cluster of a group, sphere-slab volumes and the stoppage test on a front history.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/vec3.h"
#include "script/arguments.h"

namespace talus {

struct Simulation;

/// Axes, origin and scales of one collapse measurement.
struct CollapseFrame {
  int direction = 0;              ///< axis of spreading (0 = x)
  double sign = 1.0;              ///< +1 spreads towards +direction, -1 towards -direction
  int vertical = 1;               ///< axis of height (default: the axis of fix gravity, else y)
  double origin = 0.0;            ///< position of x = 0 along `direction` (the back wall of the column)
  double up = 1.0;                ///< +1 when heights grow along +vertical, -1 when gravity points along it
  Vec3 down;                      ///< unit vector of gravity (default -up along `vertical`)
  double base = 0.0;              ///< position of y = 0 along `vertical` (default: the box bottom)
  double gap = 0.0;               ///< connection gap of the main cluster (default: the mean diameter)
  double gravity = 0.0;           ///< g, m/s^2 (default: the magnitude of fix gravity)
  double fluid_density = 0.0;     ///< rho_f for g' and E'_p (0: dry)
  double particle_density = 0.0;  ///< rho_p of the group (mass / volume), set by resolve
  double mean_diameter = 0.0;     ///< of the group when resolved
  double initial_length = 0.0;    ///< l_i (0: not given)
  double initial_height = 0.0;    ///< h_i (0: not given)

  [[nodiscard]] bool has_initial() const { return initial_length > 0.0 && initial_height > 0.0; }
  /// g' = (rho_p - rho_f) g / rho_p.
  [[nodiscard]] double reduced_gravity() const {
    return particle_density > 0.0 ? (particle_density - fluid_density) * gravity / particle_density : gravity;
  }
  /// Distance along the spreading direction from the origin.
  [[nodiscard]] double along(double coordinate) const { return sign * (coordinate - origin); }
  /// Height above the base (against gravity).
  [[nodiscard]] double height(double coordinate) const { return up * (coordinate - base); }
  /// Height above the base plane through `base` on the vertical axis, measured against gravity:
  /// -g^ . (x - x_base). The same as height() for gravity along an axis; for tilted gravity (an
  /// inclined flume) the drop along g, which is what E_p = m g h needs.
  [[nodiscard]] double potential_height(const Vec3& x) const {
    Vec3 from_base = x;
    from_base[vertical] -= base;
    return -dot(down, from_base);
  }
  /// Throws ScriptError naming `what` unless `initial L H` was given.
  void require_initial(const std::string& what) const;
};

/// Which frame keywords a compute was given (the others take their defaults in resolve_frame).
struct FrameKeywords {
  bool vertical = false, base = false, gap = false, gravity = false;
};

/// Frame keywords every collapse compute accepts.
inline constexpr const char* kFrameKeywords[] = {"direction", "vertical", "origin",  "base",
                                                 "gap",       "initial",  "gravity", "fluid_density"};

/// Parses the value of frame keyword `keyword` (one of kFrameKeywords) into `frame`.
void parse_frame_keyword(const std::string& keyword, Arguments& args, CollapseFrame& frame,
                         FrameKeywords& given);
/// Fills the defaults (vertical, up and g from fix gravity, base from the box bottom, the
/// lower box bound against gravity; gap and rho_p from the group) and checks the frame. Throws ScriptError
/// when g is unknown or the group is empty.
void resolve_frame(CollapseFrame& frame, const FrameKeywords& given, const Simulation& sim,
                   unsigned group_bit, const std::string& group);

/// 1 for the particles of the group's largest connected cluster, 0 for every other particle.
/// Two particles are connected when their surfaces are closer than `gap` (|x_i - x_j| <
/// r_i + r_j + gap, minimum image across periodic boundaries); clusters are the transitive
/// closure (union-find over a cell grid, O(N)). Ties go to the cluster holding the lowest id.
std::vector<std::uint8_t> main_cluster(const Simulation& sim, unsigned group_bit, double gap);

/// Volume of the part of a sphere (centre c, radius r along one axis) between the planes lo and
/// hi: V = pi [r^2 (b - a) - (b^3 - a^3) / 3] with a, b the clipped limits relative to c.
double sphere_slab_volume(double centre, double radius, double lo, double hi);

/// Stoppage of a front: the first time after which x_f stays within `tolerance` of its value
/// then for a whole `window` of time (Jing et al. 2018, Sec. IV A: the change of x_f no longer
/// greater than 0.01 d). Samples come in increasing time.
class StoppageDetector {
 public:
  StoppageDetector(double tolerance, double window) : tolerance_(tolerance), window_(window) {}
  void add(double time, double front);
  [[nodiscard]] bool stopped() const { return state_.stopped != 0; }
  /// The stoppage time (meaningful once stopped()).
  [[nodiscard]] double stop_time() const { return state_.anchor_time; }
  void reset() { state_ = State{}; }
  /// What the detector has seen (restart files).
  struct State {
    std::uint8_t have_anchor = 0, stopped = 0;
    double anchor_time = 0.0, anchor_front = 0.0;
  };
  [[nodiscard]] const State& state() const { return state_; }
  void set_state(const State& state) { state_ = state; }

 private:
  double tolerance_, window_;
  State state_;
};

/// Leading edge of the particles flagged in `members` along the spreading direction:
/// max over them of along(x_i) + r_i (0 when none is flagged).
double leading_edge(const Simulation& sim, const CollapseFrame& frame,
                    const std::vector<std::uint8_t>& members);

}  // namespace talus
