// The decoded background of the last few uploads, kept in this browser's IndexedDB (at most
// 1024 x 512), so that ?probe=ID opened here later shows the image, not the SH radiance.
// Failures (no IndexedDB, private mode, quota) only lose the picture.

import { downsample } from './hdr-decode.js';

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

// Keeps `env` ({ id, original, image }) at most 1024 x 512, and only the newest ENV_KEEP.
export async function saveEnvironment(env) {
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

// The kept background of probe `id` ({ id, original, image, kept: true }), or null.
export async function loadEnvironment(id) {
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
