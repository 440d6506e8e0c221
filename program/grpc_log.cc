#include "program/grpc_log.h"

#include "grpc/support/log.h"
#include "program/logging.h"

namespace locus::program {
namespace {

void LogFromGrpc(gpr_log_func_args* args) {
  const LogLevel level = args->severity == GPR_LOG_SEVERITY_ERROR  ? LogLevel::kError
                         : args->severity == GPR_LOG_SEVERITY_INFO ? LogLevel::kInfo
                                                                   : LogLevel::kDebug;
  Log(level, "grpc", {{"file", args->file}, {"line", args->line}, {"message", args->message}});
}

}  // namespace

void LogGrpcMessages() { gpr_set_log_function(LogFromGrpc); }

}  // namespace locus::program
