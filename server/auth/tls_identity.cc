#include "server/auth/tls_identity.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "grpcpp/security/tls_certificate_provider.h"
#include "grpcpp/security/tls_credentials_options.h"
#include "server/auth/listen_security.h"

namespace locus::server::auth {
namespace {

absl::Status Errno(absl::string_view what, absl::string_view name) {
  return absl::InternalError(
      absl::StrCat("TLS files: ", what, " '", name, "': ", std::strerror(errno)));
}

// The path by which gRPC's watcher opens and stats descriptor `fd`.
std::string FdPath(int fd) { return absl::StrCat("/proc/self/fd/", fd); }

// A new memory file `name` holding `text`, dated `mtime` and sealed (no
// write, grow or shrink can change it after its check): its descriptor.
absl::StatusOr<int> MemoryFile(const char* name, const std::string& text, absl::Time mtime) {
  const int fd = ::memfd_create(name, MFD_CLOEXEC | MFD_ALLOW_SEALING);
  if (fd < 0) return Errno("cannot make the memory file", name);
  std::size_t written = 0;
  while (written < text.size()) {
    const ssize_t n = ::write(fd, text.data() + written, text.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const absl::Status error = Errno("cannot write the memory file", name);
      ::close(fd);
      return error;
    }
    written += static_cast<std::size_t>(n);
  }
  const struct timespec times[2] = {absl::ToTimespec(mtime), absl::ToTimespec(mtime)};
  if (::futimens(fd, times) != 0 ||
      ::fcntl(fd, F_ADD_SEALS, F_SEAL_SHRINK | F_SEAL_GROW | F_SEAL_WRITE | F_SEAL_SEAL) != 0) {
    const absl::Status error = Errno("cannot date and seal the memory file", name);
    ::close(fd);
    return error;
  }
  return fd;
}

// Makes `*fd` (or, the first time, -1) name a memory file of `text`: the
// new file takes the old one's descriptor number in one dup2, so its
// /proc/self/fd path never names nothing.
absl::Status Stage(const char* name, const std::string& text, absl::Time mtime, int* fd) {
  absl::StatusOr<int> staged = MemoryFile(name, text, mtime);
  if (!staged.ok()) return staged.status();
  if (*fd < 0) {
    *fd = *staged;
    return absl::OkStatus();
  }
  absl::Status swapped = absl::OkStatus();
  if (::dup3(*staged, *fd, O_CLOEXEC) != *fd) swapped = Errno("cannot swap in", name);
  ::close(*staged);
  return swapped;
}

}  // namespace

absl::StatusOr<std::unique_ptr<TlsIdentity>> TlsIdentity::Create(const TlsOptions& tls) {
  std::unique_ptr<TlsIdentity> identity(new TlsIdentity(tls));
  std::string identity_path, client_ca_path;
  {
    absl::MutexLock lock(&identity->mutex_);
    if (absl::Status staged = identity->StageLocked(); !staged.ok()) return staged;
    identity_path = FdPath(identity->identity_fd_);
    if (identity->client_ca_fd_ >= 0) client_ca_path = FdPath(identity->client_ca_fd_);
  }
  auto provider = std::make_shared<grpc::experimental::FileWatcherCertificateProvider>(
      identity_path, identity_path, client_ca_path, kRefreshSeconds);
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
  // server is gone), so it never opens a descriptor number reused later.
  credentials_.reset();
  absl::MutexLock lock(&mutex_);
  for (const int fd : {identity_fd_, client_ca_fd_}) {
    if (fd >= 0) ::close(fd);
  }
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
  // Whole seconds, each pair later than the last (see the header).
  const absl::Time mtime = std::max(absl::FromUnixSeconds(absl::ToUnixSeconds(absl::Now())),
                                    last_mtime_ + absl::Seconds(1));
  const std::string chain_then_key =
      absl::StrCat(cert_pem, cert_pem.empty() || cert_pem.back() == '\n' ? "" : "\n", key_pem);
  if (absl::Status staged = Stage("locus-tls-identity", chain_then_key, mtime, &identity_fd_);
      !staged.ok()) {
    return staged;
  }
  if (!client_ca_pem.empty()) {
    if (absl::Status staged = Stage("locus-tls-client-ca", client_ca_pem, mtime, &client_ca_fd_);
        !staged.ok()) {
      return staged;
    }
  }
  last_mtime_ = mtime;
  return absl::OkStatus();
}

}  // namespace locus::server::auth
