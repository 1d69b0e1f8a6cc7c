#include "contact/pair_granular.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <numbers>

#include "contact/hertz_lanes.h"
#include "core/error.h"
#include "core/parallel.h"
#include "core/simulation.h"

namespace talus {

PairCoefficients make_pair_coefficients(double youngs_i, double poisson_i, double youngs_j, double poisson_j,
                                        double restitution, double friction, double rolling_friction,
                                        double rolling_damping) {
  PairCoefficients c;
  c.y_star = 1.0 / ((1.0 - poisson_i * poisson_i) / youngs_i + (1.0 - poisson_j * poisson_j) / youngs_j);
  c.g_star = 1.0 / (2.0 * (2.0 - poisson_i) * (1.0 + poisson_i) / youngs_i +
                    2.0 * (2.0 - poisson_j) * (1.0 + poisson_j) / youngs_j);
  const double log_e = std::log(restitution);
  const double pi2 = std::numbers::pi * std::numbers::pi;
  c.beta = log_e / std::sqrt(log_e * log_e + pi2);
  constexpr double kDampingFactor = -1.8257418583505538;  // -2 sqrt(5/6)
  c.damping_n = kDampingFactor * c.beta * std::sqrt(2.0 * c.y_star);
  c.damping_t = kDampingFactor * c.beta * std::sqrt(8.0 * c.g_star);
  // e = 1: no damping (beta = 0); the Hooke denominator is then infinite.
  c.hooke_damping = restitution < 1.0 ? 1.0 + pi2 / (log_e * log_e) : HUGE_VAL;
  c.friction = friction;
  c.rolling_friction = std::isnan(rolling_friction) ? 0.0 : rolling_friction;
  c.rolling_damping = std::isnan(rolling_damping) ? 0.0 : rolling_damping;
  return c;
}

void PairGranular::setup(const MaterialTable& materials) {
  const bool rolling = settings_.rolling != RollingModel::None;
  materials.check_complete(rolling, settings_.rolling == RollingModel::ElasticPlastic);
  if (settings_.normal == NormalModel::Hooke && !(settings_.characteristic_velocity > 0.0))
    throw ScriptError(
        "the Hooke model needs a characteristic velocity > 0 (pair_style hooke/history velocity V, or "
        "fix property/global characteristicVelocity scalar V)");
  ntypes_ = materials.ntypes();
  table_.assign(static_cast<std::size_t>(ntypes_ * ntypes_), PairCoefficients{});
  for (int i = 1; i <= ntypes_; ++i)
    for (int j = 1; j <= ntypes_; ++j)
      table_[static_cast<std::size_t>((i - 1) * ntypes_ + (j - 1))] =
          make_pair_coefficients(materials.youngs(i), materials.poisson(i), materials.youngs(j),
                                 materials.poisson(j), materials.restitution(i, j), materials.friction(i, j),
                                 materials.rolling_friction(i, j), materials.rolling_damping(i, j));
  // One set of Hertz constants for every type pair (the pair loop then loads them once).
  uniform_hertz_ =
      !table_.empty() && std::all_of(table_.begin(), table_.end(), [&](const PairCoefficients& c) {
        const PairCoefficients& first = table_.front();
        return c.y_star == first.y_star && c.g_star == first.g_star && c.damping_n == first.damping_n &&
               c.damping_t == first.damping_t && c.friction == first.friction;
      });
}

PairCoefficients PairGranular::wall_coefficients(const MaterialTable& materials, int type_i,
                                                 int type_w) const {
  return make_pair_coefficients(
      materials.youngs(type_i), materials.poisson(type_i), materials.youngs(type_w),
      materials.poisson(type_w), materials.restitution(type_i, type_w), materials.friction(type_i, type_w),
      materials.rolling_friction(type_i, type_w), materials.rolling_damping(type_i, type_w));
}

namespace {

/// The pair loop for one contact law. Pass 1 runs over rows (the pairs of each first particle
/// i, owned by one thread), sums the forces on i and keeps each pair's force for its second
/// particle; pass 2 adds those to the second particles through their incidence lists. Both sums run in the
/// order of the partners' global ids, so the result does not depend on the number of threads, on the memory
/// order of the particles or on when the list was built.
template <NormalModel Normal, RollingModel Rolling>
void compute_pairs(Simulation& sim, const PairGranular& pair) {
  ParticleStore& P = sim.particles;
  NeighborList& list = sim.neighbors;
  list.drop_mirrors();  // only the Hertz loop uses them
  // Zero for every pair at the first evaluation after a build (or after the Hertz loop, which
  // empties it); from then on each pair's entry is zero whenever it is not in contact.
  if (list.pair_result.size() != list.pair_count() || list.pair_result_build != list.builds()) {
    list.pair_result.assign(list.pair_count(), PairResult{});
    list.pair_result_build = list.builds();
  }
  const Domain& domain = sim.domain;
  const double dt = sim.dt;
  const double v_char = pair.settings().characteristic_velocity;
  const auto n = static_cast<std::ptrdiff_t>(P.size());

  // Every row writes only its own pairs, so the assignment of rows to threads never changes a
  // result; the spatial sort makes the static slabs evenly loaded.
  parallel_for(n, kParallelMinimum, [&](std::ptrdiff_t i) {
    Vec3 force_i, torque_i;
    const Vec3 xi = P.x[i];
    const double ri = P.radius[i];
    const double inv_i = P.frozen[i] ? 0.0 : P.inv_mass[i];
    const int type_i = P.type[i];
    // Loaded once per row: the stores below (history, pair forces) could alias them otherwise.
    const Vec3 vi = P.v[i];
    const Vec3 wi = P.omega[i];
    const Vec3 spin_i = ri * wi;
    for (std::uint32_t p = list.row_offset[i]; p < list.row_offset[i + 1]; ++p) {
      const std::uint32_t j = list.second[p];
      const Vec3 del = domain.minimum_image(xi - P.x[j]);
      const double r2 = norm2(del);
      const double radsum = ri + P.radius[j];
      if (r2 >= radsum * radsum) {
        if (list.touching[p]) {  // the contact just opened: its history and its results are cleared
          list.touching[p] = 0;
          list.shear[p] = Vec3{};
          if constexpr (Rolling == RollingModel::ElasticPlastic) list.roll[p] = Vec3{};
          list.pair_result[p] = PairResult{};
          if constexpr (Rolling != RollingModel::None) list.pair_rolling[p] = Vec3{};
        }
        continue;
      }
      list.touching[p] = 1;
      const double r = std::sqrt(r2);
      ContactState s;
      s.n = (1.0 / r) * del;
      s.delta = radsum - r;
      s.r_eff = ri * P.radius[j] / radsum;
      // 1/m* = 1/m_i + 1/m_j, a frozen particle counting as infinitely heavy (1/m = 0).
      const double inv_j = P.frozen[j] ? 0.0 : P.inv_mass[j];
      s.m_eff = effective_mass(inv_i, inv_j);
      if constexpr (Rolling == RollingModel::ElasticPlastic) {
        // I_r: effective rolling inertia, 1/I_r = sum over the two spheres of 1/(I + m r^2)
        // with I + m r^2 = 1.4 m r^2 for a solid sphere.
        const double ai = P.frozen[i] ? 0.0 : 1.0 / (1.4 * P.mass[i] * ri * ri);
        const double aj = P.frozen[j] ? 0.0 : 1.0 / (1.4 * P.mass[j] * P.radius[j] * P.radius[j]);
        s.rolling_inertia = 1.0 / (ai + aj);
      } else {
        s.rolling_inertia = 0.0;
      }
      s.v_rel = vi - P.v[j];
      s.w_sum = spin_i + P.radius[j] * P.omega[j];
      if constexpr (Rolling != RollingModel::None) s.w_rel = wi - P.omega[j];
      Vec3 no_rolling_history;
      Vec3& roll = Rolling == RollingModel::ElasticPlastic ? list.roll[p] : no_rolling_history;
      const ContactResult result = evaluate_contact<Normal, Rolling>(s, pair.coefficients(type_i, P.type[j]),
                                                                     v_char, dt, list.shear[p], roll);
      force_i += result.force;
      torque_i += ri * result.lever;
      if constexpr (Rolling != RollingModel::None) torque_i += result.rolling_torque;
      list.pair_result[p] = PairResult{result.force, result.lever};
      if constexpr (Rolling != RollingModel::None) list.pair_rolling[p] = result.rolling_torque;
    }
    P.f[i] += force_i;
    P.torque[i] += torque_i;
  });

  parallel_for(n, kParallelMinimum, [&](std::ptrdiff_t k) {
    Vec3 force, torque;
    const double radius = P.radius[k];
    for (std::uint32_t e = list.incidence_offset[k]; e < list.incidence_offset[k + 1]; ++e) {
      const std::uint32_t p = list.incidence[e];
      force -= list.pair_result[p].force;  // zero for pairs not in contact
      torque += radius * list.pair_result[p].lever;
      if constexpr (Rolling != RollingModel::None) torque -= list.pair_rolling[p];
    }
    P.f[k] += force;
    P.torque[k] += torque;
  });
}

/// What phase 1 of the Hertz pair loop found in a range of pairs.
struct TouchCounts {
  std::size_t contacts = 0, opened = 0;
};

/// Phase 1 of the Hertz pair loop for the `count` pairs from number `first_pair`: whether each
/// touches now, |x_i - x_j|^2 (minimum image) < (r_i + r_j)^2, written over its flag in
/// `touching`; the touching pairs are listed in `contacts` and those that touched before and
/// no longer do in `opened` (branch-free compactions: every pair is written at the end of
/// each list, which grows by one when the pair belongs there). One loop per combination of
/// periodic directions (Px, Py, Pz), so that the others cost nothing.
template <bool Px, bool Py, bool Pz>
TouchCounts find_touching_in(const std::uint32_t* __restrict first, const std::uint32_t* __restrict second,
                             const Vec3* __restrict x, const double* __restrict radius, const Vec3 length,
                             std::uint32_t first_pair, std::size_t count, std::uint8_t* __restrict touching,
                             std::uint32_t* __restrict contacts, std::uint32_t* __restrict opened) {
  std::size_t touching_count = 0, opened_count = 0;
  for (std::size_t q = 0; q < count; ++q) {
    const std::uint32_t i = first[q], j = second[q];
    const double radsum = radius[i] + radius[j];
    Vec3 del = x[i] - x[j];
    // Only |del| matters here.
    if constexpr (Px) del.x = MinimumImage::folded_magnitude(del.x, length.x);
    if constexpr (Py) del.y = MinimumImage::folded_magnitude(del.y, length.y);
    if constexpr (Pz) del.z = MinimumImage::folded_magnitude(del.z, length.z);
    const std::uint8_t now = norm2(del) < radsum * radsum ? 1 : 0;
    const std::uint8_t before = touching[q];
    touching[q] = now;
    const auto pair = first_pair + static_cast<std::uint32_t>(q);
    contacts[touching_count] = pair;
    touching_count += now;
    opened[opened_count] = pair;
    opened_count += before & (now ^ 1u);
  }
  return {touching_count, opened_count};
}

TouchCounts find_touching(const std::uint32_t* first, const std::uint32_t* second, const Vec3* x,
                          const double* radius, const MinimumImage& image, std::uint32_t first_pair,
                          std::size_t count, std::uint8_t* touching, std::uint32_t* contacts,
                          std::uint32_t* opened) {
  const auto run = [&](auto px, auto py, auto pz) {
    return find_touching_in<decltype(px)::value, decltype(py)::value, decltype(pz)::value>(
        first, second, x, radius, image.length, first_pair, count, touching, contacts, opened);
  };
  using Yes = std::true_type;
  using No = std::false_type;
  const int mask = (image.periodic[0] ? 1 : 0) | (image.periodic[1] ? 2 : 0) | (image.periodic[2] ? 4 : 0);
  switch (mask) {
    case 0: return run(No{}, No{}, No{});
    case 1: return run(Yes{}, No{}, No{});
    case 2: return run(No{}, Yes{}, No{});
    case 3: return run(Yes{}, Yes{}, No{});
    case 4: return run(No{}, No{}, Yes{});
    case 5: return run(Yes{}, No{}, Yes{});
    case 6: return run(No{}, Yes{}, Yes{});
    default: return run(Yes{}, Yes{}, Yes{});
  }
}

/// The work of a thread's rows in a step, counted in pairs: a pair costs its overlap test and
/// its term in the second particle's sum, a contact its gather, its evaluation in a lane and
/// its stores (kContactCost pairs), and a particle its row sums and its integration, which
/// follows the same split (NeighborList::particle_share; kParticleCost pairs). Instruction
/// counts of the benchmark collapse give about 3 and 3 for the two; the particle weight was
/// lowered to 1 from the threads' sample counts on two threads (busy 1447 and 1526 samples,
/// against 1292 and 1393 with 0 and 1551 and 1321 with 3).
constexpr std::size_t kContactCost = 3;
constexpr std::size_t kParticleCost = 1;
/// The share of the work a new split must move to replace the old one and its mirror pairs
/// (making them and the border plan costs about half an evaluation). Above the noise of the
/// threads' measured speeds, which moved a split by 0.5 to 1.5 % every few intervals to no avail:
/// on the benchmark collapse 0.5 % made 170 to 210 new splits in 20 000 steps and 1.5 % made
/// 30 to 45 (21 builds), two threads 1.4 % faster (8 rounds, session 22).
constexpr double kSplitTolerance = 0.015;

/// The rows of each thread for the Hertz pair loop, list.row_split[0..threads]: contiguous,
/// starting at multiples of NeighborList::kRowAlignment,
/// with work (pairs + kContactCost x contacts + kParticleCost x particles) in proportion to
/// the threads' speeds (list.thread_speed: even on a quiet machine), the contacts counted in
/// the previous evaluation's lists (each in increasing pair order, the threads' lists one after
/// the other). After a rebuild renumbered the pairs the count is only an estimate: the split
/// moves work between the threads, never a result. Each thread's work goes to
/// list.thread_work, for the speeds after the evaluation.
/// With `keep_close` a split already made for n particles and this many threads is kept when
/// the new one would move less than kSplitTolerance of the work (its mirror pairs then stay).
void hertz_row_split(NeighborList& list, std::ptrdiff_t n, std::size_t threads, bool keep_close) {
  std::vector<ContactScratch>& scratch = list.contact_scratch;
  if (scratch.size() < threads) scratch.resize(threads);
  const std::size_t lists = std::min(list.contact_lists, scratch.size());
  auto contacts_below = [&](std::uint32_t pair) {
    std::size_t below = 0;
    for (std::size_t t = 0; t < lists; ++t) {
      const std::vector<std::uint32_t>& pairs = scratch[t].pair;
      const auto end = pairs.begin() + static_cast<std::ptrdiff_t>(std::min(scratch[t].count, pairs.size()));
      below += static_cast<std::size_t>(std::lower_bound(pairs.begin(), end, pair) - pairs.begin());
    }
    return below;
  };
  auto cost_below = [&](std::ptrdiff_t row) {
    const std::uint32_t pair = list.row_offset[static_cast<std::size_t>(row)];
    return static_cast<std::size_t>(pair) + kContactCost * contacts_below(pair) +
           kParticleCost * static_cast<std::size_t>(row);
  };
  const bool have_split =
      list.row_split.size() == threads + 1 && list.row_split.back() == static_cast<std::size_t>(n);
  std::vector<std::size_t> split(threads + 1, static_cast<std::size_t>(n));
  split[0] = 0;
  const std::size_t total = cost_below(n);
  // Shares in proportion to the threads' speeds (even until they are measured).
  std::vector<double>& speed = list.thread_speed;
  if (speed.size() != threads) speed.assign(threads, 1.0);
  double speed_total = 0.0;
  for (const double s : speed) speed_total += s;
  double speed_below = 0.0;
  for (std::size_t t = 1; t < threads; ++t) {
    speed_below += speed[t - 1];
    const auto target = static_cast<std::size_t>(static_cast<double>(total) * (speed_below / speed_total));
    // The first row whose cost before it reaches the target.
    std::ptrdiff_t lo = static_cast<std::ptrdiff_t>(split[t - 1]), hi = n;
    while (lo < hi) {
      const std::ptrdiff_t mid = lo + (hi - lo) / 2;
      if (cost_below(mid) < target)
        lo = mid + 1;
      else
        hi = mid;
    }
    // To the nearest multiple of kRowAlignment (fix freeze's blocks are then one thread's).
    constexpr std::ptrdiff_t align = NeighborList::kRowAlignment;
    const std::ptrdiff_t aligned = std::min(n, (lo + align / 2) / align * align);
    split[t] = static_cast<std::size_t>(std::max(aligned, static_cast<std::ptrdiff_t>(split[t - 1])));
  }
  if (keep_close && have_split) {
    double moved = 0.0;
    for (std::size_t t = 1; t < threads; ++t)
      moved = std::max(
          moved, std::fabs(static_cast<double>(cost_below(static_cast<std::ptrdiff_t>(split[t]))) -
                           static_cast<double>(cost_below(static_cast<std::ptrdiff_t>(list.row_split[t])))));
    if (moved <= kSplitTolerance * static_cast<double>(total)) split = list.row_split;
  }
  list.row_split = std::move(split);
  list.contact_lists = threads;
  list.thread_work.resize(threads);
  list.thread_busy.assign(threads, 0.0);
  std::size_t work_below = 0;
  for (std::size_t t = 0; t < threads; ++t) {
    const std::size_t work_to = cost_below(static_cast<std::ptrdiff_t>(list.row_split[t + 1]));
    list.thread_work[t] = static_cast<double>(work_to - work_below);
    work_below = work_to;
  }
}

/// The Hertz pair loop without rolling resistance (the paper's contact law), with the contacts
/// evaluated eight at a time in SIMD lanes (hertz_lanes.h). One parallel region with no
/// barrier; each thread owns a contiguous range of rows (pairs by first particle) and
///   1. finds which of its pairs and of its mirror pairs (NeighborList::make_mirrors: the pairs
///      of other threads' rows whose second particle is in its rows) touch (a branch-free
///      compaction into its list of contacts; contacts that just opened have their history
///      cleared) and evaluates its contacts in blocks of eight, each pair keeping its
///      updated history, and its force and lever going to the thread's list of results, in
///      contact order (ContactScratch::result; NeighborList::contact_slot finds them by pair);
///   2. sums, per particle of its rows, the pairs where the particle is first, then those where
///      it is second (incidence list, with the mirrors in place of other threads' pairs).
/// Results kept by contact rather than by pair: a step touches 48 bytes of them for each contact
/// instead of each pair (about 3 pairs a contact in the benchmark collapse; one thread 3 %
/// faster, bench/README.md, session 20).
/// 1/m as the contacts see it (0 for a frozen particle) is set at each build
/// (NeighborList::contact_inverse_mass), not each step: a value written again, even the same,
/// takes the cache line from the other cores that read it.
/// A thread's contacts are its own rows' pairs and its mirrors, whose particles and history it
/// touched in the step before: evaluating another thread's share, or summing the results of
/// pairs another thread evaluated, would pass those cache lines between the cores. (In the
/// benchmark collapse on two cores far apart, the mirrors took the particles' sums from 1.33x
/// to 1.0x the one-thread cost, for 3 % more contacts evaluated.) The rows are split so that
/// their work (pairs, contacts of the previous evaluation, particles) is in proportion to the
/// speed each thread showed in the steps before (its work over the time it was busy:
/// hertz_row_split and NeighborList::update_thread_speeds), and the integrator takes the same
/// split.
/// Every sum runs in the order of compute_pairs (partners by global id, from zero forces), and a
/// lane computes what the scalar code computes, so the two loops give the same bits, for any
/// number of threads and any split.
/// With FromZero the particles' sums are set rather than added, and `body` (when given) is
/// added to each of its group's particles that are not frozen, as fix gravity adds it.
/// With `rows`, each thread then does rows->after_sums on its rows and rows->after_reads: at
/// once on its interior (the rows whose particles no other thread reads: NeighborList::
/// plan_border_traffic), and on the rest once every thread that reads them has finished its
/// evaluation (ContactScratch::done_reading), in place of a barrier (its busy time ends before).
template <bool FromZero>
void compute_hertz_pairs(Simulation& sim, const PairGranular& pair, const BodyAcceleration* body = nullptr,
                         const RowWork* rows = nullptr) {
  ParticleStore& P = sim.particles;
  NeighborList& list = sim.neighbors;
  const MinimumImage image = sim.domain.image();
  const double dt = sim.dt;
  const auto n = static_cast<std::ptrdiff_t>(P.size());
  const int team = team_threads(n, kParallelMinimum);
  // Set at each build; here only when the list has not been built for these particles.
  if (list.contact_inverse_mass.size() != P.size()) list.set_contact_inverse_mass(P);
  // After the general loop (which keeps its results by pair and no slots): the slots of the pairs
  // not in contact are set to 0 again, and the results by pair are let go (that loop zeroes
  // them when it next runs).
  if (!list.pair_result.empty()) {
    std::vector<PairResult>().swap(list.pair_result);
    for (std::size_t p = 0; p < list.contact_slot.size(); ++p)
      if (!list.touching[p]) list.contact_slot[p] = 0;
  }
  // Pairs set up otherwise than by a build (a slot for every pair, 0 until evaluated).
  if (list.contact_slot.size() != list.first.size()) list.contact_slot.assign(list.first.size(), 0);

  const auto threads = static_cast<std::size_t>(team);
  if (threads > 1) {
    // The split and its mirror pairs after each build; between builds a new split is worked out
    // every kSplitInterval evaluations and taken only when it moves more than kSplitTolerance
    // of the work (making the mirrors costs about one evaluation).
    const bool current = list.mirrors_current() && list.row_split.size() == threads + 1 &&
                         list.row_split.back() == static_cast<std::size_t>(n);
    if (!current || ++list.split_age >= NeighborList::kSplitInterval) {
      hertz_row_split(list, n, threads, current);
      list.split_age = 0;
      if (!list.mirrors_current()) list.make_mirrors();
    }
    if (!list.border_plan_current()) list.plan_border_traffic(P.frozen);
    ++list.hertz_evaluations;
  } else {
    list.drop_mirrors();
    hertz_row_split(list, n, threads, false);
  }
  const std::uint32_t* const incidence = threads > 1 ? list.mirror_incidence.data() : list.incidence.data();

  // A member's busy time counts from here, when the job is handed out: a worker that starts
  // later (the job reaches its core some 100 ns to 1 us after) also finishes later, and the
  // split makes up for that too.
  using Clock = std::chrono::steady_clock;
  const Clock::time_point job_start = team > 1 ? Clock::now() : Clock::time_point{};
  ThreadTeam::instance().run(team, [&, incidence](const TeamMember& member) {
    const auto thread = static_cast<std::size_t>(member.thread());
    const auto begin = static_cast<std::ptrdiff_t>(list.row_split[thread]),
               end = static_cast<std::ptrdiff_t>(list.row_split[thread + 1]);
    ContactScratch& scratch = list.contact_scratch[thread];
    const std::uint32_t first_pair = list.row_offset[begin], end_pair = list.row_offset[end];
    // The time this thread is busy (update_thread_speeds).
    const bool timed = team > 1;

    // 1. Which pairs touch, listed; contacts that just opened have their history and results
    // cleared. Then the list, eight at a time.
    const std::size_t range = end_pair - first_pair;
    const std::uint32_t first_mirror = threads > 1 ? list.mirror_offset[thread] : 0,
                        end_mirror = threads > 1 ? list.mirror_offset[thread + 1] : 0;
    scratch.resize(range + (end_mirror - first_mirror));
    TouchCounts found = find_touching(
        list.first.data() + first_pair, list.second.data() + first_pair, P.x.data(), P.radius.data(), image,
        first_pair, range, list.touching.data() + first_pair, scratch.pair.data(), scratch.opened.data());
    // This thread's mirror pairs, listed after its rows' pairs (the row sums below stop before
    // them: their indices are above every row's).
    if (end_mirror > first_mirror) {
      const TouchCounts mirrored = find_touching(
          list.first.data() + first_mirror, list.second.data() + first_mirror, P.x.data(), P.radius.data(),
          image, first_mirror, end_mirror - first_mirror, list.touching.data() + first_mirror,
          scratch.pair.data() + found.contacts, scratch.opened.data() + found.opened);
      found.contacts += mirrored.contacts;
      found.opened += mirrored.opened;
    }
    std::uint32_t* const slots = list.contact_slot.data();
    for (std::size_t k = 0; k < found.opened; ++k) {
      list.shear[scratch.opened[k]] = Vec3{};
      slots[scratch.opened[k]] = 0;
    }
    const std::size_t count = found.contacts;
    scratch.count = count;
    // Room for every contact's result after the zero one (with some to spare, so that the
    // buffer is not grown again every few steps).
    if (scratch.result.size() < count + 1) scratch.result.resize(count + 1 + count / 8);
    PairResult* const results = scratch.result.data();
    HertzLanes lanes;
    constexpr std::size_t width = HertzLanes::kWidth;
    // The constants of one type pair in every lane; with uniform constants they are not
    // touched again.
    auto set_coefficients = [&](std::size_t l, const PairCoefficients& c) {
      lanes.y_star[l] = c.y_star;
      lanes.g_star[l] = c.g_star;
      lanes.damping_n[l] = c.damping_n;
      lanes.damping_t[l] = c.damping_t;
      lanes.friction[l] = c.friction;
    };
    auto evaluate_blocks = [&](auto uniform) {
      std::array<std::uint32_t, width> block_pairs{};
      for (std::size_t block = 0; block < count; block += width) {
        const std::size_t used = std::min(width, count - block);
        const std::uint32_t* pairs = scratch.pair.data() + block;
        if (used == width) {
          std::copy(pairs, pairs + width, block_pairs.begin());
        } else {
          // Padding lanes repeat the block's first contact; their results are not used.
          for (std::size_t l = 0; l < width; ++l) block_pairs[l] = pairs[l < used ? l : 0];
        }
        for (std::size_t l = 0; l < width; ++l) {
          const std::uint32_t p = block_pairs[l];
          const std::uint32_t i = list.first[p], j = list.second[p];
          const Vec3 del = image(P.x[i] - P.x[j]);
          const double ri = P.radius[i], rj = P.radius[j];
          lanes.dx[l] = del.x;
          lanes.dy[l] = del.y;
          lanes.dz[l] = del.z;
          lanes.radius_i[l] = ri;
          lanes.radius_j[l] = rj;
          lanes.inverse_mass_i[l] = list.contact_inverse_mass[i];
          lanes.inverse_mass_j[l] = list.contact_inverse_mass[j];
          const Vec3 v = P.v[i] - P.v[j];
          const Vec3 w = ri * P.omega[i] + rj * P.omega[j];
          lanes.vx[l] = v.x;
          lanes.vy[l] = v.y;
          lanes.vz[l] = v.z;
          lanes.wx[l] = w.x;
          lanes.wy[l] = w.y;
          lanes.wz[l] = w.z;
          if constexpr (!decltype(uniform)::value)
            set_coefficients(l, pair.coefficients(P.type[i], P.type[j]));
          lanes.sx[l] = list.shear[p].x;
          lanes.sy[l] = list.shear[p].y;
          lanes.sz[l] = list.shear[p].z;
        }
        evaluate_hertz_lanes(lanes, dt);
        for (std::size_t l = 0; l < used; ++l) {
          const std::uint32_t p = block_pairs[l];
          list.shear[p] = Vec3{lanes.sx[l], lanes.sy[l], lanes.sz[l]};
          slots[p] = static_cast<std::uint32_t>(block + l + 1);
          results[block + l + 1] = PairResult{Vec3{lanes.fx[l], lanes.fy[l], lanes.fz[l]},
                                              Vec3{lanes.lx[l], lanes.ly[l], lanes.lz[l]}};
        }
      }
    };
    if (pair.uniform_hertz_coefficients()) {
      for (std::size_t l = 0; l < width; ++l) set_coefficients(l, pair.coefficients(1, 1));
      evaluate_blocks(std::true_type{});
    } else {
      evaluate_blocks(std::false_type{});
    }
    // On several threads: this thread has read what it needs of the other threads' particles
    // (their integration after the sums may now write them).
    const std::uint64_t stamp = list.hertz_evaluations;
    if (threads > 1)
      std::atomic_ref<std::uint64_t>(scratch.done_reading.value).store(stamp, std::memory_order_release);

    // 2. Each particle of the range: the pairs where it is first, from this thread's list of
    // contacts (in row order), then those where it is second, through their slots (a pair not
    // in contact reads the zero result; a zero term never changes a sum that starts from +0,
    // so both sums are those of all pairs). Every pair read here was evaluated above by this
    // thread (a mirror for the pairs whose first particle is another thread's), so no barrier
    // is needed.
    std::size_t contact = 0;
    const bool add_body = FromZero && body != nullptr;
    const Vec3 acceleration = add_body ? body->acceleration : Vec3{};
    const unsigned body_bit = add_body ? body->group_bit : 0U;
    // Local pointers: the stores to the sums cannot then make the compiler load them again.
    const std::uint32_t* const contacts = scratch.pair.data();
    const std::uint32_t* const row_offset = list.row_offset.data();
    const std::uint32_t* const incidence_offset = list.incidence_offset.data();
    const double* const radii = P.radius.data();
    const double* const masses = P.mass.data();
    const unsigned* const mask = P.mask.data();
    const std::uint8_t* const frozen = P.frozen.data();
    Vec3* const forces = P.f.data();
    Vec3* const torques = P.torque.data();
    // Frozen particles without a pair (NeighborList::idle_ranges) get +0, as the sums below
    // would give them; with FromZero only (adding +0 would turn a -0 into +0).
    auto idle = NeighborList::first_range_ending_after(list.idle_ranges, begin);
    for (std::ptrdiff_t k = begin; k < end; ++k) {
      if constexpr (FromZero) {
        if (idle != list.idle_ranges.end() && k >= static_cast<std::ptrdiff_t>(idle->first)) {
          const std::ptrdiff_t stop = std::min(end, static_cast<std::ptrdiff_t>(idle->second));
          std::fill(forces + k, forces + stop, Vec3{});
          std::fill(torques + k, torques + stop, Vec3{});
          k = stop - 1;
          ++idle;
          continue;
        }
      }
      const double radius = radii[k];
      Vec3 row_force, row_torque;
      for (const std::uint32_t row_end = row_offset[k + 1]; contact < count && contacts[contact] < row_end;
           ++contact) {
        const PairResult& result = results[contact + 1];
        row_force += result.force;
        row_torque += radius * result.lever;
      }
      Vec3 force, torque;
      for (std::uint32_t e = incidence_offset[k]; e < incidence_offset[k + 1]; ++e) {
        const PairResult& result = results[slots[incidence[e]]];
        force -= result.force;
        torque += radius * result.lever;
      }
      // From zero: +0 + s is s for any sum s that starts from +0 (it is never -0), so setting
      // gives the bits of adding to zeroed arrays.
      Vec3 total_force = FromZero ? row_force : forces[k] + row_force;
      const Vec3 total_torque = (FromZero ? row_torque : torques[k] + row_torque) + torque;
      total_force += force;
      if ((mask[k] & body_bit) && !frozen[k]) total_force += masses[k] * acceleration;
      forces[k] = total_force;
      torques[k] = total_torque;
    }
    if (rows) rows->after_sums(begin, end);
    auto busy_since_start = [&] { return std::chrono::duration<double>(Clock::now() - job_start).count(); };
    if (rows && threads > 1 && threads <= NeighborList::kBorderPlanThreads) {
      // The particles no other thread reads are integrated at once; the others once every
      // thread that reads them has finished its evaluation (in place of a barrier: the
      // integration writes what their pairs read).
      const auto interior_begin = static_cast<std::ptrdiff_t>(scratch.interior_begin),
                 interior_end = static_cast<std::ptrdiff_t>(scratch.interior_end);
      if (interior_begin < interior_end) rows->after_reads(interior_begin, interior_end);
      double waited = 0.0;  // not busy
      for (std::uint64_t readers = scratch.border_readers; readers != 0; readers &= readers - 1) {
        std::uint64_t& done =
            list.contact_scratch[static_cast<std::size_t>(std::countr_zero(readers))].done_reading.value;
        if (std::atomic_ref<std::uint64_t>(done).load(std::memory_order_acquire) == stamp) continue;
        const Clock::time_point wait_start = Clock::now();
        member.wait_until_equal(done, stamp);
        waited += std::chrono::duration<double>(Clock::now() - wait_start).count();
      }
      // Without an interior both bounds are `begin`, and the second piece is the whole range.
      if (begin < interior_begin) rows->after_reads(begin, interior_begin);
      if (interior_end < end) rows->after_reads(interior_end, end);
      // The integration counts as the thread's work too (kParticleCost).
      if (timed) list.thread_busy[thread] = busy_since_start() - waited;
    } else {
      if (timed) list.thread_busy[thread] = busy_since_start();
      if (rows) {
        member.barrier();
        rows->after_reads(begin, end);
      }
    }
  });
  list.update_thread_speeds();
}

template <NormalModel Normal>
void dispatch_rolling(Simulation& sim, const PairGranular& pair) {
  switch (pair.settings().rolling) {
    case RollingModel::None:
      if constexpr (Normal == NormalModel::Hertz)
        compute_hertz_pairs<false>(sim, pair);
      else
        compute_pairs<Normal, RollingModel::None>(sim, pair);
      break;
    case RollingModel::ConstantTorque: compute_pairs<Normal, RollingModel::ConstantTorque>(sim, pair); break;
    case RollingModel::ElasticPlastic: compute_pairs<Normal, RollingModel::ElasticPlastic>(sim, pair); break;
  }
}

}  // namespace

RollingModel parse_rolling(const std::string& word) {
  if (word == "cdt") return RollingModel::ConstantTorque;
  if (word == "epsd") return RollingModel::ElasticPlastic;
  if (word == "off") return RollingModel::None;
  throw ScriptError(
      "rolling friction model must be cdt, epsd or off (epsd2 and epsd3 are not offered), got '" + word +
      "'");
}

namespace {

/// LIGGGHTS form: gran model hertz|hooke tangential history [rolling_friction cdt|epsd|off]
/// [cohesion off] [surface default].
std::unique_ptr<PairGranular> make_gran(Arguments& args) {
  ContactSettings settings;
  bool have_model = false;
  while (!args.done()) {
    const std::string keyword = args.keyword(
        "pair_style gran keyword", {"model", "tangential", "rolling_friction", "cohesion", "surface"});
    if (keyword == "model") {
      const std::string model = args.keyword("model", {"hertz", "hooke"});
      settings.normal = model == "hertz" ? NormalModel::Hertz : NormalModel::Hooke;
      have_model = true;
    } else if (keyword == "tangential") {
      args.keyword("tangential model (only history is offered)", {"history"});
    } else if (keyword == "rolling_friction") {
      settings.rolling = parse_rolling(args.word("rolling_friction model"));
    } else if (keyword == "cohesion") {
      args.keyword("cohesion model (only off is offered)", {"off"});
    } else {
      args.keyword("surface model (only default is offered)", {"default"});
    }
  }
  if (!have_model) throw ScriptError("pair_style gran needs 'model hertz' or 'model hooke'");
  return std::make_unique<PairGranular>("gran", settings);
}

/// Native form: hertz/history|hooke/history [rolling cdt|epsd] [velocity V].
std::unique_ptr<PairGranular> make_native(Arguments& args, NormalModel normal, const char* name) {
  ContactSettings settings;
  settings.normal = normal;
  while (!args.done()) {
    const std::string keyword = args.keyword(std::string(name) + " keyword", {"rolling", "velocity"});
    if (keyword == "rolling") {
      settings.rolling = parse_rolling(args.word("rolling model"));
    } else {
      settings.characteristic_velocity = args.positive("characteristic velocity");
    }
  }
  return std::make_unique<PairGranular>(name, settings);
}

}  // namespace

void PairGranular::compute_reference(Simulation& sim) const {
  const bool hertz = settings_.normal == NormalModel::Hertz;
  switch (settings_.rolling) {
    case RollingModel::None:
      hertz ? compute_pairs<NormalModel::Hertz, RollingModel::None>(sim, *this)
            : compute_pairs<NormalModel::Hooke, RollingModel::None>(sim, *this);
      break;
    case RollingModel::ConstantTorque:
      hertz ? compute_pairs<NormalModel::Hertz, RollingModel::ConstantTorque>(sim, *this)
            : compute_pairs<NormalModel::Hooke, RollingModel::ConstantTorque>(sim, *this);
      break;
    case RollingModel::ElasticPlastic:
      hertz ? compute_pairs<NormalModel::Hertz, RollingModel::ElasticPlastic>(sim, *this)
            : compute_pairs<NormalModel::Hooke, RollingModel::ElasticPlastic>(sim, *this);
      break;
  }
}

void PairGranular::compute(Simulation& sim) const {
  if (settings_.normal == NormalModel::Hertz)
    dispatch_rolling<NormalModel::Hertz>(sim, *this);
  else
    dispatch_rolling<NormalModel::Hooke>(sim, *this);
}

bool PairGranular::compute_from_zero_then(Simulation& sim, const BodyAcceleration* body,
                                          const RowWork& rows) const {
  if (!has_row_loop()) return false;
  compute_hertz_pairs<true>(sim, *this, body, &rows);
  return true;
}

bool PairGranular::compute_from_zero(Simulation& sim, const BodyAcceleration* body) const {
  if (settings_.normal == NormalModel::Hertz && settings_.rolling == RollingModel::None) {
    compute_hertz_pairs<true>(sim, *this, body);
    return body != nullptr;
  }
  std::fill(sim.particles.f.begin(), sim.particles.f.end(), Vec3{});
  std::fill(sim.particles.torque.begin(), sim.particles.torque.end(), Vec3{});
  compute(sim);
  return false;
}

double PairGranular::elastic_energy(const Simulation& sim) const {
  const ParticleStore& P = sim.particles;
  const NeighborList& list = sim.neighbors;
  double energy = 0.0;
  for (std::size_t p = 0; p < list.pair_count(); ++p) {
    const std::uint32_t i = list.first[p], j = list.second[p];
    const double radsum = P.radius[i] + P.radius[j];
    const double r = norm(sim.domain.minimum_image(P.x[i] - P.x[j]));
    if (r >= radsum) continue;
    const double delta = radsum - r;
    const double r_eff = P.radius[i] * P.radius[j] / radsum;
    const PairCoefficients& c = coefficients(P.type[i], P.type[j]);
    double kt;
    if (settings_.normal == NormalModel::Hertz) {
      energy += 8.0 / 15.0 * c.y_star * std::sqrt(r_eff) * std::pow(delta, 2.5);
      kt = 8.0 * c.g_star * std::sqrt(r_eff * delta);
    } else {
      const double m_eff =
          effective_mass(P.frozen[i] ? 0.0 : P.inv_mass[i], P.frozen[j] ? 0.0 : P.inv_mass[j]);
      const double kn = hooke_stiffness(c, r_eff, m_eff, settings_.characteristic_velocity);
      energy += 0.5 * kn * delta * delta;
      kt = kn;
    }
    energy += 0.5 * kt * norm2(list.shear[p]);
  }
  return energy;
}

PairRegistry make_pair_registry() {
  PairRegistry registry("pair style");
  registry.add("gran", make_gran);
  registry.add("hertz/history",
               [](Arguments& args) { return make_native(args, NormalModel::Hertz, "hertz/history"); });
  registry.add("hooke/history",
               [](Arguments& args) { return make_native(args, NormalModel::Hooke, "hooke/history"); });
  return registry;
}

}  // namespace talus
