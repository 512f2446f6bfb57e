#!/usr/bin/env python3
"""kplan-ctm's command line for sampled builds: exit statuses (0 done, 1
error, 2 usage, 75 stopped), refusals that name their reason, a stopped
build continued from its checkpoint, and merge.
Usage: test_ctm_cli.py KPLAN_CTM WORK_DIR"""

import filecmp
import pathlib
import shutil
import subprocess
import sys
import unittest

CTM = sys.argv.pop(1)
WORK = pathlib.Path(sys.argv.pop(1))
CHUNK = 65536
SPACE = ["--states", "4", "--symbols", "3", "--max_steps", "2000",
         "--max_length", "12", "--threads", "2"]


def run(*args):
    return subprocess.run([CTM, *args], capture_output=True, text=True,
                          timeout=300)


def build(*args):
    return run("build", *SPACE, *args)


class CtmCliTest(unittest.TestCase):
    def setUp(self):
        self.dir = WORK / self.id().rsplit(".", 1)[-1]
        shutil.rmtree(self.dir, ignore_errors=True)
        self.dir.mkdir(parents=True)

    def path(self, name):
        return str(self.dir / name)

    def test_usage_errors_exit_2_before_any_work(self):
        cases = [
            (["--samples", str(4 * CHUNK), "--shard", "4/4"], "got 4/4"),
            (["--samples", str(4 * CHUNK), "--shard", "x"], "must be I/N"),
            (["--samples", str(3 * CHUNK), "--shard", "0/4"],
             "at most 3 shards"),
            (["--samples", str(CHUNK), "--first_sample", "5"],
             "multiple of 65536"),
        ]
        for args, message in cases:
            with self.subTest(args=args):
                r = build(*args, "--out", self.path("t.kctm"))
                self.assertEqual(r.returncode, 2, r.stderr)
                self.assertIn(message, r.stderr)
                self.assertFalse((self.dir / "t.kctm").exists())

    def test_a_stopped_build_continues_and_equals_one_process(self):
        samples = ["--samples", str(160 * CHUNK), "--seed", "5"]
        whole = build(*samples, "--out", self.path("whole.kctm"))
        self.assertEqual(whole.returncode, 0, whole.stderr)
        ckpt, out = self.path("ckpt.kctm"), self.path("out.kctm")
        stopped = build(*samples, "--checkpoint", ckpt, "--time_budget",
                        "0.05s", "--out", out)
        self.assertEqual(stopped.returncode, 75, stopped.stderr)
        self.assertIn("run the same command again", stopped.stdout)
        self.assertTrue(pathlib.Path(ckpt).exists())
        self.assertFalse(pathlib.Path(out).exists())
        # Another build's checkpoint is refused, not continued or retried.
        other = build("--samples", str(160 * CHUNK), "--seed", "6",
                      "--checkpoint", ckpt, "--out", out)
        self.assertEqual(other.returncode, 2, other.stderr)
        self.assertIn("not a prefix", other.stderr)
        done = build(*samples, "--checkpoint", ckpt, "--out", out)
        self.assertEqual(done.returncode, 0, done.stderr)
        self.assertIn("continuing from", done.stderr)
        self.assertTrue(filecmp.cmp(out, self.path("whole.kctm"),
                                    shallow=False))
        self.assertFalse(pathlib.Path(ckpt).exists())
        # A rerun finds the work done.
        again = build(*samples, "--checkpoint", ckpt, "--out", out)
        self.assertEqual(again.returncode, 0, again.stderr)
        self.assertIn("already holds this build", again.stdout)

    def test_merge_sums_disjoint_samples_and_refuses_overlaps(self):
        a = build("--samples", str(2 * CHUNK), "--out", self.path("a.kctm"))
        b = build("--samples", str(2 * CHUNK), "--first_sample",
                  str(2 * CHUNK), "--out", self.path("b.kctm"))
        whole = build("--samples", str(4 * CHUNK), "--out",
                      self.path("whole.kctm"))
        for r in (a, b, whole):
            self.assertEqual(r.returncode, 0, r.stderr)
        merged = run("merge", self.path("b.kctm"), self.path("a.kctm"),
                     "--out", self.path("m.kctm"))
        self.assertEqual(merged.returncode, 0, merged.stderr)
        self.assertTrue(filecmp.cmp(self.path("m.kctm"),
                                    self.path("whole.kctm"), shallow=False))
        overlap = run("merge", self.path("a.kctm"), self.path("whole.kctm"),
                      "--out", self.path("x.kctm"))
        self.assertEqual(overlap.returncode, 1)
        self.assertIn("both hold machines [0, 131072) of seed 1",
                      overlap.stderr)
        info = run("info", self.path("m.kctm"))
        self.assertIn("seed 1: machines [0, 262144)", info.stdout)
        # A values-only table has no counts to merge.
        tsv = run("convert", self.path("a.kctm"), self.path("a.tsv"))
        self.assertEqual(tsv.returncode, 0, tsv.stderr)
        values = run("merge", self.path("a.tsv"), self.path("b.kctm"),
                     "--out", self.path("y.kctm"))
        self.assertEqual(values.returncode, 1)
        self.assertIn("stores CTM values only", values.stderr)
        self.assertFalse((self.dir / "y.kctm").exists())


if __name__ == "__main__":
    unittest.main()
