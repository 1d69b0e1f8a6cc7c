/// \brief The threads that split the hot loops. One team per process: the caller is member 0,
/// the other members are worker threads that wait for jobs by spinning on atomics, so that a
/// job and its barriers cost no system call in the steady state (a thread that waited long
/// sleeps on a futex, and only then does its waker make a system call).
///
/// Why not OpenMP's parallel regions: libgomp ends every region and every barrier with a futex
/// wake, a system call even for a team of one. On the virtual machines Talus is developed on a
/// system call costs about 2 us, and a DEM step has about ten regions and barriers: 10 % of a
/// single-thread step, and far more with two threads. The team size follows
/// omp_get_max_threads() (OMP_NUM_THREADS, omp_set_num_threads) at the start of each job.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <thread>
#include <utility>
#include <vector>

namespace talus {

class ThreadTeam;

/// What a job's body sees: its place in the team, and the team's barrier.
class TeamMember {
 public:
  TeamMember(ThreadTeam& team, int thread, int threads) : team_(&team), thread_(thread), threads_(threads) {}
  [[nodiscard]] int thread() const { return thread_; }
  [[nodiscard]] int threads() const { return threads_; }
  /// Waits until every member of the job has arrived; what each wrote before is then visible
  /// to all. Every member must call it the same number of times.
  void barrier() const;
  /// Waits until `word`, stored by another member with release order, equals `value`; what
  /// that member wrote before the store is then visible here. Spins as the barrier does, then
  /// yields the core between looks.
  void wait_until_equal(std::uint64_t& word, std::uint64_t value) const;
  /// This member's share [begin, end) of n items split into equal contiguous slabs (the split
  /// of OpenMP's schedule(static)).
  [[nodiscard]] std::pair<std::ptrdiff_t, std::ptrdiff_t> slab(std::ptrdiff_t n) const {
    const std::ptrdiff_t t = thread_, T = threads_;
    return {n * t / T, n * (t + 1) / T};
  }

 private:
  ThreadTeam* team_;
  int thread_, threads_;
};

/// The worker threads and their job and barrier counters (see the file comment).
class ThreadTeam {
 public:
  ThreadTeam() = default;
  ~ThreadTeam();
  ThreadTeam(const ThreadTeam&) = delete;
  ThreadTeam& operator=(const ThreadTeam&) = delete;

  /// Runs body(member) on `threads` members, the caller as member 0, and returns when all have
  /// finished. With one thread the body runs directly. An exception thrown by a member is
  /// rethrown here (a body that throws must not be waiting at a barrier).
  template <class Body>
  void run(int threads, Body&& body) {
    if (threads <= 1) {
      body(TeamMember(*this, 0, 1));
      return;
    }
    run_job(threads, &body,
            [](void* context, const TeamMember& member) { (*static_cast<Body*>(context))(member); });
  }

  /// The process's team.
  static ThreadTeam& instance();

 private:
  friend class TeamMember;
  using Invoke = void (*)(void*, const TeamMember&);
  void run_job(int threads, void* context, Invoke invoke);
  void worker_loop(int thread, std::uint64_t seen);
  void barrier(int threads);
  void wait_until_equal(std::uint64_t& word, std::uint64_t value) const;
  void grow(int threads);

  std::vector<std::thread> workers_;
  std::exception_ptr failure_;
  std::atomic<bool> failed_{false};  ///< set by the member that failed, cleared by the caller
  // Job number << 16 | member count, in one word so that a worker reads both consistently; the
  // job's body and the stop flag on the same cache line, so that a worker that sees a new job
  // number has them too (one line passes between the cores to start a job, not two or three).
  alignas(64) std::atomic<std::uint64_t> job_{0};
  void* context_ = nullptr;  ///< written before job_ (release), read after it (acquire)
  Invoke invoke_ = nullptr;
  std::atomic<bool> stop_{false};
  alignas(64) std::atomic<int> finished_{0};
  alignas(64) std::atomic<int> sleepers_{0};  ///< workers asleep on job_
  std::atomic<int> caller_sleepers_{0};       ///< 1 while the caller sleeps on finished_
  alignas(64) std::atomic<int> arrived_{0};
  alignas(64) std::atomic<std::uint32_t> barrier_generation_{0};
  std::atomic<int> barrier_sleepers_{0};
  /// Spins before sleeping (thread_team.cpp); written only when it changes.
  alignas(64) std::atomic<int> spins_{1};
};

/// Members for a loop of n items: the thread count (omp_get_max_threads()) when n >= minimum,
/// else 1.
int team_threads(std::ptrdiff_t n, std::ptrdiff_t minimum);

/// body(member) on the process's team, with team_threads(n, minimum) members.
template <class Body>
void parallel_region(std::ptrdiff_t n, std::ptrdiff_t minimum, Body&& body) {
  ThreadTeam::instance().run(team_threads(n, minimum), std::forward<Body>(body));
}

/// body(i) for i in [0, n), split in static slabs over the team when n >= minimum. The body
/// must write disjoint data for different i (the split then never changes a result).
template <class Body>
void parallel_for(std::ptrdiff_t n, std::ptrdiff_t minimum, Body&& body) {
  parallel_region(n, minimum, [&](const TeamMember& member) {
    const auto [begin, end] = member.slab(n);
    for (std::ptrdiff_t i = begin; i < end; ++i) body(i);
  });
}

}  // namespace talus
