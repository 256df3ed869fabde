// probe-lighting.js: light your own WebGL2 or three.js scene with a probe from probe-server.
//
// The server answers a probe document whose `matrices` hold, per colour channel, the 4x4
// matrix M of Ramamoorthi and Hanrahan (2001) with E(n) = n^T M n, n = (x, y, z, 1): the
// irradiance arriving at a surface with unit normal n. A white Lambertian surface reflects
// radiance E(n)/pi; one of albedo a reflects a E(n)/pi. The matrices are column-major, ready for
// gl.uniformMatrix4fv(location, false, m) or three.js's Matrix4.fromArray(m). Normals are in the
// document's `frame`: `threejs` (the default: right-handed, +Y up, as three.js's world and its
// equirect backgrounds) or `paper` (the paper's frame: threejs with x negated).
//
// GLSL_IRRADIANCE declares the three `uniform mat4` and `vec3 probeIrradiance(vec3 n)`; it has
// no #version line, so it goes after your own (plain WebGL2) or into a three.js ShaderMaterial,
// which writes the #version and its defines itself. Its uniforms are set either way:
//
//   plain WebGL2:  setIrradianceUniforms(gl, program, doc);   // binds `program`, sets uMr, uMg, uMb
//   three.js:      new THREE.ShaderMaterial({ glslVersion: THREE.GLSL3,
//                    uniforms: irradianceUniforms(doc, { Matrix4: THREE.Matrix4 }), ... });
//
// The colour written is linear radiance: apply your exposure, tone map and sRGB encoding (or
// render into an sRGB target) as for any other light. web/README.md shows both in full.

// The uniforms' names of GLSL_IRRADIANCE.
const DEFAULT_NAMES = Object.freeze({ r: 'uMr', g: 'uMg', b: 'uMb' });

/** An error of the probe service, or of the network on the way to it. */
export class ProbeError extends Error {
  /**
   * @param {string} message  what went wrong, for a person (the server's message when it sent one)
   * @param {{status?: number, code?: string}} [details]  HTTP status (0: no answer) and error code
   */
  constructor(message, { status = 0, code = '' } = {}) {
    super(message);
    this.name = 'ProbeError';
    this.status = status;
    this.code = code;
  }
}

/**
 * The GLSL ES 3.00 snippet for a fragment (or vertex) shader with other uniform names.
 * @param {{r: string, g: string, b: string}} [names]
 * @returns {string} three `uniform mat4` declarations and `vec3 probeIrradiance(vec3 n)`
 */
export function glslIrradiance(names = DEFAULT_NAMES) {
  return `// Irradiance of a probe (Ramamoorthi and Hanrahan 2001): E(n) = n^T M n, n = (x, y, z, 1),
// per channel; n is a unit normal in the probe document's frame. Set the matrices with
// setIrradianceUniforms(gl, program, doc) (WebGL2) or irradianceUniforms(doc) (three.js).
// A Lambertian surface of albedo a reflects a E(n)/pi.
uniform mat4 ${names.r};
uniform mat4 ${names.g};
uniform mat4 ${names.b};
vec3 probeIrradiance(vec3 n) {
    vec4 v = vec4(n, 1.0);
    return vec3(dot(v, ${names.r} * v), dot(v, ${names.g} * v), dot(v, ${names.b} * v));
}
`;
}

/**
 * The snippet to paste into a GLSL ES 3.00 shader, after its #version line (a three.js
 * ShaderMaterial writes that line itself): uniforms uMr, uMg, uMb and probeIrradiance(n).
 */
export const GLSL_IRRADIANCE = glslIrradiance();

function joinUrl(baseUrl, path) {
  const base = baseUrl === undefined || baseUrl === null ? '' : String(baseUrl);
  if (base === '') return path;
  return base.replace(/\/+$/, '') + '/' + path.replace(/^\/+/, '');
}

/**
 * The message of an error answer of the server ({"error": {"code", "message"}}), or a generic
 * one with the status when the body is not such JSON.
 * @param {number} status
 * @param {string} bodyText
 * @returns {ProbeError}
 */
export function errorFromResponse(status, bodyText) {
  let code = '';
  let message = '';
  try {
    const body = JSON.parse(bodyText);
    if (body && body.error) {
      code = String(body.error.code || '');
      message = String(body.error.message || '');
    }
  } catch (_) {
    // not JSON: fall through
  }
  if (!message) {
    const text = (bodyText || '').trim().slice(0, 200);
    message = `the server answered HTTP ${status}` + (text ? `: ${text}` : '');
  }
  return new ProbeError(message, { status, code });
}

/**
 * Checks that `doc` has the matrices this module needs; throws ProbeError otherwise.
 * @param {object} doc
 */
export function checkDocument(doc) {
  const m = doc && doc.matrices;
  for (const c of ['r', 'g', 'b']) {
    if (!m || !Array.isArray(m[c]) || m[c].length !== 16 || !m[c].every(Number.isFinite))
      throw new ProbeError(`the probe document has no usable matrices.${c} (16 finite numbers)`);
  }
  return doc;
}

/**
 * GET /v1/probes/{id}: the probe document of a stored probe.
 * @param {string} baseUrl  the server, e.g. 'http://127.0.0.1:8080'; '' for the page's own origin
 * @param {string} id  64 hex digits (the SHA-256 of the image file)
 * @param {{frame?: 'threejs'|'paper', order?: 1|2, layout?: string, sun?: boolean, model?: 'fixed'|'auto', maxError?: number, signal?: AbortSignal}} [options]
 *        query parameters (left out: the ones the probe was uploaded with); sun: true asks for
 *        sun=1 (the document's `sun`, `residual` and `stats.sun`); model: 'auto' with maxError E
 *        asks for model=auto&max_error=E, the smallest of order 1, order 2 and order 2 + sun
 *        within E (the document's `model`; give no order or sun with it)
 * @returns {Promise<object>} the probe document (id, layout, order, frame, coefficients,
 *          irradiance, matrices {r, g, b}, stats, timings_ms)
 * @throws {ProbeError} with the server's message (status 404 for an unknown id)
 */
// model=auto&max_error=E, or model=fixed, into a query.
function setModel(query, model, maxError) {
  if (model === undefined || model === null || model === '') return;
  query.set('model', String(model));
  if (model === 'auto' && maxError !== undefined && maxError !== null) query.set('max_error', String(maxError));
}

export async function fetchProbe(baseUrl, id, { frame, order, layout, sun, model, maxError, signal } = {}) {
  const query = new URLSearchParams();
  if (frame !== undefined && frame !== null && frame !== '') query.set('frame', String(frame));
  if (order !== undefined && order !== null && order !== '') query.set('order', String(order));
  if (layout !== undefined && layout !== null && layout !== '') query.set('layout', String(layout));
  if (sun) query.set('sun', '1');
  setModel(query, model, maxError);
  const qs = query.toString();
  const url = joinUrl(baseUrl, `v1/probes/${encodeURIComponent(id)}`) + (qs ? `?${qs}` : '');
  let response;
  try {
    response = await fetch(url, { signal, headers: { Accept: 'application/json' } });
  } catch (e) {
    if (e && e.name === 'AbortError') throw e;
    throw new ProbeError(`cannot reach the probe server (${e && e.message ? e.message : e})`);
  }
  const text = await response.text();
  if (!response.ok) throw errorFromResponse(response.status, text);
  let doc;
  try {
    doc = JSON.parse(text);
  } catch (_) {
    throw new ProbeError('the server answered something that is not JSON', { status: response.status });
  }
  return checkDocument(doc);
}

/**
 * Binds `program` (gl.useProgram) and sets its three irradiance matrices from `doc`.
 * @param {WebGL2RenderingContext} gl
 * @param {WebGLProgram} program  a linked program that uses the three uniforms
 * @param {object} doc  a probe document (or anything with matrices {r, g, b})
 * @param {{r: string, g: string, b: string}} [names]  the uniforms' names
 * @throws {Error} when the program has no active uniform of one of the names
 */
export function setIrradianceUniforms(gl, program, doc, names = DEFAULT_NAMES) {
  checkDocument(doc);
  gl.useProgram(program);
  for (const c of ['r', 'g', 'b']) {
    const location = gl.getUniformLocation(program, names[c]);
    if (location === null)
      throw new Error(`the program has no active uniform mat4 ${names[c]} (is it used by the shader?)`);
    gl.uniformMatrix4fv(location, false, new Float32Array(doc.matrices[c]));
  }
}

/**
 * The three irradiance matrices of `doc` as three.js uniform objects, for a ShaderMaterial's
 * `uniforms`: { uMr: { value }, uMg: { value }, uMb: { value } }.
 * @param {object} doc  a probe document (or anything with matrices {r, g, b}; for sun=1 the
 *        residual: { matrices: doc.residual.matrices })
 * @param {{names?: {r: string, g: string, b: string}, Matrix4?: Function}} [options]
 *        names: the uniforms' names (as glslIrradiance(names)); Matrix4: three.js's THREE.Matrix4,
 *        so that each value is `new Matrix4().fromArray(m)`; without it each value is a
 *        column-major Float32Array(16), which three.js's uniforms accept too
 * @returns {Object<string, {value: object}>}
 */
export function irradianceUniforms(doc, { names = DEFAULT_NAMES, Matrix4 } = {}) {
  checkDocument(doc);
  const uniforms = {};
  for (const c of ['r', 'g', 'b']) {
    const m = doc.matrices[c];
    uniforms[names[c]] = { value: Matrix4 ? new Matrix4().fromArray(m) : new Float32Array(m) };
  }
  return uniforms;
}

/**
 * Puts the matrices of another document into uniform objects made by irradianceUniforms (in
 * place: a material that holds them draws the new probe at its next render).
 * @param {Object<string, {value: object}>} uniforms  e.g. material.uniforms
 * @param {object} doc  a probe document
 * @param {{r: string, g: string, b: string}} [names]
 * @throws {Error} when `uniforms` lacks one of the names
 */
export function updateIrradianceUniforms(uniforms, doc, names = DEFAULT_NAMES) {
  checkDocument(doc);
  for (const c of ['r', 'g', 'b']) {
    const u = uniforms && uniforms[names[c]];
    if (!u || !u.value) throw new Error(`the uniforms have no ${names[c]} (made by irradianceUniforms?)`);
    const m = doc.matrices[c];
    if (typeof u.value.fromArray === 'function') u.value.fromArray(m);
    else u.value.set(m);
  }
}

/**
 * E(n) on the CPU, the same as the shader: n^T M n per channel.
 * @param {object} doc  a probe document
 * @param {number[]} n  a unit normal [x, y, z] in the document's frame
 * @returns {number[]} [r, g, b] irradiance
 */
export function evaluateIrradiance(doc, n) {
  const v = [n[0], n[1], n[2], 1];
  return ['r', 'g', 'b'].map((c) => {
    const m = doc.matrices[c];
    let e = 0;
    for (let col = 0; col < 4; ++col)
      for (let row = 0; row < 4; ++row) e += v[row] * m[col * 4 + row] * v[col];
    return e;
  });
}

/**
 * POST /v1/probes with upload progress (XMLHttpRequest).
 * @param {string} baseUrl  '' for the page's own origin
 * @param {Blob|File|FormData} body  one image file (sent as application/octet-stream), or a
 *        FormData with fields px nx py ny pz nz (layout=faces)
 * @param {{layout?: string, order?: number|string, frame?: string, model?: 'fixed'|'auto', maxError?: number}} [params]
 *        model 'auto' with maxError E: model=auto&max_error=E (give no order with it)
 * @param {{onProgress?: (sent: number, total: number) => void}} [options]
 * @returns {Promise<{doc: object, status: number, created: boolean, location: string|null, cache: string|null}>}
 *          status 201 (created) or 200 (already stored); cache: where the server found the
 *          result (its X-Probe-Cache header, e.g. computed, memory, disk), when it says
 * @throws {ProbeError} with the server's message
 */
export function uploadProbe(baseUrl, body, params = {}, { onProgress } = {}) {
  const query = new URLSearchParams();
  for (const key of ['layout', 'order', 'frame']) {
    const value = params[key];
    if (value !== undefined && value !== null && value !== '') query.set(key, String(value));
  }
  setModel(query, params.model, params.maxError);
  const qs = query.toString();
  const url = joinUrl(baseUrl, 'v1/probes') + (qs ? `?${qs}` : '');
  return new Promise((resolve, reject) => {
    const xhr = new XMLHttpRequest();
    xhr.open('POST', url);
    xhr.setRequestHeader('Accept', 'application/json');
    if (!(body instanceof FormData)) xhr.setRequestHeader('Content-Type', 'application/octet-stream');
    if (onProgress) {
      xhr.upload.onprogress = (e) => onProgress(e.loaded, e.lengthComputable ? e.total : 0);
      xhr.upload.onload = () => onProgress(1, 1);
    }
    xhr.onerror = () => reject(new ProbeError('the upload failed: the server could not be reached or closed the connection'));
    xhr.onabort = () => reject(new ProbeError('the upload was cancelled'));
    xhr.onload = () => {
      const text = xhr.responseText;
      if (xhr.status < 200 || xhr.status >= 300) {
        reject(errorFromResponse(xhr.status, text));
        return;
      }
      try {
        const doc = checkDocument(JSON.parse(text));
        resolve({ doc, status: xhr.status, created: xhr.status === 201, location: xhr.getResponseHeader('Location'),
          cache: xhr.getResponseHeader('X-Probe-Cache') });
      } catch (e) {
        reject(e instanceof ProbeError ? e : new ProbeError('the server answered something that is not a probe document', { status: xhr.status }));
      }
    };
    xhr.send(body);
  });
}
