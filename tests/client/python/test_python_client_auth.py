"""The Python client's TLS and token hooks against a real locus-server process with TLS
and a token file; certificates made by openssl at test time.

Run by CTest with PYTHONPATH at the built package and LOCUS_SERVER at the server binary.
"""

import hashlib
import pathlib
import secrets
import subprocess
import tempfile
import time
import unittest

import grpc

import locus
import plane_frames
from test_python_client import LocusServerProcess


def openssl(scratch: pathlib.Path, *args: str) -> None:
    subprocess.run(["openssl", *args], cwd=scratch, check=True, capture_output=True)


def make_pki(scratch: pathlib.Path) -> None:
    """ca.pem/key and server.pem/key (SAN 127.0.0.1) signed by it."""
    ec = ["-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-nodes"]
    openssl(scratch, "req", "-x509", *ec, "-days", "1", "-keyout", "ca.key", "-out", "ca.pem",
            "-subj", "/CN=Python Test CA", "-addext", "basicConstraints=critical,CA:TRUE",
            "-addext", "keyUsage=critical,keyCertSign")
    openssl(scratch, "req", *ec, "-keyout", "server.key", "-out", "server.csr",
            "-subj", "/CN=localhost")
    (scratch / "server.ext").write_text("subjectAltName=IP:127.0.0.1,DNS:localhost\n"
                                        "extendedKeyUsage=serverAuth\n")
    openssl(scratch, "x509", "-req", "-in", "server.csr", "-CA", "ca.pem", "-CAkey", "ca.key",
            "-set_serial", "1", "-days", "1", "-out", "server.pem", "-extfile", "server.ext")


class PythonClientAuthTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.scratch_dir = tempfile.TemporaryDirectory()
        scratch = pathlib.Path(cls.scratch_dir.name)
        cls.scratch = scratch
        make_pki(scratch)
        cls.robot_token = secrets.token_hex(32)
        cls.viewer_token = secrets.token_hex(32)
        sha = lambda token: "sha256:" + hashlib.sha256(token.encode()).hexdigest()
        (scratch / "tokens").write_text(
            "LOCUS-TOKENS 1\n"
            f"robot {sha(cls.robot_token)} roles=ingest sources=python-plane\n"
            f"viewer {sha(cls.viewer_token)} roles=read\n")
        (scratch / "viewer.token").write_text(cls.viewer_token + "\n")
        cls.server = LocusServerProcess(scratch, [
            "--tls_cert", str(scratch / "server.pem"), "--tls_key", str(scratch / "server.key"),
            "--token_file", str(scratch / "tokens")])
        cls.address = cls.server.address
        cls.ca = str(scratch / "ca.pem")

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()
        cls.scratch_dir.cleanup()

    def test_tls_and_a_read_token_from_a_file_get_stats(self):
        with locus.Client(self.address, timeout_s=10.0, tls_ca=self.ca,
                          token_file=str(self.scratch / "viewer.token")) as client:
            self.assertIn("frames_stored", client.get_stats())

    def test_a_token_writes_its_own_source_only(self):
        with locus.Client(self.address, timeout_s=10.0, tls_ca=self.ca,
                          token=self.robot_token) as client:
            now_ns = time.time_ns()
            acks = client.send_frames([
                plane_frames.plane_frame(1, 0.0, now_ns - 2 * 10**9),
                plane_frames.plane_frame(1, 0.0, now_ns - 10**9, source_id="someone-else")])
            self.assertEqual(acks[0].code, 0, acks[0].message)
            self.assertEqual(acks[1].code, grpc.StatusCode.PERMISSION_DENIED.value[0])
            self.assertIn("frame.source_id", acks[1].message)
            with self.assertRaises(locus.LocusError) as refused:
                client.get_stats()  # ingest only
            self.assertEqual(refused.exception.code, grpc.StatusCode.PERMISSION_DENIED)

    def test_no_token_is_unauthenticated(self):
        with locus.Client(self.address, timeout_s=10.0, tls_ca=self.ca) as client:
            with self.assertRaises(locus.LocusError) as refused:
                client.get_stats()
            self.assertEqual(refused.exception.code, grpc.StatusCode.UNAUTHENTICATED)

    def test_plaintext_to_the_tls_server_is_refused(self):
        with locus.Client(self.address, timeout_s=5.0, token=self.viewer_token) as client:
            with self.assertRaises(locus.LocusError) as refused:
                client.get_stats()
            self.assertEqual(refused.exception.code, grpc.StatusCode.UNAVAILABLE)


if __name__ == "__main__":
    unittest.main()
