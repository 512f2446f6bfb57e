#!/usr/bin/env node
// Prepares the package's generated files (run by `npm pack` as its prepack
// script, or by hand with `npm run build`):
//
//   proto/kplan/v1/*.proto   a copy of the API's .proto files, which the
//                            installed package loads from its own folder;
//   types/**/*.d.ts          TypeScript declarations of every message and of
//                            the service client, generated from them by
//                            proto-loader-gen-types (with the options
//                            kplan_client.js loads them with) and compiled to
//                            declarations by tsc.
//
// The .proto files come from $KPLAN_PROTO_DIR when set, else from the
// checkout's proto/ (../../proto from this package); neither is committed
// here. `npm run clean` (the postpack script) removes them again.
'use strict';

const { spawnSync } = require('node:child_process');
const fs = require('node:fs');
const path = require('node:path');

const PACKAGE_DIR = path.resolve(__dirname, '..');
const API = path.join('kplan', 'v1');
// The options of protoLoader.loadSync in kplan_client.js: the declarations
// describe the objects the client really sees.
const LOADER_OPTIONS = ['--longs=Number', '--enums=String', '--defaults', '--oneofs'];
const GENERATED = ['proto', 'types', '.types-src'];

function fail(message) {
  console.error(`kplan-client build: ${message}`);
  process.exit(1);
}

function sourceProtoDir() {
  const candidates = process.env.KPLAN_PROTO_DIR ?
    [['$KPLAN_PROTO_DIR', process.env.KPLAN_PROTO_DIR]] :
    [['the kplan checkout', path.resolve(PACKAGE_DIR, '..', '..', 'proto')]];
  for (const [, dir] of candidates) {
    if (protoNames(dir).length > 0) return dir;
  }
  fail(`no .proto files of the kplan.v1 API in ${candidates.map(([why, dir]) =>
    `${path.join(dir, API)} (${why})`).join(', ')}. Pack the package from a kplan ` +
      'checkout (client/node, with the API in ../../proto) or set KPLAN_PROTO_DIR to a ' +
      'folder holding kplan/v1/*.proto.');
}

// The API's .proto files in `dir`, as paths relative to it ('kplan/v1/x.proto').
function protoNames(dir) {
  try {
    return fs.readdirSync(path.join(dir, API)).filter((n) => n.endsWith('.proto')).sort()
        .map((n) => `${API.split(path.sep).join('/')}/${n}`);
  } catch {
    return [];
  }
}

// Runs a Node script of a dependency, from the package folder.
function runNode(script, args) {
  const run = spawnSync(process.execPath, [script, ...args],
      { cwd: PACKAGE_DIR, encoding: 'utf8' });
  if (run.error || run.status !== 0) {
    fail(`${path.basename(script)} ${args.join(' ')} failed ` +
        `(${run.error ?? `exit ${run.status}`}):\n${run.stdout}${run.stderr}`);
  }
}

function clean() {
  for (const name of GENERATED) {
    fs.rmSync(path.join(PACKAGE_DIR, name), { recursive: true, force: true });
  }
}

function build() {
  const from = sourceProtoDir();
  const names = protoNames(from);
  clean();
  for (const name of names) {
    const dest = path.join(PACKAGE_DIR, 'proto', name);
    fs.mkdirSync(path.dirname(dest), { recursive: true });
    fs.copyFileSync(path.join(from, name), dest);
  }

  // TypeScript sources of the types, in a folder inside the package so that
  // tsc resolves @grpc/grpc-js and @grpc/proto-loader from its node_modules.
  let genTypes;
  let tsc;
  try {
    genTypes = require.resolve('@grpc/proto-loader/build/bin/proto-loader-gen-types.js');
    tsc = require.resolve('typescript/bin/tsc');
  } catch (e) {
    fail(`${e.message}\n(run "npm ci" in ${PACKAGE_DIR} first: packing needs the ` +
        'devDependencies)');
  }
  const src = path.join(PACKAGE_DIR, '.types-src');
  runNode(genTypes, [...LOADER_OPTIONS, '--includeComments', '--grpcLib=@grpc/grpc-js',
    '-I', 'proto', '-O', '.types-src', ...names]);
  // One module with every message, enum and the service of kplan.v1.
  const modules = fs.readdirSync(path.join(src, API)).filter((n) => n.endsWith('.ts')).sort();
  fs.writeFileSync(path.join(src, API, 'index.ts'),
      '// Every message, enum and service of kplan.v1 (generated).\n' +
      modules.map((n) => `export * from './${path.basename(n, '.ts')}';\n`).join(''));
  const inputs = [];
  const walk = (dir) => {
    for (const entry of fs.readdirSync(dir, { withFileTypes: true })) {
      const p = path.join(dir, entry.name);
      if (entry.isDirectory()) walk(p);
      else if (entry.name.endsWith('.ts')) inputs.push(path.relative(PACKAGE_DIR, p));
    }
  };
  walk(src);
  runNode(tsc, ['--declaration', '--emitDeclarationOnly', '--strict', '--skipLibCheck',
    '--target', 'es2020', '--module', 'commonjs', '--moduleResolution', 'node',
    '--types', 'node', '--rootDir', '.types-src', '--outDir', 'types', ...inputs.sort()]);
  fs.rmSync(src, { recursive: true, force: true });
  const declarations = fs.readdirSync(path.join(PACKAGE_DIR, 'types', API)).length;
  console.error(`kplan-client build: ${names.length} protos from ${from}, ` +
      `${declarations} declaration files in types/${API.split(path.sep).join('/')}`);
}

if (process.argv[2] === 'clean') clean();
else build();
