"""The results file, read; and what claims and render both derive from it.

Nothing here knows how the server numbers states: cells come from the
messages (Solution.cells, ScapPlan.cells, ScapResult.state_cells, the grid
as built), and neighbourhoods are taken between cells.
"""

import json
import math

from . import messages as M
from .paper import STAGE

LETTER = {"right": "R", "down": "D", "left": "L", "up": "U", "stay": "S",
          "down-right": "d", "down-left": "l", "up-left": "u", "up-right": "r"}
RESULTS_FORMAT = "kplan-reproduce-results/1"


class Missing(LookupError):
    """The results lack what a claim or a section needs."""


# ------------------------------------------------------------- formatting --

TIMER = "⏱"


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


def rng(a, b):
    return "%d" % a if a == b else "%d–%d" % (a, b)


def fmt_limit(lim):
    return "∞" if lim == "inf" else lim


# -------------------------------------------------------------- sequences --

def letters(names):
    return "".join(LETTER.get(a, "?") for a in names)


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
        if out and out[-1][2] == s.complexity:
            out[-1][1] = s.rank
        else:
            out.append([s.rank, s.rank, s.complexity, s])
    return out


def drops(sols):
    """Groups whose K is below that of an earlier group: [(group, before)]."""
    out, run_max, at = [], -math.inf, None
    for g in groups_of(sols):
        if g[2] < run_max:
            out.append((g, at))
        if g[2] > run_max:
            run_max, at = g[2], g
    return out


# ------------------------------------------------------------ SCAP limits --

def pick_limit(levels, i):
    """The shortest decimal limit admitting levels[:i+1] and no more."""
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


def choose_limits(levels, m):
    """L1..L4 from the cumulative |A_k| levels [(K, count)]: L1 the lowest
    class, L2 ~ 10^3, L3 ~ 10^5 admitted sequences, L4 = infinity."""
    roles = [("L = 26", "only the %d constant sequences" % m, 0)]
    for target, role in ((1e3, "L = 28"), (1e5, "L = 30")):
        j = min(range(len(levels)), key=lambda k: (
            abs(math.log10(levels[k][1]) - math.log10(target)), k))
        roles.append((role, "≈ %s" % fmt_sci(target), j))
    out = [dict(role=role, want=want, limit=pick_limit(levels, j),
                predicted=levels[j][1]) for role, want, j in roles]
    out.append(dict(role="L = ∞", want="all %s" % fmt_sci(m ** STAGE),
                    limit="inf", predicted=m ** STAGE))
    return out


def normalized_classes(m, length=STAGE):
    """Normalized strings (first occurrences in order 0, 1, ...) of `length`
    over m symbols; one stands for m!/(m-d)! strings with d symbols."""
    level = [("", -1)]
    for _ in range(length):
        level = [(s + str(c), max(mx, c)) for s, mx in level
                 for c in range(min(mx + 2, m))]
    return [s for s, _ in level]


def class_levels(classes, values, m):
    """Cumulative admitted sequences per distinct K: [(K, count)]."""
    counts = {}
    for s, k in zip(classes, values):
        counts[k] = counts.get(k, 0) + math.perm(m, len(set(s)))
    levels, cum = [], 0
    for k in sorted(counts):
        cum += counts[k]
        levels.append((k, cum))
    return levels


# ------------------------------------------------------------ SCAP plans --

class PlanStats:
    """What the report says about one SCAP plan, from its cells."""

    def __init__(self, plan, goal):
        cells = plan.cells
        self.plan = plan
        self.start = plan.start_cell or (cells[0] if cells else None)
        self.cells = cells
        self.reward = plan.reward
        self.feasible = plan.feasible
        self.digits = plan.digits
        self.letters = letters(plan.action_names)
        self.stagek = plan.stage_complexity
        self.arrive = next((t for t, c in enumerate(cells) if c == goal), None)
        self.waits = sum(1 for t in range(len(cells) - 1)
                         if cells[t + 1] == cells[t] and cells[t] != goal and
                         (self.arrive is None or t < self.arrive))
        self.visits = sum(1 for c in cells[1:] if c == goal)
        longest = cur = 0
        for c in cells:
            cur = cur + 1 if c == goal else 0
            longest = max(longest, cur)
        self.longest = longest
        tail = 0
        for c in reversed(cells):
            if c != goal:
                break
            tail += 1
        self.tail = tail
        self.miny = min(c[1] for c in cells) if cells else None
        self.dist = (abs(self.start[0] - goal[0]) +
                     abs(self.start[1] - goal[1])) if self.start else None

    def stages(self):
        return {self.letters[i:i + STAGE]
                for i in range(0, len(self.letters), STAGE)}


def vstats(V, Vinf, goal, near_radius=24):
    """Jumps (neighbouring cells whose V_0 differs by >= 2), those within
    near_radius of the goal, cells below the unconstrained V_0, the mean gap
    and cells with V_0 = 0. V and Vinf map cells to values."""
    jumps = near = 0
    for (x, y), v in V.items():
        for nb in ((x + 1, y), (x, y + 1)):
            if nb in V and abs(v - V[nb]) >= 2 - 1e-9:
                jumps += 1
                if max(abs(x - goal[0]), abs(y - goal[1])) <= near_radius:
                    near += 1
    below = sum(1 for c, v in V.items() if v < Vinf[c] - 1e-9)
    gap = sum(Vinf[c] - v for c, v in V.items()) / len(V)
    zero = sum(1 for v in V.values() if v <= 1e-9)
    nearcells = sum(1 for (x, y) in V
                    if max(abs(x - goal[0]), abs(y - goal[1])) <= near_radius)
    return dict(jumps=jumps, near=near, below=below, gap=gap, zero=zero,
                cells=len(V), nearcells=nearcells)


# ---------------------------------------------------------------- results --

class Results:
    """The results file, with parsed views of its runs."""

    def __init__(self, data):
        if data.get("format") != RESULTS_FORMAT:
            raise ValueError("not a results file of format %s" %
                             RESULTS_FORMAT)
        self.data = data
        self.runs = {r["id"]: r for r in data.get("runs", [])}
        self._cache = {}

    @classmethod
    def load(cls, path):
        with open(path) as f:
            return cls(json.load(f))

    @property
    def settings(self):
        return self.data.get("settings", [])

    def setting(self, key):
        for s in self.settings:
            if s["key"] == key:
                return s
        raise Missing("setting %s" % key)

    @property
    def scap_settings(self):
        return [self.setting(k) for k in self.data.get("scap_settings", [])]

    def run(self, rid):
        r = self.runs.get(rid)
        if r is None:
            raise Missing("run %s" % rid)
        return r

    def _view(self, rid, cls):
        if rid not in self._cache:
            r = self.run(rid)
            if not r.get("messages"):
                raise Missing("run %s produced no output (%s)" % (
                    rid, r.get("error") or "exit %s" % r.get("exit_code")))
            self._cache[rid] = cls(r["messages"])
        return self._cache[rid]

    def search(self, rid):
        return self._view(rid, M.SearchRun)

    def scap(self, rid):
        return self._view(rid, M.ScapRun)

    def solve(self, rid):
        return self._view(rid, M.SolveRun)

    def tables(self):
        return M.tables_of(self.run("tables")["messages"])

    # Evaluation 1 ------------------------------------------------------
    def cops(self, key, mode, n):
        run = self.search("eval1-%s-%s-n%d" % (key, mode, n))
        return run.solutions

    def cops_run(self, key, mode, n):
        return self.search("eval1-%s-%s-n%d" % (key, mode, n))

    # Evaluation 2 ------------------------------------------------------
    def admissible(self, key):
        a = self.data.get("admissible", {}).get(key)
        if a is None:
            raise Missing("admissible sets of %s" % key)
        return a

    def hard(self, key, setup, li):
        return self.scap("eval2-%s-%s-L%d" % (key, setup, li + 1))

    def hard_plans(self, key, setup, li):
        run = self.hard(key, setup, li)
        goal = run.grid.goal
        return [PlanStats(p, goal) for p in run.plans]

    def soft(self, key, setup, bi):
        return self.scap("eval2-soft-%s-%s-b%d" % (key, setup, bi + 1))

    def setup_stats(self, key, setup):
        """vstats of L1..L4 against L4 (unconstrained)."""
        ck = ("stats", key, setup)
        if ck not in self._cache:
            runs = [self.hard(key, setup, li) for li in range(4)]
            Vinf = runs[3].values
            goal = runs[3].grid.goal
            self._cache[ck] = [vstats(r.values, Vinf, goal) for r in runs]
        return self._cache[ck]
