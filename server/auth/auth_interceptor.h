#ifndef LOCUS_SERVER_AUTH_AUTH_INTERCEPTOR_H_
#define LOCUS_SERVER_AUTH_AUTH_INTERCEPTOR_H_

#include <memory>

#include "grpcpp/support/server_interceptor.h"
#include "server/auth/call_authorizer.h"

namespace locus::server::auth {

// A gRPC server interceptor factory: for every call of a method that is not
// open (method_policy.h), it reads the call's `authorization` metadata when
// it arrives, before any handler runs, and records `authorizer`'s decision
// until gRPC is done with the call. Unlike an AuthMetadataProcessor, which
// gRPC 1.51 runs only on secure credentials, it sees every call: TLS,
// plaintext loopback and in-process. `authorizer` must outlive the server.
std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface> NewAuthInterceptorFactory(
    CallAuthorizer* authorizer);

}  // namespace locus::server::auth

#endif  // LOCUS_SERVER_AUTH_AUTH_INTERCEPTOR_H_
