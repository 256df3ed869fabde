// WebGL2 helpers of the page: the shared shaders assembled as the C++ renderer does, compiled
// and linked with their uniforms looked up, and contexts, textures and canvas sizes.

export function assembleShader(stage, common) {
  // As probe::render::assembleShader: the first line (#version), then common.glsl, then the rest.
  const end = stage.indexOf('\n');
  const first = end < 0 ? stage : stage.slice(0, end);
  const rest = end < 0 ? '' : stage.slice(end + 1);
  return `${first}\n#line 1 1\n${common}\n#line 2 0\n${rest}`;
}

export async function fetchText(url) {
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

export function link(gl, vertex, fragment, name) {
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

// A WebGL2 context that keeps its drawing buffer (so that the tests, and a screenshot, read what
// was drawn).
export function context(canvas) {
  const gl = canvas.getContext('webgl2', { preserveDrawingBuffer: true, antialias: false, alpha: true, premultipliedAlpha: true });
  if (!gl) throw new Error('this browser offers no WebGL2 (enable hardware acceleration, or use a current Chrome, Firefox or Safari)');
  return gl;
}

export function emptyTexture(gl) {
  const t = gl.createTexture();
  gl.bindTexture(gl.TEXTURE_2D, t);
  gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA, 1, 1, 0, gl.RGBA, gl.UNSIGNED_BYTE, new Uint8Array([0, 0, 0, 255]));
  return t;
}

// The canvas's drawing buffer at its CSS size times the device pixel ratio (square: as wide as
// it is high).
export function fitCanvas(canvas, square) {
  const dpr = window.devicePixelRatio || 1;
  const w = Math.max(1, Math.round(canvas.clientWidth * dpr));
  const h = square ? w : Math.max(1, Math.round(canvas.clientHeight * dpr));
  if (canvas.width !== w || canvas.height !== h) {
    canvas.width = w;
    canvas.height = h;
  }
}
