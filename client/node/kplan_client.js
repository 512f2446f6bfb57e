// A small Node.js client of kplan.v1.Planner.
//
// Loads proto/kplan/v1/planner.proto at runtime with @grpc/proto-loader (no
// generated code) and talks to a kplan-server with @grpc/grpc-js.
//
//   const { PlannerClient, eval1Room, copsRequest } = require('./kplan_client');
//   const client = new PlannerClient('127.0.0.1:50051');
//   // over TLS: new PlannerClient('kplan.example.org:50051', { caFile: 'ca.crt' })
//   const call = client.cops(copsRequest(eval1Room(10, 4), 'ctm-b4-d12', { k: 5 }));
//   for await (const event of call) { ... }   // event.solution | .progress | .summary
//   call.cancel();                            // the server stops the search
//
// Messages are plain objects with camelCase fields; enums are their names
// ('STOP_REASON_FOUND_K'); 64-bit integers are JavaScript numbers; each
// response names its oneof in `event` ('solution', 'progress', 'summary').
// Errors are Error objects with a gRPC `code` (grpc.status) and `details`.
//
// A stream that stops on its node or memory budget ends normally (status
// OK): the loop ends after the summary, whose stopReason says which budget
// (stoppedOnBudget(summary)); the solutions sent are valid. Action names come
// once, in summary.actionNames (index = action), unless the request sets
// includeActionNames (copsRequest(..., { includeActionNames: true })), which
// repeats them in every solution.
'use strict';

const fs = require('node:fs');
const path = require('node:path');
const grpc = require('@grpc/grpc-js');
const protoLoader = require('@grpc/proto-loader');

// The proto/ folder of the checkout; KPLAN_PROTO_DIR overrides it.
const PROTO_DIR = process.env.KPLAN_PROTO_DIR ||
    path.resolve(__dirname, '..', '..', 'proto');

const packageDefinition = protoLoader.loadSync('kplan/v1/planner.proto', {
  includeDirs: [PROTO_DIR],
  keepCase: false,
  longs: Number,
  enums: String,
  defaults: true,
  oneofs: true,
});
const kplan = grpc.loadPackageDefinition(packageDefinition).kplan.v1;

// Number of moves -> GridActionSet (symbol order as in automaton.proto).
const ACTION_SETS = {
  4: 'GRID_ACTION_SET_FOUR',
  5: 'GRID_ACTION_SET_FIVE',
  8: 'GRID_ACTION_SET_EIGHT',
  9: 'GRID_ACTION_SET_NINE',
};

// The paper's evaluation-1 room: size x size, start (1,1), goal
// (size,size), horizon 2(size-1)-1, with 4, 5, 8 or 9 moves.
function eval1Room(size = 10, actions = 4) {
  if (!(actions in ACTION_SETS)) {
    throw new RangeError(`actions must be one of 4, 5, 8, 9, got ${actions}`);
  }
  return {
    grid: { preset: 'GRID_PRESET_EVAL1', size, actions: ACTION_SETS[actions] },
  };
}

// A CopsRequest for the k simplest optimal sequences under BDM with the
// named CTM table (server defaults: recursive partition, block 12, min
// length 2). mode is 'paper' (Algorithm 1) or 'exact'. maxNodes and
// maxMemoryBytes bound the search (unset: the server's caps); a search that
// reaches one stops there and the stream still ends normally.
// includeActionNames repeats the action names in every solution (they are in
// the summary once).
function copsRequest(automaton, table, {
  k = 10, mode = 'paper', progressIntervalMs, maxNodes, maxMemoryBytes,
  includeActionNames = false,
} = {}) {
  if (mode !== 'paper' && mode !== 'exact') {
    throw new RangeError(`mode must be paper or exact, got ${mode}`);
  }
  const request = {
    automaton,
    estimator: { kind: 'ESTIMATOR_KIND_BDM', table },
    mode: mode === 'paper' ? 'COPS_MODE_PAPER' : 'COPS_MODE_EXACT',
    budget: { maxResults: k },
    includeActionNames,
  };
  if (maxNodes !== undefined) request.budget.maxNodes = maxNodes;
  if (maxMemoryBytes !== undefined) request.budget.maxMemoryBytes = maxMemoryBytes;
  if (progressIntervalMs !== undefined) request.progressIntervalMs = progressIntervalMs;
  return request;
}

// True if the search behind this Summary stopped at its node or memory
// budget: its solutions are valid, but more may exist.
function stoppedOnBudget(summary) {
  return summary.stopReason === 'STOP_REASON_NODE_LIMIT' ||
      summary.stopReason === 'STOP_REASON_MEMORY_LIMIT';
}

// The name of a table with the given alphabet from ListTables' tables:
// `preferred` if it is one of them, else the first by name; null if none.
function pickTable(tables, alphabet, preferred) {
  const names = tables.filter((t) => t.alphabet === alphabet)
      .map((t) => t.name).sort();
  if (names.includes(preferred)) return preferred;
  return names.length > 0 ? names[0] : null;
}

function deadlineAfter(seconds) {
  return seconds === undefined ? undefined : new Date(Date.now() + seconds * 1000);
}

// Channel credentials and options for `address`: plaintext when no TLS
// option is given, else TLS verifying the server with the PEM CA
// certificates in caFile (unset: the system's roots), presenting certFile and
// keyFile (PEM) to a server that requires client certificates (mutual TLS),
// and checking the server's certificate against serverName instead of the
// host of the address when set.
function channelCredentials({ caFile, certFile, keyFile, serverName } = {}) {
  if (caFile === undefined && certFile === undefined && keyFile === undefined &&
      serverName === undefined) {
    return { credentials: grpc.credentials.createInsecure(), options: {} };
  }
  if ((certFile === undefined) !== (keyFile === undefined)) {
    throw new RangeError('certFile and keyFile go together');
  }
  const read = (file) => (file === undefined ? null : fs.readFileSync(file));
  return {
    credentials: grpc.credentials.createSsl(read(caFile), read(keyFile), read(certFile)),
    options: serverName === undefined ? {} : { 'grpc.ssl_target_name_override': serverName },
  };
}

// One channel to a kplan-server at `address` ('host:port'), plaintext or,
// with the TLS options of channelCredentials ({ caFile, certFile, keyFile,
// serverName }), TLS. Unary methods return promises; cops() returns the
// call, a readable object stream.
class PlannerClient {
  constructor(address, tls = {}) {
    this.address = address;
    const { credentials, options } = channelCredentials(tls);
    this.stub = new kplan.Planner(address, credentials, options);
  }

  close() {
    this.stub.close();
  }

  unary(method, request, timeoutSeconds = 10) {
    return new Promise((resolve, reject) => {
      this.stub[method](request, { deadline: deadlineAfter(timeoutSeconds) },
          (err, response) => (err ? reject(err) : resolve(response)));
    });
  }

  async listTables(timeoutSeconds) {
    return (await this.unary('ListTables', {}, timeoutSeconds)).tables;
  }

  serverInfo(timeoutSeconds) {
    return this.unary('GetServerInfo', {}, timeoutSeconds);
  }

  estimateComplexity(request, timeoutSeconds) {
    return this.unary('EstimateComplexity', request, timeoutSeconds);
  }

  // Starts a Cops call; timeoutSeconds is its deadline.
  cops(request, timeoutSeconds) {
    return this.stub.Cops(request, { deadline: deadlineAfter(timeoutSeconds) });
  }
}

module.exports = {
  PlannerClient, channelCredentials, eval1Room, copsRequest, pickTable, stoppedOnBudget, grpc,
  PROTO_DIR,
};
