// The chunk reader of exr_chunk_reader.h: one OpenEXR core context per file, its chunks split
// into tasks on OpenEXR's thread pool, each task one decode pipeline reused chunk to chunk.
#include "image_io/exr_chunk_reader.h"

#include <OpenEXR/IlmThreadPool.h>
#include <OpenEXR/openexr.h>
#include <fmt/format.h>
#include <libdeflate.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <mutex>

#include "image_io/piz_decode.h"
#include "image_io/zip_reconstruct.h"

namespace hdrcast {
namespace {

// The first message OpenEXR's core reports for a context (it reports each, from any thread).
struct ErrorSink {
  std::mutex mutex;
  std::string first;
  exr_result_t code = EXR_ERR_SUCCESS;
};

void on_error(exr_const_context_t context, exr_result_t code, const char* message) {
  void* user = nullptr;
  if (exr_get_user_data(context, &user) != EXR_ERR_SUCCESS || !user) return;
  auto* sink = static_cast<ErrorSink*>(user);
  std::lock_guard<std::mutex> lock(sink->mutex);
  if (!sink->first.empty()) return;
  sink->first = message ? message : exr_get_default_error_message(code);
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
// back (8 % of a float ZIP read's CPU in page faults, zeroing and madvise). One buffer per id,
// as one pipeline at a time runs on a thread; one above kMaxKeptChunkBytes is the allocator's.

struct KeptBuffers {
  static constexpr size_t kIds = EXR_TRANSCODE_BUFFER_SAMPLES + 1;
  std::unique_ptr<uint8_t[]> buffer[kIds];
  size_t capacity[kIds] = {};
  bool lent[kIds] = {};
};
thread_local KeptBuffers kept_buffers;

void* lend_buffer(exr_transcoding_pipeline_buffer_id_t id, size_t bytes) {
  KeptBuffers& k = kept_buffers;
  const size_t i = size_t(id);
  if (i >= KeptBuffers::kIds || k.lent[i] || bytes > kMaxKeptChunkBytes) return std::malloc(bytes);
  if (k.capacity[i] < bytes) {
    k.buffer[i].reset(new (std::nothrow) uint8_t[bytes]);
    k.capacity[i] = k.buffer[i] ? bytes : 0;
    if (!k.buffer[i]) return nullptr;
  }
  k.lent[i] = true;
  return k.buffer[i].get();
}

void take_back_buffer(exr_transcoding_pipeline_buffer_id_t id, void* p) {
  KeptBuffers& k = kept_buffers;
  const size_t i = size_t(id);
  if (i < KeptBuffers::kIds && k.lent[i] && p == k.buffer[i].get())
    k.lent[i] = false;
  else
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

// How a task's PIZ chunks are undone: with `placed`, straight into the rows (every channel read
// is read as the type it is stored as), OpenEXR's unpacking step left out of the pipeline and
// kept in `unpack` for chunks stored as they are.
struct PizSteps {
  KernelIsa kernel = KernelIsa::sse2;
  bool placed = false;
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

// PIZ by our own decoder (piz_decode.h): OpenEXR 3.1's spent about half its time in its Huffman
// decoding. A chunk stored as it is (compression did not pay) is copied and unpacked by OpenEXR.
exr_result_t undo_piz_chunk(exr_decode_pipeline_t* decode) {
  const PizSteps& steps = *static_cast<const PizSteps*>(decode->decoding_user_data);
  const size_t size = decode->chunk.unpacked_size;
  if (decode->channel_count <= 0) return EXR_ERR_CORRUPT_CHUNK;
  if (decode->chunk.packed_size == size) {
    if (!decode->unpacked_buffer) return EXR_ERR_CORRUPT_CHUNK;
    if (decode->unpacked_buffer != decode->packed_buffer)
      std::memcpy(decode->unpacked_buffer, decode->packed_buffer, size);
    return steps.placed && steps.unpack ? steps.unpack(decode) : EXR_ERR_SUCCESS;
  }
  if (!steps.placed && !decode->unpacked_buffer) return EXR_ERR_CORRUPT_CHUNK;
  thread_local std::vector<PizChannel> channels;
  channels.resize(size_t(decode->channel_count));
  for (int c = 0; c < decode->channel_count; ++c) {
    const exr_coding_channel_info_t& from = decode->channels[c];
    channels[size_t(c)] = {from.width,           from.height,        from.bytes_per_element,
                           from.y_samples,       from.decode_to_ptr, from.user_pixel_stride,
                           from.user_line_stride};
  }
  const char* why = nullptr;
  if (!undo_piz(static_cast<const uint8_t*>(decode->packed_buffer), decode->chunk.packed_size,
                channels.data(), decode->channel_count, decode->chunk.start_y, decode->chunk.height,
                steps.placed ? nullptr : static_cast<uint8_t*>(decode->unpacked_buffer), size,
                steps.kernel, &why)) {
    // The core reports the code alone; the reason goes through the context's handler.
    exr_const_context_t context = decode->context;
    on_error(context, EXR_ERR_CORRUPT_CHUNK,
             fmt::format("PIZ chunk at line {}: {}", decode->chunk.start_y, why).c_str());
    return EXR_ERR_CORRUPT_CHUNK;
  }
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

// Decodes chunks [first, last) with one pipeline, each into a buffer of one chunk's rows that
// the target takes while it is in this thread's cache.
class ChunkTask : public IlmThread::Task {
 public:
  ChunkTask(IlmThread::TaskGroup* group, Job& job, int first, int last)
      : IlmThread::Task(group), job_(job), first_(first), last_(last) {}

  void execute() override {
    // The chunk's rows, kept by the thread (made anew, each task zeroed them first).
    thread_local std::vector<uint8_t> rows;
    exr_decode_pipeline_t decode = EXR_DECODE_PIPELINE_INITIALIZER;
    bool initialized = false, chosen = false;
    for (int c = first_; c < last_ && !job_.failed; ++c) {
      exr_chunk_info_t chunk;
      const int y = job_.target->y + c * job_.lines_per_chunk;
      bool ok = exr_read_scanline_chunk_info(job_.context, job_.part, y, &chunk) == EXR_ERR_SUCCESS;
      if (ok && initialized) {
        ok = exr_decoding_update(job_.context, job_.part, &chunk, &decode) == EXR_ERR_SUCCESS;
      } else if (ok) {
        ok = initialized =
            exr_decoding_initialize(job_.context, job_.part, &chunk, &decode) == EXR_ERR_SUCCESS;
      }
      if (ok) {
        decode.alloc_fn = lend_buffer;
        decode.free_fn = take_back_buffer;
        aim(job_, rows, decode);
      }
      if (ok && !chosen) {
        ok = chosen = exr_decoding_choose_default_routines(job_.context, job_.part, &decode) ==
                      EXR_ERR_SUCCESS;
        if (chunk.compression == EXR_COMPRESSION_ZIP || chunk.compression == EXR_COMPRESSION_ZIPS) {
          decode.decompress_fn = inflate_zip;
          decode.decoding_user_data = &job_.zip;
        } else if (chunk.compression == EXR_COMPRESSION_PIZ) {
          piz_.kernel = job_.target->kernel;
          piz_.placed = piz_places(decode);
          piz_.unpack = decode.unpack_and_convert_fn;
          if (piz_.placed) decode.unpack_and_convert_fn = nullptr;
          decode.decompress_fn = undo_piz_chunk;
          decode.decoding_user_data = &piz_;
        }
      }
      if (!ok || exr_decoding_run(job_.context, job_.part, &decode) != EXR_ERR_SUCCESS)
        job_.failed = true;
      else
        job_.target->deliver(chunk.start_y, chunk.height, rows.data());
    }
    if (initialized) exr_decoding_destroy(job_.context, &decode);
    if (rows.capacity() > kMaxKeptChunkBytes) std::vector<uint8_t>().swap(rows);
    std::lock_guard<std::mutex> lock(job_.mutex);
    ++job_.tasks_done;
  }

 private:
  Job& job_;
  int first_, last_;
  PizSteps piz_;
};

}  // namespace

bool read_scanline_chunks(const std::string& path, int part, const std::vector<std::string>& names,
                          const ChunkTarget& target, std::string& error, ErrorCode& reason) {
  ErrorSink sink;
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
    error = fmt::format("{}: {}", path, sink.first.empty() ? what : sink.first);
    std::replace(error.begin(), error.end(), '\n', ' ');
    reason = sink.first.empty() ? ErrorCode::corrupt : reason_of(sink.code);
    // The core rebuilds the chunk table when its offsets point past the file's end, as a file
    // cut short or still being written has them.
    if (sink.first.find("reconstructing chunk table") != std::string::npos)
      reason = ErrorCode::truncated;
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
