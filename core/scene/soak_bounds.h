// Bounds on a soak's figures, `--fail-if "incoherence > 0.01"` or a scene's `soak.fail_if`:
// NAME OP BOUND, NAME a figure's short name or its dotted path in the report, OP one of
// >, >=, <, <=. A run fails when a figure is OP its bound.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "base/error.h"

namespace hdrcast {

// A figure's short name and where the soak report has it.
struct SoakFigure {
  std::string_view name;
  std::string_view path;  // dotted, in the report of `soak --report`
  bool per_variant;       // also in each variant's part of a --compare report
  std::string_view what;  // for --help and the errors
};
// Every short name, in the order SPEC lists them.
const std::vector<SoakFigure>& soak_figures();

enum class BoundOp { greater, greater_or_equal, less, less_or_equal };
std::string_view to_string(BoundOp op);  // ">", ">=", "<", "<="

struct FigureBound {
  std::string text;  // as written, for the messages
  std::string name;  // as written: a short name or a dotted path
  std::string path;  // the dotted path in the report
  BoundOp op = BoundOp::greater;
  double bound = 0;
  bool per_variant = true;  // a dotted path is looked up wherever it is asked for
};

// Parses "NAME OP BOUND"; a usage error quoting the expression and saying what is wrong (an
// unknown short name lists the known ones).
Result<FigureBound> parse_figure_bound(const std::string& text);

struct BoundCheck {
  FigureBound bound;
  double value = 0;
  bool failed = false;  // value OP bound, or the value is not finite
};

// Each bound against a report (a run's, or one variant's part of a --compare report); a usage
// error naming the bound whose figure the report does not have (or has as no number).
Result<std::vector<BoundCheck>> check_bounds(const std::vector<FigureBound>& bounds,
                                             const nlohmann::json& report);

}  // namespace hdrcast
