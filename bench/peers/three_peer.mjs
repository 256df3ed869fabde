// three.js in a real headless Chromium (Debian's /usr/bin/chromium, driven by playwright-core;
// WebGL2 on ANGLE SwiftShader, the CPU rasteriser: there is no GPU on this machine). Serves
// three_page.js, the `three` package and the probe files from memory on a made-up origin.
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { createRequire } from 'node:module';

const HERE = path.dirname(fileURLToPath(import.meta.url));
const ORIGIN = 'http://peers.test';
const CHROMIUM_ARGS = ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--disable-quic',
  '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'];

const PAGE = `<!doctype html><meta charset="utf-8"><title>three.js peer</title>
<script type="importmap">{"imports": {"three": "/three/build/three.module.js", "three/addons/": "/three/examples/jsm/"}}</script>
<script type="module" src="/three_page.js"></script>`;

const TYPES = { '.js': 'text/javascript', '.html': 'text/html' };

export class ThreePeer {
  static async start(chromium = process.env.CHROMIUM || '/usr/bin/chromium') {
    const require = createRequire(import.meta.url);
    const { chromium: launcher } = require('playwright-core');
    const threeRoot = path.join(HERE, 'node_modules', 'three');
    const browser = await launcher.launch({ executablePath: chromium, args: CHROMIUM_ARGS });
    const page = await browser.newPage();
    const errors = [];
    page.on('pageerror', (e) => errors.push(String(e)));
    const files = new Map();  // /probe/N -> absolute path
    await page.route(`${ORIGIN}/**`, async (route) => {
      const url = new URL(route.request().url());
      let file = null, body = null;
      if (url.pathname === '/page.html') body = PAGE;
      else if (url.pathname === '/three_page.js') file = path.join(HERE, 'three_page.js');
      else if (url.pathname.startsWith('/three/')) file = path.join(threeRoot, url.pathname.slice('/three/'.length));
      else if (files.has(url.pathname)) file = files.get(url.pathname);
      if (body === null && (file === null || !fs.existsSync(file))) return route.fulfill({ status: 404, body: 'not found' });
      return route.fulfill({
        status: 200,
        contentType: file ? TYPES[path.extname(file)] || 'application/octet-stream' : 'text/html',
        body: body ?? fs.readFileSync(file),
      });
    });
    await page.goto(`${ORIGIN}/page.html`);
    try {
      await page.waitForFunction(() => window.threeReady === true, null, { timeout: 60000 });
    } catch (e) {
      await browser.close();
      throw new Error(`three.js page did not start: ${errors.join('; ') || e.message}`);
    }
    const peer = new ThreePeer(browser, page, files, errors);
    peer.info = await page.evaluate(() => window.threeInfo());
    peer.info.chromium = browser.version();
    return peer;
  }

  constructor(browser, page, files, errors) {
    Object.assign(this, { browser, page, files, errors });
  }

  // paths: one equirect .hdr or six faces; variant 'half' (HDRLoader's default) or 'float'.
  async run(paths, variant, runs) {
    const served = paths.map((p) => {
      const key = `/probe/${this.files.size}/${path.basename(p)}`;
      this.files.set(key, path.resolve(p));
      return key;
    });
    try {
      return await this.page.evaluate(([s, v, r]) => window.runThree(s, v, r), [served, variant, runs]);
    } catch (e) {
      throw new Error(`three.js failed on ${paths[0]}: ${e.message} ${this.errors.join('; ')}`);
    }
  }

  async close() {
    await this.browser.close();
  }
}
