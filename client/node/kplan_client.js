// Node.js caller of kplan.v1.Planner (the package kplan-client).
//
// Loads the API's .proto files at runtime with @grpc/proto-loader (the
// installed package carries them in its proto/ folder) and talks to a
// kplan-server with @grpc/grpc-js. TypeScript declarations: kplan_client.d.ts,
// with every message's type in types/ (generated when the package is packed).
//
//   const { connect, eval1Room, copsRequest } = require('kplan-client');
//   const client = connect('127.0.0.1:50051');
//   // over TLS: connect('kplan.example.org:50051', { caFile: 'ca.crt' })
//   const call = client.cops(copsRequest(eval1Room(10, 4), 'kplan-b4-d12', { k: 5 }));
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

const API = path.join('kplan', 'v1');

// The folder holding kplan/v1/*.proto: $KPLAN_PROTO_DIR when set, else the
// package's own copy (proto/, made when it is packed), else, in a kplan
// checkout, ../../proto.
function findProtoDir() {
  const candidates = process.env.KPLAN_PROTO_DIR ? [process.env.KPLAN_PROTO_DIR] :
    [path.join(__dirname, 'proto'), path.resolve(__dirname, '..', '..', 'proto')];
  for (const dir of candidates) {
    if (fs.existsSync(path.join(dir, API))) return dir;
  }
  throw new Error(`kplan-client: no .proto files of the kplan.v1 API in ${
    candidates.map((dir) => path.join(dir, API)).join(' or ')} (install the packed ` +
      'package, run "npm run build" in a kplan checkout\'s client/node, or set KPLAN_PROTO_DIR)');
}

const PROTO_DIR = findProtoDir();
// Every .proto of the API (planner.proto imports the ones the service uses).
const PROTO_FILES = fs.readdirSync(path.join(PROTO_DIR, API))
    .filter((name) => name.endsWith('.proto')).sort()
    .map((name) => `kplan/v1/${name}`);

const LOADER_OPTIONS = {
  keepCase: false,
  longs: Number,
  enums: String,
  defaults: true,
  oneofs: true,
};
const packageDefinition = protoLoader.loadSync(PROTO_FILES,
    { includeDirs: [PROTO_DIR], ...LOADER_OPTIONS });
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

// A grid world on a MovingAI map: mapText is the content of a .map file,
// start and goal are [x, y] cells, 1-based from the top-left (x = column; a
// .scen file's 0-based coordinates plus 1). Without a horizon the server
// uses a shortest path's length, so the optimal sequences are exactly the
// shortest paths (docs/maps.md).
function mapWorld(mapText, start, goal, actions = 4, horizon) {
  if (!(actions in ACTION_SETS)) {
    throw new RangeError(`actions must be one of 4, 5, 8, 9, got ${actions}`);
  }
  const grid = {
    map: mapText,
    actions: ACTION_SETS[actions],
    start: { x: start[0], y: start[1] },
    goals: [{ x: goal[0], y: goal[1] }],
  };
  if (horizon !== undefined) grid.horizon = horizon;
  return { grid };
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

// The stop reasons of a search that ended on its budget, not on an error:
// its stream ends with status OK.
const BUDGET_STOPS = Object.freeze(['STOP_REASON_NODE_LIMIT', 'STOP_REASON_MEMORY_LIMIT']);

// True if the search behind this Summary stopped at its node or memory
// budget: its solutions are valid, but more may exist.
function stoppedOnBudget(summary) {
  return BUDGET_STOPS.includes(summary.stopReason);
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
// tls: true asks for TLS with none of them (the system's roots); tls: false
// insists on plaintext.
function channelCredentials({ caFile, certFile, keyFile, serverName, tls } = {}) {
  const wantsTls = caFile !== undefined || certFile !== undefined ||
      keyFile !== undefined || serverName !== undefined;
  if (tls === false && wantsTls) {
    throw new RangeError('tls: false with TLS files or a server name');
  }
  if (!wantsTls && !tls) {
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
// serverName, tls }), TLS. Unary methods return promises; cops() returns the
// call, a readable object stream. `stub` is the plain grpc-js client, for
// the RPCs without a method here (SolveOptimal, Scap, Plan).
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

// A PlannerClient for the kplan-server at `address` (the TLS options as
// PlannerClient takes them).
function connect(address, tls = {}) {
  return new PlannerClient(address, tls);
}

module.exports = {
  connect, PlannerClient, channelCredentials, eval1Room, mapWorld, copsRequest, pickTable,
  stoppedOnBudget, BUDGET_STOPS, grpc, PROTO_DIR, PROTO_FILES, LOADER_OPTIONS,
};
