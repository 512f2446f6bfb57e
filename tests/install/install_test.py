#!/usr/bin/env python3
"""The install step, for real.

`cmake --install BUILD --prefix P` into a temp folder, P then moved to
another temp folder: the moved kplan-server, started without --ctm_dir,
serves the shipped tables (asked through the gRPC API with the moved
`kplan tables`). A kplan-server copied alone to a folder without tables
refuses to start and names every folder it looked in; with
--allow_no_tables it starts. The build tree's own kplan-server finds the
checkout's data/ctm.

Usage: install_test.py --cmake=CMAKE --build_dir=BUILD --source_dir=SRC
    --server=BUILD/bin/kplan-server --checkout_reldir=REL
    --binaries=kplan-server,kplan,kplan-ctm
(REL: the path from the build's bin folder to the checkout's data/ctm.)
"""

import argparse
import os
import re
import select
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import unittest

ARGS = None
TABLE_SUFFIXES = (".kctm", ".tsv")


def shipped_files():
    """The files of data/ctm the install step ships."""
    ctm = os.path.join(ARGS.source_dir, "data", "ctm")
    return sorted(f for f in os.listdir(ctm)
                  if f.endswith(TABLE_SUFFIXES) or f == "README.md")


def shipped_tables():
    return sorted(os.path.splitext(f)[0] for f in shipped_files()
                  if f.endswith(TABLE_SUFFIXES))


class Server:
    """kplan-server on 127.0.0.1 with a free port, its log in a temp file.
    Start() returns once it printed its "listening on" line (read from its
    stdout pipe with select: no polling)."""

    def __init__(self, binary, flags=()):
        self.log = tempfile.NamedTemporaryFile(
            mode="w+", prefix="kplan-install-server-", suffix=".log",
            delete=False)
        self.proc = subprocess.Popen(
            [binary, "--host=127.0.0.1", "--port=0", "--metrics_port=-1",
             "--drain_seconds=1"] + list(flags),
            stdout=subprocess.PIPE, stderr=self.log)
        fd = self.proc.stdout.fileno()
        deadline = time.monotonic() + 120
        pending = b""
        self.address = None
        while self.address is None:
            if b"\n" not in pending:
                left = deadline - time.monotonic()
                ready, _, _ = select.select([fd], [], [], max(left, 0))
                chunk = os.read(fd, 4096) if ready else b""
                if not chunk:  # timed out, or the server exited
                    log = self.log_text()
                    self.stop()
                    raise AssertionError(
                        "%s did not start (stdout %r); log:\n%s"
                        % (binary, pending, log))
                pending += chunk
                continue
            line, pending = pending.split(b"\n", 1)
            match = re.match(r"kplan-server listening on (\S+:\d+)$",
                             line.decode(errors="replace").strip())
            if match:
                self.address = match.group(1)

    def log_text(self):
        with open(self.log.name) as f:
            return f.read()

    def stop(self):
        """SIGTERM, then the exit status."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
        code = self.proc.wait(timeout=60)
        self.proc.stdout.close()
        return code

    def close(self):
        self.stop()
        self.log.close()
        os.unlink(self.log.name)


def table_names(kplan, address):
    """The tables the server at `address` serves, through `kplan tables`."""
    out = subprocess.run([kplan, "tables", "--server=" + address],
                         capture_output=True, text=True, timeout=60)
    if out.returncode != 0:
        raise AssertionError("kplan tables failed (%d): %s"
                             % (out.returncode, out.stderr))
    lines = out.stdout.splitlines()
    assert lines and lines[0].startswith("NAME"), out.stdout
    return sorted(line.split()[0] for line in lines[1:] if line.strip())


class InstallTest(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        # Real path: the server names folders as /proc/self/exe resolves them.
        cls.work = os.path.realpath(tempfile.mkdtemp(prefix="kplan-install-"))
        staged = os.path.join(cls.work, "staged")
        start = time.monotonic()
        subprocess.run([ARGS.cmake, "--install", ARGS.build_dir,
                        "--prefix", staged],
                       check=True, stdout=subprocess.DEVNULL)
        cls.install_seconds = time.monotonic() - start
        # The whole tree moves elsewhere after the install.
        cls.prefix = os.path.join(cls.work, "moved", "elsewhere")
        os.makedirs(os.path.dirname(cls.prefix))
        os.rename(staged, cls.prefix)
        cls.bin = os.path.join(cls.prefix, "bin")
        cls.kplan = os.path.join(cls.bin, "kplan")
        size = sum(os.path.getsize(os.path.join(d, f))
                   for d, _, files in os.walk(cls.prefix) for f in files)
        print("installed %.1f MB in %.2f s" % (size / 1e6, cls.install_seconds),
              file=sys.stderr)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.work, ignore_errors=True)

    def start(self, binary, flags=()):
        server = Server(binary, flags)
        self.addCleanup(server.close)
        return server

    def alone(self, name):
        """A copy of the installed kplan-server alone in NAME/bin."""
        folder = os.path.join(self.work, name, "bin")
        os.makedirs(folder)
        binary = os.path.join(folder, "kplan-server")
        shutil.copy2(os.path.join(self.bin, "kplan-server"), binary)
        return binary

    def test_layout_is_the_binaries_and_the_tables(self):
        self.assertEqual(sorted(os.listdir(self.prefix)), ["bin", "share"])
        self.assertEqual(sorted(os.listdir(self.bin)),
                         sorted(ARGS.binaries.split(",")))
        for name in os.listdir(self.bin):
            self.assertTrue(os.access(os.path.join(self.bin, name), os.X_OK))
        self.assertEqual(os.listdir(os.path.join(self.prefix, "share")),
                         ["kplan"])
        ctm = os.path.join(self.prefix, "share", "kplan", "ctm")
        self.assertEqual(sorted(os.listdir(ctm)), shipped_files())
        for name in shipped_files():
            with self.subTest(file=name):
                self.assertEqual(
                    os.path.getsize(os.path.join(ctm, name)),
                    os.path.getsize(os.path.join(ARGS.source_dir, "data",
                                                 "ctm", name)))

    def test_moved_server_serves_the_shipped_tables(self):
        self.assertTrue(shipped_tables(), "data/ctm has no tables")
        server = self.start(os.path.join(self.bin, "kplan-server"))
        self.assertEqual(table_names(self.kplan, server.address),
                         shipped_tables())
        self.assertIn(os.path.join(self.prefix, "share", "kplan", "ctm"),
                      server.log_text())
        self.assertEqual(server.stop(), 0, server.log_text())

    def test_an_explicit_ctm_dir_wins(self):
        folder = os.path.join(self.work, "one-table")
        os.makedirs(folder)
        table = shipped_tables()[0]
        ext = ".kctm" if os.path.exists(os.path.join(
            ARGS.source_dir, "data", "ctm", table + ".kctm")) else ".tsv"
        shutil.copy2(os.path.join(ARGS.source_dir, "data", "ctm", table + ext),
                     folder)
        server = self.start(os.path.join(self.bin, "kplan-server"),
                            ["--ctm_dir=" + folder])
        self.assertEqual(table_names(self.kplan, server.address), [table])

    def test_a_server_without_tables_refuses_to_start_naming_the_folders(self):
        binary = self.alone("alone")
        bin_dir = os.path.dirname(binary)
        out = subprocess.run([binary, "--host=127.0.0.1", "--port=0",
                              "--metrics_port=-1"],
                             capture_output=True, text=True, timeout=60)
        self.assertNotEqual(out.returncode, 0, out.stderr)
        self.assertNotIn("listening on", out.stdout)
        installed = os.path.join(os.path.dirname(bin_dir), "share", "kplan",
                                 "ctm")
        checkout = os.path.normpath(os.path.join(bin_dir,
                                                 ARGS.checkout_reldir))
        for folder in (installed, checkout):
            self.assertIn(folder, out.stderr)
        self.assertIn("--allow_no_tables", out.stderr)
        # An empty --ctm_dir says "none": no tables either.
        out = subprocess.run([binary, "--host=127.0.0.1", "--port=0",
                              "--metrics_port=-1", "--ctm_dir="],
                             capture_output=True, text=True, timeout=60)
        self.assertNotEqual(out.returncode, 0, out.stderr)
        self.assertIn("--ctm_dir is empty", out.stderr)

    def test_allow_no_tables_starts_without_tables(self):
        binary = self.alone("alone-allowed")
        server = self.start(binary, ["--allow_no_tables"])
        self.assertEqual(table_names(self.kplan, server.address), [])
        log = server.log_text()
        self.assertIn("no CTM tables loaded", log)
        self.assertIn(os.path.join(self.work, "alone-allowed", "share",
                                   "kplan", "ctm"), log)
        self.assertEqual(server.stop(), 0, log)

    def test_the_build_trees_server_finds_the_checkouts_tables(self):
        server = self.start(ARGS.server)
        self.assertEqual(table_names(self.kplan, server.address),
                         shipped_tables())
        self.assertIn(os.path.join(os.path.realpath(ARGS.source_dir), "data",
                                   "ctm"), server.log_text())

    def test_no_absolute_table_folder_is_compiled_in(self):
        with open(os.path.join(self.bin, "kplan-server"), "rb") as f:
            binary = f.read()
        for path in (os.path.join(ARGS.source_dir, "data", "ctm"),
                     os.path.join(os.path.realpath(ARGS.source_dir), "data",
                                  "ctm")):
            self.assertNotIn(path.encode(), binary)


def main():
    global ARGS
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cmake", required=True)
    parser.add_argument("--build_dir", required=True)
    parser.add_argument("--source_dir", required=True)
    parser.add_argument("--server", required=True,
                        help="the build tree's kplan-server")
    parser.add_argument("--checkout_reldir", required=True,
                        help="from the build's bin folder to data/ctm")
    parser.add_argument("--binaries", required=True,
                        help="what the install puts in bin, comma-separated")
    ARGS, rest = parser.parse_known_args()
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)


if __name__ == "__main__":
    main()
