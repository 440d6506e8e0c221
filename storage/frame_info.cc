#include "storage/frame_info.h"

namespace locus::storage {

FrameInfo InfoOf(const core::PreprocessedFrame& frame) {
  FrameInfo info;
  const core::RangeFrame& tags = frame.frame;
  info.key = {tags.source_id, tags.frame_id};
  info.acquired_ns = tags.acquired_ns;
  info.scanner = tags.scanner;
  info.conversion = tags.conversion;
  info.robot = tags.robot;
  info.sensor_in_body = tags.sensor_in_body;
  info.sensor_in_world = tags.sensor_in_world;
  info.world_in_sensor = frame.world_in_sensor;
  info.sensor_temperature_c = tags.sensor_temperature_c;
  info.valid_pixels = frame.valid_pixels;
  info.points_min_world_m = frame.points_min_world_m;
  info.points_max_world_m = frame.points_max_world_m;
  info.stats = frame.stats;
  return info;
}

core::RangeFrame TagsOf(const FrameInfo& info) {
  core::RangeFrame frame;
  frame.source_id = info.key.source_id;
  frame.frame_id = info.key.frame_id;
  frame.acquired_ns = info.acquired_ns;
  frame.scanner = info.scanner;
  frame.conversion = info.conversion;
  frame.robot = info.robot;
  frame.sensor_in_body = info.sensor_in_body;
  frame.sensor_in_world = info.sensor_in_world;
  frame.sensor_temperature_c = info.sensor_temperature_c;
  return frame;
}

}  // namespace locus::storage
