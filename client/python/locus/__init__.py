"""Python client of the Locus terrain map server (locus.v1.TerrainMapService).

    import locus
    with locus.Client("127.0.0.1:50051") as client:
        m = client.get_elevation_map([(2, -1), (4, -1), (4, 1), (2, 1)], 0.05)
        m.elevation_m[m.label == locus.KNOWN]

The wire stubs (locus.v1.*_pb2) are generated from proto/locus/v1 at build time.
"""

from locus.client import Client, FrameAck, LocusError, MapWatch
from locus.frames import Leg, RangeConversion, make_frame
from locus.geometry import Pose
from locus.maps import KNOWN, OCCLUDED, UNKNOWN, ElevationMap, map_request

__all__ = ["Client", "ElevationMap", "FrameAck", "KNOWN", "Leg", "LocusError", "MapWatch", "OCCLUDED", "Pose",
           "RangeConversion", "UNKNOWN", "make_frame", "map_request"]
