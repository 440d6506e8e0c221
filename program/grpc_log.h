#ifndef LOCUS_PROGRAM_GRPC_LOG_H_
#define LOCUS_PROGRAM_GRPC_LOG_H_

// gRPC's own messages (errors by default, GRPC_VERBOSITY for more) as "grpc"
// events of the program's log, so that with --log_format=json every line of
// stderr is JSON. In locus_program_grpc, apart from locus_program, so that
// the core-only build needs no gRPC.

namespace locus::program {

// Routes gRPC's log through Log from now on. Any thread, any number of times.
void LogGrpcMessages();

}  // namespace locus::program

#endif  // LOCUS_PROGRAM_GRPC_LOG_H_
