"""A small Python client of kplan.v1.Planner.

Needs the Debian packages python3-grpcio and python3-protobuf (use the
system interpreter, /usr/bin/python3) and stubs generated from proto/ with
protoc and grpc_python_plugin into a directory on sys.path (PYTHONPATH); see
README.md. The stubs are imported as the package ``kplan.v1``.

    with PlannerClient("127.0.0.1:50051") as client:
        request = cops_request(eval1_room(10, actions=4), "ctm-b4-d12", k=5)
        stream = client.cops(request)
        for kind, event in stream:      # "solution", "progress", "summary"
            ...
        stream.cancel()                 # from any thread, at any time

A stream that stops on its node or memory budget ends normally (status OK):
the loop ends after the summary, whose stop_reason says which budget
(stopped_on_budget(summary) is true); the solutions sent are valid. Action
names come once, in summary.action_names (index = action), unless the
request sets include_action_names (cops_request(..., include_action_names=
True)), which repeats them in every solution.

Over TLS (a server started with --tls_cert_file), give the CA that signed
its certificate, and for mutual TLS the client's certificate and key:

    PlannerClient("kplan.example.org:50051", ca_file="ca.crt")
    PlannerClient("10.0.0.5:50051", ca_file="ca.crt",
                  cert_file="client.crt", key_file="client.key",
                  server_name="kplan.example.org")

A PlannerClient owns one channel; it may be shared by threads (gRPC
channels and stubs are thread-safe). A CopsStream is read by one thread;
cancel() may be called from any thread.
"""

import grpc

try:
    from kplan.v1 import automaton_pb2
    from kplan.v1 import complexity_pb2
    from kplan.v1 import planner_pb2
    from kplan.v1 import planner_pb2_grpc
    from kplan.v1 import planning_pb2
except ImportError as e:  # pragma: no cover - a set-up error, not a bug
    raise ImportError(
        "kplan_client: the generated stubs (package kplan.v1) are not on "
        "PYTHONPATH; generate them with protoc and grpc_python_plugin as "
        "client/python/README.md shows (%s)" % e) from e

__all__ = [
    "PlannerClient", "make_channel", "CopsStream", "eval1_room", "cops_request",
    "pick_table", "stopped_on_budget", "automaton_pb2", "complexity_pb2", "planner_pb2",
    "planning_pb2",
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


def eval1_room(size=10, actions=4):
    """The paper's evaluation-1 room: size x size, start (1,1), goal
    (size,size), horizon 2(size-1)-1, with 4, 5, 8 or 9 moves."""
    if actions not in _ACTION_SETS:
        raise ValueError("actions must be one of 4, 5, 8, 9, got %r" % actions)
    return automaton_pb2.Automaton(grid=automaton_pb2.GridWorld(
        preset=automaton_pb2.GRID_PRESET_EVAL1, size=size,
        actions=_ACTION_SETS[actions]))


def cops_request(automaton, table, k=10, mode="paper",
                 progress_interval_ms=None, max_nodes=None,
                 max_memory_bytes=None, include_action_names=False):
    """A CopsRequest for the k simplest optimal sequences under BDM with the
    named CTM table (the server's defaults: recursive partition, block 12,
    min length 2). mode is "paper" (Algorithm 1) or "exact". max_nodes and
    max_memory_bytes bound the search (unset: the server's caps); a search
    that reaches one stops there and the stream still ends normally.
    include_action_names repeats the action names in every solution (they
    are in the summary once)."""
    if mode not in _COPS_MODES:
        raise ValueError("mode must be paper or exact, got %r" % mode)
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
    return summary.stop_reason in (planning_pb2.STOP_REASON_NODE_LIMIT,
                                   planning_pb2.STOP_REASON_MEMORY_LIMIT)


def pick_table(tables, alphabet, preferred=None):
    """The name of a table with the given alphabet from a list of TableInfo:
    `preferred` if it is one of them, else the first by name; None if there
    is none."""
    names = sorted(t.name for t in tables if t.alphabet == alphabet)
    if preferred in names:
        return preferred
    return names[0] if names else None


class CopsStream:
    """The events of one Cops call, as (kind, message) pairs: ("solution",
    Solution), ("progress", Progress) and, last, ("summary", Summary).
    Iterating raises grpc.RpcError when the call fails (e.g.
    INVALID_ARGUMENT, RESOURCE_EXHAUSTED when the server refuses the search,
    DEADLINE_EXCEEDED, or CANCELLED after cancel()). A search that stops on
    its node or memory budget is not a failure: iteration ends after the
    summary (see stopped_on_budget)."""

    def __init__(self, call):
        self._call = call

    def __iter__(self):
        for response in self._call:
            kind = response.WhichOneof("event")
            yield kind, getattr(response, kind)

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
                 server_name=None, options=()):
    """A channel to `address`: plaintext when no TLS argument is given,
    else TLS verifying the server with the PEM CA certificates in `ca_file`
    (None: the system's roots), presenting `cert_file` and `key_file` (PEM)
    to a server that requires client certificates, and checking the
    server's certificate against `server_name` instead of the host of
    `address` when it is set."""
    options = list(options)
    if ca_file is None and cert_file is None and key_file is None \
            and server_name is None:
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


class PlannerClient:
    """One channel to a kplan-server at `address` ("host:port"), plaintext
    or, with the TLS arguments of make_channel, TLS."""

    def __init__(self, address, channel=None, ca_file=None, cert_file=None,
                 key_file=None, server_name=None):
        self.address = address
        self._channel = channel or make_channel(
            address, ca_file=ca_file, cert_file=cert_file, key_file=key_file,
            server_name=server_name)
        self.stub = planner_pb2_grpc.PlannerStub(self._channel)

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
        return list(self.stub.ListTables(
            complexity_pb2.ListTablesRequest(), timeout=timeout).tables)

    def server_info(self, timeout=10.0):
        return self.stub.GetServerInfo(planner_pb2.GetServerInfoRequest(),
                                       timeout=timeout)

    def cops(self, request, timeout=None):
        """Starts a Cops call; `timeout` (seconds) is its deadline."""
        return CopsStream(self.stub.Cops(request, timeout=timeout))
