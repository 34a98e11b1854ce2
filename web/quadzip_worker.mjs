// A module worker that decodes one .qz file off the main thread (QuadzipLoader uses it for
// large files): receives the file's ArrayBuffer, posts back the decoded mesh (its arrays
// transferred, not copied) or { error }.
import createQuadzip from './dist/quadzip.mjs';

const decoder = createQuadzip();

self.onmessage = async (event) => {
  try {
    const started = performance.now();
    const mesh = (await decoder).decode(new Uint8Array(event.data));
    mesh.decodeMs = performance.now() - started;
    const transfer = [mesh.positions.buffer, mesh.faceSizes.buffer, mesh.corners.buffer];
    for (const a of [mesh.uvs, mesh.normals]) if (a) transfer.push(a.values.buffer, a.indices.buffer);
    if (mesh.colors) transfer.push(mesh.colors.buffer);
    self.postMessage(mesh, transfer);
  } catch (e) {
    self.postMessage({ error: e.message });
  }
};
