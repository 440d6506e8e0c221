# buf (https://buf.build) lint configuration of the locus.v1 wire contract:
# `cd proto && buf lint` (CTest: deploy_buf_lint). The STANDARD rules, with
# the exceptions below, each scoped to the files it concerns.
version: v2
lint:
  use:
    - STANDARD
  ignore:
    # googleapis' own google.rpc.Status and google.rpc.BadRequest, written out
    # wire-compatible (Debian 12 ships neither): their package name is
    # googleapis', not ours to version (PACKAGE_VERSION_SUFFIX).
    - google/rpc
    # gRPC's own grpc.health.v1 as gRPC publishes it (the health service's
    # descriptor, for reflection): its names are gRPC's, fixed on the wire.
    - grpc/health
  ignore_only:
    # The service takes and returns the domain messages themselves (Frame,
    # FrameAck, MapRequest, ElevationMap, Subimage, ...), not one wrapper per
    # RPC: WatchElevationMap streams the very ElevationMap GetElevationMap
    # answers and takes the same MapRequest, so clients (C++, Python) decode
    # and render both with one code path. Renaming them to
    # <Rpc>Request/<Rpc>Response would change every v1 client's source for no
    # change on the wire.
    RPC_REQUEST_STANDARD_NAME:
      - locus/v1/terrain_map_service.proto
    RPC_RESPONSE_STANDARD_NAME:
      - locus/v1/terrain_map_service.proto
    RPC_REQUEST_RESPONSE_UNIQUE:
      - locus/v1/terrain_map_service.proto
    # CELL_LABEL_UNKNOWN = 0 is a real label, not "unset": a cell nothing
    # says anything about is UNKNOWN (the paper's label), so the zero value
    # every unset byte decodes to is the right one (ENUM_ZERO_VALUE_SUFFIX).
    ENUM_ZERO_VALUE_SUFFIX:
      - locus/v1/elevation_map.proto
