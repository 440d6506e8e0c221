#ifndef LOCUS_PROGRAM_VERSION_H_
#define LOCUS_PROGRAM_VERSION_H_

#include <string>

#include "absl/strings/string_view.h"

namespace locus::program {

// The project's version, "MAJOR.MINOR.PATCH" (CMake's project(VERSION)).
absl::string_view LocusVersion();
// The git revision the programs were built from ("5510562abcde", with
// "-dirty" for local changes), or "unknown" when built outside a git
// checkout.
absl::string_view GitRevision();
// "NAME VERSION (git REVISION)", what --version prints.
std::string VersionLine(absl::string_view program_name);

}  // namespace locus::program

#endif  // LOCUS_PROGRAM_VERSION_H_
