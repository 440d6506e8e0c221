#include "server/auth/tls_identity.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <system_error>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "grpcpp/security/tls_certificate_provider.h"
#include "grpcpp/security/tls_credentials_options.h"
#include "server/auth/listen_security.h"

namespace locus::server::auth {
namespace {

namespace fs = std::filesystem;

constexpr char kKey[] = "key.pem";
constexpr char kCert[] = "cert.pem";
constexpr char kClientCa[] = "client_ca.pem";
// Generations kept besides the one served: gRPC may still be reading the
// one before when the link moves.
constexpr int kGenerationsKept = 2;

absl::Status Errno(absl::string_view what, const std::string& path) {
  return absl::InternalError(
      absl::StrCat("TLS files: ", what, " '", path, "': ", std::strerror(errno)));
}

// Writes `text` to a new file `path` (0600) dated `mtime`.
absl::Status WriteFile(const std::string& path, const std::string& text, absl::Time mtime) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0) return Errno("cannot create", path);
  std::size_t written = 0;
  while (written < text.size()) {
    const ssize_t n = ::write(fd, text.data() + written, text.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ::close(fd);
      return Errno("cannot write", path);
    }
    written += static_cast<std::size_t>(n);
  }
  const struct timespec times[2] = {absl::ToTimespec(mtime), absl::ToTimespec(mtime)};
  const bool dated = ::futimens(fd, times) == 0;
  if (::close(fd) != 0 || !dated) return Errno("cannot finish", path);
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<std::unique_ptr<TlsIdentity>> TlsIdentity::Create(const TlsOptions& tls) {
  std::string cert_pem, key_pem, client_ca_pem;
  if (absl::Status read = ReadTlsFiles(tls, &cert_pem, &key_pem, &client_ca_pem); !read.ok()) {
    return read;
  }
  const char* tmp = std::getenv("TMPDIR");
  std::string pattern =
      absl::StrCat(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp", "/locus-tls-XXXXXX");
  std::vector<char> name(pattern.begin(), pattern.end());
  name.push_back('\0');
  if (::mkdtemp(name.data()) == nullptr) return Errno("cannot make a directory like", pattern);
  std::unique_ptr<TlsIdentity> identity(new TlsIdentity(tls, name.data()));
  {
    absl::MutexLock lock(&identity->mutex_);
    if (absl::Status staged = identity->StageLocked(); !staged.ok()) return staged;
  }
  const std::string current = absl::StrCat(identity->dir_, "/current/");
  auto provider = std::make_shared<grpc::experimental::FileWatcherCertificateProvider>(
      current + kKey, current + kCert, tls.client_ca_file.empty() ? "" : current + kClientCa,
      kRefreshSeconds);
  grpc::experimental::TlsServerCredentialsOptions options(provider);
  options.watch_identity_key_cert_pairs();
  if (tls.client_ca_file.empty()) {
    options.set_cert_request_type(GRPC_SSL_DONT_REQUEST_CLIENT_CERTIFICATE);
  } else {
    options.watch_root_certs();
    options.set_cert_request_type(GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY);
  }
  identity->credentials_ = grpc::experimental::TlsServerCredentials(options);
  return identity;
}

TlsIdentity::~TlsIdentity() {
  // The watcher first (its thread stops with the last reference, once the
  // server is gone), so it does not look for the files removed below.
  credentials_.reset();
  std::error_code ignored;
  fs::remove_all(dir_, ignored);
}

absl::Status TlsIdentity::Reload() {
  absl::MutexLock lock(&mutex_);
  return StageLocked();
}

absl::Status TlsIdentity::StageLocked() {
  std::string cert_pem, key_pem, client_ca_pem;
  if (absl::Status read = ReadTlsFiles(tls_, &cert_pem, &key_pem, &client_ca_pem); !read.ok()) {
    return read;
  }
  // Whole seconds, each generation later than the last (see the header).
  const absl::Time mtime = std::max(absl::FromUnixSeconds(absl::ToUnixSeconds(absl::Now())),
                                    last_mtime_ + absl::Seconds(1));
  const int generation = generation_ + 1;
  const std::string name = absl::StrCat("g", generation);
  const std::string gen_dir = absl::StrCat(dir_, "/", name);
  if (::mkdir(gen_dir.c_str(), 0700) != 0) return Errno("cannot make", gen_dir);
  for (const auto& [file, text] : {std::pair<const char*, const std::string*>{kKey, &key_pem},
                                   {kCert, &cert_pem},
                                   {kClientCa, &client_ca_pem}}) {
    if (text->empty()) continue;
    if (absl::Status written = WriteFile(absl::StrCat(gen_dir, "/", file), *text, mtime);
        !written.ok()) {
      return written;
    }
  }
  const std::string link = absl::StrCat(dir_, "/current");
  const std::string staged_link = absl::StrCat(link, ".next");
  ::unlink(staged_link.c_str());
  if (::symlink(name.c_str(), staged_link.c_str()) != 0) return Errno("cannot link", staged_link);
  if (::rename(staged_link.c_str(), link.c_str()) != 0) return Errno("cannot rename", staged_link);
  generation_ = generation;
  last_mtime_ = mtime;
  std::error_code ignored;
  fs::remove_all(absl::StrCat(dir_, "/g", generation - kGenerationsKept - 1), ignored);
  return absl::OkStatus();
}

}  // namespace locus::server::auth
