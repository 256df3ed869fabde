// Shared pieces of the export tests that run in Node.js (threejs_export_test.mjs,
// babylon_gltf_export_test.mjs): probe-sh runs, a synthetic probe, normals and our own
// evaluation of E(n) from the probe document.
import { execFileSync } from 'node:child_process';
import { writeFileSync } from 'node:fs';
import { join } from 'node:path';

// A counter of failed checks that prints each failure and, with `pass`, each passing line.
export function makeChecker() {
  const state = { failures: 0 };
  state.check = (ok, message) => {
    if (!ok) {
      state.failures++;
      console.error('FAIL: ' + message);
    }
    return ok;
  };
  state.within = (value, tolerance, line) => {
    const ok = state.check(value <= tolerance, `${line}: ${value.toExponential(2)} > ${tolerance}`);
    if (ok) console.log(`ok ${line}: ${value.toExponential(2)}`);
    return ok;
  };
  return state;
}

export function probeShJson(probeSh, args) {
  return JSON.parse(execFileSync(probeSh, args, { encoding: 'utf8', maxBuffer: 1 << 24 }));
}

// The 26 unit normals toward the faces, edges and corners of a cube, as [x, y, z].
export function normals26() {
  const n = [];
  for (let x = -1; x <= 1; x++)
    for (let y = -1; y <= 1; y++)
      for (let z = -1; z <= 1; z++)
        if (x || y || z) {
          const r = Math.hypot(x, y, z);
          n.push([x / r, y / r, z / r]);
        }
  return n;
}

// E(n) = v^T M v, v = (x, y, z, 1), M column-major as in the probe document (eq. 12).
export function quadraticForm(m, n) {
  const v = [n[0], n[1], n[2], 1];
  let e = 0;
  for (let col = 0; col < 4; col++)
    for (let row = 0; row < 4; row++) e += v[row] * m[col * 4 + row] * v[col];
  return e;
}

// E(n) = sum_k E_k Y_k(n) (eq. 11) from the document's `irradiance`, our basis (no Condon-Shortley).
export function seriesIrradiance(E, n, c) {
  const [x, y, z] = n;
  const Y = [0.282095, 0.488603 * y, 0.488603 * z, 0.488603 * x, 1.092548 * x * y, 1.092548 * y * z,
    0.315392 * (3 * z * z - 1), 1.092548 * x * z, 0.546274 * (x * x - y * y)];
  return E.reduce((sum, e, k) => sum + e[c] * Y[k], 0);
}

// A 64 x 32 equirect PFM (little-endian, rows bottom-up) with colours varying by direction and
// one bright texel, so that every coefficient is non-zero and the probe has a direction.
export function writeSyntheticProbe(dir) {
  const w = 64, h = 32;
  const header = Buffer.from(`PF\n${w} ${h}\n-1.0\n`, 'ascii');
  const data = Buffer.alloc(w * h * 12);
  for (let row = 0; row < h; row++) {
    const y = h - 1 - row; // image row from the top
    for (let x = 0; x < w; x++) {
      const u = (x + 0.5) / w, v = (y + 0.5) / h;
      let rgb = [1 + 0.8 * u + 0.3 * v * v, 0.5 + 0.4 * Math.sin(6 * u) * v, 0.2 + 0.9 * (1 - v) * (1 - v)];
      if (x === 40 && y === 9) rgb = [300, 200, 100];
      const o = (row * w + x) * 12;
      rgb.forEach((c, i) => data.writeFloatLE(c, o + 4 * i));
    }
  }
  const path = join(dir, 'synthetic_equirect.pfm');
  writeFileSync(path, Buffer.concat([header, data]));
  return path;
}

// The largest |a - b| over normals and channels relative to the largest |b| of its channel.
export function maxRelativeError(normals, got, want) {
  const maxRef = [0, 0, 0], maxDiff = [0, 0, 0];
  for (const n of normals) {
    const g = got(n), w = want(n);
    for (let c = 0; c < 3; c++) {
      maxRef[c] = Math.max(maxRef[c], Math.abs(w[c]));
      maxDiff[c] = Math.max(maxDiff[c], Math.abs(g[c] - w[c]));
    }
  }
  return Math.max(...maxDiff.map((d, c) => d / maxRef[c]));
}
