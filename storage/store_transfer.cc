#include "storage/store_transfer.h"

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/status_macros.h"
#include "storage/internal/record_format.h"

namespace locus::storage {
namespace {

using internal::KeyForMessage;

// Oldest acquisition first (List's order reversed): the destination's
// buckets (RocksDB) come out as a live store's.
std::vector<FrameInfo> OldestFirst(std::vector<FrameInfo> infos) {
  std::reverse(infos.begin(), infos.end());
  return infos;
}

// The destination's copy of the frame is the source's, record for record:
// the same bytes once encoded with the same receive time.
absl::Status CheckCopied(const FrameStore& to, const core::PreprocessedFrame& frame,
                         const FrameInfo& info) {
  absl::StatusOr<core::PreprocessedFrame> copied = to.Get(info.key);
  if (!copied.ok()) {
    return absl::DataLossError(
        absl::StrCat("reading it back from the destination: ", copied.status().message()));
  }
  if (internal::EncodeFrameRecord(*copied, info.received_ns) !=
      internal::EncodeFrameRecord(frame, info.received_ns)) {
    return absl::DataLossError("the destination's record differs from the source's");
  }
  return absl::OkStatus();
}

// Copies one frame: true when newly stored, false when already there.
absl::StatusOr<bool> CopyFrame(const FrameStore& from, FrameStore& to, CopiedReceiveTime& stamp,
                               const FrameInfo& info) {
  absl::StatusOr<core::PreprocessedFrame> frame = from.Get(info.key);
  if (!frame.ok()) {
    return absl::Status(frame.status().code(),
                        absl::StrCat("reading it from the source: ", frame.status().message()));
  }
  stamp.Set(info.received_ns);
  absl::StatusOr<PutResult> put = to.Put(*frame);
  if (!put.ok()) {
    return absl::Status(put.status().code(),
                        absl::StrCat("storing it in the destination: ", put.status().message()));
  }
  LOCUS_RETURN_IF_ERROR(CheckCopied(to, *frame, info));
  return put->newly_stored;
}

}  // namespace

absl::StatusOr<StoreTransfer> CopyFrames(const FrameStore& from, FrameStore& to,
                                         CopiedReceiveTime& stamp,
                                         const TransferProgress& progress) {
  absl::StatusOr<std::vector<FrameInfo>> listed = from.List();
  if (!listed.ok()) {
    return absl::Status(listed.status().code(),
                        absl::StrCat("listing the source's frames: ", listed.status().message()));
  }
  StoreTransfer transfer;
  transfer.listed = listed->size();
  for (const FrameInfo& info : OldestFirst(*std::move(listed))) {
    const absl::StatusOr<bool> copied = CopyFrame(from, to, stamp, info);
    if (!copied.ok()) {
      transfer.failed.push_back({info.key, copied.status().ToString()});
    } else if (*copied) {
      ++transfer.copied;
    } else {
      ++transfer.already_present;
    }
    if (progress) progress(transfer);
  }
  return transfer;
}

absl::StatusOr<StoreTransfer> CopyStore(const std::string& from_spec, const std::string& to_spec,
                                        const TransferProgress& progress) {
  absl::StatusOr<std::unique_ptr<FrameStore>> from = OpenFrameStore(from_spec);
  if (!from.ok()) {
    return absl::Status(from.status().code(),
                        absl::StrCat("opening the source: ", from.status().message()));
  }
  CopiedReceiveTime stamp;
  FrameStoreOptions to_options;  // no retention: the move reclaims nothing
  to_options.receive_clock = stamp.clock();
  absl::StatusOr<std::unique_ptr<FrameStore>> to = OpenFrameStore(to_spec, to_options);
  if (!to.ok()) {
    return absl::Status(to.status().code(),
                        absl::StrCat("opening the destination: ", to.status().message()));
  }
  return CopyFrames(**from, **to, stamp, progress);
}

std::string FormatStoreTransfer(const StoreTransfer& transfer) {
  std::string out = absl::StrCat(transfer.listed, " frames: ", transfer.copied, " copied, ",
                                 transfer.already_present, " already present, ",
                                 transfer.failed.size(), " failed\n");
  for (const FrameProblem& problem : transfer.failed) {
    absl::StrAppend(&out, "  failed ", KeyForMessage(problem.key), ": ", problem.problem, "\n");
  }
  return out;
}

}  // namespace locus::storage
