// The page's shared state (one object: the document shown, the controls' values, the newest
// load), its data-state, its message line, and the small things derived from the state that
// several modules need.

import { ProbeError } from './probe-lighting.js';
import { defaultLighting } from './lighting-params.js';

export const $ = (id) => document.getElementById(id);
export const API = '';  // the page's own origin (relative URLs, so a path prefix in front works too)

export const state = {
  doc: null,
  params: { layout: 'auto', order: '2', frame: 'threejs', maxError: 0.05 },  // order 'auto': model=auto
  exposure: 0,
  exposureAuto: true,   // exposure=auto (the default, as preview.png's): follow the document's suggestion
  tonemap: 'none',
  occlusion: true,
  sun: false,         // #scene's "sun from the probe" (sun=1)
  sunDoc: null,       // the sun=1 document of the probe shown, fetched when the toggle is on
  lighting: defaultLighting(),  // the preview's lights, as PreviewLighting in C++
  lightError: false,  // a light control holds a value the server would refuse
  environment: null,  // { id, image } decoded in the browser, threejs convention
  camera: { yaw: 0.35, pitch: 0.3, distance: 4.4 },
  generation: 0,      // the newest load; older ones' results are dropped
  timings: {},        // the page's own, ms
};

export function setState(s) {
  document.body.dataset.state = s;
}

export function showMessage(text, kind = 'info') {
  const box = $('message');
  box.textContent = text;
  box.className = text ? kind : '';
}

// What to try after an error answer, by its code first, then its status; a hint never repeats
// what the server's message already says (a 415 whose message lists the formats it expected
// only says to pick one of them).
function hintFor(error) {
  const byCode = {
    corrupt_image: 'The file is damaged or cut short: export or download it again.',
  };
  const byStatus = {
    400: 'Check the layout, order, max error and frame choices.',
    404: 'The server does not know this probe (its cache may have been cleared): upload the file again.',
    413: 'The file is too large for this server: use a smaller image (for example a 1k or 2k version).',
    415: /expected/.test(error.message) ? 'Choose a file in one of those formats.'
      : 'The server cannot decode this file: upload an HDR image (Radiance .hdr, OpenEXR, PFM, PNG, ...).',
    422: 'The image decoded but cannot be used: check its layout (2:1 equirect, 1:1 angular or mirror ball, 4:3 cross, 6:1 strip) and that it has no NaN or infinite pixels.',
    429: 'The server is busy: try again in a moment.',
    503: 'The server cannot do this now: try again later.',
  };
  return byCode[error.code] || byStatus[error.status] || '';
}

// A message a person can act on: the server's own words, what the status means, what to try.
export function describeError(error, what) {
  if (!(error instanceof ProbeError)) return `${what} failed: ${error && error.message ? error.message : error}`;
  const status = error.status ? ` (HTTP ${error.status}${error.code ? `, ${error.code}` : ''})` : '';
  const hint = hintFor(error) ? ` ${hintFor(error)}` : '';
  const text = error.message.replace(/[.\s]+$/, '');
  return `${what} failed${status}: ${text}.${hint}`;
}

export function fail(error, what) {
  console.error(error);
  showMessage(describeError(error, what), 'error');
  $('progress-box').hidden = true;
  setState('error');
}

// Commas stay commas (light=2,2,2), as a person would type them.
// The layout, order, frame and max error controls (#max-error is in percent).
export function paramsFromControls() {
  return { layout: $('layout').value, order: $('order').value, frame: $('frame').value, maxError: Number($('max-error').value) / 100 };
}

// The model part of a request: order=N, or for the Order selector's "smallest model within
// the max error" model=auto&max_error=E (the server then chooses order and sun).
export function modelParams(params) {
  return params.order === 'auto' ? { model: 'auto', maxError: params.maxError } : { order: params.order };
}

// The document's model=auto choice in words, or '' without one.
export function modelSummary(doc) {
  const m = doc && doc.model;
  if (!m) return '';
  const name = (c) => `order ${c.order}${c.sun ? ' + sun' : ''}`;
  const pct = (e) => `${(100 * e).toFixed(1)}%`;
  const all = m.candidates.map((c) => `${name(c)} ${c.available ? pct(c.irradiance_error) : 'none (no dominant light)'}`).join(', ');
  return m.met
    ? `Smallest model within ${pct(m.max_error)}: ${name(m.chosen)} (irradiance error ${pct(m.chosen.irradiance_error)}; ${all}).`
    : `No model within ${pct(m.max_error)}: the most accurate, ${name(m.chosen)} (irradiance error ${pct(m.chosen.irradiance_error)}; ${all}).`;
}

export function queryString(q) {
  return q.toString().replace(/%2C/gi, ',');
}

// The EV of exposure=auto for `doc`: as the server's preview, exposure.ev less the
// normalisation already applied to the matrices; null when the document has none.
export function autoExposureEv(doc) {
  const e = doc && doc.exposure;
  if (!e || !Number.isFinite(e.ev)) return null;
  const scale = Number.isFinite(e.normalization_scale) && e.normalization_scale > 0 ? e.normalization_scale : 1;
  return e.ev - Math.log2(scale);
}

export function exposureParam() {
  return state.exposureAuto ? 'auto' : String(Math.round(state.exposure * 1000) / 1000);
}

// The sun=1 document while "sun from the probe" is on and it belongs to the probe, order and
// frame shown (its `residual` and `sun` light the views); null otherwise.
export function sunDocument() {
  const doc = state.doc, s = state.sunDoc;
  if (!state.sun || !doc || !s || s.id !== doc.id || s.order !== doc.order || s.frame !== doc.frame || !s.residual) return null;
  return s;
}

export function pick(obj, ...keys) {
  const out = {};
  for (const k of keys) if (k in obj) out[k] = obj[k];
  return out;
}

