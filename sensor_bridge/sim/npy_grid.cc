#include "sensor_bridge/sim/npy_grid.h"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/string_view.h"
#include "absl/strings/strip.h"

namespace locus::sim {
namespace {

// What the header's dictionary says.
struct NpyHeader {
  char kind = 0;  // 'f', 'i' or 'u'
  int bytes = 0;  // per value
  bool fortran_order = false;
  int64_t rows = 0;
  int64_t cols = 0;
};

uint64_t LittleEndian(const unsigned char* p, int bytes) {
  uint64_t value = 0;
  for (int i = 0; i < bytes; ++i) value |= uint64_t{p[i]} << (8 * i);
  return value;
}

// The quoted value after 'key': in the dictionary, or its unquoted text up
// to the next ',' or '}' (a tuple up to its ')').
absl::string_view ValueOf(absl::string_view dict, absl::string_view key) {
  const std::size_t at = dict.find(absl::StrCat("'", key, "'"));
  if (at == absl::string_view::npos) return {};
  absl::string_view rest = dict.substr(at + key.size() + 2);
  const std::size_t colon = rest.find(':');
  if (colon == absl::string_view::npos) return {};
  rest = absl::StripLeadingAsciiWhitespace(rest.substr(colon + 1));
  if (!rest.empty() && rest.front() == '\'') {
    const std::size_t end = rest.find('\'', 1);
    return end == absl::string_view::npos ? absl::string_view{} : rest.substr(1, end - 1);
  }
  if (!rest.empty() && rest.front() == '(') {
    const std::size_t end = rest.find(')');
    return end == absl::string_view::npos ? absl::string_view{} : rest.substr(1, end - 1);
  }
  return rest.substr(0, rest.find_first_of(",}"));
}

absl::StatusOr<NpyHeader> ParseHeader(absl::string_view dict, const std::string& path) {
  const auto bad = [&path](absl::string_view what) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": .npy header: ", what));
  };
  NpyHeader header;
  const absl::string_view descr = ValueOf(dict, "descr");
  // '<f4', '<i2', '|u1', ...: byte order, kind, size.
  if (descr.size() < 3 || !absl::SimpleAtoi(descr.substr(2), &header.bytes)) {
    return bad(absl::StrCat("descr '", descr, "' is not a number type"));
  }
  header.kind = descr[1];
  const bool single_byte = header.bytes == 1;
  const bool little = descr[0] == '<' || (single_byte && descr[0] == '|');
  const bool known =
      (header.kind == 'f' && (header.bytes == 4 || header.bytes == 8)) ||
      ((header.kind == 'i' || header.kind == 'u') &&
       (header.bytes == 1 || header.bytes == 2 || header.bytes == 4 || header.bytes == 8));
  if (!little || !known) {
    return bad(absl::StrCat("descr '", descr,
                            "': expected little-endian float32/64 or 8-64-bit integers"));
  }
  const absl::string_view order = ValueOf(dict, "fortran_order");
  if (order != "False" && order != "True") return bad("fortran_order is neither True nor False");
  header.fortran_order = order == "True";
  std::vector<absl::string_view> shape =
      absl::StrSplit(ValueOf(dict, "shape"), ',', absl::SkipWhitespace());
  if (shape.size() != 2 || !absl::SimpleAtoi(absl::StripAsciiWhitespace(shape[0]), &header.rows) ||
      !absl::SimpleAtoi(absl::StripAsciiWhitespace(shape[1]), &header.cols) || header.rows < 1 ||
      header.cols < 1 || header.rows > (1 << 20) || header.cols > (1 << 20)) {
    return bad(absl::StrCat("shape (", ValueOf(dict, "shape"), ") is not a 2-D array"));
  }
  return header;
}

double Decode(const unsigned char* p, const NpyHeader& header) {
  const uint64_t bits = LittleEndian(p, header.bytes);
  if (header.kind == 'f') {
    if (header.bytes == 4) {
      const uint32_t narrow = static_cast<uint32_t>(bits);
      float value;
      std::memcpy(&value, &narrow, 4);
      return value;
    }
    double value;
    std::memcpy(&value, &bits, 8);
    return value;
  }
  if (header.kind == 'u') return static_cast<double>(bits);
  // Sign-extend from the value's width.
  const int shift = 64 - 8 * header.bytes;
  return static_cast<double>(static_cast<int64_t>(bits << shift) >> shift);
}

}  // namespace

absl::StatusOr<NpyGrid> ReadNpyGrid(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat(path, ": cannot be opened"));
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  if (bytes.size() < 10 || bytes.compare(0, 6, "\x93NUMPY") != 0) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": not a .npy file (no \\x93NUMPY magic)"));
  }
  const int major = data[6];
  if (major < 1 || major > 3) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": .npy format version ", major));
  }
  const int length_bytes = major == 1 ? 2 : 4;
  const std::size_t header_start = 8 + length_bytes;
  if (bytes.size() < header_start) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": .npy header cut short"));
  }
  const std::size_t header_length = LittleEndian(data + 8, length_bytes);
  if (bytes.size() < header_start + header_length) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": .npy header cut short"));
  }
  absl::StatusOr<NpyHeader> header =
      ParseHeader(absl::string_view(bytes).substr(header_start, header_length), path);
  if (!header.ok()) return header.status();
  const std::size_t data_start = header_start + header_length;
  const uint64_t count = static_cast<uint64_t>(header->rows) * static_cast<uint64_t>(header->cols);
  if (bytes.size() - data_start < count * header->bytes) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": .npy data cut short: ", bytes.size() - data_start, " bytes for ",
                     count, " values of ", header->bytes));
  }
  NpyGrid grid;
  grid.rows = static_cast<int>(header->rows);
  grid.cols = static_cast<int>(header->cols);
  grid.values.resize(count);
  for (int r = 0; r < grid.rows; ++r) {
    for (int c = 0; c < grid.cols; ++c) {
      const uint64_t stored = header->fortran_order ? static_cast<uint64_t>(c) * grid.rows + r
                                                    : static_cast<uint64_t>(r) * grid.cols + c;
      grid.values[static_cast<std::size_t>(r) * grid.cols + c] =
          Decode(data + data_start + stored * header->bytes, *header);
    }
  }
  return grid;
}

}  // namespace locus::sim
