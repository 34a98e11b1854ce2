// A three.js loader for quadzip (.qz) files.
//
//   import { QuadzipLoader } from './QuadzipLoader.js';
//   new QuadzipLoader().load('mesh.qz', (geometry) => {
//     scene.add(new THREE.Mesh(geometry, material));                        // fan-triangulated faces
//     scene.add(new THREE.LineSegments(geometry.userData.polygonEdges, lines)); // the quad/polygon edges
//   });
//   const geometry = await new QuadzipLoader().loadAsync('mesh.qz');
//
// geometry.userData.quadzip holds the decoded mesh's facts: info (as `quadzip info --json`),
// faceSizes, vertexCount, decodeMs. Large files (by default above 1 MB) are decoded in a Web
// Worker, so that the page stays responsive; set loader.workerThreshold = Infinity to decode on
// the main thread, 0 to always use the worker.
import { BufferAttribute, BufferGeometry, FileLoader, Float32BufferAttribute, Loader } from 'three';

import createQuadzip, { NO_VALUE } from './dist/quadzip.mjs';

let decoderPromise = null;
// The page's one decoder module (created on first use), shared with whoever imports it.
export const decoder = () => (decoderPromise ??= createQuadzip());

function decodeInWorker(buffer) {
  return new Promise((resolve, reject) => {
    const worker = new Worker(new URL('./quadzip_worker.mjs', import.meta.url), { type: 'module' });
    worker.onmessage = (event) => {
      worker.terminate();
      if (event.data.error) reject(new Error(event.data.error));
      else resolve(event.data);
    };
    worker.onerror = (event) => {
      worker.terminate();
      reject(new Error(`quadzip: the decoding worker failed: ${event.message}`));
    };
    worker.postMessage(buffer, [buffer]);
  });
}

// Triangles for the GPU: each face a fan from its first corner; a corner's (vertex, uv, normal)
// triple becomes one GPU vertex, so seams split where the file has several values at a vertex.
export function buildGeometry(mesh) {
  const { positions, faceSizes, corners, uvs, normals } = mesh;
  const vertexCount = positions.length / 3;
  const cornerCount = corners.length;
  // GPU vertex of each corner: chains per original vertex of the triples seen so far
  const head = new Int32Array(vertexCount).fill(-1);
  const next = [];
  const keyUv = [];
  const keyNormal = [];
  const source = []; // original vertex of each GPU vertex
  const gpuOfCorner = new Uint32Array(cornerCount);
  for (let c = 0; c < cornerCount; c++) {
    const v = corners[c];
    const uv = uvs ? uvs.indices[c] : NO_VALUE;
    const n = normals ? normals.indices[c] : NO_VALUE;
    let g = head[v];
    while (g !== -1 && (keyUv[g] !== uv || keyNormal[g] !== n)) g = next[g];
    if (g === -1) {
      g = source.length;
      source.push(v);
      keyUv.push(uv);
      keyNormal.push(n);
      next.push(head[v]);
      head[v] = g;
    }
    gpuOfCorner[c] = g;
  }
  const gpu = source.length;
  const outPositions = new Float32Array(3 * gpu);
  for (let g = 0; g < gpu; g++) {
    const v = source[g];
    outPositions[3 * g] = positions[3 * v];
    outPositions[3 * g + 1] = positions[3 * v + 1];
    outPositions[3 * g + 2] = positions[3 * v + 2];
  }
  let triangles = 0;
  for (let f = 0; f < faceSizes.length; f++) triangles += Math.max(0, faceSizes[f] - 2);
  const index = gpu > 65535 ? new Uint32Array(3 * triangles) : new Uint16Array(3 * triangles);
  let t = 0;
  let start = 0;
  for (let f = 0; f < faceSizes.length; f++) {
    const k = faceSizes[f];
    for (let j = 1; j + 1 < k; j++) {
      index[t++] = gpuOfCorner[start];
      index[t++] = gpuOfCorner[start + j];
      index[t++] = gpuOfCorner[start + j + 1];
    }
    start += k;
  }
  const geometry = new BufferGeometry();
  geometry.setAttribute('position', new BufferAttribute(outPositions, 3));
  geometry.setIndex(new BufferAttribute(index, 1));
  const table = (values, keys, dim) => {
    const out = new Float32Array(dim * gpu);
    for (let g = 0; g < gpu; g++) {
      if (keys[g] === NO_VALUE) continue;
      for (let a = 0; a < dim; a++) out[dim * g + a] = values[dim * keys[g] + a];
    }
    return out;
  };
  if (uvs) geometry.setAttribute('uv', new Float32BufferAttribute(table(uvs.values, keyUv, 2), 2));
  if (normals) geometry.setAttribute('normal', new Float32BufferAttribute(table(normals.values, keyNormal, 3), 3));
  else geometry.computeVertexNormals();
  if (mesh.colors) {
    const colors = new Float32Array(3 * gpu);
    const scale = mesh.colors.some((x) => x > 1) ? 1 / 255 : 1; // PLY's bytes
    for (let g = 0; g < gpu; g++)
      for (let a = 0; a < 3; a++) colors[3 * g + a] = mesh.colors[3 * source[g] + a] * scale;
    geometry.setAttribute('color', new Float32BufferAttribute(colors, 3));
  }
  geometry.userData.polygonEdges = buildEdges(mesh);
  geometry.computeBoundingSphere();
  return geometry;
}

// Every polygon edge once, over the decoded positions: a quad wireframe, not a triangle one.
export function buildEdges(mesh) {
  const { positions, faceSizes, corners } = mesh;
  const vertexCount = positions.length / 3;
  const keys = new Float64Array(corners.length); // lo * V + hi, exact below 2^53
  let start = 0;
  let e = 0;
  for (let f = 0; f < faceSizes.length; f++) {
    const k = faceSizes[f];
    for (let j = 0; j < k; j++) {
      const a = corners[start + j];
      const b = corners[start + ((j + 1) % k)];
      keys[e++] = a < b ? a * vertexCount + b : b * vertexCount + a;
    }
    start += k;
  }
  keys.sort();
  let unique = 0;
  for (let i = 0; i < e; i++) if (i === 0 || keys[i] !== keys[i - 1]) unique++;
  const index = vertexCount > 65535 ? new Uint32Array(2 * unique) : new Uint16Array(2 * unique);
  let u = 0;
  for (let i = 0; i < e; i++) {
    if (i > 0 && keys[i] === keys[i - 1]) continue;
    const lo = Math.floor(keys[i] / vertexCount);
    index[u++] = lo;
    index[u++] = keys[i] - lo * vertexCount;
  }
  const edges = new BufferGeometry();
  edges.setAttribute('position', new BufferAttribute(positions, 3));
  edges.setIndex(new BufferAttribute(index, 1));
  return edges;
}

export class QuadzipLoader extends Loader {
  constructor(manager) {
    super(manager);
    this.workerThreshold = 1 << 20;
  }

  load(url, onLoad, onProgress, onError) {
    const loader = new FileLoader(this.manager);
    loader.setPath(this.path);
    loader.setResponseType('arraybuffer');
    loader.setRequestHeader(this.requestHeader);
    loader.setWithCredentials(this.withCredentials);
    loader.load(
      url,
      (buffer) => {
        this.parse(buffer).then(onLoad, (error) => {
          if (onError) onError(error);
          else console.error(error);
          this.manager.itemError(url);
        });
      },
      onProgress,
      onError,
    );
  }

  // An ArrayBuffer of a .qz file -> Promise<BufferGeometry>.
  async parse(buffer) {
    let mesh;
    if (buffer.byteLength > this.workerThreshold && typeof Worker !== 'undefined') {
      mesh = await decodeInWorker(buffer); // it times its own decode, as below
    } else {
      const qz = await decoder();
      const started = performance.now();
      mesh = qz.decode(new Uint8Array(buffer));
      mesh.decodeMs = performance.now() - started;
    }
    const decodeMs = mesh.decodeMs;
    const geometry = buildGeometry(mesh);
    geometry.userData.quadzip = { faceSizes: mesh.faceSizes, vertexCount: mesh.positions.length / 3, decodeMs };
    // read when asked: on the main thread it decodes the stream once more
    Object.defineProperty(geometry.userData.quadzip, 'info', { enumerable: true, get: () => mesh.info });
    return geometry;
  }
}
