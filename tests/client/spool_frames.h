#ifndef LOCUS_TESTS_CLIENT_SPOOL_FRAMES_H_
#define LOCUS_TESTS_CLIENT_SPOOL_FRAMES_H_

// The small frames the spool tests append, and what one takes in a spool.

#include <cstdint>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "locus/v1/frame.pb.h"
#include "proto/conversions.h"
#include "sensor_bridge/bridge/frame_spool.h"
#include "tests/client/fake_terrain_map_service.h"
#include "tests/support/status_matchers.h"

namespace locus::testing {

// SmallFrame(frame_id) on the wire.
inline v1::Frame Wire(uint64_t frame_id) {
  v1::Frame wire;
  proto::FrameToProto(SmallFrame(frame_id), &wire);
  return wire;
}

// Bytes one small frame takes in the spool.
inline int64_t FrameBytes() {
  auto spool = bridge::FrameSpool::Open({});
  EXPECT_THAT(spool, IsOk());
  EXPECT_THAT((*spool)->Append(Wire(1), 0), IsOk());
  return (*spool)->counters().bytes;
}

}  // namespace locus::testing

#endif  // LOCUS_TESTS_CLIENT_SPOOL_FRAMES_H_
