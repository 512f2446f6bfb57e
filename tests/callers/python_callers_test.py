"""The Python caller (client/python) against a real kplan-server.

    /usr/bin/python3 python_callers_test.py --server=BIN --stubs=DIR \\
        --client=client/python --project_ctm=data/ctm --shared=../shared

Starts kplan-server on a free loopback port (--port=0; the port is read from
its "listening on" line) with the first CTM directory that has an
alphabet-4 table: the project's tables, else the published ones in
$KPLAN_SHARED_DIR/ctm (default --shared). Without either it exits 77
(skipped). Then streams COPS on the paper's small room and checks the
events, errors and cancellation, and runs client/python/cops_example.py.

The TLS cases make a CA, a server certificate (SAN localhost, 127.0.0.1)
and a client certificate with the openssl command in a temp dir, start a
server of their own with --tls_cert_file/--tls_key_file (and
--tls_client_ca_file for mutual TLS) and no tables, and check who gets an
answer. They are skipped when openssl is not on PATH.
"""

import argparse
import math
import os
import re
import select
import shutil
import subprocess
import sys
import tempfile
import time
import unittest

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
             "--log_level=info", "--drain_seconds=1"] + extra_flags(binary)
            + list(flags),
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


def extra_flags(binary):
    """Flags for servers that have them: the metrics endpoint, when the
    server has one, is turned off so that servers started at once do not
    compete for its fixed default port."""
    helpfull = subprocess.run([binary, "--helpfull"], capture_output=True,
                              text=True, timeout=30).stdout
    return ["--metrics_port=-1"] if "--metrics_port" in helpfull else []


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
                                            preferred="ctm-b4-d12")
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

    def test_example_prints_solutions_as_they_arrive(self):
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(
            [ARGS.stubs, ARGS.client]))
        run = subprocess.run(
            [sys.executable, os.path.join(ARGS.client, "cops_example.py"),
             "--server=" + SERVER.address, "--table=" + TABLE, "--k=3"],
            env=env, capture_output=True, text=True, timeout=120)
        self.assertEqual(run.returncode, 0, run.stderr)
        lines = run.stdout.splitlines()
        ranks = [l.split()[0] for l in lines if l.startswith("#")]
        self.assertEqual(ranks, ["#1", "#2", "#3"])
        self.assertTrue(lines[-1].startswith("summary: STOP_REASON_FOUND_K"),
                        run.stdout)

    def test_example_exits_zero_on_a_budget_stop(self):
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(
            [ARGS.stubs, ARGS.client]))
        run = subprocess.run(
            [sys.executable, os.path.join(ARGS.client, "cops_example.py"),
             "--server=" + SERVER.address, "--table=" + TABLE, "--size=12",
             "--mode=exact", "--k=100000", "--max_nodes=5000"],
            env=env, capture_output=True, text=True, timeout=120)
        self.assertEqual(run.returncode, 0, run.stderr)
        lines = run.stdout.splitlines()
        self.assertTrue(any(l.startswith("#1 ") for l in lines), run.stdout)
        self.assertTrue(
            lines[-1].startswith("summary: STOP_REASON_NODE_LIMIT"),
            run.stdout)
        self.assertIn("stopped at its budget", run.stderr)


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
        # A plaintext caller is refused.
        self.assert_unavailable(server.address)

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


def main():
    global ARGS, SERVER, TABLE, grpc, kplan_client
    parser = argparse.ArgumentParser()
    parser.add_argument("--server", required=True, help="kplan-server binary")
    parser.add_argument("--stubs", required=True,
                        help="directory with the generated kplan/v1 stubs")
    parser.add_argument("--client", required=True, help="client/python")
    parser.add_argument("--project_ctm", required=True,
                        help="the project's CTM directory (data/ctm)")
    parser.add_argument("--shared", required=True,
                        help="default of KPLAN_SHARED_DIR")
    ARGS, rest = parser.parse_known_args()
    # Leave no __pycache__ in the source tree.
    sys.dont_write_bytecode = True
    os.environ["PYTHONDONTWRITEBYTECODE"] = "1"
    sys.path[:0] = [ARGS.stubs, ARGS.client]
    try:
        import grpc
        import kplan_client
    except ImportError as e:
        print("python_callers_test: %s\n(the runtime: python3-grpcio and "
              "python3-protobuf from tools/install-deps.sh, run with "
              "/usr/bin/python3; the stubs: the build target "
              "kplan_python_stubs)" % e, file=sys.stderr)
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
