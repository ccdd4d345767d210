// The eight Radiance resolution-line orientations and the mapping from file order to display order.
#pragma once

#include <array>
#include <string>

namespace hdrcast {

// A resolution line such as "-Y 480 +X 640" names its axes in file order: the first axis
// counts scanlines, the second pixels within a scanline. Radiance's y runs bottom to top.
struct Orientation {
  bool y_first = true;      // scanlines are rows ("Y" first) or columns ("X" first)
  bool x_negative = false;  // "-X": x runs right to left
  bool y_negative = true;   // "-Y": y runs top to bottom

  static Orientation standard() { return {}; }
  static std::array<Orientation, 8> all();
  bool is_standard() const { return y_first && !x_negative && y_negative; }
  bool operator==(const Orientation&) const = default;

  // Axis part of the resolution line, e.g. "-Y +X" (numbers left out).
  std::string axes() const;
  // The full resolution line for a width x height display image, without the newline.
  std::string resolution_line(int width, int height) const;

  // Where pixel `i` of file scanline `j` lands in a display image of width x height
  // (row 0 at the top, column 0 at the left). Radiance's pix2loc, then y flipped to rows.
  struct Position {
    int row;
    int col;
  };
  Position display_position(int j, int i, int width, int height) const {
    int x = y_first ? i : j;
    int y = y_first ? j : i;  // counted as the file counts: from the start of the axis
    if (x_negative) x = width - 1 - x;
    if (y_negative) y = height - 1 - y;  // now y counts up from the bottom
    return {height - 1 - y, x};
  }
};

}  // namespace hdrcast
