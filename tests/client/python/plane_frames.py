"""Range frames of a flat world plane z = ground_z_m, ray-cast in numpy: the truth is known.

The ray geometry is locus.v1.ScannerModel's contract, restated here as the test's oracle.
"""

import numpy as np

import locus

ROWS = COLS = 256
FOV_RAD = np.pi / 3
BODY_HEIGHT_M = 2.0
# The simulator's default mount: on top of the body, pitched 55 degrees down.
SENSOR_IN_BODY = locus.Pose.from_rpy((0.5, 0.0, 1.5), pitch_rad=np.radians(55.0))
CONVERSION = locus.RangeConversion(range_stddev_m=0.01)
# Six feet on the ground around the body (the server masks nothing without a leg geometry).
LEGS = [locus.Leg((x, y, -BODY_HEIGHT_M)) for x in (-1.0, 0.0, 1.0) for y in (-1.0, 1.0)]


def pixel_rays():
    azimuth = FOV_RAD / 2 - (np.arange(COLS) + 0.5) * FOV_RAD / COLS
    elevation = FOV_RAD / 2 - (np.arange(ROWS) + 0.5) * FOV_RAD / ROWS
    a, e = np.meshgrid(azimuth, elevation)
    return np.stack([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)], axis=-1)


def plane_frame(frame_id, body_x_m, acquired_ns, ground_z_m=0.0, source_id="python-plane"):
    body_in_world = locus.Pose((body_x_m, 0.0, ground_z_m + BODY_HEIGHT_M))
    sensor_in_world = body_in_world * SENSOR_IN_BODY
    rays_world = pixel_rays() @ sensor_in_world.rotation_matrix().T
    height_m = sensor_in_world.translation_m[2] - ground_z_m
    with np.errstate(divide="ignore", invalid="ignore"):
        range_m = np.where(rays_world[..., 2] < -1e-6, height_m / -rays_world[..., 2], np.inf)
    seen = range_m < 0.95 * CONVERSION.ambiguity_interval_m
    counts = np.where(seen, np.rint((range_m - CONVERSION.offset_m) /
                                    CONVERSION.scale_m_per_count), 0).astype(np.uint16)
    reflectance = np.where(seen, 2000, 0).astype(np.uint16)
    return locus.make_frame(source_id, frame_id, acquired_ns, counts, reflectance, body_in_world,
                            SENSOR_IN_BODY, LEGS, CONVERSION, FOV_RAD, FOV_RAD)
