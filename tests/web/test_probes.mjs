// The synthetic probes the browser tests upload (equirect PFM, three.js convention: column x
// runs phi from -pi, row y runs theta from the top), and the colour arithmetic their expected
// pixels need.

function equirectPfm(width, height, radiance) {
  const header = Buffer.from(`PF\n${width} ${height}\n-1.0\n`, 'latin1');
  const data = Buffer.alloc(width * height * 12);
  for (let y = 0; y < height; ++y) {
    const theta = (Math.PI * (y + 0.5)) / height;
    for (let x = 0; x < width; ++x) {
      const phi = (2 * Math.PI * (x + 0.5)) / width - Math.PI;
      const c = radiance([Math.cos(phi) * Math.sin(theta), Math.cos(theta), Math.sin(phi) * Math.sin(theta)]);
      const row = height - 1 - y;  // PFM rows run bottom to top
      for (let i = 0; i < 3; ++i) data.writeFloatLE(c[i], ((row * width + x) * 3 + i) * 4);
    }
  }
  return Buffer.concat([header, data]);
}

// A sky gradient, a warm broad lobe and a brown ground, so that every SH band matters and the
// sphere has colour everywhere (no compact sun: sun=1 finds none).
export function generatedProbe(width = 128, height = 64) {
  const sun = [0.45, 0.62, 0.64];
  const sl = Math.hypot(...sun);
  return equirectPfm(width, height, (d) => {
    const s = Math.max(0, (d[0] * sun[0] + d[1] * sun[1] + d[2] * sun[2]) / sl) ** 12;
    const c = d[1] >= 0 ? [0.25 + 0.2 * d[1], 0.35 + 0.15 * d[1], 0.6 + 0.2 * d[1]] : [0.32, 0.22, 0.14];
    return c.map((v, i) => v + 5 * s * [1.0, 0.75, 0.45][i]);
  });
}

// A dim sky over a dim ground with a small bright sun disc of angular radius `radiusDeg` toward
// `sun` (sun=1 finds it).
export function sunnyProbe(sun, width = 256, height = 128, radiusDeg = 2.5) {
  const sl = Math.hypot(...sun);
  const cosRadius = Math.cos((radiusDeg * Math.PI) / 180);
  return equirectPfm(width, height, (d) => {
    if ((d[0] * sun[0] + d[1] * sun[1] + d[2] * sun[2]) / sl >= cosRadius) return [400, 360, 300];
    return d[1] >= 0 ? [0.22, 0.27, 0.38] : [0.18, 0.15, 0.12];
  });
}

// E(n) = n^T M n per channel, M column-major ({r, g, b} of 16 numbers), n = (x, y, z, 1).
export function irradiance(m, n) {
  const v = [n[0], n[1], n[2], 1];
  return ['r', 'g', 'b'].map((c) => {
    let e = 0;
    for (let col = 0; col < 4; ++col) for (let row = 0; row < 4; ++row) e += v[row] * m[c][col * 4 + row] * v[col];
    return e;
  });
}

export function srgb8(x) {
  x = Math.min(Math.max(x, 0), 1);
  return Math.round(255 * (x <= 0.0031308 ? 12.92 * x : 1.055 * x ** (1 / 2.4) - 0.055));
}

// The page's scene (shaders/scene.frag) seen by its default camera (state.camera in
// web/page.js, cameraBasis in web/views.js: yaw 0.35, pitch 0.3, distance 4.4 around
// (0, 0.5, 0), 45 degrees vertically): scene point -> drawing-buffer pixel (row 0 = bottom).
export const PAGE_CAMERA = { yaw: 0.35, pitch: 0.3, distance: 4.4, target: [0, 0.5, 0], fovY: 45 };
export const PAGE_OBJECTS = {  // centre and radius (the box: its circumscribed sphere)
  sphereA: [[-0.85, 0.62, 0.15], 0.62], sphereB: [[0.78, 0.34, 0.72], 0.34], box: [[0.55, 0.42, -0.75], 0.42 * Math.sqrt(3)],
};
export const PAGE_FLOOR_RADIUS = 3.2;

export function sceneCamera(w, h) {
  const { yaw, pitch, distance: dist } = PAGE_CAMERA;
  const pos = [dist * Math.cos(pitch) * Math.sin(yaw), 0.5 + dist * Math.sin(pitch), dist * Math.cos(pitch) * Math.cos(yaw)];
  const norm = (v) => { const l = Math.hypot(...v); return v.map((x) => x / l); };
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const forward = norm([-pos[0], 0.5 - pos[1], -pos[2]]);
  const right = norm(cross(forward, [0, 1, 0]));
  const up = cross(right, forward);
  const tanY = Math.tan((PAGE_CAMERA.fovY * Math.PI) / 360), tanX = tanY * (w / h);
  const project = (p) => {
    const d = p.map((v, i) => v - pos[i]);
    const z = dot(d, forward);
    return [((dot(d, right) / (z * tanX) + 1) / 2) * w, ((dot(d, up) / (z * tanY) + 1) / 2) * h];
  };
  return { pos, project };
}

// Floor points around sphere A's shadow for the sun direction d (unit, toward the sun), each
// classed by rays against the bounding spheres of the page's three objects: `shadow` (the ray
// toward the sun passes well inside sphere A), `lit` (it passes well clear of all three); only
// points the camera sees (the ray to it passes clear of all three), away from the floor's rim.
export function floorShadowPoints(d, cameraPos) {
  const objects = Object.values(PAGE_OBJECTS);
  const [aCentre, aRadius] = PAGE_OBJECTS.sphereA;
  const rayDistance = (o, dir, c, tMax) => {  // distance from c to the segment o + t dir, 0 <= t <= tMax (dir unit)
    const v = c.map((x, i) => x - o[i]);
    const t = Math.min(tMax, Math.max(0, v[0] * dir[0] + v[1] * dir[1] + v[2] * dir[2]));
    return Math.hypot(...v.map((x, i) => x - t * dir[i]));
  };
  const centre = aCentre.map((x, i) => x - (aCentre[1] / d[1]) * d[i]);  // A's centre along -d onto y = 0
  const shadow = [], lit = [];
  for (let dx = -1.2; dx <= 1.2; dx += 0.03) {
    for (let dz = -1.2; dz <= 1.2; dz += 0.03) {
      const p = [centre[0] + dx, 0, centre[2] + dz];
      if (Math.hypot(p[0], p[2]) > 0.8 * PAGE_FLOOR_RADIUS) continue;
      const toCam = cameraPos.map((x, i) => x - p[i]);
      const camDist = Math.hypot(...toCam);
      if (objects.some(([c, r]) => rayDistance(p, toCam.map((x) => x / camDist), c, camDist) < 1.1 * r)) continue;
      if (rayDistance(p, d, aCentre, 100) < 0.8 * aRadius) shadow.push(p);
      else if (objects.every(([c, r]) => rayDistance(p, d, c, 100) > 1.2 * r)) lit.push(p);
    }
  }
  return { shadow, lit };
}
