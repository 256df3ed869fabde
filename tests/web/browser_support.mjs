// What the browser tests share: Debian's Chromium driven by playwright-core (from node_modules
// here, installed from package-lock.json when missing), and a real probe-server started on a
// free loopback port with a temporary cache. A missing Chromium, npm or probe-server throws: the
// tests FAIL for them, they never skip.

import { spawn, spawnSync } from 'node:child_process';
import fs from 'node:fs';
import net from 'node:net';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

export const HERE = path.dirname(fileURLToPath(import.meta.url));
export const REPO = path.resolve(HERE, '..', '..');
export const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';
// The flags of ENVIRONMENT.md: software WebGL2 (SwiftShader), nothing that reaches the network.
export const CHROMIUM_ARGS = ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--disable-quic',
  '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'];

// playwright-core from tests/web/node_modules, installed from package-lock.json when missing
// (npm ci --offline from npm's cache first, then from the registry).
export async function loadPlaywright() {
  const entry = path.join(HERE, 'node_modules', 'playwright-core', 'index.mjs');
  if (!fs.existsSync(entry)) {
    console.log(`# installing the npm packages of package-lock.json into ${HERE}/node_modules`);
    const npm = (args) => spawnSync('npm', args, { cwd: HERE, stdio: ['ignore', 'inherit', 'inherit'] });
    let r = npm(['ci', '--offline', '--no-audit', '--no-fund']);
    if (r.error || r.status !== 0) r = npm(['ci', '--no-audit', '--no-fund']);
    if (r.error) throw new Error(`npm is missing (${r.error.message}): the browser tests need Node.js and npm (Debian: apt-get install nodejs npm)`);
    if (!fs.existsSync(entry)) throw new Error(`playwright-core is missing and 'npm ci' in ${HERE} did not install it (exit ${r.status})`);
  }
  return import(pathToFileURL(entry).href);
}

// Headless Chromium; throws with what to install when it is missing.
export async function launchChromium() {
  if (!fs.existsSync(CHROMIUM))
    throw new Error(`Chromium is missing (${CHROMIUM}): install Debian's chromium (script/bootstrap does), or set CHROMIUM`);
  const { chromium } = await loadPlaywright();
  return chromium.launch({ executablePath: CHROMIUM, args: CHROMIUM_ARGS });
}

export function freePort() {
  return new Promise((resolve, reject) => {
    const s = net.createServer();
    s.once('error', reject);
    s.listen(0, '127.0.0.1', () => {
      const { port } = s.address();
      s.close(() => resolve(port));
    });
  });
}

// probe-server serving this checkout's web/ and shaders/, on a free port with a temporary cache,
// up once /healthz answers: { base, log(), stop() }.
export async function startProbeServer(binary) {
  if (!fs.existsSync(binary)) throw new Error(`probe-server is missing (${binary}): build it first (script/build)`);
  const cacheDir = fs.mkdtempSync(path.join(os.tmpdir(), 'web-test-cache-'));
  const port = await freePort();
  const base = `http://127.0.0.1:${port}`;
  const server = spawn(binary, ['--host', '127.0.0.1', '--port', String(port), '--cache-dir', cacheDir, '--web-root', REPO],
    { stdio: ['ignore', 'pipe', 'pipe'] });
  let log = '';
  server.stdout.on('data', (d) => { log += d; });
  server.stderr.on('data', (d) => { log += d; });
  const exited = new Promise((resolve) => server.once('exit', (code) => resolve(code)));
  const stop = async () => {
    if (server.exitCode === null) {
      server.kill('SIGTERM');
      await new Promise((r) => { server.once('exit', r); setTimeout(r, 3000); });
    }
    fs.rmSync(cacheDir, { recursive: true, force: true });
  };
  for (let i = 0; i < 150; ++i) {
    const code = await Promise.race([exited, new Promise((r) => setTimeout(() => r(undefined), 100))]);
    if (code !== undefined) {
      await stop();
      throw new Error(`probe-server exited with ${code}: ${log.slice(-500)}`);
    }
    if (await fetch(`${base}/healthz`).then((r) => r.ok, () => false)) return { base, log: () => log, stop };
  }
  await stop();
  throw new Error(`probe-server did not answer /healthz within 15 s: ${log.slice(-500)}`);
}

// A canvas's drawing buffer, bottom row first: { w, h, px } (px a Buffer of RGBA bytes).
export async function readCanvas(page, id) {
  const { w, h, b64 } = await page.evaluate((id) => {
    const gl = document.getElementById(id).getContext('webgl2');
    const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
    const px = new Uint8Array(w * h * 4);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
    let s = '';
    for (let i = 0; i < px.length; i += 0x8000) s += String.fromCharCode.apply(null, px.subarray(i, i + 0x8000));
    return { w, h, b64: btoa(s) };
  }, id);
  return { w, h, px: Buffer.from(b64, 'base64') };
}
