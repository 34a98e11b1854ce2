// What the web tests share: the CLI and the corpus, .qz files made from it, and an OBJ reader
// for what `quadzip decompress` writes (to compare the WebAssembly decoder with it exactly).
import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
export const root = resolve(here, '..', '..');
export const cli = process.env.QZ_CLI ?? join(root, 'build', 'quadzip');
export const corpusDir = process.env.QZ_CORPUS_DIR ?? resolve(root, '..', 'shared', 'corpus');
export const goldenDir = join(root, 'tests', 'golden');
export const work = mkdtempSync(join(tmpdir(), 'qz-web-'));

export function corpus(name) {
  const path = join(corpusDir, name);
  if (!existsSync(path)) throw new Error(`corpus not found at ${corpusDir}`);
  return path;
}

export function run(...args) {
  return execFileSync(cli, args, { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] });
}

// A .qz of a corpus file, with the CLI's options; returns its path.
export function compressed(name, ...options) {
  const out = join(work, `${name.replace(/\.\w+$/, '')}${options.join('').replace(/[^\w]/g, '_')}.qz`);
  if (!existsSync(out)) run('compress', corpus(name), '-o', out, '-f', ...options);
  return out;
}

// `quadzip info --json` without "file".
export function cliInfo(path) {
  const info = JSON.parse(run('info', '--json', path));
  delete info.file;
  return info;
}

// The OBJ `quadzip decompress` writes, as the decoder's arrays (1-based indices made 0-based).
export function decompressed(path) {
  const obj = join(work, 'decompressed.obj');
  run('decompress', path, '-o', obj, '-f');
  const text = readFileSync(obj, 'utf8');
  const v = [], c = [], vt = [], vn = [], sizes = [], corners = [], uvIdx = [], nIdx = [];
  let sawUv = false, sawN = false;
  for (const line of text.split('\n')) {
    const w = line.trim().split(/\s+/);
    if (w[0] === 'v') {
      v.push(...w.slice(1, 4).map(Number));
      if (w.length >= 7) c.push(...w.slice(4, 7).map(Number));
    } else if (w[0] === 'vt') vt.push(Number(w[1]), Number(w[2]));
    else if (w[0] === 'vn') vn.push(Number(w[1]), Number(w[2]), Number(w[3]));
    else if (w[0] === 'f') {
      sizes.push(w.length - 1);
      for (const token of w.slice(1)) {
        const [a, b, n] = token.split('/');
        corners.push(Number(a) - 1);
        uvIdx.push(b ? Number(b) - 1 : 0xffffffff);
        nIdx.push(n ? Number(n) - 1 : 0xffffffff);
        sawUv ||= Boolean(b);
        sawN ||= Boolean(n);
      }
    }
  }
  const mesh = { positions: new Float32Array(v), faceSizes: new Uint32Array(sizes), corners: new Uint32Array(corners) };
  if (sawUv) mesh.uvs = { values: new Float32Array(vt), indices: new Uint32Array(uvIdx) };
  if (sawN) mesh.normals = { values: new Float32Array(vn), indices: new Uint32Array(nIdx) };
  if (c.length) mesh.colors = new Float32Array(c);
  return mesh;
}

export const bitsOf = (a) => Array.from(new Uint32Array(a.buffer, a.byteOffset, a.length));
