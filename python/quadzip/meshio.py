"""Registers the .qz format with meshio: ``import quadzip.meshio``, then

    meshio.read("m.qz")            # cells "triangle", "quad" and "polygon" (one block per degree)
    meshio.write("m.qz", mesh)     # keyword options as quadzip.encode's (bits=14, ...)

Surface cells only: a mesh with other cell types (lines, tetrahedra, ...) is refused with the
type named, since quadzip codes polygon surfaces."""

from __future__ import annotations

import numpy as np

import meshio

import quadzip

_SURFACE = {"triangle": 3, "quad": 4}


def read(filename) -> meshio.Mesh:
    m = quadzip.read(filename)
    sizes = m.face_sizes
    starts = np.concatenate([[0], np.cumsum(sizes, dtype=np.int64)[:-1]]) if len(sizes) else np.zeros(0, np.int64)
    cells = []
    for k in dict.fromkeys(sizes.tolist()):  # degrees in order of first appearance
        rows = starts[sizes == k]
        block = m.corners[rows[:, None] + np.arange(k)[None, :]].astype(np.int64)
        cells.append(("triangle" if k == 3 else "quad" if k == 4 else "polygon", block))
    return meshio.Mesh(m.vertices, cells)


def write(filename, mesh: meshio.Mesh, **options) -> None:
    sizes, corners = [], []
    for block in mesh.cells:
        if block.type not in _SURFACE and block.type != "polygon":
            raise quadzip.Error(f"{filename}: meshio cell type '{block.type}' is not a surface polygon; quadzip "
                                f"codes triangle, quad and polygon cells only")
        data = np.asarray(block.data)
        if len(data) == 0:
            continue
        sizes.append(np.full(len(data), data.shape[1], dtype=np.int64))
        corners.append(data.reshape(-1).astype(np.int64))
    faces = (np.concatenate(sizes), np.concatenate(corners)) if sizes else (np.zeros(0, np.int64), np.zeros(0, np.int64))
    points = np.asarray(mesh.points)
    if points.ndim != 2 or points.shape[1] not in (2, 3):
        raise quadzip.Error(f"{filename}: points of shape {points.shape}; (N, 3) or (N, 2) is needed")
    if points.shape[1] == 2:
        points = np.column_stack([points, np.zeros(len(points))])
    data = quadzip.encode(points, faces, **options)
    quadzip._quadzip.write_file(str(filename), data)


meshio.register_format("quadzip", [".qz"], read, {"quadzip": write})
