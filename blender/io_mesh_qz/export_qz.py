"""File > Export > quadzip: the selected mesh objects (or the active one) -> one .qz file.

Every array comes out of Blender with foreach_get; texture coordinates and normals are turned
into OBJ-like tables (each distinct value once, an index per corner), which is what the codec
predicts and codes well."""

import bpy
import numpy as np

from . import axes
from .quadzip import Mesh, write


def table_of(per_corner_values):
    """(C, d) float32 -> (distinct values, index per corner), values compared bit for bit."""
    bits = np.ascontiguousarray(per_corner_values).view(np.uint32)
    keys = bits.view(np.dtype((np.void, bits.dtype.itemsize * bits.shape[1]))).ravel()
    _, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
    return per_corner_values[first], inverse.astype(np.uint32)


def loop_order(me):
    """Per face its loop range, as (sizes, index of each corner's loop)."""
    n = len(me.polygons)
    # uint32 buffers: foreach_get copies at once into the type Blender stores, item by item otherwise
    starts = np.empty(n, dtype=np.uint32)
    sizes = np.empty(n, dtype=np.uint32)
    me.polygons.foreach_get("loop_start", starts)
    me.polygons.foreach_get("loop_total", sizes)
    offsets = np.zeros(n, dtype=np.int64)
    np.cumsum(sizes[:-1], out=offsets[1:])
    if np.array_equal(starts, offsets):
        return sizes, None  # loops already in face order (the usual case)
    return sizes, np.repeat(starts.astype(np.int64) - offsets, sizes) + np.arange(int(sizes.sum()))


def mesh_objects(context, use_selection):
    obs = [o for o in context.selected_objects if o.type == 'MESH'] if use_selection else []
    if not obs:
        active = context.view_layer.objects.active
        if active is None or active.type != 'MESH':
            raise ValueError("no mesh object is selected or active")
        obs = [active]
    return obs


class Part:
    """One object's arrays, in file order (the axis conversion applied)."""

    def __init__(self, ob, me, perm, o):
        nv, nl = len(me.vertices), len(me.loops)
        co = np.empty(nv * 3, dtype=np.float32)
        me.vertices.foreach_get("co", co)
        co = co.reshape(-1, 3)
        moved = o["use_world_space"] and ob.matrix_world != ob.matrix_world.Identity(4)
        if moved:
            mw = np.array(ob.matrix_world, dtype=np.float64)
            co = (co.astype(np.float64) @ mw[:3, :3].T + mw[:3, 3]).astype(np.float32)
        self.vertices = axes.apply(co, perm)
        self.sizes, order = loop_order(me)
        vi = np.empty(nl, dtype=np.uint32)
        me.loops.foreach_get("vertex_index", vi)
        pick = (lambda a: a) if order is None else (lambda a: a[order])
        self.corners = pick(vi)
        self.uv = self.normals = self.colors = self.tags = None
        if o["use_uv"] and me.uv_layers.active is not None:
            uv = np.empty(nl * 2, dtype=np.float32)
            me.uv_layers.active.data.foreach_get("uv", uv)
            self.uv = pick(uv.reshape(-1, 2))
        if o["use_normals"] and me.has_custom_normals:
            me.calc_normals_split()
            n = np.empty(nl * 3, dtype=np.float32)
            me.loops.foreach_get("normal", n)
            n = pick(n.reshape(-1, 3))
            if moved:
                inv_t = np.array(ob.matrix_world.to_3x3().inverted_safe().transposed(), dtype=np.float64)
                n = n.astype(np.float64) @ inv_t.T
                n = (n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-30)).astype(np.float32)
            # Blender keeps custom normals in a 16-bit form per corner, so one normal comes back
            # a few 1e-5 apart at the corners of a vertex; 4 decimals (as Blender's OBJ exporter
            # writes them) make them one value again: bncc_canyon 6,779 distinct -> about 3,860
            self.normals = axes.apply(np.round(n, 4).astype(np.float32), perm)
        color = me.color_attributes.active_color if o["use_colors"] else None
        if color is not None:
            if color.domain == 'POINT':
                rgba = np.empty(nv * 4, dtype=np.float32)
                color.data.foreach_get("color", rgba)
                self.colors = rgba.reshape(-1, 4)[:, :3].copy()
            else:
                self.skipped_colors = color.name
        self.materials = [s.material.name if s.material else "" for s in ob.material_slots]
        self.material_index = np.empty(len(me.polygons), dtype=np.int32)
        me.polygons.foreach_get("material_index", self.material_index)
        self.smooth = np.empty(len(me.polygons), dtype=bool)
        me.polygons.foreach_get("use_smooth", self.smooth)


def save(context, filepath, perm, report, *, use_selection, use_mesh_modifiers, use_world_space, use_uv,
         use_normals, use_colors, use_materials, position_bits, uv_bits, normal_bits):
    o = dict(use_world_space=use_world_space, use_uv=use_uv, use_normals=use_normals, use_colors=use_colors)
    wm = context.window_manager
    obs = mesh_objects(context, use_selection)
    wm.progress_begin(0, len(obs) + 2)
    try:
        parts = []
        depsgraph = context.evaluated_depsgraph_get() if use_mesh_modifiers else None
        for i, ob in enumerate(obs):
            src = ob.evaluated_get(depsgraph) if depsgraph else ob
            me = src.to_mesh() if depsgraph else ob.data
            try:
                parts.append(Part(ob, me, perm, o))
            finally:
                if depsgraph:
                    src.to_mesh_clear()
            wm.progress_update(i + 1)
        mesh = merge(obs, parts, use_materials, report)
        wm.progress_update(len(obs) + 1)
        write(filepath, mesh, bits=position_bits or None, uv_bits=uv_bits or None, normal_bits=normal_bits or None,
              threads=0)  # a large mesh's parts on every core (the same bytes for any count)
        wm.progress_update(len(obs) + 2)
    finally:
        wm.progress_end()
    import os
    report({'INFO'}, f"Exported {len(mesh.vertices)} vertices, {len(mesh.face_sizes)} faces from "
                     f"{len(obs)} object(s) to {os.path.basename(filepath)} ({os.path.getsize(filepath)} bytes)")


def merge(obs, parts, use_materials, report):
    """The parts as one Mesh: vertex and corner indices offset, per-corner values into tables."""
    offsets = np.cumsum([0] + [len(p.vertices) for p in parts])
    vertices = np.concatenate([p.vertices for p in parts])
    sizes = np.concatenate([p.sizes for p in parts]).astype(np.uint32)
    corners = np.concatenate([p.corners + off for p, off in zip(parts, offsets)]).astype(np.uint32)
    if not len(sizes):
        raise ValueError("the meshes to export have no faces")

    def corner_table(attr, dim):
        if all(getattr(p, attr) is None for p in parts):
            return None
        per_corner = np.concatenate([getattr(p, attr) if getattr(p, attr) is not None
                                     else np.zeros((len(p.corners), dim), dtype=np.float32) for p in parts])
        values, idx = table_of(per_corner)
        start = 0
        for p in parts:  # corners of an object without the attribute have none
            if getattr(p, attr) is None:
                idx[start:start + len(p.corners)] = 0xFFFFFFFF
            start += len(p.corners)
        return values, idx

    colors = None
    if any(p.colors is not None for p in parts):
        colors = np.concatenate([p.colors if p.colors is not None else np.ones((len(p.vertices), 3), np.float32)
                                 for p in parts])
    for p in parts:
        if getattr(p, "skipped_colors", None):
            report({'WARNING'}, f"colour attribute '{p.skipped_colors}' is per face corner; only per-vertex "
                                "colours are exported")
    tags = None
    if use_materials:
        table, keys, idx = [], {}, []
        for ob, p in zip(obs, parts):
            mats = p.materials or [""]
            mi = np.clip(p.material_index, 0, len(mats) - 1)
            code = mi.astype(np.int64) * 2 + p.smooth
            uniq, inv = np.unique(code, return_inverse=True)
            local = []
            for c in uniq.tolist():
                key = (ob.name, mats[c // 2], "1" if c % 2 else "off")
                if key not in keys:
                    keys[key] = len(table)
                    table.append({"object": key[0], "material": key[1], "smoothing": key[2]})
                local.append(keys[key])
            idx.append(np.array(local, dtype=np.uint32)[inv])
        tags = (table, np.concatenate(idx))
    return Mesh(vertices, sizes, corners, uv=corner_table("uv", 2), normals=corner_table("normals", 3),
                colors=colors, tags=tags)
