// The document's `stats` (DESIGN.md; document/src/document.cpp) as labelled rows for the
// Statistics panel: vectors as short tuples, nested blocks (irradiance_error, window, sun)
// as a heading row and one row per figure, relative errors in percent with what they are
// relative to. A key this table does not know is shown the same generic way, so no value ever
// reads as raw JSON. No DOM here: Node.js imports this module too.
//
// statsRows(stats, sun?) -> [{ label, value, title?, heading? }]: a heading row has no value; the
// rows after it, up to the next heading, belong to it. `sun` is the document's `sun` block
// (sun=1): its direction and colour head the `stats.sun` block.

// Four significant digits, no trailing zeros: 0.4286, 3.719, 12.57, 7.068e-16.
export function short(x) {
  if (typeof x !== 'number') return String(x);
  if (!Number.isFinite(x)) return String(x);
  if (Number.isInteger(x) && Math.abs(x) < 1e6) return String(x);
  return String(Number(x.toPrecision(4)));
}

// A relative figure (0.0191) in percent with three significant digits: "1.91 %".
export function percent(x) {
  return Number.isFinite(x) ? `${Number((100 * x).toPrecision(3))} %` : String(x);
}

export const tuple = (v) => `(${v.map(short).join(', ')})`;

const words = (key) => key.replace(/_/g, ' ');

// Any value, for a key without its own row: numbers short, number arrays as tuples, nested
// objects flattened to "key value" pairs.
function generic(value) {
  if (value === null || value === undefined) return '—';
  if (typeof value === 'number') return short(value);
  if (Array.isArray(value)) return value.every((v) => typeof v === 'number') ? tuple(value) : value.map(generic).join('; ');
  if (typeof value === 'object') return Object.entries(value).map(([k, v]) => `${words(k)} ${generic(v)}`).join(', ');
  return String(value);
}

// The document carries orders 1 and 2 (order=1|2); the error model also gives order 0 (the
// constant alone) and orders 3 and 4, an estimate of what more coefficients would give.
function orderLabel(order) {
  const count = (order + 1) ** 2;
  if (order === 1 || order === 2) return { label: `order ${order}` };
  if (order === 0) return { label: 'order 0 (the constant alone)', title: 'the error of L00 alone: 1 coefficient' };
  return { label: `order ${order} (estimate, ${count} coefficients)`,
    title: `an estimate of what ${count} coefficients would give; the server answers order 1 or 2 (9 coefficients at most)` };
}

function irradianceErrorRows(e) {
  const rows = [{ heading: true, label: 'SH irradiance error (% of the mean E)', title: `of luminance, relative to the ${e.relative_to || 'mean brute-force irradiance'}` }];
  const byOrder = Array.isArray(e.by_order) ? e.by_order
    : [1, 2].filter((o) => e[`order_${o}`]).map((o) => ({ order: o, ...e[`order_${o}`] }));
  for (const o of byOrder) rows.push({ ...orderLabel(o.order), value: `mean ${percent(o.mean)}, max ${percent(o.max)}` });
  if (e.normals !== undefined) rows.push({ label: 'normals', value: String(e.normals) });
  if (e.reference !== undefined) rows.push({ label: 'reference', value: `${String(e.reference).replace('x', ' × ')} texels`, title: 'the brute-force sum runs over a copy of this size' });
  if (Number.isFinite(e.ms)) rows.push({ label: 'computed in', value: `${short(e.ms)} ms` });
  const known = new Set(['by_order', 'order_1', 'order_2', 'normals', 'reference', 'relative_to', 'ms']);
  for (const [k, v] of Object.entries(e)) if (!known.has(k)) rows.push({ label: words(k), value: generic(v) });
  return rows;
}

function windowRows(w) {
  const rows = [{ heading: true, label: `Window: ${w.name ?? '—'}`, title: 'the SH window (window=none|hann|lanczos|dering)' }];
  if (w.strength !== undefined) rows.push({ label: 'strength', value: short(w.strength) });
  if (Array.isArray(w.factors)) rows.push({ label: 'factor by band l', value: tuple(w.factors), title: 'the factor of each band l = 0, 1, ...' });
  if (w.min_irradiance_before !== undefined || w.min_irradiance_after !== undefined)
    rows.push({ label: 'least E(n)', value: `${short(w.min_irradiance_before)} before, ${short(w.min_irradiance_after)} after`, title: 'the least irradiance over the sphere before and after the window' });
  const known = new Set(['name', 'strength', 'factors', 'min_irradiance_before', 'min_irradiance_after']);
  for (const [k, v] of Object.entries(w)) if (!known.has(k)) rows.push({ label: words(k), value: generic(v) });
  return rows;
}

// The sun of sun=1: the extracted light (the document's `sun`: direction, colour = irradiance
// over its largest channel) and the extraction's figures (`stats.sun`), errors of both models.
function sunRows(s, sun) {
  const rows = [{ heading: true, label: `Sun: ${s.found ? 'found' : 'none'}`, title: 'sun=1: the probe\'s sun as a directional light, the rest as residual SH' }];
  if (sun) {
    const top = Math.max(...sun.irradiance);
    rows.push({ label: 'direction', value: tuple(sun.direction), title: 'unit vector toward the sun, in the document\'s frame' });
    rows.push({ label: 'colour (r, g, b)', value: tuple(sun.irradiance.map((v) => (top > 0 ? v / top : 0))), title: 'the irradiance over its largest channel' });
    rows.push({ label: 'irradiance (r, g, b)', value: tuple(sun.irradiance), title: 'on a surface facing the sun' });
    if (sun.angular_radius_deg !== undefined) rows.push({ label: 'angular radius', value: `${short(sun.angular_radius_deg)}°` });
    if (sun.solid_angle !== undefined) rows.push({ label: 'solid angle', value: `${short(sun.solid_angle)} sr` });
    if (sun.texels !== undefined) rows.push({ label: 'texels', value: String(sun.texels) });
  }
  if (s.reason) rows.push({ label: 'reason', value: String(s.reason) });
  const e = s.errors || {};
  for (const [key, label] of [['sh_only', 'error, SH only'], ['sun_plus_residual', 'error, sun + residual']]) {
    if (e[key] && typeof e[key] === 'object') rows.push({ label, value: `mean ${percent(e[key].mean)}, max ${percent(e[key].max)}`, title: `of luminance, relative to the ${e.relative_to || 'mean brute-force irradiance'}` });
  }
  if (e.normals !== undefined) rows.push({ label: 'normals', value: String(e.normals) });
  for (const k of ['peak_luminance', 'median_luminance', 'threshold']) if (s[k] !== undefined) rows.push({ label: words(k), value: short(s[k]) });
  for (const [k, v] of Object.entries(s.criteria || {})) rows.push({ label: words(k), value: generic(v), title: 'detection criterion' });
  const known = new Set(['found', 'reason', 'errors', 'peak_luminance', 'median_luminance', 'threshold', 'criteria']);
  for (const [k, v] of Object.entries(s)) if (!known.has(k)) rows.push({ label: words(k), value: generic(v) });
  return rows;
}

// The top-level figures, in this order; then the blocks; then any key not named here.
const FLAT = [
  ['min', 'min (r, g, b)', (v) => tuple(v), 'the least radiance of each channel'],
  ['mean', 'mean (r, g, b)', (v) => tuple(v), 'the solid-angle weighted mean radiance'],
  ['max', 'max (r, g, b)', (v) => tuple(v), 'the largest radiance of each channel'],
  ['peak_luminance', 'peak luminance', short],
  ['peak_direction', 'peak direction', (v) => tuple(v), 'unit vector toward the brightest texel, in the document\'s frame'],
  ['dominant_direction', 'dominant direction', (v) => tuple(v), 'unit vector from the l = 1 band of luminance, in the document\'s frame'],
  ['negative_pixels', 'negative pixels', String],
  ['nonfinite_pixels', 'non-finite pixels', String],
  ['solid_angle_sum', 'solid angle sum', (v) => `${short(v)} sr`, '4π = 12.57 sr over the whole sphere'],
  ['solid_angle_error', 'solid angle error', (v) => `${short(v)} of 4π`, '|sum − 4π| / 4π'],
];
const BLOCKS = { irradiance_error: irradianceErrorRows, window: windowRows, sun: sunRows };

export function statsRows(stats, sun = null) {
  const rows = [];
  const done = new Set();
  for (const [key, label, format, title] of FLAT) {
    if (!(key in stats)) continue;
    done.add(key);
    const v = stats[key];
    const ok = Array.isArray(v) ? v.every((x) => typeof x === 'number') : typeof v === 'number';
    rows.push({ label, value: ok ? format(v) : generic(v), ...(title ? { title } : {}) });
  }
  const rest = Object.keys(stats).filter((k) => !done.has(k) && !(k in BLOCKS));
  for (const key of rest) rows.push({ label: words(key), value: generic(stats[key]) });
  for (const [key, block] of Object.entries(BLOCKS)) {
    const v = stats[key];
    if (v && typeof v === 'object' && !Array.isArray(v)) rows.push(...block(v, sun));
    else if (v !== undefined) rows.push({ label: words(key), value: generic(v) });
  }
  return rows;
}
