// The two canvases: #view, the server's preview drawn with the shared shaders, and #scene, a
// small ray-cast scene lit by the same matrices and lights, with its orbit camera.

import { setIrradianceUniforms } from './probe-lighting.js';
import { assembleShader, context, emptyTexture, fetchText, fitCanvas, link } from './gl.js';
import { lightingOn } from './lighting-params.js';
import { toViewFrame } from './frames.js';
import { $, fail, state, sunDocument } from './page.js';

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

const gfx = { view: null, scene: null };  // each: canvas, gl, vao, prog, environment texture

// Whether setUpGraphics has compiled both programs.
export function graphicsReady() {
  return gfx.view !== null;
}

// Fetches the shaders from /shaders/ and builds the programs of both canvases.
export async function setUpGraphics() {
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

// What lights both views, in their own frame (threejs, frames.js): the document's matrices, or
// while "sun from the probe" has its sun=1 document the residual's matrices and the sun (none
// when the probe has no sun: the residual is then the whole probe); and the document's
// coefficients, for the scene's SH background.
function viewLighting() {
  const doc = state.doc, s = sunDocument();
  const sun = s && s.sun;
  return {
    ...toViewFrame(doc.frame, {
      matrices: s ? s.residual.matrices : doc.matrices,
      coefficients: doc.coefficients,
      sunDirection: sun ? sun.direction : null,
    }),
    sunIrradiance: sun ? sun.irradiance : null,
  };
}

// uSun and the sun's direction and irradiance of preview.frag and scene.frag.
function setSunUniforms(gl, u, lighting) {
  gl.uniform1i(u.uSun, lighting.sunDirection ? 1 : 0);
  if (lighting.sunDirection) {
    gl.uniform3fv(u.uSunDirection, lighting.sunDirection);
    gl.uniform3fv(u.uSunIrradiance, lighting.sunIrradiance);
  }
}

// #view: fullscreen.vert + preview.frag without background, so every sphere pixel is
// sRGB(tonemap(2^EV E(n)/pi)) (with the lights on, their sum; with the sun, the residual's
// E(n) plus the sun's) and outside is transparent: preview.png with the same parameters.
export function drawView() {
  const { gl, canvas, prog, vao, environment } = gfx.view;
  fitCanvas(canvas, true);
  const t0 = performance.now();
  gl.viewport(0, 0, canvas.width, canvas.height);
  gl.clearColor(0, 0, 0, 0);
  gl.clear(gl.COLOR_BUFFER_BIT);
  const lighting = viewLighting();
  setIrradianceUniforms(gl, prog.program, lighting);
  const u = prog.uniforms;
  setSunUniforms(gl, u, lighting);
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

// The scene's background texture: the decoded upload when it belongs to the document shown and
// is an equirect, else the SH radiance (uEnvironmentSource 1). Returns whether the image is used.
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

// #scene: fullscreen.vert + scene.frag, the ray-cast scene lit by the same matrices and lights
// (with the sun toggle, the residual's matrices and the sun as a directional light), in the
// views' frame.
export function drawScene() {
  const sc = gfx.scene;
  const { gl, canvas, prog, vao } = sc;
  fitCanvas(canvas, false);
  const t0 = performance.now();
  const useImage = uploadEnvironment();
  gl.viewport(0, 0, canvas.width, canvas.height);
  const lighting = viewLighting();
  setIrradianceUniforms(gl, prog.program, lighting);
  const u = prog.uniforms;
  setSunUniforms(gl, u, lighting);
  gl.uniform1f(u.uExposureEv, state.exposure);
  gl.uniform1i(u.uTonemap, state.tonemap === 'aces' ? 1 : 0);
  gl.uniform1i(u.uEnvironmentSource, useImage ? 0 : 1);
  const sh = new Float32Array(27);
  lighting.coefficients.slice(0, 9).forEach((c, k) => sh.set(c.slice(0, 3), k * 3));
  if (u.uSh) gl.uniform3fv(u.uSh, sh);
  if (u.uShCount) gl.uniform1i(u.uShCount, lighting.coefficients.length >= 9 ? 9 : 4);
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

// One redraw of #scene at the next animation frame, however many ask for it before then.
let sceneQueued = false;
export function queueScene() {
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

// Orbit in #scene: drag to turn, wheel to zoom, double-click to reset, arrow keys and + - too;
// #scene is redrawn when its size changes.
export function wireOrbit(canvas) {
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
