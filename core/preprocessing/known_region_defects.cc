#include "core/preprocessing/known_region_defects.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <system_error>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "core/preprocessing/pixel_rejection.h"

namespace locus::core {
namespace {

constexpr int kMaxDimension = 4096;
constexpr float kMaxAbsOffsetM = 10.0f;

absl::Status Corrupt(const std::string& path, const std::string& what) {
  return absl::InvalidArgumentError(absl::StrCat("range correction file ", path, ": ", what));
}

uint32_t SwapIfBigEndian(uint32_t v) {
  if constexpr (std::endian::native == std::endian::big) {
    v = ((v & 0xffu) << 24) | ((v & 0xff00u) << 8) | ((v >> 8) & 0xff00u) | (v >> 24);
  }
  return v;
}

}  // namespace

absl::StatusOr<RangeCorrectionTable> LoadRangeCorrectionTable(const std::string& path) {
  if (path.empty()) return RangeCorrectionTable{};
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return RangeCorrectionTable{};
  std::ifstream in(path, std::ios::binary);
  if (!in)
    return absl::NotFoundError(absl::StrCat("range correction file ", path, ": cannot open"));
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad())
    return absl::DataLossError(absl::StrCat("range correction file ", path, ": read error"));

  const std::size_t line1_end = bytes.find('\n');
  if (line1_end == std::string::npos || bytes.compare(0, line1_end, kRangeCorrectionMagic) != 0) {
    return Corrupt(path, absl::StrCat("header: expected \"", kRangeCorrectionMagic, "\""));
  }
  const std::size_t line2_end = bytes.find('\n', line1_end + 1);
  if (line2_end == std::string::npos)
    return Corrupt(path, "dimensions: missing \"rows R cols C\" line");
  const std::vector<std::string> words = absl::StrSplit(
      bytes.substr(line1_end + 1, line2_end - line1_end - 1), ' ', absl::SkipEmpty());
  int rows = 0, cols = 0;
  if (words.size() != 4 || words[0] != "rows" || words[2] != "cols" ||
      !absl::SimpleAtoi(words[1], &rows) || !absl::SimpleAtoi(words[3], &cols)) {
    return Corrupt(path, "dimensions: expected \"rows R cols C\"");
  }
  if (rows < 2 || cols < 2 || rows > kMaxDimension || cols > kMaxDimension) {
    return Corrupt(path, absl::StrCat("dimensions: rows and cols must be in [2, ", kMaxDimension,
                                      "], got ", rows, " x ", cols));
  }
  const std::size_t expected = static_cast<std::size_t>(rows) * cols * sizeof(float);
  const std::size_t actual = bytes.size() - line2_end - 1;
  if (actual != expected) {
    return Corrupt(path, absl::StrCat("offsets: expected ", expected, " bytes of float32 for ",
                                      rows, " x ", cols, ", got ", actual));
  }
  RangeCorrectionTable table;
  table.offset_m.create(rows, cols);
  const char* data = bytes.data() + line2_end + 1;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      uint32_t word;
      std::memcpy(&word, data + (static_cast<std::size_t>(r) * cols + c) * sizeof(float),
                  sizeof(word));
      const float value = std::bit_cast<float>(SwapIfBigEndian(word));
      if (!std::isfinite(value) || std::abs(value) > kMaxAbsOffsetM) {
        return Corrupt(path,
                       absl::StrCat("offsets: pixel (", r, ", ", c, ") is ", value,
                                    ", must be finite with |offset| <= ", kMaxAbsOffsetM, " m"));
      }
      table.offset_m(r, c) = value;
    }
  }
  return table;
}

absl::Status WriteRangeCorrectionTable(const std::string& path, const cv::Mat1f& offset_m) {
  if (offset_m.empty()) return absl::InvalidArgumentError("offset_m: empty table");
  if (!cv::checkRange(offset_m, true, nullptr, -kMaxAbsOffsetM, kMaxAbsOffsetM)) {
    return absl::InvalidArgumentError("offset_m: values must be finite with |offset| <= 10 m");
  }
  std::string bytes =
      absl::StrCat(kRangeCorrectionMagic, "\nrows ", offset_m.rows, " cols ", offset_m.cols, "\n");
  for (int r = 0; r < offset_m.rows; ++r) {
    for (int c = 0; c < offset_m.cols; ++c) {
      const uint32_t word = SwapIfBigEndian(std::bit_cast<uint32_t>(offset_m(r, c)));
      bytes.append(reinterpret_cast<const char*>(&word), sizeof(word));
    }
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out)
    return absl::InternalError(absl::StrCat("range correction file ", path, ": write failed"));
  return absl::OkStatus();
}

bool InBottomCorner(int row, int col, int rows, int cols, double radius_px) {
  if (radius_px <= 0.0) return false;
  const double dy = rows - (row + 0.5);
  const double dx_left = col + 0.5;
  const double dx_right = cols - (col + 0.5);
  const double r2 = radius_px * radius_px;
  return dy * dy + dx_left * dx_left < r2 || dy * dy + dx_right * dx_right < r2;
}

absl::StatusOr<int> CorrectKnownRegionDefects(const KnownRegionDefectOptions& options,
                                              cv::Mat1f* range_m, cv::Mat1b* invalid_reason) {
  const cv::Mat1f& table = options.coating_correction.offset_m;
  if (!table.empty()) {
    if (table.rows != range_m->rows || table.cols != range_m->cols) {
      return absl::FailedPreconditionError(absl::StrCat("coating_correction: table is ", table.rows,
                                                        " x ", table.cols, ", the image ",
                                                        range_m->rows, " x ", range_m->cols));
    }
    // NaN - offset stays NaN.
    *range_m -= table;
  }
  int rejected = 0;
  const double radius = options.bottom_corner_radius_px;
  if (radius <= 0.0) return rejected;
  const int first_row = std::max(0, range_m->rows - static_cast<int>(std::ceil(radius)));
  const int width = std::min(range_m->cols, static_cast<int>(std::ceil(radius)));
  for (int r = first_row; r < range_m->rows; ++r) {
    for (int c = 0; c < range_m->cols; ++c) {
      if (c == width && range_m->cols - width > c) c = range_m->cols - width;
      if (InBottomCorner(r, c, range_m->rows, range_m->cols, radius)) {
        rejected += preprocessing_internal::Reject(r, c, PixelRejection::kKnownRegionDefect,
                                                   range_m, invalid_reason);
      }
    }
  }
  return rejected;
}

}  // namespace locus::core
