// What two threads can gain on this machine, independent of Talus: the same floating-point
// work run on one thread, then on two threads at once (each doing all of it).
//  - latency-bound: one chain of dependent multiply-adds, which leaves the FP units mostly idle;
//  - throughput-bound: sixteen independent chains, which keep them busy (like the contact loop).
// The combined throughput of two threads over one is printed for each. On two separate cores
// both are 2; on two hardware threads of one core (SMT siblings) the latency-bound one stays
// near 2 but the throughput-bound one falls to 1 or below, since the two share the FP units.
// Then what the pair loops also need: memory work (each thread streaming an array of its own,
// the same combined throughput), and the time for a cache line written by one thread to reach
// the other and back (a barrier costs a few of these; about 0.1 us between two cores of one
// chip, several times that between sockets or when the host moves the virtual CPUs).
// Last, how much of each virtual CPU the host takes away: both threads read the clock in a loop
// for a second at once and note every gap above 2 us (a DEM step is about 80 us, and its two
// threads meet every step, so a step waits for either thread's gaps: the share of time in which
// either thread was away is what the two threads lose, against one thread's own share).
// With the argument `trip` it prints only the round trip, in ns (a tenth of a second: the
// benchmark measures it next to each pair of runs, since the host moves the virtual CPUs).
//   c++ -O2 -fno-tree-vectorize -pthread bench/core_pair_check.cpp -o core_pair_check
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <thread>
#include <vector>

namespace {

template <int Chains>
double multiply_adds(long rounds) {
  double chain[Chains];
  for (int c = 0; c < Chains; ++c) chain[c] = 1.0 + c * 1e-9;
  for (long i = 0; i < rounds; ++i)
    for (int c = 0; c < Chains; ++c) {
      chain[c] = chain[c] * 0.999999999 + 1e-9;
      asm volatile("" : "+x"(chain[c]));  // keeps every multiply-add (no folding, no hoisting)
    }
  double sum = 0.0;
  for (int c = 0; c < Chains; ++c) sum += chain[c];
  return sum;
}

/// Seconds for `threads` threads each running multiply_adds<Chains>(rounds) at once.
template <int Chains>
double seconds(int threads, long rounds) {
  std::vector<double> result(static_cast<std::size_t>(threads));
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::thread> team;
  for (int t = 0; t < threads; ++t)
    team.emplace_back([&, t] { result[static_cast<std::size_t>(t)] = multiply_adds<Chains>(rounds); });
  for (auto& thread : team) thread.join();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

template <int Chains>
void report(const char* name, long rounds) {
  double one = 1e300, two = 1e300;  // best of three, against the machine's noise
  for (int rep = 0; rep < 3; ++rep) {
    one = std::min(one, seconds<Chains>(1, rounds));
    two = std::min(two, seconds<Chains>(2, rounds));
  }
  std::printf("  %s: 1 thread %.3f s, 2 threads %.3f s, 2-thread throughput / 1-thread %.2f\n", name, one,
              two, 2.0 * one / two);
}

/// Seconds for `threads` threads each updating an array of `bytes` of its own `passes` times.
double stream_seconds(int threads, std::size_t bytes, int passes) {
  std::vector<std::vector<double>> arrays(static_cast<std::size_t>(threads),
                                          std::vector<double>(bytes / sizeof(double), 1.0));
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::thread> team;
  for (auto& array : arrays)
    team.emplace_back([&array, passes] {
      for (int pass = 0; pass < passes; ++pass)
        for (double& value : array) {
          value = value * 0.999 + 1e-3;
          asm volatile("" : "+x"(value));
        }
    });
  for (auto& thread : team) thread.join();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// Nanoseconds for one round trip of a cache line between two threads (a flag handed back
/// and forth).
double round_trip_ns() {
  constexpr int kRounds = 100000;
  std::atomic<int> turn{0};
  const auto start = std::chrono::steady_clock::now();
  std::thread other([&] {
    for (int i = 0; i < kRounds; ++i) {
      while (turn.load(std::memory_order_acquire) != 1) {
      }
      turn.store(0, std::memory_order_release);
    }
  });
  for (int i = 0; i < kRounds; ++i) {
    while (turn.load(std::memory_order_acquire) != 0) {
    }
    turn.store(1, std::memory_order_release);
  }
  other.join();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / kRounds * 1e9;
}

/// Best of three round trips, in ns.
double best_round_trip_ns() {
  double trip = 1e300;
  for (int rep = 0; rep < 3; ++rep) trip = std::min(trip, round_trip_ns());
  return trip;
}

/// A span of time in which a thread did not run, in seconds from the start.
struct Gap {
  double begin, end;
};

/// The gaps above `threshold` seconds that each of two threads saw while both read the clock for
/// `duration` seconds.
std::vector<std::vector<Gap>> clock_gaps(double duration, double threshold) {
  std::vector<std::vector<Gap>> gaps(2);
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  auto watch = [&](std::vector<Gap>& found) {
    // From the thread's first reading (not from `start`: starting a thread takes some time too).
    for (double previous = elapsed(); previous < duration;) {
      const double now = elapsed();
      if (now - previous > threshold) found.push_back({previous, now});
      previous = now;
    }
  };
  std::thread other(watch, std::ref(gaps[1]));
  watch(gaps[0]);
  other.join();
  return gaps;
}

/// Total length of the union of two lists of gaps (time the one or the other thread was away).
double union_length(const std::vector<Gap>& a, const std::vector<Gap>& b) {
  std::vector<Gap> all(a);
  all.insert(all.end(), b.begin(), b.end());
  std::sort(all.begin(), all.end(), [](const Gap& x, const Gap& y) { return x.begin < y.begin; });
  double total = 0.0, covered_to = 0.0;
  for (const Gap& gap : all) {
    const double from = std::max(gap.begin, covered_to);
    if (gap.end > from) total += gap.end - from;
    covered_to = std::max(covered_to, gap.end);
  }
  return total;
}

void report_gaps() {
  constexpr double kDuration = 1.0, kThreshold = 2e-6;
  const std::vector<std::vector<Gap>> gaps = clock_gaps(kDuration, kThreshold);
  std::printf("  time the host takes from each virtual CPU (gaps above 2 us, both threads running):\n");
  for (std::size_t t = 0; t < gaps.size(); ++t) {
    std::vector<double> lengths;
    for (const Gap& gap : gaps[t]) lengths.push_back(gap.end - gap.begin);
    std::sort(lengths.begin(), lengths.end());
    double lost = 0.0;
    for (double length : lengths) lost += length;
    std::printf("    thread %zu: %.0f gaps a second, median %.1f us, %.2f %% of the time\n", t,
                static_cast<double>(lengths.size()) / kDuration,
                lengths.empty() ? 0.0 : 1e6 * lengths[lengths.size() / 2], 100.0 * lost / kDuration);
  }
  std::printf("    either thread away (what threads that meet every step lose): %.2f %% of the time\n",
              100.0 * union_length(gaps[0], gaps[1]) / kDuration);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::strcmp(argv[1], "trip") == 0) {
    std::printf("%.0f\n", best_round_trip_ns());
    return 0;
  }
  std::printf("core pair check (the same FP work on 1 thread, then on 2 at once):\n");
  report<1>("latency-bound, 1 chain     ", 100000000);
  report<16>("throughput-bound, 16 chains", 20000000);
  double one = 1e300, two = 1e300;
  for (int rep = 0; rep < 3; ++rep) {
    one = std::min(one, stream_seconds(1, 2u << 20, 512));
    two = std::min(two, stream_seconds(2, 2u << 20, 512));
  }
  std::printf(
      "  memory, 2 MB per thread   : 1 thread %.3f s, 2 threads %.3f s, 2-thread throughput / 1-thread "
      "%.2f\n",
      one, two, 2.0 * one / two);
  std::printf("  cache line between the two threads and back: %.0f ns\n", best_round_trip_ns());
  report_gaps();
}
