// Decoders for the two simple HDR formats, used by the page to show an uploaded equirect
// probe as the scene's background (the server computes the lighting; this only draws the
// picture behind it). Radiance RGBE (.hdr, "-Y H +X W" scanlines, flat or run-length encoded)
// and PFM (PF colour, Pf grey, either byte order). Anything else (OpenEXR, PNG, other .hdr
// orientations) returns null and the page falls back to the SH radiance.
//
// Result: { width, height, rgb: Float32Array } with 3 floats per texel, top row first.

function readLine(bytes, pos) {
  let end = pos;
  while (end < bytes.length && bytes[end] !== 0x0a) ++end;
  if (end >= bytes.length) return null;
  let text = '';
  for (let i = pos; i < end; ++i) text += String.fromCharCode(bytes[i]);
  return { text: text.replace(/\r$/, ''), next: end + 1 };
}

// Larger images are not decoded (null): 4096 x 2048 floats are 100 MB already.
export const MAX_PIXELS = 4096 * 2048;

/** Radiance RGBE; null when `bytes` is not one this decoder reads, or has more than maxPixels. */
export function decodeRadiance(bytes, { maxPixels = MAX_PIXELS } = {}) {
  let line = readLine(bytes, 0);
  if (!line || !line.text.startsWith('#?')) return null;
  let pos = line.next;
  for (;;) {  // header lines up to an empty one
    line = readLine(bytes, pos);
    if (!line) return null;
    pos = line.next;
    if (line.text === '') break;
    const m = /^FORMAT=(.*)$/.exec(line.text);
    if (m && m[1].trim() !== '32-bit_rle_rgbe') return null;
  }
  line = readLine(bytes, pos);
  if (!line) return null;
  pos = line.next;
  const res = /^-Y\s+(\d+)\s+\+X\s+(\d+)$/.exec(line.text.trim());
  if (!res) return null;
  const height = Number(res[1]);
  const width = Number(res[2]);
  if (!(width > 0 && height > 0) || width * height > maxPixels) return null;
  const rgb = new Float32Array(width * height * 3);
  const scan = new Uint8Array(width * 4);
  for (let y = 0; y < height; ++y) {
    if (pos + 4 > bytes.length) return null;
    const rle = width >= 8 && width < 32768 && bytes[pos] === 2 && bytes[pos + 1] === 2 &&
      ((bytes[pos + 2] << 8) | bytes[pos + 3]) === width && (bytes[pos + 2] & 0x80) === 0;
    if (rle) {
      pos += 4;
      for (let c = 0; c < 4; ++c) {
        let x = 0;
        while (x < width) {
          if (pos >= bytes.length) return null;
          let count = bytes[pos++];
          if (count > 128) {
            count -= 128;
            if (x + count > width || pos >= bytes.length) return null;
            const v = bytes[pos++];
            for (let i = 0; i < count; ++i) scan[(x++) * 4 + c] = v;
          } else {
            if (count === 0 || x + count > width || pos + count > bytes.length) return null;
            for (let i = 0; i < count; ++i) scan[(x++) * 4 + c] = bytes[pos++];
          }
        }
      }
    } else {  // flat, possibly with old-style (1, 1, 1, n) repeats
      let x = 0;
      let shift = 0;
      while (x < width) {
        if (pos + 4 > bytes.length) return null;
        const r = bytes[pos], g = bytes[pos + 1], b = bytes[pos + 2], e = bytes[pos + 3];
        pos += 4;
        if (r === 1 && g === 1 && b === 1 && x > 0) {
          const count = e << shift;
          if (x + count > width) return null;
          for (let i = 0; i < count; ++i, ++x) scan.copyWithin(x * 4, (x - 1) * 4, x * 4);
          shift += 8;
        } else {
          scan[x * 4] = r; scan[x * 4 + 1] = g; scan[x * 4 + 2] = b; scan[x * 4 + 3] = e;
          ++x;
          shift = 0;
        }
      }
    }
    for (let x = 0; x < width; ++x) {
      const e = scan[x * 4 + 3];
      const f = e === 0 ? 0 : Math.pow(2, e - 136);
      const o = (y * width + x) * 3;
      rgb[o] = scan[x * 4] * f;
      rgb[o + 1] = scan[x * 4 + 1] * f;
      rgb[o + 2] = scan[x * 4 + 2] * f;
    }
  }
  return { width, height, rgb };
}

/** Portable float map (PF / Pf); null when `bytes` is not one, or has more than maxPixels. */
export function decodePfm(bytes, { maxPixels = MAX_PIXELS } = {}) {
  if (bytes.length < 3 || bytes[0] !== 0x50 || (bytes[1] !== 0x46 && bytes[1] !== 0x66)) return null;
  const channels = bytes[1] === 0x46 ? 3 : 1;
  // Three whitespace-separated tokens after the magic, then exactly one whitespace byte.
  let pos = 2;
  const tokens = [];
  while (tokens.length < 3) {
    while (pos < bytes.length && /\s/.test(String.fromCharCode(bytes[pos]))) ++pos;
    let t = '';
    while (pos < bytes.length && !/\s/.test(String.fromCharCode(bytes[pos]))) t += String.fromCharCode(bytes[pos++]);
    if (!t) return null;
    tokens.push(t);
  }
  ++pos;
  const width = Number(tokens[0]);
  const height = Number(tokens[1]);
  const scale = Number(tokens[2]);
  if (!Number.isInteger(width) || !Number.isInteger(height) || width <= 0 || height <= 0 || !scale) return null;
  if (width * height > maxPixels) return null;
  const count = width * height * channels;
  if (pos + count * 4 > bytes.length) return null;
  const view = new DataView(bytes.buffer, bytes.byteOffset + pos, count * 4);
  const little = scale < 0;
  const rgb = new Float32Array(width * height * 3);
  for (let y = 0; y < height; ++y) {
    const row = height - 1 - y;  // PFM rows are bottom to top
    for (let x = 0; x < width; ++x) {
      const src = (row * width + x) * channels;
      const dst = (y * width + x) * 3;
      for (let c = 0; c < 3; ++c) {
        const v = view.getFloat32((src + (channels === 3 ? c : 0)) * 4, little);
        rgb[dst + c] = Number.isFinite(v) ? v : 0;
      }
    }
  }
  return { width, height, rgb };
}

/** Either format, sniffed from the bytes. */
export function decodeImage(bytes, options = {}) {
  return decodeRadiance(bytes, options) || decodePfm(bytes, options);
}

/** Whether the first bytes of a file look like one of the two formats (worth reading whole). */
export function looksDecodable(head) {
  return (head.length >= 2 && head[0] === 0x23 && head[1] === 0x3f) ||  // "#?"
    (head.length >= 3 && head[0] === 0x50 && (head[1] === 0x46 || head[1] === 0x66) && /\s/.test(String.fromCharCode(head[2])));
}

/**
 * Box-filters `image` down so that it is at most `maxWidth` wide (integer factor), keeping
 * its aspect ratio; returns it unchanged when it is small enough.
 */
export function downsample(image, maxWidth = 512) {
  const f = Math.ceil(image.width / maxWidth);
  if (f <= 1) return image;
  const width = Math.floor(image.width / f);
  const height = Math.max(1, Math.floor(image.height / f));
  const fy = image.height / height;
  const rgb = new Float32Array(width * height * 3);
  for (let y = 0; y < height; ++y) {
    const y0 = Math.floor(y * fy), y1 = Math.max(y0 + 1, Math.floor((y + 1) * fy));
    for (let x = 0; x < width; ++x) {
      let r = 0, g = 0, b = 0, n = 0;
      for (let sy = y0; sy < y1; ++sy) {
        for (let sx = x * f; sx < (x + 1) * f; ++sx) {
          const o = (sy * image.width + sx) * 3;
          r += image.rgb[o]; g += image.rgb[o + 1]; b += image.rgb[o + 2]; ++n;
        }
      }
      const o = (y * width + x) * 3;
      rgb[o] = r / n; rgb[o + 1] = g / n; rgb[o + 2] = b / n;
    }
  }
  return { width, height, rgb };
}
