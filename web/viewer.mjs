// The viewer page: a .qz file shaded with its polygon wireframe, orbit controls, and a panel of
// what the file holds (vertices, faces by degree, bytes and bits per vertex of each section,
// decode time). A ?file=URL stream in parts is drawn part by part while it downloads.
// `window.quadzipViewer` tells scripts (the browser tests) how it went.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { OBJLoader } from 'three/addons/loaders/OBJLoader.js';

import { QuadzipLoader, buildGeometry, decoder } from './QuadzipLoader.js';

const state = (window.quadzipViewer = {
  status: 'idle', error: '', info: null, faces: null, vertices: 0, decodeMs: 0, worker: false, original: 0,
  progressive: { parts: 0, drawn: 0 } });
const params = new URLSearchParams(location.search);
const $ = (id) => document.getElementById(id);

const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio);
$('view').appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xe8e9ec);
const camera = new THREE.PerspectiveCamera(40, 1, 0.001, 1000);
const controls = new OrbitControls(camera, renderer.domElement);
scene.add(new THREE.HemisphereLight(0xffffff, 0x667788, 1.6));
const sun = new THREE.DirectionalLight(0xffffff, 1.8);
scene.add(sun);
const surface = new THREE.MeshStandardMaterial({ color: 0xc9cfd8, roughness: 0.65, metalness: 0.0,
  polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1, side: THREE.DoubleSide });
const lines = new THREE.LineBasicMaterial({ color: 0x1c2230 });
let shown = new THREE.Group();
let original = null;
scene.add(shown);

function resize() {
  const w = window.innerWidth;
  const h = window.innerHeight;
  renderer.setSize(w, h);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
}
window.addEventListener('resize', resize);
resize();

function frame(object) {
  const box = new THREE.Box3().setFromObject(object);
  const size = box.getSize(new THREE.Vector3()).length() || 1;
  const center = box.getCenter(new THREE.Vector3());
  controls.target.copy(center);
  camera.position.copy(center).add(new THREE.Vector3(0.55, 0.45, 0.85).multiplyScalar(size * 1.25));
  camera.near = size / 1000;
  camera.far = size * 100;
  camera.updateProjectionMatrix();
  sun.position.copy(camera.position).add(new THREE.Vector3(size, size, 0));
  controls.update();
}

const row = (name, value, cls = '') => `<tr class="${cls}"><td>${name}</td><td>${value}</td></tr>`;
const number = (n) => Number(n).toLocaleString('en-US');
const degreeName = (k) => ({ 3: 'triangles', 4: 'quads' })[k] ?? `${k}-gons`;

function showFacts(name, geometry) {
  const { info, faceSizes, vertexCount, decodeMs } = geometry.userData.quadzip;
  const byDegree = new Map();
  for (const k of faceSizes) byDegree.set(k, (byDegree.get(k) ?? 0) + 1);
  const faces = Object.fromEntries([...byDegree].sort((a, b) => a[0] - b[0]));
  const bpv = (bytes) => (vertexCount ? ((8 * bytes) / vertexCount).toFixed(2) : '0');
  let html = row('vertices', number(vertexCount));
  for (const [k, n] of Object.entries(faces)) html += row(degreeName(Number(k)), number(n));
  html += row('file', `${number(info.bytes_total)} B · ${bpv(info.bytes_total)} bpv`);
  for (const [key, label] of [['bytes_connectivity', 'connectivity'], ['bytes_geometry', 'geometry'],
    ['bytes_attributes', 'UVs and normals'], ['bytes_container', 'container and tags']]) {
    if (info[key]) html += row(`&nbsp;&nbsp;${label}`, `${number(info[key])} B · ${bpv(info[key])} bpv`, 'section');
  }
  html += row('format', `${info.format_version}${info.method ? ` (${info.method})` : ''}`);
  html += row('geometry', info.geometry_mode);
  html += row('decode', `${decodeMs.toFixed(1)} ms`);
  $('file').textContent = name;
  $('facts').innerHTML = html;
  Object.assign(state, { info, faces, vertices: vertexCount, decodeMs });
}

function show(geometry) {
  scene.remove(shown);
  shown = new THREE.Group();
  shown.add(new THREE.Mesh(geometry, surface));
  const wire = new THREE.LineSegments(geometry.userData.polygonEdges, lines);
  wire.visible = $('wire').checked;
  shown.add(wire);
  scene.add(shown);
}

// The parts decoded so far as one mesh (a part's corners name its own or earlier vertices).
function drawParts(parts, first) {
  const join = (key, Type) => {
    const out = new Type(parts.reduce((n, p) => n + p[key].length, 0));
    let at = 0;
    for (const p of parts) out.set(p[key], at), (at += p[key].length);
    return out;
  };
  show(buildGeometry({ positions: join('positions', Float32Array), faceSizes: join('faceSizes', Uint32Array),
    corners: join('corners', Uint32Array) }));
  if (first) frame(shown);
  $('file').textContent = `${parts.length} of ${parts[0].count} parts`;
}

// ?file=URL: while the bytes arrive, a stream in parts is drawn as its parts decode (at most
// every 100 ms); at the end the whole file is decoded as a dropped one is, for its panel. The
// streaming decoder's errors are left to that decode, which names them the same way.
async function fetchQz(url) {
  const response = await fetch(url);
  if (!response.ok) throw new Error(`HTTP ${response.status}`);
  state.status = 'loading';
  const chunks = [], parts = [];
  let streaming = true, lastDraw = 0;
  const qz = await decoder();
  const stream = qz.streamDecoder((part) => {
    parts.push(part);
    state.progressive.parts = part.count;
    const now = performance.now();
    if (part.count > 1 && (parts.length === 1 || now - lastDraw > 100 || part.index === part.count - 1)) {
      drawParts(parts, parts.length === 1);
      lastDraw = performance.now();
      state.progressive.drawn++;
    }
  });
  const reader = response.body.getReader();
  for (;;) {
    const { done, value } = await reader.read();
    if (done) break;
    chunks.push(value);
    if (streaming) {
      try {
        stream.feed(value);
      } catch {
        streaming = false; // e.g. a stream with UVs, which needs the whole mesh
      }
    }
    await new Promise((ok) => setTimeout(ok, 0)); // let the page draw
  }
  if (streaming) {
    try {
      stream.finish();
    } catch {
      /* named by the whole decode below */
    }
  }
  const bytes = new Uint8Array(chunks.reduce((n, c) => n + c.length, 0));
  let at = 0;
  for (const c of chunks) bytes.set(c, at), (at += c.length);
  await openQz(url.split('/').pop(), bytes.buffer, state.progressive.drawn === 0);
}

async function openQz(name, buffer, reframe = true) {
  state.status = 'loading';
  $('error').textContent = '';
  try {
    const loader = new QuadzipLoader();
    if (params.get('worker') === 'always') loader.workerThreshold = 0;
    state.worker = buffer.byteLength > loader.workerThreshold; // before parse() hands the buffer over
    const geometry = await loader.parse(buffer);
    show(geometry);
    showFacts(name, geometry);
    placeOriginal();
    if (reframe || original) frame(original ? new THREE.Group().add(shown.clone(), original.clone()) : shown);
    state.status = 'ready';
  } catch (e) {
    $('file').textContent = name;
    $('facts').innerHTML = '';
    $('error').textContent = `${name}: ${e.message}`;
    Object.assign(state, { status: 'error', error: e.message });
  }
}

// An OBJ beside the decoded mesh (to its right), to compare original and decoded.
function placeOriginal() {
  if (!original) return;
  const box = new THREE.Box3().setFromObject(shown);
  const width = box.getSize(new THREE.Vector3()).x;
  original.position.set(width * 1.15, 0, 0);
}

function openObj(text) {
  if (original) scene.remove(original);
  original = new OBJLoader().parse(text);
  original.traverse((o) => {
    if (o.isMesh) o.material = new THREE.MeshStandardMaterial({ color: 0xd8c9b0, roughness: 0.7, side: THREE.DoubleSide });
  });
  scene.add(original);
  placeOriginal();
  state.original = 1;
}

$('open').addEventListener('change', async (e) => {
  const file = e.target.files[0];
  if (file) await openQz(file.name, await file.arrayBuffer());
});
$('open-obj').addEventListener('change', async (e) => {
  const file = e.target.files[0];
  if (file) openObj(await file.text());
});
$('wire').addEventListener('change', (e) => {
  shown.children.filter((c) => c.isLineSegments).forEach((c) => (c.visible = e.target.checked));
});
window.addEventListener('dragover', (e) => {
  e.preventDefault();
  document.body.classList.add('dragging');
});
window.addEventListener('dragleave', () => document.body.classList.remove('dragging'));
window.addEventListener('drop', async (e) => {
  e.preventDefault();
  document.body.classList.remove('dragging');
  for (const file of e.dataTransfer.files) {
    if (file.name.toLowerCase().endsWith('.obj')) openObj(await file.text());
    else await openQz(file.name, await file.arrayBuffer());
  }
});

renderer.setAnimationLoop(() => {
  controls.update();
  renderer.render(scene, camera);
});

if (params.get('obj')) fetch(params.get('obj')).then((r) => r.text()).then(openObj);
if (params.get('file')) {
  const url = params.get('file');
  fetchQz(url).catch((e) => {
    $('error').textContent = `${url}: ${e.message}`;
    Object.assign(state, { status: 'error', error: e.message });
  });
}
