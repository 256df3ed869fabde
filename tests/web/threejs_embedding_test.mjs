// web/README.md's three.js embedding, run as written in the real three.js (the `three` pinned
// in package-lock.json, served from node_modules through an import map) in headless Chromium,
// against a real probe-server. The README's marked blocks (`<!-- embed:NAME -->` before a
// ```js fence) are the code under test: the set-up, then (a) format=threejs through ObjectLoader,
// (b) a LightProbe from the document's coefficients, (c) a ShaderMaterial fed by
// probe-lighting.js with three's uniform objects, and the sun (sun=1). Each sphere is compared
// with sRGB(E(n)/pi) from the document's matrices within 2/255; the sun's shadow in the page's
// scene, drawn by three, is compared with where the page's own #scene puts it.
//
// The embedding page lives on another origin than the server (a loopback port of the test's own
// that serves the page and three's build), as a user's page would: the module, the documents
// and the exports cross origins (CORS).
//
//   node tests/web/threejs_embedding_test.mjs [path/to/probe-server]
//   env: PROBE_SERVER, CHROMIUM (default /usr/bin/chromium)

import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import http from 'node:http';
import path from 'node:path';
import { HERE, REPO, freePort, launchChromium, readCanvas, startProbeServer } from './browser_support.mjs';
import { PAGE_CAMERA, PAGE_FLOOR_RADIUS, PAGE_OBJECTS, floorShadowPoints, generatedProbe, irradiance, sceneCamera, srgb8, sunnyProbe } from './test_probes.mjs';

const SERVER = process.env.PROBE_SERVER || process.argv[2] || path.join(REPO, 'build', 'bin', 'probe-server');
const README = path.join(REPO, 'web', 'README.md');
const THREE_BUILD = path.join(HERE, 'node_modules', 'three', 'build');
const README_SERVER = 'http://127.0.0.1:8080';  // the server the README's blocks name
const TOLERANCE = 2;  // of 255
const SIZE = 400;     // the set-up block's renderer.setSize(400, 400)
const EMBED_TIMEOUT_MS = Number(process.env.EMBED_TIMEOUT_MS) || 60000;

let server;
let browser;
let embedding;  // { origin, close() }: the user's page and three's build
const pages = new Map();  // path -> HTML of the embedding origin
let plainId;  // generatedProbe: no sun
let sunnyId;  // sunnyProbe: a compact sun
const SUN_TARGET = [-0.35, 0.8, -0.5];

// The README's marked blocks, by name.
function readmeBlocks() {
  const text = fs.readFileSync(README, 'utf8');
  const blocks = {};
  for (const m of text.matchAll(/<!-- embed:([a-z]+) -->\n```js\n([\s\S]*?)```/g)) blocks[m[1]] = m[2];
  return blocks;
}

async function upload(body) {
  const r = await fetch(`${server.base}/v1/probes?layout=equirect`, { method: 'POST', headers: { 'Content-Type': 'application/octet-stream' }, body });
  assert.ok(r.status === 201 || r.status === 200, `upload: ${r.status} ${await r.clone().text()}`);
  return (await r.json()).id;
}

async function getDoc(id, query = '') {
  const r = await fetch(`${server.base}/v1/probes/${id}${query}`);
  assert.equal(r.status, 200, `GET /v1/probes/${id}${query}: ${r.status}`);
  return r.json();
}

// The embedding origin: the pages of `pages`, and /three/* from node_modules/three/build.
async function startEmbeddingOrigin() {
  const port = await freePort();
  const httpServer = http.createServer((req, res) => {
    const url = new URL(req.url, 'http://x');
    const file = path.join(THREE_BUILD, path.basename(url.pathname));
    if (pages.has(url.pathname)) {
      res.writeHead(200, { 'Content-Type': 'text/html; charset=utf-8' });
      res.end(pages.get(url.pathname));
    } else if (url.pathname.startsWith('/three/') && fs.existsSync(file)) {
      res.writeHead(200, { 'Content-Type': 'text/javascript' });
      res.end(fs.readFileSync(file));
    } else {
      res.writeHead(404, { 'Content-Type': 'text/plain' });
      res.end('not here');
    }
  });
  await new Promise((resolve) => httpServer.listen(port, '127.0.0.1', resolve));
  return { origin: `http://localhost:${port}`, close: () => new Promise((r) => httpServer.close(r)) };
}

before(async () => {
  assert.ok(fs.existsSync(path.join(THREE_BUILD, 'three.module.js')), `three is missing from ${THREE_BUILD} (npm ci in tests/web)`);
  server = await startProbeServer(SERVER);
  embedding = await startEmbeddingOrigin();
  browser = await launchChromium();
  plainId = await upload(generatedProbe());
  sunnyId = await upload(sunnyProbe(SUN_TARGET));
});

after(async () => {
  if (browser) await browser.close();
  if (embedding) await embedding.close();
  if (server) await server.stop();
});

// Runs the README blocks `names` (in order, as one module, the README's server replaced by the
// test's) on the embedding page with ?probe=id, then `after` (more code of the test's own, that
// may render again), and reads the renderer's drawing buffer back in the same task as its last
// render: { w, h, px } (bottom row first), or throws with the page's errors.
async function runBlocks(names, id, after = '') {
  const blocks = readmeBlocks();
  for (const n of names) assert.ok(blocks[n], `web/README.md has no block <!-- embed:${n} -->`);
  const code = names.map((n) => blocks[n]).join('\n').replaceAll(README_SERVER, server.base);
  const html = `<!doctype html><html><head><meta charset="utf-8"><link rel="icon" href="data:,">
<script>
  window.addEventListener('error', (e) => { window.embedding = { error: String(e.message || e.error) }; });
  window.addEventListener('unhandledrejection', (e) => { window.embedding = { error: String(e.reason && e.reason.stack || e.reason) }; });
</script>
<script type="importmap">{ "imports": { "three": "/three/three.module.js" } }</script>
</head><body style="margin:0">
<script type="module">
${code}
${after}
{
  const gl = renderer.getContext();
  const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
  const px = new Uint8Array(w * h * 4);
  gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
  let s = '';
  for (let i = 0; i < px.length; i += 0x8000) s += String.fromCharCode.apply(null, px.subarray(i, i + 0x8000));
  window.embedding = { w, h, b64: btoa(s) };
}
</script></body></html>`;
  const page = await browser.newPage({ viewport: { width: 700, height: 500 } });
  const problems = [];
  page.on('pageerror', (e) => problems.push(String(e)));
  page.on('console', (m) => { if (m.type() === 'error' || m.type() === 'warning') problems.push(`console ${m.type()}: ${m.text()}`); });
  page.on('requestfailed', (r) => problems.push(`request failed: ${r.url()} ${r.failure() && r.failure().errorText}`));
  pages.set('/index.html', html);
  try {
    await page.goto(`${embedding.origin}/index.html?probe=${id}`);
    await page.waitForFunction(() => window.embedding !== undefined, null, { timeout: EMBED_TIMEOUT_MS })
      .catch((e) => { throw new Error(`the README blocks ${names.join(' + ')} did not finish: ${e.message}; ${problems.join('; ')}`); });
    const result = await page.evaluate(() => window.embedding);
    assert.ok(!result.error, `the README blocks ${names.join(' + ')} fail: ${result.error}; ${problems.join('; ')}`);
    assert.deepEqual(problems, [], `the README blocks ${names.join(' + ')} log errors`);
    return { w: result.w, h: result.h, px: Buffer.from(result.b64, 'base64') };
  } finally {
    await page.close();
  }
}

// The sphere of the set-up block (unit sphere, orthographic camera on +Z) against
// sRGB(radiance(n)) at every pixel whose centre is inside r^2 < 0.9 (the rim is polygonal in a
// mesh): { compared, worst, over, example }.
function compareSphere(img, radiance) {
  assert.deepEqual([img.w, img.h], [SIZE, SIZE], 'the renderer is 400 x 400');
  let compared = 0, worst = 0, over = 0, example = '';
  for (let row = 0; row < img.h; ++row) {
    for (let col = 0; col < img.w; ++col) {
      const x = ((col + 0.5) / img.w) * 2 - 1, y = ((row + 0.5) / img.h) * 2 - 1, r2 = x * x + y * y;
      if (r2 > 0.9) continue;
      const n = [x, y, Math.sqrt(1 - r2)];
      const want = radiance(n).map(srgb8);
      const o = (row * img.w + col) * 4;
      ++compared;
      for (let i = 0; i < 3; ++i) {
        const d = Math.abs(img.px[o + i] - want[i]);
        if (d > worst) {
          worst = d;
          example = `(${x.toFixed(2)}, ${y.toFixed(2)}): got ${[...img.px.subarray(o, o + 3)]}, want ${want}`;
        }
        if (d > TOLERANCE) ++over;
      }
    }
  }
  return { compared, worst, over, example };
}

function assertSphere(img, radiance, what) {
  const r = compareSphere(img, radiance);
  assert.ok(r.compared > 0.85 * Math.PI * (SIZE / 2) ** 2, `${what}: compared only ${r.compared} pixels`);
  assert.equal(r.over, 0, `${what}: ${r.over} channel values differ from sRGB(E(n)/pi) by more than ${TOLERANCE}/255 (max ${r.worst}: ${r.example})`);
  console.log(`# ${what}: ${r.compared} pixels within ${r.worst}/255 of sRGB(E(n)/pi)`);
  return r;
}

const lambertian = (doc) => (n) => irradiance(doc.matrices, n).map((e) => e / Math.PI);

test('(a) format=threejs through ObjectLoader: a LightProbe on MeshLambertMaterial gives sRGB(E(n)/pi)', async () => {
  const doc = await getDoc(plainId, '?frame=threejs');
  assertSphere(await runBlocks(['setup', 'objectloader'], plainId), lambertian(doc), 'ObjectLoader + MeshLambertMaterial');
  // The same LightProbe on a MeshPhysicalMaterial without its specular layer: the same pixels.
  const physical = `sphere.material = new THREE.MeshPhysicalMaterial({ roughness: 1, metalness: 0, specularIntensity: 0 });
renderer.render(scene, camera);`;
  assertSphere(await runBlocks(['setup', 'objectloader'], plainId, physical), lambertian(doc), 'ObjectLoader + MeshPhysicalMaterial (specularIntensity 0)');
  // MeshStandardMaterial: its fixed specular layer (F0 = 0.04) takes light from the diffuse one
  // and, with no environment map, gives none back: darker than sRGB(E(n)/pi), never brighter,
  // by the few per cent web/README.md states.
  const standard = `sphere.material = new THREE.MeshStandardMaterial({ roughness: 1, metalness: 0 });
renderer.render(scene, camera);`;
  const img = await runBlocks(['setup', 'objectloader'], plainId, standard);
  let brighter = 0, least = Infinity, most = 0, n = 0;
  const want = lambertian(doc);
  for (let row = 0; row < img.h; ++row) {
    for (let col = 0; col < img.w; ++col) {
      const x = ((col + 0.5) / img.w) * 2 - 1, y = ((row + 0.5) / img.h) * 2 - 1, r2 = x * x + y * y;
      if (r2 > 0.9) continue;
      const o = (row * img.w + col) * 4;
      const w = want([x, y, Math.sqrt(1 - r2)]);
      const expected = w.map(srgb8);
      for (let i = 0; i < 3; ++i) if (img.px[o + i] > expected[i] + 1) ++brighter;
      // The ratio of linear radiances on the green channel, where it is well exposed.
      const lin = ((img.px[o + 1] / 255 + 0.055) / 1.055) ** 2.4;
      if (w[1] > 0.2 && w[1] < 0.9) {
        ++n;
        least = Math.min(least, lin / w[1]);
        most = Math.max(most, lin / w[1]);
      }
    }
  }
  assert.ok(n > 10000, `only ${n} well exposed pixels`);
  assert.equal(brighter, 0, 'MeshStandardMaterial is never brighter than the Lambertian sphere');
  console.log(`# ObjectLoader + MeshStandardMaterial: ${(100 * (1 - most)).toFixed(1)}-${(100 * (1 - least)).toFixed(1)} % darker than E(n)/pi (${n} pixels)`);
  assert.ok(least > 0.94 && most < 0.995, `MeshStandardMaterial is ${(100 * (1 - most)).toFixed(1)}-${(100 * (1 - least)).toFixed(1)} % darker: not what web/README.md says`);
});

test('(b) new THREE.LightProbe(new THREE.SphericalHarmonics3().fromArray(doc.coefficients.flat())) gives sRGB(E(n)/pi)', async () => {
  const doc = await getDoc(plainId, '?frame=threejs&order=2');
  assertSphere(await runBlocks(['setup', 'lightprobe'], plainId), lambertian(doc), 'SphericalHarmonics3.fromArray + MeshLambertMaterial');
});

test('(c) a ShaderMaterial (GLSL3) with GLSL_IRRADIANCE and irradianceUniforms(doc, { Matrix4 }) gives sRGB(E(n)/pi)', async () => {
  const doc = await getDoc(plainId, '?frame=threejs&order=2');
  assertSphere(await runBlocks(['setup', 'shadermaterial'], plainId), lambertian(doc), 'ShaderMaterial + irradianceUniforms');
  // The uniforms are three's own objects (Matrix4 values), and updateIrradianceUniforms puts
  // another probe's matrices into them in place: the next render shows that probe.
  const sunny = await getDoc(sunnyId, '?frame=threejs&order=2');
  const swap = `{
  const { updateIrradianceUniforms } = await import('${server.base}/probe-lighting.js');
  if (!(sphere.material.uniforms.uMr.value instanceof THREE.Matrix4)) throw new Error('uMr is not a THREE.Matrix4');
  updateIrradianceUniforms(sphere.material.uniforms, await fetchProbe(server, '${sunnyId}', { frame: 'threejs', order: 2 }));
  renderer.render(scene, camera);
}`;
  assertSphere(await runBlocks(['setup', 'shadermaterial'], plainId, swap), lambertian(sunny), 'ShaderMaterial after updateIrradianceUniforms');
});

test('sun=1: the residual LightProbe plus the DirectionalLight give sRGB((E_residual(n) + sun max(n.d, 0))/pi)', async () => {
  const doc = await getDoc(sunnyId, '?frame=threejs&sun=1');
  assert.ok(doc.sun, `the server finds the sun of the synthetic probe (${JSON.stringify(doc.stats.sun)})`);
  const { direction: d, irradiance: sun } = doc.sun;
  const radiance = (n) => {
    const cos = Math.max(0, n[0] * d[0] + n[1] * d[1] + n[2] * d[2]);
    return irradiance(doc.residual.matrices, n).map((e, i) => (e + sun[i] * cos) / Math.PI);
  };
  assertSphere(await runBlocks(['setup', 'sun'], sunnyId), radiance, 'format=threejs&sun=1: LightProbe + DirectionalLight');
});

// The page's scene (shaders/scene.frag: floor, spheres A and B, the box, their albedos) built in
// three.js with the page's camera, under the lights the README's sun block made.
const PAGE_SCENE_IN_THREE = `{
  scene.remove(sphere);
  const lambert = (r, g, b) => new THREE.MeshLambertMaterial({ color: new THREE.Color().setRGB(r, g, b) });  // linear
  const floor = new THREE.Mesh(new THREE.CircleGeometry(${PAGE_FLOOR_RADIUS}, 128).rotateX(-Math.PI / 2), lambert(0.55, 0.55, 0.55));
  floor.receiveShadow = true;
  const [[a, ra], [b, rb], [c]] = ${JSON.stringify([PAGE_OBJECTS.sphereA, PAGE_OBJECTS.sphereB, PAGE_OBJECTS.box])};
  const sphereA = new THREE.Mesh(new THREE.SphereGeometry(ra, 96, 48), lambert(0.8, 0.8, 0.8));
  sphereA.position.set(...a);
  const sphereB = new THREE.Mesh(new THREE.SphereGeometry(rb, 64, 32), lambert(0.8, 0.25, 0.2));
  sphereB.position.set(...b);
  const box = new THREE.Mesh(new THREE.BoxGeometry(0.84, 0.84, 0.84), lambert(0.25, 0.45, 0.8));
  box.position.set(...c);
  box.rotation.y = 0.5;
  for (const o of [sphereA, sphereB, box]) { o.castShadow = true; o.receiveShadow = true; scene.add(o); }
  scene.add(floor);
  renderer.setSize(640, 400);
  const eye = new THREE.PerspectiveCamera(${PAGE_CAMERA.fovY}, 640 / 400, 0.05, 100);
  const { yaw, pitch, distance } = ${JSON.stringify(PAGE_CAMERA)};
  eye.position.set(distance * Math.cos(pitch) * Math.sin(yaw), 0.5 + distance * Math.sin(pitch), distance * Math.cos(pitch) * Math.cos(yaw));
  eye.lookAt(0, 0.5, 0);
  renderer.render(scene, eye);
}`;

// Mean luminance of the floor points in the shadow and lit sets, and how many shadow points are
// darker than every lit one.
function shadowContrast(img, doc) {
  const cam = sceneCamera(img.w, img.h);
  const { shadow, lit } = floorShadowPoints(doc.sun.direction, cam.pos);
  const luminance = (p) => {
    const [x, y] = cam.project(p).map(Math.round);
    const o = (y * img.w + x) * 4;
    return (img.px[o] + img.px[o + 1] + img.px[o + 2]) / 3;
  };
  const mean = (set) => set.reduce((s, p) => s + luminance(p), 0) / set.length;
  const darkestLit = Math.min(...lit.map(luminance));
  return { shadow: shadow.length, lit: lit.length, gap: mean(lit) - mean(shadow), darker: shadow.filter((p) => luminance(p) < darkestLit).length };
}

test('sun=1: the DirectionalLight\'s shadow falls where the page\'s "sun from the probe" puts it', async () => {
  const doc = await getDoc(sunnyId, '?frame=threejs&sun=1');
  assert.ok(doc.sun, 'the synthetic probe has a sun');
  const angle = (Math.acos(Math.min(1, doc.sun.direction.reduce((s, v, i) => s + v * SUN_TARGET[i], 0) / Math.hypot(...SUN_TARGET))) * 180) / Math.PI;
  assert.ok(angle < 1, `the sun found is ${angle.toFixed(2)} degrees from where the probe has it`);
  const three = shadowContrast(await runBlocks(['setup', 'sun'], sunnyId, PAGE_SCENE_IN_THREE), doc);
  // The page with the toggle on, at the same aspect (640 x 400 in CSS pixels and in its buffer).
  const page = await browser.newPage({ viewport: { width: 960, height: 900 } });
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  await page.goto(`${server.base}/?probe=${sunnyId}&tonemap=none&exposure=0&sun=1`);
  await page.waitForFunction(() => ['rendered', 'error'].includes(document.body.dataset.state) && document.getElementById('sun').checked, null, { timeout: 60000 });
  await page.waitForFunction(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(() => r(true)))));
  assert.equal(await page.evaluate(() => document.body.dataset.state), 'rendered', await page.textContent('#message'));
  const img = await readCanvas(page, 'scene');
  await page.close();
  assert.deepEqual(errors, []);
  const pageScene = shadowContrast(img, doc);
  console.log(`# sun shadow, floor lit - shadow: three.js ${three.gap.toFixed(1)}/255 (${three.darker} of ${three.shadow} shadow points darker than every one of ${three.lit} lit), page ${pageScene.gap.toFixed(1)}/255 (${pageScene.darker} of ${pageScene.shadow})`);
  for (const [what, r] of [['three.js', three], ['the page', pageScene]]) {
    assert.ok(r.shadow >= 20 && r.lit >= 20, `${what}: visible floor points: ${r.shadow} in the shadow, ${r.lit} lit`);
    assert.ok(r.gap >= 30, `${what}: the floor in sphere A's sun shadow is only ${r.gap.toFixed(1)}/255 darker than the lit floor beside it`);
    assert.ok(r.darker >= 0.9 * r.shadow, `${what}: only ${r.darker} of ${r.shadow} floor points in the shadow are darker than every lit one`);
  }
});
