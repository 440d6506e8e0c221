#ifndef LOCUS_TESTS_SUPPORT_TEMP_PATH_H_
#define LOCUS_TESTS_SUPPORT_TEMP_PATH_H_

// A path for a unit test's scratch file or folder, unique to the process
// (tests of several binaries run side by side in CTest).

#include <unistd.h>

#include <filesystem>
#include <string>

namespace locus::testing {

// <temp dir>/<pid>_<name>; the test removes what it makes there.
inline std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / (std::to_string(::getpid()) + "_" + name))
      .string();
}

}  // namespace locus::testing

#endif  // LOCUS_TESTS_SUPPORT_TEMP_PATH_H_
