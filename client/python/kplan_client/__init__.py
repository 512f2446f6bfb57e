"""Python caller of kplan.v1.Planner.

Install the package (it generates the kplan.v1 gRPC and protobuf modules
from the API's .proto files as it builds; see README.md), then:

    import kplan_client

    with kplan_client.connect("127.0.0.1:50051") as client:
        stream = client.cops(automaton=kplan_client.eval1_room(10, actions=4),
                             table="kplan-b4-d12", k=5, timeout=60)
        for event in stream:            # event.kind: "solution", "progress",
            ...                         # "summary" (last); event.message
        stream.cancel()                 # from any thread, at any time

A stream that stops on its node or memory budget ends normally (status OK):
the loop ends after the summary, whose stop_reason says which budget
(stopped_on_budget(summary), or stream.stopped_on_budget() once the loop
has ended, is true); the solutions sent are valid. Action names come once,
in summary.action_names (index = action), unless the request sets
include_action_names, which repeats them in every solution.

Over TLS (a server started with --tls_cert_file), give the CA that signed
its certificate, and for mutual TLS the client's certificate and key:

    connect("kplan.example.org:50051", tls=True)          # the system's CAs
    connect("kplan.example.org:50051", ca_file="ca.crt")
    connect("10.0.0.5:50051", ca_file="ca.crt", cert_file="client.crt",
            key_file="client.key", server_name="kplan.example.org")

A PlannerClient owns one channel; it may be shared by threads (gRPC
channels and stubs are thread-safe). A CopsStream is read by one thread;
cancel() may be called from any thread.

The generated modules are the package kplan.v1 (kplan.v1.planning_pb2,
kplan.v1.planner_pb2_grpc, ...), installed beside this one; the ones this
module uses are re-exported (kplan_client.planning_pb2, ...).
"""

import collections

import grpc
from google.protobuf import json_format

try:
    from kplan.v1 import automaton_pb2
    from kplan.v1 import complexity_pb2
    from kplan.v1 import planner_pb2
    from kplan.v1 import planner_pb2_grpc
    from kplan.v1 import planning_pb2
except ImportError as e:  # pragma: no cover - a set-up error, not a bug
    raise ImportError(
        "kplan_client: the generated modules (package kplan.v1) are missing; "
        "install the package (pip install client/python, which runs protoc) "
        "instead of importing its source folder (%s)" % e) from e

__version__ = "0.1.0"

__all__ = [
    "connect", "PlannerClient", "make_channel", "CopsStream", "Event",
    "eval1_room", "map_world", "cops_request", "pick_table", "stopped_on_budget",
    "BUDGET_STOPS", "automaton_pb2", "complexity_pb2", "planner_pb2",
    "planner_pb2_grpc", "planning_pb2",
]

# Number of moves -> GridActionSet (symbol order as in automaton.proto).
_ACTION_SETS = {
    4: automaton_pb2.GRID_ACTION_SET_FOUR,
    5: automaton_pb2.GRID_ACTION_SET_FIVE,
    8: automaton_pb2.GRID_ACTION_SET_EIGHT,
    9: automaton_pb2.GRID_ACTION_SET_NINE,
}

_COPS_MODES = {
    "paper": planning_pb2.COPS_MODE_PAPER,
    "exact": planning_pb2.COPS_MODE_EXACT,
}

# The stop reasons of a search that ended on its budget, not on an error:
# its stream ends with status OK.
BUDGET_STOPS = frozenset((planning_pb2.STOP_REASON_NODE_LIMIT,
                          planning_pb2.STOP_REASON_MEMORY_LIMIT))


def eval1_room(size=10, actions=4):
    """The paper's evaluation-1 room: size x size, start (1,1), goal
    (size,size), horizon 2(size-1)-1, with 4, 5, 8 or 9 moves."""
    if actions not in _ACTION_SETS:
        raise ValueError("actions must be one of 4, 5, 8, 9, got %r" % actions)
    return automaton_pb2.Automaton(grid=automaton_pb2.GridWorld(
        preset=automaton_pb2.GRID_PRESET_EVAL1, size=size,
        actions=_ACTION_SETS[actions]))


def map_world(map_text, start, goal, actions=4, horizon=None):
    """A grid world on a MovingAI map: map_text is the content of a .map
    file, start and goal are (x, y) cells, 1-based from the top-left
    (x = column; a .scen file's 0-based coordinates plus 1). Without a
    horizon the server uses a shortest path's length, so the optimal
    sequences are exactly the shortest paths (docs/maps.md)."""
    if actions not in _ACTION_SETS:
        raise ValueError("actions must be one of 4, 5, 8, 9, got %r" % actions)
    grid = automaton_pb2.GridWorld(
        map=map_text, actions=_ACTION_SETS[actions],
        start=automaton_pb2.Cell(x=start[0], y=start[1]),
        goals=[automaton_pb2.Cell(x=goal[0], y=goal[1])])
    if horizon is not None:
        grid.horizon = horizon
    return automaton_pb2.Automaton(grid=grid)


def cops_request(automaton, table, k=10, mode="paper",
                 progress_interval_ms=None, max_nodes=None,
                 max_memory_bytes=None, include_action_names=False):
    """A CopsRequest for the k simplest optimal sequences under BDM with the
    named CTM table (the server's defaults: recursive partition, block 12,
    min length 2). mode is "paper" (Algorithm 1) or "exact". max_nodes and
    max_memory_bytes bound the search (unset: the server's caps); a search
    that reaches one stops there and the stream still ends normally.
    include_action_names repeats the action names in every solution (they
    are in the summary once). `automaton` is an Automaton message or a dict
    in the protobuf JSON mapping."""
    if mode not in _COPS_MODES:
        raise ValueError("mode must be paper or exact, got %r" % mode)
    if isinstance(automaton, dict):
        automaton = json_format.ParseDict(automaton, automaton_pb2.Automaton())
    budget = planning_pb2.SearchBudget(max_results=k)
    if max_nodes is not None:
        budget.max_nodes = max_nodes
    if max_memory_bytes is not None:
        budget.max_memory_bytes = max_memory_bytes
    request = planning_pb2.CopsRequest(
        automaton=automaton,
        estimator=complexity_pb2.Estimator(
            kind=complexity_pb2.ESTIMATOR_KIND_BDM, table=table),
        mode=_COPS_MODES[mode],
        budget=budget,
        include_action_names=include_action_names)
    if progress_interval_ms is not None:
        request.progress_interval_ms = progress_interval_ms
    return request


def stopped_on_budget(summary):
    """True if the search behind this Summary stopped at its node or memory
    budget: its solutions are valid, but more may exist."""
    return summary.stop_reason in BUDGET_STOPS


def pick_table(tables, alphabet, preferred=None):
    """The name of a table with the given alphabet from a list of TableInfo:
    `preferred` if it is one of them, else the first by name; None if there
    is none."""
    names = sorted(t.name for t in tables if t.alphabet == alphabet)
    if preferred in names:
        return preferred
    return names[0] if names else None


# One event of a search stream: kind is the name of the response's oneof
# ("solution", "progress", "summary"), message the Solution, Progress or
# Summary. A tuple, so `for kind, message in stream` works too.
Event = collections.namedtuple("Event", ["kind", "message"])


class CopsStream:
    """The events of one Cops call, as Event(kind, message) pairs:
    ("solution", Solution), ("progress", Progress) and, last, ("summary",
    Summary). Iterating raises grpc.RpcError when the call fails (e.g.
    INVALID_ARGUMENT, RESOURCE_EXHAUSTED when the server refuses the search,
    DEADLINE_EXCEEDED, or CANCELLED after cancel()). A search that stops on
    its node or memory budget is not a failure: iteration ends after the
    summary (see stopped_on_budget)."""

    def __init__(self, call):
        self._call = call
        self.summary = None  # the Summary, once it has arrived

    def __iter__(self):
        for response in self._call:
            kind = response.WhichOneof("event")
            message = getattr(response, kind)
            if kind == "summary":
                self.summary = message
            yield Event(kind, message)

    def solutions(self):
        """Reads the stream to its end; the Solutions, in order (the
        summary is in self.summary afterwards)."""
        return [m for kind, m in self if kind == "solution"]

    def stopped_on_budget(self):
        """True once the summary has arrived and says the search stopped at
        its node or memory budget."""
        return self.summary is not None and stopped_on_budget(self.summary)

    def cancel(self):
        """Cancels the call; the server stops the search."""
        self._call.cancel()

    def code(self):
        """The call's status code once it has ended."""
        return self._call.code()


def _read(path):
    with open(path, "rb") as f:
        return f.read()


def make_channel(address, ca_file=None, cert_file=None, key_file=None,
                 server_name=None, options=(), tls=None):
    """A channel to `address`: plaintext when no TLS argument is given,
    else TLS verifying the server with the PEM CA certificates in `ca_file`
    (None: the system's roots), presenting `cert_file` and `key_file` (PEM)
    to a server that requires client certificates, and checking the
    server's certificate against `server_name` instead of the host of
    `address` when it is set. tls=True asks for TLS with none of them (the
    system's roots); tls=False insists on plaintext."""
    options = list(options)
    tls_args = (ca_file, cert_file, key_file, server_name)
    wants_tls = any(a is not None for a in tls_args)
    if tls is False and wants_tls:
        raise ValueError("tls=False with TLS files or a server name")
    if not wants_tls and not tls:
        return grpc.insecure_channel(address, options=options)
    if (cert_file is None) != (key_file is None):
        raise ValueError("cert_file and key_file go together")
    credentials = grpc.ssl_channel_credentials(
        root_certificates=_read(ca_file) if ca_file else None,
        private_key=_read(key_file) if key_file else None,
        certificate_chain=_read(cert_file) if cert_file else None)
    if server_name:
        options.append(("grpc.ssl_target_name_override", server_name))
    return grpc.secure_channel(address, credentials, options=options)


def connect(address, tls=None, ca_file=None, cert_file=None, key_file=None,
            server_name=None, options=(), wait_ready=None):
    """A PlannerClient for the kplan-server at `address` ("host:port"):
    plaintext, or TLS when tls=True or any of the TLS arguments of
    make_channel is given. wait_ready=SECONDS blocks until the channel is
    connected (grpc.FutureTimeoutError after that long)."""
    client = PlannerClient(address, channel=make_channel(
        address, ca_file=ca_file, cert_file=cert_file, key_file=key_file,
        server_name=server_name, options=options, tls=tls))
    if wait_ready is not None:
        try:
            client.wait_ready(timeout=wait_ready)
        except BaseException:
            client.close()
            raise
    return client


class PlannerClient:
    """One channel to a kplan-server at `address` ("host:port"), plaintext
    or, with the TLS arguments of make_channel, TLS. `stub` is the plain
    PlannerStub, for the RPCs without a method here (SolveOptimal, Scap,
    Plan)."""

    def __init__(self, address, channel=None, ca_file=None, cert_file=None,
                 key_file=None, server_name=None, tls=None):
        self.address = address
        self._channel = channel or make_channel(
            address, ca_file=ca_file, cert_file=cert_file, key_file=key_file,
            server_name=server_name, tls=tls)
        self.stub = planner_pb2_grpc.PlannerStub(self._channel)

    @property
    def channel(self):
        return self._channel

    def close(self):
        self._channel.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def wait_ready(self, timeout=10.0):
        """Blocks until the channel is connected (raises
        grpc.FutureTimeoutError after `timeout` seconds)."""
        grpc.channel_ready_future(self._channel).result(timeout=timeout)

    def list_tables(self, timeout=10.0):
        """The server's CTM tables (TableInfo: name, alphabet, ...)."""
        return list(self.stub.ListTables(
            complexity_pb2.ListTablesRequest(), timeout=timeout).tables)

    def server_info(self, timeout=10.0):
        return self.stub.GetServerInfo(planner_pb2.GetServerInfoRequest(),
                                       timeout=timeout)

    def estimate_complexity(self, sequences, table, timeout=10.0):
        """The BDM complexity of each digit string in `sequences` under the
        named table: a list of ComplexityResult (`.value`, in bits)."""
        request = complexity_pb2.EstimateComplexityRequest(
            estimator=complexity_pb2.Estimator(
                kind=complexity_pb2.ESTIMATOR_KIND_BDM, table=table),
            sequences=list(sequences))
        return list(self.stub.EstimateComplexity(
            request, timeout=timeout).results)

    def cops(self, request=None, timeout=None, **kwargs):
        """Starts a Cops call and returns its CopsStream; `timeout`
        (seconds) is its deadline. `request` is a CopsRequest, or a dict in
        the protobuf JSON mapping ({"automaton": ..., "estimator": ...});
        without it, the keyword arguments of cops_request build one:
        client.cops(automaton=eval1_room(10), table="kplan-b4-d12", k=5)."""
        if request is None:
            request = cops_request(**kwargs)
        elif kwargs:
            raise TypeError("cops() takes a request or the arguments of "
                            "cops_request, not both")
        elif isinstance(request, dict):
            request = json_format.ParseDict(request,
                                            planning_pb2.CopsRequest())
        return CopsStream(self.stub.Cops(request, timeout=timeout))
