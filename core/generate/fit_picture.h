// Fits a picture to a frame size: the centre cut to the frame's aspect ratio, then resampled.
#pragma once

#include "base/image.h"

namespace hdrcast {

// `out` becomes width x height: the largest centred region of `in` with that aspect ratio,
// resampled bilinearly (sample centres aligned; each output pixel averages the input pixels it
// covers when shrinking by more than two). Real HDRIs at the sizes the benchmarks measure.
void fit_picture(const FloatImage& in, int width, int height, FloatImage& out);

}  // namespace hdrcast
