"""claims: the paper's statements, each a small data record.

A Claim has an id, the paper's statement, where in the paper it is, a
predicate over the results (None: the value is reported, not checked) and
a function showing the measured value. evaluate() runs every claim against
a Results object; a claim whose runs are absent (a quick run, a table that
is not served) is "not checked".

The claims are generated for every table setting and room/setup by the
small factory functions below, so CLAIMS is a flat, static list.
"""

import math
from dataclasses import dataclass
from typing import Callable, Optional

from . import analysis as A
from .paper import PAPER_TABLES, ROOM_NAME, ROOMS, SETTINGS, SCAP_KEYS

PASS, FAIL, NOT_CHECKED, ERROR, REPORTED = (
    "pass", "fail", "not checked", "error", "reported")


@dataclass(frozen=True)
class Claim:
    id: str
    statement: str
    where: str
    predicate: Optional[Callable]  # (Results) -> bool
    shown: Callable                # (Results) -> str
    section: str                   # "eval1", "eval2": where render puts it
    setting: str                   # table setting key
    topic: str = ""                # room ("n10") or setup ("corner")


@dataclass
class Outcome:
    claim: Claim
    status: str
    shown: str = ""
    reason: str = ""

    @property
    def mark(self):
        return {PASS: "✓", FAIL: "✗", REPORTED: "·"}.get(self.status, "–")


def evaluate_one(claim, results):
    try:
        shown = claim.shown(results)
        if claim.predicate is None:
            return Outcome(claim, REPORTED, shown)
        ok = bool(claim.predicate(results))
        return Outcome(claim, PASS if ok else FAIL, shown)
    except A.Missing as e:
        return Outcome(claim, NOT_CHECKED, reason=str(e))
    except Exception as e:  # a claim that cannot read its data is an error
        return Outcome(claim, ERROR, reason="%s: %s" % (type(e).__name__, e))


def evaluate(results, claims=None):
    return [evaluate_one(c, results) for c in (claims or CLAIMS)]


def by_id(cid):
    for c in CLAIMS:
        if c.id == cid:
            return c
    raise KeyError(cid)


# ------------------------------------------------------------ Evaluation 1 --

def _paper_ranges(n):
    return [(a, b) for a, b, _ in PAPER_TABLES[n]]


def _our_ranges(R, k, n):
    return [(g[0], g[1]) for g in A.groups_of(R.cops(k, "paper", n))]


def _first_letters(R, k, n):
    sols = R.cops(k, "paper", n)
    if not sols:
        raise A.Missing("no sequence")
    return A.letters(sols[0].action_names)


def _drops_text(R, k, n):
    d = A.drops(R.cops(k, "paper", n))
    if not d:
        return "complexities come out non-decreasing"
    return "out of order: ranks " + "; ".join(
        "%s (K = %s) after %s (K = %s)" % (
            A.rng(g[0], g[1]), A.fmt_k(g[2]), A.rng(b[0], b[1]),
            A.fmt_k(b[2])) for g, b in d)


def _detour(R, k):
    g = A.groups_of(R.cops(k, "paper", 20))
    if not g:
        raise A.Missing("no sequence")
    hi = max(g, key=lambda x: x[2])
    later = [x for x in g if x[0] > hi[1] and x[2] < hi[2]]
    return hi, later


def _detour_text(R, k):
    hi, later = _detour(R, k)
    return "%s at ranks %s before %s" % (
        A.fmt_k(hi[2]), A.rng(hi[0], hi[1]),
        ", ".join("%s at %s" % (A.fmt_k(x[2]), A.rng(x[0], x[1]))
                  for x in later) or "nothing lower")


def _nodes_first(R, k, n):
    sols = R.cops(k, "paper", n)
    if not sols:
        raise A.Missing("no sequence")
    return sols[0].nodes_expanded


def _alternating(R, k, n):
    return [s.rank for s in R.cops(k, "paper", n)
            if "(" in A.shape(A.letters(s.action_names))]


def _ranks_text(ranks):
    out, i = [], 0
    while i < len(ranks):
        j = i
        while j + 1 < len(ranks) and ranks[j + 1] == ranks[j] + 1:
            j += 1
        out.append(A.rng(ranks[i], ranks[j]))
        i = j + 1
    return ", ".join(out) or "none"


def _count(R, n):
    return R.solve("solve-n%d" % n).count


def _count_is_monotone_paths(R, n):
    """The count equals C(2(n-1), n-1): exactly below the 2^64 - 1
    saturation, else to double precision in log2."""
    solve = R.solve("solve-n%d" % n)
    want = math.comb(2 * (n - 1), n - 1)
    if solve.optimal_sequences < 2 ** 64 - 1:
        return solve.optimal_sequences == want
    return abs(solve.optimal_sequences_log2 - math.log2(want)) < 1e-9 * \
        math.log2(want)


ALTERNATION_PAPER = {10: "9-30", 20: "1-16 and 29-30", 60: "1-30"}


def eval1_claims(key):
    out = []
    n = 10
    out.append(Claim(
        "eval1.%s.n10.first-sequence" % key,
        "Small room, sequence 1: \"the robot goes right until it reaches "
        "the upper right corner and then goes down to s*\"",
        "Sec. V-B, Fig. 1a",
        lambda R, n=n: _first_letters(R, key, n) ==
        "R" * (n - 1) + "D" * (n - 1),
        lambda R, n=n: "`%s`" % A.shape(_first_letters(R, key, n)),
        "eval1", key, "n10"))
    for n in ROOMS:
        out.append(Claim(
            "eval1.%s.n%d.groups" % (key, n),
            "%s room: groups of equal complexity at ranks %s" % (
                ROOM_NAME[n].capitalize(),
                ", ".join(A.rng(a, b) for a, b in _paper_ranges(n))),
            "Sec. V-B, Table %s" % {10: "I", 20: "II", 60: "III"}[n],
            lambda R, n=n: _our_ranges(R, key, n) == _paper_ranges(n),
            lambda R, n=n: "ranks " + ", ".join(
                A.rng(a, b) for a, b in _our_ranges(R, key, n)),
            "eval1", key, "n%d" % n))
        ordered = n != 20
        out.append(Claim(
            "eval1.%s.n%d.order" % (key, n),
            "%s room: %s" % (
                ROOM_NAME[n].capitalize(),
                "sequences come out in increasing complexity (\"only the "
                "medium room case causes some unordered sequences\")"
                if ordered else "some sequences come out of complexity "
                "order (\"only the medium room case causes some unordered "
                "sequences\")"),
            "Sec. V-B, Tables I–III",
            lambda R, n=n, ordered=ordered:
                (not A.drops(R.cops(key, "paper", n))) == ordered,
            lambda R, n=n: _drops_text(R, key, n),
            "eval1", key, "n%d" % n))
        out.append(Claim(
            "eval1.%s.n%d.alternation" % (key, n),
            "%s room: 2-periodic alternation between down and right in "
            "sequences %s" % (ROOM_NAME[n].capitalize(),
                              ALTERNATION_PAPER[n]),
            "Sec. V-B, Figs. 1a–c",
            None,
            lambda R, n=n: "ranks with a 2-periodic run (`(XY)k`, length "
                           "≥ 4): %s" % _ranks_text(_alternating(R, key, n)),
            "eval1", key, "n%d" % n))
    out.append(Claim(
        "eval1.%s.n20.detour" % key,
        "Medium room: \"the search finds the higher complexity sequences "
        "21-28 with execution complexity 62.57 before reaching sequences "
        "29-30 with complexity 39.75\"",
        "Sec. V-B, Table II",
        lambda R: bool(_detour(R, key)[1]),
        lambda R: _detour_text(R, key),
        "eval1", key, "n20"))
    out.append(Claim(
        "eval1.%s.n60.nodes-to-first" % key,
        "Large room: \"the search only iterates 10^6 nodes to find the first "
        "low-complexity sequence\" (checked: within 3·10^5 to 3·10^6)",
        "Sec. V-B",
        lambda R: 3e5 <= _nodes_first(R, key, 60) <= 3e6,
        lambda R: "%s nodes" % A.fmt_sci(_nodes_first(R, key, 60)),
        "eval1", key, "n60"))
    return out


def solve_claims():
    out = []
    for n in ROOMS:
        T = 2 * (n - 1) - 1
        out.append(Claim(
            "eval1.n%d.optimal-count" % n,
            "%s room: optimal action sequences after dynamic programming "
            "(the paper: \"around 2^(T+1) ≈ 10^36\" in the large room); each "
            "is a monotone path, C(%d, %d) of them" % (
                ROOM_NAME[n].capitalize(), 2 * (n - 1), n - 1),
            "Sec. V-B",
            lambda R, n=n: _count_is_monotone_paths(R, n),
            lambda R, n=n, T=T: "%s (2^(T+1) = %s)" % (
                A.fmt_sci(_count(R, n)), A.fmt_sci(2.0 ** (T + 1))),
            "eval1", "", "n%d" % n))
    return out


# ------------------------------------------------------------ Evaluation 2 --

def _m(R, key):
    return R.setting(key)["actions"]


def _limit(R, key, li):
    return A.fmt_limit(R.admissible(key)["limits"][li]["limit"])


def _plan(R, key, setup, li, who):
    plans = R.hard_plans(key, setup, li)
    if len(plans) < 2:
        raise A.Missing("plans from A and B")
    return plans[0 if who == "A" else 1]


def _vinf(R, key, setup):
    return R.hard(key, setup, 3).values


def _optimal(R, key, setup, p):
    return abs(p.reward - _vinf(R, key, setup)[p.start]) < 1e-9


def _stats(R, key, setup, li):
    return R.setup_stats(key, setup)[li]


def _server_ak(R, key, li):
    got = set()
    for setup in ("corner", "center"):
        try:
            got |= set(R.hard(key, setup, li).admissible)
        except A.Missing:
            pass
    if not got:
        raise A.Missing("hard runs of %s" % key)
    return sorted(got)


def _near_density(R, key, setup, li):
    s = _stats(R, key, setup, li)
    near = s["near"] / s["nearcells"]
    far = (s["jumps"] - s["near"]) / (s["cells"] - s["nearcells"])
    return near, far


def _lattice(R, key, setup):
    run = R.hard(key, setup, 0)
    V, goal, l = run.values, run.grid.goal, 12
    lat = [(goal[0] + i, goal[1] + j)
           for i in range(-2 * l, 2 * l + 1, l)
           for j in range(-2 * l, 2 * l + 1, l)
           if (i, j) != (0, 0) and (goal[0] + i, goal[1] + j) in V]
    latset = set(lat) | {goal}
    off = [v for c, v in V.items() if c not in latset]
    return (V[goal], max(V.values()), sum(V[c] for c in lat) / len(lat),
            sum(off) / len(off))


def _stays(R, key, p):
    # With 5 actions the robot can stay on s* (12 steps there at the end);
    # with 4 it can only keep returning (10 visits).
    return p.tail >= 12 if _m(R, key) == 5 else p.visits >= 10


def _plan_text(p, R, key, setup):
    return "waits %d, reward %g (unconstrained %g), distance %d, arrival " \
        "%s, %d visits, %d steps at s* at the end" % (
            p.waits, p.reward, _vinf(R, key, setup)[p.start], p.dist,
            "–" if p.arrive is None else p.arrive, p.visits,
            max(p.tail - 1, 0))


def eval2_claims(key):
    out = []
    S = "Sec. V-C"
    out.append(Claim(
        "eval2.%s.L1-constant" % key,
        "At the lowest limit (the paper's L = 26) \"A_k consists of only "
        "five action sequences: the ones executing only one action "
        "throughout the stage\" (here: as many as actions)",
        S + ", Setup 1",
        lambda R: _server_ak(R, key, 0) == [_m(R, key)],
        lambda R: "L₁ = %s: |A_k| = %s" % (_limit(R, key, 0), ", ".join(
            A.fmt_int(x) for x in _server_ak(R, key, 0))),
        "eval2", key, "limits"))
    out.append(Claim(
        "eval2.%s.A_k-predicted" % key,
        "The server's |A_k| at every limit equals the count predicted by "
        "the BDM of every normalized length-12 class",
        S + ", eq. (6)",
        lambda R: all(_server_ak(R, key, li) == [lim["predicted"]]
                      for li, lim in enumerate(R.admissible(key)["limits"])),
        lambda R: "; ".join(
            "L%d: %s of %s" % (li + 1, ", ".join(
                A.fmt_int(x) for x in _server_ak(R, key, li)),
                A.fmt_int(lim["predicted"]))
            for li, lim in enumerate(R.admissible(key)["limits"])),
        "eval2", key, "limits"))
    return out + _corner_claims(key) + _center_claims(key)


def _corner_claims(key):
    S, c = "Sec. V-C", "corner"
    return [
        Claim("eval2.%s.corner.jumps" % key,
              "L = 26: \"the room is divided into squares of length l=12\", "
              "\"discontinuous jumps in the value function\" (none without "
              "constraint)",
              S + ", Setup 1, Fig. 2a",
              lambda R: _stats(R, key, c, 0)["jumps"] > 0 and
              _stats(R, key, c, 3)["jumps"] == 0,
              lambda R: "%d jumps at L₁, %d unconstrained" % (
                  _stats(R, key, c, 0)["jumps"],
                  _stats(R, key, c, 3)["jumps"]),
              "eval2", key, c),
        Claim("eval2.%s.corner.A-no-wait" % key,
              "L = 26: \"The robot starting at A reaches s* without "
              "waiting\"",
              S + ", Setup 1, Fig. 2a",
              lambda R: _plan(R, key, c, 0, "A").waits == 0 and
              _optimal(R, key, c, _plan(R, key, c, 0, "A")),
              lambda R: "A: " + _plan_text(_plan(R, key, c, 0, "A"), R,
                                           key, c),
              "eval2", key, c),
        Claim("eval2.%s.corner.B-waits" % key,
              "L = 26: B \"hits the wall ... This causes waiting at the wall "
              "and thus longer time to reach s*\"",
              S + ", Setup 1, Fig. 2a",
              lambda R: _plan(R, key, c, 0, "B").waits > 0 and
              not _optimal(R, key, c, _plan(R, key, c, 0, "B")),
              lambda R: "B: " + _plan_text(_plan(R, key, c, 0, "B"), R,
                                           key, c),
              "eval2", key, c),
        Claim("eval2.%s.corner.B-closer" % key,
              "\"even though B is actually closer to s* than A\"",
              S + ", Setup 1",
              lambda R: _plan(R, key, c, 0, "B").dist <
              _plan(R, key, c, 0, "A").dist,
              lambda R: "B %d steps, A %d steps from s*" % (
                  _plan(R, key, c, 0, "B").dist,
                  _plan(R, key, c, 0, "A").dist),
              "eval2", key, c),
        Claim("eval2.%s.corner.L2-shrink" % key,
              "L = 28: \"the squares ... are greatly diminished compared to "
              "L=26\"",
              S + ", Setup 1, Fig. 2b",
              lambda R: _stats(R, key, c, 1)["jumps"] <
              _stats(R, key, c, 0)["jumps"],
              lambda R: "L₂ = %s: %d jumps, from %d" % (
                  _limit(R, key, 1), _stats(R, key, c, 1)["jumps"],
                  _stats(R, key, c, 0)["jumps"]),
              "eval2", key, c),
        Claim("eval2.%s.corner.L2-B-no-wait" % key,
              "L = 28: \"a robot starting at B does not wait anymore at the "
              "wall\"",
              S + ", Setup 1, Fig. 2b",
              lambda R: _plan(R, key, c, 1, "B").waits == 0 and
              _optimal(R, key, c, _plan(R, key, c, 1, "B")),
              lambda R: "B: " + _plan_text(_plan(R, key, c, 1, "B"), R,
                                           key, c),
              "eval2", key, c),
        Claim("eval2.%s.corner.L2-near-goal" % key,
              "L = 28: \"the squares are more evident near the goal state\" "
              "(jumps per cell within 24 of s* against elsewhere)",
              S + ", Setup 1, Fig. 2b",
              lambda R: _stats(R, key, c, 1)["jumps"] > 0 and
              _near_density(R, key, c, 1)[0] > _near_density(R, key, c, 1)[1],
              lambda R: "%.3f near, %.3f elsewhere" % _near_density(
                  R, key, c, 1),
              "eval2", key, c),
        Claim("eval2.%s.corner.L3-close" % key,
              "L = 30: the value function is close to the unconstrained one "
              "(checked: under 10% of the cells below it)",
              S + ", Setup 1, Fig. 2c",
              lambda R: _stats(R, key, c, 2)["below"] <
              0.1 * _stats(R, key, c, 2)["cells"],
              lambda R: "%d of %d cells below, mean gap %.3f" % (
                  _stats(R, key, c, 2)["below"],
                  _stats(R, key, c, 2)["cells"],
                  _stats(R, key, c, 2)["gap"]),
              "eval2", key, c),
        Claim("eval2.%s.corner.L3-optimal" % key,
              "L = 28 and 30: the plans from A and B are optimal",
              S + ", Setup 1, Figs. 2b–c",
              lambda R: all(_optimal(R, key, c, _plan(R, key, c, li, w))
                            for w in "AB" for li in (1, 2)),
              lambda R: ", ".join(
                  "%s at L%d: %g" % (w, li + 1,
                                     _plan(R, key, c, li, w).reward)
                  for li in (1, 2) for w in "AB"),
              "eval2", key, c),
    ]


def _center_claims(key):
    S, c = "Sec. V-C", "center"
    return [
        Claim("eval2.%s.center.max-at-goal" % key,
              "L = 26: V_0 has its \"highest value in the middle of the room "
              "at s*\"",
              S + ", Setup 2, Fig. 3a",
              lambda R: _lattice(R, key, c)[0] == _lattice(R, key, c)[1],
              lambda R: "V_0(s*) = %g, maximum %g" % _lattice(R, key, c)[:2],
              "eval2", key, c),
        Claim("eval2.%s.center.lattice" % key,
              "L = 26: \"high values at points being away a multiple of l=12 "
              "from s*\"",
              S + ", Setup 2, Fig. 3a",
              lambda R: _lattice(R, key, c)[2] > _lattice(R, key, c)[3],
              lambda R: "mean V_0 %.1f on the lattice, %.1f elsewhere; %d "
                        "cells with V_0 = 0" % (
                            _lattice(R, key, c)[2:] +
                            (_stats(R, key, c, 0)["zero"],)),
              "eval2", key, c),
        Claim("eval2.%s.center.A-oscillates" % key,
              "L = 26: from A \"the robot can reach but not stay at s*; "
              "instead, the robot oscillates back and forth crossing the s* "
              "multiple times\"",
              S + ", Setup 2, Fig. 3a",
              lambda R: _plan(R, key, c, 0, "A").visits >= 2 and
              _plan(R, key, c, 0, "A").longest <= 2,
              lambda R: "A crosses s* %d times, at most %d step(s) in a row" %
                        (_plan(R, key, c, 0, "A").visits,
                         _plan(R, key, c, 0, "A").longest),
              "eval2", key, c),
        Claim("eval2.%s.center.B-never" % key,
              "L = 26: \"the robot can never reach the goal state ... the "
              "case for the robot starting and staying at B\"",
              S + ", Setup 2, Fig. 3a",
              lambda R: _plan(R, key, c, 0, "B").reward == 0,
              lambda R: "B: reward %g" % _plan(R, key, c, 0, "B").reward,
              "eval2", key, c),
        Claim("eval2.%s.center.L2-A-stays" % key,
              "L = 28: \"A robot starting at A reaches now and stays at s*\" "
              "(4 actions: keeps returning, ≥ 10 visits)",
              S + ", Setup 2, Fig. 3b",
              lambda R: _stays(R, key, _plan(R, key, c, 1, "A")),
              lambda R: "A: " + _plan_text(_plan(R, key, c, 1, "A"), R,
                                           key, c),
              "eval2", key, c),
        Claim("eval2.%s.center.L2-B-reaches" % key,
              "L = 28: \"The robot starting at B also reaches and stays at "
              "s*\"",
              S + ", Setup 2, Fig. 3b",
              lambda R: _plan(R, key, c, 1, "B").arrive is not None and
              _stays(R, key, _plan(R, key, c, 1, "B")),
              lambda R: "B: " + _plan_text(_plan(R, key, c, 1, "B"), R,
                                           key, c),
              "eval2", key, c),
        Claim("eval2.%s.center.L2-B-detour" % key,
              "L = 28: B \"takes a detour to be within the local complexity "
              "limit, reaching the upper wall and then down to s*\" "
              "(checked: arrives later than its distance)",
              S + ", Setup 2, Fig. 3b",
              lambda R: _plan(R, key, c, 1, "B").arrive is not None and
              _plan(R, key, c, 1, "B").arrive > _plan(R, key, c, 1, "B").dist,
              lambda R: "B arrives at step %s, distance %d, %s" % (
                  _plan(R, key, c, 1, "B").arrive,
                  _plan(R, key, c, 1, "B").dist,
                  "via the upper wall" if _plan(R, key, c, 1, "B").miny == 1
                  else "not via the upper wall"),
              "eval2", key, c),
        Claim("eval2.%s.center.L3-fast" % key,
              "L = 30: \"The robots starting at A and B now reaches the goal "
              "fast\" (checked: arrival at the Manhattan distance)",
              S + ", Setup 2, Fig. 3c",
              lambda R: all(_plan(R, key, c, 2, w).arrive ==
                            _plan(R, key, c, 2, w).dist for w in "AB"),
              lambda R: "arrival %s and %s, distances %d and %d" % (
                  _plan(R, key, c, 2, "A").arrive,
                  _plan(R, key, c, 2, "B").arrive,
                  _plan(R, key, c, 2, "A").dist,
                  _plan(R, key, c, 2, "B").dist),
              "eval2", key, c),
    ]


CLAIMS = solve_claims()
for _key, _table, _m_, _label in SETTINGS:
    CLAIMS += eval1_claims(_key)
for _key in SCAP_KEYS:
    CLAIMS += eval2_claims(_key)
