// QuadzipLoader's geometry in Node (three.js without a page): fan triangles over the decoded
// faces, one GPU vertex per distinct (vertex, uv, normal) of a corner, every polygon edge once.
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { test } from 'node:test';

import { QuadzipLoader } from '../QuadzipLoader.js';
import createQuadzip from '../dist/quadzip.mjs';
import { compressed } from './helpers.mjs';

const qz = await createQuadzip();
const NONE = 0xffffffff;

async function load(path) {
  const bytes = readFileSync(path);
  const loader = new QuadzipLoader();
  loader.workerThreshold = Infinity; // Node has no Web Worker here
  const geometry = await loader.parse(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.length));
  return { geometry, mesh: qz.decode(bytes) };
}

for (const name of ['osd_catmark_lefthanded.obj', 'osd_catmark_nonquads.obj', 'cino_lion_vase_poly.obj']) {
  test(`${name}: triangles, split vertices and polygon edges`, async () => {
    const { geometry, mesh } = await load(compressed(name));
    const { faceSizes, corners, positions, uvs, normals } = mesh;
    const index = geometry.index.array;
    const pos = geometry.getAttribute('position').array;
    let triangles = 0;
    for (const k of faceSizes) triangles += k - 2;
    assert.equal(index.length, 3 * triangles);
    // each triangle's corners carry the values of the face corners it fans over
    const triples = new Set();
    let t = 0, start = 0;
    for (let f = 0; f < faceSizes.length; f++) {
      const k = faceSizes[f];
      for (let j = 1; j + 1 < k; j++) {
        for (const c of [start, start + j, start + j + 1]) {
          const g = index[t++];
          const v = corners[c];
          for (let a = 0; a < 3; a++) assert.equal(pos[3 * g + a], positions[3 * v + a]);
          if (uvs && uvs.indices[c] !== NONE)
            for (let a = 0; a < 2; a++) assert.equal(geometry.getAttribute('uv').array[2 * g + a], uvs.values[2 * uvs.indices[c] + a]);
          if (normals && normals.indices[c] !== NONE)
            for (let a = 0; a < 3; a++)
              assert.equal(geometry.getAttribute('normal').array[3 * g + a], normals.values[3 * normals.indices[c] + a]);
        }
      }
      for (let j = 0; j < k; j++)
        triples.add(`${corners[start + j]}/${uvs ? uvs.indices[start + j] : '-'}/${normals ? normals.indices[start + j] : '-'}`);
      start += k;
    }
    assert.equal(pos.length / 3, triples.size, 'one GPU vertex per distinct corner triple');
    // the wireframe: every polygon edge exactly once, no triangle diagonal
    const want = new Set();
    start = 0;
    for (const k of faceSizes) {
      for (let j = 0; j < k; j++) {
        const a = corners[start + j], b = corners[start + ((j + 1) % k)];
        want.add(a < b ? `${a} ${b}` : `${b} ${a}`);
      }
      start += k;
    }
    const edges = geometry.userData.polygonEdges.index.array;
    const got = [];
    for (let i = 0; i < edges.length; i += 2) got.push(`${edges[i]} ${edges[i + 1]}`);
    assert.equal(got.length, want.size);
    assert.deepEqual(new Set(got), want);
    assert.deepEqual(geometry.userData.quadzip.info, mesh.info);
  });
}
