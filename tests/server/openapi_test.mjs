// GET /openapi.json of a REAL probe-server, and real answers of that server validated against
// it with ajv (JSON Schema 2020-12, the dialect of OpenAPI 3.1): every status an exercised
// route answers must be described, with its media type, its body schema and its headers, and
// every operation of the description must be exercised.
// usage: node openapi_test.mjs PROBE_SERVER
import { spawn } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { spawnSync } from 'node:child_process';
import { createRequire } from 'node:module';
import { createServer } from 'node:net';
import { tmpdir } from 'node:os';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const require = createRequire(join(here, '..', 'web', 'package.json'));
const Ajv2020 = require('ajv/dist/2020').default;

const serverBin = process.argv[2];
if (!serverBin) { console.error('usage: node openapi_test.mjs PROBE_SERVER'); process.exit(2); }

const failures = [];
const fail = (what) => { failures.push(what); console.error('FAIL: ' + what); };

function freePort() {
  return new Promise((resolve) => {
    const s = createServer();
    s.listen(0, '127.0.0.1', () => { const { port } = s.address(); s.close(() => resolve(port)); });
  });
}

async function startServer(extra) {
  const port = await freePort();
  const cache = mkdtempSync(join(tmpdir(), 'probe-openapi-'));
  const child = spawn(serverBin, ['--host', '127.0.0.1', '--port', String(port), '--cache-dir', cache,
                                  '--access-log', 'off', ...extra], { stdio: ['ignore', 'ignore', 'inherit'] });
  const base = `http://127.0.0.1:${port}`;
  for (let i = 0; i < 200; ++i) {
    try { if ((await fetch(base + '/healthz')).ok) return { base, child, cache }; } catch { /* not yet */ }
    await new Promise((r) => setTimeout(r, 50));
  }
  child.kill('SIGKILL');
  throw new Error('probe-server did not start');
}

// A small float PFM (2:1, equirect) whose bytes depend on `seed`.
function pfm(seed, { nan = false } = {}) {
  const w = 16, h = 8, header = Buffer.from(`PF\n${w} ${h}\n-1.0\n`);
  const px = new Float32Array(w * h * 3);
  for (let i = 0; i < px.length; ++i) px[i] = 0.2 + ((i * 7 + seed) % 13) / 13;
  if (nan) px[5] = NaN;
  return Buffer.concat([header, Buffer.from(px.buffer)]);
}

const doc = { value: null };
const exercised = new Set();
let ajv;

function pointer(...parts) {
  return parts.map((p) => String(p).replace(/~/g, '~0').replace(/\//g, '~1')).join('/');
}

// Sends one request and checks its answer against the description of `template`.
async function check(base, method, template, url, { body, headers = {}, expect } = {}) {
  const res = await fetch(base + url, { method, body, headers, redirect: 'manual' });
  const bytes = Buffer.from(await res.arrayBuffer());
  const label = `${method} ${url} -> ${res.status}`;
  if (expect !== undefined && !(Array.isArray(expect) ? expect : [expect]).includes(res.status))
    fail(`${label}: expected ${expect}`);
  const item = doc.value.paths?.[template];
  if (!item) { fail(`${label}: ${template} is not in the description`); return res; }
  const op = item[method.toLowerCase()];
  if (!op) {
    // A method the path does not list: 405, an Error body, and Allow naming what it lists.
    const listed = Object.keys(item).map((m) => m.toUpperCase()).sort();
    const allow = (res.headers.get('allow') ?? '').split(',').map((m) => m.trim()).filter((m) => m !== 'OPTIONS').sort();
    if (res.status !== 405) fail(`${label}: a method ${template} does not list, expected 405`);
    if (allow.join() !== listed.join()) fail(`${label}: Allow says ${allow}, the description lists ${listed}`);
    const validate = ajv.getSchema('openapi.json#/components/schemas/Error');
    if (!validate(JSON.parse(bytes.toString('utf8')))) fail(`${label}: ${ajv.errorsText(validate.errors)}`);
    exercised.add(`405 ${template}`);
    return res;
  }
  exercised.add(`${method.toLowerCase()} ${template}`);
  const spec = op.responses?.[String(res.status)];
  if (!spec) { fail(`${label}: status ${res.status} is not described`); return res; }
  for (const name of Object.keys(spec.headers ?? {}))
    if (res.headers.get(name) === null) fail(`${label}: described header ${name} is missing`);
  if (!spec.content) {
    if (bytes.length > 0 && method !== 'HEAD') fail(`${label}: a body where none is described`);
    return res;
  }
  if (method === 'HEAD') return res;
  const type = (res.headers.get('content-type') ?? '').split(';')[0].trim();
  if (!spec.content[type]) { fail(`${label}: media type ${type} is not described (${Object.keys(spec.content)})`); return res; }
  if (type === 'image/png') {
    if (bytes.subarray(0, 8).toString('hex') !== '89504e470d0a1a0a') fail(`${label}: not a PNG`);
    return res;
  }
  let value = bytes.toString('utf8');
  if (type === 'application/json') {
    try { value = JSON.parse(value); } catch { fail(`${label}: not JSON`); return res; }
  }
  const ref = `openapi.json#/${pointer('paths', template, method.toLowerCase(), 'responses', res.status, 'content', type, 'schema')}`;
  const validate = ajv.getSchema(ref);
  if (!validate) { fail(`${label}: no schema at ${ref}`); return res; }
  if (!validate(value)) fail(`${label}: ${ajv.errorsText(validate.errors)}`);
  return { res, value };
}

async function main() {
  const server = await startServer(['--max-upload-mb', '1']);
  const { base } = server;
  try {
    const api = await fetch(base + '/openapi.json');
    doc.value = await api.json();
    if (doc.value.openapi !== '3.1.0') fail(`openapi is ${doc.value.openapi}, expected 3.1.0`);
    ajv = new Ajv2020({ strict: false, allErrors: true });
    // The whole document as one schema resource, so that response schemas resolve
    // #/components/schemas/... against it.
    ajv.addSchema({ ...doc.value, $id: 'openapi.json' });
    // The description's own schemas compile (a malformed one throws here).
    for (const name of Object.keys(doc.value.components.schemas)) ajv.getSchema(`openapi.json#/components/schemas/${name}`);
    await check(base, 'GET', '/openapi.json', '/openapi.json', { expect: 200 });

    const oct = { 'Content-Type': 'application/octet-stream' };
    const first = await check(base, 'POST', '/v1/probes', '/v1/probes?frame=paper', { body: pfm(1), headers: oct, expect: 201 });
    const id = first.value?.id;
    if (!id) throw new Error('no id from the upload');
    await check(base, 'POST', '/v1/probes', '/v1/probes?frame=paper', { body: pfm(1), headers: oct, expect: 200 });
    await check(base, 'POST', '/v1/probes', '/v1/probes?order=9', { body: pfm(2), headers: oct, expect: 400 });
    await check(base, 'POST', '/v1/probes', '/v1/probes', { body: Buffer.alloc(0), headers: oct, expect: 400 });
    await check(base, 'POST', '/v1/probes', '/v1/probes', { body: Buffer.from('not an image at all, really'), headers: oct, expect: 415 });
    await check(base, 'POST', '/v1/probes', '/v1/probes', { body: pfm(3), headers: { 'Content-Type': 'text/plain' }, expect: 415 });
    await check(base, 'POST', '/v1/probes', '/v1/probes', { body: pfm(4, { nan: true }), headers: oct, expect: 422 });
    // A truncated image of a type it reads: 422 corrupt_image (415 is for types it does not read).
    const truncated = await check(base, 'POST', '/v1/probes', '/v1/probes', { body: pfm(8).subarray(0, 200), headers: oct, expect: 422 });
    if (truncated.value?.error?.code !== 'corrupt_image') fail(`a truncated PFM answered ${JSON.stringify(truncated.value)}`);
    // sun=1 and rotate: the document with its sun, residual, stats.sun and rotation.
    const sunny = readFileSync(join(here, '..', '..', 'web', 'probes', 'rooitou_park.hdr'));
    const lit = await check(base, 'POST', '/v1/probes', '/v1/probes?sun=1&rotate=30', { body: sunny, headers: oct, expect: 201 });
    if (!lit.value?.sun?.direction || !lit.value?.residual?.matrices || lit.value?.stats?.sun?.found !== true || lit.value?.rotation?.degrees !== 30)
      fail('POST ?sun=1&rotate=30 of rooitou_park.hdr lacks sun, residual, stats.sun or rotation');
    await check(base, 'POST', '/v1/probes', '/v1/probes?sun=1', { body: pfm(9), headers: oct, expect: 201 });
    // model=auto: the document with its model block (rooitou_park within 5%: order 2 + sun).
    const chosen = await check(base, 'GET', '/v1/probes/{id}', `/v1/probes/${lit.value.id}?model=auto&max_error=0.05`, { expect: 200 });
    if (chosen.value?.model?.chosen?.sun !== true || chosen.value?.model?.candidates?.length !== 3 || !chosen.value?.sun?.direction)
      fail(`GET ?model=auto&max_error=0.05 of rooitou_park.hdr: ${JSON.stringify(chosen.value?.model)}`);
    await check(base, 'POST', '/v1/probes', '/v1/probes?model=auto&max_error=0.2', { body: pfm(21), headers: oct, expect: 201 });
    await check(base, 'POST', '/v1/probes', '/v1/probes?model=auto&max_error=0', { body: pfm(22), headers: oct, expect: 400 });
    // A query key a route does not take: 400 unknown_parameter naming it, on every route.
    for (const [method, template, url] of [['POST', '/v1/probes', '/v1/probes?fram=paper'],
                                           ['GET', '/v1/probes/{id}', `/v1/probes/${id}?fram=paper`],
                                           ['GET', '/v1/probes/{id}/preview.png', `/v1/probes/${id}/preview.png?sizes=32`],
                                           ['GET', '/healthz', '/healthz?verbose=1'],
                                           ['GET', '/metrics', '/metrics?name=x'],
                                           ['GET', '/openapi.json', '/openapi.json?v=2']]) {
      const r = await check(base, method, template, url, { body: method === 'POST' ? pfm(10) : undefined, headers: method === 'POST' ? oct : {}, expect: 400 });
      const key = url.split('?')[1].split('=')[0];
      if (r.value?.error?.code !== 'unknown_parameter' || !r.value.error.message.includes(key))
        fail(`${method} ${url}: expected unknown_parameter naming ${key}, got ${JSON.stringify(r.value)}`);
    }
    // Every probe parameter the parser takes is described, with its values or its range.
    const params = Object.fromEntries(doc.value.paths['/v1/probes'].post.parameters.map((p) => [p.name, p.schema]));
    for (const name of ['layout', 'order', 'frame', 'rotate', 'sun', 'precision', 'model', 'max_error', 'format', 'window', 'tolerance', 'exposure_target'])
      if (!params[name]) fail(`POST /v1/probes does not describe ${name}`);
    if (params.rotate?.minimum !== -360 || params.rotate?.maximum !== 360) fail(`rotate's range: ${JSON.stringify(params.rotate)}`);
    if (JSON.stringify(params.sun?.enum) !== '["0","1"]') fail(`sun's values: ${JSON.stringify(params.sun)}`);
    if (JSON.stringify(params.precision?.enum) !== '["float","double"]' || params.precision?.default !== 'float')
      fail(`precision's values: ${JSON.stringify(params.precision)}`);
    // The removed tolerance: described as deprecated, saying so; a value is refused.
    const tolerance = doc.value.paths['/v1/probes'].post.parameters.find((p) => p.name === 'tolerance');
    if (tolerance?.deprecated !== true || !tolerance.description.includes('removed') || tolerance.schema.maximum !== 0)
      fail(`tolerance is not described as removed: ${JSON.stringify(tolerance)}`);
    const removed = await check(base, 'POST', '/v1/probes', '/v1/probes?tolerance=1e-3', { body: pfm(11), headers: oct, expect: 400 });
    if (removed.value?.error?.code !== 'bad_parameter' || !removed.value.error.message.includes('tolerance was removed'))
      fail(`tolerance=1e-3: ${JSON.stringify(removed.value)}`);
    if (JSON.stringify(params.model?.enum) !== '["fixed","auto"]') fail(`model's values: ${JSON.stringify(params.model)}`);
    if (params.max_error?.exclusiveMinimum !== 0 || params.max_error?.maximum !== 1) fail(`max_error's range: ${JSON.stringify(params.max_error)}`);
    if (!doc.value.components.securitySchemes?.bearerToken || doc.value.components.securitySchemes.bearerToken.scheme !== 'bearer')
      fail('no bearer security scheme for --api-token');
    await check(base, 'POST', '/v1/probes', '/v1/probes', { body: Buffer.alloc(2 << 20, 7), headers: oct, expect: 413 });
    const form = new FormData();
    form.append('probe', new Blob([pfm(5)]), 'p.pfm');
    await check(base, 'POST', '/v1/probes', '/v1/probes', { body: form, expect: 201 });
    const faces = new FormData();
    faces.append('px', new Blob([pfm(6)]), 'px.pfm');
    await check(base, 'POST', '/v1/probes', '/v1/probes', { body: faces, expect: 400 });

    const t = '/v1/probes/{id}';
    const got = await check(base, 'GET', t, `/v1/probes/${id}?order=1`, { expect: 200 });
    const precise = await check(base, 'GET', t, `/v1/probes/${id}?precision=double`, { expect: 200 });
    if (precise.value?.precision !== 'double') fail(`precision=double: the document says ${precise.value?.precision}`);
    const badPrecision = await check(base, 'GET', t, `/v1/probes/${id}?precision=quad`, { expect: 400 });
    if (badPrecision.value?.error?.code !== 'bad_parameter' || !badPrecision.value.error.message.includes('float|double'))
      fail(`precision=quad: ${JSON.stringify(badPrecision.value)}`);
    await check(base, 'HEAD', t, `/v1/probes/${id}`, { expect: 200 });
    for (const format of ['threejs', 'unity', 'gltf', 'glsl', 'filament'])
      await check(base, 'GET', t, `/v1/probes/${id}?format=${format}`, { expect: 200 });
    const etag = got.res?.headers.get('etag');
    await check(base, 'GET', t, `/v1/probes/${id}?order=1`, { headers: { 'If-None-Match': etag }, expect: 304 });
    await check(base, 'GET', t, `/v1/probes/${id}?frame=left`, { expect: 400 });
    await check(base, 'GET', t, '/v1/probes/NOT-AN-ID', { expect: 400 });
    await check(base, 'GET', t, `/v1/probes/${'a'.repeat(64)}`, { expect: 404 });
    await check(base, 'DELETE', t, `/v1/probes/${id}`, { expect: 405 });

    const p = '/v1/probes/{id}/preview.png';
    await check(base, 'GET', p, `/v1/probes/${id}/preview.png?size=32`, { expect: [200, 503] });
    await check(base, 'HEAD', p, `/v1/probes/${id}/preview.png?size=32`, { expect: [200, 503] });
    await check(base, 'GET', p, `/v1/probes/${id}/preview.png?size=99999`, { expect: [400, 503] });
    await check(base, 'GET', p, `/v1/probes/${'b'.repeat(64)}/preview.png`, { expect: [404, 503] });

    await check(base, 'GET', '/healthz', '/healthz', { expect: 200 });
    await check(base, 'HEAD', '/healthz', '/healthz', { expect: 200 });
    await check(base, 'POST', '/healthz', '/healthz', { body: 'x', headers: { 'Content-Type': 'text/plain' }, expect: 405 });
    await check(base, 'GET', '/metrics', '/metrics', { expect: 200 });
    await check(base, 'HEAD', '/metrics', '/metrics', { expect: 200 });
    await check(base, 'HEAD', '/openapi.json', '/openapi.json', { expect: 200 });
    await check(base, 'GET', '/v1/probes', '/v1/probes', { expect: 405 });

    // Redocly's linter (recommended rules, pinned in tests/web) finds no error in it.
    const file = join(server.cache, 'openapi.json');
    writeFileSync(file, JSON.stringify(doc.value));
    const lint = spawnSync(process.execPath, [join(here, '..', 'web', 'node_modules', '@redocly', 'cli', 'bin', 'cli.js'),
                                              'lint', file, '--format=stylish'], { encoding: 'utf8' });
    const lintOut = `${lint.stdout}${lint.stderr}`;
    const errors = lintOut.split('\n').filter((l) => /\serror\s/.test(l));
    if (lint.status !== 0 || errors.length) fail(`redocly lint: exit ${lint.status}, ${errors.length} error(s):\n${lintOut}`);
    else console.log(`redocly lint: 0 errors (${lintOut.split('\n').filter((l) => /\swarning\s/.test(l)).length} warnings)`);

    for (const [path, item] of Object.entries(doc.value.paths))
      for (const method of Object.keys(item))
        if (!exercised.has(`${method} ${path}`)) fail(`${method.toUpperCase()} ${path} is described but was not exercised`);
  } finally {
    server.child.kill('SIGTERM');
    await new Promise((r) => server.child.once('exit', r));
    rmSync(server.cache, { recursive: true, force: true });
  }
  if (failures.length) { console.error(`${failures.length} failure(s)`); process.exit(1); }
  console.log(`ok: ${exercised.size} operations of /openapi.json exercised; every answer matched its description`);
}

main().catch((e) => { console.error('FAIL: ' + (e.stack ?? e)); process.exit(1); });
