// Compiled with -ffp-contract=off (src/CMakeLists.txt): no fused multiply-add may change a bit.
#include "contact/hertz_lanes.h"

#include <cmath>

namespace talus {

// One clone per instruction set; the dynamic loader picks the best the processor has.
__attribute__((target_clones("avx512f", "avx2", "default"))) void evaluate_hertz_lanes(HertzLanes& c,
                                                                                       double dt) {
#pragma omp simd
  for (int l = 0; l < HertzLanes::kWidth; ++l) {
    // Geometry: n = (x_i - x_j) / r, delta = r_i + r_j - r, R* = r_i r_j / (r_i + r_j), 1/m* = 1/m_i + 1/m_j.
    const double r = std::sqrt(c.dx[l] * c.dx[l] + c.dy[l] * c.dy[l] + c.dz[l] * c.dz[l]);
    const double inverse_r = 1.0 / r;
    const double nx = inverse_r * c.dx[l], ny = inverse_r * c.dy[l], nz = inverse_r * c.dz[l];
    const double radsum = c.radius_i[l] + c.radius_j[l];
    const double delta = radsum - r;
    const double r_eff = c.radius_i[l] * c.radius_j[l] / radsum;
    const double m_eff = 1.0 / (c.inverse_mass_i[l] + c.inverse_mass_j[l]);
    // Hertz: k_n = 4/3 Y* sqrt(R* delta), k_t = 8 G* sqrt(R* delta), gamma = damping sqrt(sqrt(R* delta) m*).
    const double root = std::sqrt(r_eff * delta);
    const double kn = 4.0 / 3.0 * c.y_star[l] * root;
    const double kt = 8.0 * c.g_star[l] * root;
    const double root_mass = std::sqrt(root * m_eff);
    const double gamma_n = c.damping_n[l] * root_mass;
    const double gamma_t = c.damping_t[l] * root_mass;
    // F_n = k_n delta - gamma_n v_n.
    const double vn = c.vx[l] * nx + c.vy[l] * ny + c.vz[l] * nz;
    const double fn = kn * delta - gamma_n * vn;
    // v_t = v - v_n n + n x (r_i w_i + r_j w_j); xi += v_t dt, projected on the contact plane.
    const double tx = c.vx[l] - vn * nx + (ny * c.wz[l] - nz * c.wy[l]);
    const double ty = c.vy[l] - vn * ny + (nz * c.wx[l] - nx * c.wz[l]);
    const double tz = c.vz[l] - vn * nz + (nx * c.wy[l] - ny * c.wx[l]);
    double sx = c.sx[l] + dt * tx, sy = c.sy[l] + dt * ty, sz = c.sz[l] + dt * tz;
    const double sn = sx * nx + sy * ny + sz * nz;
    sx = sx - sn * nx;
    sy = sy - sn * ny;
    sz = sz - sn * nz;
    // F_t = -k_t xi - gamma_t v_t, or the spring force scaled to mu |F_n| when that is exceeded.
    const double ftx = -kt * sx, fty = -kt * sy, ftz = -kt * sz;
    const double ft2 = ftx * ftx + fty * fty + ftz * ftz;
    const double limit = c.friction[l] * std::fabs(fn);
    const bool sliding = ft2 > limit * limit;
    const double scale = limit / std::sqrt(ft2);
    const double fx_t = sliding ? ftx * scale : ftx - gamma_t * tx;
    const double fy_t = sliding ? fty * scale : fty - gamma_t * ty;
    const double fz_t = sliding ? ftz * scale : ftz - gamma_t * tz;
    c.sx[l] = sliding ? sx * scale : sx;
    c.sy[l] = sliding ? sy * scale : sy;
    c.sz[l] = sliding ? sz * scale : sz;
    c.fx[l] = fn * nx + fx_t;
    c.fy[l] = fn * ny + fy_t;
    c.fz[l] = fn * nz + fz_t;
    // Lever: -(n x F_t).
    c.lx[l] = -(ny * fz_t - nz * fy_t);
    c.ly[l] = -(nz * fx_t - nx * fz_t);
    c.lz[l] = -(nx * fy_t - ny * fx_t);
  }
}

}  // namespace talus
