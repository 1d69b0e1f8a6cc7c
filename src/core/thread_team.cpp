#include "core/thread_team.h"

#include <omp.h>

#include <algorithm>

namespace talus {
namespace {

/// Tells the processor that this is a spin-wait loop (lower power, no memory-order stall).
inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield");
#endif
}

/// Spins (about 20 ns each here) before a waiting thread sleeps: about 0.6 ms while there are at
/// most as many members as cores, about a microsecond while there are more (then the thread
/// waited for is likely not running, and spinning only delays it).
constexpr int kSpins = 1 << 15;
constexpr int kOversubscribedSpins = 64;
constexpr int kMaxThreads = 256;
constexpr std::uint64_t kCountBits = 16;

/// Waits until `word` differs from `old`: spins `spins` times, then sleeps on the word
/// (std::atomic::wait, a futex). `sleepers` counts the sleepers, so that the writer makes the
/// notify system call only when one sleeps: the writer stores the word and then reads the count,
/// the sleeper raises the count and then reads the word (all sequentially consistent), so either
/// the writer sees the sleeper or the sleeper sees the new word.
template <class T>
void wait_for_change(const std::atomic<T>& word, T old, std::atomic<int>& sleepers, int spins) {
  for (int spin = 0; spin < spins; ++spin) {
    if (word.load(std::memory_order_acquire) != old) return;
    cpu_relax();
  }
  while (word.load() == old) {
    sleepers.fetch_add(1);
    word.wait(old);
    sleepers.fetch_sub(1);
  }
}

/// The writer's side of wait_for_change, after it changed the word.
template <class T>
void wake_sleepers(std::atomic<T>& word, const std::atomic<int>& sleepers) {
  if (sleepers.load() > 0) word.notify_all();
}

}  // namespace

void TeamMember::barrier() const {
  if (threads_ > 1) team_->barrier(threads_);
}

void TeamMember::wait_until_equal(std::uint64_t& word, std::uint64_t value) const {
  team_->wait_until_equal(word, value);
}

void ThreadTeam::wait_until_equal(std::uint64_t& word, std::uint64_t value) const {
  const std::atomic_ref<std::uint64_t> watched(word);
  const int spins = spins_.load(std::memory_order_relaxed);
  for (int spin = 0; watched.load(std::memory_order_acquire) != value;) {
    if (spin < spins) {
      cpu_relax();
      ++spin;
    } else {
      std::this_thread::yield();
    }
  }
}

ThreadTeam& ThreadTeam::instance() {
  static ThreadTeam team;
  return team;
}

ThreadTeam::~ThreadTeam() {
  stop_.store(true);
  job_.fetch_add(std::uint64_t{1} << kCountBits);
  job_.notify_all();
  for (auto& worker : workers_) worker.join();
}

void ThreadTeam::grow(int threads) {
  const std::uint64_t seen = job_.load();
  while (static_cast<int>(workers_.size()) < threads - 1) {
    const int thread = static_cast<int>(workers_.size()) + 1;
    workers_.emplace_back([this, thread, seen] { worker_loop(thread, seen); });
  }
}

void ThreadTeam::run_job(int threads, void* context, Invoke invoke) {
  threads = std::min(threads, kMaxThreads);
  grow(threads);
  static const auto cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  // Written only when it changes: every write takes the line from the workers that read it.
  const int spins = threads > cores ? kOversubscribedSpins : kSpins;
  if (spins_.load(std::memory_order_relaxed) != spins) spins_.store(spins, std::memory_order_relaxed);
  context_ = context;
  invoke_ = invoke;
  finished_.store(0, std::memory_order_relaxed);
  const std::uint64_t number = (job_.load(std::memory_order_relaxed) >> kCountBits) + 1;
  // Publishes the job (release); a worker that went to sleep before it is woken, one that is
  // about to sleep sees the new word in its wait and does not (both sides are sequentially
  // consistent: the job word and the sleeper count).
  job_.store(number << kCountBits | static_cast<std::uint64_t>(threads));
  wake_sleepers(job_, sleepers_);
  try {
    invoke(context, TeamMember(*this, 0, threads));
  } catch (...) {
    if (!failed_.exchange(true)) failure_ = std::current_exception();
  }
  for (int finished = finished_.load(std::memory_order_acquire); finished < threads - 1;
       finished = finished_.load(std::memory_order_acquire))
    wait_for_change(finished_, finished, caller_sleepers_, spins);
  if (failed_.load(std::memory_order_acquire)) {
    std::exception_ptr failure = std::move(failure_);
    failure_ = nullptr;
    failed_.store(false, std::memory_order_relaxed);
    std::rethrow_exception(failure);
  }
}

void ThreadTeam::worker_loop(int thread, std::uint64_t seen) {
  for (;;) {
    wait_for_change(job_, seen, sleepers_, spins_.load(std::memory_order_relaxed));
    if (stop_.load()) return;
    const std::uint64_t job = job_.load(std::memory_order_acquire);
    seen = job;
    const int threads = static_cast<int>(job & ((std::uint64_t{1} << kCountBits) - 1));
    if (thread >= threads) continue;  // not a member of this job
    try {
      invoke_(context_, TeamMember(*this, thread, threads));
    } catch (...) {
      if (!failed_.exchange(true)) failure_ = std::current_exception();
    }
    finished_.fetch_add(1);
    wake_sleepers(finished_, caller_sleepers_);
  }
}

void ThreadTeam::barrier(int threads) {
  const std::uint32_t generation = barrier_generation_.load(std::memory_order_acquire);
  if (arrived_.fetch_add(1, std::memory_order_acq_rel) == threads - 1) {
    arrived_.store(0, std::memory_order_relaxed);
    barrier_generation_.store(generation + 1);
    wake_sleepers(barrier_generation_, barrier_sleepers_);
  } else {
    wait_for_change(barrier_generation_, generation, barrier_sleepers_,
                    spins_.load(std::memory_order_relaxed));
  }
}

int team_threads(std::ptrdiff_t n, std::ptrdiff_t minimum) {
  return n >= minimum ? std::max(1, omp_get_max_threads()) : 1;
}

}  // namespace talus
