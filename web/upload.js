// Uploading a probe: the file input, drop zone and sample buttons end here. One file goes as the
// body (application/octet-stream), six faces as multipart fields; an equirect .hdr or .pfm is
// decoded here too, for the scene's background.

import { uploadProbe, ProbeError } from './probe-lighting.js';
import { decodeImage, downsample, looksDecodable } from './hdr-decode.js';
import { saveEnvironment } from './env-store.js';
import { $, API, fail, modelParams, paramsFromControls, pick, setState, showMessage, state } from './page.js';

const FACE_NAMES = ['px', 'nx', 'py', 'ny', 'pz', 'nz'];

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

// Uploads the chosen files (one image, or six faces) with the layout, order and frame controls
// (or `forcedLayout`), shows the progress, decodes the background beside it, and hands the
// document to `show(doc, generation)` unless a newer load started meanwhile.
export async function uploadFiles(fileList, show, { layout: forcedLayout } = {}) {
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
  state.params = paramsFromControls();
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
    const reply = await uploadProbe(API, body, { ...modelParams(state.params), frame: state.params.frame, layout }, {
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
    show(reply.doc, generation);
  } catch (e) {
    if (generation === state.generation) fail(e, 'The upload');
  }
}

// Sample probes (web/probes/index.json, when the server has them): a click fetches the file and
// uploads it like a chosen one.
export async function loadSamples(show) {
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
        await uploadFiles([file], show, { layout: sample.layout && sample.layout !== 'auto' ? sample.layout : undefined });
      } catch (e) {
        fail(e, 'The sample');
      }
    });
    box.appendChild(b);
  }
  box.hidden = false;
}
