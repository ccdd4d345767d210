// Choosing between the two RLE loops: both timed every kProbeEvery scanlines, the faster run
// between.
#include "rgbe/rle_loop_choice.h"

#include <gtest/gtest.h>

namespace hdrcast {
namespace {

constexpr int kEvery = RleLoopChoice::kProbeEvery;

// Plays scanlines [from, to) with each loop taking the given ticks; returns how many
// untimed channel scanlines ran the branch-free loop, per channel.
std::array<int, 4> play(RleLoopChoice& choice, int from, int to,
                        const std::array<uint64_t, 4>& branching,
                        const std::array<uint64_t, 4>& branch_free) {
  std::array<int, 4> free_runs{};
  for (int j = from; j < to; ++j)
    for (int c = 0; c < 4; ++c) {
      const auto pick = choice.pick(j, c);
      if (pick.timed) {
        choice.record(c, pick.branch_free, pick.branch_free ? branch_free[c] : branching[c]);
      } else if (pick.branch_free) {
        ++free_runs[size_t(c)];
      }
    }
  return free_runs;
}

TEST(RleLoopChoice, TimesBothLoopsOnTheFirstTwoScanlinesOfEveryPeriod) {
  RleLoopChoice choice;
  for (int j = 0; j < 3 * kEvery; ++j) {
    const auto pick = choice.pick(j, 2);
    EXPECT_EQ(pick.timed, j % kEvery < 2) << j;
    if (j % kEvery == 0) {
      EXPECT_FALSE(pick.branch_free);
    }
    if (j % kEvery == 1) {
      EXPECT_TRUE(pick.branch_free);
    }
  }
}

TEST(RleLoopChoice, EachChannelRunsItsOwnFasterLoop) {
  RleLoopChoice choice;
  // Channels 0 and 3 faster without branches, 1 and 2 with them.
  const auto free_runs = play(choice, 0, 4 * kEvery, {100, 50, 80, 300}, {60, 90, 81, 100});
  const int untimed = 4 * (kEvery - 2);
  EXPECT_EQ(free_runs[0], untimed);
  EXPECT_EQ(free_runs[1], 0);
  EXPECT_EQ(free_runs[2], 0);
  EXPECT_EQ(free_runs[3], untimed);
}

TEST(RleLoopChoice, FollowsAChangeOfPictureWithinAFewPeriods) {
  RleLoopChoice choice;
  play(choice, 0, 8 * kEvery, {100, 100, 100, 100}, {50, 50, 50, 50});
  // Now the branching loop is the faster: a faster probe counts at once.
  play(choice, 8 * kEvery, 11 * kEvery, {20, 20, 20, 20}, {50, 50, 50, 50});
  const auto free_runs = play(choice, 11 * kEvery, 12 * kEvery, {20, 20, 20, 20}, {50, 50, 50, 50});
  EXPECT_EQ(free_runs, (std::array<int, 4>{0, 0, 0, 0}));
}

TEST(RleLoopChoice, AnInterruptedProbeChangesNothing) {
  RleLoopChoice choice;
  play(choice, 0, 8 * kEvery, {100, 100, 100, 100}, {60, 60, 60, 60});
  // One probe of the branch-free loop took ten times as long (an interrupt, another process).
  choice.record(0, true, 600);
  const auto free_runs =
      play(choice, 8 * kEvery + 2, 9 * kEvery, {100, 100, 100, 100}, {60, 60, 60, 60});
  EXPECT_EQ(free_runs[0], kEvery - 2);
}

}  // namespace
}  // namespace hdrcast
