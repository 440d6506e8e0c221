#ifndef LOCUS_SERVER_AUTH_TLS_IDENTITY_H_
#define LOCUS_SERVER_AUTH_TLS_IDENTITY_H_

// The TLS files of the listening port (--tls_cert, --tls_key,
// --tls_client_ca), reread on SIGHUP: new connections get the new
// certificate, open ones keep theirs.
//
// gRPC 1.51 changes a running server's certificate only through its
// FileWatcherCertificateProvider, which polls files and serves whatever
// they hold: it does not check that a key belongs to its certificate, so a
// key and certificate replaced one after the other would be served half
// old, half new. So the watcher never sees the operator's files: it watches
// a private copy (a 0700 directory from mkdtemp under $TMPDIR, files 0600)
// of files that passed ReadTlsFiles. `current` there is a symlink to the
// generation served; a reload writes the next generation and swaps the
// link with one rename(2), each generation's files dated one second after
// the last's, so the watcher (which rereads when a file's time changes
// while it reads, in whole seconds) loads the old set or the new, never a
// mix. A kill -9 leaves that directory (locus-tls-*) behind.

#include <memory>
#include <string>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "grpcpp/security/server_credentials.h"
#include "server/server_options.h"

namespace locus::server::auth {

class TlsIdentity {
 public:
  // How often gRPC looks at the copy: a reload is served within this.
  static constexpr int kRefreshSeconds = 1;

  // Checks `tls`'s files (INVALID_ARGUMENT naming the flag, ReadTlsFiles)
  // and stages them; INTERNAL when the private copy cannot be made.
  static absl::StatusOr<std::unique_ptr<TlsIdentity>> Create(const TlsOptions& tls);
  ~TlsIdentity();  // removes the private copy
  TlsIdentity(const TlsIdentity&) = delete;
  TlsIdentity& operator=(const TlsIdentity&) = delete;

  // TLS (mutual with client_ca_file) served from the private copy.
  std::shared_ptr<grpc::ServerCredentials> credentials() const { return credentials_; }

  // Rereads the files: when they pass ReadTlsFiles, new connections get
  // them within kRefreshSeconds; otherwise the files before stay served and
  // the status says why (INVALID_ARGUMENT naming the flag).
  absl::Status Reload();

 private:
  TlsIdentity(TlsOptions tls, std::string dir) : tls_(std::move(tls)), dir_(std::move(dir)) {}
  absl::Status StageLocked() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_);

  const TlsOptions tls_;
  const std::string dir_;  // the private copy
  absl::Mutex mutex_;
  int generation_ ABSL_GUARDED_BY(mutex_) = 0;
  absl::Time last_mtime_ ABSL_GUARDED_BY(mutex_) = absl::InfinitePast();
  std::shared_ptr<grpc::ServerCredentials> credentials_;
};

}  // namespace locus::server::auth

#endif  // LOCUS_SERVER_AUTH_TLS_IDENTITY_H_
