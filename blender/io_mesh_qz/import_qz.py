"""File > Import > quadzip: one .qz file -> one mesh object, built with foreach_set from the
decoder's numpy arrays (no per-vertex Python)."""

import os

import bpy
import numpy as np

from . import axes
from .quadzip import decode

NO_VALUE = 0xFFFFFFFF  # a corner without a texture coordinate or normal


def per_corner(pair, dim, fill):
    """(values, corner_indices) -> one value per corner; corners without one get `fill`."""
    values, idx = pair
    table = np.vstack([np.asarray(values, dtype=np.float32).reshape(-1, dim),
                       np.full((1, dim), fill, dtype=np.float32)])
    idx = np.where(idx == NO_VALUE, len(table) - 1, idx)
    return table[idx]


def faces_repeating_a_vertex(sizes, corners, starts):
    """Indices of the faces that visit a vertex twice (Blender cannot hold them)."""
    bad = []
    degrees = np.unique(sizes).tolist()
    for k in degrees:
        which = np.flatnonzero(sizes == k) if len(degrees) > 1 else np.arange(len(sizes))
        if k <= 8:  # the usual degrees: compare every pair of a face's corners at once
            f = corners.reshape(-1, k) if len(degrees) == 1 else corners[starts[which, None] + np.arange(k)]
            hit = np.zeros(len(which), dtype=bool)
            for a in range(k):
                for b in range(a + 1, k):
                    hit |= f[:, a] == f[:, b]
            bad.append(which[hit])
        else:
            bad.append(np.array([i for i in which.tolist()
                                 if len(np.unique(corners[starts[i]:starts[i] + k])) < k], dtype=np.int64))
    return np.sort(np.concatenate(bad)) if bad else np.zeros(0, dtype=np.int64)


def load(context, filepath, perm, report):
    """Imports filepath; returns the new object. Raises quadzip.Error on a bad file."""
    wm = context.window_manager
    wm.progress_begin(0, 100)
    try:
        with open(filepath, "rb") as f:
            data = f.read()
        wm.progress_update(5)
        m = decode(data, threads=0)  # a large file's parts on every core
        wm.progress_update(40)
        return build_object(context, os.path.splitext(os.path.basename(filepath))[0], m, perm, report, wm)
    finally:
        wm.progress_end()


def build_object(context, name, m, perm, report, wm):
    # uint32 throughout: Blender stores these unsigned, and foreach_set copies a buffer of the
    # matching type at once but converts any other type item by item (15-40x slower here)
    sizes = np.asarray(m.face_sizes, dtype=np.uint32)
    corners = np.asarray(m.corners, dtype=np.uint32)
    starts = np.zeros(len(sizes), dtype=np.uint32)
    np.cumsum(sizes[:-1], out=starts[1:])
    keep = None
    bad = faces_repeating_a_vertex(sizes, corners, starts)
    if len(bad):
        report({'WARNING'}, f"{name}: {len(bad)} face(s) visit a vertex twice, which Blender cannot hold; "
                            f"left out (the first is face {int(bad[0])})")
        keep = np.ones(len(sizes), dtype=bool)
        keep[bad] = False
        corner_keep = np.repeat(keep, sizes)
        sizes, corners = sizes[keep], corners[corner_keep]
        starts = np.zeros(len(sizes), dtype=np.uint32)
        np.cumsum(sizes[:-1], out=starts[1:])

    def corners_kept(a):
        return a if keep is None else a[corner_keep]

    me = bpy.data.meshes.new(name)
    me.vertices.add(len(m.vertices))
    me.vertices.foreach_set("co", axes.apply(np.asarray(m.vertices, dtype=np.float32), perm).ravel())
    me.loops.add(len(corners))
    me.loops.foreach_set("vertex_index", corners)
    me.polygons.add(len(sizes))
    me.polygons.foreach_set("loop_start", starts)
    me.polygons.foreach_set("loop_total", sizes)
    wm.progress_update(60)

    if m.uv is not None:
        layer = me.uv_layers.new(name="UVMap", do_init=False)
        layer.data.foreach_set("uv", corners_kept(per_corner(m.uv, 2, 0.0)).ravel())

    smooth = None
    if m.tags is not None:
        table, idx = m.tags
        idx = np.asarray(idx)[keep] if keep is not None else np.asarray(idx)
        names = sorted({t["material"] for t in table if t["material"]})
        if names:
            slot = {n: i for i, n in enumerate(names)}
            for n in names:
                me.materials.append(bpy.data.materials.get(n) or bpy.data.materials.new(n))
            per_tag = np.array([slot.get(t["material"], 0) for t in table], dtype=np.int32)
            me.polygons.foreach_set("material_index", per_tag[idx])
        per_tag = np.array([t["smoothing"] not in ("", "off", "0") for t in table], dtype=bool)
        smooth = per_tag[idx]
    if smooth is None and m.normals is not None:
        smooth = np.ones(len(sizes), dtype=bool)  # a file with normals and no `s` lines: shade by them
    if smooth is not None:
        me.polygons.foreach_set("use_smooth", smooth)

    me.update(calc_edges=True)
    wm.progress_update(80)

    if m.normals is not None:
        normals = axes.apply(corners_kept(per_corner(m.normals, 3, 0.0)), perm)  # (0,0,0): Blender's own
        # Unit length first: Blender compares a fan's normals as if they were, and files' normals
        # are often 1e-4 off (bncc_canyon: 2,684 edges turned sharp and 0.6 degrees lost, else none)
        length = np.linalg.norm(normals.astype(np.float64), axis=1, keepdims=True)
        normals = np.divide(normals, length, out=np.zeros_like(normals), where=length > 0).astype(np.float32)
        me.use_auto_smooth = True
        me.normals_split_custom_set(normals)

    if m.colors is not None:
        rgb = np.asarray(m.colors, dtype=np.float32)
        if rgb.size and rgb.max() > 1.0:  # PLY's bytes 0..255
            rgb = rgb / 255.0
        rgba = np.ones((len(rgb), 4), dtype=np.float32)
        rgba[:, :3] = rgb
        attr = me.color_attributes.new("Color", 'FLOAT_COLOR', 'POINT')
        attr.data.foreach_set("color", rgba.ravel())

    ob = bpy.data.objects.new(name, me)
    context.collection.objects.link(ob)
    for other in context.selected_objects:
        other.select_set(False)
    ob.select_set(True)
    context.view_layer.objects.active = ob
    wm.progress_update(100)
    return ob
