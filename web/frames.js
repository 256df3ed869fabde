// The views' own frame. #view and #scene always draw in the frame `threejs` (the preview's
// camera on +Z, +Y up, the scene's background in the three.js convention), whatever frame the
// document's numbers are in: the Frame selector changes the numbers shown and exported, never
// the picture. `paper` is threejs with x negated, so its figures convert exactly by sign flips.
// No DOM here: Node.js imports this module too.

// x -> -x: a 4x4 matrix M of E(n) = n^T M n, n = (x, y, z, 1), becomes S M S with
// S = diag(-1, 1, 1, 1): the entries with exactly one index 0 (row or column x) change sign.
function mirrorMatrix(m) {
  return m.map((v, i) => ((i % 4 === 0) !== (Math.floor(i / 4) === 0) ? -v : v));
}

// The real SH of DESIGN.md (index l*l + l + m): the basis functions odd in x are
// x (k = 3), xy (k = 4) and xz (k = 7).
const ODD_IN_X = new Set([3, 4, 7]);

/**
 * What lights the views, converted from the document's frame into the views' (threejs).
 * @param {string} frame  the document's frame: 'threejs' or 'paper'
 * @param {{matrices: {r, g, b}, coefficients?: number[][], sunDirection?: number[]|null}} lighting
 * @returns {{matrices: {r, g, b}, coefficients?: number[][], sunDirection?: number[]|null}}
 */
export function toViewFrame(frame, { matrices, coefficients, sunDirection }) {
  if (frame !== 'paper') return { matrices, coefficients, sunDirection };
  return {
    matrices: { r: mirrorMatrix(matrices.r), g: mirrorMatrix(matrices.g), b: mirrorMatrix(matrices.b) },
    coefficients: coefficients && coefficients.map((c, k) => (ODD_IN_X.has(k) ? c.map((v) => -v) : c)),
    sunDirection: sunDirection && [-sunDirection[0], sunDirection[1], sunDirection[2]],
  };
}
