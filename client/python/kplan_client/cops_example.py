"""Streams COPS on the paper's small room (evaluation 1: 10 x 10, 4 moves)
from a kplan-server and prints each solution as it arrives.

    ENV/bin/kplan-cops-example --server=127.0.0.1:50051
    ENV/bin/python -m kplan_client.cops_example --server=127.0.0.1:50051

Exit status: 0 when the search ended normally, also when it stopped at its
node budget (--max_nodes; a note on stderr says so, the solutions printed
are valid), 1 on an RPC error (the status and the server's message go to
stderr), 2 on bad usage.
"""

import argparse
import sys
import time

import grpc

import kplan_client
from kplan_client import planning_pb2


def main(argv=None):
    parser = argparse.ArgumentParser(prog="kplan-cops-example",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--server", default="127.0.0.1:50051",
                        help="host:port of kplan-server")
    parser.add_argument("--size", type=int, default=10,
                        help="room size n of the EVAL1 preset (n x n)")
    parser.add_argument("--actions", type=int, default=4,
                        choices=(4, 5, 8, 9), help="moves of the robot")
    parser.add_argument("--table", default="kplan-b4-d12",
                        help="CTM table; its alphabet must match --actions")
    parser.add_argument("--k", type=int, default=10,
                        help="sequences to ask for")
    parser.add_argument("--mode", default="paper", choices=("paper", "exact"))
    parser.add_argument("--max_nodes", type=int, default=None,
                        help="node expansion budget (default: the server's "
                             "cap)")
    parser.add_argument("--timeout", type=float, default=60.0,
                        help="deadline of the call, seconds")
    parser.add_argument("--tls_ca_file",
                        help="PEM CA certificates to verify the server with "
                        "(turns TLS on)")
    parser.add_argument("--tls_cert_file",
                        help="PEM client certificate, for mutual TLS")
    parser.add_argument("--tls_key_file",
                        help="PEM key of --tls_cert_file")
    parser.add_argument("--tls_server_name",
                        help="name to check the server's certificate against "
                        "instead of the host of --server")
    args = parser.parse_args(argv)

    # The names are printed with each solution as it arrives, before the
    # summary that has them once: ask for them in every solution.
    request = kplan_client.cops_request(
        kplan_client.eval1_room(args.size, args.actions), args.table,
        k=args.k, mode=args.mode, max_nodes=args.max_nodes,
        include_action_names=True)
    start = time.monotonic()
    if (args.tls_cert_file is None) != (args.tls_key_file is None):
        parser.error("--tls_cert_file and --tls_key_file go together")
    try:
        client = kplan_client.connect(
            args.server, ca_file=args.tls_ca_file,
            cert_file=args.tls_cert_file, key_file=args.tls_key_file,
            server_name=args.tls_server_name)
    except OSError as e:
        parser.error("cannot read a TLS file: %s" % e)
    with client:
        try:
            stream = client.cops(request, timeout=args.timeout)
            for kind, event in stream:
                ms = (time.monotonic() - start) * 1e3
                if kind == "solution":
                    path = " ".join("(%d,%d)" % (c.x, c.y) for c in event.cells)
                    print("#%d  %.1f ms  reward %g  complexity %.3f bits  "
                          "actions %s" % (event.rank, ms, event.reward,
                                          event.complexity, event.digits))
                    print("    %s" % " ".join(event.action_names))
                    print("    cells %s" % path)
                elif kind == "progress":
                    print("... %.1f ms  %d nodes expanded, frontier %d" %
                          (ms, event.nodes_expanded, event.frontier))
                else:
                    print("summary: %s, optimal reward %g, %d solutions, %d "
                          "nodes expanded, %.1f ms on the server" % (
                              planning_pb2.StopReason.Name(event.stop_reason),
                              event.optimal_reward, event.progress.solutions,
                              event.progress.nodes_expanded,
                              event.progress.elapsed_seconds * 1e3))
                    if kplan_client.stopped_on_budget(event):
                        sys.stdout.flush()
                        print("cops: note: the search stopped at its budget "
                              "(%s); the %d solutions are valid, more may "
                              "exist" % (
                                  planning_pb2.StopReason.Name(
                                      event.stop_reason),
                                  event.progress.solutions),
                              file=sys.stderr)
                sys.stdout.flush()
        except grpc.RpcError as e:
            print("cops: %s: %s" % (e.code().name, e.details()),
                  file=sys.stderr)
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
