// What the pipeline's stages share, grouped by owner: the run's inputs (fixed at the start),
// the slot queues between the threads (the pipeline's), the pacing clock and stop signal, and
// one status type per writer (stage_status.h).
#pragma once

#include <chrono>
#include <memory>
#include <vector>

#include "pipeline/frame_cache.h"
#include "pipeline/frame_list.h"
#include "pipeline/pacing.h"
#include "pipeline/pipeline.h"
#include "pipeline/stage_slots.h"
#include "pipeline/stage_stats.h"
#include "pipeline/stage_status.h"
#include "scene/frame_format.h"

namespace hdrcast {

struct PipelineState {
  PipelineState(const Scene& scene, std::vector<FrameRef> frames, PipelineOptions options,
                FrameHub& hub, LiveParamsStore& params);

  // The run's inputs: fixed at the start, except the frame list, which grows while a followed
  // folder does (FrameList has its own lock).
  const Scene& scene;
  FrameList frames;
  const PipelineOptions options;
  FrameHub& hub;
  LiveParamsStore& params;
  const FrameFormat format;  // frame_format() at the start (it decides stay_rgbe)
  const bool envmap, single, stay_rgbe;
  const TonePath tone_path;  // resolved: never `measured`
  const bool live;           // scene.follow
  const int encoders;        // JPEG encoder threads
  // The JPEGs kept to send again (null: off); the map stage looks up, the encoders keep.
  const std::unique_ptr<FrameCache> cache;

  // The pipeline's slots and the queues between the stages.
  SlotQueues<DecodedSlot> decoded{kDecodedSlots};
  SlotQueues<MappedSlot> mapped{kMappedSlots};  // a null in `full` tells an encoder to finish

  // Time: the stop every thread sleeps on, and the clock of when each position is due (reset
  // by the decoder at a seek or after a wait, and by the map stage when it resyncs).
  StopSignal stop;
  PacingClock clock;
  Clock::time_point start_time;
  double period() const { return clock.period(); }
  // A frame past its time in a paced run (the drop policy).
  bool late(int64_t pos) const { return options.realtime && clock.late(pos, controls.paused()); }
  // The frames' format: the first listed frame's (a followed folder that began empty takes its
  // first frame's), else the scene's frames spec's own extension, else RGBE.
  FrameFormat frame_format() const;
  // Rises when a client attaches or asks for a frame, on the hub or a rendition.
  int64_t demand() const;

  // One writer each.
  PlaybackControls controls;  // the HTTP threads'
  DecodeStatus decode;        // the decode stage's
  MapStatus map;              // the map stage's
  OutputStatus output;        // the encoders'
  StageTimings timings;       // each timing written by the one stage it times
  FailureLog failures;        // the decode and encode stages', under its lock
  RunEnd end;
};

}  // namespace hdrcast
