#!/usr/bin/env python3
"""Regenerates docs/reproduction.md and docs/reproduction/*.svg.

Starts the real kplan-server on a free loopback port, drives the real kplan
CLI (--format jsonl) through the paper's Section V (Evaluations 1 and 2) and
one experiment beyond it (the exact R - beta*K solver), and writes a Markdown
report with the paper's numbers beside ours.

Standard library only. Called by tools/reproduce.sh; run it directly with
--help for the options. Every value that depends on timing is written as
"⏱ VALUE" at the end of a table cell or a line, so two runs on the same
commit and machine differ only there (`report.py --strip FILE` prints a file
with those values removed).
"""

import argparse
import datetime
import hashlib
import json
import math
import os
import platform
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
import traceback

TIMER = "⏱"
STRIP_RE = re.compile(TIMER + r"[^|\n]*")

# ---------------------------------------------------------------- the paper --

# Tables I-III: (first rank, last rank, execution complexity).
PAPER_TABLES = {
    10: [(1, 4, 47.30), (5, 8, 47.79), (9, 12, 47.91), (13, 16, 47.92),
         (17, 24, 48.30), (25, 30, 48.36)],
    20: [(1, 4, 36.49), (5, 8, 38.39), (9, 12, 38.79), (13, 16, 38.39),
         (17, 20, 38.60), (21, 28, 62.57), (29, 30, 39.75)],
    60: [(1, 4, 58.80), (5, 8, 59.96), (9, 16, 60.53), (17, 20, 60.88),
         (21, 28, 61.20), (29, 30, 61.64)],
}
PAPER_TIME = {10: "21 s", 20: "16 min", 60: "15 min"}
ROOM_NAME = {10: "small", 20: "medium", 60: "large"}

ROOMS = (10, 20, 60)
K_SEQUENCES = 30
ESTIMATOR = ["--partition", "recursive", "--block", "12", "--min_length", "2"]
COPS_MAX_NODES = 50_000_000
STAGE = 12
N2 = 60
SETUPS = [
    # key, preset, goal cell, start A, start B, title
    ("corner", "eval2-corner", (60, 60), (12, 12), (40, 40),
     "Setup 1: s* in the corner (60, 60)"),
    ("center", "eval2-center", (30, 30), (30, 36), (47, 9),
     "Setup 2: s* in the middle (30, 30)"),
]
WHY_STARTS = {
    "corner": "A is 48 = 4l cells from s* in both coordinates; B is closer, "
              "but 20 cells, not a multiple of l, in both",
    "center": "A is on the vertical line through s*, 6 cells below it; B is "
              "on neither line through s* and no multiple of l away",
}
SOFT_BETAS = ["0.1", "1", "5"]
SWEEP_BETAS = ["%.4g" % (0.01 * 2 ** (i / 2)) for i in range(21)]
LETTER = {"right": "R", "down": "D", "left": "L", "up": "U", "stay": "S",
          "down-right": "d", "down-left": "l", "up-left": "u", "up-right": "r"}


def strip_timings(text):
    return STRIP_RE.sub(TIMER, text)


def fmt_k(v):
    return "%.2f" % v


def fmt_int(n):
    return "{:,}".format(n).replace(",", "\u202f")


def fmt_sci(x):
    if x < 1e4:
        return fmt_int(int(x))
    e = int(math.floor(math.log10(x)))
    return "%.1f·10^%d" % (x / 10 ** e, e)


def fmt_s(sec):
    if sec is None:
        return "–"
    if sec < 1:
        return "%s %.1f ms" % (TIMER, sec * 1e3)
    if sec < 120:
        return "%s %.2f s" % (TIMER, sec)
    return "%s %.1f min" % (TIMER, sec / 60)


def ck(ok):
    return "✓" if ok else "✗"


# -------------------------------------------------------------- the runner --

class Runner:
    """Runs the CLI; keeps every command (as shown in the report) in order."""

    def __init__(self, repo, kplan, work):
        self.repo, self.kplan, self.work = repo, kplan, work
        self.server = None
        self.commands = []  # (section, display, seconds)
        self.section = ""

    def show(self, path):
        path = os.path.abspath(path)
        if path.startswith(self.work + os.sep):
            return "$WORK/" + os.path.relpath(path, self.work)
        if path.startswith(self.repo + os.sep):
            return os.path.relpath(path, self.repo)
        return path

    def display(self, args, out=None):
        shown = [self.show(self.kplan)] + [
            self.show(a) if os.path.isabs(a) else a for a in args]
        text = " ".join(shlex.quote(a) for a in shown)
        text = text.replace(shlex.quote(self.show(self.kplan)),
                            self.show(self.kplan), 1)
        text += " --server=$KPLAN_SERVER"
        if out:
            text += " > " + self.show(out)
        return text

    def run(self, args, out=None, record=True, check=True):
        """Runs kplan ARGS; returns (rc, stdout, stderr)."""
        cmd = [self.kplan] + args + ["--server=" + self.server]
        t0 = time.monotonic()
        p = subprocess.run(cmd, cwd=self.repo, capture_output=True, text=True)
        dt = time.monotonic() - t0
        if out:
            with open(out, "w") as f:
                f.write(p.stdout)
        if record:
            self.commands.append((self.section, self.display(args, out), dt))
        if check and p.returncode != 0:
            raise RuntimeError("%s failed (exit %d): %s" % (
                self.display(args), p.returncode, p.stderr.strip()))
        return p.returncode, p.stdout, p.stderr


def parse_jsonl(text):
    """Solutions (dicts) and the summary of a cops/plan jsonl stream."""
    sols, summary = [], None
    for line in text.splitlines():
        if not line.startswith("{"):
            continue
        d = json.loads(line)
        if "summary" in d:
            summary = d["summary"]
        else:
            sols.append(d)
    return sols, summary


def letters(sol):
    return "".join(LETTER.get(a, "?") for a in sol["actions"])


def shape(s):
    """Run-length form: RRRDD -> R3 D2, RDRDRD -> (RD)3."""
    out, i, n = [], 0, len(s)
    while i < n:
        if (i + 3 < n and s[i] != s[i + 1] and s[i + 2] == s[i]
                and s[i + 3] == s[i + 1]):
            j = i + 3
            while j + 1 < n and s[j + 1] == s[j - 1]:
                j += 1
            k = (j - i + 1) // 2
            out.append("(%s%s)%d" % (s[i], s[i + 1], k))
            i += 2 * k
            continue
        j = i
        while j < n and s[j] == s[i]:
            j += 1
        out.append("%s%d" % (s[i], j - i))
        i = j
    return " ".join(out)


def groups_of(sols):
    """Consecutive ranks of exactly equal complexity: [first, last, K, sol]."""
    out = []
    for s in sols:
        if out and out[-1][2] == s["complexity"]:
            out[-1][1] = s["rank"]
        else:
            out.append([s["rank"], s["rank"], s["complexity"], s])
    return out


def rng(a, b):
    return "%d" % a if a == b else "%d–%d" % (a, b)


# ------------------------------------------------------------- SVG helpers --

class Plot:
    """A minimal deterministic SVG chart (one or more panels)."""

    def __init__(self, width, height):
        self.w, self.h = width, height
        self.parts = []

    def add(self, s):
        self.parts.append(s)

    def text(self, x, y, s, anchor="start", size=12, extra=""):
        s = s.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
        self.add('<text x="%.1f" y="%.1f" font-size="%d" text-anchor="%s"%s>'
                 '%s</text>' % (x, y, size, anchor, extra, s))

    def svg(self):
        head = ('<svg xmlns="http://www.w3.org/2000/svg" width="%d" '
                'height="%d" font-family="sans-serif">\n'
                '<rect width="100%%" height="100%%" fill="white"/>\n'
                % (self.w, self.h))
        return head + "\n".join(self.parts) + "\n</svg>\n"


class Axes:
    def __init__(self, plot, x0, y0, w, h, xr, yr, xlog=False, ylog=False):
        self.p, self.x0, self.y0, self.w, self.h = plot, x0, y0, w, h
        self.xr, self.yr, self.xlog, self.ylog = xr, yr, xlog, ylog
        plot.add('<rect x="%.1f" y="%.1f" width="%.1f" height="%.1f" '
                 'fill="none" stroke="#444"/>' % (x0, y0, w, h))

    def _t(self, v, r, log):
        if log:
            v, r = math.log10(v), (math.log10(r[0]), math.log10(r[1]))
        return (v - r[0]) / (r[1] - r[0])

    def X(self, v):
        return self.x0 + self.w * self._t(v, self.xr, self.xlog)

    def Y(self, v):
        return self.y0 + self.h * (1 - self._t(v, self.yr, self.ylog))

    def xticks(self, ticks, label):
        for v, s in ticks:
            x = self.X(v)
            self.p.add('<line x1="%.1f" y1="%.1f" x2="%.1f" y2="%.1f" '
                       'stroke="#444"/>' % (x, self.y0 + self.h, x,
                                            self.y0 + self.h + 4))
            self.p.text(x, self.y0 + self.h + 17, s, "middle", 11)
        self.p.text(self.x0 + self.w / 2, self.y0 + self.h + 34, label,
                    "middle")

    def yticks(self, ticks, label):
        for v, s in ticks:
            y = self.Y(v)
            self.p.add('<line x1="%.1f" y1="%.1f" x2="%.1f" y2="%.1f" '
                       'stroke="#ddd"/>' % (self.x0, y, self.x0 + self.w, y))
            self.p.text(self.x0 - 6, y + 4, s, "end", 11)
        self.p.add('<text x="%.1f" y="%.1f" font-size="12" '
                   'text-anchor="middle" transform="rotate(-90 %.1f %.1f)">'
                   '%s</text>' % (self.x0 - 42, self.y0 + self.h / 2,
                                  self.x0 - 42, self.y0 + self.h / 2, label))

    def polyline(self, pts, colour, width=2, dash=None):
        d = ' stroke-dasharray="%s"' % dash if dash else ""
        self.p.add('<polyline points="%s" fill="none" stroke="%s" '
                   'stroke-width="%.1f"%s/>' % (
                       " ".join("%.1f,%.1f" % (self.X(x), self.Y(y))
                                for x, y in pts), colour, width, d))

    def dot(self, x, y, colour, r=3.5):
        self.p.add('<circle cx="%.1f" cy="%.1f" r="%.1f" fill="%s"/>' % (
            self.X(x), self.Y(y), r, colour))


def nice_ticks(lo, hi, n=5):
    span = hi - lo
    step = 10 ** math.floor(math.log10(span / n))
    for m in (1, 2, 5, 10):
        if span / (step * m) <= n:
            step *= m
            break
    v = math.ceil(lo / step) * step
    out = []
    while v <= hi + 1e-9:
        out.append((v, ("%.0f" if step >= 1 else "%.1f" if step >= 0.1
                        else "%.2f") % v))
        v += step
    return out


# -------------------------------------------------------------- the report --

class Report:
    def __init__(self, args):
        self.args = args
        self.repo = os.path.abspath(args.repo)
        self.figdir = os.path.join(self.repo, args.figdir)
        self.out = os.path.join(self.repo, args.out)
        self.work = os.path.abspath(args.work) if args.work else \
            tempfile.mkdtemp(prefix="kplan-reproduce-")
        os.makedirs(self.work, exist_ok=True)
        self.bin = os.path.abspath(args.bin)
        self.kplan = os.path.join(self.bin, "kplan")
        self.ctm_dir = os.path.join(self.repo, args.ctm_dir)
        self.runner = Runner(self.repo, self.kplan, self.work)
        self.md = []
        self.notes = []      # open points found during the run
        self.server_proc = None
        self.server_cmd = ""
        self.t_start = time.monotonic()
        self.date = datetime.datetime.now(datetime.timezone.utc)

    # ------------------------------------------------------------ plumbing --
    def w(self, *lines):
        self.md.extend(lines)

    def fig(self, name):
        return os.path.join(self.figdir, name)

    def figlink(self, name):
        return os.path.relpath(self.fig(name), os.path.dirname(self.out))

    def start_server(self):
        ctm_dir = self.ctm_dir
        cmd = [os.path.join(self.bin, "kplan-server"), "--host=127.0.0.1",
               "--port=0", "--ctm_dir=" + ctm_dir]
        extra = []
        if self.published:
            extra.append(self.published)
        if extra:
            cmd.append("--ctm_tables=" + ",".join(extra))
        self.server_cmd = " ".join(
            [self.runner.show(cmd[0]), cmd[1], cmd[2],
             "--ctm_dir=" + self.runner.show(ctm_dir)] +
            (["--ctm_tables=" + ",".join(self.runner.show(e) for e in extra)]
             if extra else []))
        self.server_log = os.path.join(self.work, "server.log")
        log = open(self.server_log, "w")
        self.server_proc = subprocess.Popen(
            cmd, stdout=subprocess.PIPE, stderr=log, text=True)
        deadline = time.monotonic() + 300
        while time.monotonic() < deadline:
            line = self.server_proc.stdout.readline()
            if not line:
                break
            m = re.search(r"listening on (\S+)", line)
            if m:
                self.runner.server = m.group(1)
                return
        raise RuntimeError("kplan-server did not start; see " +
                           self.server_log)

    def stop_server(self):
        if self.server_proc and self.server_proc.poll() is None:
            self.server_proc.terminate()
            try:
                self.server_proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self.server_proc.kill()

    # --------------------------------------------------------------- tables --
    def discover_tables(self):
        ctm_dir = self.ctm_dir
        self.own = sorted(
            os.path.splitext(f)[0] for f in os.listdir(ctm_dir)
            if f.endswith((".kctm", ".tsv"))) if os.path.isdir(ctm_dir) else []
        shared = self.args.shared
        src = os.path.join(shared, "ctm", "ctm-b4-d12.tsv") if shared else ""
        self.published = None
        self.published_src = None
        if src and os.path.exists(src):
            tdir = os.path.join(self.work, "tables")
            os.makedirs(tdir, exist_ok=True)
            link = os.path.join(tdir, "published-b4-d12.tsv")
            if os.path.lexists(link):
                os.remove(link)
            os.symlink(os.path.abspath(src), link)
            self.published = link
            self.published_src = src

    def list_tables(self):
        _, out, _ = self.runner.run(["tables"])
        rows = []
        for line in out.splitlines()[1:]:
            parts = line.split(None, 4)
            if len(parts) == 5:
                rows.append(parts)
        self.tables = {r[0]: r for r in rows}
        settings = []
        if "ctm-b5-d12" in self.tables:
            settings.append(dict(
                key="b5", table="ctm-b5-d12", actions=5,
                label="project's 5-symbol table `ctm-b5-d12`, 5 actions "
                      "(the paper's setting)"))
        if "published-b4-d12" in self.tables:
            settings.append(dict(
                key="pub4", table="published-b4-d12", actions=4,
                label="published 4-symbol table (`ctm-b4-d12.tsv`, served "
                      "as `published-b4-d12`), 4 actions"))
        if "ctm-b4-d12" in self.tables:
            settings.append(dict(
                key="own4", table="ctm-b4-d12", actions=4,
                label="project's 4-symbol table `ctm-b4-d12`, 4 actions"))
        self.settings = settings
        scap = [s for s in settings if s["key"] in ("b5", "pub4")]
        self.scap_settings = scap or settings[:1]

    # ------------------------------------------------------------ header --
    def header(self):
        r = self.runner
        self.w("# Reproducing the paper's evaluation",
               "",
               "Generated by `tools/reproduce.sh` (with "
               "`tools/reproduce/report.py`); do not edit by hand. It starts "
               "`kplan-server` on a free loopback port, drives the `kplan` "
               "CLI with `--format jsonl` through Section V of Stefansson & "
               "Johansson, *Computing Complexity-aware Plans Using Kolmogorov "
               "Complexity* (CDC 2021), and compares with the paper's "
               "Tables I–III and Figs. 1–3.",
               "",
               "Every value that depends on timing (run times, dates, load) "
               "is written as `%s value` at the end of a cell or line; two "
               "runs on the same commit and machine differ only there "
               "(`python3 tools/reproduce/report.py --strip FILE` removes "
               "them for a diff)." % TIMER,
               "")
        # machine
        cpu = "unknown"
        try:
            for line in open("/proc/cpuinfo"):
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
        except OSError:
            pass
        mem = ""
        try:
            for line in open("/proc/meminfo"):
                if line.startswith("MemTotal"):
                    mem = "%.0f GiB" % (int(line.split()[1]) / 2 ** 20)
        except OSError:
            pass
        osname = platform.system()
        try:
            for line in open("/etc/os-release"):
                if line.startswith("PRETTY_NAME="):
                    osname = line.split("=", 1)[1].strip().strip('"')
        except OSError:
            pass
        cache = os.path.join(os.path.dirname(self.bin), "CMakeCache.txt")
        build_type, compiler = "?", "?"
        if os.path.exists(cache):
            for line in open(cache):
                if line.startswith("CMAKE_BUILD_TYPE:"):
                    build_type = line.split("=", 1)[1].strip()
                if line.startswith("CMAKE_CXX_COMPILER:"):
                    cxx = line.split("=", 1)[1].strip()
                    try:
                        compiler = subprocess.run(
                            [cxx, "--version"], capture_output=True,
                            text=True).stdout.splitlines()[0]
                    except (OSError, IndexError):
                        compiler = cxx
        commit, dirty = "unknown (not a git checkout)", ""
        try:
            commit = subprocess.run(
                ["git", "-C", self.repo, "rev-parse", "HEAD"],
                capture_output=True, text=True, check=True).stdout.strip()
            st = subprocess.run(
                ["git", "-C", self.repo, "status", "--porcelain",
                 "--untracked-files=no"],
                capture_output=True, text=True).stdout.strip()
            dirty = " (with uncommitted changes to tracked files)" if st \
                else " (clean)"
        except (OSError, subprocess.CalledProcessError):
            pass
        version = ""
        try:
            for line in open(self.server_log):
                m = re.search(r"(kplan-server \S+) listening", line)
                if m:
                    version = m.group(1)
        except OSError:
            pass
        load = os.getloadavg() if hasattr(os, "getloadavg") else (0, 0, 0)
        self.w("## Machine, commit, tables", "",
               "| | |", "| --- | --- |",
               "| CPU | %s, %d cores |" % (cpu, os.cpu_count() or 0),
               "| memory | %s |" % mem,
               "| OS | %s, Linux %s, Python %s |" % (
                   osname, platform.release(), platform.python_version()),
               "| build | %s, %s, %s |" % (version, build_type, compiler),
               "| commit | `%s`%s |" % (commit, dirty),
               "| run started | %s %s |" % (
                   TIMER, self.date.strftime("%Y-%m-%d %H:%M UTC")),
               "| load average at start | %s %.2f %.2f %.2f |" % (
                   (TIMER,) + tuple(load)),
               "")
        self.w("Tables served (`kplan tables`):", "",
               "| name | alphabet | rows | provenance |",
               "| --- | --- | --- | --- |")
        for name in sorted(self.tables):
            t = self.tables[name]
            self.w("| `%s` | %s | %s | %s |" % (name, t[1], fmt_int(int(t[3])),
                                               t[4]))
        self.w("")
        if self.published_src:
            self.w("The published 4-symbol table is passed to the server as a "
                   "symlink `$WORK/tables/published-b4-d12.tsv` → `%s`, so "
                   "its name does not collide with the project's own "
                   "`ctm-b4-d12`." % os.path.relpath(
                       self.published_src, self.args.repo), "")
        if "ctm-b5-d12" not in self.tables:
            self.w("**The project's 5-symbol table `ctm-b5-d12` is not in "
                   "`data/ctm/` yet**, so the paper's own setting (5 actions, "
                   "5-symbol table) could not be run. Everything below uses "
                   "the 4-action robot with 4-symbol tables instead. In "
                   "Evaluation 1 this changes only the table (in these rooms "
                   "`stay` is never optimal). In Evaluation 2 it also removes "
                   "the `stay` action: the constant stage sequences are 4, "
                   "not 5, and the robot can only stay by pushing against a "
                   "wall, which matters in Setup 2. Re-run "
                   "`tools/reproduce.sh` once the table exists.", "")
            self.notes.append("`ctm-b5-d12` absent: the 5-action runs were "
                              "skipped.")
        if not self.published_src:
            self.w("The published tables (`../shared/ctm/`) are not present; "
                   "the runs with the published 4-symbol table were "
                   "skipped.", "")
        self.w("Runs (the same everywhere): estimator BDM with the "
               "`recursive` partition, block 12, min length 2 "
               "(`%s`)." % " ".join(ESTIMATOR), "")

    # --------------------------------------------------------- Evaluation 1 --
    def eval1(self):
        r = self.runner
        r.section = "Evaluation 1"
        self.w("## Evaluation 1: COPS", "",
               "Rooms n = 10, 20, 60, start (1, 1), goal (n, n), "
               "T = 2(n − 1) − 1, the first %d sequences, in paper mode "
               "(priority = BDM of the prefix, Algorithm 1) and exact mode "
               "(admissible completion bound: certified non-decreasing "
               "complexity). Budget: %s node expansions per search." % (
                   K_SEQUENCES, fmt_int(COPS_MAX_NODES)), "")
        # optimal sequence counts (exact below 2^64, else from the log)
        counts = {}
        for n in ROOMS:
            args = ["solve", "--preset", "eval1", "--grid", str(n),
                    "--actions", "4", "--format", "jsonl"]
            _, out, _ = r.run(args)
            solved = json.loads(out.splitlines()[0])
            counts[n] = (solved["optimal_sequences"]
                         if solved["optimal_sequences"] < 2 ** 64 - 1
                         else 2.0 ** solved["optimal_sequences_log2"])
        self.w("Optimal action sequences after DP (`kplan solve`): " + "; ".join(
            "n = %d: %s" % (n, fmt_sci(counts[n])) for n in ROOMS) +
            " (the paper: ≈ 2^(T+1) ≈ 10^36 at n = 60; the monotone paths "
            "are C(2(n − 1), n − 1), C(118, 59) = %s at n = 60)." %
            fmt_sci(math.comb(118, 59)), "")
        self.cops = {}
        for st in self.settings:
            for mode in ("paper", "exact"):
                for n in ROOMS:
                    name = "eval1-%s-%s-n%d" % (st["key"], mode, n)
                    args = ["cops", "--preset", "eval1", "--grid", str(n),
                            "--actions", str(st["actions"]), "--table",
                            st["table"]] + ESTIMATOR + [
                        "--k", str(K_SEQUENCES), "--mode", mode,
                        "--max_nodes", str(COPS_MAX_NODES),
                        "--timeout_ms", "600000", "--format", "jsonl",
                        "--svg", self.fig(name + ".svg")]
                    out = os.path.join(self.work, name + ".jsonl")
                    rc, text, err = r.run(args, out, check=False)
                    sols, summ = parse_jsonl(text)
                    self.cops[(st["key"], mode, n)] = (sols, summ,
                                                       err.strip() if rc else "")
        # summary table
        self.w("### Search effort", "",
               "Nodes expanded and time until the first and the 30th "
               "sequence (paper mode, then exact mode). The paper reports "
               "only total running times, and ~10^6 nodes to the first "
               "sequence in the large room.", "",
               "| table | room | mode | nodes to 1st | nodes to 30th | "
               "time to 1st | time to 30th | stop | paper |",
               "| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
        for st in self.settings:
            for n in ROOMS:
                for mode in ("paper", "exact"):
                    sols, summ, err = self.cops[(st["key"], mode, n)]
                    paper = ""
                    if mode == "paper":
                        paper = "%s total" % PAPER_TIME[n]
                        if n == 60:
                            paper += "; ~10^6 nodes to 1st"
                    if not sols:
                        self.w("| `%s` | %d | %s | – | – | – | – | %s | %s |" % (
                            st["table"], n, mode, err or "no result", paper))
                        continue
                    last = sols[-1]
                    self.w("| `%s` | %d | %s | %s | %s | %s | %s | %s | %s |" % (
                        st["table"], n, mode,
                        fmt_int(sols[0]["nodes_expanded"]),
                        fmt_int(summ["nodes_expanded"]) if summ else "–",
                        fmt_s(sols[0]["elapsed_seconds"]),
                        fmt_s(last["elapsed_seconds"] if len(sols) ==
                              K_SEQUENCES else None),
                        (summ["stop_reason"] if summ else err) +
                        ("" if len(sols) == K_SEQUENCES else
                         " after %d" % len(sols)),
                        paper))
        self.w("")
        # group tables
        for n in ROOMS:
            tab = {10: "I", 20: "II", 60: "III"}[n]
            self.w("### The %s room (n = %d, T = %d), the paper's Table %s" % (
                ROOM_NAME[n], n, 2 * (n - 1) - 1, tab), "")
            for st in self.settings:
                self.group_table(st, n)
            st = self.settings[0]
            self.w("Trajectories (Fig. 1%s), %s, paper mode; panel titles "
                   "are rank: complexity:" % ("abc"[ROOMS.index(n)],
                                              st["label"]), "",
                   "![COPS trajectories, n = %d](%s)" % (
                       n, self.figlink("eval1-%s-paper-n%d.svg" % (st["key"],
                                                                   n))), "")
            others = []
            for s2 in self.settings:
                for mode in ("paper", "exact"):
                    if s2 is st and mode == "paper":
                        continue
                    nm = "eval1-%s-%s-n%d.svg" % (s2["key"], mode, n)
                    others.append("[`%s` %s](%s)" % (s2["table"], mode,
                                                     self.figlink(nm)))
            self.w("Other figures: " + ", ".join(others) + ".", "")
        self.eval1_findings()

    def group_table(self, st, n):
        ps, _, perr = self.cops[(st["key"], "paper", n)]
        es, _, eerr = self.cops[(st["key"], "exact", n)]
        pg, eg, paper = groups_of(ps), groups_of(es), PAPER_TABLES[n]
        self.w(st["label"][0].upper() + st["label"][1:] + ":", "",
               "| group | paper: ranks | paper: K | ours, paper mode: ranks | "
               "K | shape of the first | ours, exact mode: ranks | K |",
               "| --- | --- | --- | --- | --- | --- | --- | --- |")
        for i in range(max(len(pg), len(eg), len(paper))):
            cells = [str(i + 1)]
            if i < len(paper):
                cells += [rng(paper[i][0], paper[i][1]), fmt_k(paper[i][2])]
            else:
                cells += ["", ""]
            if i < len(pg):
                g = pg[i]
                cells += [rng(g[0], g[1]), fmt_k(g[2]),
                          "`%s`" % shape(letters(g[3]))]
            else:
                cells += ["", "", ""]
            if i < len(eg):
                cells += [rng(eg[i][0], eg[i][1]), fmt_k(eg[i][2])]
            else:
                cells += ["", ""]
            self.w("| " + " | ".join(cells) + " |")
        self.w("")
        same = [(a, b) for a, b, _ in paper] == [(g[0], g[1]) for g in pg]
        st.setdefault("same_groups", {})[n] = same
        off = [pk - g[2] for (_, _, pk), g in zip(paper, pg)]
        self.w("Group structure (paper mode) %s the paper's (%s)%s." % (
            "is identical to" if same else "differs from",
            ", ".join(rng(a, b) for a, b, _ in paper),
            "; the paper's K minus ours, group by group: %.2f to %.2f bits "
            "(a different table)" % (min(off), max(off)) if off else ""), "")
        self.w(self.departure(ps, es), "")

    def departure(self, ps, es):
        """Where the paper mode's order departs from the certified order."""
        if not ps or not es:
            return "(no comparison: a run produced no sequence)"
        notes = []
        best = es[0]["complexity"]
        if ps[0]["complexity"] == best:
            notes.append("paper mode's first sequence has the certified "
                         "lowest complexity %s" % fmt_k(best))
        else:
            notes.append("paper mode's first sequence has K = %s, above the "
                         "certified minimum %s" % (fmt_k(ps[0]["complexity"]),
                                                   fmt_k(best)))
        drops = []
        run_max, at = -1.0, None
        for g in groups_of(ps):
            if g[2] < run_max:
                drops.append("%s (K = %s) after %s (K = %s)" % (
                    rng(g[0], g[1]), fmt_k(g[2]), rng(at[0], at[1]),
                    fmt_k(at[2])))
            if g[2] > run_max:
                run_max, at = g[2], g
        if drops:
            notes.append("out of order: ranks " + "; ".join(drops))
        else:
            notes.append("complexities come out non-decreasing")
        edig = {s["digits"] for s in es}
        pdig = {s["digits"] for s in ps}
        extra = sorted({s["complexity"] for s in ps if s["digits"] not in edig})
        missed = sorted({s["complexity"] for s in es if s["digits"] not in pdig})
        full = len(ps) == K_SEQUENCES and len(es) == K_SEQUENCES
        if full and not extra and not missed:
            notes.append("both modes return the same 30 sequences")
        elif full:
            lim = es[-1]["complexity"]
            ex = [k for k in extra if k > lim]
            notes.append(
                "%d of paper mode's 30 are not among the 30 certified lowest "
                "(K: %s); %d of the certified 30 are missing from paper mode "
                "(K: %s)%s" % (
                    sum(s["digits"] not in edig for s in ps),
                    ", ".join(fmt_k(k) for k in extra) or "–",
                    sum(s["digits"] not in pdig for s in es),
                    ", ".join(fmt_k(k) for k in missed) or "–",
                    "; paper mode returned K up to %s although the certified "
                    "30th is %s" % (fmt_k(max(ex)), fmt_k(lim)) if ex else
                    " (ties in the last group)"))
        return "Paper mode vs exact mode: " + "; ".join(notes) + "."

    def eval1_findings(self):
        st = self.settings[0]
        self.w("### Checks against the paper's text (%s)" % st["table"], "")
        lines = []
        ps = self.cops[(st["key"], "paper", 10)][0]
        if ps:
            s1 = letters(ps[0])
            lines.append("- Small room, sequence 1 \"goes right until it "
                         "reaches the upper right corner and then goes down\": "
                         "ours is `%s` %s." % (
                             shape(s1), ck(s1 == "R" * 9 + "D" * 9)))
        for n in ROOMS:
            same = st.get("same_groups", {}).get(n)
            lines.append("- %s room: group boundaries %s the paper's %s." % (
                ROOM_NAME[n].capitalize(),
                "match" if same else "do not match", ck(bool(same))))
        p20, e20 = (self.cops[(st["key"], m, 20)][0] for m in ("paper",
                                                                "exact"))
        if p20:
            g = groups_of(p20)
            hi = max(g, key=lambda x: x[2])
            later = [x for x in g if x[0] > hi[1] and x[2] < hi[2]]
            lines.append(
                "- Medium room detour (the paper found 62.57 at ranks 21–28 "
                "before 39.75 at 29–30): ours finds %s at ranks %s before %s "
                "%s." % (fmt_k(hi[2]), rng(hi[0], hi[1]),
                         ", ".join("%s at %s" % (fmt_k(x[2]), rng(x[0], x[1]))
                                   for x in later) or "nothing lower",
                         ck(bool(later))))
        for n in ROOMS:
            ps = self.cops[(st["key"], "paper", n)][0]
            if not ps:
                continue
            alt = sum(1 for s in ps if "(" in shape(letters(s)))
            lines.append("- %s room: %d of %d paper-mode sequences contain a "
                         "2-periodic alternation (`(XY)k`) of length ≥ 4." % (
                             ROOM_NAME[n].capitalize(), alt, len(ps)))
        ps, summ, _ = self.cops[(st["key"], "paper", 60)]
        if ps:
            k = ps[0]["nodes_expanded"]
            lines.append("- Large room: %s nodes to the first sequence (the "
                         "paper: ~10^6) %s." % (fmt_sci(k), ck(
                             3e5 <= k <= 3e6)))
        self.w(*lines)
        self.w("")

    # --------------------------------------------------------- Evaluation 2 --
    def classes(self, m):
        """Normalized strings of length STAGE over m symbols."""
        path = os.path.join(self.work, "classes-%d.txt" % m)
        if not os.path.exists(path):
            level = [("", -1)]
            for _ in range(STAGE):
                level = [(s + str(c), max(mx, c)) for s, mx in level
                         for c in range(min(mx + 2, m))]
            with open(path, "w") as f:
                f.write("".join(s + "\n" for s, _ in level))
        return [l.rstrip("\n") for l in open(path)]

    def class_complexities(self, st):
        m = st["actions"]
        cls = self.classes(m)
        cdir = os.path.join(self.work, "classes-%d-%s" % (m, st["key"]))
        os.makedirs(cdir, exist_ok=True)
        chunk = 10000
        values = []
        nchunks = 0
        for i in range(0, len(cls), chunk):
            f = os.path.join(cdir, "%04d.txt" % (i // chunk))
            with open(f, "w") as fh:
                fh.write("\n".join(cls[i:i + chunk]) + "\n")
            _, out, _ = self.runner.run(
                ["complexity", "--table", st["table"]] + ESTIMATOR +
                ["--input", f], record=False)
            values += [float(v) for v in out.split()]
            nchunks += 1
        assert len(values) == len(cls)
        r = self.runner
        r.commands.append((r.section, (
            "for f in %s/*.txt; do %s complexity --table %s %s --input \"$f\" "
            "--server=$KPLAN_SERVER; done > %s.k   # %d calls of ≤ %d classes "
            "(the server's batch limit)" % (
                r.show(cdir), r.show(self.kplan), st["table"],
                " ".join(ESTIMATOR), r.show(cdir), nchunks, chunk)), None))
        counts = {}
        for s, k in zip(cls, values):
            d = len(set(s))
            counts[k] = counts.get(k, 0) + math.perm(m, d)
        levels, cum = [], 0
        for k in sorted(counts):
            cum += counts[k]
            levels.append((k, cum))
        const = values[0]  # "000000000000"
        return levels, const, len(cls)

    @staticmethod
    def pick_limit(levels, i):
        v = levels[i][0]
        nxt = levels[i + 1][0] if i + 1 < len(levels) else math.inf
        for d in range(2, 10):
            q = math.ceil(v * 10 ** d) / 10 ** d
            if q < v:
                q += 10 ** -d
            s = "%.*f" % (d, q)
            if float(s) >= v and float(s) < nxt - 1e-9:
                return s
        return repr(v)

    def eval2(self):
        r = self.runner
        r.section = "Evaluation 2"
        self.w("## Evaluation 2: SCAP, hard constraints", "",
               "n = 60, T = 119, stage length l = 12 (10 stages), the same "
               "limit L in every stage, A_k by enumeration. The paper's "
               "limits L = 26, 28, 30 belong to its 5-symbol table; here each "
               "limit is chosen from our table by the size |A_k| it admits: "
               "L₁ the smallest limit admitting exactly the constant stage "
               "sequences (the paper: \"A_k consists of only five action "
               "sequences\" at L = 26), L₂ ≈ 10^3 and L₃ ≈ 10^5 sequences "
               "(\"many for L = 30\"), L₄ = ∞ (ordinary DP). A limit is "
               "rounded up to the fewest decimals that admit no further "
               "class. Predicted |A_k| comes from the BDM of every normalized "
               "length-12 class (`kplan complexity`, one class stands for "
               "m!/(m−d)! sequences with d distinct symbols); the server's "
               "|A_k| must agree.", "")
        self.scap = {}
        for st in self.scap_settings:
            self.eval2_setting(st)

    def eval2_setting(self, st):
        r, m = self.runner, st["actions"]
        levels, const, ncls = self.class_complexities(st)
        roles = []
        i0 = 0
        ok_const = levels[0][0] == const and levels[0][1] == m
        roles.append(("L = 26", "only the %d constant sequences" % m, 0))
        for target, role in ((1e3, "L = 28"), (1e5, "L = 30")):
            j = min(range(len(levels)), key=lambda k: (
                abs(math.log10(levels[k][1]) - math.log10(target)), k))
            roles.append((role, "≈ %s" % fmt_sci(target), j))
        limits = [(role, want, self.pick_limit(levels, j), levels[j][1])
                  for role, want, j in roles]
        limits.append(("L = ∞", "all %s" % fmt_sci(m ** STAGE), "inf",
                       m ** STAGE))
        st["limits"] = limits
        self.w("### %s" % (st["label"][0].upper() + st["label"][1:]), "")
        if not ok_const:
            self.w("Note: the lowest class is not the constant one, so no "
                   "limit admits exactly the constant sequences; L₁ is the "
                   "lowest class.", "")
            self.notes.append("%s: lowest length-12 class is not constant." %
                              st["table"])
        # runs
        res = {}
        for setup in SETUPS:
            skey, preset, goal, A, B, title = setup
            for li, (role, want, lim, pred) in enumerate(limits):
                name = "eval2-%s-%s-L%d" % (st["key"], skey, li + 1)
                res[(skey, li)] = self.run_scap(
                    st, m, name, preset, A, B, goal, ["--limits", lim])
        self.scap[st["key"]] = res
        # limits table + figure
        self.admissible_figure(st, levels)
        self.w("| role | wanted | L | predicted \\|A_k\\| | server's "
               "\\|A_k\\| (every stage) |", "| --- | --- | --- | --- | --- |")
        for li, (role, want, lim, pred) in enumerate(limits):
            got = sorted(set(res[("corner", li)]["ak"] +
                             res[("center", li)]["ak"]))
            self.w("| %s (L%s) | %s | %s | %s | %s %s |" % (
                role, "₁₂₃₄"[li], want, lim if lim != "inf" else "∞",
                fmt_int(pred), ", ".join(fmt_int(g) for g in got),
                ck(got == [pred])))
        self.w("", "Classes of length 12: %s; the constant class has "
               "K = %s. ![|A_k| against L](%s)" % (
                   fmt_int(ncls), fmt_k(const),
                   self.figlink("eval2-%s-admissible.svg" % st["key"])), "")
        for setup in SETUPS:
            self.eval2_setup(st, setup, res)

    def run_scap(self, st, m, name, preset, A, B, goal, constraint):
        """One `kplan scap` run (jsonl, V_0 and the SVG figure), parsed."""
        out = os.path.join(self.work, name + ".jsonl")
        self.runner.run(
            ["scap", "--preset", preset, "--actions", str(m),
             "--table", st["table"]] + ESTIMATOR +
            ["--stage_length", str(STAGE)] + constraint +
            ["--starts", "%d,%d;%d,%d" % (A + B), "--format", "jsonl",
             "--values", "--svg", self.fig(name + ".svg")], out)
        return self.parse_scap(out, goal)

    def parse_scap(self, jpath, goal):
        # kplan scap --format jsonl: one line per extracted plan, then a
        # {"summary": ...} line with |A_k| per stage, V_0 (with --values) and
        # the solve time.
        plans, values, ak, secs = [], [], [], None
        for line in open(jpath):
            if not line.startswith("{"):
                continue
            d = json.loads(line)
            if "summary" in d:
                sm = d["summary"]
                values = sm.get("values", [])
                ak = [int(x) for x in sm.get("admissible_sequences", [])]
                secs = sm.get("elapsed_seconds")
            else:
                plans.append(d)
        stagek = [p.get("stage_complexity", []) for p in plans]
        values = dict(enumerate(values))
        V = [values[s] for s in range(N2 * N2)]
        out = dict(V=V, ak=ak, secs=secs, plans=[])
        for i, p in enumerate(plans):
            pl = p
            cells = [tuple(c) for c in pl["cells"]]
            arrive = next((t for t, c in enumerate(cells) if c == goal), None)
            waits = sum(1 for t in range(len(cells) - 1)
                        if cells[t + 1] == cells[t] and cells[t] != goal and
                        (arrive is None or t < arrive))
            visits = sum(1 for c in cells[1:] if c == goal)
            longest, cur = 0, 0
            for c in cells:
                cur = cur + 1 if c == goal else 0
                longest = max(longest, cur)
            tail = 0
            for c in reversed(cells):
                if c != goal:
                    break
                tail += 1
            out["plans"].append(dict(
                start=cells[0], feasible=p["feasible"], reward=pl["reward"],
                digits=pl["digits"], letters=letters(pl), cells=cells,
                arrive=arrive, waits=waits, visits=visits, longest=longest,
                tail=tail, miny=min(c[1] for c in cells),
                stagek=stagek[i] if i < len(stagek) else []))
        return out

    @staticmethod
    def vstats(V, Vinf, goal):
        n = N2
        jumps = near = 0
        for y in range(1, n + 1):
            for x in range(1, n + 1):
                s = (y - 1) * n + x - 1
                for dx, dy in ((1, 0), (0, 1)):
                    if x + dx <= n and y + dy <= n:
                        t = (y + dy - 1) * n + x + dx - 1
                        if abs(V[s] - V[t]) >= 2 - 1e-9:
                            jumps += 1
                            if max(abs(x - goal[0]), abs(y - goal[1])) <= 24:
                                near += 1
        below = sum(1 for a, b in zip(V, Vinf) if a < b - 1e-9)
        gap = sum(b - a for a, b in zip(V, Vinf)) / len(V)
        zero = sum(1 for a in V if a <= 1e-9)
        return dict(jumps=jumps, near=near, below=below, gap=gap, zero=zero)

    def eval2_setup(self, st, setup, res):
        skey, preset, goal, A, B, title = setup
        m = st["actions"]
        limits = st["limits"]
        Vinf = res[(skey, 3)]["V"]
        nearcells = sum(1 for y in range(1, N2 + 1) for x in range(1, N2 + 1)
                        if max(abs(x - goal[0]), abs(y - goal[1])) <= 24)
        self.w("#### %s (%s)" % (title, st["table"]), "",
               "Starts A = (%d, %d) and B = (%d, %d) (%s). Columns per start: "
               "reward / unconstrained optimum, first arrival at s* (step), "
               "Manhattan distance, steps pushed against a wall before "
               "arriving, visits to s*, steps at s* at the end. \"Jumps\": "
               "pairs of neighbouring cells whose V_0 differs by ≥ 2 (never "
               "happens without constraint); \"below\": cells with V_0 under "
               "the unconstrained value." % (A + B + (WHY_STARTS[skey],)), "",
               "| L | \\|A_k\\| | jumps (≤ 24 from s*) | below | A: reward | "
               "arrival | dist | waits | visits | end at s* | B: reward | "
               "arrival | dist | waits | visits | end at s* | solve |",
               "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- "
               "| --- | --- | --- | --- | --- | --- | --- |")
        stats = []
        for li, (role, want, lim, pred) in enumerate(limits):
            rr = res[(skey, li)]
            vs = self.vstats(rr["V"], Vinf, goal)
            stats.append(vs)
            cells = ["%s (%s)" % (lim if lim != "inf" else "∞", role),
                     fmt_int(rr["ak"][0]) if rr["ak"] else "?",
                     "%d (%d)" % (vs["jumps"], vs["near"]),
                     fmt_int(vs["below"])]
            for p in rr["plans"]:
                s = (p["start"][1] - 1) * N2 + p["start"][0] - 1
                d = abs(p["start"][0] - goal[0]) + abs(p["start"][1] - goal[1])
                cells += ["%g / %g" % (p["reward"], Vinf[s]),
                          "–" if p["arrive"] is None else str(p["arrive"]),
                          str(d), str(p["waits"]), str(p["visits"]),
                          str(p["tail"] - 1 if p["tail"] else 0)]
            cells.append(fmt_s(rr["secs"]))
            self.w("| " + " | ".join(cells) + " |")
        self.w("")
        figs = ["eval2-%s-%s-L%d.svg" % (st["key"], skey, li + 1)
                for li in range(4)]
        self.w("| " + " | ".join("L = %s" % (l[2] if l[2] != "inf" else "∞")
                                for l in limits) + " |",
               "| --- | --- | --- | --- |",
               "| " + " | ".join("![V_0](%s)" % self.figlink(f)
                                for f in figs) + " |", "")
        self.w("Plans (run-length form, R right, D down, L left, U up, "
               "S stay):", "")
        for li, (role, want, lim, pred) in enumerate(limits):
            for lab, p in zip("AB", res[(skey, li)]["plans"]):
                self.w("- L = %s, %s: `%s`; stage K: %s" % (
                    lim if lim != "inf" else "∞", lab, shape(p["letters"]),
                    " ".join(fmt_k(k) for k in p["stagek"])))
        self.w("")
        self.w(self.setup_claims(st, setup, res, stats, nearcells), "")

    def setup_claims(self, st, setup, res, stats, nearcells):
        skey, preset, goal, A, B, title = setup
        m = st["actions"]
        Vinf = res[(skey, 3)]["V"]

        def P(li, who):
            return res[(skey, li)]["plans"][0 if who == "A" else 1]

        def opt(p):
            s = (p["start"][1] - 1) * N2 + p["start"][0] - 1
            return abs(p["reward"] - Vinf[s]) < 1e-9

        def dist(p):
            return abs(p["start"][0] - goal[0]) + abs(p["start"][1] - goal[1])

        L = [l[2] if l[2] != "inf" else "∞" for l in st["limits"]]
        out = []
        ak1 = res[(skey, 0)]["ak"]
        out.append("At L = %s, |A_k| = %s: only the %d constant sequences %s." %
                   (L[0], ak1[0] if ak1 else "?", m, ck(ak1 and ak1[0] == m)))
        if skey == "corner":
            a, b = P(0, "A"), P(0, "B")
            out.append(
                "Squares of side l and jumps: V_0 has %d jumps at L = %s "
                "against %d unconstrained %s." % (
                    stats[0]["jumps"], L[0], stats[3]["jumps"],
                    ck(stats[0]["jumps"] > 0 and stats[3]["jumps"] == 0)))
            out.append(
                "A reaches s* without waiting (%d waits, reward %g = "
                "optimum: %s) %s; B waits at a wall (%d waits, reward %g "
                "against %g unconstrained) %s although B is closer "
                "(%d against %d steps) %s." % (
                    a["waits"], a["reward"], "yes" if opt(a) else "no",
                    ck(a["waits"] == 0 and opt(a)), b["waits"], b["reward"],
                    Vinf[(b["start"][1] - 1) * N2 + b["start"][0] - 1],
                    ck(b["waits"] > 0 and not opt(b)), dist(b), dist(a),
                    ck(dist(b) < dist(a))))
            b2 = P(1, "B")
            dens = [s["near"] / nearcells for s in stats[:2]]
            far = [(s["jumps"] - s["near"]) / (N2 * N2 - nearcells)
                   for s in stats[:2]]
            near = ("the squares are more evident near the goal (jumps per "
                    "cell within 24 of s*: %.3f, elsewhere %.3f) %s" % (
                        dens[1], far[1], ck(dens[1] > far[1]))
                    if stats[1]["jumps"] else
                    "no jumps remain at all, so the paper's \"squares more "
                    "evident near the goal\" is not visible at this limit ✗")
            out.append(
                "At L = %s the squares shrink (%d jumps, from %d) %s and B no "
                "longer waits (%d waits, reward %g, optimal: %s) %s; %s." % (
                    L[1], stats[1]["jumps"], stats[0]["jumps"],
                    ck(stats[1]["jumps"] < stats[0]["jumps"]), b2["waits"],
                    b2["reward"], "yes" if opt(b2) else "no",
                    ck(b2["waits"] == 0 and opt(b2)), near))
            same = all(P(2, w)["digits"] == P(1, w)["digits"] for w in "AB")
            allopt = all(opt(P(k, w)) for w in "AB" for k in (1, 2))
            out.append(
                "At L = %s the value function is close to the unconstrained "
                "one (%d of %d cells below it, mean gap %.3f) %s, and the "
                "plans from A and B, already optimal at L = %s, stay optimal "
                "%s%s." % (
                    L[2], stats[2]["below"], N2 * N2, stats[2]["gap"],
                    ck(stats[2]["below"] < 0.1 * N2 * N2), L[1], ck(allopt),
                    " with the same action sequences" if same else
                    " (the same rewards; the action sequences differ, as "
                    "several optimal sequences exist and the solver breaks "
                    "ties by its own rule)"))
        else:
            V1 = res[(skey, 0)]["V"]
            gs = (goal[1] - 1) * N2 + goal[0] - 1
            lat = [(goal[1] + j - 1) * N2 + goal[0] + i - 1
                   for i in range(-24, 25, 12) for j in range(-24, 25, 12)
                   if (i, j) != (0, 0) and 1 <= goal[0] + i <= N2 and
                   1 <= goal[1] + j <= N2]
            latset = set(lat) | {gs}
            off = [V1[s] for s in range(N2 * N2) if s not in latset]
            mlat = sum(V1[s] for s in lat) / len(lat)
            moff = sum(off) / len(off)
            out.append(
                "Grid-like pattern: V_0(s*) = %g is the maximum (%g) %s; "
                "cells a multiple of l from s* average %.1f against %.1f "
                "elsewhere %s; %d of %d cells never reach s* (V_0 = 0)." % (
                    V1[gs], max(V1), ck(V1[gs] == max(V1)), mlat, moff,
                    ck(mlat > moff), stats[0]["zero"], N2 * N2))
            if m == 4:
                out.append("(With 4 actions there is no `stay`: away from the "
                           "walls the robot cannot remain on s*, so every "
                           "lattice point can only oscillate through it.)")
            a, b = P(0, "A"), P(0, "B")
            out.append(
                "A reaches s* but does not stay: it crosses s* %d times, at "
                "most %d step(s) in a row, reward %g %s; B never reaches s* "
                "(reward %g) %s." % (
                    a["visits"], a["longest"], a["reward"],
                    ck(a["visits"] >= 2 and a["longest"] <= 2),
                    b["reward"], ck(b["reward"] == 0)))
            a2, b2 = P(1, "A"), P(1, "B")
            stay_ok = (lambda p: p["tail"] >= 12) if m == 5 else \
                (lambda p: p["visits"] >= 10)
            out.append(
                "At L = %s A reaches s* and %s (%d steps at s* at the end, "
                "%d visits) %s; B reaches it too (arrival at step %s, "
                "distance %d%s) %s." % (
                    L[1], "stays" if m == 5 else "keeps returning",
                    max(a2["tail"] - 1, 0), a2["visits"], ck(stay_ok(a2)),
                    b2["arrive"], dist(b2),
                    ", via the upper wall" if b2["miny"] == 1 else
                    ", not via the upper wall", ck(b2["arrive"] is not None
                                                   and stay_ok(b2))))
            if b2["arrive"] is not None:
                out.append("B's detour: %d steps more than the distance %s." %
                           (b2["arrive"] - dist(b2),
                            ck(b2["arrive"] > dist(b2))))
            a3, b3 = P(2, "A"), P(2, "B")
            out.append(
                "At L = %s the value function is close to the unconstrained "
                "one (%d of %d cells below it, mean gap %.3f), with %d jumps "
                "left (%d unconstrained); A and B reach s* fast (arrival %s "
                "and %s against distances %d and %d) %s." % (
                    L[2], stats[2]["below"], N2 * N2, stats[2]["gap"],
                    stats[2]["jumps"], stats[3]["jumps"], a3["arrive"],
                    b3["arrive"], dist(a3), dist(b3),
                    ck(a3["arrive"] == dist(a3) and b3["arrive"] == dist(b3))))
        return "**The paper's claims.** " + " ".join(out)

    def admissible_figure(self, st, levels):
        p = Plot(560, 330)
        lo, hi = math.floor(levels[0][0]) - 1, math.ceil(levels[-1][0]) + 1
        top = len(str(levels[-1][1]))
        ax = Axes(p, 70, 30, 460, 240, (lo, hi), (0.5, 10 ** top), ylog=True)
        pts = []
        prev = 0.5
        for k, c in levels:
            pts += [(k, prev), (k, c)]
            prev = c
        pts.append((hi, prev))
        ax.polyline(pts, "#1f5fbf", 1.5)
        for li, (role, want, lim, pred) in enumerate(st["limits"][:3]):
            x = float(lim)
            ax.polyline([(x, 0.5), (x, 10 ** top)], "#d04020", 1, "4,3")
            p.text(ax.X(x) + 3, ax.Y(10 ** top) + 14 + 14 * li,
                   "L%d = %s: %s" % (li + 1, lim, fmt_int(pred)), size=11,
                   extra=' fill="#d04020"')
        ax.xticks(nice_ticks(lo, hi, 8), "limit L (bits)")
        ax.yticks([(10 ** e, "10^%d" % e) for e in range(0, top + 1, 2)],
                  "|A_k| (sequences of length 12)")
        p.text(70, 20, "Admissible stage sequences, %s, %d actions" % (
            st["table"], st["actions"]), size=13)
        with open(self.fig("eval2-%s-admissible.svg" % st["key"]), "w") as f:
            f.write(p.svg())

    # ----------------------------------------------------------- SCAP soft --
    def soft(self):
        st = self.scap_settings[0]
        r, m = self.runner, st["actions"]
        r.section = "Evaluation 2, soft"
        self.w("## Evaluation 2: SCAP, soft version", "",
               "The soft objective: reward − Σ_k β_k K(a_k) (the paper's "
               "eq. (4), solved by its stage recursion (5)), the same β in "
               "every stage, %s, same starts as above. Objective = reward − "
               "β·Σ stage K." % st["label"], "",
               "| setup | β | A: reward | A: Σ K | A: objective | B: reward "
               "| B: Σ K | B: objective | distinct stage sequences used | "
               "reward equals hard | solve |",
               "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- "
               "| --- |")
        figs = {}
        for skey, preset, goal, A, B, title in SETUPS:
            for bi, beta in enumerate(SOFT_BETAS):
                name = "eval2-soft-%s-%s-b%d" % (st["key"], skey, bi + 1)
                rr = self.run_scap(st, m, name, preset, A, B, goal,
                                   ["--betas", beta])
                figs.setdefault(skey, []).append((beta, name + ".svg"))
                cells = [skey, beta]
                stages = set()
                for pl in rr["plans"]:
                    k = sum(pl["stagek"])
                    cells += ["%g" % pl["reward"], "%.2f" % k,
                              "%.2f" % (pl["reward"] - float(beta) * k)]
                    stages |= {pl["letters"][i:i + STAGE]
                               for i in range(0, len(pl["letters"]), STAGE)}
                cells += [str(len(stages))]
                hard = self.scap.get(st["key"], {})
                same = []
                for w, pl in zip("AB", rr["plans"]):
                    tags = [lab for lab, li in (("L₁", 0), ("L₄ = ∞", 3))
                            if (skey, li) in hard and
                            hard[(skey, li)]["plans"][w == "B"]["reward"] ==
                            pl["reward"]]
                    same.append("%s: %s" % (w, ", ".join(tags) or "neither"))
                cells += ["; ".join(same), fmt_s(rr["secs"])]
                self.w("| " + " | ".join(cells) + " |")
        self.w("", "Σ K is summed from the 2-decimal stage complexities the "
               "CLI prints, so the objective column is rounded accordingly. "
               "\"Reward equals hard\": whether the start's reward equals "
               "the one it gets under the hard limit L₁ (only constant "
               "stages) or L₄ = ∞ (no limit); as β grows the soft plans move "
               "from the unconstrained towards the constant-stage "
               "behaviour.", "")
        for skey, preset, goal, A, B, title in SETUPS:
            self.w("%s, V_0 of the soft objective:" % title, "",
                   "| " + " | ".join("β = %s" % b for b, _ in figs[skey]) +
                   " |", "| " + " | ".join("---" for _ in figs[skey]) + " |",
                   "| " + " | ".join("![V_0](%s)" % self.figlink(f)
                                    for _, f in figs[skey]) + " |", "")

    # ------------------------------------------------------ beyond the paper --
    def beyond(self):
        st = self.scap_settings[0]
        r, m = self.runner, st["actions"]
        r.section = "Beyond the paper"
        self.w("## Beyond the paper: maximising R − βK exactly", "",
               "`kplan plan` solves the paper's eq. (2), max over a_0:T of "
               "R(a) − β·K(a), exactly (best-first search with an admissible "
               "bound, over all actions, not only the optimal ones), here on "
               "the small room (n = 10, T = 17), %s, for %d values of β "
               "from %s to %s (k = %d sequences each, the first is the "
               "optimum)." % (st["label"], len(SWEEP_BETAS), SWEEP_BETAS[0],
                              SWEEP_BETAS[-1], K_SEQUENCES), "",
               "| β | reward | K | objective | optimum | nodes | time |",
               "| --- | --- | --- | --- | --- | --- | --- |")
        sweep = []
        cloud = {}
        for beta in SWEEP_BETAS:
            name = "beyond-%s-beta%s" % (st["key"], beta)
            args = ["plan", "--preset", "eval1", "--grid", "10", "--actions",
                    str(m), "--table", st["table"]] + ESTIMATOR + [
                "--beta", beta, "--k", str(K_SEQUENCES), "--max_nodes",
                "20000000", "--format", "jsonl"]
            out = os.path.join(self.work, name + ".jsonl")
            rc, text, err = r.run(args, out, check=False)
            sols, summ = parse_jsonl(text)
            if not sols:
                self.w("| %s | – | – | – | %s | – | – |" % (beta, err or (
                    summ or {}).get("stop_reason", "no result")))
                continue
            best = sols[0]
            sweep.append((float(beta), best))
            for s in sols:
                cloud[s["digits"]] = (s["complexity"], s["reward"])
            self.w("| %s | %g | %s | %.3f | `%s` | %s | %s |" % (
                beta, best["reward"], fmt_k(best["complexity"]),
                best["objective"], shape(letters(best)),
                fmt_int(summ["nodes_expanded"]) if summ else "–",
                fmt_s(summ["elapsed_seconds"]) if summ else "–"))
        self.w("")
        if not sweep:
            return
        # switch points
        distinct = []
        for b, s in sweep:
            if not distinct or distinct[-1][1]["digits"] != s["digits"]:
                distinct.append((b, s))
        text = []
        for (b0, s0), (b1, s1) in zip(distinct, distinct[1:]):
            dk = s0["complexity"] - s1["complexity"]
            dr = s0["reward"] - s1["reward"]
            text.append(
                "between β = %g and %g the optimum switches from `%s` "
                "(R = %g, K = %s) to `%s` (R = %g, K = %s); the two tie at "
                "β* = ΔR/ΔK = %g/%.3f = %.4f" % (
                    b0, b1, shape(letters(s0)), s0["reward"],
                    fmt_k(s0["complexity"]), shape(letters(s1)),
                    s1["reward"], fmt_k(s1["complexity"]), dr, dk,
                    dr / dk if dk else math.inf))
        if text:
            self.w("Trade-off: " + "; ".join(text) + ". For small β the "
                   "optimum is the simplest optimal sequence (COPS exact's "
                   "first); once a unit of reward is worth less than ΔK bits "
                   "the robot gives up the goal for the simplest sequence "
                   "overall. In this room the reward is 0 or 1 (T is just "
                   "long enough to reach the goal), so the curve has exactly "
                   "these points.", "")
        self.tradeoff_figure(st, sweep, cloud)
        self.w("![reward against complexity](%s)" % self.figlink(
            "beyond-%s-tradeoff.svg" % st["key"]), "")

    def tradeoff_figure(self, st, sweep, cloud):
        p = Plot(900, 360)
        ks = [c[0] for c in cloud.values()] + [s["complexity"]
                                               for _, s in sweep]
        rs = [c[1] for c in cloud.values()]
        klo, khi = math.floor(min(ks)) - 1, math.ceil(max(ks)) + 1
        rlo, rhi = min(rs + [0]) - 0.2, max(rs + [1]) + 0.2
        ax = Axes(p, 70, 40, 350, 250, (klo, khi), (rlo, rhi))
        for digits in sorted(cloud):
            k, rw = cloud[digits]
            ax.dot(k, rw, "#bbbbbb", 3)
        opts = {}
        for b, s in sweep:
            opts.setdefault(s["digits"], []).append(b)
        for i, digits in enumerate(sorted(opts, key=lambda d: min(opts[d]))):
            s = next(s for _, s in sweep if s["digits"] == digits)
            ax.dot(s["complexity"], s["reward"], "#d04020", 5)
            p.text(ax.X(s["complexity"]) + 8,
                   ax.Y(s["reward"]) + (16 if s["reward"] >= rhi - 0.3 else -8),
                   "β %s–%s" % ("%g" % min(opts[digits]),
                                "%g" % max(opts[digits])), size=11,
                   extra=' fill="#d04020"')
        ax.xticks(nice_ticks(klo, khi, 6), "complexity K (bits)")
        ax.yticks(nice_ticks(math.ceil(rlo), math.floor(rhi), 4), "reward R")
        p.text(70, 28, "Sequences found (grey), optimum of R − βK (red)",
               size=13)
        # right: R and K against beta
        bl, bh = sweep[0][0], sweep[-1][0]
        ax2 = Axes(p, 520, 40, 330, 250, (bl, bh), (klo, khi), xlog=True)
        pts = [(b, s["complexity"]) for b, s in sweep]
        ax2.polyline(pts, "#1f5fbf", 2)
        for b, s in sweep:
            ax2.dot(b, s["complexity"], "#1f5fbf", 3)
        # reward on the same panel, scaled into the K range
        def sc(rw):
            return klo + (khi - klo) * (rw - rlo) / (rhi - rlo)
        ax2.polyline([(b, sc(s["reward"])) for b, s in sweep], "#d04020", 2,
                     "5,3")
        e0, e1 = math.floor(math.log10(bl)), math.ceil(math.log10(bh))
        ax2.xticks([(10 ** e, "%g" % 10 ** e) for e in range(e0, e1 + 1)
                    if bl <= 10 ** e <= bh], "β (log scale)")
        ax2.yticks(nice_ticks(klo, khi, 6), "K of the optimum (blue)")
        for rw in sorted({s["reward"] for _, s in sweep}):
            p.text(ax2.x0 + ax2.w + 4, ax2.Y(sc(rw)) + 4, "R = %g" % rw,
                   size=11, extra=' fill="#d04020"')
        p.text(520, 28, "Optimum against β: K (blue), reward (red, dashed)",
               size=12)
        with open(self.fig("beyond-%s-tradeoff.svg" % st["key"]), "w") as f:
            f.write(p.svg())

    # ------------------------------------------------------------- commands --
    def commands(self, wall):
        self.w("## Every command", "",
               "In the order run, from the repository root. `$WORK` is a "
               "scratch folder (raw jsonl and text outputs), "
               "`$KPLAN_SERVER` the address the server printed. Times are "
               "wall-clock per command, the CLI's start-up included.", "",
               "```sh",
               "./tools/build.sh    # unless --no-build",
               self.server_cmd + "    # prints: kplan-server listening on "
               "HOST:PORT")
        section = None
        for sec, cmd, dt in self.runner.commands:
            if sec != section:
                self.w("# --- %s" % (sec or "set-up"))
                section = sec
            self.w(cmd + ("    # %s" % fmt_s(dt) if dt is not None else ""))
        self.w("```", "",
               "Total wall time of the run: %s" % fmt_s(wall), "")

    # ----------------------------------------------------------------- main --
    def main(self):
        old_md = open(self.out).read() if os.path.exists(self.out) else None
        old_figs = {}
        if os.path.isdir(self.figdir):
            for f in sorted(os.listdir(self.figdir)):
                if f.endswith(".svg"):
                    with open(os.path.join(self.figdir, f), "rb") as fh:
                        old_figs[f] = hashlib.sha256(fh.read()).hexdigest()
                    os.remove(os.path.join(self.figdir, f))
        os.makedirs(self.figdir, exist_ok=True)
        self.discover_tables()
        try:
            self.start_server()
            self.runner.section = ""
            self.list_tables()
            self.header()
            sections = [("Evaluation 1", self.eval1),
                        ("Evaluation 2", self.eval2),
                        ("Evaluation 2, soft", self.soft),
                        ("Beyond the paper", self.beyond)]
            only = [x for x in self.args.only.split(",") if x]
            keys = ["eval1", "eval2", "soft", "beyond"]
            for key, (name, fn) in zip(keys, sections):
                if only and key not in only:
                    continue
                t0 = time.monotonic()
                try:
                    fn()
                except Exception as e:  # keep the rest of the report
                    traceback.print_exc()
                    self.w("", "**%s failed:** `%s: %s`" % (
                        name, type(e).__name__, e), "")
                    self.notes.append("%s failed: %s" % (name, e))
                print("report: %s done in %.1f s" % (
                    name, time.monotonic() - t0), file=sys.stderr)
        finally:
            self.stop_server()
        wall = time.monotonic() - self.t_start
        self.commands(wall)
        if self.notes:
            self.w("## Open points found by this run", "")
            self.w(*["- " + n for n in self.notes])
            self.w("")
        text = "\n".join(self.md).rstrip("\n") + "\n"
        with open(self.out, "w") as f:
            f.write(text)
        print("report: wrote %s and %d figures in %s (%.0f s)" % (
            os.path.relpath(self.out, self.repo),
            len([f for f in os.listdir(self.figdir) if f.endswith(".svg")]),
            os.path.relpath(self.figdir, self.repo), wall), file=sys.stderr)
        if old_md is not None:
            same = strip_timings(old_md) == strip_timings(text)
            changed = []
            for f in sorted(set(old_figs) | set(os.listdir(self.figdir))):
                p = os.path.join(self.figdir, f)
                new = hashlib.sha256(open(p, "rb").read()).hexdigest() \
                    if os.path.exists(p) else None
                if old_figs.get(f) != new:
                    changed.append(f)
            print("report: against the previous version: report %s, %s" % (
                "identical except timings" if same else "CHANGED",
                "figures identical" if not changed else
                "%d figure(s) changed: %s" % (len(changed),
                                              ", ".join(changed[:8]))),
                file=sys.stderr)
        if not self.args.keep_work and not self.args.work:
            shutil.rmtree(self.work, ignore_errors=True)
        else:
            print("report: raw outputs kept in " + self.work, file=sys.stderr)
        return 0


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    repo = os.path.dirname(os.path.dirname(here))
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repo", default=repo)
    ap.add_argument("--bin", default=os.path.join(repo, "build", "bin"),
                    help="folder with kplan and kplan-server")
    ap.add_argument("--shared", default=os.environ.get(
        "KPLAN_SHARED_DIR", os.path.join(os.path.dirname(repo), "shared")),
        help="reference data folder (published tables in ctm/)")
    ap.add_argument("--ctm_dir", default="data/ctm",
                    help="the project's tables (served with --ctm_dir)")
    ap.add_argument("--out", default="docs/reproduction.md")
    ap.add_argument("--figdir", default="docs/reproduction")
    ap.add_argument("--work", default="", help="keep raw outputs here")
    ap.add_argument("--keep-work", action="store_true")
    ap.add_argument("--only", default="",
                    help="comma-separated sections to run (eval1, eval2, "
                         "soft, beyond); the report is then partial")
    ap.add_argument("--strip", metavar="FILE",
                    help="print FILE with the timing values removed, and exit")
    args = ap.parse_args()
    if args.strip:
        sys.stdout.write(strip_timings(open(args.strip).read()))
        return 0
    return Report(args).main()


if __name__ == "__main__":
    sys.exit(main())
