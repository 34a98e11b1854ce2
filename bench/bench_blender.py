"""The Blender add-on's import against its floor and against Blender's own OBJ importer.

    blender -b --factory-startup --python bench/bench_blender.py -- ZIP MESH.obj QUADZIP_CLI [BITS]

MESH.obj is compressed by the CLI (lossless unless BITS) and decompressed back to OBJ, so that
Blender's OBJ importer reads the very mesh the .qz holds. Same run, min of 3 each:
  qz import   bpy.ops.import_mesh.qz (ZIP's add-on, installed into a temporary folder)
  floor       quadzip.decode + foreach_set of the same arrays into a new mesh
              (+ the edge build, me.update(calc_edges=True), which any import needs)
  obj import  bpy.ops.wm.obj_import (Blender 3.4's C++ importer) of the decompressed OBJ
and the export of the imported object, ours (lossless) against Blender's OBJ exporter.
The issue's targets: qz import <= 3x (decode + foreach_set), and faster than obj import."""

import os
import subprocess
import sys
import tempfile
import time

import bpy
import numpy as np

args = sys.argv[sys.argv.index("--") + 1:]
zip_path, mesh_path, cli = args[0], args[1], args[2]
bits = args[3:4]
os.environ["BLENDER_USER_SCRIPTS"] = tempfile.mkdtemp(prefix="qz-bench-")
bpy.ops.preferences.addon_install(filepath=os.path.abspath(zip_path))
bpy.ops.preferences.addon_enable(module="io_mesh_qz")
from io_mesh_qz import quadzip  # noqa: E402

work = tempfile.mkdtemp(prefix="qz-bench-")
qz, obj = os.path.join(work, "mesh.qz"), os.path.join(work, "mesh.obj")
subprocess.run([cli, "compress", mesh_path, "-o", qz, "-f"] + (["-q", bits[0]] if bits else []), check=True,
               capture_output=True)
subprocess.run([cli, "decompress", qz, "-o", obj, "-f"], check=True, capture_output=True)


def clear():
    for data in (bpy.data.objects, bpy.data.meshes, bpy.data.materials):
        for item in list(data):
            data.remove(item)


def best(f, n=3):
    times = []
    for _ in range(n):
        clear()
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    clear()
    return min(times)


def decode_only():
    with open(qz, "rb") as fh:
        quadzip.decode(fh.read())


def floor(edges):
    def run():
        with open(qz, "rb") as fh:
            m = quadzip.decode(fh.read())
        sizes = m.face_sizes
        starts = np.zeros(len(sizes), dtype=np.uint32)
        np.cumsum(sizes[:-1], out=starts[1:])
        me = bpy.data.meshes.new("floor")
        me.vertices.add(len(m.vertices))
        me.vertices.foreach_set("co", m.vertices.ravel())
        me.loops.add(len(m.corners))
        me.loops.foreach_set("vertex_index", m.corners)  # uint32, as Blender stores it: one copy
        me.polygons.add(len(sizes))
        me.polygons.foreach_set("loop_start", starts)
        me.polygons.foreach_set("loop_total", sizes)
        if edges:
            me.update(calc_edges=True)
    return run


t_decode = best(decode_only)
t_floor = best(floor(False))
t_floor_edges = best(floor(True))
t_qz = best(lambda: bpy.ops.import_mesh.qz(filepath=qz))
t_obj = best(lambda: bpy.ops.wm.obj_import(filepath=obj))


def export_both():
    """Export times of one imported object: ours (lossless) and Blender's OBJ exporter."""
    clear()
    bpy.ops.import_mesh.qz(filepath=qz)
    out_qz, out_obj = os.path.join(work, "out.qz"), os.path.join(work, "out.obj")
    times = {"qz": [], "obj": []}
    for _ in range(3):
        t = time.perf_counter()
        bpy.ops.export_mesh.qz(filepath=out_qz)
        times["qz"].append(time.perf_counter() - t)
        t = time.perf_counter()
        bpy.ops.wm.obj_export(filepath=out_obj, export_selected_objects=True, export_materials=False)
        times["obj"].append(time.perf_counter() - t)
    clear()
    return min(times["qz"]), min(times["obj"]), os.path.getsize(out_qz), os.path.getsize(out_obj)


e_qz, e_obj, b_qz, b_obj = export_both()
m = quadzip.inspect(open(qz, "rb").read())
print(f"{os.path.basename(mesh_path)}: {m['vertices']} vertices, {m['faces']} faces, .qz {os.path.getsize(qz)} B, "
      f"OBJ {os.path.getsize(obj)} B")
print(f"  decode {t_decode:.3f} s; decode + foreach_set {t_floor:.3f} s (+ edges {t_floor_edges:.3f} s)")
print(f"  qz import {t_qz:.3f} s = {t_qz / t_floor:.2f}x decode + foreach_set ({t_qz / t_floor_edges:.2f}x with edges)")
print(f"  obj import {t_obj:.3f} s: qz import is {t_qz / t_obj:.2f}x of it")
print(f"  export: qz {e_qz:.3f} s ({b_qz} B), Blender's OBJ exporter {e_obj:.3f} s ({b_obj} B): {e_qz / e_obj:.2f}x")
