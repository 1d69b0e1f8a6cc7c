// The fluid solver against analytic answers (validation.md, fluid section): hydrostatic rest,
// plane Poiseuille flow, the pressure drop of a fixed bed (Di Felice's uniform-bed value and
// Ergun), model A against model B, and the void fraction of a known packing.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <sstream>

#include "core/serialize.h"
#include "core/simulation.h"
#include "support/script_runner.h"

namespace talus {
namespace {

using ::testing::HasSubstr;
using testing::ScriptRunner;

constexpr double kPi = std::numbers::pi;

FluidSnapshot snapshot_of(ScriptRunner& runner) {
  return runner.interpreter().simulation().fluid->snapshot();
}

std::size_t cell_at(const FluidSnapshot& s, int i, int j, int k) {
  return static_cast<std::size_t>(i + s.cells[0] * (j + s.cells[1] * k));
}

// A closed tank of water under gravity, with a frozen heap of grains on its floor: the fluid
// stays at rest and its pressure is rho g (H - z), under both models.
void check_hydrostatic(const std::string& model, const std::string& faces = "") {
  ScriptRunner runner;
  runner.run(
      "atom_style sphere\nboundary f f f\nregion box block 0 0.008 0 0.008 0 0.02\ncreate_box 1 box\n"
      "region heap block 0.001 0.007 0.001 0.007 0.0005 0.006\n"
      "create_particles 1 random 60 4 heap diameter constant 0.001 density 2650\n"
      "fix glue all freeze\nfix g all gravity 9.81 vector 0 0 -1\ntimestep 1e-5\nthermo 0\n"
      "fluid_grid uniform cell 0.002 density 1000 viscosity 1e-3 model " +
      model + "\n" + faces + "fix cfd all fluid/couple every 10\nrun 200\n");
  const FluidSnapshot s = snapshot_of(runner);
  double fastest = 0.0, worst = 0.0;
  for (int k = 0; k < s.cells[2]; ++k)
    for (int j = 0; j < s.cells[1]; ++j)
      for (int i = 0; i < s.cells[0]; ++i) {
        const std::size_t at = cell_at(s, i, j, k);
        fastest = std::max(fastest, norm(s.velocity[at]));
        const double depth = 0.02 - (k + 0.5) * 0.002;
        const double expected = 1000.0 * 9.81 * depth;
        worst = std::max(worst, std::abs(s.pressure[at] - expected) / expected);
      }
  EXPECT_LT(fastest, 1e-9) << "model " << model;
  EXPECT_LT(worst, 1e-6) << "model " << model;
  // The grains displace water: some cells are less than all fluid.
  double least = 1.0;
  for (double alpha : s.void_fraction) least = std::min(least, alpha);
  EXPECT_LT(least, 0.99);
}

TEST(UniformGrid, HydrostaticRestUnderModelA) {
  check_hydrostatic("A");
}
TEST(UniformGrid, HydrostaticRestUnderModelB) {
  check_hydrostatic("B");
}
// An open side (outflow at 0 Pa at the level of the top, hydrostatic below) keeps the tank at rest.
TEST(UniformGrid, HydrostaticRestWithAnOpenSide) {
  check_hydrostatic("A", "fluid_boundary xhi outflow 0\n");
}

// Walls at z = 0 and H = 16 cells, gravity g along the periodic x: u(z) = g z (H - z) / (2 nu).
TEST(UniformGrid, PlanePoiseuilleMatchesTheParabolaAtSixteenCells) {
  ScriptRunner runner;
  runner.run(
      "atom_style sphere\nboundary p p f\nregion box block 0 0.002 0 0.002 0 0.016\ncreate_box 1 box\n"
      "fix g all gravity 0.01 vector 1 0 0\ntimestep 0.01\nthermo 0\n"
      "fluid_grid uniform cell 0.001 density 1000 viscosity 0.01\nfix cfd all fluid/couple every 1\nrun "
      "4000\n");
  const FluidSnapshot s = snapshot_of(runner);
  const double nu = 1e-5, g = 0.01, height = 0.016, peak = g * height * height / (8.0 * nu);
  double worst = 0.0;
  for (int k = 0; k < 16; ++k) {
    const double z = (k + 0.5) * 0.001;
    const double expected = g * z * (height - z) / (2.0 * nu);
    worst = std::max(worst, std::abs(s.velocity[cell_at(s, 0, 0, k)].x - expected) / peak);
    EXPECT_NEAR(s.velocity[cell_at(s, 1, 1, k)].y, 0.0, 1e-12);
  }
  std::printf("Poiseuille: largest deviation %.3g of the peak speed\n", worst);
  EXPECT_LT(worst, 0.01) << "largest deviation from the parabola, relative to the peak speed";
}

// A fixed body-centred cubic bed of 1 mm spheres, porosity 0.45, filling cells 3 to 8 of a
// column of 12 cells (2 lattice periods per cell, periodic across), with water entering at the
// bottom at the superficial speed U and leaving at the top.
struct Bed {
  static constexpr double kDiameter = 1e-3, kSolid = 0.55;
  double lattice = std::cbrt(2.0 * kPi / (6.0 * kSolid)) * kDiameter;  // 2 spheres per cube
  double cell = 2.0 * lattice;
  int particles = 0;

  std::string script(const std::string& model, const std::string& drag, double speed, int steps,
                     const std::string& extra = "") {
    std::ostringstream out;
    out.precision(17);
    out << "atom_style sphere\nboundary p p f\nregion box block 0 " << 2 * cell << " 0 " << 2 * cell << " 0 "
        << 12 * cell << "\ncreate_box 1 box\n";
    particles = 0;
    for (int k = 6; k < 18; ++k)
      for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i)
          for (int corner = 0; corner < 2; ++corner) {
            const double shift = corner * 0.5 * lattice + 0.25 * lattice;
            out << "create_particles 1 single " << i * lattice + shift << " " << j * lattice + shift << " "
                << k * lattice + shift << " diameter constant " << kDiameter << " density 2650\n";
            ++particles;
          }
    out << "fix glue all freeze\ntimestep 1e-5\nthermo 0\n"
        << "fluid_grid uniform cell " << cell << " density 1000 viscosity 1e-3 model " << model << "\n"
        << "fluid_boundary zlo inflow 0 0 " << speed << " zhi outflow 0\n"
        << "fix cfd all fluid/couple every 10 drag " << drag << "\n"
        << extra << "run " << steps << "\n";
    return out.str();
  }
};

/// Pressure gradient -dp/dz between the centres of cells `lower` and `upper` (by default 4 and
/// 7, inside the bed).
double bed_gradient(const FluidSnapshot& s, int lower = 4, int upper = 7) {
  double p_lower = 0.0, p_upper = 0.0;
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) {
      p_lower += 0.25 * s.pressure[cell_at(s, i, j, lower)];
      p_upper += 0.25 * s.pressure[cell_at(s, i, j, upper)];
    }
  return (p_lower - p_upper) / ((upper - lower) * s.cell);
}

// Di Felice for a uniform bed (validation.md check 5): dP/L = (3/4)(1-eps) C_d rho eps^(1-chi)
// u^2 / d with u = U/eps and Re = rho d eps u / mu; within 3 %, and within 20 % of Ergun.
TEST(UniformGrid, FixedBedPressureDropIsDiFelicesAndNearErgun) {
  const double speed = 0.005, eps = 1.0 - Bed::kSolid, d = Bed::kDiameter, rho = 1000.0, mu = 1e-3;
  Bed bed;
  ScriptRunner runner;
  runner.run(bed.script("A", "difelice", speed, 300));
  const FluidSnapshot s = snapshot_of(runner);
  const double u = speed / eps, re = rho * d * eps * u / mu;
  const double cd = std::pow(0.63 + 4.8 / std::sqrt(re), 2);
  const double chi = 3.7 - 0.65 * std::exp(-0.5 * std::pow(1.5 - std::log10(re), 2));
  const double di_felice = 0.75 * (1.0 - eps) * cd * rho * std::pow(eps, 1.0 - chi) * u * u / d;
  const double ergun = 150.0 * mu * std::pow(1.0 - eps, 2) * speed / (std::pow(eps, 3) * d * d) +
                       1.75 * rho * (1.0 - eps) * speed * speed / (std::pow(eps, 3) * d);
  const double gradient = bed_gradient(s);
  std::printf("fixed bed: %.6g Pa/m, Di Felice %.6g (ratio %.5f), Ergun %.6g (ratio %.5f)\n", gradient,
              di_felice, gradient / di_felice, ergun, gradient / ergun);
  EXPECT_NEAR(gradient / di_felice, 1.0, 0.03) << gradient << " Pa/m against " << di_felice;
  EXPECT_NEAR(gradient / ergun, 1.0, 0.20) << gradient << " Pa/m against Ergun " << ergun;
  // Inside the bed the interstitial speed is U / eps.
  EXPECT_NEAR(s.velocity[cell_at(s, 0, 0, 5)].z / u, 1.0, 1e-6);
}

// Gidaspow's Ergun branch gives Ergun's pressure drop.
TEST(UniformGrid, FixedBedWithGidaspowGivesErgun) {
  const double speed = 0.005, eps = 1.0 - Bed::kSolid, d = Bed::kDiameter, rho = 1000.0, mu = 1e-3;
  Bed bed;
  ScriptRunner runner;
  runner.run(bed.script("A", "gidaspow", speed, 300));
  const double ergun = 150.0 * mu * std::pow(1.0 - eps, 2) * speed / (std::pow(eps, 3) * d * d) +
                       1.75 * rho * (1.0 - eps) * speed * speed / (std::pow(eps, 3) * d);
  EXPECT_NEAR(bed_gradient(snapshot_of(runner)) / ergun, 1.0, 0.01);
}

// A uniform bed must give the same pressure drop under both models (B: drag / alpha, no
// pressure-gradient force on the particles). The bed's first and last cells (3 and 8) are not
// uniform (grains spill across their outer faces), and the particles of the cells beside them
// (4 and 7) see them through the interpolation: between the centres of cells 4 and 7 the two
// gradients differ by 9.2e-4. Between the uniform cells 5 and 6, whose particles see only bed
// cells, they differ by 8e-5.
TEST(UniformGrid, ModelsAAndBAgreeOnAUniformBed) {
  Bed bed;
  ScriptRunner a, b;
  a.run(bed.script("A", "difelice", 0.005, 300));
  b.run(bed.script("B", "difelice", 0.005, 300));
  EXPECT_NEAR(bed_gradient(snapshot_of(b), 5, 6) / bed_gradient(snapshot_of(a), 5, 6), 1.0, 2e-4);
  EXPECT_NEAR(bed_gradient(snapshot_of(b)) / bed_gradient(snapshot_of(a)), 1.0, 2e-3);
}

// Void fraction of the lattice: exactly 1 - 0.55 in the cells inside the bed, 1 outside, and
// the solid volume summed over the cells equals the particles' volume.
TEST(UniformGrid, VoidFractionOfAKnownPacking) {
  Bed bed;
  ScriptRunner runner;
  runner.run(bed.script("A", "difelice", 0.005, 10));
  const FluidSnapshot s = snapshot_of(runner);
  for (int k = 4; k <= 7; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) EXPECT_NEAR(s.void_fraction[cell_at(s, i, j, k)], 0.45, 1e-12) << k;
  for (int k : {0, 1, 10, 11}) EXPECT_EQ(s.void_fraction[cell_at(s, 0, 0, k)], 1.0) << k;
  double solid = 0.0;
  for (double alpha : s.void_fraction) solid += (1.0 - alpha) * std::pow(s.cell, 3);
  const double volume = bed.particles * kPi * std::pow(Bed::kDiameter, 3) / 6.0;
  EXPECT_NEAR(solid / volume, 1.0, 1e-12);
}

// alpha_min: the bed's cells (0.45) are raised to 0.5 and counted; the others keep their value.
TEST(UniformGrid, VoidFractionBelowAlphaMinIsRaisedAndCounted) {
  Bed bed;
  ScriptRunner runner;
  const std::string output = runner.run(bed.script("A", "difelice alpha_min 0.5", 0.005, 10));
  const FluidSnapshot s = snapshot_of(runner);
  long long raised = 0;
  for (double alpha : s.void_fraction) {
    EXPECT_GE(alpha, 0.5);
    raised += alpha == 0.5 ? 1 : 0;
  }
  for (int k = 4; k <= 7; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) EXPECT_EQ(s.void_fraction[cell_at(s, i, j, k)], 0.5) << k;
  for (int k : {0, 1, 10, 11}) EXPECT_EQ(s.void_fraction[cell_at(s, 0, 0, k)], 1.0) << k;
  EXPECT_GE(raised, 16);
  EXPECT_THAT(output, HasSubstr("cells clamped to alpha_min 0.5: at most " + std::to_string(raised) + ";"));
}

// `void_fraction centre`: a particle at a cell centre takes V / V_cell from that cell alone.
TEST(UniformGrid, CentreVoidFractionPutsTheVolumeInOneCell) {
  ScriptRunner runner;
  runner.run(
      "atom_style sphere\nboundary f f f\nregion box block 0 0.006 0 0.006 0 0.006\ncreate_box 1 box\n"
      "create_particles 1 single 0.0031 0.0029 0.003 diameter constant 0.001 density 2650\nfix glue all "
      "freeze\n"
      "timestep 1e-5\nthermo 0\nfluid_grid uniform cell 0.002\nfix cfd all fluid/couple void_fraction "
      "centre\nrun 10\n");
  const FluidSnapshot s = snapshot_of(runner);
  const double share = kPi * 1e-9 / 6.0 / 8e-9;
  for (std::size_t at = 0; at < s.void_fraction.size(); ++at)
    EXPECT_NEAR(s.void_fraction[at], at == cell_at(s, 1, 1, 1) ? 1.0 - share : 1.0, 1e-14);
}

// A grid over a region: water fills the lower half of the box only. Its hydrostatic pressure
// counts from the top of the water, and a grain above the water falls freely (no fluid force)
// until it enters it.
TEST(UniformGrid, GridOverARegionCoversPartOfTheBox) {
  ScriptRunner runner;
  runner.run(
      "atom_style sphere\nboundary p p f\nregion box block 0 0.008 0 0.008 0 0.02\ncreate_box 1 box\n"
      "create_particles 1 single 0.004 0.004 0.018 diameter constant 0.001 density 2650\n"
      "fix g all gravity 9.81 vector 0 0 -1\nfix move all nve/sphere\ntimestep 1e-5\nthermo 0\n"
      "region water block INF INF INF INF 0 0.01\nfluid_grid uniform cell 0.002 region water\n"
      "fluid_boundary zhi slip\nfix cfd all fluid/couple every 10\nrun 100\n");
  const FluidSnapshot s = snapshot_of(runner);
  EXPECT_EQ(s.cells[2], 5);
  EXPECT_NEAR(s.pressure[cell_at(s, 0, 0, 4)], 1000.0 * 9.81 * 0.001, 1e-9);
  EXPECT_NEAR(s.pressure[cell_at(s, 0, 0, 0)], 1000.0 * 9.81 * 0.009, 1e-9);
  Simulation& sim = runner.interpreter().simulation();
  EXPECT_NEAR(sim.particles.v[0].z, -9.81 * 1e-3, 1e-12);
  EXPECT_EQ(runner.interpreter().evaluator().evaluate("f_cfd[13]"), 0.0);
  // 0.06 s later it is in the water, slowed by drag and buoyancy: below free fall.
  runner.run("run 6000\n");
  EXPECT_LT(sim.particles.x[0].z, 0.0095);
  EXPECT_GT(sim.particles.v[0].z, -9.81 * 0.061);
  EXPECT_GT(runner.interpreter().evaluator().evaluate("f_cfd[13]"), 0.0);
  EXPECT_THAT(
      ScriptRunner().error_of("atom_style sphere\nboundary p p f\nregion box block 0 0.008 0 0.008 0 0.02\n"
                              "create_box 1 box\nregion half block 0 0.004 INF INF INF INF\n"
                              "fluid_grid uniform cell 0.002 region half\n"),
      HasSubstr("must span the box along the periodic direction x"));
}

// A grain part-way into the water of a region grid: the water holds exactly the spherical cap
// below its surface (the fraction (zeta + r)^2 (2r - zeta) / (4 r^3) with zeta = -0.3 r),
// so the void fraction changes continuously as grains enter.
TEST(UniformGrid, GrainEnteringTheWaterDisplacesItsCapBelowTheSurface) {
  ScriptRunner runner;
  runner.run(
      "atom_style sphere\nboundary p p f\nregion box block 0 0.008 0 0.008 0 0.02\ncreate_box 1 box\n"
      "create_particles 1 single 0.003 0.003 0.01015 diameter constant 0.001 density 2650\nfix glue all "
      "freeze\n"
      "fix g all gravity 9.81 vector 0 0 -1\ntimestep 1e-5\nthermo 0\n"
      "region water block INF INF INF INF 0 0.01\nfluid_grid uniform cell 0.002 region water\n"
      "fluid_boundary zhi slip\nfix cfd all fluid/couple every 10\nrun 10\n");
  const FluidSnapshot s = snapshot_of(runner);
  double solid = 0.0;
  for (double alpha : s.void_fraction) solid += (1.0 - alpha) * std::pow(s.cell, 3);
  const double cap = 0.7 * 0.7 * 2.3 / 4.0 * kPi * 1e-9 / 6.0;
  EXPECT_NEAR(solid / cap, 1.0, 1e-9);
  // Its centre is above the water: no fluid force on it.
  EXPECT_EQ(runner.interpreter().evaluator().evaluate("f_cfd[13]"), 0.0);
}

// The grid keeps each particle's stencils while it stays put; a particle that moves gets new
// ones: its volume leaves the cells it left, and what it sees there is what a fresh grid that
// never saw it elsewhere gives, to the last bit.
TEST(UniformGrid, StencilsFollowAParticleThatMoves) {
  const std::string script =
      "atom_style sphere\nboundary f f p\nregion box block 0 0.008 0 0.008 0 0.004\ncreate_box 1 box\n"
      "fluid_grid uniform cell 0.002\n";
  ScriptRunner moved, fresh;
  moved.run(script);
  fresh.run(script);
  Simulation& sim = moved.interpreter().simulation();
  FluidGrid& grid = *sim.fluid;
  FluidGrid& other = *fresh.interpreter().simulation().fluid;
  grid.setup(sim.domain, Vec3{});
  other.setup(sim.domain, Vec3{});
  std::vector<CoupledParticle> one{CoupledParticle{Vec3{0.0021, 0.0019, 0.0031}, Vec3{}, 0.001}};
  std::vector<CoupledParticle> there{CoupledParticle{Vec3{0.0057, 0.0063, 0.0008}, Vec3{}, 0.001}};
  std::vector<FluidGrid::AtParticle> at, at_fresh;
  grid.set_void_fraction(one, VoidFractionMode::Divided, 0.3);
  grid.accept_void_fraction();
  grid.interpolate(one, at);
  one = there;
  grid.set_void_fraction(one, VoidFractionMode::Divided, 0.3);
  grid.accept_void_fraction();
  other.set_void_fraction(there, VoidFractionMode::Divided, 0.3);
  other.accept_void_fraction();
  EXPECT_EQ(grid.snapshot().void_fraction, other.snapshot().void_fraction);
  // The cells around the first place are all water again.
  const FluidSnapshot s = grid.snapshot();
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) EXPECT_EQ(s.void_fraction[cell_at(s, 1 - i, 1 - j, 1)], 1.0);
  grid.interpolate(one, at);
  other.interpolate(there, at_fresh);
  EXPECT_EQ(at[0].void_fraction, at_fresh[0].void_fraction);
  EXPECT_LT(at[0].void_fraction, 1.0);
}

// The fields of a uniform grid of n cells of edge h from the box corner `lo`, set from
// functions of the position, through restore_state: face velocity and stress of component c
// at face centre x, velocity(c, x) and stress(c, x); void fraction alpha(x) at cell centres.
// (The state holds the padded face arrays: two ghost layers each side, one face more along the
// component; a wrong size is a ScriptError, so a change of layout fails this test loudly.)
template <class Velocity, class Stress, class Alpha>
std::string grid_state(std::array<int, 3> n, double h, Vec3 lo, Velocity velocity, Stress stress,
                       Alpha alpha) {
  constexpr int kGhost = 2;
  StateWriter out;
  for (int d = 0; d < 3; ++d) out.put<std::int32_t>(n[d]);
  out.put(h);
  for (int c = 0; c < 3; ++c) {
    std::array<int, 3> dims{};
    for (int d = 0; d < 3; ++d) dims[d] = n[d] + (c == d ? 1 : 0) + 2 * kGhost;
    std::vector<double> u, force;
    for (int k = 0; k < dims[2]; ++k)
      for (int j = 0; j < dims[1]; ++j)
        for (int i = 0; i < dims[0]; ++i) {
          const std::array<int, 3> node{i, j, k};
          Vec3 x;
          for (int d = 0; d < 3; ++d) x[d] = lo[d] + (node[d] - kGhost + (c == d ? 0.0 : 0.5)) * h;
          u.push_back(velocity(c, x));
          force.push_back(stress(c, x));
        }
    const std::vector<double> zero(u.size(), 0.0);
    out.put_vector(u);
    out.put_vector(force);
    out.put_vector(zero);  // exchange K
    out.put_vector(zero);  // K U_p
  }
  std::vector<double> p, alpha_cells;
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) {
        p.push_back(0.0);
        alpha_cells.push_back(alpha(Vec3{lo.x + (i + 0.5) * h, lo.y + (j + 0.5) * h, lo.z + (k + 0.5) * h}));
      }
  out.put_vector(p);
  out.put_vector(alpha_cells);
  out.put<std::uint8_t>(1);
  return out.bytes();
}

// The particles see the fluid through the cell centres: a velocity, stress and void fraction
// linear in space are interpolated exactly wherever a particle's eight cells are interior
// (each component at a centre is the mean of its two faces, which is exact for a linear field).
// The drag reaction is spread by the transpose of the interpolation: for one particle of
// velocity v the force on the fluid, sum over faces V K (U_p - u), is minus beta (u_f(x) - v)
// to rounding, also against the walls, where the interpolation takes only interior faces.
TEST(UniformGrid, ParticlesSeeLinearFlowExactlyAndTheExchangeIsItsTranspose) {
  const std::string script =
      "atom_style sphere\nboundary f f p\nregion box block 0 0.012 0 0.010 0 0.008\ncreate_box 1 box\n"
      "fluid_grid uniform cell 0.002\n";
  ScriptRunner runner;
  runner.run(script);
  Simulation& sim = runner.interpreter().simulation();
  FluidGrid& grid = *sim.fluid;
  grid.setup(sim.domain, Vec3{});
  // z is periodic: the fields are linear in x and y only there.
  const auto velocity = [](int c, const Vec3& x) { return 0.01 * (c + 1) + 3.0 * x.x - 2.0 * c * x.y; };
  const auto stress = [](int c, const Vec3& x) { return 50.0 * (c - 1) + 900.0 * x.y - 400.0 * x.x; };
  const auto alpha = [](const Vec3& x) { return 0.5 + 20.0 * x.x + 10.0 * x.y; };
  grid.restore_state(grid_state({6, 5, 4}, 0.002, Vec3{}, velocity, stress, alpha));
  // Centres between the centres of the second and the second last cells in x and y.
  std::vector<CoupledParticle> inside{
      CoupledParticle{Vec3{0.0031, 0.0042, 0.0013}, Vec3{}, 0.001},
      CoupledParticle{Vec3{0.0088, 0.0030, 0.0079}, Vec3{}, 0.001},
      CoupledParticle{Vec3{0.0060, 0.0069, 0.0040}, Vec3{}, 0.001},
  };
  std::vector<FluidGrid::AtParticle> at;
  grid.interpolate(inside, at);
  for (std::size_t i = 0; i < inside.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(at[i].velocity[c], velocity(c, inside[i].x), 1e-15)
          << "particle " << i << " component " << c;
      EXPECT_NEAR(at[i].stress[c], stress(c, inside[i].x), 1e-12) << "particle " << i << " component " << c;
    }
    EXPECT_NEAR(at[i].void_fraction, alpha(inside[i].x), 1e-15) << "particle " << i;
  }
  // One particle at a time, inside and against the walls at x = 0, y = 0 and y = 0.010.
  const std::vector<Vec3> places{inside[0].x, Vec3{0.0004, 0.0006, 0.0011}, Vec3{0.0035, 0.0097, 0.0077},
                                 Vec3{0.0117, 0.0021, 0.0049}};
  for (const Vec3& place : places) {
    const std::vector<CoupledParticle> one{CoupledParticle{place, Vec3{0.002, -0.001, 0.0005}, 0.001}};
    grid.interpolate(one, at, FluidGrid::Gather::Drag);
    const double beta = 2.5e-4;
    grid.set_exchange(one, {beta});
    const Vec3 on_particle = beta * (at[0].velocity - one[0].v);
    const Vec3 on_fluid = grid.exchange_force_on_fluid();
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(on_fluid[c], -on_particle[c], 1e-14 * norm(on_particle))
          << "at x " << place.x << " component " << c;
  }
}

// The pressure solver reports failure with the step and the residual.
TEST(UniformGrid, UnconvergedPressureSolveIsAnErrorNamingTheStep) {
  Bed bed;
  ScriptRunner runner;
  const std::string script = bed.script("A", "difelice", 0.005, 20);
  std::string tight = script;
  tight.replace(tight.find("model A"), 7, "model A tolerance 1e-15 max_iterations 1");
  const std::string error = runner.error_of(tight);
  EXPECT_THAT(error, HasSubstr("pressure solver did not converge at step 10"));
  EXPECT_THAT(error, HasSubstr("residual"));
}

}  // namespace
}  // namespace talus
