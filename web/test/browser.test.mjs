// The viewer in Debian's Chromium (headless, software WebGL), driven by puppeteer-core, against
// a static server on 127.0.0.1 started and stopped here: it reports the counts the CLI reports,
// draws a picture that is not blank (kept in QZ_ARTIFACTS), decodes in a worker, and shows an
// error on the page for a corrupted file.
import assert from 'node:assert/strict';
import { copyFileSync, createReadStream, existsSync, mkdirSync, readFileSync, statSync, writeFileSync } from 'node:fs';
import { createServer } from 'node:http';
import { extname, join, normalize, resolve } from 'node:path';
import { after, before, test } from 'node:test';

import puppeteer from 'puppeteer-core';

import { cliInfo, compressed, corpus, root, work } from './helpers.mjs';

const webDir = join(root, 'web');
const artifacts = process.env.QZ_ARTIFACTS ?? work;
const types = { '.html': 'text/html', '.js': 'text/javascript', '.mjs': 'text/javascript', '.wasm': 'application/wasm',
  '.qz': 'application/octet-stream', '.obj': 'text/plain', '.json': 'application/json' };

let server, browser, base;

before(async () => {
  server = createServer((req, res) => {
    let path = decodeURIComponent(new URL(req.url, 'http://x').pathname);
    // /isolated/...: the same files, cross-origin isolated (shared memory, so threads)
    const isolated = path.startsWith('/isolated/');
    if (isolated) path = path.slice(9);
    const [dir, rel] = path.startsWith('/files/') ? [work, path.slice(7)] : [webDir, path.slice(1)];
    const file = resolve(dir, normalize(rel));
    if (!file.startsWith(dir) || !existsSync(file) || !statSync(file).isFile()) {
      res.writeHead(404).end('not found');
      return;
    }
    const headers = { 'content-type': types[extname(file)] ?? 'application/octet-stream' };
    if (isolated) Object.assign(headers, { 'cross-origin-opener-policy': 'same-origin', 'cross-origin-embedder-policy': 'require-corp' });
    res.writeHead(200, headers);
    createReadStream(file).pipe(res);
  });
  await new Promise((ok) => server.listen(0, '127.0.0.1', ok));
  base = `http://127.0.0.1:${server.address().port}`;
  browser = await puppeteer.launch({
    executablePath: process.env.CHROMIUM ?? '/usr/bin/chromium',
    headless: true,
    protocolTimeout: 60000,
    args: ['--no-sandbox', '--enable-unsafe-swiftshader', '--use-angle=swiftshader', '--disable-gpu-sandbox',
      '--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run',
      '--disable-quic', '--window-size=1000,700'],
  });
});

after(async () => {
  await browser?.close();
  await new Promise((ok) => server?.close(ok));
});

async function view(query) {
  const page = await browser.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  await page.setViewport({ width: 1000, height: 700 });
  await page.goto(`${base}/viewer.html?${query}`, { waitUntil: 'load', timeout: 30000 });
  await page.waitForFunction(() => ['ready', 'error'].includes(window.quadzipViewer?.status), { timeout: 60000 });
  const state = await page.evaluate(() => window.quadzipViewer);
  return { page, state, errors };
}

// The rendered canvas's pixels, read in the page: the share that differs from the background
// and the share of dark (wireframe) pixels.
async function coverage(page) {
  await new Promise((ok) => setTimeout(ok, 300)); // a few animation frames
  return page.evaluate(() => {
    const canvas = document.querySelector('#view canvas');
    const copy = document.createElement('canvas');
    copy.width = canvas.width;
    copy.height = canvas.height;
    const ctx = copy.getContext('2d');
    ctx.drawImage(canvas, 0, 0);
    const px = ctx.getImageData(0, 0, copy.width, copy.height).data;
    const [br, bg, bb] = [px[0], px[1], px[2]];
    let differ = 0, dark = 0;
    for (let i = 0; i < px.length; i += 4) {
      if (Math.abs(px[i] - br) + Math.abs(px[i + 1] - bg) + Math.abs(px[i + 2] - bb) > 30) differ++;
      if (px[i] + px[i + 1] + px[i + 2] < 200) dark++;
    }
    return { differ: differ / (px.length / 4), dark: dark / (px.length / 4) };
  });
}

for (const name of ['vcl_spot_quadrangulated.obj', 'osd_catmark_nonquads.obj', 'draco_bun_zipper.obj']) {
  test(`the viewer shows ${name} with the counts the CLI reports`, async () => {
    const path = compressed(name);
    const { page, state, errors } = await view(`file=/files/${path.split('/').pop()}`);
    try {
      assert.equal(state.status, 'ready', state.error);
      assert.deepEqual(errors, []);
      const info = cliInfo(path);
      assert.equal(state.vertices, info.vertices);
      assert.equal(Object.values(state.faces).reduce((a, b) => a + b, 0), info.faces);
      assert.equal(state.info.bytes_total, info.bytes_total);
      const panel = await page.$eval('#facts', (e) => e.textContent);
      assert.match(panel, new RegExp(info.vertices.toLocaleString('en-US')));
      const { differ, dark } = await coverage(page);
      assert.ok(differ > 0.05 && differ < 0.95, `mesh covers ${differ}`);
      assert.ok(dark > 0.002, `wireframe ${dark}`);
      if (name.startsWith('vcl_spot')) {
        mkdirSync(artifacts, { recursive: true });
        await page.screenshot({ path: join(artifacts, 'viewer.png') });
      }
    } finally {
      await page.close();
    }
  });
}

test('a large file is decoded in a worker, with the same counts', async () => {
  const path = compressed('alec_horse.obj');
  const { page, state } = await view(`file=/files/${path.split('/').pop()}&worker=always`);
  try {
    assert.equal(state.status, 'ready', state.error);
    assert.equal(state.vertices, cliInfo(path).vertices);
    assert.equal(state.worker, true);
  } finally {
    await page.close();
  }
});

test('a stream in parts is drawn part by part while it downloads', async () => {
  const path = compressed('alec_nefertiti.obj', '-q', '14', '--part-faces', '8000');
  const info = cliInfo(path);
  assert.ok(info.parts >= 6, `${info.parts} parts`);
  const { page, state, errors } = await view(`file=/files/${path.split('/').pop()}`);
  try {
    assert.equal(state.status, 'ready', state.error);
    assert.deepEqual(errors, []);
    assert.equal(state.progressive.parts, info.parts);
    assert.ok(state.progressive.drawn >= 2, `${state.progressive.drawn} interim drawings`);
    assert.equal(state.vertices, info.vertices);
    const { differ } = await coverage(page);
    assert.ok(differ > 0.05 && differ < 0.95, `mesh covers ${differ}`);
  } finally {
    await page.close();
  }
});

test('a cross-origin isolated page decodes a stream in parts on threads, as on one', async () => {
  const path = compressed('alec_nefertiti.obj', '-q', '14', '--part-faces', '8000');
  const info = cliInfo(path);
  const page = await browser.newPage();
  try {
    await page.goto(`${base}/isolated/viewer.html`, { waitUntil: 'load', timeout: 30000 });
    const got = await page.evaluate(async (file) => {
      const { default: createQuadzip } = await import('/isolated/dist/quadzip.mjs');
      const bytes = new Uint8Array(await (await fetch(`/isolated/files/${file}`)).arrayBuffer());
      const digest = (m) => {
        let h = 0;
        for (const a of [new Uint32Array(m.positions.buffer), m.faceSizes, m.corners])
          for (let i = 0; i < a.length; i++) h = (Math.imul(h, 31) + a[i]) | 0;
        return h;
      };
      const threaded = await createQuadzip();
      const one = await createQuadzip({ threads: 1 });
      const m = threaded.decode(bytes);
      let refused = '';
      try {
        threaded.decode(bytes.subarray(0, bytes.length >> 1));
      } catch (e) {
        refused = e.message;
      }
      return { isolated: globalThis.crossOriginIsolated, threads: threaded.threads, vertices: m.positions.length / 3,
        faces: m.faceSizes.length, same: digest(m) === digest(one.decode(bytes)), refused,
        again: digest(threaded.decode(bytes)) === digest(m) };
    }, path.split('/').pop());
    assert.equal(got.isolated, true);
    assert.ok(got.threads >= 2, `${got.threads} threads`);
    assert.equal(got.vertices, info.vertices);
    assert.equal(got.faces, info.faces);
    assert.ok(got.same, 'the threaded decode gives the one-thread mesh');
    assert.match(got.refused, /^quadzip: .*truncated/);
    assert.ok(got.again, 'decoding goes on after an error');
  } finally {
    await page.close();
  }
});

test('a corrupted file shows its error on the page', async () => {
  const good = readFileSync(compressed('osd_catmark_bishop.obj'));
  writeFileSync(join(work, 'broken.qz'), good.subarray(0, good.length - 100));
  const { page, state } = await view('file=/files/broken.qz');
  try {
    assert.equal(state.status, 'error');
    const shown = await page.$eval('#error', (e) => e.textContent);
    assert.match(shown, /broken\.qz: quadzip: .*truncated/);
  } finally {
    await page.close();
  }
});

test('an OBJ opens beside the decoded mesh', async () => {
  copyFileSync(corpus('osd_catmark_nonquads.obj'), join(work, 'nonquads.obj'));
  const path = compressed('osd_catmark_nonquads.obj');
  const { page, state } = await view(`file=/files/${path.split('/').pop()}&obj=/files/nonquads.obj`);
  try {
    assert.equal(state.status, 'ready', state.error);
    await page.waitForFunction(() => window.quadzipViewer.original > 0, { timeout: 30000 });
    assert.equal(await page.evaluate(() => window.quadzipViewer.original), 1);
  } finally {
    await page.close();
  }
});
