// The web page (web/index.html) in a real headless Chromium (Debian's /usr/bin/chromium, driven
// by playwright-core) against the real probe-server, started here on a free loopback port with
// a temporary cache: upload a generated probe through the page's file input, compare #view's
// pixels with sRGB(2^EV E(n)/pi) computed from the document's matrices, open ?probe=ID with
// URL parameters (the preview's lights too, against preview.png), use probe-lighting.js, and
// check that bad input shows an error a person can act on. Screenshots go to PAGE_TEST_ARTIFACTS (default: <repo>/artifacts/page).
//
//   node tests/web/page_test.mjs [path/to/probe-server [path/to/probe-sh]]
//   env: PROBE_SERVER, PROBE_SH (for --preview when the server has no renderer; default: beside
//        probe-server), CHROMIUM (default /usr/bin/chromium), PAGE_TEST_ARTIFACTS,
//        PROBE_SHARED_DIR (the shared probes, for the real-probe screenshot; skipped if absent)
//
// Needs node, npm (playwright-core is installed from package-lock.json when node_modules lacks
// it) and chromium; a missing one FAILS the test (it never skips for them).

import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import crypto from 'node:crypto';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { pathToFileURL } from 'node:url';
import { REPO, launchChromium, readCanvas, startProbeServer } from './browser_support.mjs';
import { floorShadowPoints, generatedProbe, irradiance, sceneCamera, srgb8, sunnyProbe } from './test_probes.mjs';

const SERVER = process.env.PROBE_SERVER || process.argv[2] || path.join(REPO, 'build', 'bin', 'probe-server');
const ARTIFACTS = process.env.PAGE_TEST_ARTIFACTS || path.join(REPO, 'artifacts', 'page');
const SHARED = process.env.PROBE_SHARED_DIR || path.resolve(REPO, '..', 'shared');
const TOLERANCE = 2;  // of 255

let browser;
let server;
let base;
let uploadedId;

// ------------------------------------------------------------------------------------------
// Expected pixels

function aces(color) {  // common.glsl's tonemapAces
  const inM = [[0.59719, 0.35458, 0.04823], [0.07600, 0.90834, 0.01566], [0.02840, 0.13383, 0.83777]];
  const outM = [[1.60475, -0.53108, -0.07367], [-0.10208, 1.10813, -0.00605], [-0.00327, -0.07276, 1.07602]];
  const mul = (m, v) => m.map((r) => r[0] * v[0] + r[1] * v[1] + r[2] * v[2]);
  const fit = (v) => (v * (v + 0.0245786) - 0.000090537) / (v * (0.983729 * v + 0.4329510) + 0.238081);
  return mul(outM, mul(inM, color.map((c) => c / 0.6)).map(fit)).map((c) => Math.min(Math.max(c, 0), 1));
}

// `lighting`: a document (its matrices), or { matrices, sun } with sun=1's residual matrices and
// sun (direction, irradiance): E(n) = n^T M n + irradiance max(n.d, 0).
function expectedPixel(lighting, ev, tonemap, x, y) {
  const n = [x, y, Math.sqrt(Math.max(0, 1 - x * x - y * y))];
  const sun = lighting.sun;
  const cos = sun ? Math.max(0, n[0] * sun.direction[0] + n[1] * sun.direction[1] + n[2] * sun.direction[2]) : 0;
  let c = irradiance(lighting.matrices, n).map((e, i) => Math.max(0, (2 ** ev * (e + (sun ? sun.irradiance[i] * cos : 0))) / Math.PI));
  c = tonemap === 'aces' ? aces(c) : c.map((v) => Math.min(v, 1));
  return c.map(srgb8);
}

// Reads #view's drawing buffer and compares it at a 25 x 25 grid of pixel centres (those near
// the rim are left out: a pixel there is half in, half out).
async function checkView(page, doc, ev, tonemap) {
  const grid = 25;
  const { width, height, samples } = await page.evaluate((grid) => {
    const canvas = document.getElementById('view');
    const gl = canvas.getContext('webgl2');
    const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
    const px = new Uint8Array(w * h * 4);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
    const out = [];
    for (let a = 0; a < grid; ++a) {
      for (let b = 0; b < grid; ++b) {
        const col = Math.floor(((a + 0.5) / grid) * w), row = Math.floor(((b + 0.5) / grid) * h);  // row 0 = bottom
        const o = (row * w + col) * 4;
        out.push([col, row, px[o], px[o + 1], px[o + 2], px[o + 3]]);
      }
    }
    return { width: w, height: h, samples: out };
  }, grid);
  assert.equal(width, height, `#view's drawing buffer must be square, is ${width}x${height}`);
  assert.ok(width >= 64, `#view is only ${width} px`);
  let inside = 0;
  const bad = [];
  for (const [col, row, r, g, b, a] of samples) {
    const x = ((col + 0.5) / width) * 2 - 1, y = ((row + 0.5) / height) * 2 - 1;
    const r2 = x * x + y * y;
    if (Math.abs(r2 - 1) < 0.03) continue;
    if (r2 > 1) {
      if (a !== 0) bad.push(`outside the sphere at (${x.toFixed(2)}, ${y.toFixed(2)}): alpha ${a}, want 0`);
      continue;
    }
    ++inside;
    const want = expectedPixel(doc, ev, tonemap, x, y);
    const got = [r, g, b];
    if (a !== 255 || got.some((v, i) => Math.abs(v - want[i]) > TOLERANCE))
      bad.push(`(${x.toFixed(2)}, ${y.toFixed(2)}): got ${got} alpha ${a}, want ${want}`);
  }
  assert.ok(inside > 300, `only ${inside} samples fell inside the sphere`);
  assert.deepEqual(bad, [], `${bad.length} #view pixels differ from sRGB(2^EV E(n)/pi) by more than ${TOLERANCE}/255, e.g. ${bad.slice(0, 3).join('; ')}`);
  return inside;
}

// The scene canvas must show a picture, not a flat colour.
async function checkSceneDrawn(page) {
  const spread = await page.evaluate(() => {
    const gl = document.getElementById('scene').getContext('webgl2');
    const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
    const px = new Uint8Array(w * h * 4);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
    let min = 255, max = 0;
    for (let i = 0; i < px.length; i += 4 * 97) {
      const l = px[i] + px[i + 1] + px[i + 2];
      min = Math.min(min, l / 3); max = Math.max(max, l / 3);
    }
    return max - min;
  });
  assert.ok(spread > 40, `#scene looks flat (luminance spread ${spread})`);
}

async function waitForState(page, states, timeout = 60000) {
  try {
    await page.waitForFunction((s) => s.includes(document.body.dataset.state), states, { timeout });
  } catch (e) {
    const st = await page.evaluate(() => document.body.dataset.state).catch(() => '?');
    const msg = await page.evaluate(() => document.getElementById('message')?.textContent).catch(() => '');
    throw new Error(`the page stayed in state '${st}' (want ${states.join('|')}); message: ${msg}`);
  }
  return page.evaluate(() => document.body.dataset.state);
}

// A narrower window for tests that redraw #scene often: the same 400 px #view, a #scene of a
// third of the pixels (software GL draws it).
const NARROW = { width: 960, height: 900 };

async function newPage(viewport = { width: 1280, height: 900 }) {
  const page = await browser.newPage({ viewport });
  page.errors = [];
  page.on('pageerror', (e) => page.errors.push(String(e)));
  return page;
}

async function getDoc(id, query = '') {
  const r = await fetch(`${base}/v1/probes/${id}${query}`);
  assert.equal(r.status, 200, `GET /v1/probes/${id}${query}: ${r.status}`);
  return r.json();
}

async function shot(page, name) {
  fs.mkdirSync(ARTIFACTS, { recursive: true });
  const file = path.join(ARTIFACTS, name);
  await page.screenshot({ path: file, fullPage: true });
  return file;
}

// ------------------------------------------------------------------------------------------

before(async () => {
  server = await startProbeServer(SERVER);
  base = server.base;
  browser = await launchChromium();
});

after(async () => {
  if (browser) await browser.close();
  if (server) await server.stop();
});

test('an upload through the file input draws #view = sRGB(2^EV E(n)/pi)', async () => {
  const page = await newPage();
  const posts = [];
  page.on('request', (r) => { if (r.method() === 'POST') posts.push(r); });
  await page.goto(`${base}/?tonemap=none&exposure=-1`);
  assert.equal(await waitForState(page, ['idle', 'error'], 30000), 'idle', 'the page must wait for a probe');
  await page.setInputFiles('#file', { name: 'generated.pfm', mimeType: 'application/octet-stream', buffer: generatedProbe() });
  const st = await waitForState(page, ['rendered', 'error']);
  assert.equal(st, 'rendered', `state ${st}: ${await page.textContent('#message')}`);
  assert.equal(posts.length, 1, 'one POST');
  const url = new URL(posts[0].url());
  assert.equal(url.pathname, '/v1/probes');
  assert.deepEqual([url.searchParams.get('layout'), url.searchParams.get('order'), url.searchParams.get('frame')], ['auto', '2', 'threejs']);
  assert.equal(posts[0].headers()['content-type'], 'application/octet-stream');
  uploadedId = new URL(page.url()).searchParams.get('probe');
  assert.match(uploadedId || '', /^[0-9a-f]{64}$/, 'the page puts ?probe=ID in its URL after an upload');
  const doc = await getDoc(uploadedId);
  assert.deepEqual(await page.evaluate(() => ['view', 'scene'].map((id) => {
    const gl = document.getElementById(id).getContext('webgl2');
    return gl instanceof WebGL2RenderingContext && gl.getContextAttributes().preserveDrawingBuffer;
  })), [true, true], 'both canvases are WebGL2 with preserveDrawingBuffer: true');
  const inside = await checkView(page, doc, -1, 'none');
  await checkSceneDrawn(page);
  assert.match(await page.textContent('#env-source'), /uploaded image/, 'an equirect PFM is shown as the background');
  assert.equal(await page.locator('#coefficients tbody tr').count(), 9);
  assert.match(await page.textContent('#timings'), /server/);
  assert.deepEqual(page.errors, []);
  console.log(`# ${inside} #view samples within ${TOLERANCE}/255; screenshot ${await shot(page, 'page-upload.png')}`);
  // Opened again by id in the same browser: the background decoded at upload is kept.
  const kept = await page.evaluate(async (id) => {
    for (let i = 0; i < 100; ++i) {
      const found = await new Promise((resolve) => {
        const r = indexedDB.open('probe-page');
        r.onupgradeneeded = () => r.transaction.abort();  // not there yet: create nothing
        r.onsuccess = () => {
          try {
            const g = r.result.transaction('environments').objectStore('environments').getKey(id);
            g.onsuccess = () => { resolve(g.result === id); r.result.close(); };
            g.onerror = () => resolve(false);
          } catch (_) { resolve(false); }
        };
        r.onerror = () => resolve(false);
      });
      if (found) return true;
      await new Promise((r) => setTimeout(r, 50));
    }
    return false;
  }, uploadedId);
  assert.ok(kept, 'the page keeps the decoded background in IndexedDB');
  await page.goto(`${base}/?probe=${uploadedId}&exposure=-1`);
  assert.equal(await waitForState(page, ['rendered', 'error']), 'rendered');
  assert.match(await page.textContent('#env-source'), /uploaded image.*kept in this browser/);
  await checkView(page, doc, -1, 'none');
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('the upload shows its progress (throttled network)', async () => {
  const page = await newPage();
  await page.goto(`${base}/`);
  await waitForState(page, ['idle']);
  const cdp = await page.context().newCDPSession(page);
  await cdp.send('Network.enable');
  await cdp.send('Network.emulateNetworkConditions', { offline: false, latency: 10, downloadThroughput: 100e6, uploadThroughput: 1e6 });
  await page.evaluate(() => {
    window.progressSeen = [];
    const record = () => window.progressSeen.push([document.getElementById('progress').value,
      document.getElementById('progress-box').hidden, document.getElementById('progress-text').textContent]);
    new MutationObserver(record).observe(document.getElementById('controls'), { attributes: true, subtree: true, childList: true, characterData: true });
  });
  await page.setInputFiles('#file', { name: 'larger.pfm', mimeType: 'application/octet-stream', buffer: generatedProbe(256, 128) });
  assert.equal(await waitForState(page, ['rendered', 'error']), 'rendered');
  const seen = await page.evaluate(() => window.progressSeen);
  const partial = seen.filter(([v, hidden, text]) => !hidden && v > 0 && v < 1 && /Uploading .* of /.test(text));
  assert.ok(partial.length >= 2, `the progress bar should move during the upload; saw ${JSON.stringify(seen.slice(0, 6))}`);
  assert.ok(await page.isHidden('#progress-box'), 'the progress bar goes away once the probe is drawn');
  await page.close();
});

test('?probe=ID with tonemap, exposure and frame parameters', async () => {
  assert.ok(uploadedId, 'needs the upload of the previous test');
  const page = await newPage(NARROW);
  await page.goto(`${base}/?probe=${uploadedId}&tonemap=aces&exposure=0.5&frame=paper`);
  const st = await waitForState(page, ['rendered', 'error']);
  assert.equal(st, 'rendered', `state ${st}: ${await page.textContent('#message')}`);
  assert.equal(await page.inputValue('#tonemap'), 'aces');
  assert.equal(await page.inputValue('#frame'), 'paper');
  assert.equal(Number(await page.inputValue('#exposure')), 0.5);
  assert.equal((await getDoc(uploadedId, '?frame=paper')).frame, 'paper');
  // The picture is in the views' own frame whatever the document's: the threejs document's.
  const doc = await getDoc(uploadedId, '?frame=threejs');
  await checkView(page, doc, 0.5, 'aces');
  await checkSceneDrawn(page);
  // Orbiting the scene with the mouse changes the scene, not #view.
  const sceneSum = () => page.evaluate(() => {
    const gl = document.getElementById('scene').getContext('webgl2');
    const px = new Uint8Array(gl.drawingBufferWidth * gl.drawingBufferHeight * 4);
    gl.readPixels(0, 0, gl.drawingBufferWidth, gl.drawingBufferHeight, gl.RGBA, gl.UNSIGNED_BYTE, px);
    let h = 0;
    for (let i = 0; i < px.length; i += 7) h = (h * 31 + px[i]) >>> 0;
    return h;
  });
  const before = await sceneSum();
  const box = await page.locator('#scene').boundingBox();
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  await page.mouse.down();
  await page.mouse.move(box.x + box.width / 2 + 120, box.y + box.height / 2 + 30, { steps: 4 });
  await page.mouse.up();
  await page.waitForFunction(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(() => r(true)))));
  assert.notEqual(await sceneSum(), before, 'dragging in #scene orbits the camera');
  await checkView(page, doc, 0.5, 'aces');
  // Changing the controls redraws with the new values (order 1: four coefficients).
  await page.selectOption('#tonemap', 'none');
  await page.selectOption('#order', '1');
  await page.waitForFunction(() => document.querySelectorAll('#coefficients tbody tr').length === 4 && document.body.dataset.state === 'rendered');
  await checkView(page, await getDoc(uploadedId, '?frame=threejs&order=1'), 0.5, 'none');
  assert.match(page.url(), /tonemap=none/);
  // The server's suggested exposure (doc.exposure.ev), one click away.
  const order1 = await getDoc(uploadedId, '?frame=threejs&order=1');
  if (order1.exposure && Number.isFinite(order1.exposure.ev)) {
    const ev = order1.exposure.ev - Math.log2(order1.exposure.normalization_scale || 1);
    await page.click('#auto-exposure');
    await page.waitForFunction(() => new URL(location.href).searchParams.get('exposure') === 'auto');
    await checkView(page, order1, ev, 'none');
    // exposure=auto in the URL, as for preview.png, and by default: the URL then says auto.
    const doc2 = await getDoc(uploadedId);
    const auto = doc2.exposure.ev - Math.log2(doc2.exposure.normalization_scale || 1);
    assert.ok(Math.abs(auto) > 0.5, `the generated probe's auto exposure (${auto} EV) must differ from 0 for this check`);
    for (const query of ['&exposure=auto', '']) {
      await page.goto(`${base}/?probe=${uploadedId}${query}&tonemap=aces`);
      assert.equal(await waitForState(page, ['rendered', 'error']), 'rendered');
      await checkView(page, doc2, auto, 'aces');
      assert.equal(new URL(await page.evaluate(() => location.href)).searchParams.get('exposure'), 'auto', `?probe=ID${query}: the URL says exposure=auto`);
      assert.match(await page.textContent('#exposure-value'), /\(auto\)/);
    }
    // An explicit EV wins.
    await page.goto(`${base}/?probe=${uploadedId}&exposure=0&tonemap=aces`);
    assert.equal(await waitForState(page, ['rendered', 'error']), 'rendered');
    await checkView(page, doc2, 0, 'aces');
  }
  assert.deepEqual(page.errors, []);
  await shot(page, 'page-stored.png');
  await page.close();
});

// The C++ EGL renderer's preview of the generated probe: from the server, or (when the server
// was built without its renderer) from probe-sh --preview beside it; null with the reason.
// `lights`: the preview's light parameters ({ light: '2,2,2', intensity: '5', ... }); exposure
// undefined: left out (the default, auto); `probe`: another probe than the generated one, with
// its id and file, and sun=1.
async function cppPreview(size, exposure, tonemap, lights = {}, probe = { id: uploadedId, file: generatedProbe(), sun: false }) {
  const lightQuery = Object.entries(lights).map(([k, v]) => `&${k}=${encodeURIComponent(v).replace(/%2C/g, ',')}`).join('');
  const exposureQuery = exposure === undefined ? '' : `&exposure=${exposure}`;
  const url = `${base}/v1/probes/${probe.id}/preview.png?size=${size}${exposureQuery}&tonemap=${tonemap}&background=0${lightQuery}${probe.sun ? '&sun=1' : ''}`;
  const r = await fetch(url);
  if (r.status === 200) return { png: Buffer.from(await r.arrayBuffer()), source: 'GET preview.png' };
  const why = await r.text();
  assert.equal(r.status, 503, `GET preview.png: ${r.status} ${why}`);
  const probeSh = process.env.PROBE_SH || process.argv[3] || path.join(path.dirname(SERVER), 'probe-sh');
  if (!fs.existsSync(probeSh)) return { skip: `the server has no preview renderer (${why.trim()}) and there is no ${probeSh}` };
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'page-test-preview-'));
  try {
    fs.writeFileSync(path.join(dir, 'probe.pfm'), probe.file);
    const out = path.join(dir, 'preview.png');
    const lightArgs = Object.entries(lights).flatMap(([k, v]) => [`--${k.replace('_', '-')}`, v]);
    const exposureArgs = exposure === undefined ? [] : ['--exposure', String(exposure)];
    const p = spawnSync(probeSh, ['--preview', out, '--size', String(size), ...exposureArgs, '--tonemap', tonemap,
      ...lightArgs, ...(probe.sun ? ['--sun', '1'] : []), path.join(dir, 'probe.pfm')], { encoding: 'utf8' });
    if (p.status !== 0 || !fs.existsSync(out)) return { skip: `the server has no preview renderer and probe-sh --preview failed: ${(p.stderr || '').trim()}` };
    return { png: fs.readFileSync(out), source: 'probe-sh --preview' };
  } finally {
    fs.rmSync(dir, { recursive: true, force: true });
  }
}

// #view's drawing buffer against a PNG (decoded by the browser, no colour conversion): the
// pixels compared (alpha 255 in the PNG), the largest difference, how many channel values
// differ by more than TOLERANCE, and how many pixels the sphere covers in one but not the other.
async function compareViewWithPng(page, pngBuffer) {
  return page.evaluate(async ({ png, tolerance }) => {
    const bytes = Uint8Array.from(atob(png), (c) => c.charCodeAt(0));
    const bitmap = await createImageBitmap(new Blob([bytes], { type: 'image/png' }),
      { colorSpaceConversion: 'none', premultiplyAlpha: 'none' });
    const c = document.createElement('canvas');
    c.width = bitmap.width; c.height = bitmap.height;
    const ctx = c.getContext('2d');
    ctx.drawImage(bitmap, 0, 0);
    const ref = ctx.getImageData(0, 0, c.width, c.height).data;  // top row first
    const gl = document.getElementById('view').getContext('webgl2');
    const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
    if (w !== c.width || h !== c.height) return { error: `preview ${c.width}x${c.height}, #view ${w}x${h}` };
    const px = new Uint8Array(w * h * 4);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);  // bottom row first
    let compared = 0, maxDiff = 0, over = 0, alphaMismatch = 0;
    for (let y = 0; y < h; ++y) {
      for (let x = 0; x < w; ++x) {
        const a = ((h - 1 - y) * w + x) * 4, b = (y * w + x) * 4;
        if ((px[a + 3] === 255) !== (ref[b + 3] === 255)) { ++alphaMismatch; continue; }
        if (ref[b + 3] !== 255) continue;
        ++compared;
        for (let i = 0; i < 3; ++i) {
          const d = Math.abs(px[a + i] - ref[b + i]);
          maxDiff = Math.max(maxDiff, d);
          if (d > tolerance) ++over;
        }
      }
    }
    return { compared, maxDiff, over, alphaMismatch };
  }, { png: pngBuffer.toString('base64'), tolerance: TOLERANCE });
}


// Two animation frames: what queueScene asked for is drawn.
const nextFrames = (page) => page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(() => r(true)))));

test('#view equals the C++ EGL preview (preview.png, or probe-sh --preview) pixel for pixel', async (t) => {
  assert.ok(uploadedId, 'needs the upload of the first test');
  const page = await newPage();
  await page.goto(`${base}/?probe=${uploadedId}&tonemap=aces&exposure=-0.5`);
  assert.equal(await waitForState(page, ['rendered', 'error']), 'rendered');
  const size = await page.evaluate(() => document.getElementById('view').width);
  const preview = await cppPreview(size, -0.5, 'aces');
  if (preview.skip) {
    await page.close();
    t.skip(preview.skip);
    return;
  }
  const result = await compareViewWithPng(page, preview.png);
  assert.ok(!result.error, result.error);
  assert.ok(result.compared > 0.7 * size * size, `compared only ${result.compared} pixels`);
  assert.equal(result.alphaMismatch, 0, 'the sphere covers the same pixels');
  assert.equal(result.over, 0, `${result.over} channel values differ by more than 2/255 (max ${result.maxDiff})`);
  console.log(`# #view vs ${preview.source}: ${result.compared} pixels, max difference ${result.maxDiff}/255`);
  await page.close();
});

const LIGHT_KEYS = ['light', 'intensity', 'specular', 'hardness', 'ambient', 'env_strength'];

test('the light parameters: #view equals preview.png with the same lights; light off is the plain preview', async (t) => {
  assert.ok(uploadedId, 'needs the upload of the first test');
  const page = await newPage(NARROW);
  const open = async (query) => {
    await page.goto(`${base}/?probe=${uploadedId}&${query}`);
    const st = await waitForState(page, ['rendered', 'error']);
    assert.equal(st, 'rendered', `?${query}: state ${st}: ${await page.textContent('#message')}`);
    return readCanvas(page, 'view');
  };
  const lightsInUrl = async () => {  // location itself: page.url() follows replaceState late
    const q = new URL(await page.evaluate(() => location.href)).searchParams;
    return Object.fromEntries(LIGHT_KEYS.filter((k) => q.has(k)).map((k) => [k, q.get(k)]));
  };
  const plain = await open('tonemap=none');
  const plainScene = await readCanvas(page, 'scene');
  assert.equal(await page.isChecked('#point-light'), false, 'the point light is off by default');
  assert.deepEqual(await lightsInUrl(), {}, 'no light parameters in the URL by default');
  // Off: the bytes of the plain preview (intensity is not read with the light off).
  const off = await open('tonemap=none&light=off&ambient=0&env_strength=1&intensity=7');
  assert.ok(off.px.equals(plain.px), 'light=off, ambient=0, env_strength=1 give the bytes of the plain preview');
  // On.
  const lit = await open('light=2,2,2&intensity=5&tonemap=none');
  assert.deepEqual(page.errors, []);
  assert.equal(await page.isChecked('#point-light'), true);
  assert.deepEqual(await Promise.all(['#light-x', '#light-y', '#light-z', '#intensity', '#specular', '#hardness', '#ambient', '#env-strength']
    .map((id) => page.inputValue(id))), ['2', '2', '2', '5', '0.5', '32', '0', '1'], 'the controls show the URL and the defaults');
  assert.deepEqual(await lightsInUrl(), { light: '2,2,2', intensity: '5' }, 'the page keeps the lights in its URL');
  // Where the light hits (the upper right front) #view gets brighter: by 8/255 summed over the
  // channels, or up to white where less headroom is left (tonemap none clips, and the probe's
  // sun is there too). Nowhere darker; where the light cannot reach (n.(L - n) < 0) the bytes
  // are those of the plain preview.
  const { w, h } = lit;
  let hit = 0, hitChanged = 0, hitSum = 0, behind = 0, behindMax = 0, white = 0, darker = 0;
  for (let row = 0; row < h; ++row) {
    for (let col = 0; col < w; ++col) {
      const x = ((col + 0.5) / w) * 2 - 1, y = ((row + 0.5) / h) * 2 - 1, r2 = x * x + y * y;
      if (r2 > 0.97) continue;
      const n = [x, y, Math.sqrt(1 - r2)];
      const facing = n[0] * (2 - n[0]) + n[1] * (2 - n[1]) + n[2] * (2 - n[2]);
      const o = (row * w + col) * 4;
      let gain = 0, headroom = 0, d = 0;
      for (let i = 0; i < 3; ++i) {
        gain += lit.px[o + i] - plain.px[o + i];
        headroom += 255 - plain.px[o + i];
        d = Math.max(d, Math.abs(lit.px[o + i] - plain.px[o + i]));
        if (lit.px[o + i] < plain.px[o + i]) ++darker;
      }
      if (x > 0.25 && y > 0.25 && n[2] > 0.25) {
        if (headroom === 0) {
          ++white;
          continue;
        }
        ++hit;
        hitSum += gain;
        if (gain >= Math.min(8, headroom)) ++hitChanged;
      } else if (facing < -0.05) {
        ++behind;
        behindMax = Math.max(behindMax, d);
      }
    }
  }
  assert.ok(hit > 2000 && behind > 2000, `too few pixels: ${hit} lit, ${behind} behind`);
  assert.equal(darker, 0, 'the light only adds');
  assert.ok(hitChanged >= 0.95 * hit, `only ${hitChanged} of ${hit} pixels of the upper right front (not white unlit) got brighter by 8/255 (or to white)`);
  assert.equal(behindMax, 0, 'pixels the light cannot reach are unchanged');
  // The scene gets the same lights.
  const litScene = await readCanvas(page, 'scene');
  let sceneChanged = 0;
  for (let i = 0; i < litScene.px.length; i += 4) if (litScene.px[i] !== plainScene.px[i] || litScene.px[i + 1] !== plainScene.px[i + 1]) ++sceneChanged;
  assert.ok(sceneChanged > 0.02 * litScene.w * litScene.h, `the point light changes only ${sceneChanged} scene pixels`);
  // The server's preview with the same parameters.
  // The page opened without exposure, the preview asked without it: both exposure=auto.
  assert.equal(new URL(await page.evaluate(() => location.href)).searchParams.get('exposure'), 'auto');
  const compare = async (lights, what) => {
    const preview = await cppPreview(w, undefined, 'none', lights);
    if (preview.skip) return preview.skip;
    const r = await compareViewWithPng(page, preview.png);
    assert.ok(!r.error, r.error);
    assert.ok(r.compared > 0.7 * w * h, `compared only ${r.compared} pixels`);
    assert.equal(r.alphaMismatch, 0, `${what}: the sphere covers the same pixels`);
    assert.equal(r.over, 0, `${what}: ${r.over} channel values differ from ${preview.source} by more than ${TOLERANCE}/255 (max ${r.maxDiff})`);
    console.log(`# ${what}: #view vs ${preview.source} ${JSON.stringify(lights)}: ${r.compared} pixels, max difference ${r.maxDiff}/255`);
    return '';
  };
  const skipped = await compare({ light: '2,2,2', intensity: '5' }, 'light=2,2,2&intensity=5');
  console.log(`# light=2,2,2&intensity=5: ${hitChanged}/${hit} pixels of the upper right front brighter by 8/255 or to white (mean gain ${(hitSum / hit).toFixed(1)}/255 over r+g+b; ${white} white unlit), ${behind} behind unchanged`);
  await shot(page, 'page-light.png');
  // The checkbox: off gives the plain bytes again and drops light from the URL; on restores.
  await page.uncheck('#point-light');
  await page.waitForFunction(() => !new URL(location.href).searchParams.has('light'));
  assert.ok((await readCanvas(page, 'view')).px.equals(plain.px), 'unchecking the point light gives the plain preview');
  await page.check('#point-light');
  await page.waitForFunction(() => new URL(location.href).searchParams.get('light') === '2,2,2');
  assert.ok((await readCanvas(page, 'view')).px.equals(lit.px), 'checking it again gives the lit preview');
  // Every control, into the URL, and the same image as the server's with that URL's lights.
  // (Five values set quietly, then one typed: the page reads every control on each input, and
  // one redraw of #scene in software GL is what costs here.)
  await page.evaluate(() => Object.entries({ 'light-x': '-3', specular: '1,0.5,0.25', hardness: '8', ambient: '0.02,0,0.05', 'env-strength': '0.5' })
    .forEach(([id, v]) => { document.getElementById(id).value = v; }));
  await page.fill('#intensity', '9,6,3');
  const want = { light: '-3,2,2', intensity: '9,6,3', specular: '1,0.5,0.25', hardness: '8', ambient: '0.02,0,0.05', env_strength: '0.5' };
  assert.deepEqual(await lightsInUrl(), want, 'the controls go into the URL');
  assert.equal(await page.evaluate(() => document.body.dataset.state), 'rendered');
  if (!skipped) await compare(await lightsInUrl(), 'the controls');
  // A value the server refuses: the page says so and keeps the last valid lights.
  const before = await readCanvas(page, 'view');
  await page.fill('#hardness', '0');
  assert.equal(await waitForState(page, ['error']), 'error');
  assert.match(await page.textContent('#message'), /hardness.*1\.\.10000/);
  assert.ok((await readCanvas(page, 'view')).px.equals(before.px), 'a refused value changes nothing');
  await page.fill('#hardness', '8');
  assert.equal(await waitForState(page, ['rendered']), 'rendered');
  assert.equal(await page.textContent('#message'), '');
  // Refused values in the URL: the next test, over the whole table of cases.
  assert.deepEqual(page.errors, []);
  await page.close();
  if (skipped) t.skip(`not compared with the C++ preview: ${skipped}`);
});

// The light parameters' table of cases (tests/fixtures/preview_light_params.json), which
// tests/render/preview_light_params_test.cpp runs through the server's parser.
const LIGHT_CASES = JSON.parse(fs.readFileSync(path.join(REPO, 'tests', 'fixtures', 'preview_light_params.json'), 'utf8'));

test('the light parameters table: the page parses as the server does, in the same words', async () => {
  assert.ok(uploadedId, 'needs the upload of the first test');
  const lp = await import(pathToFileURL(path.join(REPO, 'web', 'lighting-params.js')).href);
  assert.ok(LIGHT_CASES.accepted.length >= 10 && LIGHT_CASES.refused.length >= 20, 'the table has its cases');
  // The page's parser (web/lighting-params.js), in Node.js.
  for (const c of LIGHT_CASES.accepted) {
    const l = lp.lightingFromQuery(c.query);
    const w = c.lighting;
    assert.deepEqual([l.pointLight, l.position, l.intensity, l.specular, l.hardness, l.ambient, l.envStrength],
      [w.point_light, w.position, w.intensity, w.specular, w.hardness, w.ambient, w.env_strength], `${c.why}: ${JSON.stringify(c.query)}`);
  }
  for (const c of LIGHT_CASES.refused) {
    assert.throws(() => lp.lightingFromQuery([[c.key, c.value]]), (e) => e instanceof lp.LightParameterError && e.message === c.message,
      `${c.why}: ${c.key}=${c.value} must be refused with "${c.message}"`);
  }
  // The server (GET preview.png) refuses each with the table's words, and the page's URL (one
  // case per key: the page's parser itself has run every case above).
  const page = await newPage(NARROW);
  const keysSeen = new Set();
  for (const c of LIGHT_CASES.refused) {
    const bad = `${c.key}=${encodeURIComponent(c.value)}`;
    const r = await fetch(`${base}/v1/probes/${uploadedId}/preview.png?size=8&${bad}`);
    assert.equal(r.status, 400, `the server refuses ${bad}`);
    assert.equal((await r.json()).error.message, c.message, `the server's words for ${bad}`);
    if (keysSeen.has(c.key)) continue;
    keysSeen.add(c.key);
    await page.goto(`${base}/?probe=${uploadedId}&${bad}`);
    assert.equal(await waitForState(page, ['rendered', 'error']), 'error', `the page refuses ${bad}`);
    const message = await page.textContent('#message');
    const expected = c.message.replace(/^.*expected /, '');
    assert.ok(message.includes(`${c.key}=${c.value}`) && message.includes(expected), `the page says '${message}' for ${bad}, the table '${expected}'`);
  }
  // An accepted query in the page's URL: the page starts and its light controls show the
  // table's lights.
  for (const c of LIGHT_CASES.accepted.filter((a) => a.query.length > 0 && a.query.every(([k]) => lp.LIGHT_KEYS.includes(k)))) {
    const query = c.query.map(([k, v]) => `${k}=${encodeURIComponent(v)}`).join('&');
    await page.goto(`${base}/?${query}`);
    assert.equal(await waitForState(page, ['idle', 'error']), 'idle', `${c.why}: the page accepts ?${query}: ${await page.textContent('#message')}`);
    const w = c.lighting;
    const shown = await page.evaluate(() => [document.getElementById('point-light').checked,
      ...['light-x', 'light-y', 'light-z', 'intensity', 'specular', 'hardness', 'ambient', 'env-strength'].map((id) => document.getElementById(id).value)]);
    assert.deepEqual(shown, [w.point_light, ...w.position.map(String), ...[w.intensity, w.specular].map(lp.formatLightVector),
      String(w.hardness), lp.formatLightVector(w.ambient), String(w.env_strength)], `${c.why}: the controls show ?${query}`);
  }
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('the ambient-occlusion toggle changes the scene near the contact points, not #view', async () => {
  assert.ok(uploadedId, 'needs the upload of the first test');
  const page = await newPage(NARROW);
  await page.goto(`${base}/?probe=${uploadedId}&tonemap=none`);
  assert.equal(await waitForState(page, ['rendered', 'error']), 'rendered');
  assert.equal(await page.isChecked('#occlusion'), true, 'ambient occlusion is on by default');
  await nextFrames(page);
  const view0 = await readCanvas(page, 'view'), scene0 = await readCanvas(page, 'scene');
  await page.uncheck('#occlusion');
  await nextFrames(page);
  const view1 = await readCanvas(page, 'view'), scene1 = await readCanvas(page, 'scene');
  assert.ok(view1.px.equals(view0.px), 'the toggle changes nothing in #view');
  // The contact points of the two spheres with the floor, seen by the page's default camera.
  const { w, h } = scene0;
  const { project } = sceneCamera(w, h);
  const darker = (o) => Math.max(scene1.px[o] - scene0.px[o], scene1.px[o + 1] - scene0.px[o + 1], scene1.px[o + 2] - scene0.px[o + 2]);
  const found = {};
  for (const [name, contact] of [['sphere A', [-0.85, 0, 0.15]], ['sphere B', [0.78, 0, 0.72]]]) {
    const [cx, cy] = project(contact);
    const r = Math.round(0.06 * h);
    let most = 0;
    for (let row = Math.max(0, Math.round(cy) - r); row <= Math.min(h - 1, Math.round(cy) + r); ++row)
      for (let col = Math.max(0, Math.round(cx) - r); col <= Math.min(w - 1, Math.round(cx) + r); ++col) most = Math.max(most, darker((row * w + col) * 4));
    found[name] = most;
  }
  for (const [name, most] of Object.entries(found)) assert.ok(most >= 12, `near ${name}'s contact point the occlusion darkens by only ${most}/255`);
  let brighter = 0, changed = 0, top = 0;
  for (let i = 0; i < scene0.px.length; i += 4) {
    if (-darker(i) > 1) ++brighter;
    if (darker(i) !== 0 || -darker(i) !== 0) {
      ++changed;
      if (i / 4 >= w * Math.floor(0.9 * h)) ++top;  // the top tenth: the environment
    }
  }
  assert.equal(brighter, 0, 'occlusion only darkens');
  assert.equal(top, 0, 'the environment (top of the image) is unchanged');
  assert.ok(changed > 0.02 * w * h, `the toggle changes only ${changed} scene pixels`);
  console.log(`# occlusion: ${changed} scene pixels change, at most ${found['sphere A']}/255 and ${found['sphere B']}/255 near the contact points; #view unchanged`);
  assert.deepEqual(page.errors, []);
  await page.close();
});

// ------------------------------------------------------------------------------------------
// "Sun from the probe" (sun=1 in #view and #scene)

test('"sun from the probe": #view as preview.png?sun=1, the floor in a sphere\'s sun shadow darker than beside it, the URL, links and matrices follow; off, the page is as before', async () => {
  const sunTarget = [-0.35, 0.8, -0.5];
  const up = await fetch(`${base}/v1/probes?layout=equirect`, { method: 'POST', headers: { 'Content-Type': 'application/octet-stream' }, body: sunnyProbe(sunTarget) });
  assert.equal(up.status, 201, `upload of the sunny probe: ${up.status} ${await up.clone().text()}`);
  const { id } = await up.json();
  const doc = await getDoc(id, '?sun=1');
  assert.ok(doc.sun, `the server finds the sun of the synthetic probe (stats.sun: ${JSON.stringify(doc.stats.sun)})`);
  const d = doc.sun.direction;
  const angle = (Math.acos(Math.min(1, d.reduce((s, v, i) => s + v * sunTarget[i], 0) / Math.hypot(...sunTarget))) * 180) / Math.PI;
  assert.ok(angle < 1, `the sun found is ${angle.toFixed(2)} degrees from where the probe has it`);

  const page = await newPage(NARROW);
  await page.goto(`${base}/?probe=${id}&tonemap=none&exposure=0`);
  assert.equal(await waitForState(page, ['rendered', 'error']), 'rendered');
  assert.equal(await page.isChecked('#sun'), false, 'the sun toggle is off by default');
  await nextFrames(page);
  const view0 = await readCanvas(page, 'view'), scene0 = await readCanvas(page, 'scene');
  const stats0 = await page.textContent('#stats');
  assert.ok(!stats0.includes('Sun:'), 'no sun rows while the toggle is off');

  const sunRequests = [];
  page.on('request', (r) => { if (/[?&]sun=1/.test(r.url())) sunRequests.push(r.url()); });
  await page.check('#sun');
  assert.equal(await waitForState(page, ['rendered', 'error']), 'rendered');
  await nextFrames(page);
  assert.equal(sunRequests.length, 1, 'the toggle fetches the sun=1 document once');
  const view1 = await readCanvas(page, 'view'), scene1 = await readCanvas(page, 'scene');
  // #view shows what lights the scene: the residual plus the sun, as preview.png?sun=1.
  await checkView(page, { matrices: doc.residual.matrices, sun: doc.sun }, 0, 'none');
  assert.ok(!view1.px.equals(view0.px), 'the sun toggle changes #view');
  const preview = await cppPreview(view1.w, 0, 'none', {}, { id, file: sunnyProbe(sunTarget), sun: true });
  if (!preview.skip) {
    const r = await compareViewWithPng(page, preview.png);
    assert.ok(!r.error, r.error);
    assert.equal(r.alphaMismatch, 0, 'the sphere covers the same pixels');
    assert.equal(r.over, 0, `${r.over} channel values differ from ${preview.source} with sun=1 by more than ${TOLERANCE}/255 (max ${r.maxDiff})`);
    console.log(`# sun on: #view vs ${preview.source} sun=1: ${r.compared} pixels, max difference ${r.maxDiff}/255`);
  } else {
    console.log(`# sun on: #view not compared with the C++ preview: ${preview.skip}`);
  }
  // The URL, the links and the Matrices panel follow: sun=1, the residual's matrices and the sun.
  const url = new URL(await page.evaluate(() => location.href));
  assert.equal(url.searchParams.get('sun'), '1', 'the URL keeps sun=1');
  const previewLink = new URL(await page.getAttribute('#preview-link', 'href'), base);
  assert.equal(previewLink.searchParams.get('sun'), '1', 'the server preview link carries sun=1');
  assert.equal(new URL(await page.getAttribute('#json-link', 'href'), base).searchParams.get('sun'), '1', 'the JSON link carries sun=1');
  const matrices = await page.inputValue('#matrices');
  const literal = (v) => v.map((x) => x.toPrecision(7)).join(', ');
  for (const c of ['r', 'g', 'b']) assert.ok(matrices.includes(`const M${c} = new Float32Array([${literal(doc.residual.matrices[c])}]);`), `the Matrices panel gives the residual's M${c}: ${matrices}`);
  assert.ok(matrices.includes(`const sunDirection = [${literal(doc.sun.direction)}];`) && matrices.includes(`const sunIrradiance = [${literal(doc.sun.irradiance)}];`), `the Matrices panel gives the sun: ${matrices}`);
  assert.ok(!matrices.includes(literal(doc.matrices.r)), 'not the whole probe\'s matrices');

  // Sphere A's shadow on the floor (test_probes.mjs: floor points classed by rays).
  const { w, h } = scene1;
  const cam = sceneCamera(w, h);
  const { shadow, lit } = floorShadowPoints(d, cam.pos);
  const luminance = (img, p) => {
    const [x, y] = cam.project(p).map(Math.round);
    const o = (y * w + x) * 4;
    return (img.px[o] + img.px[o + 1] + img.px[o + 2]) / 3;
  };
  assert.ok(shadow.length >= 20 && lit.length >= 20, `visible floor points: ${shadow.length} in the shadow, ${lit.length} lit`);
  const mean = (img, set) => set.reduce((s, p) => s + luminance(img, p), 0) / set.length;
  const onGap = mean(scene1, lit) - mean(scene1, shadow);
  const offGap = mean(scene0, lit) - mean(scene0, shadow);
  console.log(`# sun: ${doc.sun.direction.map((v) => v.toFixed(3))}, ${angle.toFixed(2)} deg off; floor lit - shadow ${onGap.toFixed(1)}/255 with the sun (${lit.length} and ${shadow.length} points), ${offGap.toFixed(1)}/255 without`);
  assert.ok(onGap >= 30, `with the sun the shadowed floor is only ${onGap.toFixed(1)}/255 darker than the lit floor beside it`);
  assert.ok(onGap - offGap >= 25, `the sun's shadow adds only ${(onGap - offGap).toFixed(1)}/255 to the difference the SH alone gives (${offGap.toFixed(1)})`);
  let darkerShadow = 0;
  for (const p of shadow) if (luminance(scene1, p) < Math.min(...lit.map((q) => luminance(scene1, q)))) ++darkerShadow;
  assert.ok(darkerShadow >= 0.9 * shadow.length, `only ${darkerShadow} of ${shadow.length} shadowed floor points are darker than every lit one`);

  // Frame paper: other numbers, the same picture (the shadow is not mirrored).
  await page.selectOption('#frame', 'paper');
  await page.waitForFunction(() => document.body.dataset.state === 'rendered' && new URL(location.href).searchParams.get('frame') === 'paper'
    && document.getElementById('matrices').value.includes('frame paper'));
  await nextFrames(page);
  const paper = await getDoc(id, '?sun=1&frame=paper');
  // frames.js turns the paper document into the threejs one (the views' frame).
  const { toViewFrame } = await import(pathToFileURL(path.join(REPO, 'web', 'frames.js')).href);
  const converted = toViewFrame('paper', { matrices: paper.residual.matrices, coefficients: paper.coefficients, sunDirection: paper.sun.direction });
  const close = (a, b) => a.length === b.length && a.every((v, i) => Math.abs(v - b[i]) <= 1e-12 * Math.max(1, Math.abs(b[i])));
  assert.ok(['r', 'g', 'b'].every((c) => close(converted.matrices[c], doc.residual.matrices[c])), 'frames.js: the paper residual matrices become the threejs ones');
  assert.ok(converted.coefficients.every((c, k) => close(c, doc.coefficients[k])), 'frames.js: the paper coefficients become the threejs ones');
  assert.ok(close(converted.sunDirection, doc.sun.direction), 'frames.js: the paper sun direction becomes the threejs one');
  assert.ok((await page.inputValue('#matrices')).includes(`const sunDirection = [${literal(paper.sun.direction)}];`), 'frame paper: the sun in the paper frame');
  for (const [name, before] of [['view', view1], ['scene', scene1]]) {
    const now = await readCanvas(page, name);
    let most = 0;
    for (let i = 0; i < now.px.length; ++i) most = Math.max(most, Math.abs(now.px[i] - before.px[i]));
    assert.ok(most <= 1, `frame paper changes #${name} by ${most}/255 (the picture must not depend on the frame)`);
  }
  await page.selectOption('#frame', 'threejs');
  await page.waitForFunction(() => document.body.dataset.state === 'rendered' && document.getElementById('matrices').value.includes('frame threejs'));
  await nextFrames(page);

  // A shared link reopens with the sun.
  const again = await newPage(NARROW);
  await again.goto(url.href);
  await again.waitForFunction(() => document.body.dataset.state === 'rendered' && document.getElementById('matrices').value.includes('sunDirection'), null, { timeout: 60000 });
  await nextFrames(again);
  assert.equal(await again.isChecked('#sun'), true, 'the link with sun=1 opens with the toggle on');
  assert.ok((await readCanvas(again, 'view')).px.equals(view1.px) && (await readCanvas(again, 'scene')).px.equals(scene1.px), 'the shared link shows the same #view and #scene');
  assert.deepEqual(again.errors, []);
  await again.close();

  // The Statistics panel shows the sun: its direction, colour and the errors of both models.
  const stats = Object.fromEntries(await page.evaluate(() => [...document.querySelectorAll('#stats tr')]
    .filter((r) => r.cells.length === 2).map((r) => [r.cells[0].textContent, r.cells[1].textContent])));
  const tuple = (v) => `(${v.map((x) => String(Number(x.toPrecision(4)))).join(', ')})`;
  assert.match(await page.textContent('#stats'), /Sun: found/);
  assert.equal(stats.direction, tuple(doc.sun.direction));
  const top = Math.max(...doc.sun.irradiance);
  assert.equal(stats['colour (r, g, b)'], tuple(doc.sun.irradiance.map((v) => v / top)));
  const pc = (x) => `${Number((100 * x).toPrecision(3))} %`;
  for (const [key, label] of [['sh_only', 'error, SH only'], ['sun_plus_residual', 'error, sun + residual']])
    assert.equal(stats[label], `mean ${pc(doc.stats.sun.errors[key].mean)}, max ${pc(doc.stats.sun.errors[key].max)}`, label);
  await checkPanelsFit(page, 'sun on');
  await shot(page, 'page-sun.png');

  const requestsBeforeOff = sunRequests.length;
  await page.uncheck('#sun');
  await nextFrames(page);
  const view2 = await readCanvas(page, 'view'), scene2 = await readCanvas(page, 'scene');
  assert.ok(view2.px.equals(view0.px) && scene2.px.equals(scene0.px), 'turned off, #view and #scene are byte for byte as before');
  assert.equal(await page.textContent('#stats'), stats0, 'turned off, the Statistics panel is as before');
  assert.equal(new URL(await page.evaluate(() => location.href)).searchParams.get('sun'), null, 'turned off, the URL drops sun');
  assert.ok(!(await page.inputValue('#matrices')).includes('sun'), 'turned off, the Matrices panel gives the whole probe\'s matrices');
  assert.equal(sunRequests.length, requestsBeforeOff, 'turning it off fetches nothing');
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('"sun from the probe" on a probe without a sun says why and lights the scene with the residual, the whole probe', async () => {
  assert.ok(uploadedId, 'needs the upload of the first test');
  const doc = await getDoc(uploadedId, '?sun=1');
  assert.equal(doc.sun, null, 'the generated probe\'s broad lobe is no sun');
  const page = await newPage(NARROW);
  await page.goto(`${base}/?probe=${uploadedId}&tonemap=none`);
  assert.equal(await waitForState(page, ['rendered', 'error']), 'rendered');
  await nextFrames(page);
  const scene0 = await readCanvas(page, 'scene');
  await page.check('#sun');
  assert.equal(await waitForState(page, ['rendered', 'error']), 'rendered');
  await nextFrames(page);
  assert.ok((await page.textContent('#message')).includes(doc.stats.sun.reason), 'the message gives the server\'s reason');
  assert.match(await page.textContent('#stats'), /Sun: none/);
  const scene1 = await readCanvas(page, 'scene');
  let most = 0;
  for (let i = 0; i < scene0.px.length; ++i) most = Math.max(most, Math.abs(scene0.px[i] - scene1.px[i]));
  assert.ok(most <= 1, `the residual of a probe without a sun is the probe: #scene differs by ${most}/255`);
  console.log(`# no sun ("${doc.stats.sun.reason}"): #scene with the residual differs by at most ${most}/255`);
  assert.deepEqual(page.errors, []);
  await page.close();
});

// Every cell of the result panels fits its box, and no value reads as raw JSON.
async function checkPanelsFit(page, what) {
  const { cells, panels } = await page.evaluate(() => ({
    cells: [...document.querySelectorAll('#results .panel td, #results .panel th')].map((c) => ({
      table: c.closest('table').id, text: c.textContent, scroll: c.scrollWidth, client: c.clientWidth })),
    panels: [...document.querySelectorAll('#results .panel')].map((p) => ({ title: p.querySelector('h2').textContent, scroll: p.scrollWidth, client: p.clientWidth })),
  }));
  assert.ok(cells.length > 40, `${what}: only ${cells.length} cells in the panels`);
  const over = cells.filter((c) => c.scroll > c.client).map((c) => `#${c.table} '${c.text}' ${c.scroll} > ${c.client} px`);
  assert.deepEqual(over, [], `${what}: cells overflow their box`);
  const wide = panels.filter((p) => p.scroll > p.client).map((p) => `'${p.title}' ${p.scroll} > ${p.client} px`);
  assert.deepEqual(wide, [], `${what}: panels scroll sideways`);
  const raw = cells.filter((c) => c.text.includes('[object') || c.text.includes('{')).map((c) => `#${c.table} '${c.text}'`);
  assert.deepEqual(raw, [], `${what}: values shown as raw objects or JSON`);
}

test('the result panels read well: labelled rows, tuples, errors with units, nothing overflows', async () => {
  assert.ok(uploadedId, 'needs the upload of the first test');
  const page = await newPage();
  await page.goto(`${base}/?probe=${uploadedId}`);
  assert.equal(await waitForState(page, ['rendered', 'error']), 'rendered');
  await checkPanelsFit(page, '1280 px');
  const doc = await getDoc(uploadedId);
  const stats = Object.fromEntries(await page.evaluate(() => [...document.querySelectorAll('#stats tr')]
    .filter((r) => r.cells.length === 2).map((r) => [r.cells[0].textContent, r.cells[1].textContent])));
  const tuple = (v) => `(${v.map((x) => String(Number(x.toPrecision(4)))).join(', ')})`;
  assert.equal(stats['dominant direction'], tuple(doc.stats.dominant_direction));
  for (const k of ['min', 'mean', 'max']) assert.equal(stats[`${k} (r, g, b)`], tuple(doc.stats[k]), k);
  const e2 = doc.stats.irradiance_error.by_order[2];
  assert.equal(stats['order 2'], `mean ${Number((100 * e2.mean).toPrecision(3))} %, max ${Number((100 * e2.max).toPrecision(3))} %`);
  assert.match(stats['solid angle sum'], /^12\.57 sr$/);
  // The error model's orders beyond what `order` accepts say they are an estimate.
  for (const o of [3, 4]) {
    const e = doc.stats.irradiance_error.by_order[o];
    assert.equal(stats[`order ${o} (estimate, ${(o + 1) ** 2} coefficients)`], `mean ${Number((100 * e.mean).toPrecision(3))} %, max ${Number((100 * e.max).toPrecision(3))} %`, `the order ${o} row`);
  }
  assert.match(await page.textContent('#stats'), /SH irradiance error.*Window: none/s);
  await shot(page, 'page-results.png');
  await page.setViewportSize(NARROW);
  await checkPanelsFit(page, `${NARROW.width} px`);
  assert.deepEqual(page.errors, []);
  await page.close();
  // Keys stats-rows.js does not know (a block of an older document, future ones): generic rows.
  const { statsRows } = await import(pathToFileURL(path.join(REPO, 'web', 'stats-rows.js')).href);
  const rows = statsRows({ ...doc.stats, tolerance: { requested: 1e-3, estimate: 4.2e-4, level: 2, width: 512, height: 256 },
    future_block: { a: 1, b: [1, 2] }, future_list: [{ x: 1 }] });
  const text = rows.map((r) => `${r.label} ${r.value ?? ''}`);
  assert.ok(text.includes('tolerance requested 0.001, estimate 0.00042, level 2, width 512, height 256') &&
    text.includes('future block a 1, b (1, 2)'), text.join('; '));
  assert.deepEqual(text.filter((s) => s.includes('{') || s.includes('[object')), []);
});

// What a phone (390 px) and a desktop (1280 px) show: nothing wider than the viewport (a table
// wider than its panel scrolls inside its .table-scroll box, which fits), the coefficient table
// readable (every cell whole, 12 px type or more, each column reachable by scrolling its box),
// and the results within the first screen or one tap away (the Go to link).
async function checkViewportFit(page, width) {
  const r = await page.evaluate(() => {
    const vw = document.documentElement.clientWidth;
    const outside = [...document.querySelectorAll('body *')]
      .filter((e) => !e.closest('.table-scroll table') && e.getClientRects().length > 0)
      .map((e) => ({ e, box: e.getBoundingClientRect() }))
      .filter(({ box }) => box.right > vw + 0.5 || box.left < -0.5)
      .map(({ e, box }) => `${e.tagName.toLowerCase()}${e.id ? '#' + e.id : ''}.${e.className} ${Math.round(box.left)}..${Math.round(box.right)}`);
    const box = document.querySelector('#coefficients').closest('.table-scroll');
    const cells = [...document.querySelectorAll('#coefficients td, #coefficients th')];
    const clipped = cells.filter((c) => c.scrollWidth > c.clientWidth).map((c) => c.textContent);
    const small = cells.filter((c) => parseFloat(getComputedStyle(c).fontSize) < 12).length;
    const last = document.querySelector('#coefficients tbody tr td:last-child');
    box.scrollLeft = box.scrollWidth;
    const lastBox = last.getBoundingClientRect(), boxRect = box.getBoundingClientRect();
    const lastReachable = lastBox.right <= boxRect.right + 0.5 && lastBox.left >= boxRect.left - 0.5;
    box.scrollLeft = 0;
    return { vw, scrollWidth: document.documentElement.scrollWidth, outside, clipped, small, lastReachable,
      overflowX: getComputedStyle(box).overflowX, boxScrolls: box.scrollWidth > box.clientWidth };
  });
  assert.equal(r.vw, width);
  assert.ok(r.scrollWidth <= width, `${width} px: the page is ${r.scrollWidth} px wide`);
  assert.deepEqual(r.outside, [], `${width} px: elements reach outside the viewport`);
  assert.deepEqual(r.clipped, [], `${width} px: coefficient cells cut off`);
  assert.equal(r.small, 0, `${width} px: coefficient cells in type under 12 px`);
  assert.equal(r.overflowX, 'auto', 'the coefficient table scrolls inside its box');
  assert.ok(r.lastReachable, `${width} px: the last column of the coefficient table cannot be scrolled into view`);
  return r;
}

test('at 390 and 1280 px nothing is wider than the viewport, tables scroll inside their panels, the results are one tap away', async () => {
  assert.ok(uploadedId, 'needs the upload of the first test');
  for (const viewport of [{ width: 390, height: 844 }, { width: 1280, height: 900 }]) {
    const page = await newPage(viewport);
    await page.goto(`${base}/?probe=${uploadedId}`);
    assert.equal(await waitForState(page, ['rendered', 'error']), 'rendered');
    const r = await checkViewportFit(page, viewport.width);
    await checkPanelsFit(page, `${viewport.width} px`);
    // The results: in the first screen, or one tap on the Go to link away.
    const top = async () => page.evaluate(() => document.getElementById('results').getBoundingClientRect().top);
    const jump = page.locator('#jump a[href="#results"]');
    const jumpBox = await jump.boundingBox();
    assert.ok(jumpBox && jumpBox.y + jumpBox.height <= viewport.height, `${viewport.width} px: the link to the results is not in the first screen`);
    const firstScreen = (await top()) < viewport.height;
    await jump.click();
    await page.waitForFunction(() => Math.abs(document.getElementById('results').getBoundingClientRect().top) < 2);
    assert.ok((await top()) < viewport.height, 'one tap brings the results into view');
    await shot(page, `page-${viewport.width}px.png`);
    console.log(`# ${viewport.width} px: page ${r.scrollWidth} px wide, coefficient table ${r.boxScrolls ? 'scrolls inside its panel' : 'fits its panel'}; results ${firstScreen ? 'in the first screen' : 'one tap away'}`);
    assert.deepEqual(page.errors, []);
    await page.close();
  }
});

test('probe-lighting.js: fetchProbe, setIrradianceUniforms and GLSL_IRRADIANCE', async () => {
  assert.ok(uploadedId, 'needs the upload of the first test');
  const page = await newPage();
  await page.goto(`${base}/?probe=${uploadedId}`);
  await waitForState(page, ['rendered', 'error']);
  const result = await page.evaluate(async (id) => {
    const lib = await import('/probe-lighting.js');
    const doc = await lib.fetchProbe(location.origin, id, { frame: 'threejs', order: 2 });
    let missing = '';
    try { await lib.fetchProbe('', '0'.repeat(64)); } catch (e) { missing = `${e.name} ${e.status} ${e.message}`; }
    // Render probeIrradiance(n) for a few normals into a float target and read it back.
    const canvas = document.createElement('canvas');
    canvas.width = 8; canvas.height = 1;
    const gl = canvas.getContext('webgl2');
    gl.getExtension('EXT_color_buffer_float');
    const vs = `#version 300 es
      void main() { vec2 c = vec2(float((gl_VertexID & 1) << 2), float((gl_VertexID & 2) << 1)) - 1.0; gl_Position = vec4(c, 0.0, 1.0); }`;
    const fs = `#version 300 es
      precision highp float;
      ${lib.GLSL_IRRADIANCE}
      uniform vec3 uNormals[8];
      out vec4 color;
      void main() { color = vec4(probeIrradiance(uNormals[int(gl_FragCoord.x)]), 1.0); }`;
    const prog = gl.createProgram();
    for (const [type, src] of [[gl.VERTEX_SHADER, vs], [gl.FRAGMENT_SHADER, fs]]) {
      const s = gl.createShader(type); gl.shaderSource(s, src); gl.compileShader(s);
      if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) return { error: gl.getShaderInfoLog(s) };
      gl.attachShader(prog, s);
    }
    gl.linkProgram(prog);
    const normals = [[0, 0, 1], [0, 1, 0], [1, 0, 0], [0, -1, 0], [-1, 0, 0], [0, 0, -1], [0.6, 0.48, 0.64], [-0.36, -0.48, 0.8]];
    lib.setIrradianceUniforms(gl, prog, doc);
    gl.uniform3fv(gl.getUniformLocation(prog, 'uNormals'), normals.flat());
    const tex = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_2D, tex);
    gl.texStorage2D(gl.TEXTURE_2D, 1, gl.RGBA32F, 8, 1);
    const fb = gl.createFramebuffer();
    gl.bindFramebuffer(gl.FRAMEBUFFER, fb);
    gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, tex, 0);
    gl.viewport(0, 0, 8, 1);
    gl.bindVertexArray(gl.createVertexArray());
    gl.drawArrays(gl.TRIANGLES, 0, 3);
    const px = new Float32Array(32);
    gl.readPixels(0, 0, 8, 1, gl.RGBA, gl.FLOAT, px);
    const gpu = normals.map((n, i) => [px[i * 4], px[i * 4 + 1], px[i * 4 + 2]]);
    const cpu = normals.map((n) => lib.evaluateIrradiance(doc, n));
    let wrongName = '';
    try { lib.setIrradianceUniforms(gl, prog, doc, { r: 'uRed', g: 'uMg', b: 'uMb' }); } catch (e) { wrongName = e.message; }
    return { doc, missing, gpu, cpu, wrongName, snippet: lib.GLSL_IRRADIANCE };
  }, uploadedId);
  assert.ok(!result.error, `GLSL_IRRADIANCE does not compile: ${result.error}`);
  const want = await getDoc(uploadedId, '?frame=threejs&order=2');
  for (const key of ['id', 'layout', 'order', 'frame', 'coefficients', 'irradiance', 'matrices'])
    assert.deepEqual(result.doc[key], want[key], `fetchProbe's document differs in ${key}`);
  assert.match(result.missing, /^ProbeError 404 /);
  assert.match(result.wrongName, /uRed/);
  assert.match(result.snippet, /uniform mat4 uMr;/);
  for (let i = 0; i < result.cpu.length; ++i) {
    const want = irradiance(result.doc.matrices, [[0, 0, 1], [0, 1, 0], [1, 0, 0], [0, -1, 0], [-1, 0, 0], [0, 0, -1], [0.6, 0.48, 0.64], [-0.36, -0.48, 0.8]][i]);
    for (let c = 0; c < 3; ++c) {
      assert.ok(Math.abs(result.cpu[i][c] - want[c]) < 1e-9, 'evaluateIrradiance');
      assert.ok(Math.abs(result.gpu[i][c] - want[c]) < 1e-4 * Math.max(1, Math.abs(want[c])), `shader E(n) ${result.gpu[i]} vs ${want}`);
    }
  }
  await page.close();
});

test('a file the server cannot decode shows its error message', async () => {
  const bytes = Buffer.from('this is a text file, not an HDR image\n'.repeat(20));
  const direct = await fetch(`${base}/v1/probes`, { method: 'POST', headers: { 'Content-Type': 'application/octet-stream' }, body: bytes });
  const body = await direct.json();
  assert.ok(direct.status >= 400 && body.error && body.error.message, `the server should refuse text: ${direct.status}`);
  const page = await newPage();
  await page.goto(`${base}/`);
  await waitForState(page, ['idle']);
  await page.setInputFiles('#file', { name: 'notes.hdr', mimeType: 'application/octet-stream', buffer: bytes });
  assert.equal(await waitForState(page, ['rendered', 'error']), 'error');
  const message = await page.textContent('#message');
  assert.ok(message.includes(body.error.message), `the page shows '${message}', not the server's '${body.error.message}'`);
  assert.ok(message.includes(String(direct.status)), `the message names the HTTP status: ${message}`);
  const once = (text, part) => text.split(part).length - 1;
  assert.equal(once(message, body.error.message), 1, `the server's message once: ${message}`);
  for (const format of ['OpenEXR', 'PFM']) assert.ok(once(message, format) <= 1, `'${format}' more than once in: ${message}`);
  assert.ok(await page.isVisible('#message'));
  assert.deepEqual(page.errors, []);
  await shot(page, 'page-error.png');
  // The same through drag and drop onto the drop zone.
  await page.goto(`${base}/`);
  await waitForState(page, ['idle']);
  await page.evaluate((text) => {
    const dt = new DataTransfer();
    dt.items.add(new File([text], 'dropped.hdr', { type: 'application/octet-stream' }));
    document.getElementById('drop').dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
  }, bytes.toString('latin1'));
  assert.equal(await waitForState(page, ['rendered', 'error']), 'error');
  assert.ok((await page.textContent('#message')).includes(body.error.message), 'a dropped file is uploaded too');
  // An unknown id: 404, and the page says what to do.
  await page.goto(`${base}/?probe=${'0'.repeat(64)}`);
  assert.equal(await waitForState(page, ['rendered', 'error']), 'error');
  assert.match(await page.textContent('#message'), /404.*upload/is);
  await page.close();
});

test('hdr-decode.js reads Radiance .hdr (RLE, as OpenImageIO writes it) and PFM', async () => {
  const { decodeImage, decodeRadiance, decodePfm, downsample } = await import(pathToFileURL(path.join(REPO, 'web', 'hdr-decode.js')).href);
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'page-test-hdr-'));
  try {
    const pfm = generatedProbe(96, 48);
    fs.writeFileSync(path.join(dir, 'a.pfm'), pfm);
    const r = spawnSync('oiiotool', [path.join(dir, 'a.pfm'), '-o', path.join(dir, 'a.hdr')], { encoding: 'utf8' });
    assert.ok(!r.error && r.status === 0, `oiiotool (openimageio-tools, script/bootstrap installs it) could not write an .hdr: ${r.error || r.stderr}`);
    const fromPfm = decodePfm(new Uint8Array(pfm));
    const fromHdr = decodeRadiance(new Uint8Array(fs.readFileSync(path.join(dir, 'a.hdr'))));
    assert.ok(fromPfm && fromHdr, 'both decode');
    assert.deepEqual([fromHdr.width, fromHdr.height], [96, 48]);
    let worst = 0;
    for (let i = 0; i < fromPfm.rgb.length; ++i) {  // RGBE: 8 bits of mantissa below a shared exponent
      const t = i - (i % 3);
      const max = Math.max(fromPfm.rgb[t], fromPfm.rgb[t + 1], fromPfm.rgb[t + 2]);
      worst = Math.max(worst, Math.abs(fromHdr.rgb[i] - fromPfm.rgb[i]) / max);
    }
    assert.ok(worst < 1 / 128, `RGBE differs from the floats by ${worst} of the texel's largest channel`);
    assert.equal(decodeImage(new TextEncoder().encode('not an image')), null);
    const small = downsample(fromPfm, 24);
    assert.deepEqual([small.width, small.height], [24, 12]);
    const mean = (img) => img.rgb.reduce((a, b) => a + b, 0) / img.rgb.length;
    assert.ok(Math.abs(mean(small) - mean(fromPfm)) < 1e-5, 'the box filter keeps the mean');
  } finally {
    fs.rmSync(dir, { recursive: true, force: true });
  }
});

test('a sample probe (web/probes) is one click away', async (t) => {
  const index = path.join(REPO, 'web', 'probes', 'index.json');
  if (!fs.existsSync(index)) {
    t.skip('web/probes/index.json is absent: the page shows no samples');
    return;
  }
  const samples = JSON.parse(fs.readFileSync(index, 'utf8'));
  const page = await newPage();
  await page.goto(`${base}/?tonemap=aces`);  // exposure: auto by default (a bright sample must not clip)
  await waitForState(page, ['idle']);
  await page.locator('#samples button.sample').first().waitFor();
  assert.equal(await page.locator('#samples button.sample').count(), samples.length);
  const sha256 = (file) => crypto.createHash('sha256').update(fs.readFileSync(path.join(REPO, 'web', 'probes', file))).digest('hex');
  await page.locator('#samples button.sample').first().click();
  assert.equal(await waitForState(page, ['rendered', 'error']), 'rendered', await page.textContent('#message'));
  const id = new URL(page.url()).searchParams.get('probe');
  assert.equal(id, sha256(samples[0].file), `the probe of ${samples[0].file} is the sha256 of the file`);
  const doc = await getDoc(id);
  assert.equal(doc.layout, samples[0].layout || doc.layout);
  await checkView(page, doc, doc.exposure.ev - Math.log2(doc.exposure.normalization_scale || 1), 'aces');
  assert.match(await page.textContent('#env-source'), /uploaded image/);
  assert.match(await page.textContent('#message'), new RegExp(samples[0].file.replace('.', '\\.')));
  // Another sample, clicked on the rendered page: its own probe.
  if (samples.length > 1) {
    const want = sha256(samples[1].file);
    await page.locator('#samples button.sample').nth(1).click();
    await page.waitForFunction((id) => document.body.dataset.state === 'error' ||
      (document.body.dataset.state === 'rendered' && new URL(location.href).searchParams.get('probe') === id), want, { timeout: 60000 });
    assert.equal(await page.evaluate(() => document.body.dataset.state), 'rendered', await page.textContent('#message'));
    assert.equal(new URL(page.url()).searchParams.get('probe'), want, `the probe of ${samples[1].file}`);
    assert.match(await page.textContent('#message'), new RegExp(samples[1].file.replace('.', '\\.')));
    const doc1 = await getDoc(want);
    await checkView(page, doc1, doc1.exposure.ev - Math.log2(doc1.exposure.normalization_scale || 1), 'aces');
  }
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('a real probe (shared/probes), for the README screenshot', async (t) => {
  const candidates = ['polyhaven/rooitou_park_1k.hdr', 'polyhaven/venice_sunset_1k.hdr', 'probulator/pisa.hdr'].map((p) => path.join(SHARED, 'probes', p));
  const file = candidates.find((f) => fs.existsSync(f));
  if (!file) {
    t.skip(`no shared probe in ${SHARED}/probes (rooitou_park_1k.hdr, venice_sunset_1k.hdr or pisa.hdr)`);
    return;
  }
  const page = await newPage();
  await page.goto(`${base}/?tonemap=aces&exposure=auto`);
  await waitForState(page, ['idle']);
  await page.setInputFiles('#file', file);
  const st = await waitForState(page, ['rendered', 'error'], 120000);
  assert.equal(st, 'rendered', `state ${st}: ${await page.textContent('#message')}`);
  const id = new URL(page.url()).searchParams.get('probe');
  const doc = await getDoc(id);
  await checkView(page, doc, doc.exposure ? doc.exposure.ev - Math.log2(doc.exposure.normalization_scale || 1) : 0, 'aces');
  await checkSceneDrawn(page);
  assert.match(await page.textContent('#env-source'), /uploaded image/);
  fs.mkdirSync(ARTIFACTS, { recursive: true });
  const out = path.join(ARTIFACTS, 'page-real.png');
  await page.screenshot({ path: out, fullPage: true, clip: { x: 0, y: 0, width: 1280, height: 1240 } });
  console.log(`# ${path.basename(file)}: screenshot ${out}`);
  await page.close();
});

// ------------------------------------------------------------------------------------------
// "Smallest model within" (model=auto&max_error=E)

test('"smallest model within": Order auto with a max error asks for model=auto, shows the choice, draws the chosen model and follows a new max error', async () => {
  const page = await newPage(NARROW);
  const posts = [], gets = [];
  page.on('request', (r) => {
    if (r.method() === 'POST') posts.push(r.url());
    else if (/\/v1\/probes\/[0-9a-f]{64}\?/.test(r.url())) gets.push(r.url());
  });
  await page.goto(`${base}/?tonemap=none&exposure=0`);
  assert.equal(await waitForState(page, ['idle', 'error'], 30000), 'idle');
  assert.match(await page.textContent('#order option[value="auto"]'), /smallest model within/);
  await page.selectOption('#order', 'auto');
  await page.fill('#max-error', '5');
  const file = path.join(REPO, 'web', 'probes', 'rooitou_park.hdr');
  await page.setInputFiles('#file', { name: 'rooitou_park.hdr', mimeType: 'application/octet-stream', buffer: fs.readFileSync(file) });
  assert.equal(await waitForState(page, ['rendered', 'error']), 'rendered', await page.textContent('#message'));
  assert.equal(posts.length, 1, 'one POST');
  const post = new URL(posts[0]);
  assert.deepEqual([post.searchParams.get('model'), post.searchParams.get('max_error'), post.searchParams.get('order')], ['auto', '0.05', null],
    `the upload asks for model=auto&max_error=0.05 and no order: ${post.search}`);
  const pageUrl = new URL(page.url());
  const id = pageUrl.searchParams.get('probe');
  assert.deepEqual([pageUrl.searchParams.get('model'), pageUrl.searchParams.get('max_error'), pageUrl.searchParams.get('order')], ['auto', '0.05', null], `the URL: ${pageUrl.search}`);
  const doc = await getDoc(id, '?model=auto&max_error=0.05');
  assert.deepEqual([doc.model.chosen.order, doc.model.chosen.sun], [2, true], 'rooitou_park within 5%: order 2 + sun');
  const message = await page.textContent('#message');
  assert.ok(message.includes(`Smallest model within 5.0%: order 2 + sun (irradiance error ${(100 * doc.model.chosen.irradiance_error).toFixed(1)}%`), message);
  assert.equal(await page.isChecked('#sun'), true, 'the chosen sun turns "sun from the probe" on');
  assert.equal(new URL(await page.getAttribute('#json-link', 'href'), base).searchParams.get('model'), 'auto', 'the JSON link is the model=auto document');
  await nextFrames(page);
  await checkView(page, { matrices: doc.residual.matrices, sun: doc.sun }, 0, 'none');
  const screenshot = await shot(page, 'page-model-auto.png');

  // A looser max error: order 2 alone, the sun off, #view the SH.
  await page.fill('#max-error', '50');
  await page.dispatchEvent('#max-error', 'change');
  await page.waitForFunction(() => /within 50\.0%/.test(document.getElementById('message').textContent), null, { timeout: 60000 });
  assert.equal(await waitForState(page, ['rendered', 'error']), 'rendered');
  assert.equal(new URL(gets[gets.length - 1]).searchParams.get('max_error'), '0.5', `the GET asks for max_error=0.5: ${gets[gets.length - 1]}`);
  const loose = await getDoc(id, '?model=auto&max_error=0.5');
  assert.deepEqual([loose.model.chosen.order, loose.model.chosen.sun], [2, false]);
  assert.ok((await page.textContent('#message')).includes('Smallest model within 50.0%: order 2 ('), await page.textContent('#message'));
  assert.equal(await page.isChecked('#sun'), false, 'a choice without the sun turns it off');
  await nextFrames(page);
  await checkView(page, loose, 0, 'none');

  // The URL reopens the same choice; a bad max_error in it stops the page with the reason.
  await page.goto(page.url());
  assert.equal(await waitForState(page, ['rendered', 'error']), 'rendered');
  assert.deepEqual([await page.inputValue('#order'), await page.inputValue('#max-error')], ['auto', '50']);
  await page.goto(`${base}/?probe=${id}&model=auto&max_error=2`);
  assert.equal(await waitForState(page, ['rendered', 'error']), 'error');
  assert.match(await page.textContent('#message'), /max_error=2 is not allowed; use a relative irradiance error in \(0, 1\]/);
  assert.deepEqual(page.errors, []);
  console.log(`# smallest model within 5%: ${doc.model.candidates.map((c) => c.irradiance_error)}; screenshot ${screenshot}`);
  await page.close();
});
