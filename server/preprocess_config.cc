#include "server/preprocess_config.h"

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "core/preprocessing/known_region_defects.h"

namespace locus::server {
namespace {

bool ParseNumber(const std::string& word, double lo, double hi, double* out) {
  return absl::SimpleAtod(word, out) && std::isfinite(*out) && *out >= lo && *out <= hi;
}

}  // namespace

absl::StatusOr<core::LegMaskOptions> LoadLegGeometryFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrCat(path, ": cannot open"));
  core::LegMaskOptions options;
  options.enabled = true;
  std::array<bool, core::kMaxLegCount> have_hip{};
  options.geometry.hip_in_body_m.clear();
  bool have_magic = false, have_radius = false;
  std::string line;
  for (int line_number = 1; std::getline(in, line); ++line_number) {
    const auto bad = [&](absl::string_view why) {
      return absl::InvalidArgumentError(absl::StrCat(path, ":", line_number, ": ", why));
    };
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    const std::vector<std::string> words =
        absl::StrSplit(line, absl::ByAnyChar(" \t\r"), absl::SkipEmpty());
    if (words.empty()) continue;
    if (!have_magic) {
      if (absl::StrJoin(words, " ") != kLegGeometryMagic) {
        return bad(absl::StrCat("expected the header \"", kLegGeometryMagic, "\""));
      }
      have_magic = true;
      continue;
    }
    const std::string& field = words[0];
    if (field == "radius_m" || field == "margin_m" || field == "margin_px") {
      double value = 0.0;
      const double lo = field == "radius_m" ? 1e-6 : 0.0;
      const double hi = field == "margin_px" ? 100.0 : 1.0;
      if (words.size() != 2 || !ParseNumber(words[1], lo, hi, &value)) {
        return bad(absl::StrCat(field, ": expected one number in ",
                                field == "radius_m" ? "(0, " : "[0, ", hi, "]"));
      }
      if (field == "radius_m") {
        options.geometry.radius_m = value;
        have_radius = true;
      } else if (field == "margin_m") {
        options.margin_m = value;
      } else {
        options.margin_px = value;
      }
    } else if (field == "hip") {
      int leg = -1;
      Eigen::Vector3d hip;
      if (words.size() != 5 || !absl::SimpleAtoi(words[1], &leg) || leg < 0 ||
          leg >= core::kMaxLegCount || !ParseNumber(words[2], -100.0, 100.0, &hip.x()) ||
          !ParseNumber(words[3], -100.0, 100.0, &hip.y()) ||
          !ParseNumber(words[4], -100.0, 100.0, &hip.z())) {
        return bad(absl::StrCat("hip: expected \"hip I X Y Z\", I in 0..", core::kMaxLegCount - 1,
                                ", X Y Z metres within 100 m"));
      }
      if (have_hip[leg]) return bad(absl::StrCat("hip ", leg, " given twice"));
      have_hip[leg] = true;
      if (options.geometry.hip_in_body_m.size() <= static_cast<std::size_t>(leg)) {
        options.geometry.hip_in_body_m.resize(leg + 1, Eigen::Vector3d::Zero());
      }
      options.geometry.hip_in_body_m[leg] = hip;
    } else {
      return bad(absl::StrCat("unknown field \"", field,
                              "\" (expected radius_m, margin_m, margin_px or hip)"));
    }
  }
  if (in.bad()) return absl::DataLossError(absl::StrCat(path, ": read error"));
  if (!have_magic) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": empty; expected the header \"", kLegGeometryMagic, "\""));
  }
  if (!have_radius) return absl::InvalidArgumentError(absl::StrCat(path, ": radius_m missing"));
  // Hips 0..n-1, none skipped: leg i of a frame is hip i's.
  if (options.geometry.hip_in_body_m.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": no hip line (hip 0 missing)"));
  }
  for (std::size_t leg = 0; leg < options.geometry.hip_in_body_m.size(); ++leg) {
    if (!have_hip[leg]) {
      return absl::InvalidArgumentError(absl::StrCat(path, ": hip ", leg, " missing"));
    }
  }
  return options;
}

absl::Status ApplyPreprocessConfigFiles(const std::string& range_correction_file,
                                        const std::string& leg_geometry_file,
                                        core::PreprocessOptions* options) {
  if (!range_correction_file.empty()) {
    std::error_code error;
    if (!std::filesystem::is_regular_file(range_correction_file, error)) {
      return absl::InvalidArgumentError(
          absl::StrCat("--range_correction_file: ", range_correction_file, ": no such file"));
    }
    absl::StatusOr<core::RangeCorrectionTable> table =
        core::LoadRangeCorrectionTable(range_correction_file);
    if (!table.ok()) {
      return absl::InvalidArgumentError(
          absl::StrCat("--range_correction_file: ", table.status().message()));
    }
    options->known_region_defects.coating_correction = *std::move(table);
  }
  if (!leg_geometry_file.empty()) {
    absl::StatusOr<core::LegMaskOptions> legs = LoadLegGeometryFile(leg_geometry_file);
    if (!legs.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("--leg_geometry: ", legs.status().message()));
    }
    options->legs = *std::move(legs);
  }
  return absl::OkStatus();
}

}  // namespace locus::server
