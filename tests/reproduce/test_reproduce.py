"""Tests of tools/reproduce/kplan_reproduce on recorded CLI outputs.

fixtures/small-room/ holds `kplan --format jsonl` outputs on the paper's
small room (see its manifest.json). The tests read them through the same
parser the collect step uses, check each claim's predicate on them and on
copies altered to contradict the claim, and render the report from them.

Run: python3 -m unittest discover -s tests/reproduce (ctest runs it too).
"""

import contextlib
import copy
import io
import json
import math
import os
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(REPO, "tools", "reproduce"))

from kplan_reproduce import analysis as A  # noqa: E402
from kplan_reproduce import claims as C  # noqa: E402
from kplan_reproduce import collect, paper, render, svg  # noqa: E402
from kplan_reproduce import messages as M  # noqa: E402

FIXTURE = os.path.join(HERE, "fixtures", "small-room")


def fixture():
    return collect.recorded_results(FIXTURE)


def messages_of(data, rid):
    return next(r for r in data["runs"] if r["id"] == rid)["messages"]


def solutions_of(data, rid):
    return [m["solution"] for m in messages_of(data, rid) if "solution" in m]


def outcome(data, cid):
    return C.evaluate_one(C.by_id(cid), A.Results(data))


class ParsingTest(unittest.TestCase):
    def test_scalars_of_the_json_mapping(self):
        self.assertEqual(M.to_int("58770"), 58770)
        self.assertEqual(M.to_int("18446744073709551615"), 2 ** 64 - 1)
        self.assertEqual(M.to_int(7), 7)
        self.assertEqual(M.to_float("Infinity"), math.inf)
        self.assertEqual(M.to_float("-Infinity"), -math.inf)
        self.assertTrue(math.isnan(M.to_float("NaN")))
        self.assertEqual(M.to_float(0.5), 0.5)
        with self.assertRaises(M.FormatError):
            M.to_int(True)
        with self.assertRaises(ValueError):
            M.to_int("12.5")

    def test_every_fixture_line_is_one_message(self):
        for name in sorted(os.listdir(FIXTURE)):
            if not name.endswith(".jsonl"):
                continue
            with open(os.path.join(FIXTURE, name)) as f:
                text = f.read()
            msgs = M.parse_jsonl(text)
            self.assertEqual(len(msgs), len(text.strip().splitlines()), name)
            self.assertTrue(all(isinstance(m, dict) for m in msgs), name)

    def test_cops_stream(self):
        data = fixture()
        raw = solutions_of(data, "eval1-b5-paper-n10")
        # int64 fields arrive as strings in the recording...
        self.assertIsInstance(raw[0]["rank"], str)
        self.assertIsInstance(raw[0]["nodes_expanded"], str)
        run = M.SearchRun(messages_of(data, "eval1-b5-paper-n10"))
        # ...and are ints once read.
        self.assertEqual(len(run.solutions), 30)
        self.assertEqual([s.rank for s in run.solutions], list(range(1, 31)))
        first = run.solutions[0]
        self.assertEqual(first.nodes_expanded, int(raw[0]["nodes_expanded"]))
        self.assertGreater(first.nodes_expanded, 0)
        self.assertEqual(first.cells[0], (1, 1))
        self.assertEqual(first.cells[-1], (10, 10))
        self.assertEqual(len(first.cells), 19)
        self.assertEqual(first.action_names[:2], ["right", "right"])
        self.assertEqual(run.summary.stop_reason, "FOUND_K")
        self.assertEqual(run.summary.solutions, 30)
        self.assertEqual(run.summary.start_cell, (1, 1))
        self.assertEqual((run.summary.grid.width, run.summary.grid.height),
                         (10, 10))
        self.assertEqual(run.summary.grid.goal, (10, 10))

    def test_solve_count_is_an_int64_string(self):
        data = fixture()
        raw = messages_of(data, "solve-n10")[0]
        self.assertIsInstance(raw["optimal_sequences"], str)
        solve = M.SolveRun(messages_of(data, "solve-n10"))
        self.assertEqual(solve.optimal_sequences, math.comb(18, 9))
        self.assertEqual(solve.count, 48620)

    def test_scap_infinite_values_by_cell(self):
        data = fixture()
        run = M.ScapRun(messages_of(data, "scap-infeasible-n10"))
        self.assertEqual(len(run.values), 100)
        self.assertTrue(all(v == -math.inf for v in run.values.values()))
        self.assertIn((10, 10), run.values)
        self.assertEqual(run.admissible, [0, 0, 0])
        self.assertEqual(run.stage_lengths, [6, 6, 6])
        self.assertEqual([p.feasible for p in run.plans], [False, False])
        self.assertEqual([p.start_cell for p in run.plans], [(1, 1), (5, 5)])
        self.assertEqual(len(run.progress), 3)

    def test_malformed_output_is_refused(self):
        with self.assertRaises(M.FormatError):
            M.parse_jsonl('{"solution": {}}\nstopped: FOUND_K\n')
        with self.assertRaises(M.FormatError):
            M.parse_jsonl("[1, 2]\n")
        with self.assertRaises(M.FormatError):
            M.SearchRun([{"unexpected": {}}])
        msgs = copy.deepcopy(messages_of(fixture(), "scap-infeasible-n10"))
        msgs[-1]["result"]["state_cells"].pop()
        with self.assertRaises(M.FormatError):
            M.ScapRun(msgs)

    def test_cli_error_line(self):
        # What `kplan cops --table nope --format jsonl` prints on stderr.
        line = ('{"code":"INVALID_ARGUMENT","code_number":3,"message":'
                '"estimator.table \\"nope\\" is not loaded","exit_status":1}')
        self.assertEqual(collect.cli_error(line),
                         'INVALID_ARGUMENT: estimator.table "nope" is not '
                         'loaded')
        self.assertEqual(collect.cli_error("plain text\n"), "plain text")

    def test_tables(self):
        tables = A.Results(fixture()).tables()
        self.assertEqual(tables["kplan-b5-d12"].alphabet, 5)
        self.assertIsInstance(tables["kplan-b5-d12"].rows, int)
        self.assertGreater(tables["kplan-b5-d12"].rows, 0)
        # The project's 4-symbol table and the published one, each under
        # its own name; the settings name the tables the server lists.
        self.assertEqual(tables["kplan-b4-d12"].method, "sampled")
        self.assertEqual(tables["ctm-b4-d12"].method, "published")
        for key, table, actions, _ in paper.SETTINGS:
            self.assertIn(table, tables, key)
            self.assertEqual(tables[table].alphabet, actions, key)

    def test_results_file_round_trip(self):
        data = fixture()
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "results.json")
            collect.write_results(data, path)
            back = A.Results.load(path)
        self.assertEqual(back.data, json.loads(json.dumps(data)))
        with self.assertRaises(ValueError):
            A.Results(dict(data, format="something else"))


# Claims the small-room fixture can check, and how to contradict each.
def _first_goes_down(data):
    sols = solutions_of(data, "eval1-b5-paper-n10")
    sols[0]["actions"] = sols[1]["actions"]  # rank 2 is down, then right


def _merge_groups(data):
    sols = solutions_of(data, "eval1-b5-paper-n10")
    sols[4]["complexity"] = sols[3]["complexity"]  # rank 5 joins 1-4


def _out_of_order(data):
    sols = solutions_of(data, "eval1-b5-paper-n10")
    for s in sols[24:]:  # ranks 25-30 stay one group, now below rank 1
        s["complexity"] = sols[0]["complexity"] - 1


def _wrong_count(data):
    messages_of(data, "solve-n10")[0]["optimal_sequences"] = "48621"


CONTRADICTIONS = {
    "eval1.b5.n10.first-sequence": _first_goes_down,
    "eval1.b5.n10.groups": _merge_groups,
    "eval1.b5.n10.order": _out_of_order,
    "eval1.n10.optimal-count": _wrong_count,
}


class ClaimsTest(unittest.TestCase):
    def test_claims_are_records(self):
        ids = [c.id for c in C.CLAIMS]
        self.assertEqual(len(ids), len(set(ids)))
        for c in C.CLAIMS:
            self.assertTrue(c.statement and c.where and c.section, c.id)
            self.assertTrue(callable(c.shown), c.id)
            self.assertTrue(c.predicate is None or callable(c.predicate),
                            c.id)

    def test_what_the_fixture_checks(self):
        outs = C.evaluate(A.Results(fixture()))
        checked = {o.claim.id for o in outs
                   if o.status in (C.PASS, C.FAIL, C.ERROR)}
        self.assertEqual(checked, set(CONTRADICTIONS))
        # The rest lack their runs (other rooms, Evaluation 2) ...
        missing = {o.claim.id for o in outs if o.status == C.NOT_CHECKED}
        self.assertIn("eval1.b5.n20.groups", missing)
        self.assertIn("eval2.b5.corner.jumps", missing)
        # ... or are reported without a check.
        self.assertEqual(outcome(fixture(), "eval1.b5.n10.alternation").status,
                         C.REPORTED)

    def test_each_claim_passes_on_the_fixture(self):
        for cid in CONTRADICTIONS:
            with self.subTest(claim=cid):
                o = outcome(fixture(), cid)
                self.assertEqual(o.status, C.PASS, o.shown or o.reason)

    def test_each_claim_fails_on_a_contradicting_fixture(self):
        for cid, alter in CONTRADICTIONS.items():
            with self.subTest(claim=cid):
                data = fixture()
                alter(data)
                o = outcome(data, cid)
                self.assertEqual(o.status, C.FAIL, o.shown or o.reason)
                # Every other claim the fixture checks is unaffected.
                for other in CONTRADICTIONS:
                    if other != cid:
                        self.assertEqual(outcome(data, other).status, C.PASS,
                                         (cid, other))

    def test_shown_values(self):
        data = fixture()
        self.assertEqual(outcome(data, "eval1.b5.n10.first-sequence").shown,
                         "`R9 D9`")
        self.assertEqual(outcome(data, "eval1.b5.n10.groups").shown,
                         "ranks 1–4, 5–8, 9–12, 13–16, 17–24, 25–30")

    def test_a_failed_run_leaves_its_claims_unchecked(self):
        data = fixture()
        run = next(r for r in data["runs"] if r["id"] == "eval1-b5-paper-n10")
        run["messages"], run["exit_code"] = [], 1
        self.assertEqual(outcome(data, "eval1.b5.n10.groups").status,
                         C.NOT_CHECKED)


class Evaluation2HelpersTest(unittest.TestCase):
    """What the Evaluation 2 claims are computed from (their runs need the
    60 x 60 room, too large for a fixture; the full run checks them)."""

    def plan(self, cells, names=()):
        return M.ScapPlan({"feasible": True, "cells": [
            {"x": x, "y": y} for x, y in cells], "actions": [],
            "start_cell": {"x": cells[0][0], "y": cells[0][1]}}, names)

    def test_plan_stats(self):
        goal = (3, 1)
        # Right, pushed against a wall twice (3, 3 -> no move is a wait
        # only before arriving), on to the goal, away and back, stay.
        p = A.PlanStats(self.plan([(1, 1), (2, 1), (2, 1), (2, 1), (3, 1),
                                   (3, 2), (3, 1), (3, 1), (3, 1)]), goal)
        self.assertEqual(p.start, (1, 1))
        self.assertEqual(p.dist, 2)
        self.assertEqual(p.arrive, 4)
        self.assertEqual(p.waits, 2)
        self.assertEqual(p.visits, 4)
        self.assertEqual(p.longest, 3)
        self.assertEqual(p.tail, 3)
        self.assertEqual(p.miny, 1)
        never = A.PlanStats(self.plan([(1, 1), (1, 2)]), goal)
        self.assertIsNone(never.arrive)
        self.assertEqual((never.visits, never.tail), (0, 0))

    def test_vstats_by_cell(self):
        flat = {(x, y): 1.0 for x in range(1, 4) for y in range(1, 4)}
        V = dict(flat)
        V[(3, 3)] = 4.0   # jumps to (2, 3) and (3, 2)
        V[(1, 1)] = 0.0   # below the unconstrained value, no jump (1 < 2)
        s = A.vstats(V, flat, goal=(3, 3), near_radius=0)
        self.assertEqual(s["jumps"], 2)
        self.assertEqual(s["near"], 0)   # both pairs start at (2,3),(3,2)
        self.assertEqual(s["below"], 1)
        self.assertEqual(s["zero"], 1)
        self.assertEqual((s["cells"], s["nearcells"]), (9, 1))
        self.assertAlmostEqual(s["gap"], (1 - 3) / 9)
        self.assertEqual(A.vstats(flat, flat, (3, 3))["jumps"], 0)

    def test_limits_from_levels(self):
        levels = [(25.716, 5), (27.1, 40), (30.0401, 945), (31.0, 5000),
                  (34.6001, 99765), (40.0, 10 ** 6)]
        lims = A.choose_limits(levels, 5)
        self.assertEqual([l["limit"] for l in lims],
                         ["25.72", "30.05", "34.61", "inf"])
        self.assertEqual([l["predicted"] for l in lims],
                         [5, 945, 99765, 5 ** 12])
        # The fewest decimals that admit the level and not the next.
        self.assertEqual(A.pick_limit([(1.0, 1), (1.001, 2)], 0), "1.00")
        self.assertEqual(A.pick_limit([(1.0004, 1), (1.0009, 2)], 0),
                         "1.0004")

    def test_classes(self):
        classes = A.normalized_classes(3, length=3)
        self.assertEqual(classes, ["000", "001", "010", "011", "012"])
        levels = A.class_levels(classes, [1, 2, 2, 2, 3], 3)
        # 3 constant strings, 3 * 6 with two symbols, 6 with three.
        self.assertEqual(levels, [(1, 3), (2, 21), (3, 27)])


class RenderTest(unittest.TestCase):
    def render(self, data):
        d = tempfile.mkdtemp(prefix="reproduce-test-")
        self.addCleanup(lambda: __import__("shutil").rmtree(d, True))
        out = os.path.join(d, "reproduction.md")
        figdir = os.path.join(d, "reproduction")
        r = render.Renderer(A.Results(data), out, figdir)
        text = r.write()
        with open(out) as f:
            self.assertEqual(f.read(), text)
        return text, figdir

    def test_sections(self):
        text, figdir = self.render(fixture())
        for heading in ("# Reproducing the paper's evaluation (quick run: "
                        "the small room only)",
                        "## Machine, commit, tables",
                        "## Evaluation 1: COPS",
                        "### Search effort",
                        "### The small room (n = 10, T = 17), the paper's "
                        "Table I",
                        "### Checks against the paper's text",
                        "## The paper's claims, checked",
                        "## Every command"):
            self.assertIn("\n" + heading + "\n", "\n" + text, heading)
        self.assertNotIn("## Evaluation 2", text)
        self.assertIn("| 1 | 1–4 | 47.30 | 1–4 | 47.47 | `R9 D9` |", text)
        self.assertIn("| `eval1.b5.n10.groups` | Sec. V-B, Table I | ✓ |",
                      text)
        self.assertIn("4 hold, 0 do not", text)
        self.assertEqual(sorted(os.listdir(figdir)),
                         ["eval1-b5-exact-n10.svg", "eval1-b5-paper-n10.svg"])

    def test_a_failing_claim_is_shown(self):
        data = fixture()
        _merge_groups(data)
        text, _ = self.render(data)
        self.assertIn("| `eval1.b5.n10.groups` | Sec. V-B, Table I | ✗ "
                      "ranks 1–5,", text)
        self.assertIn("3 hold, 1 do not", text)

    def test_trajectories_follow_the_cells(self):
        _, figdir = self.render(fixture())
        with open(os.path.join(figdir, "eval1-b5-paper-n10.svg")) as f:
            text = f.read()
        self.assertEqual(text.count("<polyline"), 30)
        self.assertEqual(text.count('fill="#e8b400"'), 30)  # the goal cells
        # Panel 1 (16 px cells from 24, 24): cell (1, 1) to (10, 1) to
        # (10, 10), centres at 32 + 16 (x - 1).
        first = text.split("<polyline points=\"", 1)[1].split('"', 1)[0]
        pts = first.split()
        self.assertEqual((pts[0], pts[9], pts[-1]),
                         ("32.0,32.0", "176.0,32.0", "176.0,176.0"))
        self.assertIn(">1: 47.47</text>", text)

    def test_heat_map_by_cell(self):
        run = M.ScapRun(messages_of(fixture(), "scap-infeasible-n10"))
        text = svg.heat_map(run.grid, run.values, [], [], "t")
        # Nothing finite: every row is one grey run.
        self.assertEqual(text.count('fill="#bbbbbb"'), 10)
        values = dict(run.values)
        values[(3, 2)] = 5.0
        values[(4, 2)] = 7.0
        text = svg.heat_map(run.grid, values, [], [], "t")
        # 48 px cells from 30, 30: (3, 2) lowest (blue), (4, 2) highest (red).
        self.assertIn('<rect x="126.00" y="78.00" width="48.00" '
                      'height="48.00" fill="rgb(40,60,240)"/>', text)
        self.assertIn('<rect x="174.00" y="78.00" width="48.00" '
                      'height="48.00" fill="rgb(240,60,40)"/>', text)

    def test_strip_timings(self):
        self.assertEqual(render.strip_timings("| a | ⏱ 5.1 ms |\nt ⏱ 2 s\n"),
                         "| a | ⏱|\nt ⏱\n")


class ReportTest(unittest.TestCase):
    """report.py --render-only: the exit status follows the claims."""

    def run_report(self, data, *extra):
        import report
        d = tempfile.mkdtemp(prefix="reproduce-test-")
        self.addCleanup(lambda: __import__("shutil").rmtree(d, True))
        path = os.path.join(d, "results.json")
        collect.write_results(data, path)
        out = os.path.join(d, "out.md")
        err = io.StringIO()
        with contextlib.redirect_stderr(err):
            rc = report.main(["--render-only", path, "--out", out,
                              "--figdir", os.path.join(d, "figs")] +
                             list(extra))
        self.assertTrue(os.path.exists(out))
        return rc, err.getvalue()

    def test_a_quick_report_never_goes_to_docs(self):
        import report
        docs = os.path.join(REPO, "docs", "reproduction.md")
        before = os.stat(docs).st_mtime_ns if os.path.exists(docs) else None
        d = tempfile.mkdtemp(prefix="reproduce-test-")
        self.addCleanup(lambda: __import__("shutil").rmtree(d, True))
        path = os.path.join(d, "results.json")
        collect.write_results(fixture(), path)  # a quick run's results
        with contextlib.redirect_stderr(io.StringIO()):
            rc = report.main(["--render-only", path])
        self.assertEqual(rc, 0)
        self.assertTrue(os.path.exists(os.path.join(d, "reproduction.md")))
        self.assertTrue(os.path.exists(os.path.join(
            d, "reproduction", "eval1-b5-paper-n10.svg")))
        after = os.stat(docs).st_mtime_ns if os.path.exists(docs) else None
        self.assertEqual(before, after)

    def test_passing_claims_exit_zero(self):
        rc, err = self.run_report(fixture(), "--strict")
        self.assertEqual(rc, 0, err)

    def test_a_failing_claim_exits_one_when_strict(self):
        data = fixture()
        _first_goes_down(data)
        rc, err = self.run_report(data, "--strict")
        self.assertEqual(rc, 1)
        self.assertIn("eval1.b5.n10.first-sequence", err)
        # A quick run's results are always strict; a full run's only with
        # --strict (its failing claims are findings of the report).
        rc, _ = self.run_report(data)
        self.assertEqual(rc, 1)
        data["quick"] = False
        rc, _ = self.run_report(data)
        self.assertEqual(rc, 0)

    def test_no_table_served_exits_one(self):
        data = fixture()
        data["settings"] = []
        rc, err = self.run_report(data)
        self.assertEqual(rc, 1)
        self.assertIn("no table setting", err)

    def test_a_failed_run_exits_one(self):
        data = fixture()
        data["failures"] = ["eval1-b5-paper-n10: exit 1: unavailable"]
        rc, err = self.run_report(data)
        self.assertEqual(rc, 1)
        self.assertIn("run failed", err)


if __name__ == "__main__":
    unittest.main()
