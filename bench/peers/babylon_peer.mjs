// Babylon.js in Node.js, the way HDRCubeTexture computes its spherical polynomial
// (Materials/Textures/envCubeTexture.pure.js, _loadTexture): HDRTools.GetCubeMapTextureData
// (RGBE decode, then PanoramaToCubeMapTools: nearest texel per cube texel, no supersampling
// unless asked) and CubeMapToSphericalPolynomialTools.ConvertCubeMapToSphericalPolynomial,
// which clamps every channel to MAX_HDRI_VALUE (4096) before summing. For six faces, the faces
// are read by HDRTools.RGBE_ReadPixels and given to the same projection as cube data (what
// ConvertCubeMapTextureToSphericalPolynomial does with a cube texture's pixels).
import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import { fileURLToPath } from 'node:url';
import { performance } from 'node:perf_hooks';
import { HDRTools } from '@babylonjs/core/Misc/HighDynamicRange/hdr.js';
import { CubeMapToSphericalPolynomialTools } from '@babylonjs/core/Misc/HighDynamicRange/cubemapToSphericalPolynomial.js';

// The cube size HDRCubeTexture is given: its documentation's example (`new HDRCubeTexture(url,
// scene, 512)`); the constructor has no default.
export const BABYLON_CUBE_SIZE = 512;
export const BABYLON_DEFAULT_CLAMP = CubeMapToSphericalPolynomialTools.MAX_HDRI_VALUE;

function readFaces(buffers) {
  const names = ['right', 'left', 'up', 'down', 'front', 'back'];  // px nx py ny pz nz
  const cube = { format: 4 /* RGB */, type: 1 /* float */, gammaSpace: false };
  buffers.forEach((buffer, i) => {
    const bytes = new Uint8Array(buffer.buffer, buffer.byteOffset, buffer.byteLength);
    const info = HDRTools.RGBE_ReadHeader(bytes);
    cube[names[i]] = HDRTools.RGBE_ReadPixels(bytes, info);
    cube.size = info.width;
  });
  return cube;
}

// One computation from the files' bytes: { e2e, proj (ms), polynomial, cube (its size) }.
export function babylonOnce(buffers, clamp) {
  CubeMapToSphericalPolynomialTools.MAX_HDRI_VALUE = clamp;
  const t0 = performance.now();
  const cube = buffers.length === 6
    ? readFaces(buffers)
    : HDRTools.GetCubeMapTextureData(buffers[0].buffer.slice(buffers[0].byteOffset, buffers[0].byteOffset + buffers[0].byteLength), BABYLON_CUBE_SIZE, false);
  const t1 = performance.now();
  const polynomial = CubeMapToSphericalPolynomialTools.ConvertCubeMapToSphericalPolynomial(cube);
  const t2 = performance.now();
  CubeMapToSphericalPolynomialTools.MAX_HDRI_VALUE = BABYLON_DEFAULT_CLAMP;
  return { e2e: t2 - t0, proj: t2 - t1, polynomial, cube: cube.size };
}

// paths: one equirect .hdr or six faces; clamp: MAX_HDRI_VALUE for the run (its default, or
// Infinity for "clamp raised"). One warm-up run, then `runs`.
export function runBabylon(paths, clamp, runs) {
  const buffers = paths.map((p) => fs.readFileSync(p));
  let last = babylonOnce(buffers, clamp);
  const e2e = [], proj = [];
  for (let i = 0; i < runs; ++i) {
    last = babylonOnce(buffers, clamp);
    e2e.push(last.e2e);
    proj.push(last.proj);
  }
  return { e2e, proj, polynomial: last.polynomial, cube: last.cube };
}

// The same as a new Node.js process per run (babylon_process.mjs), timed from spawn to exit as
// probe-sh is: what a user who runs Babylon from a script waits for. One warm-up run (the file
// cache), then `runs`.
export function runBabylonProcess(paths, runs) {
  const script = fileURLToPath(new URL('./babylon_process.mjs', import.meta.url));
  const once = () => {
    const r = spawnSync(process.execPath, [script, ...paths], { encoding: 'utf8', maxBuffer: 64 << 20 });
    if (r.status !== 0) throw new Error(`babylon_process.mjs exited ${r.status}: ${(r.stderr || '').trim()}`);
    return JSON.parse(r.stdout);
  };
  let last = once();
  const e2e = [], proj = [];
  for (let i = 0; i < runs; ++i) {
    const t0 = performance.now();
    last = once();
    e2e.push(performance.now() - t0);
    proj.push(last.proj_ms);
  }
  return { e2e, proj, polynomial: last.polynomial, cube: last.cube };
}

export function babylonVersion() {
  return JSON.parse(fs.readFileSync(new URL('./node_modules/@babylonjs/core/package.json', import.meta.url))).version;
}
