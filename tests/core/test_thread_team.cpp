#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <numeric>
#include <stdexcept>
#include <vector>

#include "core/thread_team.h"
#include "support/thread_count.h"

namespace talus {
namespace {

using testing::ThreadCount;

class ThreadTeamTest : public ::testing::TestWithParam<int> {};

TEST_P(ThreadTeamTest, ParallelForVisitsEveryItemOnce) {
  const ThreadCount count(GetParam());
  for (std::ptrdiff_t n : {0, 1, 7, 1000, 4097}) {
    std::vector<int> visits(static_cast<std::size_t>(n), 0);
    parallel_for(n, 1, [&](std::ptrdiff_t i) { ++visits[static_cast<std::size_t>(i)]; });
    for (std::ptrdiff_t i = 0; i < n; ++i)
      ASSERT_EQ(visits[static_cast<std::size_t>(i)], 1) << "n " << n << " i " << i;
  }
}

TEST_P(ThreadTeamTest, MembersAreTheRequestedCountAndSlabsTileTheRange) {
  const ThreadCount count(GetParam());
  const std::ptrdiff_t n = 1001;
  std::vector<std::ptrdiff_t> begin(64, -1), end(64, -1);
  int members = 0;
  parallel_region(n, 1, [&](const TeamMember& member) {
    if (member.thread() == 0) members = member.threads();
    std::tie(begin[static_cast<std::size_t>(member.thread())],
             end[static_cast<std::size_t>(member.thread())]) = member.slab(n);
  });
  ASSERT_EQ(members, GetParam());
  EXPECT_EQ(begin[0], 0);
  for (int t = 1; t < members; ++t)
    EXPECT_EQ(begin[static_cast<std::size_t>(t)], end[static_cast<std::size_t>(t - 1)]);
  EXPECT_EQ(end[static_cast<std::size_t>(members - 1)], n);
}

TEST_P(ThreadTeamTest, BelowTheMinimumOneMemberRunsTheLoop) {
  const ThreadCount count(GetParam());
  int members = 0;
  parallel_region(10, 11, [&](const TeamMember& member) { members = member.threads(); });
  EXPECT_EQ(members, 1);
}

// Each member writes its slot, waits at the barrier and reads every other slot: without the
// barrier some reads would see the old values; repeated many times to catch a race.
TEST_P(ThreadTeamTest, BarrierPublishesWhatEachMemberWrote) {
  const ThreadCount count(GetParam());
  const int threads = GetParam();
  std::vector<long> slot(static_cast<std::size_t>(threads), 0);
  std::vector<long> wrong_by_member(static_cast<std::size_t>(threads), 0);
  for (long round = 1; round <= 300; ++round) {
    parallel_region(threads, 1, [&](const TeamMember& member) {
      const auto me = static_cast<std::size_t>(member.thread());
      slot[me] = round * 100 + static_cast<long>(me);
      member.barrier();
      for (int t = 0; t < member.threads(); ++t)
        if (slot[static_cast<std::size_t>(t)] != round * 100 + t) ++wrong_by_member[me];
      member.barrier();  // nobody starts the next write before all have read
    });
  }
  EXPECT_EQ(std::accumulate(wrong_by_member.begin(), wrong_by_member.end(), 0L), 0);
}

// A member that waits for the previous member's signal (a round number stored with release
// order, as the Hertz loop's threads say they have read their neighbours' particles) sees what
// that member wrote before it; each waits for the one before it, so the rounds pass down the
// team in order. The signals only grow, so an old round never satisfies a new wait.
TEST_P(ThreadTeamTest, WaitUntilEqualSeesWhatTheSignallerWroteBefore) {
  const ThreadCount count(GetParam());
  const int threads = GetParam();
  struct alignas(64) Signal {
    std::uint64_t round = 0;
  };
  std::vector<Signal> signal(static_cast<std::size_t>(threads));
  std::vector<long> slot(static_cast<std::size_t>(threads), 0);
  std::vector<long> wrong_by_member(static_cast<std::size_t>(threads), 0);
  for (std::uint64_t round = 1; round <= 300; ++round) {
    parallel_region(threads, 1, [&](const TeamMember& member) {
      const auto me = static_cast<std::size_t>(member.thread());
      if (me > 0) {
        member.wait_until_equal(signal[me - 1].round, round);
        if (slot[me - 1] != static_cast<long>(round * 100 + me - 1)) ++wrong_by_member[me];
      }
      slot[me] = static_cast<long>(round * 100 + me);
      std::atomic_ref<std::uint64_t>(signal[me].round).store(round, std::memory_order_release);
    });
  }
  EXPECT_EQ(std::accumulate(wrong_by_member.begin(), wrong_by_member.end(), 0L), 0);
  for (const Signal& s : signal) EXPECT_EQ(s.round, 300u);
}

TEST_P(ThreadTeamTest, AnExceptionInAMemberReachesTheCaller) {
  const ThreadCount count(GetParam());
  const int last = GetParam() - 1;
  EXPECT_THROW(parallel_region(100, 1,
                               [&](const TeamMember& member) {
                                 if (member.thread() == last) throw std::runtime_error("member failed");
                               }),
               std::runtime_error);
  // The team still works after it.
  std::vector<int> visits(100, 0);
  parallel_for(100, 1, [&](std::ptrdiff_t i) { ++visits[static_cast<std::size_t>(i)]; });
  EXPECT_EQ(std::accumulate(visits.begin(), visits.end(), 0), 100);
}

INSTANTIATE_TEST_SUITE_P(Threads, ThreadTeamTest, ::testing::Values(1, 2, 3, 4));

// A job with fewer members than an earlier one leaves the extra workers out.
TEST(ThreadTeam, ShrinkingAndGrowingTheTeamBetweenJobs) {
  for (int threads : {4, 2, 3, 1, 4}) {
    const ThreadCount count(threads);
    std::vector<int> ran(8, 0);
    parallel_region(1, 1,
                    [&](const TeamMember& member) { ran[static_cast<std::size_t>(member.thread())] = 1; });
    EXPECT_EQ(std::accumulate(ran.begin(), ran.end(), 0), threads);
  }
}

}  // namespace
}  // namespace talus
