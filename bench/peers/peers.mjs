// bench/peers driver (bench/peers/README.md): every tool on every probe, medians, errors in
// the paper frame, bench/out/peers.md and bench/out/peers_error_time.svg.
//
//   node bench/peers/peers.mjs [--quick | --smoke] [--build DIR] [--out DIR] [--probes DIR]
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { ThreePeer } from './three_peer.mjs';
import { BABYLON_DEFAULT_CLAMP, runBabylon, runBabylonProcess, babylonVersion } from './babylon_peer.mjs';
import { babylonToPaper, relativeError, threeToPaper } from './sh_frames.mjs';
import { makeProbes, reference, runLibrary, runProbeSh } from './ours.mjs';
import { markdown, median, svg, TOOLS } from './report.mjs';

const HERE = path.dirname(fileURLToPath(import.meta.url));
const REPO = path.resolve(HERE, '..', '..');

function parseArgs(argv) {
  const o = { quick: false, smoke: false, build: path.join(REPO, 'build'), out: path.join(REPO, 'bench', 'out'),
    probes: path.resolve(REPO, '..', 'shared', 'probes') };
  for (let i = 0; i < argv.length; ++i) {
    const a = argv[i];
    if (a === '--quick') o.quick = true;
    else if (a === '--smoke') o.smoke = true;
    else if (a === '--from' && i + 1 < argv.length) o.from = path.resolve(argv[++i]);
    else if (['--build', '--out', '--probes'].includes(a) && i + 1 < argv.length) o[a.slice(2)] = path.resolve(argv[++i]);
    else throw new Error(`usage: peers.mjs [--quick | --smoke | --from peers.json] [--build DIR] [--out DIR] [--probes DIR] (not ${a})`);
  }
  return o;
}

const REAL_PROBES = ['adams_place_bridge_1k.hdr', 'rooitou_park_1k.hdr', 'st_fagans_interior_1k.hdr'];
const FACES = ['px', 'nx', 'py', 'ny', 'pz', 'nz'];

function machine() {
  const cpus = os.cpus();
  return `${cpus[0]?.model?.trim() || 'unknown CPU'}, ${cpus.length} cores, ${(os.totalmem() / 2 ** 30).toFixed(0)} GiB, ${os.type()} ${os.release()}`;
}

function load() {
  return os.loadavg().map((v) => v.toFixed(2)).join(' ');
}

function log(s) {
  process.stdout.write(`${s}\n`);
}

// The probes: synthetic (generated into the build folder, exact coefficients), real (the
// oracle), one cube-face set (re-encoded as .hdr faces, the oracle).
function cases(o, peersBench) {
  const sizes = o.smoke ? [256] : o.quick ? [1024, 2048] : [1024, 2048, 4096];
  const dir = path.join(o.build, 'peers-probes');
  const cubeSource = path.join(o.probes, 'debevec', 'grace_cube');
  const haveShared = fs.existsSync(cubeSource) && !o.smoke;
  const exact = makeProbes(peersBench, dir, sizes, o.smoke ? 32 : 128, haveShared ? cubeSource : null);
  const list = [];
  for (const w of sizes) {
    list.push({ probe: 'band-limited', size: `${w}x${w / 2}`, paths: [path.join(dir, `band_${w}.hdr`)], exact: exact.band, layout: 'equirect' });
    list.push({ probe: 'sky + 5e4 sun', size: `${w}x${w / 2}`, paths: [path.join(dir, `sun_${w}.hdr`)], exact: exact.sun, layout: 'equirect' });
  }
  if (o.smoke) {
    list.push({ probe: 'band-limited faces', size: '6x32x32', paths: FACES.map((f) => path.join(dir, 'band_faces_32', `${f}.hdr`)), exact: exact.band, layout: 'faces' });
  }
  if (!o.smoke) {
    // Small probes: the oracle on the pixels is the reference (the analytic coefficients would
    // measure the pixelisation, not the projection).
    list.push({ probe: 'sky + 5e4 sun (small)', size: '64x32', paths: [path.join(dir, 'sun_64.hdr')], layout: 'equirect' });
    list.push({ probe: 'band-limited faces (small)', size: '6x16x16', paths: FACES.map((f) => path.join(dir, 'band_faces_16', `${f}.hdr`)), layout: 'faces' });
  }
  if (haveShared) {
    for (const name of REAL_PROBES) {
      const file = path.join(o.probes, 'polyhaven', name);
      if (fs.existsSync(file)) list.push({ probe: name.replace('_1k.hdr', ''), size: '1024x512', paths: [file], layout: 'equirect' });
    }
    list.push({ probe: 'grace_cube (faces)', size: '6x256x256', paths: FACES.map((f) => path.join(dir, 'cube_faces', `${f}.hdr`)), layout: 'faces' });
  } else if (!o.smoke) {
    log(`NOTE: ${o.probes} is absent: the real probes and the cube-face set are left out`);
  }
  return list;
}

function row(tool, variant, c, timing, L, reference, extra = {}) {
  return { tool, variant, probe: c.probe, size: c.size, e2e: median(timing.e2e), proj: median(timing.proj),
    error: relativeError(L, reference), L, ...extra };
}

async function measure(c, tools, runs) {
  const ref = c.exact ?? reference(tools.peersBench, c.paths).L;
  const rows = [];
  for (const variant of ['half', 'float']) {
    const t = await tools.three.run(c.paths, variant, runs);
    const L = threeToPaper(t.sh);
    const unbiased = L.map((ch) => ch.map((v) => (v * 255) / 256));
    rows.push(row('three', variant === 'half' ? 'default (HDRLoader HalfFloatType)' : 'FloatType', c, t, L, ref, {
      errorUnbiased: relativeError(unbiased, ref), shape: variant === 'half' ? 'circle' : 'square',
      notes: `cube ${t.cube}`,
    }));
  }
  for (const [variant, clamp] of [[`default (clamp ${BABYLON_DEFAULT_CLAMP})`, BABYLON_DEFAULT_CLAMP], ['clamp raised', Infinity]]) {
    const t = runBabylon(c.paths, clamp, runs);
    rows.push(row('babylon', variant, c, t, babylonToPaper(t.polynomial, c.layout), ref, {
      shape: clamp === BABYLON_DEFAULT_CLAMP ? 'circle' : 'square', notes: `cube ${t.cube}`,
    }));
  }
  {
    const t = runBabylonProcess(c.paths, runs);
    rows.push(row('babylon', 'new process per run (default clamp)', c, t, babylonToPaper(t.polynomial, c.layout), ref, {
      shape: 'circle', notes: `cube ${t.cube}; node start, import, read, compute, print`,
    }));
  }
  const lib = runLibrary(tools.peersBench, c.paths, runs);
  rows.push(row('seed', 'our decoder + trig loop, 1 thread', c, lib.seed, lib.seed.L, ref));
  for (const variant of ['default', 'double']) {
    const t = runProbeSh(tools.probeSh, c.paths, variant, runs);
    rows.push(row('probeSh', variant === 'default' ? 'default' : '--precision double', c, t, t.L, ref, {
      shape: variant === 'default' ? 'circle' : 'square', notes: 'new process per run',
    }));
  }
  rows.push(row('library', 'default (analyzeProbe)', c, lib.lib_default, lib.lib_default.L, ref, { shape: 'circle' }));
  rows.push(row('library', 'fastest (no error model)', c, lib.lib_fastest, lib.lib_fastest.L, ref, { shape: 'square' }));
  return { rows, floor: c.exact ? relativeError(reference(tools.peersBench, c.paths).L, c.exact) : null };
}

function ratio(a, b) {
  return a / b >= 10 ? (a / b).toFixed(0) : (a / b).toFixed(1);
}

// Whether a row is timed as a whole new process per run (probe-sh, Babylon.js's script), or as a
// call inside a process already running with its code loaded (the library, Babylon.js's call,
// three.js in its page, the trig loop): a process start (~3-8 ms here) is in the one and not in
// the other, so each of ours is compared with the peers timed the same way first.
function isProcess(r) {
  return r.tool === 'probeSh' || (r.tool === 'babylon' && r.variant.startsWith('new process'));
}

// One line per case: ours (library default) against each peer's default; then, per case, the
// peers' points that beat ours (library default or probe-sh default) in time or in error: timed
// the same way, then (time only) timed the other way.
function summarise(allRows) {
  const lines = ['## Summary', ''];
  const byCase = new Map();
  for (const r of allRows) {
    const key = `${r.probe} ${r.size}`;
    if (!byCase.has(key)) byCase.set(key, []);
    byCase.get(key).push(r);
  }
  const wins = [], across = [];
  const isPeer = (p) => ['three', 'babylon', 'seed'].includes(p.tool);
  const name = (p) => `${TOOLS[p.tool].name} ${p.variant}`;
  for (const [key, rows] of byCase) {
    const ours = rows.find((r) => r.tool === 'library' && r.variant.startsWith('default'));
    const cli = rows.find((r) => r.tool === 'probeSh' && r.variant === 'default');
    const parts = [];
    for (const peer of ['three', 'babylon', 'seed']) {
      const p = rows.find((r) => r.tool === peer);
      parts.push(`${TOOLS[peer].name} ${p.e2e.toFixed(0)} ms (${ratio(p.e2e, ours.e2e)}x), error ${p.error.toExponential(1)}`);
    }
    const babylonProcess = rows.find((r) => r.tool === 'babylon' && isProcess(r));
    const asProcess = babylonProcess ? `, Babylon.js as a process ${babylonProcess.e2e.toFixed(0)} ms` : '';
    lines.push(`- **${key}**: ours ${ours.e2e.toFixed(1)} ms from bytes (probe-sh ${cli.e2e.toFixed(0)} ms with process start${asProcess}), ` +
      `error ${ours.error.toExponential(1)}; ${parts.join('; ')}.`);
    for (const q of [ours, cli]) {
      const same = rows.filter((p) => isPeer(p) && isProcess(p) === isProcess(q));
      const faster = same.filter((p) => p.e2e < q.e2e);
      const better = rows.filter((p) => isPeer(p) && p.error < q.error);
      if (faster.length) wins.push(`${key}: faster end-to-end than ${TOOLS[q.tool].name} (${q.e2e.toFixed(1)} ms): ` +
        faster.map((p) => `${name(p)} ${p.e2e.toFixed(1)} ms`).join(', '));
      if (better.length) wins.push(`${key}: more accurate than ${TOOLS[q.tool].name} (${q.error.toExponential(1)}): ` +
        better.map((p) => `${name(p)} ${p.error.toExponential(1)}`).join(', '));
      const other = rows.filter((p) => isPeer(p) && isProcess(p) !== isProcess(q) && p.e2e < q.e2e);
      if (other.length) across.push(`${key}: ${TOOLS[q.tool].name} (${q.e2e.toFixed(1)} ms${isProcess(q) ? ', a new process' : ''}) ` +
        `against ${other.map((p) => `${name(p)} ${p.e2e.toFixed(1)} ms`).join(', ')}`);
    }
  }
  lines.push('', '### Where a peer wins a point, timed the same way (reasons in docs/performance.md)', '');
  if (!wins.length) lines.push('Nowhere in this run.');
  else lines.push(...wins.map((w) => `- ${w}`));
  lines.push('', '### Faster, timed the other way (a call inside a running process against a new process)', '');
  if (!across.length) lines.push('Nowhere in this run.');
  else lines.push(...across.map((w) => `- ${w}`));
  return lines;
}

async function main() {
  const o = parseArgs(process.argv.slice(2));
  if (o.from) {
    const saved = JSON.parse(fs.readFileSync(o.from, 'utf8'));
    o.quick = saved.context.quick;
    return write(o, saved.context, saved.rows);
  }
  const runs = o.smoke ? 1 : o.quick ? 3 : 7;
  const tools = { probeSh: path.join(o.build, 'bin', 'probe-sh'), peersBench: path.join(o.build, 'bin', 'peers-bench') };
  for (const t of Object.values(tools)) if (!fs.existsSync(t)) throw new Error(`${t} is missing: build it first (script/build)`);
  const threeVersion = JSON.parse(fs.readFileSync(path.join(HERE, 'node_modules', 'three', 'package.json'))).version;
  const context = { quick: o.quick, smoke: o.smoke, runs, date: new Date().toISOString(), machine: machine(), loadStart: load(),
    versions: { node: process.versions.node, three: threeVersion, babylon: babylonVersion() }, floors: [] };
  log(`machine: ${context.machine}`);
  log(`load average: ${context.loadStart}`);
  log(`node ${context.versions.node}, three ${threeVersion}, @babylonjs/core ${context.versions.babylon}`);
  tools.three = await ThreePeer.start();
  context.versions.chromium = tools.three.info.chromium;
  context.versions.webgl = tools.three.info.renderer;
  log(`chromium ${context.versions.chromium}, WebGL ${context.versions.webgl}`);
  const rows = [];
  try {
    for (const c of cases(o, tools.peersBench)) {
      log(`${c.probe} ${c.size} ...`);
      const m = await measure(c, tools, runs);
      for (const r of m.rows) log(`  ${TOOLS[r.tool].name.padEnd(20)} ${r.variant.padEnd(42)} ${r.e2e.toFixed(2).padStart(9)} ms  proj ${r.proj.toFixed(2).padStart(9)} ms  error ${r.error.toExponential(2)}`);
      if (m.floor !== null) context.floors.push(`${c.probe} ${c.size}: the file itself (RGBE, the oracle on our decode against the exact coefficients) is off by ${m.floor.toExponential(1)}`);
      rows.push(...m.rows);
    }
  } finally {
    await tools.three.close();
  }
  context.loadEnd = load();
  fs.mkdirSync(o.out, { recursive: true });
  fs.writeFileSync(path.join(o.out, 'peers.json'), JSON.stringify({ context, rows }, null, 1));
  write(o, context, rows);
  log(`load average at end: ${context.loadEnd}`);
}

// The table and the plot from measured rows (also from a saved peers.json: --from).
function write(o, context, rows) {
  context.summary = summarise(rows);
  fs.mkdirSync(o.out, { recursive: true });
  fs.writeFileSync(path.join(o.out, 'peers.md'), markdown(rows, context));
  const panelOf = (probe, size) => ({ title: `${probe} ${size}`, rows: rows.filter((r) => r.probe === probe && r.size === size) });
  const mid = context.smoke ? '256x128' : '2048x1024';
  const panels = [panelOf('band-limited', mid), panelOf('sky + 5e4 sun', mid), panelOf('rooitou_park', '1024x512'),
    panelOf('grace_cube (faces)', '6x256x256'), panelOf('band-limited faces', '6x32x32')].filter((p) => p.rows.length);
  fs.writeFileSync(path.join(o.out, 'peers_error_time.svg'), svg(panels, `SH projection, error against time: ours beside three.js and Babylon.js (${context.runs} runs, medians)`));
  log(`wrote ${path.join(o.out, 'peers.md')} and ${path.join(o.out, 'peers_error_time.svg')}`);
}

main().catch((e) => {
  process.stderr.write(`peers: ${e.stack || e.message}\n`);
  process.exit(1);
});
