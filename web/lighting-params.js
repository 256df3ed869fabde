// The preview's lights: the URL parameters of preview.png, parsed and checked as
// render/src/probe_preview.cpp (applyParameter) does, with the defaults of
// render/include/probe/render/preview.h (PreviewLighting, PointLight), so that #view equals
// preview.png with the same parameters. No DOM and no WebGL here: Node.js imports this module
// too (tests/web/page_test.mjs runs the cases of tests/preview_light_params.json through it).

export const LIGHT_KEYS = ['light', 'intensity', 'specular', 'hardness', 'ambient', 'env_strength'];
const MAX_LIGHT_VALUE = 1e9;     // intensity, specular, ambient, env_strength
const MAX_LIGHT_DISTANCE = 1e3;  // each coordinate of the light's position
const MIN_HARDNESS = 1, MAX_HARDNESS = 1e4;

export function defaultLighting() {
  return { pointLight: false, position: [0, 0, 3], intensity: [1, 1, 1], specular: [0.5, 0.5, 0.5], hardness: 32,
    ambient: [0, 0, 0], envStrength: 1 };
}

// On unless the light is off, ambient is 0 and env_strength 1 (PreviewLighting::on): off, the
// shader takes the plain path, bit for bit the preview without lights.
export function lightingOn(l) {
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

export class LightParameterError extends Error {
  constructor(key, value, allowed) {
    super(`bad value '${value}' for ${key}: expected ${allowed}`);  // the server's words
    Object.assign(this, { key, value, allowed });
  }
}

// One key=value into `l` (a copy is the caller's business); throws LightParameterError.
export function applyLightParameter(key, value, l) {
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
export function lightingFromQuery(q) {
  const l = defaultLighting();
  for (const [key, value] of q) if (LIGHT_KEYS.includes(key)) applyLightParameter(key, value, l);
  return l;
}

const sameVector = (a, b) => a.every((v, i) => v === b[i]);
export const formatLightVector = (v) => (v[0] === v[1] && v[1] === v[2] ? String(v[0]) : v.map(String).join(','));

// The query pairs of `l` that differ from the defaults ([] while off): the same image from
// preview.png. intensity, specular and hardness are read only with the light on.
export function lightingParams(l) {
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

