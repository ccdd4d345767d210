// Parser for the Radiance header: line by line, every variable in any order, CRLF tolerated.
#include "rgbe/header.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <vector>

namespace hdrcast {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split_words(std::string_view s) {
  std::vector<std::string_view> words;
  size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
    size_t start = i;
    while (i < s.size() && s[i] != ' ' && s[i] != '\t') ++i;
    if (i > start) words.push_back(s.substr(start, i - start));
  }
  return words;
}

std::optional<double> parse_double(std::string_view s) {
  double v = 0;
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<int64_t> parse_int(std::string_view s) {
  int64_t v = 0;
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return v;
}

// Shows a header value in an error message without flooding it.
std::string quoted(std::string_view s) {
  std::string out;
  for (char c : s.substr(0, 60)) out += (c >= 32 && c < 127) ? c : '?';
  if (s.size() > 60) out += "...";
  return "'" + out + "'";
}

class HeaderParser {
 public:
  HeaderParser(std::span<const uint8_t> file, std::string_view source, const DecodeLimits& limits)
      : file_(file), source_(source), limits_(limits) {}

  Result<RgbeHeader> parse() {
    if (file_.size() < 2 || file_[0] != '#' || file_[1] != '?')
      return fail(ErrorCode::format, 0, "not a Radiance picture: expected '#?' at the start");
    bool first = true;
    for (;;) {
      auto line = next_line();
      if (!line) return line_error_;
      std::string_view text = *line;
      if (first) {
        header_.program = std::string(trim(text.substr(2)));
        first = false;
        continue;
      }
      if (trim(text).empty()) break;  // the blank line ends the header
      if (auto r = parse_variable(text); !r) return r.error();
    }
    auto res = next_line(/*resolution=*/true);
    if (!res) return line_error_;
    if (auto r = parse_resolution(*res); !r) return r.error();
    header_.data_offset = pos_;
    return header_;
  }

 private:
  Error error(ErrorCode code, size_t at, std::string_view what) const {
    return Error{code,
                 fmt::format("{}: header line {} (byte {}): {}", source_, line_number_, at, what)};
  }
  Error fail(ErrorCode code, size_t at, std::string_view what) const {
    return Error{code, fmt::format("{}: byte {}: {}", source_, at, what)};
  }

  // The next line without its '\n' (and '\r'); nullopt with line_error_ set on failure.
  std::optional<std::string_view> next_line(bool resolution = false) {
    ++line_number_;
    line_start_ = pos_;
    size_t i = pos_;
    while (i < file_.size() && file_[i] != '\n') {
      if (i - pos_ >= kMaxHeaderLineBytes) {
        line_error_ = error(ErrorCode::format, pos_,
                            fmt::format("line longer than {} bytes", kMaxHeaderLineBytes));
        return std::nullopt;
      }
      ++i;
    }
    if (i >= file_.size()) {
      line_error_ =
          error(ErrorCode::truncated, file_.size(),
                resolution ? "file ends before the end of the resolution line"
                           : "file ends inside the header (no blank line before the end)");
      return std::nullopt;
    }
    if (!resolution && i >= kMaxHeaderBytes) {
      line_error_ = error(ErrorCode::format, pos_,
                          fmt::format("header longer than {} KiB", kMaxHeaderBytes / 1024));
      return std::nullopt;
    }
    std::string_view line(reinterpret_cast<const char*>(file_.data()) + pos_, i - pos_);
    pos_ = i + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    return line;
  }

  Result<void> parse_variable(std::string_view line) {
    const size_t eq = line.find('=');
    if (eq == std::string_view::npos) return {};  // a command line or a comment
    const std::string_view name = trim(line.substr(0, eq));
    const std::string_view value = trim(line.substr(eq + 1));
    if (name == "FORMAT") {
      if (header_.format_given)
        return error(ErrorCode::format, line_start_, "second FORMAT line (at most one is allowed)");
      header_.format_given = true;
      if (value == "32-bit_rle_rgbe") {
        header_.format = PixelFormat::rgbe;
      } else if (value == "32-bit_rle_xyze") {
        header_.format = PixelFormat::xyze;
      } else {
        return error(
            ErrorCode::unsupported, line_start_,
            fmt::format("FORMAT {} is not 32-bit_rle_rgbe or 32-bit_rle_xyze", quoted(value)));
      }
    } else if (name == "EXPOSURE") {
      auto v = parse_double(value);
      if (!v || *v <= 0)
        return error(ErrorCode::format, line_start_,
                     fmt::format("EXPOSURE expects a positive number, got {}", quoted(value)));
      const double product = header_.exposure * *v;
      if (!std::isfinite(product) || product <= 0)
        return error(ErrorCode::format, line_start_, "product of EXPOSURE lines is out of range");
      header_.exposure = product;
      ++header_.exposure_lines;
    } else if (name == "COLORCORR") {
      auto words = split_words(value);
      if (words.size() != 3)
        return error(ErrorCode::format, line_start_,
                     fmt::format("COLORCORR expects three numbers, got {}", quoted(value)));
      for (int c = 0; c < 3; ++c) {
        auto v = parse_double(words[c]);
        if (!v || *v <= 0)
          return error(ErrorCode::format, line_start_,
                       fmt::format("COLORCORR expects positive numbers, got {}", quoted(words[c])));
        header_.color_correction[c] *= *v;
        if (!std::isfinite(header_.color_correction[c]) || header_.color_correction[c] <= 0)
          return error(ErrorCode::format, line_start_,
                       "product of COLORCORR lines is out of range");
      }
    } else if (name == "PRIMARIES") {
      auto words = split_words(value);
      if (words.size() != 8)
        return error(ErrorCode::format, line_start_,
                     fmt::format("PRIMARIES expects eight numbers, got {}", quoted(value)));
      for (int k = 0; k < 8; ++k) {
        auto v = parse_double(words[k]);
        if (!v)
          return error(ErrorCode::format, line_start_,
                       fmt::format("PRIMARIES expects numbers, got {}", quoted(words[k])));
        header_.primaries[k] = *v;
      }
      header_.primaries_given = true;
    } else if (name == "PIXASPECT") {
      auto v = parse_double(value);
      if (!v || *v <= 0)
        return error(ErrorCode::format, line_start_,
                     fmt::format("PIXASPECT expects a positive number, got {}", quoted(value)));
      header_.pixel_aspect *= *v;
    } else if (name == "GAMMA") {
      auto v = parse_double(value);
      if (!v || *v <= 0)
        return error(ErrorCode::format, line_start_,
                     fmt::format("GAMMA expects a positive number, got {}", quoted(value)));
      header_.gamma = *v;
    } else if (name == "SOFTWARE") {
      header_.software = std::string(value);
    }
    return {};  // other variables (VIEW, CAPDATE, ...) are kept by nobody and harm nothing
  }

  Result<void> parse_resolution(std::string_view line) {
    auto bad = [&](std::string_view why) {
      return Error{ErrorCode::format,
                   fmt::format("{}: resolution line (byte {}): {}; expected a line such as "
                               "'-Y 480 +X 640', got {}",
                               source_, line_start_, why, quoted(line))};
    };
    auto words = split_words(trim(line));
    if (words.size() != 4) return bad("wrong number of fields");
    auto axis = [](std::string_view w, char& sign, char& name) {
      if (w.size() != 2 || (w[0] != '+' && w[0] != '-') || (w[1] != 'X' && w[1] != 'Y'))
        return false;
      sign = w[0];
      name = w[1];
      return true;
    };
    char s1, a1, s2, a2;
    if (!axis(words[0], s1, a1) || !axis(words[2], s2, a2))
      return bad("axes must be +X, -X, +Y or -Y");
    if (a1 == a2) return bad("both axes are the same");
    auto n1 = parse_int(words[1]);
    auto n2 = parse_int(words[3]);
    if (!n1 || !n2 || *n1 <= 0 || *n2 <= 0) return bad("sizes must be positive whole numbers");
    Orientation o;
    o.y_first = a1 == 'Y';
    o.y_negative = (o.y_first ? s1 : s2) == '-';
    o.x_negative = (o.y_first ? s2 : s1) == '-';
    const int64_t w = o.y_first ? *n2 : *n1;
    const int64_t h = o.y_first ? *n1 : *n2;
    if (w > limits_.max_width || h > limits_.max_height ||
        uint64_t(w) * uint64_t(h) > limits_.max_pixels)
      return Error{
          ErrorCode::limit,
          fmt::format("{}: resolution line (byte {}): {} x {} exceeds the limit of {} x {} "
                      "and {} pixels",
                      source_, line_start_, w, h, limits_.max_width, limits_.max_height,
                      limits_.max_pixels)};
    if (limits_.width > 0 && (w != limits_.width || h != limits_.height))
      return Error{ErrorCode::size,
                   fmt::format("{}: resolution line (byte {}): {} x {}, not the {} x {} of the "
                               "sequence's frames",
                               source_, line_start_, w, h, limits_.width, limits_.height)};
    header_.orientation = o;
    header_.width = int(w);
    header_.height = int(h);
    return {};
  }

  std::span<const uint8_t> file_;
  std::string_view source_;
  DecodeLimits limits_;
  RgbeHeader header_;
  size_t pos_ = 0;
  size_t line_start_ = 0;
  int line_number_ = 0;
  Error line_error_{ErrorCode::format, ""};
};

}  // namespace

Result<RgbeHeader> parse_rgbe_header(std::span<const uint8_t> file, std::string_view source,
                                     const DecodeLimits& limits) {
  return HeaderParser(file, source, limits).parse();
}

}  // namespace hdrcast
