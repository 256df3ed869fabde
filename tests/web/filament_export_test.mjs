// The `filament` export in the real Filament engine (npm filament, pinned in package-lock.json):
// a white Lambertian sphere (filament_sphere.mjs) lit by IndirectLight.Builder().irradianceSh(3,
// irradiance_sh).intensity(1) with camera exposure 1, post-processing off, rendered in headless
// Chromium (SwiftShader WebGL2) from six orthographic views. Every pixel within 0.9 of the
// radius must show E(n)/pi of the probe document's matrices at its normal (linear, 8 bits):
//   - the export of the synthetic probe, rooitou_park and venice_sunset, asked in both frames;
//     at exposure 1 (values above 1 clip to 255) and at an exposure that keeps the sphere below 1;
//   - the same coefficients mirrored in x, or with Condon-Shortley signs, must fail the check;
//   - IndirectLight rotation(cmgen.rotation) and the export of rotate=-90 both show E(R^-1 n);
//   - sun=1: the residual and a SUN light (direction, color, intensity of the export) against
//     the residual's E/pi plus the sun's term (sunTerm: its Lambert term irradiance
//     max(n . toward, 0) / pi and the grazing Fresnel lobe Filament's direct lighting keeps);
//   - the JS snippet of docs/exports.md, run as it is written in the page, fetching the export
//     from a real probe-server.
//
// usage: node filament_export_test.mjs PROBE_SH [SHARED_DIR]   (probe-server beside probe-sh)
import { execFileSync, spawn } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { createServer as createNetServer } from 'node:net';
import { tmpdir } from 'node:os';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import { makeChecker, probeShJson, quadraticForm, writeSyntheticProbe } from './export_test_support.mjs';
import { FILAMENT_VERSION, SIZE, VIEWS, pixelNormal, renderScenes } from './filament_sphere.mjs';

const HERE = dirname(fileURLToPath(import.meta.url));
const [probeSh, sharedDir] = process.argv.slice(2);
if (!probeSh) {
  console.error('usage: node filament_export_test.mjs PROBE_SH [SHARED_DIR]');
  process.exit(2);
}
const probeServer = join(dirname(probeSh), 'probe-server');
const TOLERANCE = 1;      // of 255: the SH alone
const SUN_TOLERANCE = 2;  // of 255: the residual and the SUN light
const checker = makeChecker();
const { check, within } = checker;

// E(n)/pi of a document's matrices (its own frame) at a threejs-frame normal n, clamped at 0
// as Filament's shader clamps its SH.
function documentIrradiance(doc, matricesOf = (d) => d.matrices) {
  const m = matricesOf(doc);
  const toFrame = doc.frame === 'paper' ? (n) => [-n[0], n[1], n[2]] : (n) => n;
  return (n) => [0, 1, 2].map((c) => Math.max(0, quadraticForm(m['rgb'[c]], toFrame(n)) / Math.PI));
}

// The largest |pixel - 255 * min(exposure * reference, 1)| over the pixels within 0.9 of the
// radius of the six views, the number of samples compared, and how many of them clip.
// `reference(n, v)`: n the normal, v the unit vector toward the (orthographic) camera.
function compare(images, reference, exposure, within = 0.9) {
  let worst = 0, samples = 0, clipped = 0, peak = 0, at = null;
  images.forEach((px, v) => {
    const toward = VIEWS[v].eye.map((x) => x / Math.hypot(...VIEWS[v].eye));
    for (let j = 0; j < SIZE; j++)
      for (let i = 0; i < SIZE; i++) {
        const n = pixelNormal(VIEWS[v], i, j, within);
        if (!n) continue;
        const want = reference(n, toward);
        for (let c = 0; c < 3; c++) {
          const w = 255 * exposure * want[c];
          peak = Math.max(peak, w);
          if (w > 255) clipped++;
          const got = px[(j * SIZE + i) * 4 + c], diff = Math.abs(got - Math.min(w, 255));
          if (diff > worst) {
            worst = diff;
            at = `view ${v} pixel (${i}, ${j}) n (${n.map((x) => x.toFixed(3))}) channel ${c}: ${got} for ${w.toFixed(2)}`;
          }
          samples++;
        }
      }
  });
  return { worst, samples, clipped, peak, at };
}

// An exposure that keeps the brightest sample of the reference at 0.9.
function fittingExposure(reference) {
  let peak = 0;
  VIEWS.forEach((view) => {
    const toward = view.eye.map((x) => x / Math.hypot(...view.eye));
    for (let j = 0; j < SIZE; j += 4)
      for (let i = 0; i < SIZE; i += 4) {
        const n = pixelNormal(view, i, j, 1);
        if (n) peak = Math.max(peak, ...reference(n, toward));
      }
  });
  return peak > 0.9 ? 0.9 / peak : 1;
}

function flipped(sh, ks) {
  const out = sh.slice();
  for (const k of ks) for (let c = 0; c < 3; c++) out[3 * k + c] = -out[3 * k + c];
  return out;
}

const transposeTimes = (m, n) => [0, 1, 2].map((col) => m[3 * col] * n[0] + m[3 * col + 1] * n[1] + m[3 * col + 2] * n[2]);

// The scenes of one probe file and the checks of their images (run after the render).
function probeScenes(name, file) {
  const docT = probeShJson(probeSh, ['--frame', 'threejs', file]);
  const docP = probeShJson(probeSh, ['--frame', 'paper', file]);
  const expT = probeShJson(probeSh, ['--format', 'filament', '--frame', 'threejs', file]);
  const expP = probeShJson(probeSh, ['--format', 'filament', '--frame', 'paper', file]);
  check(JSON.stringify(expT.irradiance_sh) === JSON.stringify(expP.irradiance_sh),
    `${name}: the filament export differs between frame=threejs and frame=paper`);
  check(expT.intensity === 1 && expT.exposure === 1 && expT.bands === 3 && expT.frame === 'filament',
    `${name}: intensity ${expT.intensity}, exposure ${expT.exposure}, bands ${expT.bands}, frame ${expT.frame}`);
  const refT = documentIrradiance(docT), refP = documentIrradiance(docP);
  const fit = fittingExposure(refT);
  const scenes = [], checks = [];
  const add = (scene, verify) => { scenes.push(scene); checks.push(verify); };
  const base = { sh: expT.irradiance_sh, intensity: expT.intensity };
  add({ ...base, exposure: expT.exposure }, (images) => {
    for (const [frame, ref] of [['threejs', refT], ['paper', refP]]) {
      const r = compare(images, ref, 1);
      within(r.worst, TOLERANCE, `${name}: irradianceSh(3, export), intensity 1, exposure 1 vs E/pi of the ${frame} document, ` +
        `${r.samples} samples (${r.clipped} above 1 clip to 255), in /255`);
    }
  });
  if (fit < 1)
    add({ ...base, exposure: fit }, (images) => {
      const r = compare(images, refT, fit);
      within(r.worst, TOLERANCE, `${name}: exposure ${fit.toFixed(4)} (no sample clips: ${r.clipped}), vs ${fit.toFixed(4)} E/pi, in /255`);
    });
  for (const [what, ks] of [['mirrored in x', [3, 4, 7]], ['with Condon-Shortley signs', [1, 3, 5, 7]]])
    add({ sh: flipped(expT.irradiance_sh, ks), intensity: 1, exposure: fit }, (images) => {
      const r = compare(images, refT, fit);
      const ok = check(r.worst > TOLERANCE, `${name}: the export ${what} passes the check (${r.worst}/255): it cannot tell`);
      if (ok) console.log(`ok ${name}: ${what} fails as it must: ${r.worst}/255 off, ${(100 * r.worst / r.peak).toFixed(0)}% of the brightest sample`);
    });
  return { scenes, checks, docT, expT, fit };
}

// rotation(cmgen.rotation) on the export, and the export of rotate=-90, against E(R^-1 n).
function rotationScenes(name, file, { docT, expT, fit }) {
  const turned = probeShJson(probeSh, ['--format', 'filament', '--rotate', String(expT.cmgen.rotate), file]);
  const R = expT.cmgen.rotation;
  const ref = documentIrradiance(docT);
  const rotatedRef = (n) => ref(transposeTimes(R, n));
  return {
    scenes: [{ sh: expT.irradiance_sh, intensity: 1, exposure: fit, rotation: R },
      { sh: turned.irradiance_sh, intensity: 1, exposure: fit }],
    checks: [
      (images) => within(compare(images, rotatedRef, fit).worst, TOLERANCE,
        `${name}: IndirectLight rotation(cmgen.rotation) shows E(R^-1 n), R = makeRotationY(${expT.cmgen.rotate} deg), in /255`),
      (images) => within(compare(images, rotatedRef, fit).worst, TOLERANCE,
        `${name}: the export of rotate=${expT.cmgen.rotate} shows the same E(R^-1 n), in /255`),
    ],
  };
}

// sun=1: the residual SH and the SUN light against residual E/pi + the sun's Lambert term.
function sunScenes(name, file) {
  const doc = probeShJson(probeSh, ['--frame', 'threejs', '--sun', '1', file]);
  const exp = probeShJson(probeSh, ['--format', 'filament', '--sun', '1', file]);
  if (!doc.sun) {
    check(exp.sun === null, `${name}: sun=1 without a sun must say so`);
    console.log(`ok ${name}: no sun (${doc.stats.sun.reason})`);
    return { scenes: [], checks: [] };
  }
  const residual = documentIrradiance(doc, (d) => d.residual.matrices);
  const d = doc.sun.direction, E = doc.sun.irradiance;
  const withSun = (n, v) => {
    const sun = sunTerm(E, d, n, v);
    return residual(n).map((e, c) => e + sun[c]);
  };
  const fit = fittingExposure(withSun);
  const light = { color: exp.sun.color, intensity: exp.sun.intensity, direction: exp.sun.direction };
  return {
    scenes: [{ sh: exp.irradiance_sh, intensity: 1, exposure: fit, sun: light }],
    checks: [(images) => {
      const r = compare(images, withSun, fit);
      within(r.worst, SUN_TOLERANCE, `${name} sun=1: residual irradianceSh + SUN light (illuminance ${exp.sun.illuminance.map((v) => v.toFixed(3))}) ` +
        `vs residual E/pi + the sun's term at exposure ${fit.toFixed(4)}, ${r.samples} samples (worst ${r.at}), in /255`);
      const lambertOnly = compare(images, (n) => {
        const cos = Math.max(0, n[0] * d[0] + n[1] * d[1] + n[2] * d[2]);
        return residual(n).map((e, c) => e + E[c] * cos / Math.PI);
      }, fit);
      console.log(`# ${name} sun=1: with the Lambert term alone (no grazing Fresnel lobe) the same pixels are ${lambertOnly.worst.toFixed(2)}/255 off`);
      const without = compare(images, residual, fit);
      check(without.worst > SUN_TOLERANCE, `${name} sun=1: the pixels match the residual without the sun (${without.worst}/255): the light did not show`);
      if (without.worst > SUN_TOLERANCE) console.log(`ok ${name} sun=1: without the sun's term the same pixels are ${without.worst}/255 off`);
    }],
  };
}

// What a directional light of irradiance E toward d adds to the white sphere in Filament: the
// Lambert term E max(n.d, 0)/pi, and the specular lobe its direct lighting keeps although
// KHR_materials_specular's factor 0 makes f0 = 0: Schlick's Fresnel with f90 = 1, (1 - LoH)^5,
// times GGX's D = 1/pi and V = 1/(2 (NoL + NoV)) at roughness 1 (brdf.fs; Filament's
// FILAMENT_QUALITY_LOW fresnel() fixes f90 = 1). Measured here: without that lobe, the pixels
// where the view grazes the sphere and its reflection points near the light are up to 3.7/255
// brighter (22% of the light); with it, 0.63/255 (four light directions, 0.9 of the radius).
// The IBL's share is unaffected: its specular energy uses f0 = f90 = 0.
function sunTerm(E, d, n, v) {
  const NoL = n[0] * d[0] + n[1] * d[1] + n[2] * d[2];
  if (NoL <= 0) return [0, 0, 0];
  const NoV = Math.max(1e-4, n[0] * v[0] + n[1] * v[1] + n[2] * v[2]);
  const h = normalizeVec([0, 1, 2].map((k) => v[k] + d[k]));
  const LoH = Math.max(0, d[0] * h[0] + d[1] * h[1] + d[2] * h[2]);
  const brdf = 1 / Math.PI + Math.pow(1 - LoH, 5) / (2 * Math.PI * (NoL + NoV));
  return E.map((e) => e * NoL * brdf);
}
const normalizeVec = (a) => { const r = Math.hypot(...a); return a.map((x) => x / r); };

// The ```js block of the Filament section of docs/exports.md.
function docsSnippet(language) {
  const md = readFileSync(join(HERE, '..', '..', 'docs', 'exports.md'), 'utf8');
  const section = md.slice(md.indexOf('### `filament`'));
  const match = section.match(new RegExp('```' + language + '\\n([\\s\\S]*?)```'));
  return match ? match[1] : null;
}

function freePort() {
  return new Promise((resolve) => {
    const s = createNetServer();
    s.listen(0, '127.0.0.1', () => { const { port } = s.address(); s.close(() => resolve(port)); });
  });
}

async function startProbeServer(work) {
  const port = await freePort();
  const child = spawn(probeServer, ['--host', '127.0.0.1', '--port', String(port), '--cache-dir', join(work, 'cache'),
    '--renderer', 'none', '--web-root', join(HERE, '..', '..')], { stdio: ['ignore', 'ignore', 'pipe'] });
  let log = '';
  child.stderr.on('data', (b) => { log += b; });
  for (let i = 0; i < 100; i++) {
    try {
      const r = await fetch(`http://127.0.0.1:${port}/healthz`);
      if (r.ok) return { child, port };
    } catch {}
    await new Promise((r) => setTimeout(r, 100));
  }
  child.kill('SIGTERM');
  throw new Error(`probe-server did not answer /healthz on port ${port}: ${log}`);
}

// The docs' JS snippet, run in the page against the real probe-server (the page's server
// forwards /v1/ to it), on the synthetic probe uploaded there.
async function snippetScene(work, file) {
  const code = docsSnippet('js');
  if (!check(code !== null, 'docs/exports.md has no ```js block in its `filament` section')) return null;
  if (!existsSync(probeServer)) {
    check(false, `${probeServer} is missing: the docs snippet needs a real probe-server`);
    return null;
  }
  const server = await startProbeServer(work);
  const posted = await fetch(`http://127.0.0.1:${server.port}/v1/probes`, {
    method: 'POST', headers: { 'Content-Type': 'application/octet-stream' }, body: readFileSync(file),
  });
  const id = (await posted.json()).id;
  check(/^[0-9a-f]{64}$/.test(id || ''), `POST /v1/probes answered no id (${posted.status})`);
  const served = await (await fetch(`http://127.0.0.1:${server.port}/v1/probes/${id}?format=filament&sun=1`)).json();
  const printed = probeShJson(probeSh, ['--format', 'filament', '--sun', '1', file]);
  check(JSON.stringify(served.irradiance_sh) === JSON.stringify(printed.irradiance_sh) &&
    JSON.stringify(served.sun) === JSON.stringify(printed.sun),
  'GET ?format=filament&sun=1 differs from probe-sh --format filament --sun 1');
  const doc = probeShJson(probeSh, ['--frame', 'threejs', '--sun', '1', file]);
  const residual = documentIrradiance(doc, doc.sun ? (d) => d.residual.matrices : (d) => d.matrices);
  const reference = (n, v) => {
    if (!doc.sun) return residual(n);
    const sun = sunTerm(doc.sun.irradiance, doc.sun.direction, n, v);
    return residual(n).map((e, c) => e + sun[c]);
  };
  return {
    server,
    id,
    scene: { snippet: code, id },
    check: (images) => {
      const r = compare(images, reference, 1);
      within(r.worst, SUN_TOLERANCE, `docs/exports.md's JS snippet (GET ?format=filament&sun=1 from probe-server) vs residual E/pi + the sun's term, ` +
        `${r.samples} samples (${r.clipped} clip; worst ${r.at}), in /255`);
      check(r.clipped < r.samples / 2, `the snippet's scene clips ${r.clipped} of ${r.samples} samples: too few to compare`);
    },
  };
}

// The page's export links (web/results.js), opened on the uploaded probe: the filament one
// answers the export probe-sh prints.
async function checkPageExportLink(port, id, file) {
  const browser = await chromium.launch({ executablePath: process.env.CHROMIUM || '/usr/bin/chromium', args: ['--no-sandbox',
    '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--disable-quic', '--no-first-run', '--disable-background-networking',
    '--disable-component-update', '--disable-sync'] });
  try {
    const page = await browser.newPage();
    await page.goto(`http://127.0.0.1:${port}/?probe=${id}`);
    const link = page.locator('#export-links a', { hasText: 'filament' });
    await link.waitFor({ timeout: 60000 });
    const formats = await page.locator('#export-links a').allTextContents();
    const body = await page.evaluate(async (href) => (await fetch(href)).json(), await link.getAttribute('href'));
    const printed = probeShJson(probeSh, ['--format', 'filament', file]);
    const ok = check(JSON.stringify(body.irradiance_sh) === JSON.stringify(printed.irradiance_sh),
      `the page's filament link does not answer probe-sh's export (links: ${formats.join(', ')})`);
    if (ok) console.log(`ok the page links the exports ${formats.join(', ')}; its filament link answers probe-sh's irradiance_sh`);
  } finally {
    await browser.close();
  }
}

// The C++ snippet cannot run here (no Filament C++ build on this machine); it must read the keys
// that the JS snippet and this test hand to the engine, and call the same builder functions.
function checkCppSnippet(body) {
  const code = docsSnippet('cpp');
  if (!check(code !== null, 'docs/exports.md has no ```cpp block in its `filament` section')) return;
  for (const key of ['irradiance_sh', 'intensity', 'exposure', 'bands'])
    check(code.includes(`"${key}"`) && key in body, `the C++ snippet does not read "${key}" of the export`);
  for (const call of ['.irradiance(', '.intensity(', 'setExposure(', 'setIndirectLight('])
    check(code.includes(call), `the C++ snippet does not call ${call}`);
  console.log('ok the C++ snippet reads irradiance_sh, bands, intensity and exposure and calls irradiance(), intensity(), setExposure() (not compiled: no Filament C++ here)');
}

const work = mkdtempSync(join(tmpdir(), 'filament-export-'));
let probeServerChild = null;
try {
  console.log(`filament@${FILAMENT_VERSION}`);
  const synthetic = writeSyntheticProbe(work);
  const groups = [];
  const s = probeScenes('synthetic', synthetic);
  groups.push(s, rotationScenes('synthetic', synthetic, s), sunScenes('synthetic', synthetic));
  for (const probe of ['rooitou_park', 'venice_sunset']) {
    const file = sharedDir && join(sharedDir, 'probes', 'polyhaven', `${probe}_1k.hdr`);
    if (!file || !existsSync(file)) {
      console.log(`SKIP (real probe): ${file || '(no shared dir given)'} not found`);
      continue;
    }
    groups.push(probeScenes(probe, file));
    if (probe === 'rooitou_park') groups.push(sunScenes(probe, file));
  }
  checkCppSnippet(s.expT);
  const snippet = await snippetScene(work, synthetic);
  if (snippet) {
    probeServerChild = snippet.server.child;
    await checkPageExportLink(snippet.server.port, snippet.id, synthetic);
    groups.push({ scenes: [snippet.scene], checks: [snippet.check] });
  }
  const scenes = groups.flatMap((g) => g.scenes), checks = groups.flatMap((g) => g.checks);
  const started = Date.now();
  const result = await renderScenes(scenes, { apiPort: probeServerChild ? snippet.server.port : null });
  console.log(`rendered ${scenes.length} scenes x ${VIEWS.length} views of ${SIZE}x${SIZE} in ${((Date.now() - started) / 1000).toFixed(1)} s (${result.renderer}, ${result.version})`);
  result.images.forEach((images, i) => checks[i](images));
} finally {
  if (probeServerChild) probeServerChild.kill('SIGTERM');
  rmSync(work, { recursive: true, force: true });
}
if (checker.failures) {
  console.error(`${checker.failures} check(s) failed`);
  process.exit(1);
}
console.log('filament export: all checks passed');
