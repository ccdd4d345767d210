// Text forms of the Radiance orientations.
#include "rgbe/orientation.h"

#include <fmt/format.h>

namespace hdrcast {

std::array<Orientation, 8> Orientation::all() {
  std::array<Orientation, 8> out{};
  int k = 0;
  for (bool y_first : {true, false})
    for (bool y_negative : {true, false})
      for (bool x_negative : {false, true}) out[k++] = Orientation{y_first, x_negative, y_negative};
  return out;
}

std::string Orientation::axes() const {
  const char ys = y_negative ? '-' : '+';
  const char xs = x_negative ? '-' : '+';
  return y_first ? fmt::format("{}Y {}X", ys, xs) : fmt::format("{}X {}Y", xs, ys);
}

std::string Orientation::resolution_line(int width, int height) const {
  const char ys = y_negative ? '-' : '+';
  const char xs = x_negative ? '-' : '+';
  return y_first ? fmt::format("{}Y {} {}X {}", ys, height, xs, width)
                 : fmt::format("{}X {} {}Y {}", xs, width, ys, height);
}

}  // namespace hdrcast
