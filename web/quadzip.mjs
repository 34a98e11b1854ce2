// quadzip's decoder for browsers, workers and Node: the C++ decoder in WebAssembly.
//
//   import createQuadzip from './quadzip.mjs';
//   const qz = await createQuadzip();
//   const m = qz.decode(bytes);            // bytes: a Uint8Array (or ArrayBuffer) of a .qz file
//   m.positions                            // Float32Array, x y z per vertex
//   m.faceSizes, m.corners                 // Uint32Array: corners per face; vertex per corner
//   m.uvs, m.normals                       // { values: Float32Array, indices: Uint32Array } or undefined
//   m.colors                               // Float32Array, r g b per vertex, or undefined
//   m.info                                 // the object `quadzip info --json` prints (computed
//                                          // when first read: it decodes the stream once more)
//
// Vertices and faces come in the order `quadzip decompress` writes them. A bad stream throws an
// Error with the library's message; the decoder stays usable afterwards.
//
// Threads: createQuadzip({ threads }) (unset or 0: the cores, at most 8, where shared memory
// is allowed: Node, and pages or workers that are cross-origin isolated; elsewhere 1). With
// more than one, decode() runs a stream in parts (large meshes) on a pool of workers, the
// threaded build in ./threads/, giving the same mesh; qz.threads says how many it got.
//
// While the bytes arrive (a download: progressive display), part by part:
//   await qz.decodeStream(response /* a fetch Response, ReadableStream or async iterable */,
//                         (part) => { ... });
//   const s = qz.streamDecoder(onPart); s.feed(chunk); ...; s.finish();
// part: { index, count, firstVertex, firstFace, positions, faceSizes, corners } with corners
// naming vertices of this part or earlier ones (global ids), in the order decode() gives them.
// Streams whose mesh needs the whole of it (texture coordinates, normals, colours, metadata, a
// repair section) throw: decode() them. The checksum is checked at finish().
import createQuadzipWasm from './quadzip_wasm.mjs';

const NO_VALUE = 0xffffffff; // a corner without a texture coordinate or normal

const isNode = typeof process === 'object' && process.versions != null && process.versions.node != null;

async function loadWasm(url) {
  if (isNode) {
    // Emscripten 3.1.6 would hand Node 20's fetch a file path: read the file ourselves
    const { readFile } = await import('node:fs/promises');
    return new Uint8Array(await readFile(url));
  }
  const response = await fetch(url);
  if (!response.ok) throw new Error(`quadzip: cannot load ${url}: HTTP ${response.status}`);
  return new Uint8Array(await response.arrayBuffer());
}

// How many threads decode() takes unless told: shared memory is what a pool of workers needs.
async function defaultThreads() {
  let cores = 1;
  if (isNode) {
    const os = await import('node:os');
    cores = os.availableParallelism?.() ?? os.cpus().length;
  } else if (globalThis.crossOriginIsolated === true && typeof SharedArrayBuffer === 'function') {
    cores = globalThis.navigator?.hardwareConcurrency ?? 1;
  }
  return Math.max(1, Math.min(8, cores));
}

// The threaded module with `workers` workers, started from its compiled code; its workers are
// let go of in Node (they would keep the process alive). Rejects if the workers do not start
// within `ms` (a page whose policy forbids them, say): decode() then stays on one thread.
async function startThreaded(compiled, workers, ms = 10000) {
  const { default: createThreaded } = await import('./threads/quadzip_wasm.mjs');
  let timer;
  const timeout = new Promise((_, reject) => {
    timer = setTimeout(() => reject(new Error('quadzip: the decoding workers did not start')), ms);
  });
  try {
    const module = await Promise.race([
      createThreaded({
        qzWorkers: workers,
        wasmBinary: new Uint8Array(0),
        instantiateWasm(imports, done) {
          WebAssembly.instantiate(compiled, imports).then((instance) => done(instance, compiled));
          return {};
        },
      }),
      timeout,
    ]);
    if (isNode) for (const w of module.PThread.unusedWorkers) w.unref();
    return module;
  } finally {
    clearTimeout(timer);
  }
}

// One instance of the module, made synchronously from the compiled code: after an abort (a
// stream asking for more memory than the decoder may take) the next decode() gets a new one.
function instantiate(compiled) {
  const module = {
    wasmBinary: new Uint8Array(0),
    instantiateWasm(imports, done) {
      done(new WebAssembly.Instance(compiled, imports));
      return {};
    },
  };
  createQuadzipWasm(module); // with instantiateWasm answering at once, `module` is ready on return
  if (typeof module._qz_decode !== 'function') throw new Error('quadzip: the WebAssembly module did not start');
  return module;
}

// A view of the module's memory as it is now: the threaded module's memory is shared, and a
// worker that grows it leaves the module's own views short.
function heap(module, Type) {
  const buffer = module.wasmMemory ? module.wasmMemory.buffer : module.HEAPU8.buffer;
  return new Type(buffer);
}

function cString(module, pointer) {
  const bytes = heap(module, Uint8Array);
  let end = pointer;
  while (bytes[end] !== 0) end++;
  return new TextDecoder().decode(bytes.slice(pointer, end)); // a copy: not of shared memory
}

// A copy out of the module's memory (which the next call may move or free).
function copyOut(module, Type, pointer, count) {
  if (count === 0) return new Type(0);
  return heap(module, Type).slice(pointer >>> 2, (pointer >>> 2) + count);
}

function readMesh(module, result, info) {
  const q = module;
  const vertices = q._qz_vertex_count(result);
  const faces = q._qz_face_count(result);
  const cornerCount = q._qz_corner_count(result);
  const positions = copyOut(q, Float32Array, q._qz_positions(result), 3 * vertices);
  // Face sizes straight from the offsets in the module's memory (no copy of the offsets).
  const faceSizes = new Uint32Array(faces);
  if (faces) {
    const offsets = heap(q, Uint32Array);
    const base = q._qz_face_offsets(result) >>> 2;
    for (let f = 0; f < faces; f++) faceSizes[f] = offsets[base + f + 1] - offsets[base + f];
  }
  const mesh = {
    positions,
    faceSizes,
    corners: copyOut(q, Uint32Array, q._qz_corners(result), cornerCount),
  };
  let facts = null;
  Object.defineProperty(mesh, 'info', { enumerable: true, get: () => (facts ??= info()) });
  if (q._qz_has_uvs(result)) {
    mesh.uvs = {
      values: copyOut(q, Float32Array, q._qz_uvs(result), 2 * q._qz_uv_count(result)),
      indices: copyOut(q, Uint32Array, q._qz_uv_indices(result), cornerCount),
    };
  }
  if (q._qz_has_normals(result)) {
    mesh.normals = {
      values: copyOut(q, Float32Array, q._qz_normals(result), 3 * q._qz_normal_count(result)),
      indices: copyOut(q, Uint32Array, q._qz_normal_indices(result), cornerCount),
    };
  }
  if (q._qz_has_colors(result)) mesh.colors = copyOut(q, Float32Array, q._qz_colors(result), 3 * vertices);
  return mesh;
}

export { NO_VALUE };

// Runs entry(data, n, ...args) in module q on a copy of bytes; returns what read() makes of the
// result. An abort or a trap is thrown as a Trap: that instance's memory is not to be trusted.
class Trap extends Error {}
function run(q, entry, bytes, args, read) {
  let data = 0;
  let result = 0;
  try {
    data = q._malloc(Math.max(bytes.length, 1));
    if (!data) throw new RangeError('no memory');
    heap(q, Uint8Array).set(bytes, data);
    result = q[entry](data, bytes.length, ...args);
    if (!result) throw new RangeError('no memory');
    const error = cString(q, q._qz_error(result));
    if (error) throw new Error(`quadzip: ${error}`);
    return read(q, result);
  } catch (e) {
    if (e instanceof Error && e.message.startsWith('quadzip: ')) throw e;
    data = result = 0;
    throw new Trap(`quadzip: out of memory decoding ${bytes.length} bytes (the decoder may take at most 2 GB)`);
  } finally {
    if (result) q._qz_free(result);
    if (data) q._free(data);
  }
}

export default async function createQuadzip(options = {}) {
  const wasmUrl = options.wasmUrl ?? new URL('./quadzip_wasm.wasm', import.meta.url);
  const binary = options.wasmBinary ?? (await loadWasm(wasmUrl));
  const compiled = await WebAssembly.compile(binary);
  let module = instantiate(compiled);

  // The threaded module, when asked for (or by default where it can run); null while it
  // restarts after a trap, when decode() runs on the one-thread module meanwhile.
  let threads = options.threads >= 1 ? Math.floor(options.threads) : await defaultThreads(); // 0: the cores, as in C++
  let threaded = null;
  let restart = null;
  if (threads > 1) {
    try {
      const url = options.threadsWasmUrl ?? new URL('./threads/quadzip_wasm.wasm', import.meta.url);
      const threadedCompiled = await WebAssembly.compile(await loadWasm(url));
      restart = async () => {
        threaded = await startThreaded(threadedCompiled, threads - 1);
      };
      await restart();
    } catch (e) {
      if (options.threads > 1) throw new Error(`quadzip: no threads here (${e.message})`);
      threads = 1; // by default only where they start
    }
  }

  // Runs qz_decode or qz_inspect on bytes in the one-thread module; after a trap the next call
  // gets a new instance.
  function call(entry, bytes, read) {
    try {
      return run(module, entry, bytes, entry === '_qz_decode' ? [1] : [], read);
    } catch (e) {
      if (e instanceof Trap) module = instantiate(compiled);
      throw e;
    }
  }

  // decode() on the threads where there are; after a trap there, on one thread until the
  // threaded module has restarted (its workers start asynchronously).
  function decodeBytes(bytes, read) {
    if (!threaded) return call('_qz_decode', bytes, read);
    const q = threaded;
    try {
      return run(q, '_qz_decode', bytes, [threads], read);
    } catch (e) {
      if (e instanceof Trap) {
        threaded = null;
        q.PThread.terminateAllThreads();
        restart().catch(() => {});
      }
      throw e;
    }
  }

  const inspect = (bytes) => call('_qz_inspect', bytes, (q, r) => JSON.parse(cString(q, q._qz_info_json(r))));

  // A StreamDecoder in the module; its parts handed to onPart after each call.
  function streamDecoder(onPart) {
    const owner = module; // an abort replaces the module: this stream then cannot go on
    let handle = owner._qz_stream_new();
    if (!handle) throw new Error('quadzip: out of memory starting a stream');
    let failure = null;
    const fail = (message) => {
      failure = new Error(`quadzip: ${message}`);
      if (handle && module === owner) owner._qz_stream_free(handle);
      handle = 0;
      throw failure;
    };
    const drain = () => {
      const q = owner;
      while (q._qz_stream_ready(handle) > 0) {
        const part = {
          index: q._qz_part_index(handle),
          count: q._qz_part_count(handle),
          firstVertex: q._qz_part_first_vertex(handle),
          firstFace: q._qz_part_first_face(handle),
          positions: copyOut(q, Float32Array, q._qz_part_positions(handle), 3 * q._qz_part_vertex_count(handle)),
          faceSizes: copyOut(q, Uint32Array, q._qz_part_face_sizes(handle), q._qz_part_face_count(handle)),
          corners: copyOut(q, Uint32Array, q._qz_part_corners(handle), q._qz_part_corner_count(handle)),
        };
        q._qz_stream_pop(handle);
        onPart(part);
      }
    };
    // Runs step() (qz_stream_feed or _finish) and hands out what it decoded.
    const run = (step) => {
      if (failure) throw failure;
      if (module !== owner) fail('the decoder was restarted after an error; start the stream again');
      let status;
      try {
        status = step();
      } catch (e) {
        module = instantiate(compiled); // an abort: this instance's memory is gone
        fail('out of memory decoding the stream (the decoder may take at most 2 GB)');
      }
      if (status !== 0) fail(cString(owner, owner._qz_stream_error(handle)));
      drain();
    };
    let finished = false;
    return {
      feed(input) {
        const bytes = input instanceof Uint8Array ? input : new Uint8Array(input);
        run(() => {
          const data = owner._malloc(Math.max(bytes.length, 1));
          if (!data) throw new RangeError('no memory');
          heap(owner, Uint8Array).set(bytes, data);
          try {
            return owner._qz_stream_feed(handle, data, bytes.length);
          } finally {
            owner._free(data);
          }
        });
      },
      finish() {
        run(() => owner._qz_stream_finish(handle));
        finished = true;
        owner._qz_stream_free(handle);
        handle = 0;
        failure = new Error('quadzip: the stream is finished');
      },
      get finished() {
        return finished;
      },
    };
  }

  // Reads a fetch Response, a ReadableStream or an async iterable of byte chunks to its end,
  // handing each part to onPart as soon as it is decoded.
  async function decodeStream(source, onPart) {
    const s = streamDecoder(onPart);
    const body = source?.body ?? source;
    if (body && typeof body.getReader === 'function') {
      const reader = body.getReader();
      for (;;) {
        const { done, value } = await reader.read();
        if (done) break;
        s.feed(value);
      }
    } else {
      for await (const chunk of body) s.feed(chunk);
    }
    s.finish();
  }
  return {
    version: cString(module, module._qz_version()),
    get threads() {
      return threads;
    },
    decode(input) {
      const bytes = input instanceof Uint8Array ? input : new Uint8Array(input);
      const kept = bytes.slice(); // for info, should it be read after the caller reuses its buffer
      return decodeBytes(bytes, (q, r) => readMesh(q, r, () => inspect(kept)));
    },
    // The stream's facts alone, as `quadzip info --json` prints them (without "file").
    inspect(input) {
      return inspect(input instanceof Uint8Array ? input : new Uint8Array(input));
    },
    streamDecoder,
    decodeStream,
  };
}
