#include "client/planner/leg_layout.h"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <tuple>
#include <utility>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"

namespace locus::planner {
namespace {

constexpr double kDefaultReachAlongXM = 0.75;
constexpr double kDefaultReachAlongYM = 0.3;

absl::Status LineError(absl::string_view field, int line, absl::string_view what) {
  return absl::InvalidArgumentError(absl::StrCat(field, ": line ", line, ": ", what));
}

}  // namespace

bool LegReach::Contains(const Eigen::Vector2d& xy_body_m) const {
  const Eigen::Vector2d offset = (xy_body_m - nominal_xy_m).cwiseAbs();
  return offset.x() <= half_extent_m.x() && offset.y() <= half_extent_m.y();
}

std::vector<LegReach> DefaultHexapodLegs() {
  const Eigen::Vector2d reach(kDefaultReachAlongXM, kDefaultReachAlongYM);
  std::vector<LegReach> legs;
  for (const auto& [name, x, y] : {std::tuple{"front_left", 1.2, 1.0},
                                   {"front_right", 1.2, -1.0},
                                   {"middle_left", 0.0, 1.0},
                                   {"middle_right", 0.0, -1.0},
                                   {"rear_left", -1.2, 1.0},
                                   {"rear_right", -1.2, -1.0}}) {
    legs.push_back(LegReach{name, Eigen::Vector2d(x, y), reach});
  }
  return legs;
}

absl::StatusOr<std::vector<LegReach>> ParseLegLayout(absl::string_view text,
                                                     absl::string_view field) {
  std::vector<LegReach> legs;
  std::set<std::string> names;
  int line_number = 0;
  for (absl::string_view line : absl::StrSplit(text, '\n')) {
    ++line_number;
    line = line.substr(0, line.find('#'));
    std::vector<absl::string_view> words =
        absl::StrSplit(line, absl::ByAnyChar(" \t\r"), absl::SkipEmpty());
    if (words.empty()) continue;
    if (words.size() != 5) {
      return LineError(field, line_number,
                       absl::StrCat("expected \"name x_m y_m half_x_m half_y_m\", got ",
                                    words.size(), " words"));
    }
    double values[4];
    for (int i = 0; i < 4; ++i) {
      if (!absl::SimpleAtod(words[i + 1], &values[i]) || !std::isfinite(values[i])) {
        return LineError(field, line_number,
                         absl::StrCat("\"", words[i + 1], "\" is not a finite number"));
      }
    }
    if (values[2] <= 0.0 || values[3] <= 0.0) {
      return LineError(field, line_number, "half extents must be > 0");
    }
    if (!names.insert(std::string(words[0])).second) {
      return LineError(field, line_number, absl::StrCat("leg \"", words[0], "\" named twice"));
    }
    legs.push_back(LegReach{std::string(words[0]), Eigen::Vector2d(values[0], values[1]),
                            Eigen::Vector2d(values[2], values[3])});
  }
  if (legs.empty()) return absl::InvalidArgumentError(absl::StrCat(field, ": no legs"));
  return legs;
}

absl::StatusOr<std::vector<LegReach>> LoadLegLayoutFile(const std::string& path,
                                                        absl::string_view field) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrCat(field, ": cannot read ", path));
  std::ostringstream text;
  text << in.rdbuf();
  return ParseLegLayout(text.str(), field);
}

}  // namespace locus::planner
