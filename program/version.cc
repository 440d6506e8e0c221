#include "program/version.h"

#include "absl/strings/str_cat.h"
#include "program/git_revision.h"    // generated at build time
#include "program/version_number.h"  // configured from program/version_number.h.in

namespace locus::program {

absl::string_view LocusVersion() { return LOCUS_VERSION; }

absl::string_view GitRevision() { return LOCUS_GIT_REVISION; }

std::string VersionLine(absl::string_view program_name) {
  return absl::StrCat(program_name, " ", LocusVersion(), " (git ", GitRevision(), ")");
}

}  // namespace locus::program
