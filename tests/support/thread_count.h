/// \brief Test helper: the team's thread count (omp_set_num_threads) for a scope, restored when
/// the scope ends, also when an assertion returns early or a script throws.
#pragma once

#include <omp.h>

namespace talus::testing {

/// Sets the thread count and restores the previous one on destruction.
class ThreadCount {
 public:
  explicit ThreadCount(int threads) : before_(omp_get_max_threads()) { omp_set_num_threads(threads); }
  ~ThreadCount() { omp_set_num_threads(before_); }
  ThreadCount(const ThreadCount&) = delete;
  ThreadCount& operator=(const ThreadCount&) = delete;

 private:
  int before_;
};

}  // namespace talus::testing
