// A command-line check of a number in [lo, hi] that also refuses NaN and the infinities:
// CLI::Range lets NaN through, since every comparison with it is false.
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <string>

namespace hdrcast {

inline CLI::Validator finite_range(double lo, double hi) {
  const CLI::Range range(lo, hi);
  return CLI::Validator(
      [range](std::string& text) {
        double v = 0;
        if (!CLI::detail::lexical_cast(text, v) || !std::isfinite(v))
          return "Value " + text + " is not a finite number";
        return range(text);
      },
      range.get_description());
}

}  // namespace hdrcast
