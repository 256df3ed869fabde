// The probe-server page: upload a probe (or open ?probe=ID), draw the preview's sphere in
// #view with the shared shaders (shaders/fullscreen.vert + preview.frag, common.glsl inserted
// after the #version line as the C++ renderer does), and a small ray-cast scene
// (shaders/scene.frag) lit by the same matrices in #scene.
//
// URL parameters: probe (id), tonemap (none|aces), exposure (EV, or `auto`, the default: the
// document's exposure.ev less the normalisation already applied, as preview.png), sun (1: "sun
// from the probe", as preview.png?sun=1), and optionally order (or model=auto&max_error=E:
// the smallest model within E), frame,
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
//
// The modules beside it: page.js (the shared state, data-state and message line),
// lighting-params.js (the light parameters), light-controls.js (their controls), gl.js,
// views.js (#view and #scene), results.js (the tables), env-store.js (IndexedDB) and
// upload.js. This file wires them to the controls and the URL.

import { fetchProbe } from './probe-lighting.js';
import { LIGHT_KEYS, LightParameterError, lightingFromQuery, lightingParams } from './lighting-params.js';
import { LIGHT_CONTROL_IDS, enableLightControls, lightingFromControls, showLightControls } from './light-controls.js';
import { drawScene, drawView, graphicsReady, queueScene, setUpGraphics, wireOrbit } from './views.js';
import { previewHref, showDocument, showTimings } from './results.js';
import { loadEnvironment } from './env-store.js';
import { loadSamples, uploadFiles } from './upload.js';
import { $, API, autoExposureEv, exposureParam, fail, modelParams, modelSummary, paramsFromControls, pick, queryString, setState, showMessage, state } from './page.js';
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

// "sun from the probe": the probe's sun=1 document (sun, residual, stats.sun), fetched only
// while the toggle is on and kept for the probe, order and frame shown; then #scene uses the
// residual and the sun, and the Statistics panel shows the sun. Off, nothing else changes.
async function showSun() {
  const doc = state.doc;
  if (!doc) return;
  const s = state.sunDoc;
  if (state.sun && !(s && s.id === doc.id && s.order === doc.order && s.frame === doc.frame)) {
    const generation = state.generation;
    setState('loading');
    try {
      const q = { order: doc.order, frame: doc.frame, sun: true };
      if (state.params.layout !== 'auto') q.layout = doc.layout;
      const sunDoc = await fetchProbe(API, doc.id, q);
      if (generation !== state.generation) return;
      state.sunDoc = sunDoc;
    } catch (e) {
      if (generation === state.generation) fail(e, 'Loading the probe\'s sun');
      return;
    }
  }
  if (!state.sun || !state.doc) return;
  const found = state.sunDoc.sun;
  showMessage(found ? `Sun from the probe: direction (${found.direction.map((v) => v.toFixed(3)).join(', ')}); both views show the residual SH and the sun, the scene with its shadows.`
    : `The probe has no sun: ${state.sunDoc.stats.sun.reason}. The views show the residual, which is the whole probe.`);
  showDocument();
  renderAll();
  updateUrl();
  setState('rendered');
}

function renderAll() {
  drawView();
  drawScene();
  showTimings();
}

// The page's URL follows what it shows: ?probe=ID&order (or &model=auto&max_error=E)&frame
// [&layout]&tonemap&exposure[&sun=1] and the lights that differ from their defaults, a link
// that reopens the same view.
function updateUrl() {
  const q = new URLSearchParams(location.search);
  if (state.doc) {
    q.set('probe', state.doc.id);
    if (state.doc.model) {
      q.delete('order');
      q.set('model', 'auto');
      q.set('max_error', String(state.doc.model.max_error));
    } else {
      q.set('order', String(state.doc.order));
      q.delete('model');
      q.delete('max_error');
    }
    q.set('frame', state.doc.frame);
    if (state.params.layout !== 'auto') q.set('layout', state.params.layout);
    else q.delete('layout');
  }
  q.set('tonemap', state.tonemap);
  q.set('exposure', exposureParam());
  if (state.sun) q.set('sun', '1');
  else q.delete('sun');
  for (const key of LIGHT_KEYS) q.delete(key);
  for (const [key, value] of lightingParams(state.lighting)) q.append(key, value);
  history.replaceState(null, '', `${location.pathname}?${queryString(q)}`);
}

function showDoc(doc, generation) {
  if (generation !== state.generation) return;
  state.doc = doc;
  if (state.exposureAuto) setExposure(autoExposureEv(doc) ?? 0, false);
  $('layout').value = state.params.layout === 'auto' ? 'auto' : doc.layout;
  $('order').value = doc.model ? 'auto' : String(doc.order);
  if (doc.model) $('max-error').value = String(100 * doc.model.max_error);
  $('frame').value = doc.frame;
  // model=auto chooses the sun or not, and "sun from the probe" follows: its answer with the sun
  // is a sun=1 document.
  if (doc.model) {
    state.sun = doc.model.chosen.sun;
    if (state.sun) state.sunDoc = doc;
    $('sun').checked = state.sun;
  }
  showDocument();
  renderAll();
  updateUrl();
  setState('rendered');
  if (state.sun) showSun();
  if (doc.model) showMessage(`${modelSummary(doc)} ${$('message').textContent}`.trim());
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

function setExposure(ev, fromSlider) {
  state.exposure = ev;
  const slider = $('exposure');
  if (!fromSlider) {
    if (ev < Number(slider.min)) slider.min = String(Math.floor(ev));
    if (ev > Number(slider.max)) slider.max = String(Math.ceil(ev));
    slider.value = String(ev);
  }
  const text = `${ev >= 0 ? '+' : ''}${ev.toFixed(ev === Math.round(ev * 10) / 10 ? 1 : 2)} EV`;
  $('exposure-value').textContent = !state.exposureAuto ? text : state.doc ? `${text} (auto)` : 'auto';
}

function redraw() {
  if (!state.doc || !graphicsReady()) return;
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
  state.params = paramsFromControls();
  if (!state.doc) return;
  const q = { ...modelParams(state.params), frame: state.params.frame };
  if (state.params.layout !== 'auto' && state.params.layout !== state.doc.layout) q.layout = state.params.layout;
  openStored(state.doc.id, q);
}

function wireControls() {
  const file = $('file');
  file.addEventListener('change', () => {
    uploadFiles(file.files, showDoc);
    file.value = '';
  });
  const drop = $('drop');
  for (const ev of ['dragenter', 'dragover']) {
    drop.addEventListener(ev, (e) => { e.preventDefault(); drop.classList.add('over'); });
  }
  for (const ev of ['dragleave', 'drop']) drop.addEventListener(ev, () => drop.classList.remove('over'));
  drop.addEventListener('drop', (e) => {
    e.preventDefault();
    uploadFiles(e.dataTransfer.files, showDoc);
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
  $('sun').addEventListener('change', (e) => {
    state.sun = e.target.checked;
    if (state.sun) {
      showSun();
    } else if (state.doc) {
      showMessage('');
      showDocument();
      redraw();
    } else {
      updateUrl();
    }
  });
  for (const id of LIGHT_CONTROL_IDS) $(id).addEventListener('input', onLightControl);
  for (const id of ['order', 'frame', 'layout']) $(id).addEventListener('change', reloadWithParams);
  $('max-error').addEventListener('change', () => { if ($('order').value === 'auto') reloadWithParams(); });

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

  wireOrbit($('scene'));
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
    state.exposureAuto = false;  // an explicit EV wins over the default, auto
  }
  setExposure(state.exposure, false);
  const sun = q.get('sun');
  if (sun !== null) {
    if (sun !== '0' && sun !== '1') throw new Error(`the URL parameter sun=${sun} is not allowed; use 0 or 1`);
    state.sun = sun === '1';
  }
  $('sun').checked = state.sun;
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
  const model = q.get('model');
  if (model !== null && model !== 'auto' && model !== 'fixed') throw new Error(`the URL parameter model=${model} is not allowed; use auto or fixed`);
  if (model === 'auto') {
    const maxError = q.get('max_error');
    if (maxError !== null) {
      const e = Number(maxError);
      if (maxError.trim() === '' || !(e > 0 && e <= 1)) throw new Error(`the URL parameter max_error=${maxError} is not allowed; use a relative irradiance error in (0, 1], e.g. 0.05`);
      $('max-error').value = String(100 * e);
    }
    $('order').value = 'auto';
    delete params.order;
  }
  state.params = paramsFromControls();
  if (model === 'auto') Object.assign(params, modelParams(state.params));
  return { id: q.get('probe'), params };
}

async function main() {
  setState('loading');
  let request;
  try {
    wireControls();
    request = readUrl();
    loadSamples(showDoc);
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
