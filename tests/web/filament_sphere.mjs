// A white Lambertian sphere rendered by the real Filament engine (npm `filament`, its WebAssembly
// build) in headless Chromium, for filament_export_test.mjs. The npm package ships no .filamat
// and no material compiler, so the sphere's material is gltfio's lit ubershader, reached through
// a GLB: base colour 1, metallic 0, roughness 1 and KHR_materials_specular with factor 0 (f0 = 0:
// the IBL's specular share and its specular-energy term 1 - E_spec vanish), so that a pixel
// shows intensity * exposure * the SH's irradiance / pi, linear (post-processing off: no tone
// mapping and no sRGB encoding). A directional light adds its Lambert term and a grazing Fresnel
// lobe that f0 = 0 does not remove (filament_export_test.mjs, sunTerm).
import { createServer, request } from 'node:http';
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { dirname, join } from 'node:path';
import { chromium } from 'playwright-core';

const require = createRequire(import.meta.url);
const FILAMENT_DIR = dirname(require.resolve('filament/package.json'));
export const FILAMENT_VERSION = JSON.parse(readFileSync(join(FILAMENT_DIR, 'package.json'), 'utf8')).version;

const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';
const CHROMIUM_ARGS = ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--disable-quic',
  '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'];

export const SIZE = 160;          // pixels per view (square)
export const HALF_EXTENT = 1.1;   // the orthographic camera sees [-1.1, 1.1]^2 of the unit sphere

// The six views: eye on each axis, looking at the origin, with an up vector not along the eye.
export const VIEWS = [
  { eye: [3, 0, 0], up: [0, 1, 0] }, { eye: [-3, 0, 0], up: [0, 1, 0] },
  { eye: [0, 3, 0], up: [0, 0, -1] }, { eye: [0, -3, 0], up: [0, 0, 1] },
  { eye: [0, 0, 3], up: [0, 1, 0] }, { eye: [0, 0, -3], up: [0, 1, 0] },
];

const sub = (a, b) => a.map((v, i) => v - b[i]);
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const normalize = (a) => { const r = Math.hypot(...a); return a.map((v) => v / r); };

// The unit sphere's normal seen at pixel (i, j) (j counted from the bottom row, as readPixels
// returns them) of a view, or null outside `within` of the radius: the camera's lookAt basis.
export function pixelNormal(view, i, j, within = 0.9) {
  const f = normalize(sub([0, 0, 0], view.eye));
  const r = normalize(cross(f, view.up));
  const u = cross(r, f);
  const a = HALF_EXTENT * ((i + 0.5) / SIZE * 2 - 1), b = HALF_EXTENT * ((j + 0.5) / SIZE * 2 - 1);
  if (a * a + b * b > within * within) return null;
  const c = Math.sqrt(1 - a * a - b * b);
  return [0, 1, 2].map((k) => a * r[k] + b * u[k] - c * f[k]);
}

// A binary glTF of a UV sphere (radius 1, smooth normals) with the Lambertian material above.
export function sphereGlb(segments = 192, rings = 96) {
  const positions = [], indices = [];
  for (let ring = 0; ring <= rings; ring++) {
    const theta = Math.PI * ring / rings;
    for (let s = 0; s <= segments; s++) {
      const phi = 2 * Math.PI * s / segments;
      positions.push(Math.sin(theta) * Math.cos(phi), Math.cos(theta), Math.sin(theta) * Math.sin(phi));
    }
  }
  const row = segments + 1;
  for (let ring = 0; ring < rings; ring++)
    for (let s = 0; s < segments; s++) {
      const a = ring * row + s, b = a + row;
      indices.push(a, a + 1, b, a + 1, b + 1, b);
    }
  const pos = Buffer.from(new Float32Array(positions).buffer);
  const idx = Buffer.from(new Uint32Array(indices).buffer);
  const bin = Buffer.concat([pos, idx]);
  const count = positions.length / 3;
  const gltf = {
    asset: { version: '2.0', generator: 'probe-lighting filament test' },
    extensionsUsed: ['KHR_materials_specular'],
    scene: 0,
    scenes: [{ nodes: [0] }],
    nodes: [{ mesh: 0, name: 'sphere' }],
    meshes: [{ primitives: [{ attributes: { POSITION: 0, NORMAL: 0 }, indices: 1, material: 0 }] }],
    materials: [{
      pbrMetallicRoughness: { baseColorFactor: [1, 1, 1, 1], metallicFactor: 0, roughnessFactor: 1 },
      extensions: { KHR_materials_specular: { specularFactor: 0, specularColorFactor: [1, 1, 1] } },
    }],
    buffers: [{ byteLength: bin.length }],
    bufferViews: [
      { buffer: 0, byteOffset: 0, byteLength: pos.length, target: 34962 },
      { buffer: 0, byteOffset: pos.length, byteLength: idx.length, target: 34963 },
    ],
    accessors: [
      { bufferView: 0, componentType: 5126, count, type: 'VEC3', min: [-1, -1, -1], max: [1, 1, 1] },
      { bufferView: 1, componentType: 5125, count: indices.length, type: 'SCALAR' },
    ],
  };
  const pad = (buf, fill) => Buffer.concat([buf, Buffer.alloc((4 - (buf.length % 4)) % 4, fill)]);
  const json = pad(Buffer.from(JSON.stringify(gltf)), 0x20);
  const body = pad(bin, 0);
  const header = Buffer.alloc(12);
  header.writeUInt32LE(0x46546c67, 0);
  header.writeUInt32LE(2, 4);
  header.writeUInt32LE(12 + 8 + json.length + 8 + body.length, 8);
  const chunk = (type, data) => {
    const h = Buffer.alloc(8);
    h.writeUInt32LE(data.length, 0);
    h.writeUInt32LE(type, 4);
    return Buffer.concat([h, data]);
  };
  return Buffer.concat([header, chunk(0x4e4f534a, json), chunk(0x004e4942, body)]);
}

const PAGE = `<!doctype html><html><body style="margin:0;background:#000">
<canvas id="c" width="${SIZE}" height="${SIZE}"></canvas><script src="filament.js"></script></body></html>`;

// Serves the page and the package's filament.js / filament.wasm on a free loopback port, and
// forwards /v1/ to a probe-server on `apiPort` (for the docs' snippet, which fetches from it).
function serve(apiPort) {
  const files = {
    '/': ['text/html', Buffer.from(PAGE)],
    '/filament.js': ['text/javascript', readFileSync(join(FILAMENT_DIR, 'filament.js'))],
    '/filament.wasm': ['application/wasm', readFileSync(join(FILAMENT_DIR, 'filament.wasm'))],
  };
  const server = createServer((req, res) => {
    if (apiPort && req.url.startsWith('/v1/')) {
      const upstream = request({ host: '127.0.0.1', port: apiPort, path: req.url, method: req.method, headers: req.headers },
        (r) => { res.writeHead(r.statusCode, r.headers); r.pipe(res); });
      upstream.on('error', () => { res.writeHead(502); res.end(); });
      req.pipe(upstream);
      return;
    }
    const f = files[new URL(req.url, 'http://x').pathname];
    if (!f) { res.writeHead(404); res.end(); return; }
    res.writeHead(200, { 'Content-Type': f[0] });
    res.end(f[1]);
  });
  return new Promise((resolve) => server.listen(0, '127.0.0.1', () => resolve(server)));
}

// What runs in the page: one Filament engine, the sphere, and per scene the IBL (and sun) the
// scene names; each view's RGBA pixels come back (rows bottom-up, readPixels order).
async function renderInPage({ glb, scenes, views, size, halfExtent }) {
  await new Promise((resolve) => Filament.init([], resolve));
  const canvas = document.getElementById('c');
  const engine = Filament.Engine.create(canvas, { preserveDrawingBuffer: true });
  const gl = engine.context;
  const scene = engine.createScene();
  const swapChain = engine.createSwapChain();
  const renderer = engine.createRenderer();
  renderer.setClearOptions({ clearColor: [0, 0, 0, 1], clear: true });
  const camera = engine.createCamera(Filament.EntityManager.get().create());
  const view = engine.createView();
  view.setCamera(camera);
  view.setScene(scene);
  view.setViewport([0, 0, size, size]);
  view.setPostProcessingEnabled(false);
  camera.setProjection(Filament.Camera$Projection.ORTHO, -halfExtent, halfExtent, -halfExtent, halfExtent, 0.1, 10);
  camera.setExposureDirect(1);

  const loader = engine.createAssetLoader();
  const asset = loader.createAsset(new Uint8Array(glb));
  await new Promise((resolve) => asset.loadResources(resolve, null, null, 1));
  scene.addEntities(asset.getEntities());

  // A 1x1 black cubemap as the reflections, so that no default environment shows.
  const black = Filament.Texture.Builder().width(1).height(1).levels(1)
    .sampler(Filament.Texture$Sampler.SAMPLER_CUBEMAP).format(Filament.Texture$InternalFormat.RGBA8)
    .build(engine);
  const face = new Uint8Array(6 * 4);
  black.setImageCube(engine, 0, Filament.PixelBuffer(face, Filament.PixelDataFormat.RGBA, Filament.PixelDataType.UBYTE));

  const out = [];
  // One scene drawn, its six views read back as base64 RGBA.
  const drawViews = async () => {
    const images = [];
    for (const v of views) {
      camera.lookAt(v.eye, [0, 0, 0], v.up);
      // beginFrame may skip a frame (frame pacing): draw a few, read the last.
      for (let k = 0; k < 2; k++) {
        renderer.render(swapChain, view);
        await new Promise((r) => requestAnimationFrame(r));
      }
      renderer.render(swapChain, view);
      const px = new Uint8Array(size * size * 4);
      gl.readPixels(0, 0, size, size, gl.RGBA, gl.UNSIGNED_BYTE, px);
      let text = '';
      for (let i = 0; i < px.length; i += 0x8000) text += String.fromCharCode(...px.subarray(i, i + 0x8000));
      images.push(btoa(text));
    }
    return images;
  };
  for (const s of scenes) {
    if (s.snippet) {
      // The docs' snippet as it is written: it sees engine, scene, camera and the probe id.
      const AsyncFunction = (async () => {}).constructor;
      await new AsyncFunction('Filament', 'engine', 'scene', 'camera', 'id', s.snippet)(Filament, engine, scene, camera, s.id);
      out.push(await drawViews());
      continue;
    }
    let builder = Filament.IndirectLight.Builder().reflections(black).irradianceSh(3, new Float32Array(s.sh))
      .intensity(s.intensity);
    if (s.rotation) builder = builder.rotation(s.rotation);
    const ibl = builder.build(engine);
    scene.setIndirectLight(ibl);
    let sun = null;
    if (s.sun) {
      sun = Filament.EntityManager.get().create();
      let light = Filament.LightManager.Builder(Filament.LightManager$Type[s.sun.type || 'SUN']).color(s.sun.color)
        .intensity(s.sun.intensity).direction(s.sun.direction).castShadows(false);
      if (s.sun.angularRadius !== undefined) light = light.sunAngularRadius(s.sun.angularRadius);
      light.build(engine, sun);
      scene.addEntity(sun);
    }
    // setExposureDirect(e) shows 1/e in this release (measured here: 0.5 doubles the pixels; it
    // sets ISO 100/e, as Camera::setExposure(float) does); both agree at 1, the export's value.
    camera.setExposureDirect(1 / s.exposure);
    const images = await drawViews();
    if (sun) {
      scene.remove(sun);
      engine.destroyEntity(sun);
    }
    engine.destroyIndirectLight(ibl);
    out.push(images);
  }
  return { renderer: gl.getParameter(gl.RENDERER), version: gl.getParameter(gl.VERSION), images: out };
}

// Renders each scene ({sh: 27 floats, intensity, exposure, rotation?: 9 floats column-major,
// sun?: {color, intensity, direction}}, or {snippet: JS code, id}: run last, it sets up the
// lighting itself) in the six VIEWS; returns [scene][view] Uint8Arrays (RGBA, rows bottom-up).
export async function renderScenes(scenes, { apiPort = null } = {}) {
  const server = await serve(apiPort);
  const browser = await chromium.launch({ executablePath: CHROMIUM, args: CHROMIUM_ARGS });
  try {
    const page = await browser.newPage();
    const log = [];
    page.on('console', (m) => log.push(m.text()));
    page.on('pageerror', (e) => log.push('pageerror: ' + e.message));
    await page.goto(`http://127.0.0.1:${server.address().port}/`);
    let result;
    try {
      result = await page.evaluate(renderInPage, {
        glb: Array.from(sphereGlb()), scenes, views: VIEWS, size: SIZE, halfExtent: HALF_EXTENT,
      });
    } catch (e) {
      throw new Error(`${e.message}\npage log:\n${log.join('\n')}`);
    }
    return { ...result, log, images: result.images.map((views) => views.map((b64) => new Uint8Array(Buffer.from(b64, 'base64')))) };
  } finally {
    await browser.close();
    server.close();
  }
}
