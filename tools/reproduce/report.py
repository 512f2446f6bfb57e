#!/usr/bin/env python3
"""Regenerates docs/reproduction.md and docs/reproduction/*.svg.

Starts the real kplan-server on a free loopback port, drives the real kplan
CLI (--format jsonl) through the paper's Section V (Evaluations 1 and 2) and
one experiment beyond it (the exact R - beta*K solver), writes every run's
messages to one results file, checks the paper's claims against it and
renders a Markdown report with the paper's numbers beside ours.

The work is done by the package kplan_reproduce next to this file:
collect.py (runs), claims.py (the paper's claims as records), render.py
and svg.py (Markdown and figures from the results file alone).

  report.py                        collect, then render into docs/
  report.py --quick                the small room only, into $WORK; exit 1
                                   if a claim fails or a run errors
  report.py --render-only RESULTS  render a results file, no server
  report.py --strip FILE           print FILE without its timing values

Standard library only. Called by tools/reproduce.sh.
"""

import argparse
import hashlib
import os
import shutil
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from kplan_reproduce import analysis, claims, collect, render  # noqa: E402


def snapshot(out, figdir):
    md = open(out).read() if os.path.exists(out) else None
    figs = {}
    if os.path.isdir(figdir):
        for f in sorted(os.listdir(figdir)):
            if f.endswith(".svg"):
                with open(os.path.join(figdir, f), "rb") as fh:
                    figs[f] = hashlib.sha256(fh.read()).hexdigest()
    return md, figs


def compare(before, out, figdir, text, log):
    old_md, old_figs = before
    if old_md is None:
        return
    _, new_figs = snapshot(out, figdir)
    same = render.strip_timings(old_md) == render.strip_timings(text)
    changed = sorted(f for f in set(old_figs) | set(new_figs)
                     if old_figs.get(f) != new_figs.get(f))
    print("report: against the previous version: report %s, %s" % (
        "identical except timings" if same else "CHANGED",
        "figures identical" if not changed else
        "%d figure(s) changed: %s" % (len(changed), ", ".join(changed[:8]))),
        file=log)


def summarize(outcomes, failures, log):
    bad = [o for o in outcomes if o.status in (claims.FAIL, claims.ERROR)]
    passed = sum(1 for o in outcomes if o.status == claims.PASS)
    print("report: claims: %d hold, %d do not, %d not checked" % (
        passed, len(bad), sum(1 for o in outcomes
                              if o.status == claims.NOT_CHECKED)), file=log)
    for o in bad:
        print("report:   %s %s: %s" % (o.mark, o.claim.id,
                                       o.shown or o.reason), file=log)
    for f in failures:
        print("report:   run failed: %s" % f, file=log)
    return passed, bad


def main(argv=None):
    here = os.path.dirname(os.path.abspath(__file__))
    repo = os.path.dirname(os.path.dirname(here))
    ap = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0],
        formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repo", default=repo)
    ap.add_argument("--bin", default=os.path.join(repo, "build", "bin"),
                    help="folder with kplan and kplan-server")
    ap.add_argument("--shared", default=os.environ.get(
        "KPLAN_SHARED_DIR", os.path.join(os.path.dirname(repo), "shared")),
        help="reference data folder (published tables in ctm/)")
    ap.add_argument("--ctm_dir", default="data/ctm",
                    help="the project's tables (served with --ctm_dir)")
    ap.add_argument("--out", default=None,
                    help="Markdown file (default docs/reproduction.md; "
                         "$WORK/reproduction.md with --quick)")
    ap.add_argument("--figdir", default=None,
                    help="figure folder (default docs/reproduction; "
                         "$WORK/reproduction with --quick)")
    ap.add_argument("--work", default="",
                    help="keep raw outputs and results.json here")
    ap.add_argument("--keep-work", action="store_true")
    ap.add_argument("--results", default="",
                    help="results file to write (default $WORK/results.json)")
    ap.add_argument("--quick", action="store_true",
                    help="the small room only (Evaluation 1, n = 10); "
                         "writes into $WORK, exits 1 if a checked claim "
                         "fails or a run errors")
    ap.add_argument("--only", default="",
                    help="comma-separated sections to run (eval1, eval2, "
                         "soft, beyond); the report is then partial")
    ap.add_argument("--collect-only", action="store_true",
                    help="write the results file and stop")
    ap.add_argument("--render-only", metavar="RESULTS",
                    help="render RESULTS (a results file) and exit")
    ap.add_argument("--strict", action="store_true",
                    help="exit 1 if a checked claim fails (implied by "
                         "--quick)")
    ap.add_argument("--strip", metavar="FILE",
                    help="print FILE with the timing values removed, and exit")
    args = ap.parse_args(argv)
    log = sys.stderr
    if args.strip:
        sys.stdout.write(render.strip_timings(open(args.strip).read()))
        return 0
    repo = os.path.abspath(args.repo)
    results = None
    if args.render_only:
        results = analysis.Results.load(args.render_only)
        # A quick run's report goes next to its results file, never over
        # docs/ unless --out says so.
        work = os.path.abspath(args.work) if args.work else \
            os.path.dirname(os.path.abspath(args.render_only))
        quick = args.quick or bool(results.data.get("quick"))
    else:
        work = os.path.abspath(args.work) if args.work else \
            tempfile.mkdtemp(prefix="kplan-reproduce-")
        quick = args.quick
    strict = args.strict or quick
    out = args.out or (os.path.join(work, "reproduction.md") if quick else
                       os.path.join(repo, "docs", "reproduction.md"))
    figdir = args.figdir or (os.path.join(work, "reproduction") if quick else
                             os.path.join(repo, "docs", "reproduction"))
    out, figdir = os.path.abspath(out), os.path.abspath(figdir)

    if results is not None:
        failures = results.data.get("failures", [])
    else:
        os.makedirs(work, exist_ok=True)
        col = collect.Collector(repo, args.bin, work, args.shared,
                                args.ctm_dir, quick=quick,
                                only=args.only.split(","), log=log)
        data = col.collect()
        path = args.results or os.path.join(work, "results.json")
        collect.write_results(data, path)
        print("report: results in %s (%d runs, %.1f s)" % (
            path, len(data["runs"]), data["wall_seconds"]), file=log)
        results = analysis.Results(data)
        failures = data["failures"]
        if args.collect_only:
            return 1 if failures else 0

    before = snapshot(out, figdir)
    r = render.Renderer(results, out, figdir)
    text = r.write()
    print("report: wrote %s and %d figures in %s" % (out, len(r.figures),
                                                    figdir), file=log)
    if not quick and not args.render_only:
        compare(before, out, figdir, text, log)
    passed, bad = summarize(r.outcomes, failures, log)
    if not args.render_only and not args.work and not args.keep_work:
        if quick:
            print("report: (quick run in a temporary folder, removed; give "
                  "--work DIR to keep it)", file=log)
        shutil.rmtree(work, ignore_errors=True)
    elif not args.render_only:
        print("report: raw outputs kept in " + work, file=log)
    if failures:
        return 1
    if strict and not results.settings:
        print("report: no table setting was served (data/ctm empty?)",
              file=log)
        return 1
    if strict and (bad or passed == 0):
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
