// Each peer's coefficients mapped to ours: radiance L_lm in the paper's basis (no
// Condon-Shortley phase, k = l*l + l + m) and the paper frame (docs/performance.md derives each
// mapping from the peer's code; mapping_test.mjs checks it on the band-limited probe).
import { SphericalHarmonics, SphericalPolynomial } from '@babylonjs/core/Maths/sphericalPolynomial.js';
import { Vector3 } from '@babylonjs/core/Maths/math.vector.js';

// The paper's nine basis functions (exact constants).
export function basis(d) {
  const [x, y, z] = d;
  const k0 = Math.sqrt(1 / (4 * Math.PI)), k1 = Math.sqrt(3 / (4 * Math.PI)), k2 = Math.sqrt(15 / (4 * Math.PI));
  const k20 = Math.sqrt(5 / (16 * Math.PI)), k22 = Math.sqrt(15 / (16 * Math.PI));
  return [k0, k1 * y, k1 * z, k1 * x, k2 * x * y, k2 * y * z, k20 * (3 * z * z - 1), k2 * x * z, k22 * (x * x - y * y)];
}

// Gauss-Legendre in z (6 nodes) times 12 uniform nodes in phi: exact for products of two
// bands <= 2.
function sphereNodes() {
  const z = [-0.9324695142031521, -0.6612093864662645, -0.2386191860831969, 0.2386191860831969, 0.6612093864662645, 0.9324695142031521];
  const w = [0.1713244923791704, 0.3607615730481386, 0.4679139345726910, 0.4679139345726910, 0.3607615730481386, 0.1713244923791704];
  const nodes = [];
  z.forEach((zi, i) => {
    const s = Math.sqrt(1 - zi * zi);
    for (let j = 0; j < 12; ++j) {
      const phi = (2 * Math.PI * (j + 0.5)) / 12;
      nodes.push({ d: [s * Math.cos(phi), s * Math.sin(phi), zi], w: (w[i] * 2 * Math.PI) / 12 });
    }
  });
  return nodes;
}

// A peer that reports c_k against Y_k in its own world, where the paper direction p is the
// world direction R p (R a 3x3 matrix, rows), describes f(p) = sum_k c_k Y_k(R p); its paper
// coefficients are T c with T[j][k] = integral Y_k(R p) Y_j(p) dp.
export function toPaperFrame(L, R) {
  const T = Array.from({ length: 9 }, () => new Array(9).fill(0));
  for (const { d, w } of sphereNodes()) {
    const Rd = R.map((row) => row[0] * d[0] + row[1] * d[1] + row[2] * d[2]);
    const yp = basis(d), yw = basis(Rd);
    for (let j = 0; j < 9; ++j) for (let k = 0; k < 9; ++k) T[j][k] += w * yw[k] * yp[j];
  }
  return T.map((row) => [0, 1, 2].map((c) => row.reduce((s, t, k) => s + t * L[k][c], 0)));
}

// Worlds, as R: the paper direction in the peer's world.
export const WORLD = {
  // three.js samples an equirect image in our `threejs` frame: paper with x negated.
  three: [[-1, 0, 0], [0, 1, 0], [0, 0, 1]],
  // Babylon's cube data (CubeMapToSphericalPolynomialTools._FileFaces: right = +X with file x
  // along -Z and file y along -Y, ...) is the OpenGL cube-map table's, the paper frame.
  babylonFaces: [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
  // Babylon's panorama (PanoramaToCubeMapTools): its face "right" holds the panorama
  // directions (-u, v, 1), which _FileFaces reads as (1, -v, -u), so world = (P.z, -P.y, P.x)
  // of the panorama direction P; CalcProjectionSpherical reads P at the threejs direction
  // (P.x, -P.y, P.z) (invertY), hence world = (t.z, t.y, t.x) of the threejs direction t, and
  // with t = (-p.x, p.y, p.z): world = (p.z, p.y, -p.x).
  babylonEquirect: [[0, 0, 1], [0, 1, 0], [-1, 0, 0]],
};

// A_l / pi for k = 0..8 (A = pi, 2 pi / 3, pi / 4).
const LAMBERT = [1, 2 / 3, 2 / 3, 2 / 3, 1 / 4, 1 / 4, 1 / 4, 1 / 4, 1 / 4];
// Babylon's basis has the Condon-Shortley sign on m odd (sphericalPolynomial.pure.js,
// SH3ylmBasisConstants): -Y1-1, -Y11, -Y2-1, -Y21 of the paper's.
const CONDON_SHORTLEY = [1, -1, 1, -1, 1, -1, 1, -1, 1];

function negate(L, ks) {
  return L.map((c, k) => (ks.includes(k) ? c.map((v) => -v) : c));
}

// three.js: SphericalHarmonics3 is the paper's basis (SphericalHarmonics3.getBasisAt: 0.282095,
// 0.488603 y, 0.488603 z, 0.488603 x, ...), coefficients k at 3k..3k+2 of sh.toArray().
export function threeToPaper(shArray) {
  const L = [];
  for (let k = 0; k < 9; ++k) L.push([shArray[3 * k], shArray[3 * k + 1], shArray[3 * k + 2]]);
  return toPaperFrame(L, WORLD.three);
}

const POLY_KEYS = ['x', 'y', 'z', 'xx', 'yy', 'zz', 'yz', 'zx', 'xy'];
const SH_KEYS = ['l00', 'l1_1', 'l10', 'l11', 'l2_2', 'l2_1', 'l20', 'l21', 'l22'];

// The polynomial Babylon returns is a linear map of its harmonics (SphericalPolynomial
// .updateFromHarmonics). Its matrix from Babylon's own code, column by column, then inverted
// (exactly, in double; SphericalHarmonics.FromPolynomial uses 6-digit constants).
function polynomialMatrix() {
  const M = [];
  for (let j = 0; j < 9; ++j) {
    const h = new SphericalHarmonics();
    SH_KEYS.forEach((key, k) => { h[key] = new Vector3(k === j ? 1 : 0, 0, 0); });
    const p = SphericalPolynomial.FromHarmonics(h);
    POLY_KEYS.forEach((key, i) => { (M[i] ||= [])[j] = p[key].x; });
  }
  return M;
}

function solve(M, b) {
  const n = b.length, A = M.map((row, i) => [...row, b[i]]);
  for (let c = 0; c < n; ++c) {
    let p = c;
    for (let r = c + 1; r < n; ++r) if (Math.abs(A[r][c]) > Math.abs(A[p][c])) p = r;
    [A[c], A[p]] = [A[p], A[c]];
    for (let r = 0; r < n; ++r) {
      if (r === c) continue;
      const f = A[r][c] / A[c][c];
      for (let k = c; k <= n; ++k) A[r][k] -= f * A[c][k];
    }
  }
  return A.map((row, i) => row[n] / row[i]);
}

let matrix = null;

// Babylon's harmonics (radiance, its basis, its world frame) from its polynomial: undo
// updateFromHarmonics, then convertIrradianceToLambertianRadiance and
// convertIncidentRadianceToIrradiance (together a factor A_l / pi per band).
export function babylonRadiance(polynomial) {
  matrix ||= polynomialMatrix();
  const L = Array.from({ length: 9 }, () => [0, 0, 0]);
  ['_x', '_y', '_z'].forEach((axis, c) => {
    const h = solve(matrix, POLY_KEYS.map((key) => polynomial[key][axis]));
    h.forEach((v, k) => { L[k][c] = v / LAMBERT[k]; });
  });
  return L;
}

// layout: 'equirect' or 'faces'.
export function babylonToPaper(polynomial, layout) {
  const L = negate(babylonRadiance(polynomial), CONDON_SHORTLEY.flatMap((s, k) => (s < 0 ? [k] : [])));
  return toPaperFrame(L, layout === 'faces' ? WORLD.babylonFaces : WORLD.babylonEquirect);
}

// Worst coefficient over |L00|: max over k and channel of |a - b|, over max over channels of |b_00|.
export function relativeError(L, reference) {
  let err = 0;
  for (let k = 0; k < 9; ++k) for (let c = 0; c < 3; ++c) err = Math.max(err, Math.abs(L[k][c] - reference[k][c]));
  return err / Math.max(...reference[0].map(Math.abs));
}
