-- The frames: one row per stored frame (storage/README.md, "PostgreSQL").
CREATE EXTENSION IF NOT EXISTS postgis;

CREATE TABLE locus_frames (
  source_id text NOT NULL,
  -- A uint64: numeric keeps every id and its order.
  frame_id numeric(20, 0) NOT NULL CHECK (frame_id >= 0),
  acquired_ns bigint NOT NULL,  -- the robot's clock, ns since the Unix epoch
  received_ns bigint NOT NULL,  -- the server's clock when stored; retention ages by it
  -- sensor_in_world, the 4 x 4 matrix's 16 values row by row.
  sensor_in_world double precision[] NOT NULL,
  -- The world-frame xy box of the frame's valid points (NULL: none valid).
  footprint geometry(Polygon) NULL,
  record_bytes bigint NOT NULL,  -- bytes of `record` before compression
  -- The frame's index entry (storage/internal/record_format.h): its FrameInfo,
  -- what listing reads instead of pixels.
  info bytea NOT NULL,
  -- The record (storage/internal/record_format.h); TOAST compresses it.
  record bytea COMPRESSION lz4 NOT NULL,
  PRIMARY KEY (source_id, frame_id)
);

-- FrameStore::List's order, and retention's (oldest acquired first).
CREATE INDEX locus_frames_by_acquisition ON locus_frames (acquired_ns DESC, frame_id DESC, source_id);
CREATE INDEX locus_frames_by_reception ON locus_frames (received_ns);
-- The subimage query: frames whose footprint meets a map's polygon.
CREATE INDEX locus_frames_footprint ON locus_frames USING gist (footprint);
