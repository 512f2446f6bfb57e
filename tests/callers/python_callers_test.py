"""The Python caller (client/python), installed as a package, against a real
kplan-server.

    /usr/bin/python3 python_callers_test.py --server=BIN \\
        --client=client/python --proto=proto --project_ctm=data/ctm \\
        --shared=../shared

First it installs the package the way its README says, into a fresh
virtual environment in a temp dir that sees the system's packages
(python3-grpcio, python3-protobuf, python3-setuptools): `python3 -m venv
--system-site-packages --without-pip ENV`, then `ENV/bin/python -m pip install
--no-build-isolation --no-index CHECKOUT/client/python`, where CHECKOUT is a
private copy of client/python and proto/ (so that the build, which writes
build/ and *.egg-info beside setup.py, leaves the source tree alone and two
runs do not meet there). The build step runs protoc with grpc_python_plugin
($PROTOC, $GRPC_PYTHON_PLUGIN or PATH). Then it runs itself again with that
environment's python (--installed), which imports kplan_client and kplan.v1
from the installed package only.

There it checks the package (installed, not imported from the source; a
module for every .proto with every message; an sdist that carries the
protos and builds a wheel; a clear error without them), starts kplan-server
on a free loopback port (--port=0; the port is read from its "listening on"
line) with the first CTM directory that has an alphabet-4 table: the
project's tables, else the published ones in $KPLAN_SHARED_DIR/ctm (default
--shared). Without either it exits 77 (skipped). Then it streams COPS on the
paper's small room and checks the events, errors and cancellation, and runs
the installed example (python -m kplan_client.cops_example and the
kplan-cops-example script).

The TLS cases make a CA, a server certificate (SAN localhost, 127.0.0.1)
and a client certificate with the openssl command in a temp dir, start a
server of their own with --tls_cert_file/--tls_key_file (and
--tls_client_ca_file for mutual TLS) and no tables, and check who gets an
answer. They are skipped when openssl is not on PATH.
"""

import argparse
import glob
import importlib
import math
import os
import re
import select
import shutil
import subprocess
import sys
import tarfile
import tempfile
import time
import unittest
import zipfile

SKIP = 77
ARGS = None
SERVER = None  # the ServerProcess all tests share
TABLE = None   # the alphabet-4 table it serves


class ServerProcess:
    """kplan-server on 127.0.0.1 with a free port; logs to a temp file."""

    def __init__(self, binary, ctm_dir, flags=()):
        self.log = tempfile.NamedTemporaryFile(
            mode="w+", prefix="kplan-server-", suffix=".log", delete=False)
        self.proc = subprocess.Popen(
            [binary, "--host=127.0.0.1", "--port=0", "--ctm_dir=" + ctm_dir,
             "--log_level=info", "--drain_seconds=1"]
            + extra_flags(binary, ctm_dir) + list(flags),
            stdout=subprocess.PIPE, stderr=self.log)
        # The server prints "kplan-server listening on HOST:PORT" once it
        # serves (tables are loaded before that); other lines may precede it.
        # Read the pipe unbuffered, so that select() sees every byte.
        fd = self.proc.stdout.fileno()
        deadline = time.monotonic() + 120
        pending = b""
        self.address = None
        while self.address is None:
            if b"\n" not in pending:
                left = deadline - time.monotonic()
                ready, _, _ = select.select([fd], [], [], max(left, 0))
                chunk = os.read(fd, 4096) if ready else b""
                if not chunk:  # timed out, or the server exited
                    log = self.log_text()
                    self.stop()
                    raise RuntimeError(
                        "kplan-server did not start (stdout %r); log:\n%s"
                        % (pending, log))
                pending += chunk
                continue
            line, pending = pending.split(b"\n", 1)
            match = re.match(r"kplan-server listening on (\S+:\d+)$",
                             line.decode(errors="replace").strip())
            if match:
                self.address = match.group(1)

    def log_text(self):
        with open(self.log.name) as f:
            return f.read()

    def stop(self):
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=15)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self.proc.stdout.close()
        self.log.close()
        os.unlink(self.log.name)


_HELPFULL = {}


def server_flags(binary):
    """The flags `binary --helpfull` lists (cached)."""
    if binary not in _HELPFULL:
        helpfull = subprocess.run([binary, "--helpfull"], capture_output=True,
                                  text=True, timeout=30).stdout
        _HELPFULL[binary] = set(re.findall(r"--(\w+)", helpfull))
    return _HELPFULL[binary]


def extra_flags(binary, ctm_dir):
    """Flags for servers that have them: the metrics endpoint, when the
    server has one, is turned off so that servers started at once do not
    compete for its fixed default port; a server started without tables
    (the TLS cases) says that it means to, when it knows the flag."""
    known = server_flags(binary)
    flags = ["--metrics_port=-1"] if "metrics_port" in known else []
    if not ctm_dir and "allow_no_tables" in known:
        flags.append("--allow_no_tables")
    return flags


class Pki:
    """A CA, a server certificate it signed (SAN localhost and 127.0.0.1)
    and a client certificate it signed, made with the openssl command in a
    temp dir (as tests/server/tls_test.cc makes them)."""

    KEY = ["-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1"]

    def __init__(self):
        self._dir = tempfile.TemporaryDirectory(prefix="kplan-tls-")
        self.dir = self._dir.name
        with open(self.path("server.ext"), "w") as f:
            f.write("subjectAltName=DNS:localhost,IP:127.0.0.1\n"
                    "extendedKeyUsage=serverAuth\n")
        with open(self.path("client.ext"), "w") as f:
            f.write("extendedKeyUsage=clientAuth\n")
        steps = [
            ["req", "-x509"] + self.KEY + [
                "-nodes", "-sha256", "-days", "2",
                "-subj", "/CN=kplan test CA",
                "-addext", "basicConstraints=critical,CA:TRUE",
                "-addext", "keyUsage=critical,keyCertSign,cRLSign",
                "-keyout", "ca.key", "-out", "ca.crt"],
            ["req"] + self.KEY + [
                "-nodes", "-subj", "/CN=localhost",
                "-keyout", "server.key", "-out", "server.csr"],
            ["x509", "-req", "-sha256", "-days", "2", "-in", "server.csr",
             "-CA", "ca.crt", "-CAkey", "ca.key", "-CAcreateserial",
             "-extfile", "server.ext", "-out", "server.crt"],
            ["req"] + self.KEY + [
                "-nodes", "-subj", "/CN=kplan test client",
                "-keyout", "client.key", "-out", "client.csr"],
            ["x509", "-req", "-sha256", "-days", "2", "-in", "client.csr",
             "-CA", "ca.crt", "-CAkey", "ca.key", "-CAcreateserial",
             "-extfile", "client.ext", "-out", "client.crt"],
        ]
        for step in steps:
            run = subprocess.run(["openssl"] + step, cwd=self.dir,
                                 capture_output=True, text=True, timeout=60)
            if run.returncode != 0:
                self.close()
                raise RuntimeError("openssl %s failed:\n%s%s"
                                   % (" ".join(step), run.stdout, run.stderr))

    def path(self, name):
        return os.path.join(self.dir, name)

    def tls_flags(self):
        return ["--tls_cert_file=" + self.path("server.crt"),
                "--tls_key_file=" + self.path("server.key")]

    def mutual_tls_flags(self):
        return self.tls_flags() + [
            "--tls_client_ca_file=" + self.path("ca.crt")]

    def close(self):
        self._dir.cleanup()


def has_table_files(path):
    return os.path.isdir(path) and any(
        name.endswith((".kctm", ".tsv")) for name in os.listdir(path))


def start_server_with_alphabet4_table():
    """(server, table) for the first candidate directory serving an
    alphabet-4 table, or (None, reasons) if none does."""
    shared = os.environ.get("KPLAN_SHARED_DIR") or ARGS.shared
    candidates = [ARGS.project_ctm, os.path.join(shared, "ctm")]
    reasons = []
    for ctm_dir in candidates:
        if not has_table_files(ctm_dir):
            reasons.append("%s has no tables" % ctm_dir)
            continue
        server = ServerProcess(ARGS.server, ctm_dir)
        with kplan_client.PlannerClient(server.address) as client:
            table = kplan_client.pick_table(client.list_tables(), 4,
                                            preferred="kplan-b4-d12")
        if table:
            return server, table
        server.stop()
        reasons.append("%s has no alphabet-4 table" % ctm_dir)
    return None, "; ".join(reasons)


def collect(stream):
    """All (kind, message) events of a stream, in arrival order."""
    return [(kind, event) for kind, event in stream]


class PythonCallerTest(unittest.TestCase):

    def setUp(self):
        self.client = kplan_client.PlannerClient(SERVER.address)

    def tearDown(self):
        self.client.close()

    def test_streams_cops_on_the_small_room(self):
        k = 5
        request = kplan_client.cops_request(
            kplan_client.eval1_room(10, actions=4), TABLE, k=k)
        events = collect(self.client.cops(request, timeout=60))
        kinds = [kind for kind, _ in events]
        self.assertIn("solution", kinds)
        self.assertEqual(kinds[-1], "summary")
        self.assertEqual(kinds.count("summary"), 1)
        self.assertLess(kinds.index("solution"), kinds.index("summary"))

        summary = events[-1][1]
        solutions = [e for kind, e in events if kind == "solution"]
        pb = kplan_client.planning_pb2
        self.assertEqual(pb.StopReason.Name(summary.stop_reason),
                         "STOP_REASON_FOUND_K")
        self.assertEqual(summary.progress.solutions, k)
        # EVAL1(10): horizon 2(10-1)-1 = 17, so T + 1 = 18 actions.
        horizon = summary.grid.horizon
        self.assertEqual(horizon, 17)
        self.assertEqual(summary.optimal_reward, 1.0)
        self.assertEqual([s.rank for s in solutions], list(range(1, k + 1)))
        self.assertEqual(len({s.digits for s in solutions}), k)
        # The names come once, in the summary (not asked for per solution).
        self.assertEqual(list(summary.action_names),
                         ["right", "down", "left", "up"])
        for s in solutions:
            self.assertEqual(len(s.actions), horizon + 1)
            self.assertEqual(len(s.action_names), 0)
            self.assertEqual(s.digits, "".join(str(a) for a in s.actions))
            self.assertEqual(len(s.states), horizon + 2)
            self.assertEqual((s.cells[0].x, s.cells[0].y), (1, 1))
            self.assertEqual((s.cells[-1].x, s.cells[-1].y), (10, 10))
            self.assertTrue(math.isclose(s.reward, summary.optimal_reward))
            self.assertLessEqual(s.elapsed_seconds,
                                 summary.progress.elapsed_seconds)

        # Each solution's complexity is the BDM the unary RPC computes.
        cx = kplan_client.complexity_pb2
        estimate = self.client.stub.EstimateComplexity(
            cx.EstimateComplexityRequest(
                estimator=cx.Estimator(table=TABLE),
                sequences=[s.digits for s in solutions]), timeout=30)
        for s, r in zip(solutions, estimate.results):
            self.assertTrue(math.isclose(s.complexity, r.value, rel_tol=1e-9),
                            (s.digits, s.complexity, r.value))

    def test_action_names_in_every_solution_when_asked(self):
        request = kplan_client.cops_request(
            kplan_client.eval1_room(10, actions=4), TABLE, k=3,
            include_action_names=True)
        events = collect(self.client.cops(request, timeout=60))
        summary = events[-1][1]
        solutions = [e for kind, e in events if kind == "solution"]
        self.assertEqual(len(solutions), 3)
        for s in solutions:
            self.assertEqual(list(s.action_names),
                             [summary.action_names[a] for a in s.actions])

    def test_node_budget_stop_ends_normally(self):
        # EVAL1(12) has C(22,11) optimal sequences; exact mode finds its
        # first within a few hundred expansions, and the node budget stops
        # the search long before k. The stream still ends without an error.
        request = kplan_client.cops_request(
            kplan_client.eval1_room(12, actions=4), TABLE, k=100000,
            mode="exact", max_nodes=5000)
        events = collect(self.client.cops(request, timeout=60))
        kinds = [kind for kind, _ in events]
        self.assertEqual(kinds[-1], "summary")
        summary = events[-1][1]
        solutions = [e for kind, e in events if kind == "solution"]
        pb = kplan_client.planning_pb2
        self.assertEqual(pb.StopReason.Name(summary.stop_reason),
                         "STOP_REASON_NODE_LIMIT")
        self.assertTrue(kplan_client.stopped_on_budget(summary))
        self.assertGreaterEqual(len(solutions), 1)
        self.assertEqual(summary.progress.solutions, len(solutions))
        self.assertEqual([s.rank for s in solutions],
                         list(range(1, len(solutions) + 1)))
        for s in solutions:
            self.assertEqual(len(s.actions), 22)
            self.assertTrue(math.isclose(s.reward, summary.optimal_reward))

    def test_exact_mode_is_sorted_by_complexity(self):
        request = kplan_client.cops_request(
            kplan_client.eval1_room(10, actions=4), TABLE, k=8, mode="exact")
        events = collect(self.client.cops(request, timeout=60))
        complexities = [e.complexity for kind, e in events
                        if kind == "solution"]
        self.assertEqual(len(complexities), 8)
        self.assertEqual(complexities, sorted(complexities))

    def test_unknown_table_is_invalid_argument(self):
        request = kplan_client.cops_request(
            kplan_client.eval1_room(10, actions=4), "no-such-table", k=3)
        with self.assertRaises(grpc.RpcError) as raised:
            collect(self.client.cops(request, timeout=30))
        self.assertEqual(raised.exception.code(),
                         grpc.StatusCode.INVALID_ARGUMENT)
        self.assertIn("estimator.table", raised.exception.details())
        self.assertIn("no-such-table", raised.exception.details())

    def test_cancel_mid_stream(self):
        # EVAL1(12) has C(22,11) optimal sequences: far more than flow
        # control lets the server send before the client reads them.
        request = kplan_client.cops_request(
            kplan_client.eval1_room(12, actions=4), TABLE, k=100000)
        stream = self.client.cops(request, timeout=60)
        received = 0
        with self.assertRaises(grpc.RpcError) as raised:
            for kind, _ in stream:
                self.assertNotEqual(kind, "summary")
                if kind == "solution":
                    received += 1
                    if received == 3:
                        stream.cancel()
        self.assertEqual(raised.exception.code(), grpc.StatusCode.CANCELLED)
        self.assertEqual(received, 3)
        # The server saw the cancellation and stopped the search: its
        # request log line for the call says so.
        deadline = time.monotonic() + 10
        pattern = re.compile(r"method=Cops .*code=CANCELLED")
        while not pattern.search(SERVER.log_text()):
            self.assertLess(time.monotonic(), deadline,
                            "no cancelled Cops line in the server log:\n"
                            + SERVER.log_text())
            time.sleep(0.05)

    def run_example(self, command, *flags):
        return subprocess.run(
            command + ["--server=" + SERVER.address, "--table=" + TABLE]
            + list(flags), env=child_env(), cwd=ARGS.checkout,
            capture_output=True, text=True, timeout=120)

    def test_example_prints_solutions_as_they_arrive(self):
        # The installed module, run with -m.
        run = self.run_example(
            [sys.executable, "-m", "kplan_client.cops_example"], "--k=3")
        self.assertEqual(run.returncode, 0, run.stderr)
        lines = run.stdout.splitlines()
        ranks = [l.split()[0] for l in lines if l.startswith("#")]
        self.assertEqual(ranks, ["#1", "#2", "#3"])
        self.assertTrue(lines[-1].startswith("summary: STOP_REASON_FOUND_K"),
                        run.stdout)

    def test_example_exits_zero_on_a_budget_stop(self):
        # The console script the package installs.
        script = os.path.join(sys.prefix, "bin", "kplan-cops-example")
        run = self.run_example(
            [script], "--size=12", "--mode=exact", "--k=100000",
            "--max_nodes=5000")
        self.assertEqual(run.returncode, 0, run.stderr)
        lines = run.stdout.splitlines()
        self.assertTrue(any(l.startswith("#1 ") for l in lines), run.stdout)
        self.assertTrue(
            lines[-1].startswith("summary: STOP_REASON_NODE_LIMIT"),
            run.stdout)
        self.assertIn("stopped at its budget", run.stderr)

    def test_example_exits_one_on_an_rpc_error(self):
        run = subprocess.run(
            [sys.executable, "-m", "kplan_client.cops_example",
             "--server=" + SERVER.address, "--table=no-such-table", "--k=3"],
            env=child_env(), cwd=ARGS.checkout, capture_output=True,
            text=True, timeout=120)
        self.assertEqual(run.returncode, 1, run.stdout + run.stderr)
        self.assertRegex(run.stderr,
                         r"^cops: INVALID_ARGUMENT: .*estimator\.table")

    def test_connect_and_cops_keyword_arguments(self):
        # connect() and cops(**kwargs), as the README shows them; a budget
        # stop ends the loop normally and the stream says so.
        with kplan_client.connect(SERVER.address, wait_ready=10) as client:
            stream = client.cops(
                automaton=kplan_client.eval1_room(12, actions=4), table=TABLE,
                k=100000, mode="exact", max_nodes=5000, timeout=60)
            self.assertIsNone(stream.summary)
            events = list(stream)
        self.assertEqual(events[-1].kind, "summary")
        self.assertIs(stream.summary, events[-1].message)
        self.assertTrue(stream.stopped_on_budget())
        self.assertEqual(stream.code(), grpc.StatusCode.OK)
        solutions = [e.message for e in events if e.kind == "solution"]
        self.assertEqual(stream.summary.progress.solutions, len(solutions))
        self.assertGreaterEqual(len(solutions), 1)

    def test_tls_true_does_not_talk_to_a_plaintext_server(self):
        # tls=True alone makes a TLS channel: the plaintext server, which
        # answers a plaintext caller, is unreachable through it.
        with kplan_client.connect(SERVER.address) as client:
            self.assertTrue(client.server_info(timeout=10).version)
        with kplan_client.connect(SERVER.address, tls=True) as client:
            with self.assertRaises(grpc.RpcError) as raised:
                client.server_info(timeout=10)
        self.assertEqual(raised.exception.code(),
                         grpc.StatusCode.UNAVAILABLE)

    def test_cops_takes_a_dict_in_the_json_mapping(self):
        request = {
            "automaton": {"grid": {"preset": "GRID_PRESET_EVAL1", "size": 10,
                                   "actions": "GRID_ACTION_SET_FOUR"}},
            "estimator": {"kind": "ESTIMATOR_KIND_BDM", "table": TABLE},
            "budget": {"maxResults": 2},
        }
        stream = self.client.cops(request, timeout=60)
        solutions = stream.solutions()
        self.assertEqual([s.rank for s in solutions], [1, 2])
        self.assertFalse(stream.stopped_on_budget())
        pb = kplan_client.planning_pb2
        self.assertEqual(stream.summary.stop_reason, pb.STOP_REASON_FOUND_K)
        with self.assertRaises(TypeError):
            self.client.cops(request, k=3)

    def test_estimate_complexity_matches_the_stream(self):
        solutions = self.client.cops(
            automaton=kplan_client.eval1_room(10, actions=4), table=TABLE,
            k=2, timeout=60).solutions()
        results = self.client.estimate_complexity(
            [s.digits for s in solutions], table=TABLE, timeout=30)
        self.assertEqual(len(results), 2)
        for s, r in zip(solutions, results):
            self.assertTrue(math.isclose(s.complexity, r.value, rel_tol=1e-9))


    def test_cops_on_a_map_returns_shortest_paths_and_the_bfs_path(self):
        rows = ["@@@@@@@@", "@......@", "@.@@.@.@", "@......@",
                "@.@.T@.@", "@@@@@@@@"]
        text = "type octile\nheight 6\nwidth 8\nmap\n" + "\n".join(rows)
        request = kplan_client.cops_request(
            kplan_client.map_world(text, (2, 2), (7, 5), actions=4), TABLE,
            k=100, mode="exact")
        request.include_bfs_path = True
        stream = self.client.cops(request, timeout=60)
        solutions = stream.solutions()
        pb = kplan_client.planning_pb2
        self.assertEqual(stream.summary.stop_reason, pb.STOP_REASON_EXHAUSTED)
        # (2,2) -> (7,5): 8 moves, so T = 7; three shortest paths.
        self.assertEqual(stream.summary.grid.horizon, 7)
        self.assertEqual(len(solutions), 3)
        for s in solutions:
            self.assertEqual((s.cells[-1].x, s.cells[-1].y), (7, 5))
            self.assertEqual(len(s.actions), 8)
        self.assertEqual(stream.summary.bfs_path.digits, "00000111")
        self.assertIn("00000111", {s.digits for s in solutions})
        with self.assertRaises(ValueError):
            kplan_client.map_world(text, (2, 2), (7, 5), actions=6)


class PackageTest(unittest.TestCase):
    """The installed package itself: where it was imported from, the
    generated modules, the sdist, and the build's error without protos."""

    def test_imported_from_the_environment_not_the_source(self):
        import kplan.v1.planning_pb2
        site = os.path.realpath(sys.prefix) + os.sep
        for module in (kplan_client, kplan.v1.planning_pb2):
            path = os.path.realpath(module.__file__)
            self.assertTrue(path.startswith(site), (path, site))
        imported = os.path.realpath(kplan_client.__file__)
        for source in (ARGS.client, ARGS.checkout):
            self.assertFalse(imported.startswith(
                os.path.realpath(source) + os.sep), imported)
        self.assertNotEqual(sys.prefix, sys.base_prefix, "not in a venv")

    def test_a_module_for_every_proto_with_every_message(self):
        protos = proto_files()
        self.assertTrue(protos)
        checked = 0
        for proto in protos:
            stem = os.path.splitext(os.path.basename(proto))[0]
            with self.subTest(proto=stem):
                pb2 = importlib.import_module("kplan.v1.%s_pb2" % stem)
                importlib.import_module("kplan.v1.%s_pb2_grpc" % stem)
                self.assertTrue(os.path.exists(
                    os.path.splitext(pb2.__file__)[0] + ".pyi"))
                with open(proto) as f:
                    text = f.read()
                # Top-level messages: "message X {}" or up to the first
                # "}" that starts a line.
                declared = dict(re.findall(
                    r"^message (\w+) \{(\}|.*?^\})", text, re.M | re.S))
                self.assertEqual(sorted(declared),
                                 sorted(pb2.DESCRIPTOR.message_types_by_name))
                # Every field of every message is in the generated module.
                for name, body in declared.items():
                    fields = set(re.findall(
                        r"^\s+(?:repeated |optional )?[\w.]+ (\w+) = \d+;",
                        body, re.M))
                    have = set(pb2.DESCRIPTOR.message_types_by_name[name]
                               .fields_by_name)
                    self.assertLessEqual(fields, have, name)
                    checked += len(fields)
        # The field pattern matched the protos' fields (Solution alone has
        # a dozen).
        self.assertGreater(checked, 50)

    def test_sdist_carries_the_protos_and_builds_a_wheel(self):
        work = tempfile.mkdtemp(prefix="sdist-", dir=ARGS.work)
        run = subprocess.run(
            [sys.executable, "setup.py", "-q", "sdist", "-d", work],
            cwd=os.path.join(ARGS.checkout, "client", "python"),
            env=child_env(), capture_output=True, text=True, timeout=120)
        self.assertEqual(run.returncode, 0, run.stdout + run.stderr)
        (archive,) = glob.glob(os.path.join(work, "kplan-client-*.tar.gz"))
        with tarfile.open(archive) as tar:
            names = {n.split("/", 1)[1] for n in tar.getnames() if "/" in n}
        stems = [os.path.splitext(os.path.basename(p))[0]
                 for p in proto_files()]
        for stem in stems:
            self.assertIn("proto/kplan/v1/%s.proto" % stem, names)
        self.assertFalse([n for n in names if n.endswith("_pb2.py")], names)
        # A wheel built from it (away from the checkout) has the modules.
        wheel_dir = os.path.join(work, "wheel")
        run = pip("wheel", "--no-deps", "-w", wheel_dir, archive)
        self.assertEqual(run.returncode, 0, run.stdout + run.stderr)
        (wheel,) = glob.glob(os.path.join(wheel_dir, "*.whl"))
        with zipfile.ZipFile(wheel) as z:
            members = set(z.namelist())
        for stem in stems:
            for suffix in ("_pb2.py", "_pb2_grpc.py", "_pb2.pyi"):
                self.assertIn("kplan/v1/%s%s" % (stem, suffix), members)
        self.assertIn("kplan_client/__init__.py", members)

    def test_building_without_the_protos_fails_clearly(self):
        # client/python alone: no ../../proto beside it.
        lonely = os.path.join(tempfile.mkdtemp(prefix="lonely-",
                                               dir=ARGS.work), "python")
        copy_package_source(os.path.join(ARGS.checkout, "client", "python"),
                            lonely)
        run = pip("wheel", "--no-deps", "-w", os.path.join(lonely, "dist"),
                  lonely)
        self.assertNotEqual(run.returncode, 0, run.stdout)
        self.assertIn("no .proto files of the kplan.v1 API",
                      run.stdout + run.stderr)


@unittest.skipIf(shutil.which("openssl") is None,
                 "openssl is not on PATH (tools/install-deps.sh installs it); "
                 "the TLS cases need it to make certificates")
class PythonCallerTlsTest(unittest.TestCase):
    """The caller against servers of their own over TLS and mutual TLS,
    with no tables (GetServerInfo needs none)."""

    @classmethod
    def setUpClass(cls):
        cls.pki = Pki()

    @classmethod
    def tearDownClass(cls):
        cls.pki.close()

    def start(self, flags):
        server = ServerProcess(ARGS.server, "", flags)
        self.addCleanup(server.stop)
        return server

    def server_info(self, address, **tls):
        with kplan_client.PlannerClient(address, **tls) as client:
            return client.server_info(timeout=10)

    def assert_unavailable(self, address, **tls):
        with self.assertRaises(grpc.RpcError) as raised:
            self.server_info(address, **tls)
        self.assertEqual(raised.exception.code(),
                         grpc.StatusCode.UNAVAILABLE,
                         raised.exception.details())

    def test_tls_caller_with_the_ca_gets_answers(self):
        server = self.start(self.pki.tls_flags())
        port = server.address.rsplit(":", 1)[1]
        ca = self.pki.path("ca.crt")
        # By IP, by a name the certificate holds, and by IP checking that
        # name.
        for address, tls in [
                (server.address, {}),
                ("localhost:" + port, {}),
                (server.address, {"server_name": "localhost"})]:
            with self.subTest(address=address, **tls):
                info = self.server_info(address, ca_file=ca, **tls)
                self.assertTrue(info.version, info)
        self.assertIn("(TLS)", server.log_text())
        # A plaintext caller is refused, and so is TLS with the system's CAs
        # (tls=True alone), which did not sign the server's certificate.
        self.assert_unavailable(server.address)
        self.assert_unavailable(server.address, tls=True)
        with self.assertRaises(ValueError):
            kplan_client.make_channel(server.address, tls=False, ca_file=ca)

    def test_mutual_tls_needs_the_client_certificate(self):
        server = self.start(self.pki.mutual_tls_flags())
        ca = self.pki.path("ca.crt")
        info = self.server_info(
            server.address, ca_file=ca,
            cert_file=self.pki.path("client.crt"),
            key_file=self.pki.path("client.key"))
        self.assertTrue(info.version, info)
        self.assertIn("(mutual TLS)", server.log_text())
        # Without a client certificate, and in plaintext, it is refused.
        self.assert_unavailable(server.address, ca_file=ca)
        self.assert_unavailable(server.address)


def proto_files():
    return sorted(glob.glob(os.path.join(ARGS.proto, "kplan", "v1",
                                         "*.proto")))


def child_env():
    """The environment for processes of the installed package: nothing on
    PYTHONPATH, so that only the installed copy can be imported."""
    env = dict(os.environ, PYTHONDONTWRITEBYTECODE="1",
               PIP_DISABLE_PIP_VERSION_CHECK="1", PIP_NO_INPUT="1")
    env.pop("PYTHONPATH", None)
    return env


def pip(*args, python=None):
    """`python -m pip ARGS` offline, building with what the environment has
    (as the README's install command does)."""
    command = [python or sys.executable, "-m", "pip", args[0],
               "--no-build-isolation", "--no-index", "--no-cache-dir"]
    command += list(args[1:])
    return subprocess.run(command, env=child_env(), cwd=ARGS.work,
                          capture_output=True, text=True, timeout=300)


def copy_package_source(source, dest):
    """client/python without what building it in place leaves there."""
    shutil.copytree(source, dest, ignore=shutil.ignore_patterns(
        "build", "dist", "*.egg-info", "__pycache__", "proto"))


def install(work):
    """Copies client/python and proto/ into work/checkout, makes the venv
    work/venv and installs the package into it; the venv's python."""
    checkout = os.path.join(work, "checkout")
    copy_package_source(ARGS.client,
                        os.path.join(checkout, "client", "python"))
    shutil.copytree(ARGS.proto, os.path.join(checkout, "proto"))
    venv = os.path.join(work, "venv")
    # --without-pip: the system's pip (python3-pip), which the venv sees
    # through --system-site-packages, installs into the venv as well as a
    # copy of its own would, and creating the venv takes a second instead of
    # half a minute of copying pip in.
    run = subprocess.run(
        [sys.executable, "-m", "venv", "--system-site-packages",
         "--without-pip", venv], capture_output=True, text=True, timeout=120)
    if run.returncode != 0:
        raise RuntimeError("python3 -m venv failed (python3-venv from "
                           "tools/install-deps.sh):\n%s%s"
                           % (run.stdout, run.stderr))
    python = os.path.join(venv, "bin", "python")
    started = time.monotonic()
    run = pip("install", os.path.join(checkout, "client", "python"),
              python=python)
    if run.returncode != 0:
        raise RuntimeError("pip install of client/python failed:\n%s%s"
                           % (run.stdout, run.stderr))
    print("installed kplan-client into %s in %.1f s"
          % (venv, time.monotonic() - started))
    return checkout, python


def main():
    global ARGS, SERVER, TABLE, grpc, kplan_client
    parser = argparse.ArgumentParser()
    parser.add_argument("--server", required=True, help="kplan-server binary")
    parser.add_argument("--client", required=True, help="client/python")
    parser.add_argument("--proto", required=True,
                        help="the API's proto folder (proto/)")
    parser.add_argument("--project_ctm", required=True,
                        help="the project's CTM directory (data/ctm)")
    parser.add_argument("--shared", required=True,
                        help="default of KPLAN_SHARED_DIR")
    parser.add_argument("--installed", action="store_true",
                        help="(internal) running in the venv the first "
                        "phase made; --work and --checkout are set")
    parser.add_argument("--work", help=argparse.SUPPRESS)
    parser.add_argument("--checkout", help=argparse.SUPPRESS)
    ARGS, rest = parser.parse_known_args()
    for name in ("server", "client", "proto", "project_ctm", "shared"):
        setattr(ARGS, name, os.path.abspath(getattr(ARGS, name)))
    # Leave no __pycache__ in the source tree.
    sys.dont_write_bytecode = True
    os.environ["PYTHONDONTWRITEBYTECODE"] = "1"

    if not ARGS.installed:
        with tempfile.TemporaryDirectory(
                prefix="kplan-python-caller-") as work:
            try:
                checkout, python = install(work)
            except RuntimeError as e:
                print("python_callers_test: %s" % e, file=sys.stderr)
                return 1
            command = [python, os.path.abspath(__file__), "--installed",
                       "--work=" + work, "--checkout=" + checkout] + [
                           "--%s=%s" % (name, getattr(ARGS, name))
                           for name in ("server", "client", "proto",
                                        "project_ctm", "shared")] + rest
            return subprocess.run(command, env=child_env(),
                                  cwd=work).returncode

    # The script's own folder is sys.path[0]; nothing there is importable
    # as kplan_client or kplan.
    try:
        import grpc
        import kplan_client
    except ImportError as e:
        print("python_callers_test: %s\n(the runtime: python3-grpcio and "
              "python3-protobuf from tools/install-deps.sh)" % e,
              file=sys.stderr)
        return 1

    SERVER, TABLE = start_server_with_alphabet4_table()
    if SERVER is None:
        print("SKIPPED: no alphabet-4 CTM table (%s); add one to data/ctm or "
              "set KPLAN_SHARED_DIR to a folder with ctm/ctm-b4-d12.tsv"
              % TABLE)
        return SKIP
    print("kplan-server at %s, table %s" % (SERVER.address, TABLE))
    try:
        result = unittest.main(argv=[sys.argv[0], "-v"] + rest, exit=False)
    finally:
        SERVER.stop()
    return 0 if result.result.wasSuccessful() else 1


if __name__ == "__main__":
    sys.exit(main())
