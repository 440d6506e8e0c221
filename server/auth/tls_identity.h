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
// old, half new. So the watcher never sees the operator's files: it reads
// memory files (memfd_create) of files that passed ReadTlsFiles, by their
// /proc/self/fd/N paths, which it opens and stats like any file. Nothing
// is written to a file system: TLS needs no writable $TMPDIR, and a kill -9
// leaves no copy of the key behind.
//
// The certificate chain and the key are one memory file (the chain, then
// the key: OpenSSL's PEM readers skip the blocks of the other kind), whose
// path the watcher is given as both the certificate and the key file. A
// reload writes the next pair to a new memory file and dup2(2)s it onto the
// same descriptor, so the path names the old pair or the new, never a mix;
// each pair's file is dated one second after the last's, so a watcher that
// read across the swap sees the time change (it compares a file's time, in
// whole seconds, before and after reading) and reads again.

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
  // and stages them; INTERNAL when a memory file cannot be made.
  static absl::StatusOr<std::unique_ptr<TlsIdentity>> Create(const TlsOptions& tls);
  ~TlsIdentity();  // closes the memory files
  TlsIdentity(const TlsIdentity&) = delete;
  TlsIdentity& operator=(const TlsIdentity&) = delete;

  // TLS (mutual with client_ca_file) served from the memory files.
  std::shared_ptr<grpc::ServerCredentials> credentials() const { return credentials_; }

  // Rereads the files: when they pass ReadTlsFiles, new connections get
  // them within kRefreshSeconds; otherwise the files before stay served and
  // the status says why (INVALID_ARGUMENT naming the flag).
  absl::Status Reload();

 private:
  explicit TlsIdentity(TlsOptions tls) : tls_(std::move(tls)) {}
  absl::Status StageLocked() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_);

  const TlsOptions tls_;
  absl::Mutex mutex_;
  // The descriptors the watcher's paths name (-1 before the first stage;
  // client_ca_fd_ stays -1 without --tls_client_ca).
  int identity_fd_ ABSL_GUARDED_BY(mutex_) = -1;  // chain, then key
  int client_ca_fd_ ABSL_GUARDED_BY(mutex_) = -1;
  absl::Time last_mtime_ ABSL_GUARDED_BY(mutex_) = absl::InfinitePast();
  std::shared_ptr<grpc::ServerCredentials> credentials_;
};

}  // namespace locus::server::auth

#endif  // LOCUS_SERVER_AUTH_TLS_IDENTITY_H_
