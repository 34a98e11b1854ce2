"""quadzip: lossless compression of quad-dominant polygon meshes, from Python.

    >>> import numpy as np, quadzip
    >>> data = quadzip.encode(vertices, faces)          # (V, 3) floats, (F, k) ints -> bytes
    >>> mesh = quadzip.decode(data)
    >>> mesh.vertices, mesh.faces                       # numpy arrays (decoder's order)

Faces come back as the same oriented cycles of vertices, positions bit for bit (float32) unless
``bits`` quantizes them; the order of vertices and faces is the codec's, and a face may start at
another corner (see README: "What comes back"). Mixed face degrees travel as a pair
``(face_sizes, corners)``. Texture coordinates and normals travel as ``(values,
corner_indices)`` pairs, like OBJ's ``vt``/``vn`` (one index per corner; negative: none).

Bad input of any kind raises :class:`quadzip.Error` (a ``ValueError``) with the library's
message, never a crash. The GIL is released while a mesh is coded, so threads run in parallel.
"""

from __future__ import annotations

import json
import os
import warnings
from typing import Callable, Optional, Sequence, Tuple, Union

import numpy as np

from . import _quadzip

Error = _quadzip.Error
__version__: str = _quadzip.__version__
#: The format version this build writes, e.g. "13.7" (kFormatMajor.kFormatMinor).
format_version: str = _quadzip.format_version

__all__ = ["Error", "Mesh", "encode", "PartEncoder", "decode", "decode_parts", "StreamDecoder", "inspect", "read", "write", "__version__",
           "format_version"]

ArrayPair = Tuple[np.ndarray, np.ndarray]


class Mesh:
    """A decoded polygon mesh.

    Attributes:
        vertices: (V, 3) float32 positions.
        face_sizes: (F,) uint32 corner count of each face.
        corners: (sum of face_sizes,) uint32 vertex index of each corner, face after face.
        uv: ``(values (T, 2) float32, corner_indices (C,) uint32)`` or None; an index of
            0xFFFFFFFF means the corner has none.
        normals: ``(values (N, 3) float32, corner_indices (C,) uint32)`` or None.
        colors: (V, 3) float32 vertex colours as the file had them, or None.
        tags: ``(table, face_indices (F,) uint32)`` or None: OBJ's ``o``/``g``/``usemtl``/``s``
            in effect at each face, the table a list of dicts with the keys "object", "group"
            (all its names), "material" and "smoothing" ("" where the file says none; ``s 0``
            reads as "off").
        material_libraries: the file's ``mtllib`` lines (a list of str).
    """

    def __init__(self, vertices, face_sizes, corners, uv=None, normals=None, colors=None, tags=None,
                 material_libraries=(), *, source=None):
        self.vertices = vertices
        self.face_sizes = face_sizes
        self.corners = corners
        self.uv = uv
        self.normals = normals
        self.colors = colors
        self.tags = tags
        self.material_libraries = list(material_libraries)
        self._source = source  # the .qz bytes, for info
        self._info = None

    @property
    def faces(self) -> np.ndarray:
        """(F, k) array when every face has k corners; else a ValueError (use face_sizes/corners)."""
        if len(self.face_sizes) == 0:
            return np.zeros((0, 0), dtype=np.uint32)
        k = int(self.face_sizes[0])
        if not np.all(self.face_sizes == k):
            degrees = sorted(set(int(d) for d in np.unique(self.face_sizes)))
            raise ValueError(f"faces of several degrees {degrees}: use mesh.face_sizes and mesh.corners")
        return self.corners.reshape(-1, k)

    @property
    def info(self) -> dict:
        """The facts of the stream the mesh was decoded from, with `quadzip info --json`'s keys."""
        if self._info is None:
            if self._source is None:
                raise ValueError("this mesh was not decoded from a .qz stream")
            self._info = inspect(self._source)
        return self._info

    def __repr__(self) -> str:
        return f"<quadzip.Mesh {len(self.vertices)} vertices, {len(self.face_sizes)} faces>"


def _mesh(d: dict, source=None) -> Mesh:
    return Mesh(d["vertices"], d["face_sizes"], d["corners"], d.get("uv"), d.get("normals"), d.get("colors"),
                d.get("tags"), d.get("material_libraries", ()), source=source)


def _face_arrays(mesh: Mesh):
    return (mesh.face_sizes, mesh.corners)


def _extras(mesh: Mesh) -> dict:
    return dict(uv=mesh.uv, normals=mesh.normals, colors=mesh.colors, tags=mesh.tags,
                material_libraries=mesh.material_libraries)


def encode(vertices, faces, *, uv: Optional[ArrayPair] = None, normals: Optional[ArrayPair] = None,
           colors=None, tags=None, material_libraries: Sequence[str] = (), bits: Optional[int] = None, uv_bits: Optional[int] = None, normal_bits: Optional[int] = None,
           color_bits: Optional[int] = None, residuals: str = "auto", strict: bool = False, threads: int = 1,
           part_faces: Optional[int] = None, on_part=None) -> bytes:
    """Compresses a polygon mesh into .qz bytes.

    Args:
        vertices: (V, 3) floats; float32 values are kept bit for bit when ``bits`` is None
            (float64 input is rounded to float32 first).
        faces: a (F, k) integer array (every face of degree k), or a pair
            ``(face_sizes, corners)`` of 1-D integer arrays for mixed degrees.
        uv, normals: ``(values, corner_indices)`` pairs: (T, 2) / (N, 3) floats and one index per
            corner (negative: the corner has none), like OBJ's ``vt`` / ``vn``.
        colors: (V, 3) floats, one colour per vertex, kept exactly (unless ``color_bits``).
        tags: ``(table, face_indices)`` as :attr:`Mesh.tags` (a list of dicts with the keys
            object, group, material, smoothing, and one index into it per face).
        material_libraries: ``mtllib`` names, written back into OBJ.
        bits: quantize positions to this many bits (1..30) on the bounding box; None: lossless.
        uv_bits, normal_bits: the same for texture coordinates and normals (octahedral).
        color_bits: 8: colours as bytes (k / 255 for colours in [0, 1], within 1/510; whole
            numbers 0..255 for byte-scale ones); None: exact.
        residuals: "auto" (default), "adaptive" or "tables" (see ``quadzip compress --help``).
        strict: refuse messy input (non-manifold, mis-oriented) instead of coding it exactly.
        threads: threads coding a large mesh's parts at once (0: one per core). The bytes are
            the same for every count.
        part_faces: a mesh of more than twice this many faces is coded in parts that encode and
            decode in parallel (default 32768; 0: never).
        on_part: for progress, ``on_part(done, parts)`` as each part is coded (from the coding
            threads, one call at a time; a mesh coded whole makes no calls). An exception in it
            is raised once the encoding is over.

    Raises:
        quadzip.Error: the mesh or an option is invalid; the message names the element.
    """
    return _quadzip.encode(vertices, faces, uv=uv, normals=normals, colors=colors, tags=tags,
                           material_libraries=list(material_libraries), bits=bits, uv_bits=uv_bits,
                           normal_bits=normal_bits, color_bits=color_bits, residuals=residuals, strict=strict,
                           threads=threads, part_faces=part_faces, on_part=on_part)


class PartEncoder:
    """encode() for a mesh given a part at a time: every vertex first, then the faces part by
    part (each ``add(faces)``: a (F, k) array or a ``(face_sizes, corners)`` pair naming
    vertices by their row in ``vertices``), so that the whole mesh's faces are never held; for
    a mesh read from a large file whose faces come in compact runs (as ``decode_parts()`` gives
    them back). The stream is in parts, the caller's; a vertex belongs to the first part that
    uses it. Positions only (no uv, normals, colours or tags); messy parts and a
    mirror-symmetric mesh raise quadzip.Error (encode() the whole mesh then).

        e = quadzip.PartEncoder(vertices, bits=14, threads=0)
        for sizes, corners in runs_of_faces:
            e.add((sizes, corners))
        data = e.finish()

    bits, residuals: as encode()'s. threads: parts coded at once (0: one per core); the bytes
    are the same for every count."""

    def __init__(self, vertices, *, bits: Optional[int] = None, residuals: str = "auto", threads: int = 1):
        self._encoder = _quadzip.PartEncoder(vertices, bits=bits, residuals=residuals, threads=threads)

    def add(self, faces) -> None:
        self._encoder.add(faces)

    def finish(self) -> bytes:
        return self._encoder.finish()


def decode(data: Union[bytes, bytearray, memoryview], *, threads: int = 1) -> Mesh:
    """Decompresses .qz bytes. Safe on untrusted input: bad bytes raise quadzip.Error.

    threads: threads decoding a stream's parts at once (0: one per core); the mesh is the same
    for every count. Streams of small meshes have one part."""
    data = bytes(data) if not isinstance(data, bytes) else data
    return _mesh(_quadzip.decode(data, threads=threads), source=data)


def decode_parts(data: Union[bytes, bytearray, memoryview], on_part: Callable[[dict], None], *,
                 threads: int = 1) -> None:
    """Decodes a stream part by part, calling on_part(part) for each part in order, without
    holding the whole mesh: a large mesh's parts can be written out or reduced one at a time.

    part is a dict: "index" and "count" (part index of count), "first_vertex" and "first_face"
    (where its vertices and faces start in the whole mesh), "positions" (n x 3 float32: its own
    vertices, ids first_vertex onwards), "face_sizes" (uint32) and "corners" (uint32 global
    vertex ids: of this part or earlier ones). Concatenated, the parts are decode()'s mesh.
    A stream without parts is one part. Streams whose mesh needs the whole of it (texture
    coordinates, normals, colours, OBJ metadata, a repair section) raise quadzip.Error: decode()
    them. Safe on untrusted input; an error may come after some parts were handed out. An
    exception raised by on_part stops the decoding and propagates.

    threads: threads decoding parts at once (0: one per core); on_part is called in order."""
    _quadzip.decode_parts(bytes(data), on_part, threads=threads)


class StreamDecoder:
    """decode_parts() while the bytes are still arriving (a download, a socket, a pipe).

    Call feed(chunk) with the stream's bytes as they come, in pieces of any size, then
    finish(). Each part goes to on_part (the same dict as decode_parts() gives) as soon as its
    bytes are all here; a stream not in parts comes as one part at finish(). The checksum
    covers the whole stream, so it is checked at finish(): parts handed out before it were each
    checked as they decoded, and a stream that turns out bad later raises quadzip.Error from
    feed() or finish() after them. After an error every call raises it again.

        parts = []
        d = quadzip.StreamDecoder(parts.append)
        for chunk in iter(lambda: f.read(1 << 16), b""):
            d.feed(chunk)
        d.finish()

    threads: threads decoding the parts that one feed() completes (0: one per core).
    parts_done and part_count (0 until known) tell the progress."""

    def __init__(self, on_part: Callable[[dict], None], *, threads: int = 1):
        self._decoder = _quadzip.StreamDecoder(on_part, threads=threads)

    def feed(self, data: Union[bytes, bytearray, memoryview]) -> None:
        self._decoder.feed(data)

    def finish(self) -> None:
        self._decoder.finish()

    @property
    def parts_done(self) -> int:
        return self._decoder.parts_done

    @property
    def part_count(self) -> int:
        return self._decoder.part_count


def inspect(data: Union[bytes, bytearray, memoryview]) -> dict:
    """The facts of a .qz stream as a dict with `quadzip info --json`'s keys (without "file")."""
    return json.loads(_quadzip.inspect_json(bytes(data)))


def read(path: Union[str, os.PathLike]) -> Mesh:
    """Reads an OBJ, PLY or .qz file (told apart by its first bytes) into a Mesh.

    OBJ and PLY come back in the file's own order; .qz in the decoder's. What the file holds
    that a Mesh does not keep is named in a warning (as `quadzip compress` does)."""
    path = os.fspath(path)
    with open(path, "rb") as f:
        data = f.read()
    if data[:4] == b"QZIP":
        try:
            return decode(data)
        except Error as e:
            raise Error(f"{path}: {e}") from None
    d = _quadzip.parse_mesh(data, path)
    for w in d.pop("warnings", []):  # what the file had that a Mesh does not keep, once per kind
        warnings.warn(f"{path}: {w}", stacklevel=2)
    return _mesh(d)


def write(path: Union[str, os.PathLike], mesh: Mesh, **options) -> None:
    """Writes a Mesh as .qz (by ``encode``'s keyword options), .obj or .ply, by the extension.

    The file is written whole or not at all (a temporary file renamed into place)."""
    path = os.fspath(path)
    ext = os.path.splitext(path)[1].lower()
    if ext == ".qz":
        data = encode(mesh.vertices, _face_arrays(mesh), **_extras(mesh), **options)
    elif ext in (".obj", ".ply"):
        if options:
            raise TypeError(f"write(): options {sorted(options)} apply to .qz only")
        x = _extras(mesh)
        data, dropped = _quadzip.write_text(ext[1:], mesh.vertices, _face_arrays(mesh), x["uv"], x["normals"],
                                            x["colors"], x["tags"], x["material_libraries"])
        if dropped:
            warnings.warn(f"{path}: PLY cannot hold these {dropped}; they are left out (write .obj to keep them)",
                          stacklevel=2)
    else:
        raise ValueError(f"{path}: write .qz, .obj or .ply")
    _quadzip.write_file(path, data)
