"""The Python client against a real locus-server process with a RocksDB store.

Run by CTest with PYTHONPATH at the built package (build/client/python) and LOCUS_SERVER
at the server binary.
"""

import os
import pathlib
import subprocess
import tempfile
import threading
import time
import unittest

import grpc
import numpy as np

import locus
import plane_frames

REGION = [(2.0, -1.0), (4.0, -1.0), (4.0, 1.0), (2.0, 1.0)]
RESOLUTION_M = 0.05


class LocusServerProcess:
    """locus-server on a free loopback port, its store in a temp dir, with `extra_args`;
    stopped with SIGTERM."""

    def __init__(self, scratch: pathlib.Path, extra_args=()):
        port_file = scratch / "port"
        self.process = subprocess.Popen(
            [os.environ["LOCUS_SERVER"], "--listen", "127.0.0.1:0",
             "--store", f"rocksdb:{scratch / 'store'}", "--port_file", str(port_file),
             *extra_args],
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        deadline = time.monotonic() + 30
        while not port_file.exists():
            if self.process.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError(f"locus-server did not start: {self.process.stderr.read()!r}")
            time.sleep(0.02)
        self.address = f"127.0.0.1:{port_file.read_text().strip()}"

    def stop(self):
        self.process.terminate()
        self.process.wait(timeout=30)
        self.process.stderr.close()


def walk(count, start_frame_id=1):
    """Frames of a walk along +x over the plane z = 0, a quarter metre a step."""
    now_ns = time.time_ns()
    return [plane_frames.plane_frame(start_frame_id + i, 0.25 * i, now_ns - (count - i) * 10**9)
            for i in range(count)]


class PythonClientTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.scratch = tempfile.TemporaryDirectory()
        cls.server = LocusServerProcess(pathlib.Path(cls.scratch.name))
        cls.client = locus.Client(cls.server.address, timeout_s=30.0)
        cls.walk = walk(3)
        acks = cls.client.send_frames(cls.walk)
        assert [a.code for a in acks] == [0, 0, 0], acks

    @classmethod
    def tearDownClass(cls):
        cls.client.close()
        cls.server.stop()
        cls.scratch.cleanup()

    def test_map_of_a_plane_is_known_at_its_height_as_numpy_layers(self):
        m = self.client.get_elevation_map(REGION, RESOLUTION_M, "world")
        self.assertEqual(m.shape, (40, 40))
        self.assertEqual(m.reference_frame, "world")
        self.assertEqual(m.label.dtype, np.uint8)
        self.assertEqual(m.elevation_m.dtype, np.float32)
        known = m.label == locus.KNOWN
        self.assertGreater(known.mean(), 0.95, "the region lies well inside every frame's view")
        self.assertLess(np.abs(m.elevation_m[known]).max(), 0.01)
        self.assertTrue(np.all(np.isfinite(m.stddev_m[known])))
        self.assertTrue(np.all(m.stddev_m[known] > 0))
        self.assertTrue(np.all(np.isnan(m.elevation_m[~known])))
        x, y = m.cell_centres_m()
        self.assertAlmostEqual(float(x.min()), 2.0 + RESOLUTION_M / 2, places=6)
        self.assertAlmostEqual(float(y.max()), 1.0 - RESOLUTION_M / 2, places=6)
        self.assertEqual(m.stats["cells_known"], int(known.sum()))

    def test_body_at_map_is_the_world_map_in_that_frame(self):
        pose = locus.Pose((3.0, 0.0, 0.5))
        local = [(x - 3.0, y) for x, y in REGION]
        m = self.client.get_elevation_map(local, RESOLUTION_M, "body_at", pose_in_world=pose)
        known = m.label == locus.KNOWN
        self.assertGreater(known.mean(), 0.95)
        # The plane z = 0 lies 0.5 m below that frame's origin.
        self.assertLess(np.abs(m.elevation_m[known] + 0.5).max(), 0.02)

    def test_bad_request_raises_invalid_argument_naming_the_field(self):
        with self.assertRaises(locus.LocusError) as raised:
            self.client.get_elevation_map(REGION, 0.0, "world")
        self.assertEqual(raised.exception.code, grpc.StatusCode.INVALID_ARGUMENT)
        self.assertIn("resolution_m", raised.exception.message)
        with self.assertRaises(ValueError):
            locus.map_request(REGION, RESOLUTION_M, frame="sideways")

    def test_resent_frame_is_a_duplicate_and_a_bad_one_is_refused_naming_the_field(self):
        # The very frame stored before (another frame under its key would be
        # refused ALREADY_EXISTS).
        frames = [self.walk[0]]
        bad = plane_frames.plane_frame(99, 0.0, time.time_ns())
        bad.scanner.azimuth_fov_rad = 0.0
        acks = self.client.send_frames(frames + [bad])
        self.assertEqual(len(acks), 2)
        self.assertTrue(acks[0].stored and acks[0].duplicate)
        self.assertEqual(acks[1].code, grpc.StatusCode.INVALID_ARGUMENT.value[0])
        self.assertIn("azimuth_fov_rad", acks[1].message)
        self.assertFalse(acks[1].stored)

    def test_watch_yields_a_map_when_a_frame_that_sees_the_region_is_stored(self):
        with self.client.watch_elevation_map(REGION, RESOLUTION_M, "world") as watch:
            watch.wait_until_subscribed()
            received = []
            reader = threading.Thread(target=lambda: received.append(next(watch)), daemon=True)
            reader.start()
            acks = self.client.send_frames([plane_frames.plane_frame(50, 0.5, time.time_ns())])
            self.assertTrue(acks[0].stored and not acks[0].duplicate)
            reader.join(timeout=30)
            self.assertEqual(len(received), 1, "no map within 30 s of a stored frame")
            self.assertGreater((received[0].label == locus.KNOWN).mean(), 0.95)

    def test_stats_count_the_stored_frames_and_the_maps(self):
        self.client.get_elevation_map(REGION, RESOLUTION_M, "world")
        stats = self.client.get_stats()
        self.assertGreaterEqual(stats["frames_stored"], 3)
        self.assertGreaterEqual(stats["maps_built"], 1)

    def test_unreachable_server_fails_within_the_deadline(self):
        with locus.Client("127.0.0.1:1", timeout_s=2.0) as client:
            started = time.monotonic()
            with self.assertRaises(locus.LocusError) as raised:
                client.get_stats()
            # gRPC retries UNAVAILABLE for reads until the deadline cuts it short.
            self.assertIn(raised.exception.code,
                          (grpc.StatusCode.UNAVAILABLE, grpc.StatusCode.DEADLINE_EXCEEDED))
            self.assertLess(time.monotonic() - started, 10.0)


if __name__ == "__main__":
    unittest.main()
