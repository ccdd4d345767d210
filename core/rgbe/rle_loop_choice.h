// Picks, channel by channel, the faster of the two RLE loops (branching or branch-free) by timing
// both now and then.
#pragma once

#include <array>
#include <cstdint>

namespace hdrcast {

// The two loops give the same bytes; which is faster depends on the picture: the branching loop
// where the predictor knows the run/literal pattern (smooth skies: 0.77 against 0.85 ms a 1080p
// frame), the branch-free one where it does not (blender-data's photographs: 1.15 against 1.31
// ms, AVX2), and it can differ between the channels of one picture. So every kProbeEvery
// scanlines each channel is timed with both loops, one scanline each, and the scanlines in
// between run the one that was faster. Pure logic: the decoder measures, this decides (tests
// feed it times).
class RleLoopChoice {
 public:
  static constexpr int kChannels = 4;
  static constexpr int kProbeEvery = 32;

  // Whether channel c of scanline j runs the branch-free loop, and whether it is to be timed.
  struct Pick {
    bool branch_free = false;
    bool timed = false;
  };
  Pick pick(int j, int c) const {
    const int phase = j % kProbeEvery;
    if (phase == 0) return {false, true};
    if (phase == 1) return {true, true};
    return {faster_is_branch_free_[size_t(c)], false};
  }

  // A timed scanline's ticks (any steady unit, the same for both loops).
  void record(int c, bool branch_free, uint64_t ticks) {
    Recent& r = recent_[size_t(c)][branch_free ? 1 : 0];
    r.ticks[r.next] = ticks;
    r.next = (r.next + 1) % kKept;
    faster_is_branch_free_[size_t(c)] =
        fastest(recent_[size_t(c)][1]) < fastest(recent_[size_t(c)][0]);
  }

 private:
  // The fastest of each loop's last kKept probes: other load only adds time, so an interrupted
  // probe changes nothing, and a change of picture is followed within kKept probes.
  static constexpr int kKept = 3;
  struct Recent {
    std::array<uint64_t, kKept> ticks{UINT64_MAX, UINT64_MAX, UINT64_MAX};
    int next = 0;
  };
  static uint64_t fastest(const Recent& r) {
    uint64_t m = UINT64_MAX;
    for (uint64_t t : r.ticks) m = t < m ? t : m;
    return m;
  }
  std::array<std::array<Recent, 2>, kChannels> recent_{};
  std::array<bool, kChannels> faster_is_branch_free_{};
};

}  // namespace hdrcast
