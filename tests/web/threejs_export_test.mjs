// The `threejs` export checked with the real three.js package: probe-sh --format threejs is
// loaded through THREE.ObjectLoader (and sh.fromArray), and LightProbe.sh.getIrradianceAt(n)
// must equal our E(n) = n^T M n (the document's threejs-frame matrices) at 26 normals.
// three.js's getIrradianceAt returns E(n) itself (no 1/pi: its BRDF_Lambert divides by pi
// later), so the two are compared as they are.
//
// usage: node threejs_export_test.mjs PROBE_SH [SHARED_PROBES_DIR]
import { mkdtempSync, existsSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import * as THREE from 'three';
import { probeShJson as runProbeSh, writeSyntheticProbe } from './export_test_support.mjs';

const [probeSh, sharedDir] = process.argv.slice(2);
if (!probeSh) {
  console.error('usage: node threejs_export_test.mjs PROBE_SH [SHARED_PROBES_DIR]');
  process.exit(2);
}
const TOLERANCE = 1e-5; // relative to the largest |E| of the channel over the normals

let failures = 0;
function check(ok, message) {
  if (!ok) {
    failures++;
    console.error('FAIL: ' + message);
  }
}

function normals26() {
  const n = [];
  for (let x = -1; x <= 1; x++)
    for (let y = -1; y <= 1; y++)
      for (let z = -1; z <= 1; z++)
        if (x || y || z) n.push(new THREE.Vector3(x, y, z).normalize());
  return n;
}

// E(n) = v^T M v, v = (x, y, z, 1), M column-major as in the probe document.
function quadraticForm(m, n) {
  const v = [n.x, n.y, n.z, 1];
  let e = 0;
  for (let col = 0; col < 4; col++)
    for (let row = 0; row < 4; row++) e += v[row] * m[col * 4 + row] * v[col];
  return e;
}

// E(n) = sum_k E_k Y_k(n) (eq. 11) from the document's `irradiance`, our basis (no Condon-Shortley).
function seriesIrradiance(E, n, c) {
  const { x, y, z } = n;
  const Y = [0.282095, 0.488603 * y, 0.488603 * z, 0.488603 * x, 1.092548 * x * y, 1.092548 * y * z,
    0.315392 * (3 * z * z - 1), 1.092548 * x * z, 0.546274 * (x * x - y * y)];
  return E.reduce((sum, e, k) => sum + e[c] * Y[k], 0);
}

function probeShJson(args) {
  return runProbeSh(probeSh, args);
}

function checkProbe(file) {
  const doc = probeShJson(['--frame', 'threejs', file]);
  for (const frame of ['threejs', 'paper']) {
    // The export is in three.js's frame whatever frame was requested.
    const json = probeShJson(['--format', 'threejs', '--frame', frame, file]);
    const loaded = new THREE.ObjectLoader().parse(json);
    check(loaded.isLightProbe === true, `${file} (${frame}): ObjectLoader did not build a LightProbe`);
    const fromArray = new THREE.LightProbe();
    fromArray.sh.fromArray(json.sh);
    fromArray.intensity = json.intensity;
    const probes = [['ObjectLoader.parse', loaded], ['sh.fromArray', fromArray]];
    if (typeof THREE.LightProbe.prototype.fromJSON === 'function')
      probes.push(['LightProbe.fromJSON', new THREE.LightProbe().fromJSON(json)]);
    const references = [
      ['n^T M n of the document matrices', (n, c) => quadraticForm(doc.matrices['rgb'[c]], n)],
      ['sum E_k Y_k of the document irradiance', (n, c) => seriesIrradiance(doc.irradiance, n, c)],
    ];
    for (const [how, probe] of probes) {
      for (const [what, reference] of references) {
        const maxRef = [0, 0, 0], maxDiff = [0, 0, 0];
        for (const n of normals26()) {
          const got = probe.sh.getIrradianceAt(n, new THREE.Vector3()).multiplyScalar(probe.intensity);
          [got.x, got.y, got.z].forEach((g, c) => {
            const want = reference(n, c);
            maxRef[c] = Math.max(maxRef[c], Math.abs(want));
            maxDiff[c] = Math.max(maxDiff[c], Math.abs(g - want));
          });
        }
        const worst = Math.max(...maxDiff.map((d, c) => d / maxRef[c]));
        const line = `${file} frame=${frame} ${how} vs ${what}: max relative error ${worst.toExponential(2)} over 26 normals`;
        check(worst <= TOLERANCE, `${line} > ${TOLERANCE}`);
        if (worst <= TOLERANCE) console.log('ok ' + line);
      }
    }
  }
}

// rotate=DEG: the export of the turned probe, read by three.js, lights n as the unturned one
// lights R^-1 n, with R = three's own Matrix4.makeRotationY(DEG * pi / 180).
function checkRotation(file, degrees) {
  const plain = new THREE.ObjectLoader().parse(probeShJson(['--format', 'threejs', file]));
  const turned = new THREE.ObjectLoader().parse(probeShJson(['--format', 'threejs', '--rotate', String(degrees), file]));
  const R = new THREE.Matrix3().setFromMatrix4(new THREE.Matrix4().makeRotationY(degrees * Math.PI / 180));
  const Rinv = R.clone().transpose();
  let maxRef = 0, maxDiff = 0;
  for (const n of normals26()) {
    const got = turned.sh.getIrradianceAt(n, new THREE.Vector3());
    const want = plain.sh.getIrradianceAt(n.clone().applyMatrix3(Rinv), new THREE.Vector3());
    maxRef = Math.max(maxRef, want.length());
    maxDiff = Math.max(maxDiff, got.clone().sub(want).length());
  }
  // 1e-6: getIrradianceAt's six-digit constants are not exactly rotation invariant (ours are,
  // to 1e-9: tests/core/sh_rotation_test.cpp).
  const line = `${file} rotate=${degrees}: E_rot(n) vs E(R^-1 n), R = THREE.Matrix4.makeRotationY: ${(maxDiff / maxRef).toExponential(2)}`;
  check(maxDiff / maxRef <= 1e-6, `${line} > 1e-6`);
  if (maxDiff / maxRef <= 1e-6) console.log('ok ' + line);
}

// sun=1: a Group of the residual LightProbe and a DirectionalLight; the light's direction
// (position toward its target) is the document's sun, its colour * intensity the irradiance
// (to the 8 bits of three's colour from the hex), and the LightProbe the document's residual.
function checkSun(file) {
  const doc = probeShJson(['--frame', 'threejs', '--sun', '1', file]);
  const json = probeShJson(['--format', 'threejs', '--sun', '1', file]);
  const group = new THREE.ObjectLoader().parse(json);
  if (!doc.sun) {
    check(json.sun === null && group.isLightProbe === true, `${file}: sun=1 without a sun must export the probe alone`);
    console.log(`ok ${file}: no sun (${doc.stats.sun.reason})`);
    return;
  }
  const light = group.children.find((c) => c.isDirectionalLight);
  const probe = group.children.find((c) => c.isLightProbe);
  check(light && probe, `${file}: sun=1 export is not a DirectionalLight beside a LightProbe`);
  if (!light || !probe) return;
  group.updateMatrixWorld(true);
  const toward = new THREE.Vector3().setFromMatrixPosition(light.matrixWorld)
    .sub(new THREE.Vector3().setFromMatrixPosition(light.target.matrixWorld)).normalize();
  const d = new THREE.Vector3(...doc.sun.direction);
  const angle = toward.angleTo(d) * 180 / Math.PI;
  check(angle < 1e-6, `${file}: DirectionalLight points ${angle} degrees off the document's sun`);
  check(light.castShadow === true, `${file}: the sun casts no shadow`);
  // The object's colour is three's 8-bit sRGB hex of the exact linear `sun.color`, which
  // light.color.setRGB takes as it is (linear working colour space).
  const exact = new THREE.Color().setRGB(...json.sun.color);
  check(light.color.getHex() === exact.getHex(), `${file}: DirectionalLight hex ${light.color.getHexString()} is not three's hex of sun.color ${exact.getHexString()}`);
  check(light.intensity === json.sun.intensity, `${file}: DirectionalLight intensity ${light.intensity} vs sun.intensity`);
  const e = new THREE.Vector3(exact.r, exact.g, exact.b).multiplyScalar(light.intensity);
  const want = new THREE.Vector3(...doc.sun.irradiance);
  const colourError = e.clone().sub(want).length() / want.length();
  check(colourError < 1e-12, `${file}: setRGB(sun.color) * intensity ${e.toArray()} vs irradiance ${want.toArray()}`);
  let maxRef = 0, maxDiff = 0;
  for (const n of normals26()) {
    const got = probe.sh.getIrradianceAt(n, new THREE.Vector3());
    const ref = [0, 1, 2].map((c) => quadraticForm(doc.residual.matrices['rgb'[c]], n));
    maxRef = Math.max(maxRef, ...ref.map(Math.abs));
    maxDiff = Math.max(maxDiff, Math.abs(got.x - ref[0]), Math.abs(got.y - ref[1]), Math.abs(got.z - ref[2]));
  }
  check(maxDiff / maxRef <= TOLERANCE, `${file}: residual LightProbe vs the document's residual ${maxDiff / maxRef}`);
  console.log(`ok ${file} sun=1: DirectionalLight ${angle.toExponential(1)} deg from the sun, colour*intensity within ${colourError.toExponential(1)}, residual LightProbe within ${(maxDiff / maxRef).toExponential(1)}`);
}

const work = mkdtempSync(join(tmpdir(), 'threejs-export-'));
try {
  console.log(`three.js r${THREE.REVISION}`);
  const synthetic = writeSyntheticProbe(work);
  checkProbe(synthetic);
  for (const degrees of [90, -37.5, 360]) checkRotation(synthetic, degrees);
  checkSun(synthetic);
  const rooitou = sharedDir && join(sharedDir, 'probes', 'polyhaven', 'rooitou_park_1k.hdr');
  if (rooitou && existsSync(rooitou)) checkSun(rooitou);
  else console.log(`SKIP (real probe): ${rooitou || '(no shared dir given)'} not found`);
  const real = sharedDir && join(sharedDir, 'probes', 'polyhaven', 'venice_sunset_1k.hdr');
  if (real && existsSync(real)) checkProbe(real);
  else console.log(`SKIP (real probe): ${real || '(no shared dir given)'} not found`);
} finally {
  rmSync(work, { recursive: true, force: true });
}
if (failures) {
  console.error(`${failures} check(s) failed`);
  process.exit(1);
}
console.log('threejs export: all checks passed');
