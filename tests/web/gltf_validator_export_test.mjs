// The `gltf` export is a glTF 2.0 file: probe-sh --format gltf, as it prints it, read by the
// Khronos glTF Validator (npm gltf-validator, pinned in package.json), with and without the
// sun (KHR_lights_punctual, which the validator checks). The validator cannot check
// EXT_lights_image_based (it says so, as an info); Babylon's loader reads that part
// (babylon_gltf_export_test.mjs).
// usage: node gltf_validator_export_test.mjs PROBE_SH [SHARED_DIR]
import { mkdtempSync, rmSync } from 'node:fs';
import { createRequire } from 'node:module';
import { tmpdir } from 'node:os';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { execFileSync } from 'node:child_process';
import { makeChecker, writeSyntheticProbe } from './export_test_support.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const require = createRequire(join(here, 'package.json'));
const validator = require('gltf-validator');

const [probeSh] = process.argv.slice(2);
if (!probeSh) {
  console.error('usage: node gltf_validator_export_test.mjs PROBE_SH [SHARED_DIR]');
  process.exit(2);
}
const t = makeChecker();
const work = mkdtempSync(join(tmpdir(), 'probe-gltf-validator-'));
const sunny = join(here, '..', '..', 'web', 'probes', 'rooitou_park.hdr');
const cases = [
  ['synthetic probe', [writeSyntheticProbe(work)]],
  ['rooitou_park, order 1', ['--order', '1', sunny]],
  ['rooitou_park, sun=1 (KHR_lights_punctual)', ['--sun', '1', sunny]],
  ['rooitou_park, sun=1, paper frame, rotate 30', ['--sun', '1', '--frame', 'paper', '--rotate', '30', sunny]],
];
try {
  for (const [what, args] of cases) {
    const text = execFileSync(probeSh, ['--format', 'gltf', ...args], { encoding: 'utf8' });
    const doc = JSON.parse(text);
    t.check(doc.asset?.version === '2.0', `${what}: asset.version is 2.0 (${JSON.stringify(doc.asset)})`);
    const report = await validator.validateBytes(new TextEncoder().encode(text), { uri: 'probe.gltf' });
    const messages = report.issues.messages.map((m) => `${m.code} at ${m.pointer}: ${m.message}`);
    const unsupported = report.issues.messages.filter((m) => m.code === 'UNSUPPORTED_EXTENSION').map((m) => m.message);
    if (t.check(report.issues.numErrors === 0 && report.issues.numWarnings === 0,
                `${what}: ${report.issues.numErrors} errors, ${report.issues.numWarnings} warnings\n  ${messages.join('\n  ')}`))
      console.log(`ok ${what}: 0 errors, 0 warnings (${unsupported.join('; ') || 'every extension validated'})`);
    if (args.includes('--sun'))
      t.check(doc.extensionsUsed.includes('KHR_lights_punctual') && doc.extensions.KHR_lights_punctual?.lights?.length === 1,
              `${what}: the sun is a KHR_lights_punctual light`);
  }
} finally {
  rmSync(work, { recursive: true, force: true });
}
if (t.failures) {
  console.error(`${t.failures} failure(s)`);
  process.exit(1);
}
