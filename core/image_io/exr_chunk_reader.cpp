// The chunk reader of exr_chunk_reader.h: one OpenEXR core context per file, its chunks split
// into tasks on OpenEXR's thread pool, each task a decode pipeline reused chunk to chunk (two,
// for PIZ chunks undone two at a time).
#include "image_io/exr_chunk_reader.h"

#include <OpenEXR/IlmThreadPool.h>
#include <OpenEXR/openexr.h>
#include <fmt/format.h>
#include <libdeflate.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string_view>

#include "image_io/piz_decode.h"
#include "image_io/zip_reconstruct.h"

namespace hdrcast {
namespace {

// Whether a message of the core's says the file ends before its chunks do, as a file cut short
// or still being written does: the core rebuilds a chunk table whose offsets point past the end,
// refuses a chunk recorded past the end ("Corrupt chunk offset table: ... recorded at file offset
// N", N at or past `file_size`), or one whose data runs past it ("found corrupt leader: packed
// size N, file size M": or a corrupt size, which no reader can tell from a cut), or a read
// comes short.
bool says_cut_short(exr_result_t code, std::string_view message, uint64_t file_size) {
  if (code == EXR_ERR_READ_IO) return true;
  if (message.find("reconstructing chunk table") != std::string_view::npos) return true;
  if (message.find("found corrupt leader: packed size") != std::string_view::npos &&
      message.find("file size") != std::string_view::npos)
    return true;
  static constexpr std::string_view kAt = "recorded at file offset ";
  const size_t at = message.find(kAt);
  if (message.find("Corrupt chunk offset table") == std::string_view::npos ||
      at == std::string_view::npos)
    return false;
  uint64_t offset = 0;
  const char* first = message.data() + at + kAt.size();
  return std::from_chars(first, message.data() + message.size(), offset).ec == std::errc() &&
         offset >= file_size;
}

// What OpenEXR's core reports for a context (each message, from any thread): the first
// message, and whether any said the file is cut short. Tasks on several threads meet a cut
// file's end in different ways, in any order.
struct ErrorSink {
  std::mutex mutex;
  std::string first;
  exr_result_t code = EXR_ERR_SUCCESS;
  uint64_t file_size = UINT64_MAX;
  bool cut_short = false;
};

void on_error(exr_const_context_t context, exr_result_t code, const char* message) {
  void* user = nullptr;
  if (exr_get_user_data(context, &user) != EXR_ERR_SUCCESS || !user) return;
  auto* sink = static_cast<ErrorSink*>(user);
  const std::string_view text = message ? message : exr_get_default_error_message(code);
  std::lock_guard<std::mutex> lock(sink->mutex);
  sink->cut_short = sink->cut_short || says_cut_short(code, text, sink->file_size);
  if (!sink->first.empty()) return;
  sink->first = text;
  sink->code = code;
}

// The reason a frame is counted under (a live folder counts failures by reason).
ErrorCode reason_of(exr_result_t code) {
  switch (code) {
    case EXR_ERR_READ_IO:  // a read past the file's end
      return ErrorCode::truncated;
    case EXR_ERR_CORRUPT_CHUNK:
    case EXR_ERR_BAD_CHUNK_LEADER:
    case EXR_ERR_INVALID_SAMPLE_DATA:
      return ErrorCode::corrupt;
    case EXR_ERR_OUT_OF_MEMORY:
      return ErrorCode::limit;
    case EXR_ERR_FILE_ACCESS:
      return ErrorCode::io;
    default:
      return ErrorCode::format;
  }
}

// A decode pipeline's buffers, kept by the thread for its next pipeline: a pipeline a task made
// every buffer anew, and the first writes to each faulted its pages in and the frees gave them
// back (8 % of a float ZIP read's CPU in page faults, zeroing and madvise). Two buffers per id,
// as at most two pipelines at a time run on a thread (a pair of PIZ chunks); one above
// kMaxKeptChunkBytes is the allocator's.
struct KeptBuffers {
  static constexpr size_t kIds = EXR_TRANSCODE_BUFFER_SAMPLES + 1;
  static constexpr size_t kSets = 2;
  std::unique_ptr<uint8_t[]> buffer[kSets][kIds];
  size_t capacity[kSets][kIds] = {};
  bool lent[kSets][kIds] = {};
};
thread_local KeptBuffers kept_buffers;

void* lend_buffer(exr_transcoding_pipeline_buffer_id_t id, size_t bytes) {
  KeptBuffers& k = kept_buffers;
  const size_t i = size_t(id);
  if (i >= KeptBuffers::kIds || bytes > kMaxKeptChunkBytes) return std::malloc(bytes);
  for (size_t set = 0; set < KeptBuffers::kSets; ++set) {
    if (k.lent[set][i]) continue;
    if (k.capacity[set][i] < bytes) {
      k.buffer[set][i].reset(new (std::nothrow) uint8_t[bytes]);
      k.capacity[set][i] = k.buffer[set][i] ? bytes : 0;
      if (!k.buffer[set][i]) return nullptr;
    }
    k.lent[set][i] = true;
    return k.buffer[set][i].get();
  }
  return std::malloc(bytes);
}

void take_back_buffer(exr_transcoding_pipeline_buffer_id_t id, void* p) {
  KeptBuffers& k = kept_buffers;
  const size_t i = size_t(id);
  for (size_t set = 0; i < KeptBuffers::kIds && set < KeptBuffers::kSets; ++set)
    if (k.lent[set][i] && p == k.buffer[set][i].get()) {
      k.lent[set][i] = false;
      return;
    }
  std::free(p);
}

// ZIP and ZIPS: zlib data inflated by libdeflate, then OpenEXR's two steps undone, the byte
// predictor (each byte stored as its difference from the one before, plus 128) and the split
// of even and odd bytes into two halves.
exr_result_t inflate_zip(exr_decode_pipeline_t* decode) {
  struct Decompressor {
    libdeflate_decompressor* d = libdeflate_alloc_decompressor();
    ~Decompressor() { libdeflate_free_decompressor(d); }
  };
  thread_local Decompressor decompressor;
  thread_local std::vector<uint8_t> split;
  // The pipeline has made the unpacked buffer, or pointed it at the packed one when the chunk
  // is stored as it is (compression did not pay).
  const size_t size = decode->chunk.unpacked_size;
  if (decode->chunk.packed_size == 0 || !decode->unpacked_buffer) return EXR_ERR_CORRUPT_CHUNK;
  auto* out = static_cast<uint8_t*>(decode->unpacked_buffer);
  if (decode->chunk.packed_size == size) {
    if (decode->unpacked_buffer != decode->packed_buffer)
      std::memcpy(out, decode->packed_buffer, size);
    return EXR_ERR_SUCCESS;
  }
  if (!decompressor.d) return EXR_ERR_OUT_OF_MEMORY;
  // Kept for the next chunk unless it is larger than the thread keeps.
  struct Release {
    std::vector<uint8_t>& v;
    ~Release() {
      if (v.capacity() > kMaxKeptChunkBytes) std::vector<uint8_t>().swap(v);
    }
  } release{split};
  split.resize(size);
  size_t got = 0;
  if (libdeflate_zlib_decompress(decompressor.d, decode->packed_buffer, decode->chunk.packed_size,
                                 split.data(), size, &got) != LIBDEFLATE_SUCCESS ||
      got != size)
    return EXR_ERR_CORRUPT_CHUNK;
  const ZipReconstruct& steps = *static_cast<const ZipReconstruct*>(decode->decoding_user_data);
  steps.undo_predictor(split.data(), size);
  steps.interleave(split.data(), size, out);
  return EXR_ERR_SUCCESS;
}

// How a pipeline's PIZ chunks are undone. With `placed`, straight into the rows (every channel
// read is read as the type it is stored as), OpenEXR's unpacking step left out of the pipeline
// and kept in `unpack` for chunks stored as they are; and a compressed chunk is only `deferred`
// by the pipeline's run, to be undone with the next one (undo_two_piz).
struct PizSteps {
  KernelIsa kernel = KernelIsa::sse2;
  bool placed = false;
  bool deferred = false;
  exr_result_t (*unpack)(exr_decode_pipeline_t*) = nullptr;
};

// Whether undo_piz can place the chunk's channels in the rows itself.
bool piz_places(const exr_decode_pipeline_t& decode) {
  for (int c = 0; c < decode.channel_count; ++c) {
    const exr_coding_channel_info_t& ch = decode.channels[c];
    if (ch.decode_to_ptr &&
        (ch.user_data_type != ch.data_type || ch.user_bytes_per_element != ch.bytes_per_element ||
         ch.x_samples != 1 || ch.y_samples != 1))
      return false;
  }
  return true;
}

// The pipeline's chunk as undo_piz takes it, into `out` or (null) placed where each of the
// pipeline's channels points; `channels` holds the channels.
PizChunk piz_chunk_of(const exr_decode_pipeline_t& decode, std::vector<PizChannel>& channels,
                      uint8_t* out) {
  channels.resize(size_t(decode.channel_count));
  for (int c = 0; c < decode.channel_count; ++c) {
    const exr_coding_channel_info_t& from = decode.channels[c];
    channels[size_t(c)] = {from.width,           from.height,        from.bytes_per_element,
                           from.y_samples,       from.decode_to_ptr, from.user_pixel_stride,
                           from.user_line_stride};
  }
  return {static_cast<const uint8_t*>(decode.packed_buffer),
          decode.chunk.packed_size,
          channels.data(),
          decode.channel_count,
          decode.chunk.start_y,
          decode.chunk.height,
          out,
          decode.chunk.unpacked_size};
}

// The core reports a decompressor's code alone; the reason goes through the context's handler.
void report_piz_failure(const exr_decode_pipeline_t& decode, const char* why) {
  on_error(decode.context, EXR_ERR_CORRUPT_CHUNK,
           fmt::format("PIZ chunk at line {}: {}", decode.chunk.start_y, why).c_str());
}

// A chunk stored as it is (compression did not pay): copied, and unpacked by OpenEXR where the
// pipeline leaves that step out.
exr_result_t copy_stored_chunk(exr_decode_pipeline_t* decode, const PizSteps& steps) {
  if (!decode->unpacked_buffer) return EXR_ERR_CORRUPT_CHUNK;
  if (decode->unpacked_buffer != decode->packed_buffer)
    std::memcpy(decode->unpacked_buffer, decode->packed_buffer, decode->chunk.unpacked_size);
  return steps.placed && steps.unpack ? steps.unpack(decode) : EXR_ERR_SUCCESS;
}

// PIZ by our own decoder (piz_decode.h): OpenEXR 3.1's spent about half its time in its Huffman
// decoding. Used where the rows take another type than the file's (without `placed`): undone
// into the unpacked buffer, OpenEXR converting.
exr_result_t undo_piz_chunk(exr_decode_pipeline_t* decode) {
  const PizSteps& steps = *static_cast<const PizSteps*>(decode->decoding_user_data);
  if (decode->channel_count <= 0) return EXR_ERR_CORRUPT_CHUNK;
  if (decode->chunk.packed_size == decode->chunk.unpacked_size)
    return copy_stored_chunk(decode, steps);
  if (!decode->unpacked_buffer) return EXR_ERR_CORRUPT_CHUNK;
  thread_local std::vector<PizChannel> channels;
  PizChunk chunk = piz_chunk_of(*decode, channels, static_cast<uint8_t*>(decode->unpacked_buffer));
  undo_piz(chunk, steps.kernel);
  if (chunk.ok) return EXR_ERR_SUCCESS;
  report_piz_failure(*decode, chunk.why);
  return EXR_ERR_CORRUPT_CHUNK;
}

// With `placed`: the pipeline reads the chunk and stops; the task undoes it with the next.
exr_result_t defer_piz_chunk(exr_decode_pipeline_t* decode) {
  auto& steps = *static_cast<PizSteps*>(decode->decoding_user_data);
  steps.deferred = false;
  if (decode->channel_count <= 0) return EXR_ERR_CORRUPT_CHUNK;
  if (decode->chunk.packed_size == decode->chunk.unpacked_size)
    return copy_stored_chunk(decode, steps);
  steps.deferred = true;
  return EXR_ERR_SUCCESS;
}

// One file's read: what every task shares.
struct Job {
  exr_context_t context = nullptr;
  int part = 0;
  int lines_per_chunk = 1;
  const std::vector<std::string>* names = nullptr;
  const ChunkTarget* target = nullptr;
  ZipReconstruct zip{};
  std::atomic<bool> failed{false};
  // Each task counts itself done under the mutex, and the reader reads the count under it:
  // the rows a task wrote are then ordered before the reader's use of them by our own code,
  // not only by OpenEXR's task group (whose atomics ThreadSanitizer does not see).
  std::mutex mutex;
  int tasks_done = 0;
};

// Points each channel of the chunk at its place in `rows` (or skips it).
void aim(const Job& job, std::vector<uint8_t>& rows, exr_decode_pipeline_t& decode) {
  const ChunkTarget& t = *job.target;
  const int bytes = t.half ? 2 : 4;
  const int pixel = bytes * int(job.names->size());
  rows.resize(size_t(job.lines_per_chunk) * size_t(t.width) * size_t(pixel));
  for (int16_t c = 0; c < decode.channel_count; ++c) {
    exr_coding_channel_info_t& ch = decode.channels[c];
    const auto it = std::find(job.names->begin(), job.names->end(), ch.channel_name);
    if (it == job.names->end()) {
      ch.decode_to_ptr = nullptr;
      continue;
    }
    ch.user_bytes_per_element = int16_t(bytes);
    ch.user_data_type = t.half ? EXR_PIXEL_HALF : EXR_PIXEL_FLOAT;
    ch.user_pixel_stride = pixel;
    ch.user_line_stride = pixel * t.width;
    ch.decode_to_ptr = rows.data() + size_t(it - job.names->begin()) * size_t(bytes);
  }
}

// One decode pipeline of a task, and the rows of its chunk.
struct Pipe {
  exr_decode_pipeline_t decode = EXR_DECODE_PIPELINE_INITIALIZER;
  exr_chunk_info_t chunk{};
  bool initialized = false, chosen = false;
  std::vector<uint8_t>* rows = nullptr;
  PizSteps piz;
  std::vector<PizChannel> channels;
};

// Decodes chunks [first, last), each into a buffer of one chunk's rows that the target takes
// while it is in this thread's cache. Compressed PIZ chunks placed straight in the rows go two
// at a time, on two pipelines.
class ChunkTask : public IlmThread::Task {
 public:
  ChunkTask(IlmThread::TaskGroup* group, Job& job, int first, int last)
      : IlmThread::Task(group), job_(job), first_(first), last_(last) {}

  void execute() override {
    // The chunks' rows, kept by the thread (made anew, each task zeroed them first).
    thread_local std::vector<uint8_t> rows[2];
    Pipe pipes[2];
    pipes[0].rows = &rows[0];
    pipes[1].rows = &rows[1];
    for (int c = first_; c < last_ && !job_.failed;) {
      Pipe& a = pipes[0];
      if (!run(a, c)) break;
      if (!a.piz.deferred) {
        job_.target->deliver(a.chunk.start_y, a.chunk.height, a.rows->data());
        ++c;
        continue;
      }
      Pipe* b = c + 1 < last_ ? &pipes[1] : nullptr;
      if (b && !run(*b, c + 1)) break;
      if (!undo_deferred(a, b && b->piz.deferred ? b : nullptr)) break;
      job_.target->deliver(a.chunk.start_y, a.chunk.height, a.rows->data());
      if (b) job_.target->deliver(b->chunk.start_y, b->chunk.height, b->rows->data());
      c += b ? 2 : 1;
    }
    for (Pipe& p : pipes)
      if (p.initialized) exr_decoding_destroy(job_.context, &p.decode);
    for (std::vector<uint8_t>& r : rows)
      if (r.capacity() > kMaxKeptChunkBytes) std::vector<uint8_t>().swap(r);
    std::lock_guard<std::mutex> lock(job_.mutex);
    ++job_.tasks_done;
  }

 private:
  // Chunk `c` through pipeline `p`: false (the job failed) if it does not decode.
  bool run(Pipe& p, int c) {
    const int y = job_.target->y + c * job_.lines_per_chunk;
    exr_decode_pipeline_t& decode = p.decode;
    bool ok = exr_read_scanline_chunk_info(job_.context, job_.part, y, &p.chunk) == EXR_ERR_SUCCESS;
    if (ok && p.initialized) {
      ok = exr_decoding_update(job_.context, job_.part, &p.chunk, &decode) == EXR_ERR_SUCCESS;
    } else if (ok) {
      ok = p.initialized =
          exr_decoding_initialize(job_.context, job_.part, &p.chunk, &decode) == EXR_ERR_SUCCESS;
    }
    if (ok) {
      decode.alloc_fn = lend_buffer;
      decode.free_fn = take_back_buffer;
      aim(job_, *p.rows, decode);
    }
    if (ok && !p.chosen) {
      ok = p.chosen =
          exr_decoding_choose_default_routines(job_.context, job_.part, &decode) == EXR_ERR_SUCCESS;
      if (p.chunk.compression == EXR_COMPRESSION_ZIP ||
          p.chunk.compression == EXR_COMPRESSION_ZIPS) {
        decode.decompress_fn = inflate_zip;
        decode.decoding_user_data = &job_.zip;
      } else if (p.chunk.compression == EXR_COMPRESSION_PIZ) {
        p.piz.kernel = job_.target->kernel;
        p.piz.placed = piz_places(decode);
        p.piz.unpack = decode.unpack_and_convert_fn;
        if (p.piz.placed) decode.unpack_and_convert_fn = nullptr;
        decode.decompress_fn = p.piz.placed ? defer_piz_chunk : undo_piz_chunk;
        decode.decoding_user_data = &p.piz;
      }
    }
    p.piz.deferred = false;
    if (!ok || exr_decoding_run(job_.context, job_.part, &decode) != EXR_ERR_SUCCESS) {
      job_.failed = true;
      return false;
    }
    return true;
  }

  // The deferred PIZ chunk of `a`, and of `b` if there is one, undone into their rows.
  bool undo_deferred(Pipe& a, Pipe* b) {
    PizChunk ca = piz_chunk_of(a.decode, a.channels, nullptr);
    PizChunk cb;
    if (b) {
      cb = piz_chunk_of(b->decode, b->channels, nullptr);
      undo_two_piz(ca, cb, a.piz.kernel);
    } else {
      undo_piz(ca, a.piz.kernel);
    }
    if (!ca.ok) report_piz_failure(a.decode, ca.why);
    if (b && !cb.ok) report_piz_failure(b->decode, cb.why);
    if (ca.ok && (!b || cb.ok)) return true;
    job_.failed = true;
    return false;
  }

  Job& job_;
  int first_, last_;
};

}  // namespace

bool read_scanline_chunks(const std::string& path, int part, const std::vector<std::string>& names,
                          const ChunkTarget& target, std::string& error, ErrorCode& reason) {
  ErrorSink sink;
  std::error_code size_error;
  sink.file_size = std::filesystem::file_size(path, size_error);
  if (size_error) sink.file_size = UINT64_MAX;
  exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
  init.error_handler_fn = on_error;
  init.user_data = &sink;
  init.max_image_width = init.max_image_height = kMaxExrSide;
  init.max_tile_width = init.max_tile_height = kMaxExrSide;
  Job job;
  job.part = part;
  job.names = &names;
  job.target = &target;
  job.zip = zip_reconstruct(target.kernel);
  auto fail = [&](const char* what) {
    std::lock_guard<std::mutex> lock(sink.mutex);
    error = fmt::format("{}: {}", path, sink.first.empty() ? what : sink.first);
    std::replace(error.begin(), error.end(), '\n', ' ');
    reason = sink.cut_short       ? ErrorCode::truncated
             : sink.first.empty() ? ErrorCode::corrupt
                                  : reason_of(sink.code);
    return false;
  };
  if (exr_start_read(&job.context, path.c_str(), &init) != EXR_ERR_SUCCESS)
    return fail("cannot read");
  std::unique_ptr<exr_context_t, void (*)(exr_context_t*)> finish(
      &job.context, [](exr_context_t* c) { exr_finish(c); });
  if (exr_get_scanlines_per_chunk(job.context, part, &job.lines_per_chunk) != EXR_ERR_SUCCESS ||
      job.lines_per_chunk <= 0)
    return fail("no scanlines per chunk");
  const int chunks = (target.height + job.lines_per_chunk - 1) / job.lines_per_chunk;
  // A few tasks a thread, so a slow chunk does not leave a thread idle at the end.
  const int tasks =
      std::min(chunks, std::max(1, IlmThread::ThreadPool::globalThreadPool().numThreads()) * 4);
  {
    IlmThread::TaskGroup group;  // its end waits for every task
    for (int t = 0; t < tasks; ++t)
      IlmThread::ThreadPool::addGlobalTask(
          new ChunkTask(&group, job, chunks * t / tasks, chunks * (t + 1) / tasks));
  }
  {
    std::lock_guard<std::mutex> lock(job.mutex);
    if (job.tasks_done != tasks) return fail("a chunk task that did not run");
  }
  if (job.failed) return fail("a chunk that does not decode");
  return true;
}

}  // namespace hdrcast
