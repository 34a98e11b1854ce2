// The browser decoder's size, and its speed in Node 20 against npm draco3d's decoder and our
// native decoder, same run:
//   node web/bench/bench_decode.mjs MESH.obj QUADZIP_CLI [BITS]
// MESH.obj is compressed by our CLI at BITS (default 14) and by Debian's draco_encoder at
// -qp BITS -cl 7 (Draco's decode-speed setting); both decoders turn the file into positions and
// faces in typed arrays (Draco: its triangle indices; ours: face sizes and corners). Best of 9 runs
// each, taking turns, after 2 warm-ups, a garbage collection before each. Targets (issue 25): wasm + glue <= 40 KB gzipped; decode <= 1.0x Draco's.
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { tmpdir } from 'node:os';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import v8 from 'node:v8';
import { runInNewContext } from 'node:vm';
import { gzipSync } from 'node:zlib';

import createQuadzip from '../dist/quadzip.mjs';

const [mesh, cli, bitsArg] = process.argv.slice(2);
const bits = bitsArg ?? '14';
const here = dirname(fileURLToPath(import.meta.url));
const dist = join(here, '..', 'dist');
const work = mkdtempSync(join(tmpdir(), 'qz-bench-'));

const gz = (f) => gzipSync(readFileSync(join(dist, f)), { level: 9 }).length;
const wasmGz = gz('quadzip_wasm.wasm');
const glueGz = gz('quadzip_wasm.mjs') + gz('quadzip.mjs');

const qzPath = join(work, 'mesh.qz');
const drcPath = join(work, 'mesh.drc');
// QZ_PART_FACES=N: our stream with --part-faces N (0: the mesh whole; default: the CLI's).
const partArgs = process.env.QZ_PART_FACES ? ['--part-faces', process.env.QZ_PART_FACES] : [];
execFileSync(cli, ['compress', '-q', bits, mesh, '-o', qzPath, '-f', ...partArgs], { stdio: 'ignore' });
execFileSync('draco_encoder', ['-i', mesh, '-o', drcPath, '-qp', bits, '-cl', '7'], { stdio: 'ignore' });
const qzBytes = readFileSync(qzPath);
const drcBytes = readFileSync(drcPath);

// A full collection before each timed run: taking turns, each decoder otherwise paid for the
// other's garbage (both 15-20 ms slower, Draco more: 64 vs 44 ms, 1.02x against 1.17x).
v8.setFlagsFromString('--expose-gc');
const collect = runInNewContext('gc');

// Best of n for each, the two taking turns (so that the machine's drift falls on both alike).
function bestOfEach(fs, n = 9) {
  for (const f of fs) for (let i = 0; i < 2; i++) f();
  const min = fs.map(() => Infinity);
  for (let i = 0; i < n; i++) {
    fs.forEach((f, j) => {
      collect();
      const t = performance.now();
      f();
      min[j] = Math.min(min[j], performance.now() - t);
    });
  }
  return min;
}

// One thread (every page), and threaded (Node, cross-origin isolated pages): on the CLI's file,
// and on the same mesh in parts of PART_FACES faces (QZ_THREADS_PART_FACES, default 30000: 9 parts of the 250k-quad torus), the
// stream a user who wants the threads asks for with --part-faces.
const qz1 = await createQuadzip({ threads: 1 });
const qzT = await createQuadzip();
const threadedParts = process.env.QZ_THREADS_PART_FACES ?? '30000';
const partsPath = join(work, 'parts.qz');
execFileSync(cli, ['compress', '-q', bits, mesh, '-o', partsPath, '-f', '--part-faces', threadedParts], { stdio: 'ignore' });
const partsBytes = readFileSync(partsPath);
let faces = 0;
const decodeWith = (qz, bytes) => () => {
  faces = qz.decode(bytes).faceSizes.length;
};

const require = createRequire(import.meta.url);
const draco = await require('draco3d').createDecoderModule({});
let triangles = 0;
const decodeTheirs = () => {
  const decoder = new draco.Decoder();
  const dracoMesh = new draco.Mesh();
  const status = decoder.DecodeArrayToMesh(drcBytes, drcBytes.length, dracoMesh);
  if (!status.ok()) throw new Error(status.error_msg());
  const n = dracoMesh.num_faces();
  const indexPtr = draco._malloc(n * 12);
  decoder.GetTrianglesUInt32Array(dracoMesh, n * 12, indexPtr);
  const index = new Uint32Array(draco.HEAPU32.buffer, indexPtr, n * 3).slice();
  draco._free(indexPtr);
  const attribute = decoder.GetAttribute(dracoMesh, decoder.GetAttributeId(dracoMesh, draco.POSITION));
  const count = dracoMesh.num_points() * 3;
  const posPtr = draco._malloc(count * 4);
  decoder.GetAttributeDataArrayForAllPoints(dracoMesh, attribute, draco.DT_FLOAT32, count * 4, posPtr);
  const positions = new Float32Array(draco.HEAPF32.buffer, posPtr, count).slice();
  draco._free(posPtr);
  triangles = index.length / 3 + positions.length * 0;
  draco.destroy(dracoMesh);
  draco.destroy(decoder);
};
const [ours, theirs, oursT, parts1, partsT] = bestOfEach([
  decodeWith(qz1, qzBytes),
  decodeTheirs,
  decodeWith(qzT, qzBytes),
  decodeWith(qz1, partsBytes),
  decodeWith(qzT, partsBytes),
]);
const partCount = qz1.inspect(partsBytes).parts ?? 1;
const threadedGz = gz('threads/quadzip_wasm.wasm') + gz('threads/quadzip_wasm.mjs') + gz('threads/quadzip_wasm.worker.js');

const native = Math.min(
  ...[0, 1, 2].map(() => Number(/decode ([0-9.]+) ms/.exec(execFileSync(cli, ['verify', '-q', bits, mesh], { encoding: 'utf8' }))[1])),
);

console.log(`decoder size: wasm ${wasmGz} B + glue ${glueGz} B = ${wasmGz + glueGz} B gzipped (target 40960)`);
console.log(`${mesh}: ${faces} faces; .qz ${qzBytes.length} B, Draco -cl 7 ${drcBytes.length} B (${triangles} triangles)`);
console.log(`decode in Node: quadzip wasm ${ours.toFixed(1)} ms, draco3d ${theirs.toFixed(1)} ms: ${(ours / theirs).toFixed(2)}x` +
  ` (target <= 1.0x); native quadzip ${native.toFixed(1)} ms (wasm ${(ours / native).toFixed(2)}x native)`);
const ratio = (x) => `${x.toFixed(1)} ms (${(x / theirs).toFixed(2)}x draco3d)`;
console.log(`threaded build (${threadedGz} B gzipped with its glue and worker), ${qzT.threads} threads: the CLI's file ${ratio(oursT)};` +
  ` in ${partCount} parts (--part-faces ${threadedParts}, ${partsBytes.length} B, ${((partsBytes.length / qzBytes.length - 1) * 100).toFixed(1)} % more)` +
  ` one thread ${ratio(parts1)}, ${qzT.threads} threads ${ratio(partsT)}`);
