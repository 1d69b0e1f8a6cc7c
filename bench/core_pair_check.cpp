// What two threads can gain on this machine, independent of Talus: the same floating-point
// work run on one thread, then on two threads at once (each doing all of it).
//  - latency-bound: one chain of dependent multiply-adds, which leaves the FP units mostly idle;
//  - throughput-bound: sixteen independent chains, which keep them busy (like the contact loop).
// The combined throughput of two threads over one is printed for each. On two separate cores
// both are 2; on two hardware threads of one core (SMT siblings) the latency-bound one stays
// near 2 but the throughput-bound one falls to 1 or below, since the two share the FP units.
//   c++ -O2 -fno-tree-vectorize -pthread bench/core_pair_check.cpp -o core_pair_check
#include <algorithm>
#include <chrono>
#include <cstdio>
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

}  // namespace

int main() {
  std::printf("core pair check (the same FP work on 1 thread, then on 2 at once):\n");
  report<1>("latency-bound, 1 chain     ", 100000000);
  report<16>("throughput-bound, 16 chains", 20000000);
}
