"""Reading `kplan --format jsonl` output.

Every stdout line is one protobuf message printed by protobuf's JSON printer
(preserve_proto_field_names, always_print_primitive_fields): field names are
the proto's snake_case names, every field is present, int64/uint64 values
are JSON strings ("nodes_expanded": "58770"), doubles are numbers except the
non-finite ones ("Infinity", "-Infinity", "NaN"), enums are their names
("STOP_REASON_FOUND_K"), Cells are {"x": 1, "y": 1}.

parse_jsonl() turns the text into a list of dicts, unchanged (that is what
the results file stores); the view classes below read those dicts into
plain Python values (int, float, (x, y) tuples) for claims and render.
"""

import json
import math

NON_FINITE = {"Infinity": math.inf, "-Infinity": -math.inf, "NaN": math.nan}


class FormatError(ValueError):
    """A line of CLI output that is not one JSON object."""


def parse_jsonl(text):
    """The messages of a jsonl stream, in order (blank lines are skipped)."""
    out = []
    for i, line in enumerate(text.splitlines()):
        line = line.strip()
        if not line:
            continue
        try:
            msg = json.loads(line)
        except json.JSONDecodeError as e:
            raise FormatError("line %d is not JSON (%s): %.80s" % (
                i + 1, e, line)) from None
        if not isinstance(msg, dict):
            raise FormatError("line %d is not a JSON object: %.80s" % (
                i + 1, line))
        out.append(msg)
    return out


def to_int(v, default=0):
    """An int32 (number) or int64/uint64 (string) field."""
    if v is None:
        return default
    if isinstance(v, bool):
        raise FormatError("expected an integer, got %r" % (v,))
    if isinstance(v, int):
        return v
    if isinstance(v, str):
        return int(v)
    if isinstance(v, float) and v.is_integer():
        return int(v)
    raise FormatError("expected an integer, got %r" % (v,))


def to_float(v, default=0.0):
    """A double field: a number, or "Infinity", "-Infinity", "NaN"."""
    if v is None:
        return default
    if isinstance(v, bool):
        raise FormatError("expected a number, got %r" % (v,))
    if isinstance(v, (int, float)):
        return float(v)
    if isinstance(v, str):
        if v in NON_FINITE:
            return NON_FINITE[v]
        return float(v)
    raise FormatError("expected a number, got %r" % (v,))


def to_cell(c):
    return (to_int(c.get("x")), to_int(c.get("y")))


def cells_of(lst):
    return [to_cell(c) for c in lst or []]


def stop_name(enum_name):
    """STOP_REASON_FOUND_K -> FOUND_K."""
    p = "STOP_REASON_"
    return enum_name[len(p):] if enum_name.startswith(p) else enum_name


class Grid:
    """A GridWorld as built (the server expands presets)."""

    def __init__(self, msg):
        msg = msg or {}
        self.width = to_int(msg.get("width"))
        self.height = to_int(msg.get("height"))
        self.goals = cells_of(msg.get("goals"))
        self.obstacles = cells_of(msg.get("obstacles"))
        self.start = to_cell(msg["start"]) if msg.get("start") else None
        self.horizon = to_int(msg.get("horizon"))
        self.actions = msg.get("actions", "")

    @property
    def goal(self):
        return self.goals[0] if self.goals else None


class Solution:
    """One Solution message (cops, plan)."""

    def __init__(self, msg, action_names=()):
        self.rank = to_int(msg.get("rank"))
        self.actions = [to_int(a) for a in msg.get("actions", [])]
        names = list(msg.get("action_names") or [])
        if not names and action_names:
            names = [action_names[a] if 0 <= a < len(action_names) else str(a)
                     for a in self.actions]
        self.action_names = names
        self.digits = msg.get("digits", "")
        self.states = [to_int(s) for s in msg.get("states", [])]
        self.cells = cells_of(msg.get("cells"))
        self.reward = to_float(msg.get("reward"))
        self.complexity = to_float(msg.get("complexity"))
        self.objective = to_float(msg.get("objective"))
        self.nodes_expanded = to_int(msg.get("nodes_expanded"))
        self.elapsed_seconds = to_float(msg.get("elapsed_seconds"))


class Summary:
    """The Summary message that ends a cops/plan stream."""

    def __init__(self, msg):
        prog = msg.get("progress") or {}
        self.stop_reason = stop_name(msg.get("stop_reason", ""))
        self.nodes_expanded = to_int(prog.get("nodes_expanded"))
        self.solutions = to_int(prog.get("solutions"))
        self.elapsed_seconds = to_float(prog.get("elapsed_seconds"))
        self.memory_bytes = to_int(prog.get("memory_bytes"))
        self.optimal_reward = to_float(msg.get("optimal_reward"))
        self.start_state = to_int(msg.get("start_state"))
        self.start_cell = to_cell(msg["start_cell"]) \
            if msg.get("start_cell") else None
        self.bytes_per_node = to_int(msg.get("bytes_per_node"))
        self.grid = Grid(msg.get("grid"))
        self.action_names = list(msg.get("action_names") or [])


class SearchRun:
    """A cops or plan stream: {"solution"}, {"progress"}, {"summary"} lines."""

    def __init__(self, messages):
        self.summary = None
        raw = []
        self.progress = []
        for m in messages:
            if "solution" in m:
                raw.append(m["solution"])
            elif "summary" in m:
                self.summary = Summary(m["summary"])
            elif "progress" in m:
                self.progress.append(m["progress"])
            else:
                raise FormatError("not a CopsResponse/PlanResponse: %s" %
                                  sorted(m))
        names = self.summary.action_names if self.summary else []
        self.solutions = [Solution(s, names) for s in raw]


class ScapPlan:
    def __init__(self, msg, action_names=()):
        self.start_state = to_int(msg.get("start_state"))
        self.feasible = bool(msg.get("feasible"))
        self.actions = [to_int(a) for a in msg.get("actions", [])]
        names = list(msg.get("action_names") or [])
        if not names and action_names:
            names = [action_names[a] if 0 <= a < len(action_names) else str(a)
                     for a in self.actions]
        self.action_names = names
        self.digits = msg.get("digits", "")
        self.cells = cells_of(msg.get("cells"))
        self.reward = to_float(msg.get("reward"))
        self.stage_complexity = [to_float(k)
                                 for k in msg.get("stage_complexity", [])]
        self.objective = to_float(msg.get("objective"))
        self.start_cell = to_cell(msg["start_cell"]) \
            if msg.get("start_cell") else None


class ScapRun:
    """A scap stream: {"progress"} lines, then one {"result"}."""

    def __init__(self, messages):
        result = None
        self.progress = []
        for m in messages:
            if "result" in m:
                result = m["result"]
            elif "progress" in m:
                self.progress.append(m["progress"])
            else:
                raise FormatError("not a ScapResponse: %s" % sorted(m))
        if result is None:
            raise FormatError("scap output has no result message")
        self.action_names = list(result.get("action_names") or [])
        self.plans = [ScapPlan(p, self.action_names)
                      for p in result.get("plans", [])]
        self.admissible = [to_int(n)
                           for n in result.get("admissible_sequences", [])]
        self.stage_lengths = [to_int(n)
                              for n in result.get("stage_lengths", [])]
        self.elapsed_seconds = to_float(result.get("elapsed_seconds"))
        self.grid = Grid(result.get("grid"))
        values = [to_float(v) for v in result.get("values", [])]
        cells = cells_of(result.get("state_cells"))
        if values and len(cells) != len(values):
            raise FormatError("scap result: %d values but %d state_cells" % (
                len(values), len(cells)))
        # V_0 by cell: the server says which cell each state is.
        self.values = dict(zip(cells, values))


class SolveRun:
    """One SolveOptimalResponse."""

    def __init__(self, messages):
        if len(messages) != 1:
            raise FormatError("solve prints one message, got %d" %
                              len(messages))
        m = messages[0]
        self.value = to_float(m.get("value"))
        self.start_state = to_int(m.get("start_state"))
        self.optimal_sequences = to_int(m.get("optimal_sequences"))
        self.optimal_sequences_log2 = to_float(m.get("optimal_sequences_log2"))
        self.grid = Grid(m.get("grid"))
        self.start_cell = to_cell(m["start_cell"]) \
            if m.get("start_cell") else None
        values = [to_float(v) for v in m.get("values", [])]
        cells = cells_of(m.get("state_cells"))
        self.values = dict(zip(cells, values))

    @property
    def count(self):
        """Optimal sequences (exact below the 2^64 - 1 saturation)."""
        if self.optimal_sequences < 2 ** 64 - 1:
            return self.optimal_sequences
        return 2.0 ** self.optimal_sequences_log2


def complexity_value(msg):
    """The estimate in one `kplan complexity` line (one wrapper message per
    sequence, proto/kplan/v1/cli.proto): its ComplexityResult's value."""
    for key in ("result", "estimate", "complexity"):
        sub = msg.get(key)
        if isinstance(sub, dict) and "value" in sub:
            return to_float(sub["value"])
    if "value" in msg:
        return to_float(msg["value"])
    raise FormatError("no complexity value in %s" % sorted(msg))


class TableInfo:
    def __init__(self, msg):
        self.name = msg.get("name", "")
        self.alphabet = to_int(msg.get("alphabet"))
        self.max_length = to_int(msg.get("max_length"))
        self.rows = to_int(msg.get("rows"))
        p = msg.get("provenance") or {}
        self.method = p.get("method", "")
        self.states = to_int(p.get("states"))
        self.symbols = to_int(p.get("symbols"))
        self.samples = to_int(p.get("samples"))
        self.step_limit = to_int(p.get("step_limit"))
        self.source = p.get("source", "")

    @property
    def provenance(self):
        text = self.method or "unknown"
        if self.states:
            text += " (%d,%d) machines" % (self.states, self.symbols)
        if self.samples:
            text += ", %d run" % self.samples
        if self.step_limit:
            text += ", step limit %d" % self.step_limit
        return text


def tables_of(messages):
    """The tables of `kplan tables` (one ListTablesResponse), by name."""
    out = {}
    for m in messages:
        for t in m.get("tables", []):
            info = TableInfo(t)
            out[info.name] = info
    return out
