// Babylon.js as a new process, the way probe-sh is measured: Node.js starts, imports Babylon's
// HDR tools, reads the file(s), computes the spherical polynomial (babylon_peer.mjs) and prints
// it as JSON. peers.mjs times the whole process from spawn to exit.
//
//   node bench/peers/babylon_process.mjs [--clamp raised] FILE | PX NX PY NY PZ NZ
import fs from 'node:fs';
import { BABYLON_DEFAULT_CLAMP, babylonOnce } from './babylon_peer.mjs';

const args = process.argv.slice(2);
let clamp = BABYLON_DEFAULT_CLAMP;
if (args[0] === '--clamp' && args[1] === 'raised') {
  clamp = Infinity;
  args.splice(0, 2);
}
if (args.length !== 1 && args.length !== 6) {
  process.stderr.write('usage: babylon_process.mjs [--clamp raised] FILE | PX NX PY NY PZ NZ\n');
  process.exit(2);
}
const r = babylonOnce(args.map((p) => fs.readFileSync(p)), clamp);
process.stdout.write(JSON.stringify({ polynomial: r.polynomial, proj_ms: r.proj, cube: r.cube }) + '\n');
