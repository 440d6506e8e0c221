#ifndef LOCUS_TESTS_STORAGE_STORE_FILES_H_
#define LOCUS_TESTS_STORAGE_STORE_FILES_H_

// The files of a RocksDB store, and the damage the recovery tests do to them.

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "gtest/gtest.h"

namespace locus::testing {

// The files of `dir` whose names end in `extension` (".log": write-ahead
// logs, ".sst": tables), by name (RocksDB numbers them in creation order).
inline std::vector<std::string> StoreFiles(const std::string& dir, const std::string& extension) {
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() == extension) files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// The newest write-ahead log of the store (the one holding unflushed frames).
inline std::string NewestWal(const std::string& dir) {
  const std::vector<std::string> wals = StoreFiles(dir, ".log");
  EXPECT_FALSE(wals.empty()) << "no write-ahead log in " << dir;
  return wals.empty() ? "" : wals.back();
}

inline uint64_t FileBytes(const std::string& path) { return std::filesystem::file_size(path); }

inline std::string ReadBytes(const std::string& path, uint64_t offset, uint64_t size) {
  std::ifstream in(path, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(offset));
  std::string bytes(size, '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(size));
  EXPECT_TRUE(in.good()) << "reading " << size << " bytes at " << offset << " of " << path;
  return bytes;
}

// XORs the byte at `offset` with `mask`, in place.
inline void FlipByte(const std::string& path, uint64_t offset, uint8_t mask = 0x20) {
  std::fstream file(path, std::ios::in | std::ios::out | std::ios::binary);
  ASSERT_TRUE(file.good()) << path;
  file.seekg(static_cast<std::streamoff>(offset));
  char byte = 0;
  file.read(&byte, 1);
  byte = static_cast<char>(byte ^ mask);
  file.seekp(static_cast<std::streamoff>(offset));
  file.write(&byte, 1);
  ASSERT_TRUE(file.good()) << "flipping byte " << offset << " of " << path;
}

inline void TruncateFile(const std::string& path, uint64_t size) {
  std::filesystem::resize_file(path, size);
}

// Where a block-based table keeps its index block: the handle in its footer
// (the last 53 bytes: checksum type, metaindex handle, index handle, each
// handle two varint64s: offset, size).
struct BlockHandle {
  uint64_t offset = 0;
  uint64_t size = 0;
};
inline BlockHandle SstIndexBlock(const std::string& path) {
  constexpr uint64_t kFooterBytes = 53;
  const std::string footer = ReadBytes(path, FileBytes(path) - kFooterBytes, kFooterBytes);
  std::size_t at = 1;
  const auto varint = [&] {
    uint64_t value = 0;
    for (int shift = 0; at < footer.size(); shift += 7) {
      const auto byte = static_cast<uint8_t>(footer[at++]);
      value |= uint64_t{byte & 0x7Fu} << shift;
      if ((byte & 0x80u) == 0) break;
    }
    return value;
  };
  varint();  // metaindex offset
  varint();  // metaindex size
  BlockHandle index;
  index.offset = varint();
  index.size = varint();
  return index;
}

// The offset of the first occurrence of `bytes` in the file, or npos.
inline std::size_t FindInFile(const std::string& path, const std::string& bytes) {
  return ReadBytes(path, 0, FileBytes(path)).find(bytes);
}

}  // namespace locus::testing

#endif  // LOCUS_TESTS_STORAGE_STORE_FILES_H_
