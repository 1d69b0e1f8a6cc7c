/// \brief The fluid phase of CFD-DEM: a grid style family (`fluid_grid STYLE ...`, registered like
/// pair styles) solving the locally averaged incompressible Navier-Stokes equations of
/// Jing et al. (2018), Eq. A1, with the particles' void fraction and drag exchange supplied by
/// `fix fluid/couple`. The interface works on whole particle sets (one virtual call per
/// coupling step and operation, never per particle).
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "core/registry.h"
#include "core/vec3.h"
#include "script/arguments.h"

namespace talus {

struct Simulation;
struct Domain;

/// What a grid face of the box does to the fluid (`fluid_boundary FACE KIND ...`).
enum class FaceKind { Wall, Slip, Periodic, Inflow, Outflow };

/// The condition on one of the six faces of the box.
struct FaceCondition {
  FaceKind kind = FaceKind::Wall;
  Vec3 velocity;          ///< inflow velocity (m/s)
  double pressure = 0.0;  ///< outflow pressure (Pa, gauge: hydrostatic pressure counts from the top)
};

/// The two forms of the averaged equations (Zhou et al. 2010; CFDEMcoupling's modelType):
/// A shares the pressure gradient and viscous stress through the void fraction (-alpha grad p),
/// B puts the whole gradient in the fluid (-grad p) and leaves it out of the particle force.
enum class FluidModel { A, B };

/// Fluid properties and solver settings.
struct FluidSettings {
  double cell = 0.0;          ///< cell edge (m)
  double density = 1000.0;    ///< rho_f (kg/m3)
  double viscosity = 1.0e-3;  ///< mu_f (Pa s)
  FluidModel model = FluidModel::A;
  double tolerance = 1.0e-6;  ///< pressure solver: residual relative to the right-hand side
  int max_iterations = 500;   ///< pressure solver iteration limit
};

/// A particle as the coupling sees it: centre, velocity, diameter.
struct CoupledParticle {
  Vec3 x, v;
  double diameter = 0.0;
};

/// How a particle's volume reaches the cells: split over the cells it overlaps (CFDEM's
/// "divided") or all of it in the cell of its centre ("centre").
enum class VoidFractionMode { Divided, Centre };

/// Cell-centred fields for output (ParaView) and energy sums.
struct FluidSnapshot {
  std::array<int, 3> cells{};
  Vec3 origin;  ///< lower corner of the grid
  double cell = 0.0;
  std::vector<Vec3> velocity;           ///< interstitial fluid velocity at cell centres
  std::vector<double> pressure;         ///< pressure including its hydrostatic part (Pa)
  std::vector<double> void_fraction;    ///< alpha_f
  std::vector<Vec3> particle_velocity;  ///< drag-weighted mean particle velocity <u_p> (A3)
  std::vector<double> exchange;         ///< K_pf (A4), kg/(m3 s)
};

/// Statistics of the last fluid step.
struct FluidStepReport {
  int iterations = 0;           ///< pressure solver iterations
  double residual = 0.0;        ///< final relative residual
  long long clamped_cells = 0;  ///< cells whose void fraction was raised to alpha_min
  double cfl = 0.0;             ///< max |u| dt / h
};

/// Base of every fluid grid style.
class FluidGrid {
 public:
  virtual ~FluidGrid() = default;
  [[nodiscard]] virtual const char* style() const = 0;
  [[nodiscard]] const FluidSettings& settings() const { return settings_; }
  FluidSettings& settings() { return settings_; }
  /// The condition on face 2*d + side (d = 0, 1, 2 for x, y, z; side 0 lo, 1 hi).
  [[nodiscard]] const FaceCondition& face(int index) const { return faces_[static_cast<std::size_t>(index)]; }
  void set_face(int index, const FaceCondition& condition) {
    faces_[static_cast<std::size_t>(index)] = condition;
  }

  /// Checks the grid against the box and the particles' periodic flags (ScriptError on a
  /// mismatch), sets the gravity the fluid sees, and prepares the solver.
  virtual void setup(const Domain& domain, const Vec3& gravity) = 0;
  /// The smallest cell edge (m).
  [[nodiscard]] virtual double min_cell() const = 0;
  /// True when the grid covers the point (particles whose centre it does not cover are not
  /// coupled: no volume, no fluid force).
  [[nodiscard]] bool contains(const Vec3& x) const { return overlaps(x, 0.0); }
  /// True when a sphere of radius r at x reaches into the grid (it takes up fluid volume).
  /// Inline and not virtual: the coupling asks it for every particle.
  [[nodiscard]] bool overlaps(const Vec3& x, double r) const {
    for (int d = 0; d < 3; ++d)
      if (faces_[static_cast<std::size_t>(2 * d)].kind != FaceKind::Periodic &&
          (x[d] < lo_[d] - r || x[d] >= hi_[d] + r))
        return false;
    return true;
  }
  /// The number of cells.
  [[nodiscard]] virtual std::size_t cell_count() const = 0;

  /// Void fraction alpha_f of every cell from the particles (the next step's), each clamped to
  /// at least alpha_min; returns the number of clamped cells. Parts of spheres beyond a face of
  /// a region grid inside the box do not count.
  virtual long long set_void_fraction(const std::vector<CoupledParticle>& particles, VoidFractionMode mode,
                                      double alpha_min) = 0;
  /// Makes the void fraction of the next step the current one (after the first coupling).
  virtual void accept_void_fraction() = 0;

  /// Interpolation to particle centres: the fluid velocity always; the void fraction for the
  /// drag law (`Gather::Drag`); the force density of the fluid stress less its hydrostatic
  /// part, div T - grad p', for the particle force (`Gather::Stress`); or all three.
  enum class Gather { Drag, Stress, All };
  struct AtParticle {
    Vec3 velocity;
    double void_fraction = 1.0;
    Vec3 stress;  ///< div T - grad p' (N/m3)
  };
  virtual void interpolate(const std::vector<CoupledParticle>& particles, std::vector<AtParticle>& out,
                           Gather what = Gather::All) const = 0;

  /// The drag exchange of one coupling step: particle i feels beta_i (u_f(x_i) - u_i) and the
  /// fluid the opposite, spread with the interpolation weights, treated implicitly in the fluid
  /// velocity (Eqs. A3, A4). Clears the previous exchange.
  virtual void set_exchange(const std::vector<CoupledParticle>& particles,
                            const std::vector<double>& beta) = 0;
  /// Advances the fluid by dt (projection step); throws ScriptError when the pressure solver
  /// does not converge (naming `step`).
  virtual FluidStepReport advance(double dt, long long step) = 0;
  /// Sum over the fluid of the drag force density times volume (N) for the last exchange, at
  /// the current velocity: minus the drag on the particles.
  [[nodiscard]] virtual Vec3 exchange_force_on_fluid() const = 0;

  /// The cell-centred fields for output.
  [[nodiscard]] virtual FluidSnapshot snapshot() const = 0;
  /// Fluid kinetic energy by direction, (1/2) V_fc sum rho_f u_d^2 (Jing et al., Eq. 6b).
  [[nodiscard]] virtual Vec3 kinetic_energy() const = 0;

  /// The fields for a restart file, and back (a size mismatch is a ScriptError).
  [[nodiscard]] virtual std::string save_state() const = 0;
  virtual void restore_state(const std::string& bytes) = 0;

 protected:
  FluidSettings settings_;
  std::array<FaceCondition, 6> faces_{};
  Vec3 lo_, hi_;  ///< the corners of what the grid covers (set by the style)
};

/// What a grid style constructor gets: the arguments after the style.
struct FluidGridContext {
  Arguments& args;
  Simulation& sim;
};

using FluidGridRegistry = Registry<FluidGrid, FluidGridContext&>;
FluidGridRegistry make_fluid_grid_registry();

/// The face index (0..5) for "xlo" ... "zhi", or -1.
int face_index(const std::string& name);
/// "xlo" ... "zhi" for a face index.
const char* face_name(int index);

class Interpreter;
/// Registers fluid_grid and fluid_boundary.
void register_fluid_commands(Interpreter& interpreter);

}  // namespace talus
