// Runs in headless Chromium (three_peer.mjs serves it): three.js the way its documentation
// and examples do it, timed with performance.now() from the file bytes in page memory.
//  - equirect: HDRLoader (default HalfFloatType, or FloatType) -> DataTexture with
//    EquirectangularReflectionMapping -> WebGLCubeRenderTarget(image.height) (three's own size,
//    WebGLCubeMaps) .fromEquirectangularTexture -> LightProbeGenerator.fromCubeRenderTarget.
//  - faces: HDRCubeTextureLoader (six .hdr faces) -> scene.background -> CubeCamera with a
//    WebGLCubeRenderTarget(face size) of the texture's type (webgl_lightprobe_cubecamera)
//    -> LightProbeGenerator.fromCubeRenderTarget.
// Returns per run: end-to-end ms, projection-only ms (fromCubeRenderTarget, which reads the
// cube back and sums it), and the last run's nine coefficients as three reports them.
import * as THREE from 'three';
import { HDRLoader } from 'three/addons/loaders/HDRLoader.js';
import { HDRCubeTextureLoader } from 'three/addons/loaders/HDRCubeTextureLoader.js';
import { LightProbeGenerator } from 'three/addons/lights/LightProbeGenerator.js';

const renderer = new THREE.WebGLRenderer({ antialias: false });
renderer.setSize(16, 16);

function dataType(variant) {
  return variant === 'float' ? THREE.FloatType : THREE.HalfFloatType;
}

function blobUrl(buffer) {
  return URL.createObjectURL(new Blob([buffer]));
}

async function equirectOnce(buffer, variant) {
  const url = blobUrl(buffer);
  const t0 = performance.now();
  const texture = await new HDRLoader().setDataType(dataType(variant)).loadAsync(url);
  texture.mapping = THREE.EquirectangularReflectionMapping;
  const target = new THREE.WebGLCubeRenderTarget(texture.image.height);
  target.fromEquirectangularTexture(renderer, texture);
  const t1 = performance.now();
  const probe = await LightProbeGenerator.fromCubeRenderTarget(renderer, target);
  const t2 = performance.now();
  target.dispose();
  texture.dispose();
  URL.revokeObjectURL(url);
  return { e2e: t2 - t0, proj: t2 - t1, sh: probe.sh.toArray(), cube: target.width };
}

async function facesOnce(buffers, variant) {
  const urls = buffers.map(blobUrl);
  const t0 = performance.now();
  const cubeTexture = await new HDRCubeTextureLoader().setDataType(dataType(variant)).loadAsync(urls);
  const scene = new THREE.Scene();
  scene.background = cubeTexture;
  const target = new THREE.WebGLCubeRenderTarget(cubeTexture.image[0].width, { type: cubeTexture.type });
  const camera = new THREE.CubeCamera(1, 1000, target);
  camera.update(renderer, scene);
  const t1 = performance.now();
  const probe = await LightProbeGenerator.fromCubeRenderTarget(renderer, target);
  const t2 = performance.now();
  target.dispose();
  cubeTexture.dispose();
  urls.forEach((u) => URL.revokeObjectURL(u));
  return { e2e: t2 - t0, proj: t2 - t1, sh: probe.sh.toArray(), cube: target.width };
}

async function fetchBytes(path) {
  const response = await fetch(path);
  if (!response.ok) throw new Error(`fetch ${path}: ${response.status}`);
  return response.arrayBuffer();
}

// paths: one equirect .hdr, or six faces px nx py ny pz nz. One warm-up run, then `runs`.
window.runThree = async (paths, variant, runs) => {
  const buffers = await Promise.all(paths.map(fetchBytes));
  const once = paths.length === 6 ? () => facesOnce(buffers, variant) : () => equirectOnce(buffers[0], variant);
  let last = await once();
  const e2e = [], proj = [];
  for (let i = 0; i < runs; ++i) {
    last = await once();
    e2e.push(last.e2e);
    proj.push(last.proj);
  }
  return { e2e, proj, sh: last.sh, cube: last.cube };
};

window.threeInfo = () => {
  const gl = renderer.getContext();
  const debug = gl.getExtension('WEBGL_debug_renderer_info');
  return {
    revision: THREE.REVISION,
    renderer: debug ? gl.getParameter(debug.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER),
  };
};
window.threeReady = true;
