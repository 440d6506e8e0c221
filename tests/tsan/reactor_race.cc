// locus_tsan_reactor [--racy]: the proof that the ThreadSanitizer job sees a
// race in a Locus gRPC reactor under the suppressions CI uses
// (suppressions.txt, tests/tsan/README.md). A real gRPC server (called over
// its in-process channel and over loopback TCP) runs one callback reactor per
// call, shaped like the server's MapWatchReactor: gRPC calls OnReadDone on
// its own thread, the reactor hands the work to a locus::server::WorkerPool
// task, and that task writes the reply and finishes the call from the pool's
// thread. Both count the call into a tally guarded by an absl::Mutex. With
// --racy the count is also bumped outside the lock, in OnReadDone (under
// gRPC's callback frames) and in the pool task: a data race TSan must report
// (the ctest locus_tsan_reports_reactor_race).
//
// Without --racy the program is race-free, yet TSan reports gRPC's hand-off
// of the call from the pool thread (StartWriteAndFinish) to the gRPC thread
// that runs OnDone, which goes through libgrpc's uninstrumented atomics
// (README.md, "What TSan cannot see"): that run shows the limit by hand.
//
// The two sides take turns to count (taking_turns.h), so their counts are
// never ordered by the pool's locking.

#include <cstdio>
#include <memory>
#include <string>
#include <string_view>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "absl/synchronization/notification.h"
#include "grpcpp/generic/async_generic_service.h"
#include "grpcpp/generic/generic_stub.h"
#include "grpcpp/grpcpp.h"
#include "server/worker_pool.h"
#include "tests/tsan/taking_turns.h"

namespace {

constexpr int kCalls = 3;
constexpr char kMethod[] = "/locus.tsan.Tally/Count";

// The count of calls served, in the style of the server's counters.
class CallTally {
 public:
  explicit CallTally(bool racy) : racy_(racy) {}

  void Count() {
    if (racy_) ++calls_unguarded_;  // the deliberate race
    absl::MutexLock lock(&mutex_);
    ++calls_;
  }

  int calls() const {
    absl::MutexLock lock(&mutex_);
    return calls_;
  }

 private:
  const bool racy_;
  mutable absl::Mutex mutex_;
  int calls_ ABSL_GUARDED_BY(mutex_) = 0;
  int calls_unguarded_ = 0;
};

// One call: reads the request, counts on the gRPC thread and on a pool
// thread, and answers from the pool thread. gRPC owns it until OnDone.
class TallyReactor final : public grpc::ServerGenericBidiReactor {
 public:
  TallyReactor(CallTally* tally, locus::server::WorkerPool* pool) : tally_(tally), pool_(pool) {
    StartRead(&request_);
  }

  void OnReadDone(bool ok) override {
    if (!ok) {
      Finish(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "no request"));
      return;
    }
    if (!pool_->TrySubmit([this] { Answer(); })) {
      Finish(grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED, "pool full"));
      return;
    }
    turns_.Take([this] { tally_->Count(); });
  }

  void OnDone() override { delete this; }

 private:
  ~TallyReactor() override = default;

  // On the pool's thread, as MapWatchReactor::Build.
  void Answer() {
    turns_.Take([this] { tally_->Count(); });
    StartWriteAndFinish(&request_, grpc::WriteOptions(), grpc::Status::OK);
  }

  CallTally* const tally_;
  locus::server::WorkerPool* const pool_;
  grpc::ByteBuffer request_;
  locus::tsan::TakingTurns turns_;
};

class TallyService final : public grpc::CallbackGenericService {
 public:
  TallyService(CallTally* tally, locus::server::WorkerPool* pool) : tally_(tally), pool_(pool) {}

  grpc::ServerGenericBidiReactor* CreateReactor(
      grpc::GenericCallbackServerContext* context) override {
    if (context->method() != kMethod) return CallbackGenericService::CreateReactor(context);
    return new TallyReactor(tally_, pool_);
  }

 private:
  CallTally* const tally_;
  locus::server::WorkerPool* const pool_;
};

// One unary call through the generic stub; true when it came back OK.
bool CallOnce(grpc::GenericStub& stub) {
  const std::string payload = "frame";
  grpc::Slice slice(payload);
  grpc::ByteBuffer request(&slice, 1);
  grpc::ByteBuffer reply;
  grpc::ClientContext context;
  grpc::Status status;
  absl::Notification done;
  stub.UnaryCall(&context, kMethod, grpc::StubOptions(), &request, &reply, [&](grpc::Status s) {
    status = std::move(s);
    done.Notify();
  });
  done.WaitForNotification();
  if (!status.ok()) std::fprintf(stderr, "call failed: %s\n", status.error_message().c_str());
  return status.ok();
}

}  // namespace

int main(int argc, char** argv) {
  const bool racy = argc > 1 && std::string_view(argv[1]) == "--racy";
  CallTally tally(racy);
  locus::server::WorkerPool pool("tally", 2, kCalls);
  TallyService service(&tally, &pool);

  int port = 0;
  grpc::ServerBuilder builder;
  builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
  builder.RegisterCallbackGenericService(&service);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (server == nullptr || port == 0) {
    std::fprintf(stderr, "the server did not start\n");
    return 1;
  }
  // The server's tests use the in-process channel, its programs loopback
  // TCP: both transports' threads and frees are in the run.
  for (const std::shared_ptr<grpc::Channel>& channel :
       {server->InProcessChannel(grpc::ChannelArguments()),
        grpc::CreateChannel("127.0.0.1:" + std::to_string(port),
                            grpc::InsecureChannelCredentials())}) {
    grpc::GenericStub stub(channel);
    for (int i = 0; i < kCalls; ++i) {
      if (!CallOnce(stub)) return 1;
    }
  }
  server->Shutdown();
  pool.Shutdown();
  std::printf("calls counted: %d of %d\n", tally.calls(), 4 * kCalls);
  return tally.calls() == 4 * kCalls ? 0 : 1;
}
