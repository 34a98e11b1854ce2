"""The Blender add-on, headless: import polygon by polygon against the decoder, export back out
through `quadzip decompress`, stability, errors as reports, and what Blender's own OBJ round trip
keeps. Run inside Blender by run.py (see there)."""

import os
import subprocess
import tempfile
from collections import Counter

import bpy
import numpy as np
import pytest

from io_mesh_qz import quadzip  # the module the add-on bundles

CLI = os.environ["QZ_CLI"]
HERE = os.path.dirname(os.path.abspath(__file__))
CORPUS = os.environ.get("QZ_CORPUS_DIR", os.path.join(HERE, "..", "..", "..", "shared", "corpus"))
TOOLS = os.path.join(os.path.dirname(CORPUS), "tools")
IDENTITY = dict(axis_forward='Y', axis_up='Z')  # import/export without the Y-up <-> Z-up turn


def corpus(name):
    path = os.path.join(CORPUS, name)
    if not os.path.exists(path):
        pytest.fail(f"corpus not found at {CORPUS}")
    return path


def cli(*args):
    r = subprocess.run([CLI, *args], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    return r


@pytest.fixture
def tmp():
    with tempfile.TemporaryDirectory() as d:
        yield d


def clear_scene():
    """Everything a test made, gone (read_factory_settings would disable the add-on too)."""
    for data in (bpy.data.objects, bpy.data.meshes, bpy.data.materials, bpy.data.cameras, bpy.data.lights,
                 bpy.data.images, bpy.data.worlds):
        for item in list(data):
            data.remove(item)


@pytest.fixture(autouse=True)
def empty_scene():
    clear_scene()
    yield


def qz_of(name, tmp, *options):
    out = os.path.join(tmp, os.path.splitext(name)[0] + ".qz")
    cli("compress", corpus(name), "-o", out, "-f", *options)
    return out


def blender_mesh(ob):
    """The object's mesh as numpy: positions, face sizes, corners (face order), per-loop UVs."""
    me = ob.data
    co = np.empty(len(me.vertices) * 3, dtype=np.float32)
    me.vertices.foreach_get("co", co)
    sizes = np.empty(len(me.polygons), dtype=np.int32)
    starts = np.empty(len(me.polygons), dtype=np.int32)
    me.polygons.foreach_get("loop_total", sizes)
    me.polygons.foreach_get("loop_start", starts)
    vi = np.empty(len(me.loops), dtype=np.int32)
    me.loops.foreach_get("vertex_index", vi)
    order = np.concatenate([np.arange(s, s + k) for s, k in zip(starts.tolist(), sizes.tolist())]) \
        if len(sizes) else np.zeros(0, dtype=np.int64)
    uv = None
    if me.uv_layers.active:
        uv = np.empty(len(me.loops) * 2, dtype=np.float32)
        me.uv_layers.active.data.foreach_get("uv", uv)
        uv = uv.reshape(-1, 2)[order]
    return co.reshape(-1, 3), sizes, vi[order], uv


def cycles(vertices, sizes, corners, per_corner=None):
    """Faces as oriented cycles of exact positions (and per-corner values), each rotated to its
    smallest: a multiset that ignores vertex and face numbering and the first corner."""
    bits = [tuple(p) for p in np.ascontiguousarray(vertices, dtype=np.float32).view(np.uint32).tolist()]
    extra = None if per_corner is None else [tuple(v) for v in
                                             np.ascontiguousarray(per_corner, dtype=np.float32).view(np.uint32).tolist()]
    out, start = Counter(), 0
    for k in np.asarray(sizes).tolist():
        c = [(bits[v], extra[start + j] if extra else None) for j, v in enumerate(corners[start:start + k].tolist())]
        start += k
        i = min(range(k), key=lambda j: c[j:] + c[:j])
        out[tuple(c[i:] + c[:i])] += 1
    return out


def uv_per_corner(mesh):
    values, idx = mesh.uv
    return np.vstack([values, np.zeros((1, 2), np.float32)])[np.where(idx == 0xFFFFFFFF, len(values), idx)]


def import_qz(path, **kw):
    assert bpy.ops.import_mesh.qz(filepath=path, **kw) == {'FINISHED'}
    return bpy.context.active_object


# ---- import --------------------------------------------------------------------------------

@pytest.mark.parametrize("name", [
    "pmp_fandisk_quads.obj",        # pure quads
    "osd_catmark_nonquads.obj",     # quads with triangles and n-gons
    "cino_lion_vase_poly.obj",      # polygons of many degrees
    "osd_catmark_lefthanded.obj",   # UVs, normals, a material, smoothing groups
    "igl_3holes.obj",               # triangles, genus 3
    "bncc_canyon.obj",              # a normal per face, slightly off unit length
])
def test_import_is_the_decoded_mesh_polygon_by_polygon(name, tmp):
    path = qz_of(name, tmp)
    want = quadzip.decode(open(path, "rb").read())
    ob = import_qz(path, **IDENTITY)
    assert ob.name == os.path.splitext(name)[0] and ob.type == 'MESH'
    co, sizes, corners, uv = blender_mesh(ob)
    assert co.view(np.uint32).tolist() == want.vertices.view(np.uint32).tolist()  # bit for bit, same order
    assert sizes.tolist() == want.face_sizes.tolist()                           # polygon i is face i
    assert corners.tolist() == want.corners.astype(np.int64).tolist()          # the same cycle, same start
    if want.uv is not None:
        assert uv.view(np.uint32).tolist() == uv_per_corner(want).view(np.uint32).tolist()
    else:
        assert uv is None
    me = ob.data
    if want.normals is not None:
        assert me.has_custom_normals
        me.calc_normals_split()
        got = np.empty(len(me.loops) * 3, dtype=np.float32)
        me.loops.foreach_get("normal", got)
        values, idx = want.normals
        expect = values[idx]
        expect /= np.linalg.norm(expect, axis=1, keepdims=True)
        # Blender stores custom normals in its own 16-bit form: equal to a small angle
        assert np.min(np.sum(got.reshape(-1, 3) * expect, axis=1)) > 0.99999
    if want.tags is not None:
        table, idx = want.tags
        mats = [m.name for m in me.materials]
        slot = np.empty(len(me.polygons), dtype=np.int32)
        me.polygons.foreach_get("material_index", slot)
        names = [t["material"] for t in table]
        if any(names):
            assert [mats[s] for s in slot.tolist()] == [names[i] for i in idx.tolist()]
        smooth = np.empty(len(me.polygons), dtype=bool)
        me.polygons.foreach_get("use_smooth", smooth)
        assert smooth.tolist() == [table[i]["smoothing"] not in ("", "off") for i in idx.tolist()]


def test_default_axes_turn_y_up_into_z_up_exactly(tmp):
    path = qz_of("pmp_fandisk_quads.obj", tmp)
    want = quadzip.decode(open(path, "rb").read()).vertices
    co, *_ = blender_mesh(import_qz(path))
    x, y, z = want.T
    assert co.view(np.uint32).tolist() == np.stack([x, -z, y], axis=1).view(np.uint32).tolist()


def test_vertex_colours_become_a_colour_attribute(tmp):
    v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0, 0], [2, 1, 0]], dtype=np.float32)
    colors = np.linspace(0, 1, 18, dtype=np.float32).reshape(6, 3)
    path = os.path.join(tmp, "c.qz")
    open(path, "wb").write(quadzip.encode(v, np.array([[0, 1, 2, 3], [1, 4, 5, 2]]), colors=colors))
    ob = import_qz(path, **IDENTITY)
    attr = ob.data.color_attributes["Color"]
    assert attr.domain == 'POINT'
    rgba = np.empty(len(ob.data.vertices) * 4, dtype=np.float32)
    attr.data.foreach_get("color", rgba)
    decoded = quadzip.decode(open(path, "rb").read())
    assert np.array_equal(rgba.reshape(-1, 4)[:, :3], decoded.colors)
    # and back out: the same colour at the same position
    out = os.path.join(tmp, "back.qz")
    assert bpy.ops.export_mesh.qz(filepath=out, **IDENTITY) == {'FINISHED'}
    back = quadzip.decode(open(out, "rb").read())
    key = lambda m: sorted(zip(map(tuple, m.vertices.tolist()), map(tuple, m.colors.tolist())))  # noqa: E731
    assert key(back) == key(decoded)


def test_faces_blender_cannot_hold_are_left_out_with_a_warning(tmp):
    v = np.random.default_rng(3).random((6, 3)).astype(np.float32)
    path = os.path.join(tmp, "degenerate.qz")
    open(path, "wb").write(quadzip.encode(v, (np.array([4, 3, 4]), np.array([0, 1, 1, 2, 2, 3, 4, 3, 4, 5, 0]))))
    ob = import_qz(path, **IDENTITY)
    assert len(ob.data.polygons) == 2  # the face 0 1 1 2 is left out, the others kept
    assert sorted(len(p.vertices) for p in ob.data.polygons) == [3, 4]


# ---- errors ------------------------------------------------------------------------------

def test_a_bad_file_is_a_report_and_leaves_nothing(tmp):
    good = open(qz_of("osd_catmark_bishop.obj", tmp), "rb").read()
    cases = {"truncated": good[:len(good) // 2], "empty": b"", "not qz": b"v 0 0 0\nf 1 2 3\n",
             "bit flip": good[:40] + bytes([good[40] ^ 0x10]) + good[41:]}
    for what, data in cases.items():
        path = os.path.join(tmp, "bad.qz")
        open(path, "wb").write(data)
        before = len(bpy.data.objects)
        with pytest.raises(RuntimeError) as e:  # how a report of type ERROR reaches a script
            bpy.ops.import_mesh.qz(filepath=path)
        assert str(e.value).startswith("Error: bad.qz: "), what
        assert "Traceback" not in str(e.value)
        assert len(bpy.data.objects) == before, what
    with pytest.raises(RuntimeError, match="No such file"):
        bpy.ops.import_mesh.qz(filepath=os.path.join(tmp, "missing.qz"))


def test_every_corruption_is_a_report_or_a_mesh(tmp):
    good = open(qz_of("osd_catmark_lefthanded.obj", tmp), "rb").read()
    rng = np.random.default_rng(7)
    path = os.path.join(tmp, "x.qz")
    for i in range(60):
        b = bytearray(good)
        if i % 2:
            b = b[:int(rng.integers(0, len(b)))]
        else:
            b[int(rng.integers(0, len(b)))] ^= 1 << int(rng.integers(0, 8))
        open(path, "wb").write(bytes(b))
        try:
            bpy.ops.import_mesh.qz(filepath=path)
        except RuntimeError as e:
            assert str(e).startswith("Error: x.qz: ")


def test_export_with_nothing_to_export_is_a_report(tmp):
    with pytest.raises(RuntimeError, match="no mesh object is selected or active"):
        bpy.ops.export_mesh.qz(filepath=os.path.join(tmp, "none.qz"))
    assert not os.path.exists(os.path.join(tmp, "none.qz"))
    # a mesh of loose vertices only: nothing a .qz face list can hold
    me = bpy.data.meshes.new("points")
    me.from_pydata([(0, 0, 0), (1, 0, 0)], [], [])
    ob = bpy.data.objects.new("points", me)
    bpy.context.collection.objects.link(ob)
    ob.select_set(True)
    bpy.context.view_layer.objects.active = ob
    with pytest.raises(RuntimeError, match="the meshes to export have no faces"):
        bpy.ops.export_mesh.qz(filepath=os.path.join(tmp, "points.qz"))
    assert not os.path.exists(os.path.join(tmp, "points.qz"))


# ---- export ------------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["pmp_fandisk_quads.obj", "osd_catmark_lefthanded.obj", "osd_catmark_nonquads.obj",
                                  "vcl_spot_quadrangulated.obj"])
def test_export_then_decompress_gives_the_original(name, tmp):
    """Import (default axes), export (default axes), `quadzip decompress`: the original OBJ's
    faces and positions exactly, and its UVs exactly (the shared tools' independent checks)."""
    ob = import_qz(qz_of(name, tmp))
    out = os.path.join(tmp, "out.qz")
    assert bpy.ops.export_mesh.qz(filepath=out) == {'FINISHED'}
    back = os.path.join(tmp, "back.obj")
    cli("decompress", out, "-o", back, "-f")
    r = subprocess.run(["/usr/bin/python3", os.path.join(TOOLS, "mesh_compare.py"), corpus(name), back],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and r.stdout.startswith("equal"), r.stdout + r.stderr
    original = quadzip.read(corpus(name))
    exported = quadzip.read(back)
    if original.uv is not None:
        assert cycles(exported.vertices, exported.face_sizes, exported.corners, uv_per_corner(exported)) == \
            cycles(original.vertices, original.face_sizes, original.corners, uv_per_corner(original))
    assert ob.name in {t["object"] for t in exported.tags[0]}


def test_blender_floats_come_back_bit_for_bit_and_bits_quantize(tmp):
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=30, y_subdivisions=20)
    ob = bpy.context.active_object
    me = ob.data
    co = np.empty(len(me.vertices) * 3, dtype=np.float32)
    me.vertices.foreach_get("co", co)
    co = co + np.random.default_rng(5).standard_normal(co.shape).astype(np.float32) * np.float32(1e-3)
    me.vertices.foreach_set("co", co)  # values no decimal grid holds
    out = os.path.join(tmp, "grid.qz")
    assert bpy.ops.export_mesh.qz(filepath=out, **IDENTITY) == {'FINISHED'}
    m = quadzip.decode(open(out, "rb").read())
    assert sorted(map(tuple, m.vertices.view(np.uint32).tolist())) == \
        sorted(map(tuple, co.reshape(-1, 3).view(np.uint32).tolist()))
    assert set(m.face_sizes.tolist()) == {4}
    lossy = os.path.join(tmp, "grid14.qz")
    assert bpy.ops.export_mesh.qz(filepath=lossy, position_bits=14, **IDENTITY) == {'FINISHED'}
    q = quadzip.decode(open(lossy, "rb").read())
    assert q.info["quantization_bits"] == 14 and os.path.getsize(lossy) < os.path.getsize(out)
    step = (co.reshape(-1, 3).max(0) - co.reshape(-1, 3).min(0)).max() / (2 ** 14 - 1)
    a, b = np.sort(m.vertices, axis=0), np.sort(q.vertices, axis=0)
    assert np.abs(a - b).max() <= step


def test_modifiers_world_space_and_several_objects(tmp):
    bpy.ops.mesh.primitive_cube_add(location=(3, 0, 0))
    cube = bpy.context.active_object
    cube.modifiers.new("subdivide", 'SUBSURF').levels = 1
    bpy.ops.mesh.primitive_cube_add(location=(0, 0, 0))
    bpy.ops.object.select_all(action='SELECT')
    plain, applied = os.path.join(tmp, "plain.qz"), os.path.join(tmp, "applied.qz")
    assert bpy.ops.export_mesh.qz(filepath=plain, **IDENTITY) == {'FINISHED'}
    assert bpy.ops.export_mesh.qz(filepath=applied, use_mesh_modifiers=True, **IDENTITY) == {'FINISHED'}
    p, a = quadzip.decode(open(plain, "rb").read()), quadzip.decode(open(applied, "rb").read())
    assert len(p.face_sizes) == 12 and len(a.face_sizes) == 6 + 24
    assert {t["object"] for t in p.tags[0]} == {"Cube", "Cube.001"}
    assert p.vertices[:, 0].max() == 4.0  # the moved cube in world space: x from 2 to 4
    local = os.path.join(tmp, "local.qz")
    assert bpy.ops.export_mesh.qz(filepath=local, use_world_space=False, **IDENTITY) == {'FINISHED'}
    assert quadzip.decode(open(local, "rb").read()).vertices[:, 0].max() == 1.0


def test_import_export_import_is_stable(tmp):
    first = import_qz(qz_of("osd_catmark_lefthanded.obj", tmp))
    a = blender_mesh(first)
    mats_a = Counter(first.data.materials[p.material_index].name for p in first.data.polygons)
    smooth_a = sum(p.use_smooth for p in first.data.polygons)
    out = os.path.join(tmp, "again.qz")
    assert bpy.ops.export_mesh.qz(filepath=out) == {'FINISHED'}
    second = import_qz(out)
    b = blender_mesh(second)
    assert cycles(a[0], a[1], a[2], a[3]) == cycles(b[0], b[1], b[2], b[3])
    assert Counter(second.data.materials[p.material_index].name for p in second.data.polygons) == mats_a
    assert sum(p.use_smooth for p in second.data.polygons) == smooth_a
    assert second.data.has_custom_normals


def test_nothing_lost_that_blenders_obj_round_trip_keeps(tmp):
    """Blender's own OBJ importer and exporter against ours on the same file: every kind of data
    the OBJ round trip keeps, the .qz round trip keeps too."""
    name = "osd_catmark_lefthanded.obj"
    bpy.ops.wm.obj_import(filepath=corpus(name))
    via_obj = os.path.join(tmp, "via_blender.obj")
    bpy.ops.wm.obj_export(filepath=via_obj, export_selected_objects=False, export_materials=False)
    clear_scene()
    import_qz(qz_of(name, tmp))
    out = os.path.join(tmp, "via.qz")
    assert bpy.ops.export_mesh.qz(filepath=out) == {'FINISHED'}
    ours = quadzip.decode(open(out, "rb").read())
    theirs = quadzip.read(via_obj)
    original = quadzip.read(corpus(name))
    assert sorted(theirs.face_sizes.tolist()) == sorted(ours.face_sizes.tolist()) == sorted(original.face_sizes.tolist())
    for kind in ("uv", "normals", "tags"):
        if getattr(theirs, kind) is not None:
            assert getattr(ours, kind) is not None, kind
    materials = lambda m: {t["material"] for t in m.tags[0]} - {""}  # noqa: E731
    smoothing = lambda m: Counter(m.tags[0][i]["smoothing"] not in ("", "off") for i in m.tags[1].tolist())  # noqa: E731
    assert materials(theirs) <= materials(ours)
    assert smoothing(ours) == smoothing(original)
    # positions: ours exact; Blender's OBJ writes 6 decimals
    assert cycles(ours.vertices, ours.face_sizes, ours.corners) == \
        cycles(original.vertices, original.face_sizes, original.corners)


# ---- a picture -----------------------------------------------------------------------------

def test_render_of_an_imported_mesh_is_not_blank(tmp):
    """Cycles on the CPU (Workbench and Eevee need a GPU context, which -b has not); the quad
    wireframe drawn by a Wireframe modifier on a copy. Kept in QZ_ARTIFACTS if set."""
    from mathutils import Vector

    ob = import_qz(qz_of("vcl_spot_quadrangulated.obj", tmp))
    scene = bpy.context.scene
    wire = ob.copy()
    wire.data = ob.data
    scene.collection.objects.link(wire)
    mod = wire.modifiers.new("wire", 'WIREFRAME')
    mod.thickness = 0.004 * max(ob.dimensions)
    mod.use_even_offset = False  # no spikes at sharp corners
    dark, light = bpy.data.materials.new("wire"), bpy.data.materials.new("surface")
    dark.diffuse_color, light.diffuse_color = (0.02, 0.02, 0.03, 1), (0.75, 0.78, 0.85, 1)
    for m, rgba in ((dark, (0.02, 0.02, 0.03, 1)), (light, (0.7, 0.75, 0.85, 1))):
        m.use_nodes = True
        m.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = rgba
    ob.data.materials.clear()
    ob.active_material = light
    wire.material_slots[0].link = 'OBJECT'
    wire.material_slots[0].material = dark
    center = sum((ob.matrix_world @ Vector(c) for c in ob.bound_box), Vector()) / 8
    size = max(ob.dimensions)
    cam = bpy.data.objects.new("cam", bpy.data.cameras.new("cam"))
    cam.location = center + Vector((1.15, 1.45, 0.7)) * size
    cam.rotation_euler = (center - cam.location).to_track_quat('-Z', 'Y').to_euler()
    scene.collection.objects.link(cam)
    scene.camera = cam
    sun = bpy.data.objects.new("sun", bpy.data.lights.new("sun", 'SUN'))
    sun.rotation_euler = (0.7, 0.2, 0.5)
    scene.collection.objects.link(sun)
    scene.world = bpy.data.worlds.new("w")
    scene.world.color = (0.9, 0.9, 0.92)
    scene.render.engine = 'CYCLES'
    scene.cycles.device = 'CPU'
    scene.cycles.samples = 16
    scene.cycles.use_denoising = False  # Debian's build has no OpenImageDenoise
    scene.render.resolution_x, scene.render.resolution_y = 640, 480
    shot = os.path.join(os.environ.get("QZ_ARTIFACTS", tmp), "blender_import.png")
    scene.render.filepath = shot
    bpy.ops.render.render(write_still=True)
    img = bpy.data.images.load(shot)
    px = np.empty(img.size[0] * img.size[1] * 4, dtype=np.float32)
    img.pixels.foreach_get(px)
    lum = px.reshape(-1, 4)[:, :3].mean(axis=1)
    assert img.size[:] == (640, 480)
    background = np.median(lum[:640])  # the top row: sky
    covered = np.abs(lum - background) > 0.05
    assert 0.1 < covered.mean() < 0.9  # the mesh fills a good part of the picture, not all of it
    assert (lum < 0.5).mean() > 0.002  # and its wireframe lines are drawn
