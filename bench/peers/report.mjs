// The outputs: bench/out/peers.md (table) and bench/out/peers_error_time.svg (error against
// time, log-log, one colour per tool, end-to-end filled, projection-only hollow, Pareto front
// of the end-to-end points per panel).

export const TOOLS = {
  three: { name: 'three.js', colour: '#e67e22' },
  babylon: { name: 'Babylon.js', colour: '#c0392b' },
  seed: { name: "seed's trig loop", colour: '#7f8c8d' },
  probeSh: { name: 'ours: probe-sh', colour: '#2471a3' },
  library: { name: 'ours: library call', colour: '#1e8449' },
};

export function median(values) {
  const v = [...values].sort((a, b) => a - b);
  if (!v.length) return NaN;
  return v.length % 2 ? v[(v.length - 1) / 2] : 0.5 * (v[v.length / 2 - 1] + v[v.length / 2]);
}

function fmtMs(ms) {
  if (!Number.isFinite(ms)) return '-';
  return ms >= 100 ? ms.toFixed(0) : ms >= 10 ? ms.toFixed(1) : ms.toFixed(2);
}

function fmtErr(e) {
  return Number.isFinite(e) ? e.toExponential(1) : '-';
}

// One line per probe: end-to-end ms and error of each tool's default (and Babylon's raised
// clamp and Babylon as a new process, three's error without its decoder bias).
export function glance(rows) {
  const out = ['| probe | ours, library | ours, probe-sh (new process) | three.js | Babylon.js | Babylon.js, clamp raised | Babylon.js, new process | seed\'s loop |',
    '|---|---|---|---|---|---|---|---|'];
  const keys = [...new Set(rows.map((r) => `${r.probe}\t${r.size}`))];
  const cell = (r, extra = '') => (r ? `${fmtMs(r.e2e)} ms, ${fmtErr(r.error)}${extra}` : '-');
  for (const key of keys) {
    const [probe, size] = key.split('\t');
    const of = (tool, pred = () => true) => rows.find((r) => r.probe === probe && r.size === size && r.tool === tool && pred(r));
    const three = of('three', (r) => r.variant.startsWith('default'));
    out.push(`| ${probe} ${size} | ${cell(of('library', (r) => r.variant.startsWith('default')))} | ` +
      `${cell(of('probeSh', (r) => r.variant === 'default'))} | ${cell(three, three ? ` (${fmtErr(three.errorUnbiased)} bias removed)` : '')} | ` +
      `${cell(of('babylon', (r) => r.variant.startsWith('default')))} | ${cell(of('babylon', (r) => r.variant === 'clamp raised'))} | ` +
      `${cell(of('babylon', (r) => r.variant.startsWith('new process')))} | ` +
      `${cell(of('seed'))} |`);
  }
  return out;
}

export function markdown(rows, context) {
  const lines = [];
  lines.push('# SH projection: speed against error beside the peers', '');
  lines.push(`Written by \`bench/peers/run${context.quick ? ' --quick' : ''}\` on ${context.date}.`, '');
  lines.push(`Machine: ${context.machine}. Load average at start ${context.loadStart}, at end ${context.loadEnd}.`);
  lines.push(`Versions: node ${context.versions.node}, three ${context.versions.three}, @babylonjs/core ${context.versions.babylon}, ` +
    `Chromium ${context.versions.chromium} (WebGL: ${context.versions.webgl}).`, '');
  lines.push(`Each time is the median of ${context.runs} runs after one warm-up run. Error: the worst coefficient's ` +
    'difference over |L00| (max over the 27 numbers, over the largest |L00| of the three channels), all in the ' +
    'paper frame and basis (mappings in sh_frames.mjs, checked by mapping_test.mjs). Reference: the exact ' +
    'coefficients for the synthetic probes; our double-precision oracle (tests/core/support/reference.h) on the ' +
    'image as our decoder reads it for the real probes and the cube faces.', '');
  lines.push('"bias removed": three.js\'s HDRLoader decodes RGBE as m/255 where OpenImageIO, stb_image and Babylon ' +
    'read m/256, so every three.js value is 256/255 too large (0.39%); its coefficients times 255/256 show its ' +
    'error without that decoder bias.', '');
  for (const floor of context.floors) lines.push(`- ${floor}`);
  lines.push('', '## At a glance: end-to-end ms (file bytes to coefficients) and error, each tool at its defaults', '');
  lines.push(...glance(rows));
  lines.push('', '## Every point', '');
  lines.push('| tool | variant | probe | size | ms end-to-end | ms projection only | error | error, bias removed | notes |');
  lines.push('|---|---|---|---|---:|---:|---:|---:|---|');
  for (const r of rows) {
    lines.push(`| ${TOOLS[r.tool].name} | ${r.variant} | ${r.probe} | ${r.size} | ${fmtMs(r.e2e)} | ${fmtMs(r.proj)} | ` +
      `${fmtErr(r.error)} | ${r.errorUnbiased === undefined ? '' : fmtErr(r.errorUnbiased)} | ${r.notes || ''} |`);
  }
  lines.push('');
  lines.push(...context.summary);
  return lines.join('\n') + '\n';
}

// Points (ms, error) not dominated by another point (less or equal time and error).
export function paretoFront(points) {
  const sorted = [...points].sort((a, b) => a.ms - b.ms || a.error - b.error);
  const front = [];
  let best = Infinity;
  for (const p of sorted) if (p.error < best) { front.push(p); best = p.error; }
  return front;
}

function esc(s) {
  return String(s).replace(/&/g, '&amp;').replace(/</g, '&lt;');
}

// panels: [{title, rows}] drawn in a grid of two columns.
export function svg(panels, title) {
  const PW = 440, PH = 300, cols = 2, left = 60, top = 50, legendH = 88;
  const rowsN = Math.ceil(panels.length / cols);
  const W = cols * PW + 20, H = top + rowsN * PH + legendH;
  const out = [];
  out.push(`<svg xmlns="http://www.w3.org/2000/svg" width="${W}" height="${H}" font-family="sans-serif" font-size="11">`);
  out.push(`<rect width="100%" height="100%" fill="white"/>`);
  out.push(`<text x="${left}" y="22" font-size="14">${esc(title)}</text>`);
  const floorErr = 1e-10;
  panels.forEach((panel, i) => {
    const ox = (i % cols) * PW, oy = top + Math.floor(i / cols) * PH;
    const pts = [];
    for (const r of panel.rows) {
      const err = Math.max(r.error, floorErr);
      if (Number.isFinite(r.e2e)) pts.push({ ms: r.e2e, error: err, r, filled: true });
      if (Number.isFinite(r.proj) && r.proj > 0) pts.push({ ms: r.proj, error: err, r, filled: false });
    }
    if (!pts.length) return;
    const lt0 = Math.floor(Math.log10(Math.min(...pts.map((p) => p.ms)))), lt1 = Math.ceil(Math.log10(Math.max(...pts.map((p) => p.ms))));
    const le0 = Math.floor(Math.log10(Math.min(...pts.map((p) => p.error)))), le1 = Math.ceil(Math.log10(Math.max(...pts.map((p) => p.error))));
    const x0 = ox + left, x1 = ox + PW - 20, y0 = oy + 20, y1 = oy + PH - 40;
    const X = (ms) => x0 + ((Math.log10(ms) - lt0) / Math.max(1, lt1 - lt0)) * (x1 - x0);
    const Y = (e) => y0 + ((le1 - Math.log10(e)) / Math.max(1, le1 - le0)) * (y1 - y0);
    out.push(`<text x="${x0}" y="${oy + 12}" font-size="12">${esc(panel.title)}</text>`);
    if (pts.some((p) => p.error <= floorErr)) out.push(`<text x="${x1 - 190}" y="${y1 - 6}" fill="#666">errors below 1e-10 drawn at 1e-10</text>`);
    out.push(`<rect x="${x0}" y="${y0}" width="${x1 - x0}" height="${y1 - y0}" fill="none" stroke="#999"/>`);
    for (let e = lt0; e <= lt1; ++e) {
      out.push(`<line x1="${X(10 ** e)}" y1="${y0}" x2="${X(10 ** e)}" y2="${y1}" stroke="#eee"/>`);
      out.push(`<text x="${X(10 ** e) - 10}" y="${y1 + 14}">1e${e}</text>`);
    }
    for (let e = le0; e <= le1; ++e) {
      out.push(`<line x1="${x0}" y1="${Y(10 ** e)}" x2="${x1}" y2="${Y(10 ** e)}" stroke="#eee"/>`);
      out.push(`<text x="${x0 - 36}" y="${Y(10 ** e) + 4}">1e${e}</text>`);
    }
    out.push(`<text x="${(x0 + x1) / 2 - 30}" y="${y1 + 30}">ms (log)</text>`);
    out.push(`<text x="${ox + 14}" y="${(y0 + y1) / 2 + 30}" transform="rotate(-90 ${ox + 14} ${(y0 + y1) / 2 + 30})">error (log)</text>`);
    const front = paretoFront(pts.filter((p) => p.filled));
    if (front.length > 1) {
      // A staircase: the best error reachable within each time.
      let d = `M ${X(front[0].ms)} ${Y(front[0].error)}`;
      for (let k = 1; k < front.length; ++k) d += ` H ${X(front[k].ms)} V ${Y(front[k].error)}`;
      out.push(`<path d="${d}" fill="none" stroke="#333" stroke-dasharray="4 3"/>`);
    }
    for (const p of pts) {
      const c = TOOLS[p.r.tool].colour, shape = p.r.shape || 'circle';
      const fill = p.filled ? c : 'white', cx = X(p.ms), cy = Y(p.error);
      const tip = `<title>${esc(`${TOOLS[p.r.tool].name}, ${p.r.variant}: ${p.ms.toFixed(2)} ms ${p.filled ? 'end-to-end' : 'projection only'}, error ${p.r.error.toExponential(2)}`)}</title>`;
      if (shape === 'square') out.push(`<rect x="${cx - 4}" y="${cy - 4}" width="8" height="8" fill="${fill}" stroke="${c}" stroke-width="1.5">${tip}</rect>`);
      else out.push(`<circle cx="${cx}" cy="${cy}" r="4.5" fill="${fill}" stroke="${c}" stroke-width="1.5">${tip}</circle>`);
    }
  });
  let lx = left, ly = H - legendH + 20;
  for (const t of Object.values(TOOLS)) {
    out.push(`<circle cx="${lx}" cy="${ly}" r="4.5" fill="${t.colour}"/><text x="${lx + 8}" y="${ly + 4}">${esc(t.name)}</text>`);
    lx += 170;
  }
  ly += 22;
  out.push(`<circle cx="${left}" cy="${ly}" r="4.5" fill="#555"/><text x="${left + 8}" y="${ly + 4}">end-to-end (file bytes to coefficients)</text>`);
  out.push(`<circle cx="${left + 250}" cy="${ly}" r="4.5" fill="white" stroke="#555" stroke-width="1.5"/><text x="${left + 258}" y="${ly + 4}">projection only</text>`);
  out.push(`<circle cx="${left + 380}" cy="${ly}" r="4.5" fill="#555"/><text x="${left + 388}" y="${ly + 4}">default</text>`);
  out.push(`<rect x="${left + 446}" y="${ly - 4}" width="8" height="8" fill="#555"/><text x="${left + 458}" y="${ly + 4}">other variant</text>`);
  out.push(`<line x1="${left + 560}" y1="${ly}" x2="${left + 590}" y2="${ly}" stroke="#333" stroke-dasharray="4 3"/><text x="${left + 596}" y="${ly + 4}">Pareto front (end-to-end)</text>`);
  ly += 18;
  out.push(`<text x="${left - 4}" y="${ly + 4}" fill="#444">squares: three.js FloatType, Babylon.js clamp raised, probe-sh --precision double, library without the error model</text>`);
  out.push('</svg>');
  return out.join('\n') + '\n';
}
