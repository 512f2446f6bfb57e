"""collect: run kplan-server and the kplan CLI, write one results file.

The results file (JSON) holds, per run: its id, section, parameters, the
command line as shown in the report, exit code, stderr, wall time and the
parsed stdout messages (protobuf JSON, unchanged). The one exception is the
enumeration of the length-12 classes for SCAP (millions of `kplan
complexity` lines): it is kept condensed, as the cumulative |A_k| per
distinct complexity, with the limits chosen from it.
"""

import datetime
import json
import os
import platform
import re
import shlex
import subprocess
import sys
import time

from . import analysis as A
from . import messages as M
from .paper import (COPS_MAX_NODES, ESTIMATOR, K_SEQUENCES, QUICK_ROOMS,
                    ROOMS, SCAP_KEYS, SETTINGS, SETUPS, SOFT_BETAS, STAGE,
                    SWEEP_BETAS)


def cli_error(stderr):
    """With --format jsonl a failing CLI prints one CliError line on
    stderr: "CODE: message"; anything else is returned as it is."""
    text = stderr.strip()
    try:
        e = json.loads(text.splitlines()[-1]) if text else {}
    except json.JSONDecodeError:
        return text[-500:]
    if isinstance(e, dict) and "code" in e:
        return "%s: %s" % (e.get("code"), e.get("message", ""))
    return text[-500:]


class Collector:
    def __init__(self, repo, bindir, work, shared, ctm_dir, quick=False,
                 only=(), log=sys.stderr):
        self.repo = os.path.abspath(repo)
        self.bin = os.path.abspath(bindir)
        self.kplan = os.path.join(self.bin, "kplan")
        self.work = os.path.abspath(work)
        self.shared = shared
        self.ctm_dir = os.path.join(self.repo, ctm_dir)
        self.quick = quick
        self.only = [o for o in only if o]
        self.log = log
        self.server = None
        self.server_proc = None
        self.section = ""
        self.runs = []
        self.failures = []
        self.data = {}

    # ---------------------------------------------------------- showing --
    def show(self, path):
        path = os.path.abspath(path)
        if path.startswith(self.work + os.sep):
            return "$WORK/" + os.path.relpath(path, self.work)
        if path.startswith(self.repo + os.sep):
            return os.path.relpath(path, self.repo)
        return path

    def display(self, args, out=None):
        shown = [self.show(a) if os.path.isabs(a) else a for a in args]
        text = " ".join([self.show(self.kplan)] +
                        [shlex.quote(a) for a in shown])
        text += " --server=$KPLAN_SERVER"
        if out:
            text += " > " + self.show(out)
        return text

    # ------------------------------------------------------------- runs --
    def run(self, rid, kind, args, params=None, keep=True):
        """Runs kplan ARGS --server=..., records and returns the record."""
        cmd = [self.kplan] + args + ["--server=" + self.server]
        t0 = time.monotonic()
        p = subprocess.run(cmd, cwd=self.repo, capture_output=True, text=True)
        dt = time.monotonic() - t0
        out = os.path.join(self.work, rid + ".jsonl")
        if keep:
            with open(out, "w") as f:
                f.write(p.stdout)
        rec = dict(id=rid, section=self.section, kind=kind,
                   params=params or {}, argv=[self.show(self.kplan)] + args,
                   command=self.display(args, out if keep else None),
                   seconds=dt, exit_code=p.returncode,
                   stderr=p.stderr.strip()[-2000:], messages=[])
        try:
            rec["messages"] = M.parse_jsonl(p.stdout) if keep else []
        except M.FormatError as e:
            rec["error"] = "unparsable output: %s" % e
        if p.returncode != 0:
            rec["error"] = "exit %d: %s" % (p.returncode,
                                            cli_error(p.stderr))
        if rec.get("error"):
            self.failures.append("%s: %s" % (rid, rec["error"]))
        self.runs.append(rec)
        return rec, p.stdout

    # ----------------------------------------------------------- server --
    def discover_tables(self):
        # The published table keeps its name, ctm-b4-d12: the project's own
        # are kplan-bN-dM, so it loads beside them as it is.
        src = os.path.join(self.shared, "ctm", "ctm-b4-d12.tsv") \
            if self.shared else ""
        self.published = self.published_src = None
        if src and os.path.exists(src):
            self.published = os.path.abspath(src)
            self.published_src = os.path.relpath(self.published, self.repo)

    def start_server(self):
        # Port 0: a free port, printed; no metrics listener (its fixed
        # default port would collide with another server on the machine).
        cmd = [os.path.join(self.bin, "kplan-server"), "--host=127.0.0.1",
               "--port=0", "--metrics_port=-1", "--ctm_dir=" + self.ctm_dir]
        if self.published:
            cmd.append("--ctm_tables=" + self.published)
        shown = [self.show(cmd[0]), cmd[1], cmd[2], cmd[3],
                 "--ctm_dir=" + self.show(self.ctm_dir)]
        if self.published:
            shown.append("--ctm_tables=" + self.published_src)
        self.server_log = os.path.join(self.work, "server.log")
        log = open(self.server_log, "w")
        self.server_proc = subprocess.Popen(
            cmd, stdout=subprocess.PIPE, stderr=log, text=True)
        version = ""
        while True:  # reads until the server says where it listens
            line = self.server_proc.stdout.readline()
            if not line:
                break
            m = re.search(r"(?:(kplan-server \S+) )?listening on (\S+)", line)
            if m:
                self.server = m.group(2)
                version = m.group(1) or ""
                break
        if not self.server:
            raise RuntimeError("kplan-server did not start; see " +
                               self.server_log)
        self.data["server"] = dict(command=" ".join(shown), version=version)

    def server_version(self):
        """"kplan-server X.Y.Z" from the server's log (read once it has
        stopped, so the line is surely there)."""
        try:
            for line in open(self.server_log):
                m = re.search(r"(kplan-server \S+) listening", line)
                if m:
                    return m.group(1)
        except OSError:
            pass
        return ""

    def stop_server(self):
        if self.server_proc and self.server_proc.poll() is None:
            self.server_proc.terminate()
            try:
                self.server_proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self.server_proc.kill()
                self.server_proc.wait()

    # ------------------------------------------------------ environment --
    def environment(self):
        env = {}
        env["cpu"] = "unknown"
        try:
            for line in open("/proc/cpuinfo"):
                if line.startswith("model name"):
                    env["cpu"] = line.split(":", 1)[1].strip()
                    break
        except OSError:
            pass
        env["cores"] = os.cpu_count() or 0
        env["memory"] = ""
        try:
            for line in open("/proc/meminfo"):
                if line.startswith("MemTotal"):
                    env["memory"] = "%.0f GiB" % (int(line.split()[1]) /
                                                  2 ** 20)
        except OSError:
            pass
        env["os"] = platform.system()
        try:
            for line in open("/etc/os-release"):
                if line.startswith("PRETTY_NAME="):
                    env["os"] = line.split("=", 1)[1].strip().strip('"')
        except OSError:
            pass
        env["kernel"] = platform.release()
        env["python"] = platform.python_version()
        cache = os.path.join(os.path.dirname(self.bin), "CMakeCache.txt")
        env["build_type"], env["compiler"] = "?", "?"
        if os.path.exists(cache):
            for line in open(cache):
                if line.startswith("CMAKE_BUILD_TYPE:"):
                    env["build_type"] = line.split("=", 1)[1].strip()
                if line.startswith("CMAKE_CXX_COMPILER:"):
                    cxx = line.split("=", 1)[1].strip()
                    try:
                        env["compiler"] = subprocess.run(
                            [cxx, "--version"], capture_output=True,
                            text=True).stdout.splitlines()[0]
                    except (OSError, IndexError):
                        env["compiler"] = cxx
        env["commit"], env["dirty"] = "unknown (not a git checkout)", None
        try:
            env["commit"] = subprocess.run(
                ["git", "-C", self.repo, "rev-parse", "HEAD"],
                capture_output=True, text=True, check=True).stdout.strip()
            st = subprocess.run(
                ["git", "-C", self.repo, "status", "--porcelain",
                 "--untracked-files=no"],
                capture_output=True, text=True).stdout.strip()
            env["dirty"] = bool(st)
        except (OSError, subprocess.CalledProcessError):
            pass
        env["load"] = list(os.getloadavg()) if hasattr(os, "getloadavg") \
            else [0, 0, 0]
        env["started"] = datetime.datetime.now(
            datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
        return env

    # --------------------------------------------------------- settings --
    def list_tables(self):
        rec, _ = self.run("tables", "tables", ["tables", "--format", "jsonl"])
        names = M.tables_of(rec["messages"])
        settings = [dict(key=k, table=t, actions=a, label=l)
                    for k, t, a, l in SETTINGS if t in names]
        self.data["settings"] = settings
        scap = [s["key"] for s in settings if s["key"] in SCAP_KEYS]
        self.data["scap_settings"] = scap or [s["key"] for s in settings[:1]]

    # ------------------------------------------------------ Evaluation 1 --
    def eval1(self):
        rooms = QUICK_ROOMS if self.quick else ROOMS
        self.data["rooms"] = list(rooms)
        for n in rooms:
            self.run("solve-n%d" % n, "solve",
                     ["solve", "--preset", "eval1", "--grid", str(n),
                      "--actions", "4", "--format", "jsonl"], dict(n=n))
        for st in self.data["settings"]:
            for mode in ("paper", "exact"):
                for n in rooms:
                    rid = "eval1-%s-%s-n%d" % (st["key"], mode, n)
                    self.run(rid, "cops",
                             ["cops", "--preset", "eval1", "--grid", str(n),
                              "--actions", str(st["actions"]), "--table",
                              st["table"]] + ESTIMATOR +
                             ["--k", str(K_SEQUENCES), "--mode", mode,
                              "--max_nodes", str(COPS_MAX_NODES),
                              "--timeout_ms", "600000", "--format", "jsonl"],
                             dict(setting=st["key"], mode=mode, n=n))

    # ------------------------------------------------------ Evaluation 2 --
    def class_complexities(self, st):
        m = st["actions"]
        classes = A.normalized_classes(m)
        path = os.path.join(self.work, "classes-%d.txt" % m)
        with open(path, "w") as f:
            f.write("".join(s + "\n" for s in classes))
        args = ["complexity", "--table", st["table"]] + ESTIMATOR + [
            "--input", path, "--format", "jsonl"]
        cmd = [self.kplan] + args + ["--server=" + self.server]
        t0 = time.monotonic()
        p = subprocess.run(cmd, cwd=self.repo, capture_output=True, text=True)
        dt = time.monotonic() - t0
        if p.returncode != 0:
            raise RuntimeError("%s failed (exit %d): %s" % (
                self.display(args), p.returncode, p.stderr.strip()[-500:]))
        values = []
        for line in p.stdout.splitlines():
            line = line.strip()
            if not line:
                continue
            values.append(M.complexity_value(json.loads(line))
                          if line.startswith("{") else float(line))
        if len(values) != len(classes):
            raise RuntimeError("kplan complexity: %d values for %d classes" %
                               (len(values), len(classes)))
        levels = A.class_levels(classes, values, m)
        rec = dict(levels=levels, constant=values[0], classes=len(classes),
                   limits=A.choose_limits(levels, m),
                   command=self.display(args) + "    # %d classes; kept as "
                   "|A_k| per K in results.json" % len(classes),
                   seconds=dt, section=self.section)
        self.data.setdefault("admissible", {})[st["key"]] = rec
        # In the run list for its place among the commands; its messages
        # are the levels above.
        self.runs.append(dict(
            id="classes-%s" % st["key"], section=self.section,
            kind="complexity", params=dict(setting=st["key"]),
            argv=[self.show(self.kplan)] + args, command=rec["command"],
            seconds=dt, exit_code=0, stderr="", messages=[],
            condensed="admissible.%s" % st["key"]))
        return rec

    def scap_run(self, rid, st, preset, A_, B_, constraint, params):
        return self.run(rid, "scap",
                        ["scap", "--preset", preset, "--actions",
                         str(st["actions"]), "--table", st["table"]] +
                        ESTIMATOR + ["--stage_length", str(STAGE)] +
                        constraint + ["--starts", "%d,%d;%d,%d" % (A_ + B_),
                                      "--format", "jsonl", "--values"],
                        params)

    def eval2(self):
        for key in self.data["scap_settings"]:
            st = next(s for s in self.data["settings"] if s["key"] == key)
            adm = self.class_complexities(st)
            for skey, preset, A_, B_, _ in SETUPS:
                for li, lim in enumerate(adm["limits"]):
                    self.scap_run("eval2-%s-%s-L%d" % (key, skey, li + 1), st,
                                  preset, A_, B_, ["--limits", lim["limit"]],
                                  dict(setting=key, setup=skey,
                                       limits=lim["limit"]))

    def soft(self):
        key = self.data["scap_settings"][0]
        st = next(s for s in self.data["settings"] if s["key"] == key)
        for skey, preset, A_, B_, _ in SETUPS:
            for bi, beta in enumerate(SOFT_BETAS):
                self.scap_run("eval2-soft-%s-%s-b%d" % (key, skey, bi + 1),
                              st, preset, A_, B_, ["--betas", beta],
                              dict(setting=key, setup=skey, betas=beta))

    def beyond(self):
        key = self.data["scap_settings"][0]
        st = next(s for s in self.data["settings"] if s["key"] == key)
        self.data["beyond_setting"] = key
        for beta in SWEEP_BETAS:
            self.run("beyond-%s-beta%s" % (key, beta), "plan",
                     ["plan", "--preset", "eval1", "--grid", "10",
                      "--actions", str(st["actions"]), "--table",
                      st["table"]] + ESTIMATOR +
                     ["--beta", beta, "--k", str(K_SEQUENCES), "--max_nodes",
                      "20000000", "--format", "jsonl"],
                     dict(setting=key, beta=beta))

    # ------------------------------------------------------------- main --
    def collect(self):
        os.makedirs(self.work, exist_ok=True)
        t_start = time.monotonic()
        self.data = dict(format=A.RESULTS_FORMAT, quick=self.quick)
        self.data["environment"] = self.environment()
        self.discover_tables()
        self.data["published_src"] = self.published_src
        sections = [("eval1", "Evaluation 1", self.eval1)]
        if not self.quick:
            sections += [("eval2", "Evaluation 2", self.eval2),
                         ("soft", "Evaluation 2, soft", self.soft),
                         ("beyond", "Beyond the paper", self.beyond)]
        self.data["sections"] = []
        try:
            self.start_server()
            self.section = ""
            self.list_tables()
            for key, name, fn in sections:
                if self.only and key not in self.only:
                    continue
                self.section = name
                self.data["sections"].append(key)
                t0 = time.monotonic()
                try:
                    fn()
                except Exception as e:  # keep the other sections
                    self.failures.append("%s failed: %s: %s" % (
                        name, type(e).__name__, e))
                    print("collect: %s failed: %s" % (name, e), file=self.log)
                print("collect: %s done in %.1f s" % (
                    name, time.monotonic() - t0), file=self.log)
        finally:
            self.stop_server()
        if "server" in self.data and not self.data["server"]["version"]:
            self.data["server"]["version"] = self.server_version()
        self.data["runs"] = self.runs
        self.data["failures"] = self.failures
        self.data["wall_seconds"] = time.monotonic() - t_start
        return self.data


def write_results(data, path):
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(data, f, ensure_ascii=False, separators=(",", ":"))
        f.write("\n")
    os.replace(tmp, path)


def recorded_results(folder):
    """A results file built from recorded CLI outputs: folder/manifest.json
    lists the runs (id, kind, section, params, argv, file). Used by the
    tests; render and claims read it like a collected one."""
    with open(os.path.join(folder, "manifest.json")) as f:
        man = json.load(f)
    runs = []
    for r in man["runs"]:
        with open(os.path.join(folder, r["file"])) as f:
            text = f.read()
        runs.append(dict(
            id=r["id"], section=r.get("section", ""), kind=r["kind"],
            params=r.get("params", {}), argv=r["argv"],
            command=" ".join(shlex.quote(a) for a in r["argv"]) +
            " --server=$KPLAN_SERVER", seconds=None, exit_code=0, stderr="",
            messages=M.parse_jsonl(text)))
    settings = [dict(key=k, table=t, actions=a, label=l)
                for k, t, a, l in SETTINGS if k in man["settings"]]
    return dict(format=A.RESULTS_FORMAT, quick=True, environment={},
                server=dict(command="kplan-server --host=127.0.0.1 --port=0",
                            version=""),
                published_src=None, settings=settings,
                scap_settings=[s["key"] for s in settings
                               if s["key"] in SCAP_KEYS],
                sections=["eval1"], rooms=list(QUICK_ROOMS), runs=runs,
                failures=[], wall_seconds=None)
