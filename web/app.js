// The probe-server page: upload a probe (or open ?probe=ID), draw the preview's sphere in
// #view with the shared shaders (shaders/fullscreen.vert + preview.frag, common.glsl inserted
// after the #version line as the C++ renderer does), and a small ray-cast scene
// (shaders/scene.frag) lit by the same matrices in #scene.
//
// URL parameters: probe (id), tonemap (none|aces), exposure (EV, or `auto`: the document's
// exposure.ev less the normalisation already applied, as preview.png), and optionally order, frame,
// layout (override what the probe was uploaded with), and the preview's lights (light, intensity,
// specular, hardness, ambient, env_strength: parsed, checked and meant exactly as
// render/src/probe_preview.cpp does for preview.png). document.body.dataset.state is
// `loading`, `idle` (no probe yet), `rendered` (#view drawn) or `error` (message shown).
//
// The scene's background: the uploaded file itself when it is an equirect Radiance .hdr or
// PFM of at most 4096 x 2048 (decoded here, box-filtered to at most 2048 x 1024); otherwise (a stored probe opened by
// id, EXR, other layouts) the radiance of the SH coefficients, which is blurry by nature: the
// server offers no endpoint for a downsampled environment. The decoded image of the last few
// uploads is kept in IndexedDB, so ?probe=ID opened later in the same browser shows it too.

import { fetchProbe, uploadProbe, setIrradianceUniforms, ProbeError } from './probe-lighting.js';
import { decodeImage, downsample, looksDecodable } from './hdr-decode.js';

const $ = (id) => document.getElementById(id);
const API = '';  // the page's own origin (relative URLs, so a path prefix in front works too)
const FACE_NAMES = ['px', 'nx', 'py', 'ny', 'pz', 'nz'];

const state = {
  doc: null,
  params: { layout: 'auto', order: '2', frame: 'threejs' },
  exposure: 0,
  exposureAuto: false,  // exposure=auto: follow the document's suggestion
  tonemap: 'none',
  occlusion: true,
  lighting: defaultLighting(),  // the preview's lights (issue 7), as PreviewLighting in C++
  lightError: false,  // a light control holds a value the server would refuse
  environment: null,  // { id, image } decoded in the browser, threejs convention
  camera: { yaw: 0.35, pitch: 0.3, distance: 4.4 },
  generation: 0,      // the newest load; older ones' results are dropped
  timings: {},        // the page's own, ms
};

function setState(s) {
  document.body.dataset.state = s;
}

function showMessage(text, kind = 'info') {
  const box = $('message');
  box.textContent = text;
  box.className = text ? kind : '';
}

// A message a person can act on: the server's own words, what the status means, what to try.
function describeError(error, what) {
  if (!(error instanceof ProbeError)) return `${what} failed: ${error && error.message ? error.message : error}`;
  const hints = {
    400: 'Check the layout, order and frame choices.',
    404: 'The server does not know this probe (its cache may have been cleared): upload the file again.',
    413: 'The file is too large for this server: use a smaller image (for example a 1k or 2k version).',
    415: 'The server cannot decode this file: upload an HDR image (Radiance .hdr, OpenEXR, PFM, PNG, ...).',
    422: 'The image decoded but cannot be used: check its layout (2:1 equirect, 1:1 angular or mirror ball, 4:3 cross, 6:1 strip) and that it has no NaN or infinite pixels.',
    429: 'The server is busy: try again in a moment.',
    503: 'The server cannot do this now: try again later.',
  };
  const status = error.status ? ` (HTTP ${error.status}${error.code ? `, ${error.code}` : ''})` : '';
  const hint = hints[error.status] ? ` ${hints[error.status]}` : '';
  const text = error.message.replace(/[.\s]+$/, '');
  return `${what} failed${status}: ${text}.${hint}`;
}

function fail(error, what) {
  console.error(error);
  showMessage(describeError(error, what), 'error');
  $('progress-box').hidden = true;
  setState('error');
}

// ---------------------------------------------------------------------------------------------
// The preview's lights (issue 7): the URL parameters of preview.png, parsed and checked as
// render/src/probe_preview.cpp (applyParameter) does, with the defaults of
// render/include/probe/render/preview.h (PreviewLighting, PointLight), and set on preview.frag
// as render/src/preview_pass.cpp does, so #view equals preview.png with the same parameters.

const LIGHT_KEYS = ['light', 'intensity', 'specular', 'hardness', 'ambient', 'env_strength'];
const MAX_LIGHT_VALUE = 1e9;     // intensity, specular, ambient, env_strength
const MAX_LIGHT_DISTANCE = 1e3;  // each coordinate of the light's position
const MIN_HARDNESS = 1, MAX_HARDNESS = 1e4;

function defaultLighting() {
  return { pointLight: false, position: [0, 0, 3], intensity: [1, 1, 1], specular: [0.5, 0.5, 0.5], hardness: 32,
    ambient: [0, 0, 0], envStrength: 1 };
}

// On unless the light is off, ambient is 0 and env_strength 1 (PreviewLighting::on): off, the
// shader takes the plain path, bit for bit the preview of before the lights.
function lightingOn(l) {
  return l.pointLight || l.envStrength !== 1 || l.ambient.some((v) => v !== 0);
}

// As parseNumber in probe_preview.cpp: one leading '+' dropped, then std::from_chars of the
// whole text (decimal, optional exponent; no spaces, no hex). inf and nan fail the bounds there.
function parseLightNumber(text) {
  if (text.startsWith('+')) text = text.slice(1);
  const m = /^-?(\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?$/.exec(text);
  if (!m) return null;
  const v = Number(text);
  if (v === 0 && /[1-9]/.test(m[1])) return null;  // from_chars: out of range (underflow)
  return v;
}

// "x,y,z", or with `grey` also one number g for (g, g, g) (parseVector).
function parseLightVector(text, grey) {
  const parts = text.split(',');
  if (parts.length > 3) return null;
  const v = parts.map(parseLightNumber);
  if (v.some((x) => x === null)) return null;
  if (v.length === 1 && grey) return [v[0], v[0], v[0]];
  return v.length === 3 ? v : null;
}

const withinRange = (v, low, high) => Number.isFinite(v) && v >= low && v <= high;

class LightParameterError extends Error {
  constructor(key, value, allowed) {
    super(`bad value '${value}' for ${key}: expected ${allowed}`);  // the server's words
    Object.assign(this, { key, value, allowed });
  }
}

// One key=value into `l` (a copy is the caller's business); throws LightParameterError.
function applyLightParameter(key, value, l) {
  if (key === 'light') {
    if (value === 'off') {
      l.pointLight = false;
      return;
    }
    const p = parseLightVector(value, false);
    if (!p || !p.every((x) => withinRange(x, -MAX_LIGHT_DISTANCE, MAX_LIGHT_DISTANCE)) || p[0] * p[0] + p[1] * p[1] + p[2] * p[2] <= 1)
      throw new LightParameterError(key, value, 'x,y,z outside the unit sphere (|x,y,z| > 1), each in -1000..1000, or off');
    l.pointLight = true;
    l.position = p;
  } else if (key === 'intensity' || key === 'specular' || key === 'ambient') {
    const c = parseLightVector(value, true);
    if (!c || !c.every((x) => withinRange(x, 0, MAX_LIGHT_VALUE)))
      throw new LightParameterError(key, value, 'one number or r,g,b, each in 0..1e9');
    l[key] = c;
  } else if (key === 'hardness') {
    const h = parseLightNumber(value);
    if (h === null || !withinRange(h, MIN_HARDNESS, MAX_HARDNESS))
      throw new LightParameterError(key, value, 'a Blinn exponent in 1..10000');
    l.hardness = h;
  } else if (key === 'env_strength') {
    const e = parseLightNumber(value);
    if (e === null || !withinRange(e, 0, MAX_LIGHT_VALUE)) throw new LightParameterError(key, value, 'a number in 0..1e9');
    l.envStrength = e;
  }
}

// The lights of a query, every light key applied in order as the server does (the last wins).
function lightingFromQuery(q) {
  const l = defaultLighting();
  for (const [key, value] of q) if (LIGHT_KEYS.includes(key)) applyLightParameter(key, value, l);
  return l;
}

const sameVector = (a, b) => a.every((v, i) => v === b[i]);
const formatLightVector = (v) => (v[0] === v[1] && v[1] === v[2] ? String(v[0]) : v.map(String).join(','));

// The query pairs of `l` that differ from the defaults ([] while off): the same image from
// preview.png. intensity, specular and hardness are read only with the light on.
function lightingParams(l) {
  const d = defaultLighting();
  const out = [];
  if (l.pointLight) {
    out.push(['light', l.position.map(String).join(',')]);
    if (!sameVector(l.intensity, d.intensity)) out.push(['intensity', formatLightVector(l.intensity)]);
    if (!sameVector(l.specular, d.specular)) out.push(['specular', formatLightVector(l.specular)]);
    if (l.hardness !== d.hardness) out.push(['hardness', String(l.hardness)]);
  }
  if (!sameVector(l.ambient, d.ambient)) out.push(['ambient', formatLightVector(l.ambient)]);
  if (l.envStrength !== d.envStrength) out.push(['env_strength', String(l.envStrength)]);
  return out;
}

// The uniforms of preview.frag (and scene.frag), all of them every time, as preview_pass.cpp.
function setLightingUniforms(gl, u, l) {
  const set = (name, f) => { if (u[name]) f(u[name]); };
  set('uLighting', (loc) => gl.uniform1i(loc, lightingOn(l) ? 1 : 0));
  set('uEnvStrength', (loc) => gl.uniform1f(loc, l.envStrength));
  set('uAmbient', (loc) => gl.uniform3fv(loc, l.ambient));
  set('uPointLight', (loc) => gl.uniform1i(loc, l.pointLight ? 1 : 0));
  set('uLightPosition', (loc) => gl.uniform3fv(loc, l.position));
  set('uLightIntensity', (loc) => gl.uniform3fv(loc, l.intensity));
  set('uSpecular', (loc) => gl.uniform3fv(loc, l.specular));
  set('uHardness', (loc) => gl.uniform1f(loc, l.hardness));
}

// Controls <-> state.lighting. The controls take the URL's syntax: a number, or r,g,b.
const LIGHT_CONTROLS = { intensity: 'intensity', specular: 'specular', hardness: 'hardness', ambient: 'ambient', env_strength: 'env-strength' };
const POSITION_CONTROLS = ['light-x', 'light-y', 'light-z'];

function showLightControls(l) {
  $('point-light').checked = l.pointLight;
  POSITION_CONTROLS.forEach((id, i) => { $(id).value = String(l.position[i]); });
  $('intensity').value = formatLightVector(l.intensity);
  $('specular').value = formatLightVector(l.specular);
  $('hardness').value = String(l.hardness);
  $('ambient').value = formatLightVector(l.ambient);
  $('env-strength').value = String(l.envStrength);
  enableLightControls(l.pointLight);
}

function enableLightControls(pointLight) {
  for (const id of [...POSITION_CONTROLS, 'intensity', 'specular', 'hardness']) $(id).disabled = !pointLight;
  $('lights').classList.toggle('light-off', !pointLight);
}

function lightingFromControls() {
  const l = { ...defaultLighting(), position: state.lighting.position };
  const errors = [];
  const apply = (key, value, ids) => {
    try {
      applyLightParameter(key, value, l);
      for (const id of ids) { $(id).setCustomValidity(''); $(id).removeAttribute('aria-invalid'); }
    } catch (e) {
      errors.push(e.message);
      for (const id of ids) { $(id).setCustomValidity(e.message); $(id).setAttribute('aria-invalid', 'true'); }
    }
  };
  const on = $('point-light').checked;
  if (on) apply('light', POSITION_CONTROLS.map((id) => $(id).value.trim()).join(','), POSITION_CONTROLS);
  for (const key of on ? ['intensity', 'specular', 'hardness'] : []) apply(key, $(LIGHT_CONTROLS[key]).value.trim(), [LIGHT_CONTROLS[key]]);
  if (!on) {  // kept for when the light is turned on again, not read meanwhile
    for (const key of ['intensity', 'specular', 'hardness']) l[key] = state.lighting[key];
    for (const id of [...POSITION_CONTROLS, 'intensity', 'specular', 'hardness']) { $(id).setCustomValidity(''); $(id).removeAttribute('aria-invalid'); }
  }
  apply('ambient', $('ambient').value.trim(), ['ambient']);
  apply('env_strength', $('env-strength').value.trim(), ['env-strength']);
  return { lighting: l, errors };
}

function onLightControl() {
  enableLightControls($('point-light').checked);
  const { lighting, errors } = lightingFromControls();
  if (errors.length) {
    state.lightError = true;
    showMessage(`The lights: ${errors.join('; ')}. #view keeps the last valid lights.`, 'error');
    if (state.doc) setState('error');
    return;
  }
  state.lighting = lighting;
  if (state.lightError) {
    state.lightError = false;
    showMessage('');
    if (state.doc && document.body.dataset.state === 'error') setState('rendered');
  }
  if (state.doc) redraw();
  else updateUrl();
}

// ---------------------------------------------------------------------------------------------
// WebGL

function assembleShader(stage, common) {
  // As probe::render::assembleShader: the first line (#version), then common.glsl, then the rest.
  const end = stage.indexOf('\n');
  const first = end < 0 ? stage : stage.slice(0, end);
  const rest = end < 0 ? '' : stage.slice(end + 1);
  return `${first}\n#line 1 1\n${common}\n#line 2 0\n${rest}`;
}

async function fetchText(url) {
  let response;
  try {
    response = await fetch(url);
  } catch (e) {
    throw new Error(`cannot fetch ${url} (${e.message})`);
  }
  if (!response.ok) throw new Error(`cannot fetch ${url}: HTTP ${response.status}`);
  return response.text();
}

function compile(gl, type, source, name) {
  const shader = gl.createShader(type);
  gl.shaderSource(shader, source);
  gl.compileShader(shader);
  if (!gl.getShaderParameter(shader, gl.COMPILE_STATUS))
    throw new Error(`${name} does not compile: ${gl.getShaderInfoLog(shader)}`);
  return shader;
}

function link(gl, vertex, fragment, name) {
  const program = gl.createProgram();
  gl.attachShader(program, compile(gl, gl.VERTEX_SHADER, vertex, `${name} (vertex)`));
  gl.attachShader(program, compile(gl, gl.FRAGMENT_SHADER, fragment, `${name} (fragment)`));
  gl.linkProgram(program);
  if (!gl.getProgramParameter(program, gl.LINK_STATUS))
    throw new Error(`${name} does not link: ${gl.getProgramInfoLog(program)}`);
  const uniforms = {};
  const count = gl.getProgramParameter(program, gl.ACTIVE_UNIFORMS);
  for (let i = 0; i < count; ++i) {
    const info = gl.getActiveUniform(program, i);
    const base = info.name.replace(/\[0\]$/, '');
    uniforms[base] = gl.getUniformLocation(program, info.name);
  }
  return { program, uniforms };
}

function context(canvas) {
  const gl = canvas.getContext('webgl2', { preserveDrawingBuffer: true, antialias: false, alpha: true, premultipliedAlpha: true });
  if (!gl) throw new Error('this browser offers no WebGL2 (enable hardware acceleration, or use a current Chrome, Firefox or Safari)');
  return gl;
}

function emptyTexture(gl) {
  const t = gl.createTexture();
  gl.bindTexture(gl.TEXTURE_2D, t);
  gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA, 1, 1, 0, gl.RGBA, gl.UNSIGNED_BYTE, new Uint8Array([0, 0, 0, 255]));
  return t;
}

const gfx = { view: null, scene: null };

async function setUpGraphics() {
  const t0 = performance.now();
  const [common, vertex, preview, scene] = await Promise.all(
    ['common.glsl', 'fullscreen.vert', 'preview.frag', 'scene.frag'].map((f) => fetchText(`shaders/${f}`)));
  const view = { canvas: $('view') };
  view.gl = context(view.canvas);
  view.vao = view.gl.createVertexArray();
  view.prog = link(view.gl, assembleShader(vertex, common), assembleShader(preview, common), 'preview.frag');
  view.environment = emptyTexture(view.gl);
  const sc = { canvas: $('scene') };
  sc.gl = context(sc.canvas);
  sc.vao = sc.gl.createVertexArray();
  sc.prog = link(sc.gl, assembleShader(vertex, common), assembleShader(scene, common), 'scene.frag');
  sc.environment = emptyTexture(sc.gl);
  sc.environmentId = null;
  gfx.view = view;
  gfx.scene = sc;
  state.timings['shader fetch + compile (page)'] = performance.now() - t0;
}

function fitCanvas(canvas, square) {
  const dpr = window.devicePixelRatio || 1;
  const w = Math.max(1, Math.round(canvas.clientWidth * dpr));
  const h = square ? w : Math.max(1, Math.round(canvas.clientHeight * dpr));
  if (canvas.width !== w || canvas.height !== h) {
    canvas.width = w;
    canvas.height = h;
  }
}

function drawView() {
  const { gl, canvas, prog, vao, environment } = gfx.view;
  fitCanvas(canvas, true);
  const t0 = performance.now();
  gl.viewport(0, 0, canvas.width, canvas.height);
  gl.clearColor(0, 0, 0, 0);
  gl.clear(gl.COLOR_BUFFER_BIT);
  setIrradianceUniforms(gl, prog.program, state.doc);
  const u = prog.uniforms;
  gl.uniform1f(u.uExposureEv, state.exposure);
  gl.uniform1i(u.uTonemap, state.tonemap === 'aces' ? 1 : 0);
  if (u.uBackground) gl.uniform1i(u.uBackground, 0);
  if (u.uLinearOutput) gl.uniform1i(u.uLinearOutput, 0);
  setLightingUniforms(gl, u, state.lighting);
  gl.activeTexture(gl.TEXTURE0);
  gl.bindTexture(gl.TEXTURE_2D, environment);
  if (u.uEnvironment) gl.uniform1i(u.uEnvironment, 0);
  gl.bindVertexArray(vao);
  gl.drawArrays(gl.TRIANGLES, 0, 3);
  gl.finish();
  state.timings['draw #view (page)'] = performance.now() - t0;
}

function uploadEnvironment() {
  const sc = gfx.scene;
  const env = state.environment;
  const useImage = env && state.doc && env.id === state.doc.id && state.doc.layout === 'equirect';
  if (useImage && sc.environmentId !== env.id) {
    const gl = sc.gl;
    const { width, height, rgb } = env.image;
    const data = new Float32Array(rgb.length);
    for (let i = 0; i < rgb.length; ++i) data[i] = Math.min(Math.max(rgb[i], 0), 65504);
    gl.bindTexture(gl.TEXTURE_2D, sc.environment);
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 4);
    gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGB16F, width, height, 0, gl.RGB, gl.FLOAT, data);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.LINEAR);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.REPEAT);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
    sc.environmentId = env.id;
  }
  $('env-source').textContent = useImage
    ? `Background: the uploaded image (${env.original.width}×${env.original.height}, shown at ${env.image.width}×${env.image.height}${env.kept ? ', kept in this browser since its upload' : ''}).`
    : 'Background: the radiance of the SH coefficients (the probe\'s low frequencies, blurry by nature): the page decodes only equirect .hdr and .pfm uploads, and the server serves no environment image.';
  return useImage;
}

function cameraBasis() {
  const { yaw, pitch, distance } = state.camera;
  const target = [0, 0.5, 0];
  const pos = [target[0] + distance * Math.cos(pitch) * Math.sin(yaw), target[1] + distance * Math.sin(pitch),
    target[2] + distance * Math.cos(pitch) * Math.cos(yaw)];
  const norm = (v) => { const l = Math.hypot(...v); return v.map((x) => x / l); };
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const forward = norm(target.map((t, i) => t - pos[i]));
  const right = norm(cross(forward, [0, 1, 0]));
  const up = cross(right, forward);
  return { pos, forward, right, up };
}

function drawScene() {
  const sc = gfx.scene;
  const { gl, canvas, prog, vao } = sc;
  fitCanvas(canvas, false);
  const t0 = performance.now();
  const useImage = uploadEnvironment();
  gl.viewport(0, 0, canvas.width, canvas.height);
  setIrradianceUniforms(gl, prog.program, state.doc);
  const u = prog.uniforms;
  const doc = state.doc;
  gl.uniform1f(u.uExposureEv, state.exposure);
  gl.uniform1i(u.uTonemap, state.tonemap === 'aces' ? 1 : 0);
  gl.uniform1i(u.uEnvironmentSource, useImage ? 0 : 1);
  if (u.uEnvironmentMirrorX) gl.uniform1f(u.uEnvironmentMirrorX, doc.frame === 'paper' ? -1 : 1);
  const sh = new Float32Array(27);
  doc.coefficients.slice(0, 9).forEach((c, k) => sh.set(c.slice(0, 3), k * 3));
  if (u.uSh) gl.uniform3fv(u.uSh, sh);
  if (u.uShCount) gl.uniform1i(u.uShCount, doc.coefficients.length >= 9 ? 9 : 4);
  gl.uniform1i(u.uOcclusion, state.occlusion ? 1 : 0);
  setLightingUniforms(gl, u, state.lighting);  // the same lights, in the scene's world
  const cam = cameraBasis();
  gl.uniform3fv(u.uCameraPosition, cam.pos);
  gl.uniform3fv(u.uCameraRight, cam.right);
  gl.uniform3fv(u.uCameraUp, cam.up);
  gl.uniform3fv(u.uCameraForward, cam.forward);
  const tanY = Math.tan((45 * Math.PI) / 360);  // 45 degrees vertically
  gl.uniform2f(u.uTanHalfFov, tanY * (canvas.width / canvas.height), tanY);
  gl.uniform2f(u.uPixelSize, 2 / canvas.width, 2 / canvas.height);
  gl.activeTexture(gl.TEXTURE0);
  gl.bindTexture(gl.TEXTURE_2D, sc.environment);
  if (u.uEnvironment) gl.uniform1i(u.uEnvironment, 0);
  gl.bindVertexArray(vao);
  gl.drawArrays(gl.TRIANGLES, 0, 3);
  gl.finish();
  state.timings['draw #scene (page)'] = performance.now() - t0;
}

let sceneQueued = false;
function queueScene() {
  if (sceneQueued || !state.doc) return;
  sceneQueued = true;
  requestAnimationFrame(() => {
    sceneQueued = false;
    try {
      drawScene();
    } catch (e) {
      fail(e, 'Drawing the scene');
    }
  });
}

function renderAll() {
  drawView();
  drawScene();
  showTimings();
}

// ---------------------------------------------------------------------------------------------
// Results

const fmt = (x) => (Number.isFinite(x) ? (Math.abs(x) >= 1e4 || (x !== 0 && Math.abs(x) < 1e-3) ? x.toExponential(3) : x.toFixed(4)) : String(x));

function formatValue(value) {
  if (value === null || value === undefined) return '—';
  if (typeof value === 'number') return Number.isInteger(value) ? String(value) : fmt(value);
  if (Array.isArray(value)) return value.map(formatValue).join(', ');
  if (typeof value === 'object') return JSON.stringify(value);
  return String(value);
}

// Y_lm up to a constant, in the document's frame (DESIGN.md's basis).
const BASIS = ['1', 'y', 'z', 'x', 'xy', 'yz', '3z²−1', 'xz', 'x²−y²'];

function lm(k) {
  const l = Math.floor(Math.sqrt(k));
  return [l, k - l * l - l];
}

function cell(row, text, cls) {
  const td = document.createElement('td');
  td.textContent = text;
  if (cls) td.className = cls;
  row.appendChild(td);
}

function showDocument() {
  const doc = state.doc;
  $('results').hidden = false;
  $('probe-summary').textContent = `${doc.layout} ${doc.width}×${doc.height}, order ${doc.order}, frame ${doc.frame}, id ${doc.id.slice(0, 12)}…`;
  const body = $('coefficients').querySelector('tbody');
  body.replaceChildren();
  doc.coefficients.forEach((c, k) => {
    const row = document.createElement('tr');
    const [l, m] = lm(k);
    cell(row, String(k));
    cell(row, String(l));
    cell(row, String(m));
    cell(row, BASIS[k] || '', 'basis');
    c.forEach((v, i) => cell(row, fmt(v), `num c${i}`));
    (doc.irradiance[k] || []).forEach((v, i) => cell(row, fmt(v), `num c${i}`));
    body.appendChild(row);
  });
  const m = doc.matrices;
  $('matrices').value = ['r', 'g', 'b']
    .map((c) => `const M${c} = new Float32Array([${m[c].map((v) => v.toPrecision(7)).join(', ')}]);`)
    .join('\n');
  const stats = $('stats').querySelector('tbody');
  stats.replaceChildren();
  for (const [key, value] of Object.entries(doc.stats || {})) {
    const row = document.createElement('tr');
    cell(row, key);
    cell(row, formatValue(value), 'num');
    stats.appendChild(row);
  }
  const auto = $('auto-exposure');
  const ev = autoExposureEv(doc);
  auto.hidden = ev === null;
  if (ev !== null) auto.textContent = `Auto exposure (${ev >= 0 ? '+' : ''}${ev.toFixed(2)} EV)`;
  const q = new URLSearchParams({ order: String(doc.order), frame: doc.frame });
  $('json-link').href = `v1/probes/${doc.id}?${q}`;
  $('preview-link').href = previewHref();
}

// The server's preview of what #view shows (with the background), for the link.
function previewHref() {
  const doc = state.doc;
  const pq = new URLSearchParams({ size: '512', exposure: exposureParam(), tonemap: state.tonemap, background: '1', order: String(doc.order), frame: doc.frame });
  for (const [key, value] of lightingParams(state.lighting)) pq.set(key, value);
  return `v1/probes/${doc.id}/preview.png?${queryString(pq)}`;
}

// Commas stay commas (light=2,2,2), as a person would type them.
function queryString(q) {
  return q.toString().replace(/%2C/gi, ',');
}

function showTimings() {
  const body = $('timings').querySelector('tbody');
  body.replaceChildren();
  const rows = [];
  for (const [key, value] of Object.entries((state.doc && state.doc.timings_ms) || {}))
    rows.push([`${key} (server)`, value]);
  for (const [key, value] of Object.entries(state.timings)) rows.push([key, value]);
  for (const [key, value] of rows) {
    const row = document.createElement('tr');
    cell(row, key);
    cell(row, typeof value === 'number' ? `${value.toFixed(value < 10 ? 2 : 1)} ms` : JSON.stringify(value), 'num');
    body.appendChild(row);
  }
}

// ---------------------------------------------------------------------------------------------
// Loading

function updateUrl() {
  const q = new URLSearchParams(location.search);
  if (state.doc) {
    q.set('probe', state.doc.id);
    q.set('order', String(state.doc.order));
    q.set('frame', state.doc.frame);
    if (state.params.layout !== 'auto') q.set('layout', state.params.layout);
    else q.delete('layout');
  }
  q.set('tonemap', state.tonemap);
  q.set('exposure', exposureParam());
  for (const key of LIGHT_KEYS) q.delete(key);
  for (const [key, value] of lightingParams(state.lighting)) q.append(key, value);
  history.replaceState(null, '', `${location.pathname}?${queryString(q)}`);
}

// The EV of exposure=auto for `doc`: as the server's preview, exposure.ev less the
// normalisation already applied to the matrices; null when the document has none.
function autoExposureEv(doc) {
  const e = doc && doc.exposure;
  if (!e || !Number.isFinite(e.ev)) return null;
  const scale = Number.isFinite(e.normalization_scale) && e.normalization_scale > 0 ? e.normalization_scale : 1;
  return e.ev - Math.log2(scale);
}

function exposureParam() {
  return state.exposureAuto ? 'auto' : String(Math.round(state.exposure * 1000) / 1000);
}

function showDoc(doc, generation) {
  if (generation !== state.generation) return;
  state.doc = doc;
  if (state.exposureAuto) setExposure(autoExposureEv(doc) ?? 0, false);
  $('layout').value = state.params.layout === 'auto' ? 'auto' : doc.layout;
  $('order').value = String(doc.order);
  $('frame').value = doc.frame;
  showDocument();
  renderAll();
  updateUrl();
  setState('rendered');
}

async function openStored(id, params) {
  const generation = ++state.generation;
  setState('loading');
  showMessage(`Loading probe ${id.slice(0, 12)}…`);
  const t0 = performance.now();
  try {
    const [doc, env] = await Promise.all([fetchProbe(API, id, params),
      state.environment && state.environment.id === id ? Promise.resolve(null) : loadEnvironment(id)]);
    if (env && generation === state.generation) state.environment = env;
    state.timings = { ...pick(state.timings, 'shader fetch + compile (page)'), 'GET document (page)': performance.now() - t0 };
    if (generation !== state.generation) return;
    showMessage(`Probe ${doc.id.slice(0, 12)}…: ${doc.layout} ${doc.width}×${doc.height}, order ${doc.order}, frame ${doc.frame}.`);
    showDoc(doc, generation);
  } catch (e) {
    if (generation === state.generation) fail(e, 'Loading the probe');
  }
}

// The decoded background of the last few uploads, kept in this browser's IndexedDB (at most
// 1024 x 512), so that ?probe=ID opened here later shows the image, not the SH radiance.
// Failures (no IndexedDB, private mode, quota) only lose the picture.
const ENV_DB = 'probe-page';
const ENV_KEEP = 4;

function openEnvDb() {
  return new Promise((resolve, reject) => {
    const r = indexedDB.open(ENV_DB, 1);
    r.onupgradeneeded = () => {
      if (!r.result.objectStoreNames.contains('environments')) r.result.createObjectStore('environments', { keyPath: 'id' });
    };
    r.onsuccess = () => resolve(r.result);
    r.onerror = () => reject(r.error);
  });
}

async function saveEnvironment(env) {
  try {
    const db = await openEnvDb();
    const image = downsample(env.image, 1024);
    const tx = db.transaction('environments', 'readwrite');
    const store = tx.objectStore('environments');
    store.put({ id: env.id, original: env.original, image, saved: Date.now() });
    const all = store.getAll();
    all.onsuccess = () => {
      const old = all.result.sort((a, b) => b.saved - a.saved).slice(ENV_KEEP);
      for (const e of old) store.delete(e.id);
    };
    await new Promise((resolve) => { tx.oncomplete = tx.onerror = tx.onabort = resolve; });
    db.close();
  } catch (e) {
    console.warn('cannot keep the background for later', e);
  }
}

async function loadEnvironment(id) {
  try {
    if (!window.indexedDB) return null;
    const db = await openEnvDb();
    const got = await new Promise((resolve) => {
      const r = db.transaction('environments').objectStore('environments').get(id);
      r.onsuccess = () => resolve(r.result || null);
      r.onerror = () => resolve(null);
    });
    db.close();
    return got && got.image && got.image.rgb instanceof Float32Array ? { id, original: got.original, image: got.image, kept: true } : null;
  } catch (_) {
    return null;
  }
}

function pick(obj, ...keys) {
  const out = {};
  for (const k of keys) if (k in obj) out[k] = obj[k];
  return out;
}

// Six faces as multipart fields px nx py ny pz nz, each file found by its name
// (grace_px.hdr, posx.exr, right.hdr, ...).
function faceForm(files) {
  const aliases = {
    px: ['px', 'posx', 'right'], nx: ['nx', 'negx', 'left'],
    py: ['py', 'posy', 'top', 'up'], ny: ['ny', 'negy', 'bottom', 'down'],
    pz: ['pz', 'posz', 'front'], nz: ['nz', 'negz', 'back'],
  };
  const byFace = {};
  for (const file of files) {
    const tokens = file.name.toLowerCase().replace(/\.[^.]*$/, '').split(/[^a-z0-9]+/).filter(Boolean);
    for (const face of FACE_NAMES) {
      const last = tokens[tokens.length - 1] || '';
      if (aliases[face].some((a) => tokens.includes(a) || last.endsWith(a)) && !byFace[face]) byFace[face] = file;
    }
  }
  const missing = FACE_NAMES.filter((f) => !byFace[f]);
  if (missing.length)
    throw new ProbeError(`layout faces needs six files whose names say which face each is (px nx py ny pz nz); found none for ${missing.join(' ')}`);
  const form = new FormData();
  for (const f of FACE_NAMES) form.append(f, byFace[f], byFace[f].name);
  return form;
}

function formatBytes(n) {
  return n >= 1 << 20 ? `${(n / (1 << 20)).toFixed(1)} MiB` : n >= 1024 ? `${(n / 1024).toFixed(0)} KiB` : `${n} B`;
}

async function decodeForBackground(file, generation) {
  try {
    if (!looksDecodable(new Uint8Array(await file.slice(0, 16).arrayBuffer()))) return null;
    const bytes = new Uint8Array(await file.arrayBuffer());
    const t0 = performance.now();
    const image = decodeImage(bytes);
    if (!image || image.width !== 2 * image.height) return null;
    const small = downsample(image, 2048);
    return { original: { width: image.width, height: image.height }, image: small, decodeMs: performance.now() - t0 };
  } catch (e) {
    console.warn('background decode failed', e);
    return null;
  }
}

async function uploadFiles(fileList, { layout: forcedLayout } = {}) {
  const files = Array.from(fileList || []);
  if (!files.length) return;
  const generation = ++state.generation;
  setState('loading');
  showMessage('');
  let layout = forcedLayout || $('layout').value;
  if (files.length === 6 && layout === 'auto') layout = 'faces';
  let body;
  try {
    if (layout === 'faces') {
      if (files.length !== 6) throw new ProbeError(`layout faces needs six files (px nx py ny pz nz), ${files.length} chosen: pick six, or choose another layout`);
      body = faceForm(files);
    } else if (files.length !== 1) {
      throw new ProbeError(`choose one image file (or six faces with layout faces), ${files.length} chosen`);
    } else {
      body = files[0];
    }
  } catch (e) {
    fail(e, 'The upload');
    return;
  }
  state.params = { layout: $('layout').value, order: $('order').value, frame: $('frame').value };
  const total = files.reduce((s, f) => s + f.size, 0);
  const label = files.length === 1 ? files[0].name : `${files.length} face images`;
  $('progress-box').hidden = false;
  $('progress').value = 0;
  $('progress').removeAttribute('value');
  $('progress-text').textContent = `Uploading ${label} (${formatBytes(total)})…`;
  const background = files.length === 1 ? decodeForBackground(files[0], generation) : Promise.resolve(null);
  const t0 = performance.now();
  let tUploaded = 0;
  try {
    const reply = await uploadProbe(API, body, { ...state.params, layout }, {
      onProgress: (sent, all) => {
        if (generation !== state.generation) return;
        if (all > 0) {
          $('progress').value = sent / all;
          if (sent >= all) {
            tUploaded = performance.now();
            $('progress-text').textContent = `Uploaded ${label}; the server is computing…`;
          } else {
            $('progress-text').textContent = `Uploading ${label}: ${formatBytes(sent)} of ${formatBytes(all)}`;
          }
        }
      },
    });
    const t1 = performance.now();
    if (generation !== state.generation) return;
    state.timings = pick(state.timings, 'shader fetch + compile (page)');
    if (tUploaded) {
      state.timings['body sent (page)'] = tUploaded - t0;
      state.timings['answer after body sent (page)'] = t1 - tUploaded;
    } else {
      state.timings['POST round trip (page)'] = t1 - t0;
    }
    const env = await background;
    if (generation !== state.generation) return;
    if (env) {
      state.environment = { id: reply.doc.id, ...env };
      saveEnvironment(state.environment);
      state.timings['decode background (page)'] = env.decodeMs;
    }
    $('progress-box').hidden = true;
    const d = reply.doc;
    showMessage(`${label}: ${d.layout}${d.layout_guessed ? ' (from the aspect ratio)' : ''} ${d.width}×${d.height}, ` +
      `${reply.created ? 'stored' : 'already stored'} as probe ${d.id.slice(0, 12)}…` +
      (reply.cache ? ` (result: ${reply.cache})` : ''), 'info');
    showDoc(reply.doc, generation);
  } catch (e) {
    if (generation === state.generation) fail(e, 'The upload');
  }
}

// ---------------------------------------------------------------------------------------------
// Controls

function setExposure(ev, fromSlider) {
  state.exposure = ev;
  const slider = $('exposure');
  if (!fromSlider) {
    if (ev < Number(slider.min)) slider.min = String(Math.floor(ev));
    if (ev > Number(slider.max)) slider.max = String(Math.ceil(ev));
    slider.value = String(ev);
  }
  $('exposure-value').textContent = `${ev >= 0 ? '+' : ''}${ev.toFixed(ev === Math.round(ev * 10) / 10 ? 1 : 2)} EV`;
}

function redraw() {
  if (!state.doc || !gfx.view) return;
  try {
    drawView();
    queueScene();
    showTimings();
    updateUrl();
    $('preview-link').href = previewHref();
    if (document.body.dataset.state !== 'error') setState('rendered');
  } catch (e) {
    fail(e, 'Drawing');
  }
}

function reloadWithParams() {
  state.params = { layout: $('layout').value, order: $('order').value, frame: $('frame').value };
  if (!state.doc) return;
  const q = { order: state.params.order, frame: state.params.frame };
  if (state.params.layout !== 'auto' && state.params.layout !== state.doc.layout) q.layout = state.params.layout;
  openStored(state.doc.id, q);
}

function wireControls() {
  const file = $('file');
  file.addEventListener('change', () => {
    uploadFiles(file.files);
    file.value = '';
  });
  const drop = $('drop');
  for (const ev of ['dragenter', 'dragover']) {
    drop.addEventListener(ev, (e) => { e.preventDefault(); drop.classList.add('over'); });
  }
  for (const ev of ['dragleave', 'drop']) drop.addEventListener(ev, () => drop.classList.remove('over'));
  drop.addEventListener('drop', (e) => {
    e.preventDefault();
    uploadFiles(e.dataTransfer.files);
  });
  drop.addEventListener('keydown', (e) => { if (e.key === 'Enter' || e.key === ' ') { e.preventDefault(); file.click(); } });
  // A file dropped anywhere else must not replace the page.
  window.addEventListener('dragover', (e) => e.preventDefault());
  window.addEventListener('drop', (e) => e.preventDefault());

  $('exposure').addEventListener('input', (e) => {
    state.exposureAuto = false;
    setExposure(Number(e.target.value), true);
    redraw();
  });
  $('auto-exposure').addEventListener('click', () => {
    const ev = autoExposureEv(state.doc);
    if (ev === null) return;
    state.exposureAuto = true;
    setExposure(ev, false);
    redraw();
  });
  $('tonemap').addEventListener('change', (e) => { state.tonemap = e.target.value; redraw(); });
  $('occlusion').addEventListener('change', (e) => { state.occlusion = e.target.checked; queueScene(); });
  for (const id of ['point-light', ...POSITION_CONTROLS, ...Object.values(LIGHT_CONTROLS)]) $(id).addEventListener('input', onLightControl);
  for (const id of ['order', 'frame', 'layout']) $(id).addEventListener('change', reloadWithParams);

  $('copy-matrices').addEventListener('click', async () => {
    const text = $('matrices').value;
    try {
      await navigator.clipboard.writeText(text);
      $('copy-matrices').textContent = 'Copied';
    } catch (_) {
      $('matrices').select();
      document.execCommand('copy');
    }
    setTimeout(() => { $('copy-matrices').textContent = 'Copy'; }, 1500);
  });

  // Orbit in the scene canvas.
  const canvas = $('scene');
  let drag = null;
  canvas.addEventListener('pointerdown', (e) => {
    drag = { x: e.clientX, y: e.clientY, yaw: state.camera.yaw, pitch: state.camera.pitch };
    canvas.setPointerCapture(e.pointerId);
  });
  canvas.addEventListener('pointermove', (e) => {
    if (!drag) return;
    const k = 4 / Math.max(200, canvas.clientWidth);
    state.camera.yaw = drag.yaw - (e.clientX - drag.x) * k;
    state.camera.pitch = Math.min(1.45, Math.max(-0.3, drag.pitch + (e.clientY - drag.y) * k));
    queueScene();
  });
  const end = () => { drag = null; };
  canvas.addEventListener('pointerup', end);
  canvas.addEventListener('pointercancel', end);
  canvas.addEventListener('wheel', (e) => {
    e.preventDefault();
    state.camera.distance = Math.min(14, Math.max(2.2, state.camera.distance * Math.exp(e.deltaY * 0.001)));
    queueScene();
  }, { passive: false });
  canvas.addEventListener('dblclick', () => {
    state.camera = { yaw: 0.35, pitch: 0.3, distance: 4.4 };
    queueScene();
  });
  canvas.addEventListener('keydown', (e) => {
    const c = state.camera;
    const step = { ArrowLeft: [0.1, 0, 1], ArrowRight: [-0.1, 0, 1], ArrowUp: [0, 0.08, 1], ArrowDown: [0, -0.08, 1],
      '+': [0, 0, 0.9], '=': [0, 0, 0.9], '-': [0, 0, 1.1] }[e.key];
    if (!step) return;
    e.preventDefault();
    c.yaw += step[0];
    c.pitch = Math.min(1.45, Math.max(-0.3, c.pitch + step[1]));
    c.distance = Math.min(14, Math.max(2.2, c.distance * step[2]));
    queueScene();
  });
  new ResizeObserver(() => queueScene()).observe(canvas);
}

// Sample probes (web/probes/index.json, when the server has them): a click fetches the file and
// uploads it like a chosen one.
async function loadSamples() {
  let list;
  try {
    const r = await fetch('probes/index.json');
    if (!r.ok) return;
    list = await r.json();
  } catch (_) {
    return;
  }
  if (!Array.isArray(list) || !list.length) return;
  const box = $('samples');
  for (const sample of list) {
    if (!sample || !sample.file) continue;
    const b = document.createElement('button');
    b.type = 'button';
    b.className = 'sample';
    b.dataset.file = sample.file;
    b.title = `Upload ${sample.file}${sample.title ? ` (${sample.title})` : ''}`;
    if (sample.thumbnail) {
      const img = document.createElement('img');
      img.src = `probes/${encodeURIComponent(sample.thumbnail)}`;
      img.alt = '';
      b.appendChild(img);
    }
    b.appendChild(document.createTextNode(sample.title || sample.name || sample.file));
    b.addEventListener('click', async () => {
      try {
        const r = await fetch(`probes/${encodeURIComponent(sample.file)}`);
        if (!r.ok) throw new Error(`cannot fetch the sample ${sample.file}: HTTP ${r.status}`);
        const file = new File([await r.blob()], sample.file, { type: 'application/octet-stream' });
        await uploadFiles([file], { layout: sample.layout && sample.layout !== 'auto' ? sample.layout : undefined });
      } catch (e) {
        fail(e, 'The sample');
      }
    });
    box.appendChild(b);
  }
  box.hidden = false;
}

function readUrl() {
  const q = new URLSearchParams(location.search);
  const tonemap = q.get('tonemap');
  if (tonemap !== null) {
    if (tonemap !== 'none' && tonemap !== 'aces') throw new Error(`the URL parameter tonemap=${tonemap} is not allowed; use none or aces`);
    state.tonemap = tonemap;
  }
  $('tonemap').value = state.tonemap;
  const exposure = q.get('exposure');
  if (exposure === 'auto') {
    state.exposureAuto = true;
  } else if (exposure !== null) {
    const ev = Number(exposure);
    if (exposure.trim() === '' || !Number.isFinite(ev)) throw new Error(`the URL parameter exposure=${exposure} is not allowed; use a number of EV (e.g. -1 or 0.5) or auto`);
    state.exposure = ev;
  }
  setExposure(state.exposure, false);
  try {
    state.lighting = lightingFromQuery(q);
  } catch (e) {
    if (!(e instanceof LightParameterError)) throw e;
    throw new Error(`the URL parameter ${e.key}=${e.value} is not allowed; expected ${e.allowed} (as for preview.png)`);
  }
  showLightControls(state.lighting);
  const params = {};
  for (const key of ['order', 'frame', 'layout']) {
    const v = q.get(key);
    if (v !== null && v !== '') {
      params[key] = v;
      const select = $(key);
      if ([...select.options].some((o) => o.value === v)) select.value = v;
    }
  }
  state.params = { layout: $('layout').value, order: $('order').value, frame: $('frame').value };
  return { id: q.get('probe'), params };
}

async function main() {
  setState('loading');
  let request;
  try {
    wireControls();
    request = readUrl();
    loadSamples();
    await setUpGraphics();
  } catch (e) {
    fail(e, 'Starting the page');
    return;
  }
  if (request.id) {
    await openStored(request.id, request.params);
  } else {
    showMessage('Drop a probe file, choose one, or try a sample to compute its irradiance.');
    setState('idle');
  }
}

main();
