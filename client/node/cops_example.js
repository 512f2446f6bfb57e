#!/usr/bin/env node
// Streams COPS on the paper's small room (evaluation 1: 10 x 10, 4 moves)
// from a kplan-server and prints each solution as it arrives.
//
//   npx kplan-cops-example --server=127.0.0.1:50051 [--size=10] [--actions=4]
//       [--table=kplan-b4-d12] [--k=10] [--mode=paper|exact] [--timeout=60]
//       [--max_nodes=N] [--tls_ca_file=CA.pem [--tls_cert_file=C.pem
//       --tls_key_file=K.pem] [--tls_server_name=NAME]]
//
// Exit status: 0 when the search ended normally, also when it stopped at its
// node budget (--max_nodes; a note on stderr says so, the solutions printed
// are valid), 1 on an RPC error (the status and the server's message go to
// stderr), 2 on bad usage.
'use strict';

const { parseArgs } = require('node:util');
const {
  PlannerClient, eval1Room, copsRequest, stoppedOnBudget, grpc,
} = require('./kplan_client');

function usage(message) {
  console.error(`cops_example: ${message}`);
  process.exit(2);
}

async function main() {
  let values;
  try {
    ({ values } = parseArgs({
      options: {
        server: { type: 'string', default: '127.0.0.1:50051' },
        size: { type: 'string', default: '10' },
        actions: { type: 'string', default: '4' },
        table: { type: 'string', default: 'kplan-b4-d12' },
        k: { type: 'string', default: '10' },
        mode: { type: 'string', default: 'paper' },
        timeout: { type: 'string', default: '60' },
        max_nodes: { type: 'string' },
        tls_ca_file: { type: 'string' },
        tls_cert_file: { type: 'string' },
        tls_key_file: { type: 'string' },
        tls_server_name: { type: 'string' },
      },
    }));
  } catch (e) {
    usage(e.message);
  }
  let request;
  try {
    // The names are printed with each solution as it arrives, before the
    // summary that has them once: ask for them in every solution.
    request = copsRequest(eval1Room(Number(values.size), Number(values.actions)),
        values.table, {
          k: Number(values.k),
          mode: values.mode,
          maxNodes: values.max_nodes === undefined ? undefined : Number(values.max_nodes),
          includeActionNames: true,
        });
  } catch (e) {
    usage(e.message);
  }

  let client;
  try {
    client = new PlannerClient(values.server, {
      caFile: values.tls_ca_file,
      certFile: values.tls_cert_file,
      keyFile: values.tls_key_file,
      serverName: values.tls_server_name,
    });
  } catch (e) {
    usage(e.message);  // a TLS file that cannot be read, or a lone cert
  }
  const start = process.hrtime.bigint();
  const ms = () => Number(process.hrtime.bigint() - start) / 1e6;
  try {
    for await (const response of client.cops(request, Number(values.timeout))) {
      const e = response[response.event];
      if (response.event === 'solution') {
        console.log(`#${e.rank}  ${ms().toFixed(1)} ms  reward ${e.reward}  ` +
            `complexity ${e.complexity.toFixed(3)} bits  actions ${e.digits}`);
        console.log(`    ${e.actionNames.join(' ')}`);
        console.log(`    cells ${e.cells.map((c) => `(${c.x},${c.y})`).join(' ')}`);
      } else if (response.event === 'progress') {
        console.log(`... ${ms().toFixed(1)} ms  ${e.nodesExpanded} nodes expanded, ` +
            `frontier ${e.frontier}`);
      } else {
        console.log(`summary: ${e.stopReason}, optimal reward ${e.optimalReward}, ` +
            `${e.progress.solutions} solutions, ${e.progress.nodesExpanded} nodes ` +
            `expanded, ${(e.progress.elapsedSeconds * 1e3).toFixed(1)} ms on the server`);
        if (stoppedOnBudget(e)) {
          console.error(`cops: note: the search stopped at its budget (${e.stopReason}); ` +
              `the ${e.progress.solutions} solutions are valid, more may exist`);
        }
      }
    }
  } catch (e) {
    const code = Object.keys(grpc.status).find((name) => grpc.status[name] === e.code);
    console.error(`cops: ${code ?? e.code}: ${e.details ?? e.message}`);
    process.exitCode = 1;
  } finally {
    client.close();
  }
}

main();
