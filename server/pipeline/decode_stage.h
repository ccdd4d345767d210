// The decode stage (thread hdrcast-decode): reads and decodes each frame when its turn is
// near, into a free decoded slot; skips frames already too late; follows seeks.
#pragma once

#include "pipeline/pipeline_state.h"
#include "rgbe/decoder.h"

namespace hdrcast {

class DecodeStage {
 public:
  explicit DecodeStage(PipelineState& state);
  void run();  // until the stop
  // Decodes frame `src` into `slot`; false (the failure counted) if the file cannot be read.
  // The map stage's own instance decodes a frame whose decode was left to the cache.
  bool decode_into(DecodedSlot& slot, int64_t src);

 private:
  // The same with the file as it was before the read (stamp_of_frame): a followed folder's
  // failed frame is read again once its file differs from this (the writer was not done), and
  // the frame cache keeps the frame under it.
  bool decode_into(DecodedSlot& slot, int64_t src, const FrameList::FileStamp& before);
  // Frame src's file as it is now, when something compares it later (a followed folder, the
  // frame cache); else an empty stamp, at no cost.
  FrameList::FileStamp stamp_of_frame(int64_t src) const;
  // The frame cache holds frame `src` as its file is (`now`), and the key it needs is known:
  // the slot goes on undecoded.
  bool left_to_cache(DecodedSlot& slot, int64_t src, const FrameList::FileStamp& now);
  // The frame's file by its format: RGBE by our decoder, the float formats by OpenImageIO.
  Result<void> read_rgbe(DecodedSlot& slot, const std::string& path);
  Result<void> read_float(DecodedSlot& slot, const std::string& path);
  void keep_sequence_size(int width, int height);
  // Paced: sleeps until just before position `pos` is due (by the decode's own p99).
  void wait_for_turn(int64_t pos);
  // No frame of a whole pass could be read: waits before the next pass.
  void back_off();

  static constexpr Clock::duration kFirstBackoff = std::chrono::milliseconds(500);

  PipelineState& s_;
  RgbeDecoder decoder_;
  double lead_;  // seconds before its turn a frame's decode starts
  int64_t decoded_since_lead_ = 0;
  Clock::duration backoff_ = kFirstBackoff;
};

}  // namespace hdrcast
