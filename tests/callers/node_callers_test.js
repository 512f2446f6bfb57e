// The Node.js caller (client/node), installed as an npm package, against a
// real kplan-server.
//
//   node node_callers_test.js --server=BIN --client=client/node --proto=proto \
//       --project_ctm=data/ctm --shared=../shared
//
// First it installs the package the way its README says: `npm pack` (whose
// prepack script copies the .proto files into the package and generates
// the TypeScript declarations) into a temp dir, then `npm install
// TARBALL` into a fresh temp project; the tests use that installed copy only.
// It packs from a private copy of client/node and proto/ (with client/node's
// node_modules, which `npm ci` installs: the ctest fixture
// callers_node_modules), so that the files prepack writes never land in the
// source tree and two runs do not meet there. npm installs with
// --prefer-offline: packages already in npm's cache are not fetched again.
//
// Then it checks the package (its files, where it loads the protos from,
// its declarations: a small TypeScript program compiles against them and
// runs, and mistyped ones do not compile), starts kplan-server on a free
// loopback port (--port=0; the port is read from its "listening on" line)
// with the first CTM directory that has an alphabet-4 table: the project's
// tables, else the published ones in $KPLAN_SHARED_DIR/ctm (default
// --shared). Without either it exits 77 (skipped). Then it streams COPS on
// the paper's small room and checks the events, errors and cancellation,
// and runs the installed example (cops_example.js, the kplan-cops-example
// bin). The TLS cases make a CA, a server certificate (SAN localhost,
// 127.0.0.1) and a client certificate with the openssl command in a temp
// dir, start a server of their own with --tls_cert_file/--tls_key_file (and
// --tls_client_ca_file for mutual TLS) and no tables, and check who gets an
// answer; they are skipped when openssl is not on PATH.
'use strict';

const assert = require('node:assert/strict');
const { spawn, spawnSync, execFileSync } = require('node:child_process');
const fs = require('node:fs');
const os = require('node:os');
const path = require('node:path');
const readline = require('node:readline');
const { parseArgs } = require('node:util');

const SKIP = 77;
const NPM = process.env.NPM || 'npm';

const { values: args } = parseArgs({
  options: {
    server: { type: 'string' },
    client: { type: 'string' },
    proto: { type: 'string' },
    project_ctm: { type: 'string' },
    shared: { type: 'string' },
  },
});
for (const name of ['server', 'client', 'proto', 'project_ctm', 'shared']) {
  if (!args[name]) {
    console.error(`node_callers_test: --${name} is required`);
    process.exit(2);
  }
}
for (const name of ['server', 'client', 'proto', 'project_ctm']) {
  args[name] = path.resolve(args[name]);
}

// The API's .proto files, relative to --proto ('kplan/v1/planner.proto', ...).
const PROTOS = fs.readdirSync(path.join(args.proto, 'kplan', 'v1'))
    .filter((n) => n.endsWith('.proto')).sort().map((n) => `kplan/v1/${n}`);

function run(command, commandArgs, options) {
  const result = spawnSync(command, commandArgs, { encoding: 'utf8', timeout: 300000, ...options });
  if (result.error || result.status !== 0) {
    throw new Error(`${command} ${commandArgs.join(' ')} failed ` +
        `(${result.error ?? `exit ${result.status}`}):\n${result.stdout}${result.stderr}`);
  }
  return result;
}

// Packs client/node from a private copy and installs the tarball into a
// fresh project; { work, project, packageDir, packed } (packed: npm pack's
// report of the tarball).
function installPackage() {
  const nodeModules = path.join(args.client, 'node_modules');
  if (!fs.existsSync(path.join(nodeModules, '@grpc', 'proto-loader'))) {
    throw new Error(`${nodeModules} is not installed: run "npm ci" in ${args.client}`);
  }
  const work = fs.mkdtempSync(path.join(os.tmpdir(), 'kplan-node-caller-'));
  try {
    return packAndInstall(work, nodeModules);
  } catch (e) {
    fs.rmSync(work, { recursive: true, force: true });
    throw e;
  }
}

function packAndInstall(work, nodeModules) {
  const source = path.join(work, 'checkout', 'client', 'node');
  const generated = new Set(['node_modules', 'proto', 'types', '.types-src']);
  fs.cpSync(args.client, source, {
    recursive: true,
    filter: (from) => {
      const rel = path.relative(args.client, from);
      return rel === '' || !(generated.has(rel.split(path.sep)[0]) || rel.endsWith('.tgz'));
    },
  });
  fs.cpSync(args.proto, path.join(work, 'checkout', 'proto'), { recursive: true });
  fs.symlinkSync(nodeModules, path.join(source, 'node_modules'), 'dir');

  const started = Date.now();
  const packDir = path.join(work, 'pack');
  fs.mkdirSync(packDir);
  const pack = run(NPM, ['pack', '--json', '--pack-destination', packDir], { cwd: source });
  const [packed] = JSON.parse(pack.stdout);
  const packSeconds = (Date.now() - started) / 1000;
  const project = path.join(work, 'project');
  fs.mkdirSync(project);
  fs.writeFileSync(path.join(project, 'package.json'), JSON.stringify(
      { name: 'kplan-client-install-check', version: '1.0.0', private: true }, null, 2));
  run(NPM, ['install', '--prefer-offline', '--ignore-scripts', '--no-audit', '--no-fund',
    path.join(packDir, packed.filename)], { cwd: project });
  console.log(`packed ${packed.filename} (${packed.files.length} files) in ` +
      `${packSeconds.toFixed(1)} s and installed it into ${project} in ` +
      `${((Date.now() - started) / 1000 - packSeconds).toFixed(1)} s`);
  return { work, project, packageDir: path.join(project, 'node_modules', 'kplan-client'), packed };
}

let installed;
let kc;
try {
  installed = installPackage();
  kc = require(installed.packageDir);
} catch (e) {
  console.error(`node_callers_test: cannot install the Node package: ${e.message}`);
  process.exit(1);
}
const { grpc } = kc;

// Flags for servers that have them: the metrics endpoint, when the server
// has one, is turned off so that servers started at once do not compete for
// its fixed default port.
// A server started without tables (the TLS cases) says that it means to,
// when it knows the flag.
const helpfull = new Map();
function extraFlags(binary, ctmDir) {
  if (!helpfull.has(binary)) {
    const help = spawnSync(binary, ['--helpfull'], { encoding: 'utf8', timeout: 30000 });
    helpfull.set(binary, new Set((help.stdout || '').match(/--\w+/g) || []));
  }
  const known = helpfull.get(binary);
  const flags = known.has('--metrics_port') ? ['--metrics_port=-1'] : [];
  if (!ctmDir && known.has('--allow_no_tables')) flags.push('--allow_no_tables');
  return flags;
}

// kplan-server on 127.0.0.1 with a free port; logs to a temp file.
class ServerProcess {
  static start(binary, ctmDir, flags = []) {
    const logPath = path.join(fs.mkdtempSync(path.join(os.tmpdir(), 'kplan-server-')), 'log');
    const logFd = fs.openSync(logPath, 'w');
    const proc = spawn(binary, ['--host=127.0.0.1', '--port=0', `--ctm_dir=${ctmDir}`,
      '--log_level=info', '--drain_seconds=1', ...extraFlags(binary, ctmDir), ...flags],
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
    const table = kc.pickTable(await client.listTables(), 4, 'kplan-b4-d12');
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

test('cops on a map returns the shortest paths and the BFS path', async ({ client, table }) => {
  const rows = ['@@@@@@@@', '@......@', '@.@@.@.@', '@......@', '@.@.T@.@', '@@@@@@@@'];
  const text = `type octile\nheight 6\nwidth 8\nmap\n${rows.join('\n')}\n`;
  const request = kc.copsRequest(kc.mapWorld(text, [2, 2], [7, 5], 4), table,
      { k: 100, mode: 'exact' });
  request.includeBfsPath = true;
  const events = await collect(client.cops(request, 60));
  const solutions = events.filter((e) => e.event === 'solution').map((e) => e.solution);
  const summary = events[events.length - 1].summary;
  assert.equal(summary.stopReason, 'STOP_REASON_EXHAUSTED');
  assert.equal(summary.grid.horizon, 7);  // 8 moves from (2,2) to (7,5)
  assert.equal(solutions.length, 3);
  for (const s of solutions) {
    assert.equal(s.actions.length, 8);
    const last = s.cells[s.cells.length - 1];
    assert.deepEqual([last.x, last.y], [7, 5]);
  }
  assert.equal(summary.bfsPath.digits, '00000111');
  assert.throws(() => kc.mapWorld(text, [2, 2], [7, 5], 6), RangeError);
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

test('tls: true does not talk to a plaintext server', async ({ server }) => {
  // { tls: true } alone makes a TLS channel: the plaintext server, which
  // answers a plaintext caller, is unreachable through it.
  assert.ok((await serverInfo(server.address)).version);
  await assertUnavailable(server.address, { tls: true });
});

test('the installed example prints solutions as they arrive', async ({ table, server }) => {
  const stdout = execFileSync(process.execPath,
      [path.join(installed.packageDir, 'cops_example.js'),
        `--server=${server.address}`, `--table=${table}`, '--k=3'],
      { encoding: 'utf8', timeout: 120000, cwd: installed.project });
  const lines = stdout.trim().split('\n');
  assert.deepEqual(lines.filter((l) => l.startsWith('#')).map((l) => l.split(' ')[0]),
      ['#1', '#2', '#3']);
  assert.ok(lines.at(-1).startsWith('summary: STOP_REASON_FOUND_K'), stdout);
});

test('the kplan-cops-example bin exits 0 on a budget stop', async ({ table, server }) => {
  const bin = path.join(installed.project, 'node_modules', '.bin', 'kplan-cops-example');
  const run = spawnSync(bin, [`--server=${server.address}`, `--table=${table}`, '--size=12',
    '--mode=exact', '--k=100000', '--max_nodes=5000'],
  { encoding: 'utf8', timeout: 120000, cwd: installed.project });
  assert.equal(run.status, 0, `${run.error ?? ''}${run.stderr}`);
  const lines = run.stdout.trim().split('\n');
  assert.ok(lines.some((l) => l.startsWith('#1 ')), run.stdout);
  assert.ok(lines.at(-1).startsWith('summary: STOP_REASON_NODE_LIMIT'), run.stdout);
  assert.match(run.stderr, /stopped at its budget/);
});

test('the installed example exits 1 on an RPC error', async ({ server }) => {
  const run = spawnSync(process.execPath, [path.join(installed.packageDir, 'cops_example.js'),
    `--server=${server.address}`, '--table=no-such-table', '--k=3'],
  { encoding: 'utf8', timeout: 120000, cwd: installed.project });
  assert.equal(run.status, 1, run.stdout + run.stderr);
  assert.match(run.stderr, /^cops: INVALID_ARGUMENT: .*estimator\.table/);
});

test('the package is the installed tarball, with its protos and declarations', async () => {
  // Loaded from the project's node_modules, the protos from its own folder.
  const main = require.resolve('kplan-client', { paths: [installed.project] });
  assert.equal(main, path.join(installed.packageDir, 'kplan_client.js'));
  assert.equal(fs.realpathSync(main), main, 'a copy, not a link to the source');
  assert.equal(kc.PROTO_DIR, path.join(installed.packageDir, 'proto'));
  assert.deepEqual(kc.PROTO_FILES, PROTOS);
  const files = installed.packed.files.map((f) => f.path).sort();
  for (const proto of PROTOS) {
    assert.ok(files.includes(`proto/${proto}`), `${proto} not packed: ${files}`);
    assert.ok(fs.existsSync(path.join(installed.packageDir, 'proto', proto)));
    // One declaration file per input .proto, with its ProtoGrpcType.
    assert.ok(files.includes(`types/${path.basename(proto, '.proto')}.d.ts`), proto);
  }
  // A declaration for every message and enum of the protos.
  for (const proto of PROTOS) {
    const text = fs.readFileSync(path.join(args.proto, proto), 'utf8');
    for (const [, name] of text.matchAll(/^(?:message|enum) (\w+)/gm)) {
      assert.ok(files.includes(`types/kplan/v1/${name}.d.ts`), `${name} has no declaration`);
    }
  }
  for (const name of ['kplan_client.js', 'kplan_client.d.ts', 'cops_example.js', 'package.json',
    'README.md', 'types/kplan/v1/index.d.ts']) {
    assert.ok(files.includes(name), `${name} not packed`);
  }
  // Nothing else: no sources of the types, build script, lock or modules.
  const top = ['README.md', 'package.json', 'kplan_client.js', 'kplan_client.d.ts',
    'cops_example.js'];
  assert.deepEqual(files.filter((f) => !top.includes(f) &&
      !/^proto\/kplan\/v1\/\w+\.proto$/.test(f) && !/^types\/[\w/]+\.d\.ts$/.test(f)), []);
  const manifest = JSON.parse(fs.readFileSync(path.join(installed.packageDir, 'package.json'), 'utf8'));
  assert.notEqual(manifest.private, true);
  assert.equal(manifest.types, 'kplan_client.d.ts');
  // The installed package's messages have the fields the protos have.
  const summary = fs.readFileSync(
      path.join(installed.packageDir, 'types', 'kplan', 'v1', 'Summary.d.ts'), 'utf8');
  assert.match(summary, /'stopReason': \(_kplan_v1_StopReason__Output\)/);
});

test('packing without the protos fails clearly', async () => {
  // client/node alone: no ../../proto beside it.
  const lonely = path.join(installed.work, 'lonely', 'node');
  fs.cpSync(path.join(installed.work, 'checkout', 'client', 'node'), lonely, {
    recursive: true, filter: (from) => path.basename(from) !== 'node_modules',
  });
  const build = spawnSync(process.execPath, [path.join(lonely, 'scripts', 'build.js')],
      { cwd: lonely, encoding: 'utf8', timeout: 60000,
        env: { ...process.env, KPLAN_PROTO_DIR: '' } });
  assert.equal(build.status, 1, build.stdout + build.stderr);
  // It names where it looked: ../../proto from the package.
  const looked = path.join(installed.work, 'proto', 'kplan', 'v1');
  assert.ok(build.stderr.includes(`no .proto files of the kplan.v1 API in ${looked} `),
      build.stderr);
  assert.ok(!fs.existsSync(path.join(lonely, 'proto')));
});

// Two TypeScript files against the installed declarations: budget.ts, the
// README's example typed (stream COPS and tell a budget stop), which must
// compile, and wrong.ts, whose every line but the first and last is wrong in
// a way only real declarations catch. One tsc run for both (it emits
// budget.js despite wrong.ts's errors), with the compiler of client/node's
// devDependencies and Node's types from there. --skipLibCheck (checking
// @types/node and grpc-js's declarations triples the time): a broken
// declaration of the package would turn its types into `any`, and wrong.ts
// would then compile.
const TS_WRONG = [
  "import { copsRequest, eval1Room, connect, v1 } from 'kplan-client';",
  "copsRequest(eval1Room(10, 4), 'kplan-b4-d12', { mode: 'fast' });",
  "const reason: v1.StopReason__Output = 'STOP_REASON_SOMETIMES';",
  'const nodes: string = ({} as v1.Progress__Output).nodesExpanded;',
  "connect('127.0.0.1:1').listTables().then((t) => t[0].alphabett);",
  'eval1Room(10, 6);',
  'export { reason, nodes };',
];
const TS_BUDGET = `
import { connect, copsRequest, eval1Room, stoppedOnBudget, grpc, v1 } from 'kplan-client';

async function main(address: string, table: string): Promise<number> {
  const client = connect(address);
  const call = client.cops(copsRequest(eval1Room(12, 4), table,
      { k: 100000, mode: 'exact', maxNodes: 5000 }), 60);
  const ranks: number[] = [];
  let summary: v1.Summary__Output | null = null;
  try {
    for await (const response of call) {
      if (response.event === 'solution' && response.solution) ranks.push(response.solution.rank);
      if (response.event === 'summary') summary = response.summary ?? null;
    }
  } catch (e) {
    const err = e as grpc.ServiceError;
    console.error(err.code === grpc.status.CANCELLED ? 'cancelled' : err.details);
    return 1;
  } finally {
    client.close();
  }
  if (summary === null) return 1;
  const reason: v1.StopReason__Output = summary.stopReason;
  console.log(JSON.stringify({ ranks, reason, budget: stoppedOnBudget(summary) }));
  return 0;
}

main(process.argv[2], process.argv[3]).then((code) => { process.exitCode = code; });
`;
let compiled = null;
function compileTypeScript() {
  if (compiled) return compiled;
  const dir = installed.project;
  fs.writeFileSync(path.join(dir, 'budget.ts'), TS_BUDGET);
  fs.writeFileSync(path.join(dir, 'wrong.ts'), `${TS_WRONG.join('\n')}\n`);
  const compiler = path.join(args.client, 'node_modules', 'typescript', 'bin', 'tsc');
  const run = spawnSync(process.execPath, [compiler, '--strict', '--skipLibCheck',
    '--target', 'es2022', '--module', 'commonjs', '--moduleResolution', 'node', '--types', 'node',
    '--typeRoots', path.join(args.client, 'node_modules', '@types'), '--outDir', 'out',
    'budget.ts', 'wrong.ts'], { cwd: dir, encoding: 'utf8', timeout: 120000 });
  if (run.error) throw run.error;
  // file -> [line, ...] of the errors tsc reports.
  const errors = new Map();
  for (const [, file, line] of run.stdout.matchAll(/^(\S+\.ts)\((\d+),\d+\): error TS\d+/gm)) {
    errors.set(file, [...(errors.get(file) ?? []), Number(line)]);
  }
  compiled = { status: run.status, output: run.stdout + run.stderr, errors };
  return compiled;
}

test('a TypeScript program compiles against the declarations and runs', async ({ table, server }) => {
  const { errors, output } = compileTypeScript();
  assert.deepEqual([...errors.keys()].filter((file) => file !== 'wrong.ts'), [], output);
  const out = execFileSync(process.execPath, [path.join('out', 'budget.js'), server.address, table],
      { cwd: installed.project, encoding: 'utf8', timeout: 120000 });
  const result = JSON.parse(out);
  assert.equal(result.reason, 'STOP_REASON_NODE_LIMIT');
  assert.equal(result.budget, true);
  assert.ok(result.ranks.length >= 1);
  assert.deepEqual(result.ranks, result.ranks.map((_, i) => i + 1));
});

test('mistyped TypeScript does not compile against the declarations', async () => {
  const { status, errors, output } = compileTypeScript();
  assert.notEqual(status, 0, output);
  assert.deepEqual([...new Set(errors.get('wrong.ts'))].sort((x, y) => x - y),
      [2, 3, 4, 5, 6], output);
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
    // A plaintext caller is refused, and so is TLS with the system's CAs
    // ({ tls: true } alone), which did not sign the server's certificate.
    await assertUnavailable(server.address);
    await assertUnavailable(server.address, { tls: true });
    assert.throws(() => kc.channelCredentials({ tls: false, caFile }), RangeError);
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
    fs.rmSync(installed.work, { recursive: true, force: true });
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
        const began = Date.now();
        await fn({ client, table, server, pki });
        console.log(`ok ${i + 1} - ${name} (${((Date.now() - began) / 1000).toFixed(1)} s)`);
      } catch (e) {
        failed++;
        console.log(`not ok ${i + 1} - ${name}\n${e.stack}`);
      }
    }
  } finally {
    client.close();
    await server.stop();
    if (pki) pki.remove();
    fs.rmSync(installed.work, { recursive: true, force: true });
  }
  console.log(`${tests.length - failed - skipped} of ${tests.length} passed` +
      (skipped ? `, ${skipped} skipped` : ''));
  return failed === 0 ? 0 : 1;
}

main().then((code) => { process.exitCode = code; }, (e) => {
  console.error(e.stack);
  process.exitCode = 1;
});
