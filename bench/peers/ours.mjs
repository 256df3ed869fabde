// Our side: probe-sh end to end (a fresh process per run: start, file read, decode, projection,
// document, JSON) and peers-bench (library calls from bytes in memory, the per-pixel trig loop, the
// oracle, the synthetic probes). Coefficients in the paper frame.
import { spawnSync } from 'node:child_process';
import { performance } from 'node:perf_hooks';

function run(command, args) {
  const r = spawnSync(command, args, { encoding: 'utf8', maxBuffer: 64 << 20 });
  if (r.error) throw new Error(`${command}: ${r.error.message}`);
  if (r.status !== 0) throw new Error(`${command} ${args.join(' ')} exited ${r.status}: ${r.stderr.trim()}`);
  return r.stdout;
}

function inputArgs(paths) {
  return paths.length === 6 ? ['--faces', ...paths] : paths;
}

// variant: 'default' or 'double' (--precision double). One warm-up run, then `runs`.
export function runProbeSh(probeSh, paths, variant, runs) {
  const args = ['--frame', 'paper'];
  if (variant === 'double') args.push('--precision', 'double');
  if (paths.length === 6) args.push('--layout', 'faces');
  args.push(...paths);
  let doc = JSON.parse(run(probeSh, args));
  const e2e = [], proj = [];
  for (let i = 0; i < runs; ++i) {
    const t0 = performance.now();
    const out = run(probeSh, args);
    e2e.push(performance.now() - t0);
    doc = JSON.parse(out);
    proj.push(doc.timings_ms.project);
  }
  return { e2e, proj, L: doc.coefficients };
}

// { lib_default, lib_fastest, seed }: each { e2e, proj, L } (times per run, ms).
export function runLibrary(peersBench, paths, runs) {
  const out = JSON.parse(run(peersBench, ['time', String(runs), ...inputArgs(paths)]));
  for (const key of Object.keys(out)) out[key] = { e2e: out[key].e2e_ms, proj: out[key].proj_ms, L: out[key].L };
  return out;
}

export function reference(peersBench, paths) {
  return JSON.parse(run(peersBench, ['reference', ...inputArgs(paths)]));
}

export function makeProbes(peersBench, dir, sizes, face, cubeFrom) {
  const args = ['probes', dir, '--sizes', sizes.join(','), '--face', String(face)];
  if (cubeFrom) args.push('--cube-from', cubeFrom);
  return JSON.parse(run(peersBench, args));
}
