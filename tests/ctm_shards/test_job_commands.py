#!/usr/bin/env python3
"""The shard and merge commands of deploy/k8s/ctm-build, run as local
processes the way the Jobs run them (/bin/sh -c, the ConfigMap's variables
and JOB_COMPLETION_INDEX in the environment, kplan-ctm on PATH, the volume
at a temporary folder instead of /data), give the one-process table byte
for byte, also with a shard stopped and resumed; a rerun of a finished
index does nothing; another build's shards are refused; the merge refuses
to run with a shard missing.
Usage: test_job_commands.py KPLAN_CTM REPO_ROOT WORK_DIR"""

import os
import pathlib
import shutil
import signal
import subprocess
import sys
import time
import unittest

import yaml

KPLAN_CTM = pathlib.Path(sys.argv.pop(1)).resolve()
ROOT = pathlib.Path(sys.argv.pop(1)).resolve()
WORK = pathlib.Path(sys.argv.pop(1)).resolve()
CTM_BUILD = ROOT / "deploy" / "k8s" / "ctm-build"

# A small build in place of params.env's: (4,3), 2^21 machines in 4 shards.
PARAMS = {"STATES": "4", "SYMBOLS": "3", "SAMPLES": "2097152",
          "FIRST_SAMPLE": "0", "SEED": "7", "MAX_STEPS": "2000",
          "MAX_LENGTH": "12", "SHARDS": "4", "PARALLELISM": "2",
          "CHECKPOINT_INTERVAL": "5m"}


def script(job_file):
    job = yaml.safe_load((CTM_BUILD / job_file).read_text())
    container = job["spec"]["template"]["spec"]["containers"][0]
    assert container["command"] == ["/bin/sh", "-c"], container["command"]
    return container["args"][0]


class JobCommandsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        shutil.rmtree(WORK, ignore_errors=True)
        (WORK / "bin").mkdir(parents=True)
        # What the image has on PATH.
        (WORK / "bin" / "kplan-ctm").symlink_to(KPLAN_CTM)
        cls.shard_script = script("shards-job.yaml")
        cls.merge_script = script("merge-job.yaml")
        keys = {line.split("=", 1)[0]
                for line in (CTM_BUILD / "params.env").read_text().splitlines()
                if line and not line.startswith("#")}
        assert keys == set(PARAMS), (keys, set(PARAMS))
        cls.one = WORK / "one.kctm"
        run = subprocess.run(
            [str(KPLAN_CTM), "build", "--states", "4", "--symbols", "3",
             "--samples", "2097152", "--seed", "7", "--max_steps", "2000",
             "--max_length", "12", "--threads", "2", "--out", str(cls.one)],
            capture_output=True, text=True, timeout=300)
        assert run.returncode == 0, run.stderr

    def data(self, name):
        d = WORK / name
        shutil.rmtree(d, ignore_errors=True)
        d.mkdir()
        return d

    def start(self, text, data, index=None, **params):
        env = {"PATH": f"{WORK / 'bin'}:/usr/bin:/bin", **PARAMS, **params}
        for key in ("ASAN_OPTIONS", "LSAN_OPTIONS", "UBSAN_OPTIONS", "TSAN_OPTIONS"):
            if key in os.environ:
                env[key] = os.environ[key]
        if index is not None:
            env["JOB_COMPLETION_INDEX"] = str(index)
        text = text.replace("/data/", f"{data}/")
        self.assertNotIn("/data", text.replace(str(data), ""))
        return subprocess.Popen(["/bin/sh", "-c", text], env=env, text=True,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE)

    def run_job(self, text, data, index=None, **params):
        p = self.start(text, data, index, **params)
        out, err = p.communicate(timeout=300)
        return p.returncode, out + err

    def shards(self, data, indices=range(4), **params):
        # PARALLELISM pods at a time.
        pending = list(indices)
        while pending:
            batch, pending = pending[:2], pending[2:]
            procs = [(i, self.start(self.shard_script, data, i, **params))
                     for i in batch]
            for i, p in procs:
                out, err = p.communicate(timeout=300)
                self.assertEqual(p.returncode, 0, f"shard {i}: {out}{err}")

    def merge(self, data, **params):
        rc, log = self.run_job(self.merge_script, data, **params)
        self.assertEqual(rc, 0, log)
        self.assertFalse((data / "merge").exists())
        return log

    def test_shards_then_merge_equal_one_process(self):
        # 20 shards of 1 or 2 chunks each, merged 8 at a time, then the 3
        # parts.
        data = self.data("straight")
        self.shards(data, range(20), SHARDS="20")
        for i in range(20):
            self.assertTrue((data / "shards" / f"shard-{i}.kctm").is_file())
            self.assertFalse((data / "shards" / f"shard-{i}.ckpt.kctm").exists())
        self.merge(data, SHARDS="20")
        self.assertEqual((data / "table.kctm").read_bytes(), self.one.read_bytes())
        # A finished index started again (a rerun of the Job) does nothing.
        before = (data / "shards" / "shard-2.kctm").stat().st_mtime_ns
        rc, log = self.run_job(self.shard_script, data, 2, SHARDS="20")
        self.assertEqual(rc, 0, log)
        self.assertIn("is done", log)
        self.assertEqual((data / "shards" / "shard-2.kctm").stat().st_mtime_ns, before)
        # Pods of another build on these shards stop with status 2, which
        # the podFailurePolicy fails the index on.
        rc, log = self.run_job(self.shard_script, data, 2, SHARDS="20", SEED="8")
        self.assertEqual(rc, 2, log)
        self.assertIn("holds the shards of another build", log)

    def test_a_stopped_shard_resumes_from_its_checkpoint(self):
        data = self.data("resume")
        # SIGTERM, as a preempted pod gets: exit 75 with the checkpoint.
        # (Tried until the signal lands after the first chunks and before
        # the shard's last.)
        ckpt = data / "shards" / "shard-1.ckpt.kctm"
        for delay in (0.15, 0.05, 0.3, 0.02, 0.5, 1.0, 2.0):  # sanitizers: slower
            p = self.start(self.shard_script, data, 1)
            time.sleep(delay)
            p.send_signal(signal.SIGTERM)
            out, err = p.communicate(timeout=300)
            if p.returncode == 75 and ckpt.exists():
                break
            # 0: done before the signal; < 0: the signal came before the
            # shell's exec of kplan-ctm.
            self.assertTrue(p.returncode in (0, 75) or p.returncode < 0, out + err)
            (data / "shards" / "shard-1.kctm").unlink(missing_ok=True)
        else:
            self.fail("shard 1 was never stopped with a checkpoint")
        self.assertIn("run the same command again to continue", out)
        self.assertFalse((data / "shards" / "shard-1.kctm").exists())
        # The merge refuses to run without it.
        rc, log = self.run_job(self.merge_script, data)
        self.assertEqual(rc, 1, log)
        self.assertIn("shard-0.kctm is missing", log)
        # The index started again continues; the others run.
        rc, log = self.run_job(self.shard_script, data, 1)
        self.assertEqual(rc, 0, log)
        self.assertIn("continuing from", log)
        self.shards(data, [0, 2, 3])
        self.merge(data)
        self.assertEqual((data / "table.kctm").read_bytes(), self.one.read_bytes())


if __name__ == "__main__":
    unittest.main(verbosity=2)
