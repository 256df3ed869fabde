// The `gltf` export checked with the real Babylon.js glTF loader (@babylonjs/core and
// @babylonjs/loaders, pinned in package.json): probe-sh --format gltf, completed into a glTF
// asset, is loaded with AppendSceneAsync into a Scene on a NullEngine. The loader's
// EXT_lights_image_based code builds scene.environmentTexture (SphericalHarmonics.FromArray,
// scaleInPlace(intensity), convertIrradianceToLambertianRadiance, SphericalPolynomial), puts
// the glTF nodes under its `__root__` node, and a PBRMaterial on a sphere gives the shader's
// real defines. We then evaluate what Babylon's shader computes for a glTF normal n:
//   pbr.vertex:   vNormalW = normalize(mat3(world) n)
//                 v = (reflectionMatrix * vec4(vNormalW, 0)).xyz;  z *= -1 if REFLECTIONMAP_OPPOSITEZ
//                 (y *= -1 if INVERTCUBICMAP)
//   harmonicsFunctions: computeEnvironmentIrradiance(v) = sum_k preScaledHarmonics_k * poly_k(v)
// times vReflectionInfos.x = texture.level * scene.iblIntensity: the E/pi that a white
// Lambertian surface shows. It must equal our E(n)/pi, n in the glTF frame (= our threejs
// frame), from the document's matrices.
//
// The NullEngine has no GPU, and its createRawCubeTexture (the upload of the specular cube,
// which plays no part in the SH) fails on the missing WebGL context; the test replaces it by a
// CPU-side InternalTexture of the same size. The loader requires `specularImages` and
// `specularImageSize`, which the export does not produce; the test adds an empty mip chain of
// size 2 (the smallest size Babylon accepts).
//
// Modes: Babylon's default left-handed scene must match exactly. With useRightHandedSystem
// Babylon's root node is the identity and its shader samples the SH at (x, y, -z) of the world
// normal (REFLECTIONMAP_OPPOSITEZ), so the export lights a right-handed scene rotated by 180
// degrees about +Y, which the light's `rotation` [0, 1, 0, 0] undoes; both are measured and
// checked as documented in docs/exports.md.
//
// usage: node babylon_gltf_export_test.mjs PROBE_SH [SHARED_DIR]
import { existsSync, mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { NullEngine } from '@babylonjs/core/Engines/nullEngine.js';
import { Scene } from '@babylonjs/core/scene.js';
import { AppendSceneAsync } from '@babylonjs/core/Loading/sceneLoader.js';
import { InternalTexture } from '@babylonjs/core/Materials/Textures/internalTexture.js';
import '@babylonjs/core/Materials/Textures/baseTexture.polynomial.js';
import { PBRMaterial } from '@babylonjs/core/Materials/PBR/pbrMaterial.js';
import { CreateSphere } from '@babylonjs/core/Meshes/Builders/sphereBuilder.js';
import { Logger } from '@babylonjs/core/Misc/logger.js';
import '@babylonjs/loaders/glTF/2.0/index.js';
import { makeChecker, normals26, probeShJson, quadraticForm, writeSyntheticProbe, maxRelativeError } from './export_test_support.mjs';

const [probeSh, sharedDir] = process.argv.slice(2);
if (!probeSh) {
  console.error('usage: node babylon_gltf_export_test.mjs PROBE_SH [SHARED_DIR]');
  process.exit(2);
}
const TOLERANCE = 1e-9; // relative to the largest |E/pi| of the channel over the normals
Logger.LogLevels = Logger.ErrorLogLevel;
const t = makeChecker();

// The export completed into an asset Babylon loads: one glTF node (for the
// world matrix a glTF mesh there would get) and the specular fields the extension requires.
function gltfAsset(fragment, rotation) {
  const asset = structuredClone(fragment);
  t.check(asset.asset?.version === '2.0' && asset.scene === 0, 'the export is a glTF 2.0 asset with a default scene');
  asset.scenes[0].nodes = [0];
  asset.nodes = [{ name: 'probe_node' }];
  const light = asset.extensions.EXT_lights_image_based.lights[0];
  light.specularImageSize = 2;
  light.specularImages = [];
  if (rotation) light.rotation = rotation;
  return asset;
}

function nullEngine() {
  const engine = new NullEngine();
  engine.createRawCubeTexture = function (data, size, format, type, generateMipMaps, invertY, samplingMode) {
    const texture = new InternalTexture(this, 8 /* InternalTextureSource.CubeRaw */);
    Object.assign(texture, { isCube: true, format, type, generateMipMaps, invertY, samplingMode, isReady: true });
    texture.width = texture.height = texture.baseWidth = texture.baseHeight = size;
    return texture;
  };
  return engine;
}

// Loads the asset and returns a function glTF normal -> the shader's E/pi [r, g, b], and the
// defines Babylon's PBRMaterial chose.
async function babylonShading(asset, rightHanded) {
  const engine = nullEngine();
  const scene = new Scene(engine);
  scene.useRightHandedSystem = rightHanded;
  await AppendSceneAsync('data:' + JSON.stringify(asset), scene, { pluginExtension: '.gltf' });
  const texture = scene.environmentTexture;
  const sphere = CreateSphere('probe_sphere', {}, scene);
  sphere.material = new PBRMaterial('probe_material', scene);
  sphere.material.isReadyForSubMesh(sphere, sphere.subMeshes[0]);
  const defines = sphere.subMeshes[0].materialDefines;
  // Copies: disposing of the scene resets Babylon's own matrices.
  const world = Array.from(scene.getTransformNodeByName('probe_node').computeWorldMatrix(true).m);
  const reflection = Array.from(texture.getReflectionTextureMatrix().m);
  const harmonics = texture.sphericalPolynomial.preScaledHarmonics;
  const h = Object.fromEntries(['l00', 'l1_1', 'l10', 'l11', 'l2_2', 'l2_1', 'l20', 'l21', 'l22']
    .map((k) => [k, { x: harmonics[k].x, y: harmonics[k].y, z: harmonics[k].z }]));
  const scale = texture.level * scene.iblIntensity;
  const shade = (n) => {
    // mat3(world) * n and reflectionMatrix * vec4(v, 0): Babylon's m[] is GL column-major.
    let w = [0, 1, 2].map((i) => world[i] * n[0] + world[4 + i] * n[1] + world[8 + i] * n[2]);
    const len = Math.hypot(...w);
    w = w.map((c) => c / len);
    const v = [0, 1, 2].map((i) => reflection[i] * w[0] + reflection[4 + i] * w[1] + reflection[8 + i] * w[2]);
    if (defines.REFLECTIONMAP_OPPOSITEZ) v[2] = -v[2];
    if (defines.INVERTCUBICMAP) v[1] = -v[1];
    const [x, y, z] = v;
    const terms = [[h.l00, 1], [h.l1_1, y], [h.l10, z], [h.l11, x], [h.l2_2, y * x], [h.l2_1, y * z],
      [h.l20, 3 * z * z - 1], [h.l21, z * x], [h.l22, x * x - y * y]];
    return ['x', 'y', 'z'].map((c) => scale * terms.reduce((sum, [l, p]) => sum + l[c] * p, 0));
  };
  const info = { defines: { ...defines }, world };
  scene.dispose();
  engine.dispose();
  return { shade, info };
}

async function checkProbe(file) {
  const doc = probeShJson(probeSh, ['--frame', 'threejs', file]);
  const ours = (n) => [0, 1, 2].map((c) => quadraticForm(doc.matrices['rgb'[c]], n) / Math.PI);
  const normals = normals26();
  for (let i = 0; i < 64; i++) {
    // and 64 spread directions (a Fibonacci sphere), away from the axes
    const y = 1 - (2 * i + 1) / 64, r = Math.sqrt(1 - y * y), phi = i * Math.PI * (3 - Math.sqrt(5));
    normals.push([r * Math.cos(phi), y, r * Math.sin(phi)]);
  }
  for (const frame of ['threejs', 'paper']) {
    // The export is in its own frame whatever frame was requested.
    const fragment = probeShJson(probeSh, ['--format', 'gltf', '--frame', frame, file]);
    const lh = await babylonShading(gltfAsset(fragment), false);
    t.check(lh.info.defines.SPHERICAL_HARMONICS && lh.info.defines.USESPHERICALFROMREFLECTIONMAP,
      `${file}: Babylon's PBRMaterial did not shade from the environment's spherical harmonics`);
    t.check(!lh.info.defines.REFLECTIONMAP_OPPOSITEZ, `${file}: left-handed scene samples at -z`);
    const name = `${file} frame=${frame}`;
    t.within(maxRelativeError(normals, lh.shade, ours), TOLERANCE,
      `${name} Babylon left-handed (default) shader E/pi vs our E(n)/pi at ${normals.length} glTF normals`);
    const peak = doc.stats.peak_direction; // threejs frame = glTF frame
    const lum = (c) => 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
    console.log(`   toward the peak texel ${JSON.stringify(peak.map((v) => +v.toFixed(3)))}: ` +
      `our E/pi ${lum(ours(peak)).toFixed(4)}, Babylon's ${lum(lh.shade(peak)).toFixed(4)} (luminance)`);

    // Right-handed: Babylon's own sampling at (x, y, -z) gives our lighting rotated by 180
    // degrees about +Y, i.e. E/pi at (-x, y, -z); the light's rotation [0, 1, 0, 0] undoes it.
    const rh = await babylonShading(gltfAsset(fragment), true);
    t.check(rh.info.defines.REFLECTIONMAP_OPPOSITEZ === true, `${file}: right-handed scene did not set REFLECTIONMAP_OPPOSITEZ`);
    const rotated = (n) => ours([-n[0], n[1], -n[2]]);
    t.within(maxRelativeError(normals, rh.shade, rotated), TOLERANCE,
      `${name} Babylon useRightHandedSystem shader E/pi vs our E/pi at (-x, y, -z)`);
    const exact = maxRelativeError(normals, rh.shade, ours);
    t.check(exact > 1e-3, `${name}: right-handed Babylon unexpectedly matches unrotated (${exact.toExponential(2)})`);
    console.log(`   (right-handed against our E/pi at n itself: ${exact.toExponential(2)}, the 180-degree rotation)`);
    const fixed = await babylonShading(gltfAsset(fragment, [0, 1, 0, 0]), true);
    t.within(maxRelativeError(normals, fixed.shade, ours), TOLERANCE,
      `${name} Babylon useRightHandedSystem with light rotation [0,1,0,0] vs our E(n)/pi`);
  }
}

const work = mkdtempSync(join(tmpdir(), 'babylon-export-'));
try {
  await checkProbe(writeSyntheticProbe(work));
  for (const name of ['rooitou_park_1k.hdr', 'venice_sunset_1k.hdr']) {
    const real = sharedDir && join(sharedDir, 'probes', 'polyhaven', name);
    if (real && existsSync(real)) await checkProbe(real);
    else console.log(`SKIP (real probe): ${real || name + ' (no shared dir given)'} not found`);
  }
} finally {
  rmSync(work, { recursive: true, force: true });
}
if (t.failures) {
  console.error(`${t.failures} check(s) failed`);
  process.exit(1);
}
console.log('gltf export in Babylon.js: all checks passed');
