// libjpeg's raw-data compression set up as TurboJPEG 2.1's tjCompressFromYUVPlanes sets it up
// (quality, DCT, 4:2:0 factors), with row pointers into the planes and a growing output buffer.
#include "pipeline/plane_jpeg_writer.h"

// jpeglib.h needs size_t and FILE first.
#include <jerror.h>
#include <jpeglib.h>

#include <algorithm>
#include <csetjmp>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <new>
#include <string>

namespace hdrcast {

struct PlaneJpegWriter::Codec {
  jpeg_compress_struct cinfo{};
  jpeg_error_mgr errors{};
  jpeg_destination_mgr destination{};
  std::jmp_buf on_error{};
  char message[JMSG_LENGTH_MAX] = {};
  std::vector<uint8_t> buffer;  // the JPEG as it is written, kept from frame to frame
  // The rows of one MCU row: 16 of luma, 8 of each chroma plane.
  JSAMPROW luma_rows[16] = {}, cb_rows[8] = {}, cr_rows[8] = {};
};

namespace {

using Codec = PlaneJpegWriter::Codec;

Codec& codec_of(j_compress_ptr cinfo) {
  return *static_cast<Codec*>(cinfo->client_data);
}

// libjpeg's errors end its call: the message is kept and control goes back to compress_rows.
[[noreturn]] void on_fatal(j_common_ptr cinfo) {
  auto& c = *static_cast<Codec*>(cinfo->client_data);
  (*cinfo->err->format_message)(cinfo, c.message);
  std::longjmp(c.on_error, 1);
}
void on_warning(j_common_ptr, int) {}  // warnings are not errors, as in TurboJPEG

void start_output(j_compress_ptr cinfo) {
  Codec& c = codec_of(cinfo);
  c.destination.next_output_byte = c.buffer.data();
  c.destination.free_in_buffer = c.buffer.size();
}
// The buffer is full: twice the size, with what was written kept.
boolean grow_output(j_compress_ptr cinfo) {
  Codec& c = codec_of(cinfo);
  const size_t used = c.buffer.size();
  try {
    c.buffer.resize(used * 2);
  } catch (const std::bad_alloc&) {
    ERREXIT(cinfo, JERR_OUT_OF_MEMORY);
  }
  c.destination.next_output_byte = c.buffer.data() + used;
  c.destination.free_in_buffer = c.buffer.size() - used;
  return TRUE;
}
void end_output(j_compress_ptr) {}

// Points `rows` at the plane's rows first .. first + count - 1, those past the plane's last
// row at its last row (TurboJPEG copies that row into its padding).
void point_rows(JSAMPROW* rows, const uint8_t* plane, size_t stride, int plane_rows, int first,
                int count) {
  for (int i = 0; i < count; ++i)
    rows[i] = const_cast<JSAMPROW>(plane + size_t(std::min(first + i, plane_rows - 1)) * stride);
}

// The compression from jpeg_start_compress to jpeg_finish_compress. Only trivially destructible
// locals: an error comes back here by longjmp. Returns the JPEG's length, or 0 on an error.
size_t compress_rows(Codec& c, const Yuv420Image& f, int quality) {
  jpeg_compress_struct& cinfo = c.cinfo;
  if (setjmp(c.on_error)) {
    jpeg_abort_compress(&cinfo);
    return 0;
  }
  cinfo.image_width = JDIMENSION(f.width);
  cinfo.image_height = JDIMENSION(f.height);
  // As tjCompressFromYUVPlanes: the defaults for RGB input, then YCbCr with 2x2 luma.
  cinfo.in_color_space = JCS_EXT_RGB;
  cinfo.input_components = 3;
  jpeg_set_defaults(&cinfo);
  jpeg_set_quality(&cinfo, quality, TRUE);
  cinfo.dct_method = quality >= 96 ? JDCT_ISLOW : JDCT_FASTEST;  // TJFLAG_FASTDCT
  jpeg_set_colorspace(&cinfo, JCS_YCbCr);
  cinfo.comp_info[0].h_samp_factor = 2;
  cinfo.comp_info[0].v_samp_factor = 2;
  for (int i = 1; i < 3; ++i) {
    cinfo.comp_info[i].h_samp_factor = 1;
    cinfo.comp_info[i].v_samp_factor = 1;
  }
  cinfo.raw_data_in = TRUE;
  jpeg_start_compress(&cinfo, TRUE);
  const size_t chroma_stride = size_t(f.chroma_width());
  JSAMPARRAY planes[3] = {c.luma_rows, c.cb_rows, c.cr_rows};
  for (int row = 0; row < f.height; row += 16) {
    // An odd frame's last luma row goes twice, as its 4:2:0 luma is of an even height.
    point_rows(c.luma_rows, f.y.data(), size_t(f.width), f.height, row, 16);
    point_rows(c.cb_rows, f.u.data(), chroma_stride, f.chroma_height(), row / 2, 8);
    point_rows(c.cr_rows, f.v.data(), chroma_stride, f.chroma_height(), row / 2, 8);
    jpeg_write_raw_data(&cinfo, planes, 16);
  }
  jpeg_finish_compress(&cinfo);
  return c.buffer.size() - c.destination.free_in_buffer;
}

}  // namespace

PlaneJpegWriter::PlaneJpegWriter() : codec_(std::make_unique<Codec>()) {
  Codec& c = *codec_;
  c.cinfo.err = jpeg_std_error(&c.errors);
  c.errors.error_exit = on_fatal;
  c.errors.emit_message = on_warning;
  c.cinfo.client_data = &c;
  jpeg_create_compress(&c.cinfo);
  c.destination.init_destination = start_output;
  c.destination.empty_output_buffer = grow_output;
  c.destination.term_destination = end_output;
  c.cinfo.dest = &c.destination;
}

PlaneJpegWriter::~PlaneJpegWriter() {
  jpeg_destroy_compress(&codec_->cinfo);
}

Result<void> PlaneJpegWriter::encode(const Yuv420Image& f, int quality, std::vector<uint8_t>& out) {
  if (!reads_in_place(f.width) || f.height <= 0 || quality < 1 || quality > 100)
    return Error{ErrorCode::usage, "JPEG: " + std::to_string(f.width) + " x " +
                                       std::to_string(f.height) + " at quality " +
                                       std::to_string(quality) + " cannot be read in place"};
  Codec& c = *codec_;
  // A first guess of the length that holds nearly every frame; a longer one grows the buffer.
  const size_t guess = size_t(f.width) * size_t(f.height) / 2 + 65536;
  if (c.buffer.size() < guess) c.buffer.resize(guess);
  const size_t length = compress_rows(c, f, quality);
  if (length == 0) return Error{ErrorCode::io, std::string("JPEG: ") + c.message};
  out.resize(length);
  std::memcpy(out.data(), c.buffer.data(), length);
  return {};
}

}  // namespace hdrcast
