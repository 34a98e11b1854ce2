// The WebAssembly decoder in Node 20 against `quadzip decompress` and `quadzip info --json`:
// the same vertices, faces, texture coordinates, normals and colours, bit for bit, on corpus
// files in every mode and on every golden file; hostile bytes are an Error, never a crash.
import assert from 'node:assert/strict';
import { readdirSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { test } from 'node:test';

import createQuadzip from '../dist/quadzip.mjs';
import { bitsOf, cliInfo, compressed, decompressed, goldenDir } from './helpers.mjs';

const qz = await createQuadzip();

function assertSameMesh(got, want, what) {
  assert.deepEqual(bitsOf(got.positions), bitsOf(want.positions), `${what}: positions`);
  assert.deepEqual(Array.from(got.faceSizes), Array.from(want.faceSizes), `${what}: face sizes`);
  assert.deepEqual(Array.from(got.corners), Array.from(want.corners), `${what}: corners`);
  for (const key of ['uvs', 'normals']) {
    assert.equal(Boolean(got[key]), Boolean(want[key]), `${what}: ${key} present`);
    if (!got[key]) continue;
    assert.deepEqual(bitsOf(got[key].values), bitsOf(want[key].values), `${what}: ${key} values`);
    assert.deepEqual(Array.from(got[key].indices), Array.from(want[key].indices), `${what}: ${key} indices`);
  }
  assert.equal(Boolean(got.colors), Boolean(want.colors), `${what}: colours present`);
  if (got.colors) assert.deepEqual(bitsOf(got.colors), bitsOf(want.colors), `${what}: colours`);
}

const cases = [
  ['pmp_fandisk_quads.obj'], // pure quads
  ['osd_catmark_nonquads.obj'], // quads, triangles, n-gons
  ['cino_lion_vase_poly.obj'], // polygons of many degrees
  ['osd_catmark_lefthanded.obj'], // UVs, normals, tags
  ['draco_bun_zipper.obj', '-q', '14'], // a triangle scan, quantized
  ['vcl_spot_quadrangulated.obj', '-q', '14', '--quantize-uv', '12', '--quantize-normal', '10'],
  ['pmp_fandisk_quads.obj', '--format', '1'], // the thesis's stream (quads only)
  ['igl_face.obj', '--method', 'delaunay2d'], // not planar: falls back to format 13 (tests/golden/v4 has format 4)
  ['osd_catmark_bishop.obj', '--residuals', 'tables'],
];

for (const [name, ...options] of cases) {
  test(`decodes ${name} ${options.join(' ')} as quadzip decompress does`, () => {
    const path = compressed(name, ...options);
    const mesh = qz.decode(readFileSync(path));
    assertSameMesh(mesh, decompressed(path), name);
    assert.deepEqual(mesh.info, cliInfo(path));
  });
}

test('decodes every golden file as quadzip decompress does', () => {
  let files = 0;
  for (const version of readdirSync(goldenDir)) {
    for (const file of readdirSync(join(goldenDir, version)).filter((f) => f.endsWith('.qz'))) {
      const path = join(goldenDir, version, file);
      const mesh = qz.decode(readFileSync(path));
      assertSameMesh(mesh, decompressed(path), path);
      assert.deepEqual(mesh.info, cliInfo(path), path);
      files++;
    }
  }
  assert.ok(files >= 30, `${files} golden files`);
});

test('a stream in parts decodes on threads as quadzip decompress does, whatever their count', async () => {
  const path = compressed('alec_nefertiti.obj', '-q', '14', '--part-faces', '8000');
  assert.ok(cliInfo(path).parts >= 6);
  const want = decompressed(path);
  const bytes = readFileSync(path);
  for (const threads of [1, 2, 3]) {
    const q = await createQuadzip({ threads });
    assert.equal(q.threads, threads);
    assertSameMesh(q.decode(bytes), want, `${threads} threads`);
    assert.throws(() => q.decode(bytes.subarray(0, bytes.length - 9)), /^Error: quadzip: .*truncated/);
    assertSameMesh(q.decode(bytes), want, `${threads} threads, after an error`);
  }
  assert.ok(qz.threads >= 1 && qz.threads <= 8, `${qz.threads} threads by default`);
  assert.equal((await createQuadzip({ threads: 0 })).threads, qz.threads, 'threads: 0 is the default');
});

test('hostile bytes throw an Error with the library message, and decoding goes on', () => {
  const good = readFileSync(compressed('osd_catmark_lefthanded.obj'));
  const want = qz.decode(good).corners.length;
  for (const [bytes, message] of [
    [new Uint8Array(0), /bad magic|truncated/],
    [new TextEncoder().encode('v 0 0 0\nf 1 2 3\n'), /not a quadzip file/],
    [good.subarray(0, good.length >> 1), /truncated/],
  ]) {
    assert.throws(() => qz.decode(bytes), (e) => e instanceof Error && e.message.startsWith('quadzip: ') && message.test(e.message));
  }
  let seed = 1;
  const random = () => ((seed = (seed * 1103515245 + 12345) >>> 0) / 2 ** 32);
  let errors = 0;
  for (let i = 0; i < 300; i++) {
    const bytes = new Uint8Array(good);
    if (i % 3 === 0) {
      bytes[Math.floor(random() * bytes.length)] ^= 1 << Math.floor(random() * 8);
    } else {
      // a forged header or section size, and the checksum made to match it as well
      bytes[4 + Math.floor(random() * 40)] = Math.floor(random() * 256);
    }
    try {
      const m = qz.decode(i % 7 === 0 ? bytes.subarray(0, Math.floor(random() * bytes.length)) : bytes);
      assert.equal(m.positions.length % 3, 0);
    } catch (e) {
      assert.ok(e instanceof Error && e.message.startsWith('quadzip: '), String(e));
      errors++;
    }
  }
  assert.ok(errors > 250, `${errors} of 300 corrupted streams refused`);
  assert.equal(qz.decode(good).corners.length, want);
});

// Decoding while the bytes arrive: a stream in parts fed in pieces (or read from a
// ReadableStream) hands out its parts in order, the first long before the last byte, and
// together they are decode()'s mesh; a cut or corrupted stream throws the library's message,
// and decode() still works after it.
test('streamDecoder and decodeStream hand out the parts as the bytes arrive', async () => {
  const path = compressed('alec_nefertiti.obj', '-q', '14', '--part-faces', '8000'); // 13 parts, positions and faces only
  const bytes = readFileSync(path);
  const whole = qz.decode(bytes);
  const parts = [], fedWhen = [];
  let fed = 0;
  const s = qz.streamDecoder((part) => {
    parts.push(part);
    fedWhen.push(fed);
  });
  for (let at = 0; at < bytes.length; at += 4096) {
    const piece = bytes.subarray(at, Math.min(bytes.length, at + 4096));
    fed = at + piece.length;
    s.feed(piece);
  }
  s.finish();
  assert.ok(s.finished);
  assert.ok(parts.length >= 6, `${parts.length} parts`);
  assert.deepEqual(parts.map((p) => p.index), [...parts.keys()]);
  assert.ok(fedWhen[0] < bytes.length / 2, `first part after ${fedWhen[0]} of ${bytes.length} bytes`);
  const cat = (key, Type) => {
    const out = new Type(parts.reduce((n, p) => n + p[key].length, 0));
    let at = 0;
    for (const p of parts) out.set(p[key], at), (at += p[key].length);
    return out;
  };
  assert.deepEqual(bitsOf(cat('positions', Float32Array)), bitsOf(whole.positions));
  assert.deepEqual(Array.from(cat('faceSizes', Uint32Array)), Array.from(whole.faceSizes));
  assert.deepEqual(Array.from(cat('corners', Uint32Array)), Array.from(whole.corners));
  let vertices = 0;
  for (const p of parts) {
    assert.equal(p.firstVertex, vertices);
    vertices += p.positions.length / 3;
    assert.ok(p.corners.every((v) => v < vertices));
  }
  // From a ReadableStream of odd-sized chunks, as fetch() gives them.
  const streamed = [];
  let at = 0;
  const body = new ReadableStream({
    pull(controller) {
      if (at >= bytes.length) return controller.close();
      const n = 1 + ((at * 7919) % 20000);
      controller.enqueue(new Uint8Array(bytes.subarray(at, at + n)));
      at += n;
    },
  });
  await qz.decodeStream(new Response(body), (part) => streamed.push(part));
  assert.equal(streamed.length, parts.length);
  assert.deepEqual(Array.from(streamed.at(-1).corners), Array.from(parts.at(-1).corners));
  // Cut short: the end says so, and every later call repeats it.
  const cut = qz.streamDecoder(() => {});
  cut.feed(bytes.subarray(0, bytes.length - 100));
  assert.throws(() => cut.finish(), /^Error: quadzip: .*truncated/);
  assert.throws(() => cut.feed(bytes.subarray(0, 10)), /quadzip: .*truncated/);
  // Corrupted late: parts before the damage may come out; then an Error, never a crash.
  const bad = new Uint8Array(bytes);
  bad[bad.length - 50] ^= 4;
  assert.throws(() => {
    const d = qz.streamDecoder(() => {});
    d.feed(bad);
    d.finish();
  }, /^Error: quadzip: /);
  // A stream that needs the whole mesh (normals) is refused by name.
  const withNormals = readFileSync(compressed('osd_catmark_lefthanded.obj'));
  await assert.rejects(qz.decodeStream([withNormals], () => {}), /decode\(\) it/);
  assert.equal(qz.decode(bytes).corners.length, whole.corners.length);
});
