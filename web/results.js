// The result panels under the canvases: the coefficients, the matrices, the timings and the
// statistics of the document shown, and its links (JSON, preview.png, the exports).

import { lightingParams } from './lighting-params.js';
import { statsRows } from './stats-rows.js';
import { $, autoExposureEv, exposureParam, queryString, state, sunDocument } from './page.js';

const fmt = (x) => (Number.isFinite(x) ? (Math.abs(x) >= 1e4 || (x !== 0 && Math.abs(x) < 1e-3) ? x.toExponential(3) : x.toFixed(4)) : String(x));

// Y_lm up to a constant, in the document's frame (DESIGN.md's basis).
const BASIS = ['1', 'y', 'z', 'x', 'xy', 'yz', '3z²−1', 'xz', 'x²−y²'];

// The exports of GET /v1/probes/{id}?format= (docs/exports.md), linked for the document shown.
const EXPORT_FORMATS = ['threejs', 'unity', 'gltf', 'glsl', 'filament'];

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

// The panels of state.doc: coefficients, matrices, statistics, the auto-exposure button and
// the links.
export function showDocument() {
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
  const sun = sunDocument();
  $('matrices').value = matricesText(doc, sun);
  $('matrices-what').textContent = sun ? `: what lights the scene, the residual SH and ${sun.sun ? 'the sun' : 'no sun (the probe has none)'}, frame ${doc.frame}`
    : `: the probe's irradiance, frame ${doc.frame}`;
  showStats(sun ? { ...(doc.stats || {}), sun: sun.stats.sun } : doc.stats || {}, sun ? sun.sun : null);
  const auto = $('auto-exposure');
  const ev = autoExposureEv(doc);
  auto.hidden = ev === null;
  if (ev !== null) auto.textContent = `Auto exposure (${ev >= 0 ? '+' : ''}${ev.toFixed(2)} EV)`;
  // model=auto's document links to itself, unless "sun from the probe" shows a sun it did not choose.
  const chosen = doc.model && !(state.sun && !doc.model.chosen.sun);
  const q = chosen ? new URLSearchParams({ model: 'auto', max_error: String(doc.model.max_error), frame: doc.frame })
    : new URLSearchParams({ order: String(doc.order), frame: doc.frame });
  if (state.sun && !chosen) q.set('sun', '1');
  $('json-link').href = `v1/probes/${doc.id}?${q}`;
  $('export-links').replaceChildren(...EXPORT_FORMATS.flatMap((format, i) => {
    const a = document.createElement('a');
    a.textContent = format;
    a.href = `v1/probes/${doc.id}?${new URLSearchParams([...q, ['format', format]])}`;
    return i ? [' · ', a] : [a];
  }));
  $('preview-link').href = previewHref();
}

const literal = (v) => v.map((x) => x.toPrecision(7)).join(', ');

// The Matrices panel's text (what Copy copies): the matrices that light the scene, as
// Float32Array literals in the document's frame; with "sun from the probe" (its sun=1 document
// `sun`) the residual's matrices and the sun as a directional light.
export function matricesText(doc, sun) {
  const m = sun ? sun.residual.matrices : doc.matrices;
  const lines = ['r', 'g', 'b'].map((c) => `const M${c} = new Float32Array([${literal(m[c])}]);`);
  if (!sun) return lines.join('\n');
  const header = sun.sun
    ? `// sun=1, frame ${doc.frame}: E(n) = n^T M n (the residual SH) + sunIrradiance max(dot(n, sunDirection), 0)`
    : `// sun=1, frame ${doc.frame}: the probe has no sun (${sun.stats.sun.reason}); the residual SH is the whole probe`;
  const sunLines = sun.sun ? [`const sunDirection = [${literal(sun.sun.direction)}];  // unit, toward the sun`,
    `const sunIrradiance = [${literal(sun.sun.irradiance)}];  // on a surface facing the sun`] : [];
  return [header, ...lines, ...sunLines].join('\n');
}

// The Statistics panel: a labelled row per figure (stats-rows.js), a heading row per block.
function showStats(stats, sun) {
  const body = $('stats').querySelector('tbody');
  body.replaceChildren();
  let inBlock = false;
  for (const r of statsRows(stats, sun)) {
    const row = document.createElement('tr');
    if (r.heading) {
      inBlock = true;
      row.className = 'group';
      const th = document.createElement('th');
      th.colSpan = 2;
      th.scope = 'rowgroup';
      th.textContent = r.label;
      if (r.title) th.title = r.title;
      row.appendChild(th);
    } else {
      cell(row, r.label, inBlock ? 'label sub' : 'label');
      cell(row, r.value, 'num');
      if (r.title) row.title = r.title;
    }
    body.appendChild(row);
  }
}

// The server's preview of what #view shows (with the background), for the link: frame threejs,
// the views' own (frames.js), and sun=1 while "sun from the probe" is on.
export function previewHref() {
  const doc = state.doc;
  const pq = new URLSearchParams({ size: '512', exposure: exposureParam(), tonemap: state.tonemap, background: '1', order: String(doc.order), frame: 'threejs' });
  if (state.sun) pq.set('sun', '1');
  for (const [key, value] of lightingParams(state.lighting)) pq.set(key, value);
  return `v1/probes/${doc.id}/preview.png?${queryString(pq)}`;
}

// The server's timings_ms and the page's own, in ms.
export function showTimings() {
  const body = $('timings').querySelector('tbody');
  body.replaceChildren();
  const rows = [];
  for (const [key, value] of Object.entries((state.doc && state.doc.timings_ms) || {}))
    rows.push([`${key} (server)`, value]);
  for (const [key, value] of Object.entries(state.timings)) rows.push([key, value]);
  for (const [key, value] of rows) {
    const row = document.createElement('tr');
    cell(row, key);
    cell(row, typeof value === 'number' ? `${value.toFixed(value < 10 ? 2 : 1)} ms` : String(value), 'num');
    body.appendChild(row);
  }
}
