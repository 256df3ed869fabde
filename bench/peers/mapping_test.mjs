// The frame and basis mappings of sh_frames.mjs, checked on the band-limited probe (every
// coefficient non-zero, of mixed signs and sizes): for three.js (in headless Chromium) and
// Babylon.js (in Node.js), on an equirect image and on six cube faces, the documented mapping
// brings the peer's coefficients to the exact ones, and no other of the 48 signed axis
// permutations does (so a wrong sign or a swapped axis fails the test).
//
//   node --test bench/peers/mapping_test.mjs   (env PEERS_BENCH: build/bin/peers-bench)
import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { ThreePeer } from './three_peer.mjs';
import { runBabylon } from './babylon_peer.mjs';
import { WORLD, babylonRadiance, relativeError, toPaperFrame } from './sh_frames.mjs';
import { makeProbes } from './ours.mjs';

const HERE = path.dirname(fileURLToPath(import.meta.url));
const PEERS_BENCH = process.env.PEERS_BENCH || path.resolve(HERE, '..', '..', 'build', 'bin', 'peers-bench');
const FACES = ['px', 'nx', 'py', 'ny', 'pz', 'nz'];
// Above each peer's own error at these sizes (measured: see the assertions' messages), below
// what any wrong mapping costs (a flipped sign of the smallest coefficient costs 2 x 0.2 / 6.5).
const TOLERANCE = 0.02;

let dir, exact, three;

before(async () => {
  assert.ok(fs.existsSync(PEERS_BENCH), `${PEERS_BENCH} is missing: build the peers-bench target`);
  dir = fs.mkdtempSync(path.join(os.tmpdir(), 'peers-mapping-'));
  exact = makeProbes(PEERS_BENCH, dir, [512], 64, null).band;
  three = await ThreePeer.start();
});

after(async () => {
  await three?.close();
  if (dir) fs.rmSync(dir, { recursive: true, force: true });
});

function signedPermutations() {
  const perms = [[0, 1, 2], [0, 2, 1], [1, 0, 2], [1, 2, 0], [2, 0, 1], [2, 1, 0]];
  const out = [];
  for (const p of perms) for (let s = 0; s < 8; ++s) {
    out.push([0, 1, 2].map((i) => [0, 1, 2].map((j) => (j === p[i] ? ((s >> i) & 1 ? -1 : 1) : 0))));
  }
  return out;
}

function same(a, b) {
  return a.every((row, i) => row.every((v, j) => v === b[i][j]));
}

// L: the peer's coefficients in the paper-form basis of its own world.
function checkMapping(label, L, world) {
  const errors = signedPermutations().map((R) => ({ R, error: relativeError(toPaperFrame(L, R), exact) }));
  const documented = errors.find((e) => same(e.R, world));
  assert.ok(documented.error < TOLERANCE, `${label}: the documented mapping leaves an error of ${documented.error.toExponential(2)}`);
  for (const e of errors) {
    if (same(e.R, world)) continue;
    assert.ok(e.error > 2 * TOLERANCE, `${label}: the wrong mapping ${JSON.stringify(e.R)} also fits (${e.error.toExponential(2)})`);
  }
  return documented.error;
}

function threeCoefficients(sh) {
  return Array.from({ length: 9 }, (_, k) => [sh[3 * k], sh[3 * k + 1], sh[3 * k + 2]]);
}

function babylonCoefficients(polynomial) {
  // Babylon's basis to the paper's form: its m-odd functions carry the Condon-Shortley sign.
  return babylonRadiance(polynomial).map((c, k) => ([1, 3, 5, 7].includes(k) ? c.map((v) => -v) : c));
}

test('three.js: equirect in the threejs frame (paper with x negated)', async () => {
  const t = await three.run([path.join(dir, 'band_512.hdr')], 'float', 0);
  const e = checkMapping('three equirect', threeCoefficients(t.sh), WORLD.three);
  console.log(`three.js equirect 512x256 (cube ${t.cube}): error ${e.toExponential(2)}`);
});

test('three.js: cube faces through HDRCubeTextureLoader and CubeCamera', async () => {
  const t = await three.run(FACES.map((f) => path.join(dir, 'band_faces_64', `${f}.hdr`)), 'float', 0);
  const e = checkMapping('three faces', threeCoefficients(t.sh), WORLD.three);
  console.log(`three.js faces 6x64x64: error ${e.toExponential(2)}`);
});

test('Babylon.js: equirect through PanoramaToCubeMapTools', () => {
  const t = runBabylon([path.join(dir, 'band_512.hdr')], Infinity, 0);
  const e = checkMapping('Babylon equirect', babylonCoefficients(t.polynomial), WORLD.babylonEquirect);
  console.log(`Babylon.js equirect 512x256 (cube ${t.cube}): error ${e.toExponential(2)}`);
});

test('Babylon.js: cube faces in the OpenGL cube-map table (the paper frame)', () => {
  const t = runBabylon(FACES.map((f) => path.join(dir, 'band_faces_64', `${f}.hdr`)), Infinity, 0);
  const e = checkMapping('Babylon faces', babylonCoefficients(t.polynomial), WORLD.babylonFaces);
  console.log(`Babylon.js faces 6x64x64: error ${e.toExponential(2)}`);
});
