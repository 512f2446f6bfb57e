// The Node.js caller (client/node) against a real kplan-server.
//
//   node node_callers_test.js --server=BIN --client=client/node \
//       --project_ctm=data/ctm --shared=../shared
//
// Starts kplan-server on a free loopback port (--port=0; the port is read
// from its "listening on" line) with the first CTM directory that has an
// alphabet-4 table: the project's tables, else the published ones in
// $KPLAN_SHARED_DIR/ctm (default --shared). Without either it exits 77
// (skipped). Then streams COPS on the paper's small room and checks the
// events, errors and cancellation, and runs client/node/cops_example.js.
// The TLS cases make a CA, a server certificate (SAN localhost, 127.0.0.1)
// and a client certificate with the openssl command in a temp dir, start a
// server of their own with --tls_cert_file/--tls_key_file (and
// --tls_client_ca_file for mutual TLS) and no tables, and check who gets an
// answer; they are skipped when openssl is not on PATH.
// client/node/node_modules must be installed (npm ci; ctest's fixture
// callers_node_modules does it).
'use strict';

const assert = require('node:assert/strict');
const { spawn, spawnSync, execFileSync } = require('node:child_process');
const fs = require('node:fs');
const os = require('node:os');
const path = require('node:path');
const readline = require('node:readline');
const { parseArgs } = require('node:util');

const SKIP = 77;

const { values: args } = parseArgs({
  options: {
    server: { type: 'string' },
    client: { type: 'string' },
    project_ctm: { type: 'string' },
    shared: { type: 'string' },
  },
});
for (const name of ['server', 'client', 'project_ctm', 'shared']) {
  if (!args[name]) {
    console.error(`node_callers_test: --${name} is required`);
    process.exit(2);
  }
}

let kc;
try {
  kc = require(path.resolve(args.client, 'kplan_client.js'));
} catch (e) {
  console.error(`node_callers_test: cannot load the Node client (${e.message}); ` +
      `run "npm ci" in ${args.client}`);
  process.exit(1);
}
const { grpc } = kc;

// Flags for servers that have them: the metrics endpoint, when the server
// has one, is turned off so that servers started at once do not compete for
// its fixed default port.
function extraFlags(binary) {
  const help = spawnSync(binary, ['--helpfull'], { encoding: 'utf8', timeout: 30000 });
  return (help.stdout || '').includes('--metrics_port') ? ['--metrics_port=-1'] : [];
}

// kplan-server on 127.0.0.1 with a free port; logs to a temp file.
class ServerProcess {
  static start(binary, ctmDir, flags = []) {
    const logPath = path.join(fs.mkdtempSync(path.join(os.tmpdir(), 'kplan-server-')), 'log');
    const logFd = fs.openSync(logPath, 'w');
    const proc = spawn(binary, ['--host=127.0.0.1', '--port=0', `--ctm_dir=${ctmDir}`,
      '--log_level=info', '--drain_seconds=1', ...extraFlags(binary), ...flags],
    { stdio: ['ignore', 'pipe', logFd] });
    fs.closeSync(logFd);
    const server = new ServerProcess(proc, logPath);
    // The server prints "kplan-server listening on HOST:PORT" once it
    // serves (tables are loaded before that); other lines may precede it.
    return new Promise((resolve, reject) => {
      const fail = (why) => {
        clearTimeout(timer);
        const log = server.logText();
        server.stop().then(() => reject(new Error(
            `kplan-server did not start (${why}); log:\n${log}`)));
      };
      const timer = setTimeout(() => fail('no "listening on" line in 120 s'), 120000);
      const lines = readline.createInterface({ input: proc.stdout });
      lines.on('line', (line) => {
        const match = /^kplan-server listening on (\S+:\d+)$/.exec(line.trim());
        if (match && !server.address) {
          clearTimeout(timer);
          server.address = match[1];
          resolve(server);
        }
      });
      proc.once('exit', (code, signal) => {
        if (!server.address) fail(`it exited with ${signal ?? code}`);
      });
      proc.once('error', (e) => fail(e.message));
    });
  }

  constructor(proc, logPath) {
    this.proc = proc;
    this.logPath = logPath;
    this.address = null;
  }

  logText() {
    return fs.readFileSync(this.logPath, 'utf8');
  }

  stop() {
    return new Promise((resolve) => {
      const done = () => {
        clearTimeout(killTimer);
        fs.rmSync(path.dirname(this.logPath), { recursive: true, force: true });
        resolve();
      };
      const killTimer = setTimeout(() => this.proc.kill('SIGKILL'), 15000);
      if (this.proc.exitCode !== null || this.proc.signalCode !== null) {
        done();
        return;
      }
      this.proc.once('exit', done);
      this.proc.kill('SIGTERM');
    });
  }
}

// A CA, a server certificate it signed (SAN localhost and 127.0.0.1) and a
// client certificate it signed, made with the openssl command in a temp dir
// (as tests/server/tls_test.cc makes them); null when openssl is not on PATH.
class Pki {
  static make() {
    const probe = spawnSync('openssl', ['version'], { encoding: 'utf8', timeout: 30000 });
    if (probe.error || probe.status !== 0) return null;
    const pki = new Pki(fs.mkdtempSync(path.join(os.tmpdir(), 'kplan-tls-')));
    fs.writeFileSync(pki.path('server.ext'),
        'subjectAltName=DNS:localhost,IP:127.0.0.1\nextendedKeyUsage=serverAuth\n');
    fs.writeFileSync(pki.path('client.ext'), 'extendedKeyUsage=clientAuth\n');
    const key = ['-newkey', 'ec', '-pkeyopt', 'ec_paramgen_curve:prime256v1'];
    const steps = [
      ['req', '-x509', ...key, '-nodes', '-sha256', '-days', '2', '-subj', '/CN=kplan test CA',
        '-addext', 'basicConstraints=critical,CA:TRUE',
        '-addext', 'keyUsage=critical,keyCertSign,cRLSign', '-keyout', 'ca.key', '-out', 'ca.crt'],
      ['req', ...key, '-nodes', '-subj', '/CN=localhost',
        '-keyout', 'server.key', '-out', 'server.csr'],
      ['x509', '-req', '-sha256', '-days', '2', '-in', 'server.csr', '-CA', 'ca.crt',
        '-CAkey', 'ca.key', '-CAcreateserial', '-extfile', 'server.ext', '-out', 'server.crt'],
      ['req', ...key, '-nodes', '-subj', '/CN=kplan test client',
        '-keyout', 'client.key', '-out', 'client.csr'],
      ['x509', '-req', '-sha256', '-days', '2', '-in', 'client.csr', '-CA', 'ca.crt',
        '-CAkey', 'ca.key', '-CAcreateserial', '-extfile', 'client.ext', '-out', 'client.crt'],
    ];
    for (const step of steps) {
      const run = spawnSync('openssl', step, { cwd: pki.dir, encoding: 'utf8', timeout: 60000 });
      if (run.error || run.status !== 0) {
        pki.remove();
        throw new Error(`openssl ${step.join(' ')} failed: ${run.error ?? ''}\n` +
            `${run.stdout}${run.stderr}`);
      }
    }
    return pki;
  }

  constructor(dir) {
    this.dir = dir;
  }

  path(name) {
    return path.join(this.dir, name);
  }

  tlsFlags() {
    return [`--tls_cert_file=${this.path('server.crt')}`,
      `--tls_key_file=${this.path('server.key')}`];
  }

  mutualTlsFlags() {
    return [...this.tlsFlags(), `--tls_client_ca_file=${this.path('ca.crt')}`];
  }

  remove() {
    fs.rmSync(this.dir, { recursive: true, force: true });
  }
}

const NO_OPENSSL = 'openssl is not on PATH (tools/install-deps.sh installs it); ' +
    'the TLS cases need it to make certificates';

function hasTableFiles(dir) {
  try {
    return fs.readdirSync(dir).some((n) => n.endsWith('.kctm') || n.endsWith('.tsv'));
  } catch {
    return false;
  }
}

// { server, table } for the first candidate directory serving an alphabet-4
// table, or { reasons } if none does.
async function startServerWithAlphabet4Table() {
  const shared = process.env.KPLAN_SHARED_DIR || args.shared;
  const reasons = [];
  for (const dir of [args.project_ctm, path.join(shared, 'ctm')]) {
    if (!hasTableFiles(dir)) {
      reasons.push(`${dir} has no tables`);
      continue;
    }
    const server = await ServerProcess.start(args.server, dir);
    const client = new kc.PlannerClient(server.address);
    const table = kc.pickTable(await client.listTables(), 4, 'ctm-b4-d12');
    client.close();
    if (table) return { server, table };
    await server.stop();
    reasons.push(`${dir} has no alphabet-4 table`);
  }
  return { reasons: reasons.join('; ') };
}

async function collect(call) {
  const events = [];
  for await (const response of call) events.push(response);
  return events;
}

async function rejects(promise) {
  try {
    await promise;
  } catch (e) {
    return e;
  }
  assert.fail('the call succeeded');
}

const tests = [];
const test = (name, fn) => tests.push({ name, fn });
// A case that needs certificates: skipped without openssl.
const tlsTest = (name, fn) => tests.push({ name, fn, tls: true });

test('streams COPS on the small room', async ({ client, table }) => {
  const k = 5;
  const events = await collect(client.cops(kc.copsRequest(kc.eval1Room(10, 4), table, { k }), 60));
  const kinds = events.map((e) => e.event);
  assert.ok(kinds.includes('solution'));
  assert.equal(kinds.at(-1), 'summary');
  assert.equal(kinds.filter((kind) => kind === 'summary').length, 1);
  assert.ok(kinds.indexOf('solution') < kinds.indexOf('summary'));

  const summary = events.at(-1).summary;
  const solutions = events.filter((e) => e.event === 'solution').map((e) => e.solution);
  assert.equal(summary.stopReason, 'STOP_REASON_FOUND_K');
  assert.equal(summary.progress.solutions, k);
  // EVAL1(10): horizon 2(10-1)-1 = 17, so T + 1 = 18 actions.
  const horizon = summary.grid.horizon;
  assert.equal(horizon, 17);
  assert.equal(summary.optimalReward, 1);
  assert.deepEqual(solutions.map((s) => s.rank), [1, 2, 3, 4, 5]);
  assert.equal(new Set(solutions.map((s) => s.digits)).size, k);
  // The names come once, in the summary (not asked for per solution).
  assert.deepEqual(summary.actionNames, ['right', 'down', 'left', 'up']);
  for (const s of solutions) {
    assert.equal(s.actions.length, horizon + 1);
    assert.equal(s.actionNames.length, 0);
    assert.equal(s.digits, s.actions.join(''));
    assert.equal(s.states.length, horizon + 2);
    assert.deepEqual(s.cells[0], { x: 1, y: 1 });
    assert.deepEqual(s.cells.at(-1), { x: 10, y: 10 });
    assert.ok(Math.abs(s.reward - summary.optimalReward) < 1e-9, `reward ${s.reward}`);
    assert.ok(s.elapsedSeconds <= summary.progress.elapsedSeconds);
  }

  // Each solution's complexity is the BDM the unary RPC computes.
  const estimate = await client.estimateComplexity(
      { estimator: { table }, sequences: solutions.map((s) => s.digits) }, 30);
  solutions.forEach((s, i) => {
    const value = estimate.results[i].value;
    assert.ok(Math.abs(s.complexity - value) <= 1e-9 * Math.abs(value),
        `${s.digits}: ${s.complexity} vs ${value}`);
  });
});

test('action names in every solution when asked', async ({ client, table }) => {
  const events = await collect(client.cops(
      kc.copsRequest(kc.eval1Room(10, 4), table, { k: 3, includeActionNames: true }), 60));
  const summary = events.at(-1).summary;
  const solutions = events.filter((e) => e.event === 'solution').map((e) => e.solution);
  assert.equal(solutions.length, 3);
  for (const s of solutions) {
    assert.deepEqual(s.actionNames, s.actions.map((a) => summary.actionNames[a]));
  }
});

test('a node-budget stop ends normally', async ({ client, table }) => {
  // EVAL1(12) has C(22,11) optimal sequences; exact mode finds its first
  // within a few hundred expansions, and the node budget stops the search
  // long before k. The stream still ends without an error.
  const events = await collect(client.cops(kc.copsRequest(kc.eval1Room(12, 4), table,
      { k: 100000, mode: 'exact', maxNodes: 5000 }), 60));
  assert.equal(events.at(-1).event, 'summary');
  const summary = events.at(-1).summary;
  const solutions = events.filter((e) => e.event === 'solution').map((e) => e.solution);
  assert.equal(summary.stopReason, 'STOP_REASON_NODE_LIMIT');
  assert.ok(kc.stoppedOnBudget(summary));
  assert.ok(solutions.length >= 1);
  assert.equal(summary.progress.solutions, solutions.length);
  assert.deepEqual(solutions.map((s) => s.rank), solutions.map((_, i) => i + 1));
  for (const s of solutions) {
    assert.equal(s.actions.length, 22);
    assert.ok(Math.abs(s.reward - summary.optimalReward) < 1e-9, `reward ${s.reward}`);
  }
});

test('exact mode is sorted by complexity', async ({ client, table }) => {
  const events = await collect(client.cops(
      kc.copsRequest(kc.eval1Room(10, 4), table, { k: 8, mode: 'exact' }), 60));
  const complexities = events.filter((e) => e.event === 'solution')
      .map((e) => e.solution.complexity);
  assert.equal(complexities.length, 8);
  assert.deepEqual(complexities, [...complexities].sort((a, b) => a - b));
});

test('an unknown table is INVALID_ARGUMENT', async ({ client }) => {
  const err = await rejects(collect(client.cops(
      kc.copsRequest(kc.eval1Room(10, 4), 'no-such-table', { k: 3 }), 30)));
  assert.equal(err.code, grpc.status.INVALID_ARGUMENT, err.message);
  assert.match(err.details, /estimator\.table/);
  assert.match(err.details, /no-such-table/);
});

test('cancel mid-stream', async ({ client, table, server }) => {
  // EVAL1(12) has C(22,11) optimal sequences: far more than flow control
  // lets the server send before the client reads them.
  const call = client.cops(kc.copsRequest(kc.eval1Room(12, 4), table, { k: 100000 }), 60);
  let received = 0;
  const err = await rejects((async () => {
    for await (const response of call) {
      assert.notEqual(response.event, 'summary');
      if (response.event === 'solution' && ++received === 3) call.cancel();
    }
  })());
  assert.equal(err.code, grpc.status.CANCELLED, err.message);
  assert.ok(received >= 3 && received < 100000, `received ${received}`);
  // The server saw the cancellation and stopped the search: its request log
  // line for the call says so.
  const deadline = Date.now() + 10000;
  while (!/method=Cops .*code=CANCELLED/.test(server.logText())) {
    assert.ok(Date.now() < deadline, `no cancelled Cops line in the server log:\n${server.logText()}`);
    await new Promise((r) => setTimeout(r, 50));
  }
});

test('the example prints solutions as they arrive', async ({ table, server }) => {
  const stdout = execFileSync(process.execPath, [path.join(args.client, 'cops_example.js'),
    `--server=${server.address}`, `--table=${table}`, '--k=3'],
  { encoding: 'utf8', timeout: 120000 });
  const lines = stdout.trim().split('\n');
  assert.deepEqual(lines.filter((l) => l.startsWith('#')).map((l) => l.split(' ')[0]),
      ['#1', '#2', '#3']);
  assert.ok(lines.at(-1).startsWith('summary: STOP_REASON_FOUND_K'), stdout);
});

test('the example exits 0 on a budget stop', async ({ table, server }) => {
  const run = spawnSync(process.execPath, [path.join(args.client, 'cops_example.js'),
    `--server=${server.address}`, `--table=${table}`, '--size=12', '--mode=exact',
    '--k=100000', '--max_nodes=5000'], { encoding: 'utf8', timeout: 120000 });
  assert.equal(run.status, 0, run.stderr);
  const lines = run.stdout.trim().split('\n');
  assert.ok(lines.some((l) => l.startsWith('#1 ')), run.stdout);
  assert.ok(lines.at(-1).startsWith('summary: STOP_REASON_NODE_LIMIT'), run.stdout);
  assert.match(run.stderr, /stopped at its budget/);
});

// GetServerInfo from `address` with a client of its own (TLS options as
// PlannerClient takes them).
async function serverInfo(address, tls) {
  const client = new kc.PlannerClient(address, tls);
  try {
    return await client.serverInfo(10);
  } finally {
    client.close();
  }
}

async function assertUnavailable(address, tls) {
  const err = await rejects(serverInfo(address, tls));
  assert.equal(err.code, grpc.status.UNAVAILABLE, err.message);
}

// The TLS servers have no tables: GetServerInfo needs none.
async function withServer(flags, fn) {
  const server = await ServerProcess.start(args.server, '', flags);
  try {
    await fn(server);
  } finally {
    await server.stop();
  }
}

tlsTest('a TLS caller with the CA gets answers', async ({ pki }) => {
  await withServer(pki.tlsFlags(), async (server) => {
    const port = server.address.split(':').at(-1);
    const caFile = pki.path('ca.crt');
    // By IP, by a name the certificate holds, and by IP checking that name.
    const targets = [
      [server.address, { caFile }],
      [`localhost:${port}`, { caFile }],
      [server.address, { caFile, serverName: 'localhost' }],
    ];
    for (const [address, tls] of targets) {
      const info = await serverInfo(address, tls);
      assert.ok(info.version, `${address} ${JSON.stringify(tls)}: ${JSON.stringify(info)}`);
    }
    assert.match(server.logText(), /\(TLS\)/);
    // A plaintext caller is refused.
    await assertUnavailable(server.address);
  });
});

tlsTest('mutual TLS needs the client certificate', async ({ pki }) => {
  await withServer(pki.mutualTlsFlags(), async (server) => {
    const caFile = pki.path('ca.crt');
    const info = await serverInfo(server.address,
        { caFile, certFile: pki.path('client.crt'), keyFile: pki.path('client.key') });
    assert.ok(info.version, JSON.stringify(info));
    assert.match(server.logText(), /\(mutual TLS\)/);
    // Without a client certificate, and in plaintext, it is refused.
    await assertUnavailable(server.address, { caFile });
    await assertUnavailable(server.address);
  });
});

async function main() {
  const { server, table, reasons } = await startServerWithAlphabet4Table();
  if (!server) {
    console.log(`SKIPPED: no alphabet-4 CTM table (${reasons}); add one to data/ctm or ` +
        'set KPLAN_SHARED_DIR to a folder with ctm/ctm-b4-d12.tsv');
    return SKIP;
  }
  console.log(`kplan-server at ${server.address}, table ${table}`);
  const client = new kc.PlannerClient(server.address);
  let failed = 0;
  let skipped = 0;
  let pki = null;
  let pkiError = null;
  try {
    pki = Pki.make();
  } catch (e) {
    pkiError = e;
  }
  try {
    for (const [i, { name, fn, tls }] of tests.entries()) {
      if (tls && pkiError) {
        failed++;
        console.log(`not ok ${i + 1} - ${name}\n${pkiError.message}`);
        continue;
      }
      if (tls && !pki) {
        skipped++;
        console.log(`ok ${i + 1} - ${name} # SKIP ${NO_OPENSSL}`);
        continue;
      }
      try {
        await fn({ client, table, server, pki });
        console.log(`ok ${i + 1} - ${name}`);
      } catch (e) {
        failed++;
        console.log(`not ok ${i + 1} - ${name}\n${e.stack}`);
      }
    }
  } finally {
    client.close();
    await server.stop();
    if (pki) pki.remove();
  }
  console.log(`${tests.length - failed - skipped} of ${tests.length} passed` +
      (skipped ? `, ${skipped} skipped` : ''));
  return failed === 0 ? 0 : 1;
}

main().then((code) => { process.exitCode = code; }, (e) => {
  console.error(e.stack);
  process.exitCode = 1;
});
