"""The Python module: exact round trips on the corpus, attributes, errors, file I/O, the
GIL, and installing it with pip into a venv. Run by scripts/test.sh with Debian's pytest:
    PYTHONPATH=OUT /usr/bin/python3 -m pytest python/tests   (OUT from scripts/build_python.sh)
"""

import os
import subprocess
import sys
import threading
import time
from collections import Counter

import numpy as np
import pytest

import quadzip

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
CORPUS = os.environ.get("QZ_CORPUS_DIR", os.path.join(ROOT, "..", "shared", "corpus"))


def corpus(name):
    path = os.path.join(CORPUS, name)
    if not os.path.exists(path):
        pytest.fail(f"corpus not found at {CORPUS}")
    return path


def face_cycles(mesh):
    """Faces as oriented cycles of exact positions, each rotated to its smallest position: a
    multiset that ignores the codec's renumbering of vertices and faces and its choice of first
    corner, and nothing else."""
    pos = [tuple(p) for p in mesh.vertices.view(np.uint32).tolist()]  # bits, so -0.0 != 0.0
    out = Counter()
    start = 0
    for k in mesh.face_sizes.tolist():
        cyc = [pos[v] for v in mesh.corners[start:start + k].tolist()]
        start += k
        i = min(range(k), key=lambda j: cyc[j:] + cyc[:j])
        out[tuple(cyc[i:] + cyc[:i])] += 1
    return out


def same_mesh(a, b):
    assert len(a.vertices) == len(b.vertices)
    assert Counter(map(tuple, a.vertices.view(np.uint32).tolist())) == \
        Counter(map(tuple, b.vertices.view(np.uint32).tolist()))
    assert face_cycles(a) == face_cycles(b)


@pytest.mark.parametrize("name", ["pmp_fandisk_quads.obj", "osd_catmark_bishop.obj", "cino_lion_vase_poly.obj",
                                  "igl_3holes.obj", "osd_catmark_nonquads.obj", "draco_bun_zipper.obj"])
def test_corpus_round_trip_is_exact(name):
    m = quadzip.read(corpus(name))
    data = quadzip.encode(m.vertices, (m.face_sizes, m.corners))
    d = quadzip.decode(data)
    assert d.vertices.dtype == np.float32 and d.vertices.shape == m.vertices.shape
    assert d.corners.dtype == np.uint32 and d.face_sizes.sum() == len(d.corners)
    same_mesh(m, d)
    info = d.info
    assert info["format_version"].startswith(quadzip.format_version.split(".")[0] + ".")
    assert info["vertices"] == len(m.vertices) and info["faces"] == len(m.face_sizes)
    assert info["bytes_total"] == len(data)


def test_quantized_positions_stay_within_half_a_step():
    m = quadzip.read(corpus("pmp_fandisk_quads.obj"))
    d = quadzip.decode(quadzip.encode(m.vertices, m.faces, bits=11))
    assert d.info["quantization_bits"] == 11
    extent = float((m.vertices.max(0) - m.vertices.min(0)).max())
    step = extent / (2 ** 11 - 1)
    # decoded vertex i has the input's position to within half a step: compare sorted per axis
    for a in range(3):
        assert np.max(np.abs(np.sort(d.vertices[:, a]) - np.sort(m.vertices[:, a]))) <= step / 2 * 1.001


def test_faces_of_one_degree_or_a_clear_error():
    quads = quadzip.decode(quadzip.encode(*cube()))
    assert quads.faces.shape == (6, 4)
    mixed = quadzip.read(corpus("osd_catmark_bishop.obj"))
    with pytest.raises(ValueError, match="face_sizes"):
        mixed.faces


def cube():
    v = np.array([[(i >> a) & 1 for a in range(3)] for i in range(8)], dtype=np.float32)
    f = np.array([[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]])
    return v, f


def test_uv_and_normals_come_back_exactly_per_corner():
    v, f = cube()
    rng = np.random.default_rng(1)
    uv = rng.random((30, 2), dtype=np.float32)
    uv_idx = rng.integers(0, 30, size=24)
    uv_idx[5] = -1  # a corner without a texture coordinate
    nrm = rng.standard_normal((8, 3)).astype(np.float32)
    nrm_idx = f.reshape(-1)  # one normal per vertex
    d = quadzip.decode(quadzip.encode(v, f, uv=(uv, uv_idx), normals=(nrm, nrm_idx)))
    assert d.info["texcoords"] > 0 and d.info["normals"] == 8
    # per decoded corner, the value it had: corners matched through their vertices' exact positions
    want = Counter()
    for c, vert in enumerate(f.reshape(-1)):
        u = tuple(uv[uv_idx[c]]) if uv_idx[c] >= 0 else None
        want[(tuple(v[vert]), u, tuple(nrm[nrm_idx[c]]))] += 1
    assert corner_values(d) == want
    # a decoded mesh, corners without a value included, goes back out as it came
    again = quadzip.decode(quadzip.encode(d.vertices, (d.face_sizes, d.corners), uv=d.uv, normals=d.normals))
    assert corner_values(again) == want


def corner_values(d):
    """Per decoded corner: its vertex's position, its texture coordinate (None if none), its normal."""
    got = Counter()
    duv, duv_idx = d.uv
    dn, dn_idx = d.normals
    for c, vert in enumerate(d.corners.tolist()):
        u = tuple(duv[duv_idx[c]]) if duv_idx[c] != 0xFFFFFFFF else None
        got[(tuple(d.vertices[vert]), u, tuple(dn[dn_idx[c]]))] += 1
    return got


def face_tag_multiset(mesh):
    """Per face: its cycle of positions (as face_cycles) with the tag it carries."""
    table, idx = mesh.tags
    pos = [tuple(p) for p in mesh.vertices.view(np.uint32).tolist()]
    out, start = Counter(), 0
    for f, k in enumerate(mesh.face_sizes.tolist()):
        cyc = [pos[v] for v in mesh.corners[start:start + k].tolist()]
        start += k
        i = min(range(k), key=lambda j: cyc[j:] + cyc[:j])
        out[(tuple(cyc[i:] + cyc[:i]), tuple(sorted(table[idx[f]].items())))] += 1
    return out


def test_tags_colours_and_material_libraries_travel(tmp_path):
    """Materials, groups and smoothing per face (what Blender needs for material slots and
    shading), mtllib lines and vertex colours: through encode/decode and through OBJ."""
    m = quadzip.read(corpus("osd_catmark_lefthanded.obj"))  # smoothing on and off, face by face
    assert m.tags is not None
    table, idx = m.tags
    assert len(idx) == len(m.face_sizes) and len({t["smoothing"] for t in table}) > 10
    m.material_libraries = ["a.mtl", "b c.mtl"]
    colors = np.random.default_rng(2).random((len(m.vertices), 3), dtype=np.float32)
    data = quadzip.encode(m.vertices, (m.face_sizes, m.corners), uv=m.uv, normals=m.normals, colors=colors,
                          tags=m.tags, material_libraries=m.material_libraries)
    d = quadzip.decode(data)
    assert d.material_libraries == m.material_libraries
    assert face_tag_multiset(d) == face_tag_multiset(m)
    by_position = {tuple(p): tuple(c) for p, c in zip(m.vertices.tolist(), colors.tolist())}
    assert [by_position[tuple(p)] for p in d.vertices.tolist()] == [tuple(c) for c in d.colors.tolist()]
    # colour_bits=8: bytes / 255, within 1/510 of each colour, and smaller
    small = quadzip.encode(m.vertices, (m.face_sizes, m.corners), colors=colors, color_bits=8)
    assert len(small) < len(quadzip.encode(m.vertices, (m.face_sizes, m.corners), colors=colors))
    q = quadzip.decode(small)
    want = np.array([by_position[tuple(p)] for p in q.vertices.tolist()])
    assert np.abs(q.colors - want).max() <= 1 / 510 + 1e-7
    assert np.abs(q.colors * 255.0 - np.round(q.colors * 255.0)).max() < 1e-3  # bytes / 255
    with pytest.raises(quadzip.Error, match="colour quantization"):
        quadzip.encode(m.vertices, (m.face_sizes, m.corners), colors=colors, color_bits=7)
    d.colors = None
    quadzip.write(tmp_path / "back.obj", d)
    again = quadzip.read(tmp_path / "back.obj")
    assert face_tag_multiset(again) == face_tag_multiset(m) and again.material_libraries == m.material_libraries
    faces = len(m.face_sizes)
    with pytest.raises(quadzip.Error, match="unknown key 'materal'"):
        quadzip.encode(m.vertices, (m.face_sizes, m.corners), tags=([{"materal": "x"}], np.zeros(faces, int)))
    with pytest.raises(quadzip.Error, match=r"face_indices\[0\] = 1 is past the table's 1 entries"):
        quadzip.encode(m.vertices, (m.face_sizes, m.corners), tags=([{"material": "x"}], np.ones(faces, int)))
    with pytest.raises(quadzip.Error, match="3 colours for"):
        quadzip.encode(m.vertices, (m.face_sizes, m.corners), colors=np.zeros((3, 3)))


@pytest.mark.parametrize("data", [b"", b"QZIP", b"not a mesh at all", b"\x7fELF" + bytes(100)])
def test_hostile_bytes_raise_the_library_error(data):
    with pytest.raises(quadzip.Error):
        quadzip.decode(data)


def test_every_truncation_and_bit_flip_is_an_error_or_a_valid_mesh():
    data = quadzip.encode(*cube())
    for n in range(len(data)):
        with pytest.raises(quadzip.Error):
            quadzip.decode(data[:n])
    original = quadzip.decode(data)
    rejected = 0
    for i in range(len(data)):
        forged = bytearray(data)
        forged[i] ^= 0x20
        try:
            d = quadzip.decode(bytes(forged))
        except quadzip.Error:
            rejected += 1
            continue
        same_mesh(original, d)  # e.g. a later minor version: the same mesh
    assert rejected >= len(data) - 2


def test_bad_meshes_are_named():
    v, f = cube()
    with pytest.raises(quadzip.Error, match="face 2 references vertex 9 but the mesh has 8"):
        quadzip.encode(v, np.vstack([f[:1], f[1:2] + 4, f[2:]]))
    with pytest.raises(quadzip.Error, match=r"shape \(N, 3\)"):
        quadzip.encode(v[:, :2], f)
    with pytest.raises(quadzip.Error, match="integers"):
        quadzip.encode(v, f.astype(np.float64))
    with pytest.raises(quadzip.Error, match="add up to"):
        quadzip.encode(v, (np.array([4, 4]), np.arange(7)))
    with pytest.raises(quadzip.Error, match="inconsistent orientation"):
        flipped = f.copy()
        flipped[0] = flipped[0][::-1]
        quadzip.encode(v, flipped, strict=True)
    assert isinstance(quadzip.Error("x"), ValueError)


def test_read_write_files(tmp_path):
    m = quadzip.read(corpus("pmp_hole_capsule.obj"))
    for ext in ("qz", "obj", "ply"):
        path = tmp_path / f"m.{ext}"
        quadzip.write(path, m)
        same_mesh(m, quadzip.read(path))
    quadzip.write(tmp_path / "q.qz", m, bits=12)
    assert quadzip.read(tmp_path / "q.qz").info["quantization_bits"] == 12
    (tmp_path / "bad.qz").write_bytes(b"QZIP" + bytes(30))
    with pytest.raises(quadzip.Error, match="bad.qz"):
        quadzip.read(tmp_path / "bad.qz")
    with pytest.raises(ValueError, match="write .qz, .obj or .ply"):
        quadzip.write(tmp_path / "m.stl", m)
    (tmp_path / "lines.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\nf 1 2 3\n")
    with pytest.warns(UserWarning, match="`l` line ignored"):
        assert len(quadzip.read(tmp_path / "lines.obj").face_sizes) == 1


def big_mesh():
    # a torus of 400 x 400 quads, jittered
    n = 400
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    u, w = 2 * np.pi * i / n, 2 * np.pi * j / n
    ring = 3 + np.cos(w)
    v = np.stack([ring * np.cos(u), ring * np.sin(u), np.sin(w)], -1).reshape(-1, 3).astype(np.float32)
    v += np.random.default_rng(0).normal(0, 1e-3, v.shape).astype(np.float32)
    a = (i * n + j).reshape(-1)
    b = (((i + 1) % n) * n + j).reshape(-1)
    c = (((i + 1) % n) * n + (j + 1) % n).reshape(-1)
    d = (i * n + (j + 1) % n).reshape(-1)
    return v, np.stack([a, b, c, d], -1)


def test_the_gil_is_released_while_decoding():
    """While one thread decodes a large mesh, another Python thread keeps running."""
    data = quadzip.encode(*big_mesh(), bits=14)
    ticks = 0
    done = threading.Event()

    def count():
        nonlocal ticks
        while not done.is_set():
            ticks += 1
            time.sleep(0)

    t = threading.Thread(target=count)
    t.start()
    try:
        before = ticks
        for _ in range(3):
            quadzip.decode(data)
        during = ticks - before
    finally:
        done.set()
        t.join()
    assert during > 100, f"the other thread ran {during} times during three decodes"


def test_threads_decode_in_parallel_and_agree():
    data = quadzip.encode(*big_mesh())
    results = [None] * 4

    def work(k):
        results[k] = quadzip.decode(data)

    threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for r in results[1:]:
        assert np.array_equal(r.vertices.view(np.uint32), results[0].vertices.view(np.uint32))
        assert np.array_equal(r.corners, results[0].corners)


def test_parts_code_on_threads_with_the_same_bytes_and_mesh():
    mesh = quadzip.read(corpus("alec_horse.obj"))  # 97k triangles, not symmetric
    args = dict(uv=mesh.uv, normals=mesh.normals)
    whole = quadzip.encode(mesh.vertices, (mesh.face_sizes, mesh.corners), part_faces=0, **args)
    one = quadzip.encode(mesh.vertices, (mesh.face_sizes, mesh.corners), part_faces=8000, **args)
    two = quadzip.encode(mesh.vertices, (mesh.face_sizes, mesh.corners), part_faces=8000, threads=2, **args)
    assert one == two
    assert quadzip.inspect(one)["parts"] >= 6
    assert "parts" not in quadzip.inspect(whole)
    assert len(one) < 1.05 * len(whole)
    a, b = quadzip.decode(one), quadzip.decode(one, threads=0)
    assert np.array_equal(a.vertices.view(np.uint32), b.vertices.view(np.uint32))
    assert np.array_equal(a.corners, b.corners) and np.array_equal(a.face_sizes, b.face_sizes)
    assert face_cycles(a) == face_cycles(mesh)


def test_encode_reports_each_part_and_raises_the_callers_error():
    mesh = quadzip.read(corpus("alec_horse.obj"))
    faces = (mesh.face_sizes, mesh.corners)
    heard = []
    data = quadzip.encode(mesh.vertices, faces, part_faces=8000, threads=2, on_part=lambda d, n: heard.append((d, n)))
    parts = quadzip.inspect(data)["parts"]
    assert heard == [(i + 1, parts) for i in range(parts)]
    assert data == quadzip.encode(mesh.vertices, faces, part_faces=8000)

    def stop(done, parts):
        raise KeyError("stop")

    with pytest.raises(KeyError):
        quadzip.encode(mesh.vertices, faces, part_faces=8000, on_part=stop)


def test_decode_parts_hands_out_the_parts_in_order():
    mesh = quadzip.read(corpus("alec_horse.obj"))  # positions and faces only: decodable part by part
    data = quadzip.encode(mesh.vertices, (mesh.face_sizes, mesh.corners), part_faces=8000)  # lossless: always in parts
    whole = quadzip.decode(data)
    for threads in (1, 2):
        parts = []
        quadzip.decode_parts(data, parts.append, threads=threads)
        assert len(parts) == quadzip.inspect(data)["parts"] >= 6
        assert [p["index"] for p in parts] == list(range(len(parts)))
        assert all(p["count"] == len(parts) for p in parts)
        vertices = np.concatenate([p["positions"] for p in parts])
        assert np.array_equal(vertices.view(np.uint32), whole.vertices.view(np.uint32))
        assert np.array_equal(np.concatenate([p["face_sizes"] for p in parts]), whole.face_sizes)
        assert np.array_equal(np.concatenate([p["corners"] for p in parts]), whole.corners)
        starts = np.cumsum([0] + [len(p["positions"]) for p in parts])[:-1]
        assert [p["first_vertex"] for p in parts] == starts.tolist()
        # every corner names a vertex of its part or an earlier one
        assert all(int(p["corners"].max()) < p["first_vertex"] + len(p["positions"]) for p in parts)


def test_part_encoder_codes_the_parts_decode_parts_gives_back():
    mesh = quadzip.read(corpus("alec_horse.obj"))
    data = quadzip.encode(mesh.vertices, (mesh.face_sizes, mesh.corners), part_faces=8000)
    whole = quadzip.decode(data)
    parts = []
    quadzip.decode_parts(data, parts.append)
    streams = []
    for threads in (1, 2):
        e = quadzip.PartEncoder(whole.vertices, threads=threads)
        for p in parts:  # each part's own faces, as a file in parts order holds them
            e.add((p["face_sizes"], p["corners"]))
        streams.append(e.finish())
    assert streams[0] == streams[1]
    assert quadzip.inspect(streams[0])["parts"] == len(parts)
    back = quadzip.decode(streams[0])
    assert back.vertices.shape == whole.vertices.shape
    assert face_cycles(back) == face_cycles(whole)  # the same faces over the same positions
    assert len(streams[0]) < 1.02 * len(data)
    quantized = quadzip.PartEncoder(whole.vertices, bits=12)
    for p in parts:
        quantized.add((p["face_sizes"], p["corners"]))
    assert quadzip.inspect(quantized.finish())["quantization_bits"] == 12
    bad = quadzip.PartEncoder(whole.vertices)
    with pytest.raises(quadzip.Error, match="references vertex"):
        bad.add(np.array([[0, 1, 2, len(whole.vertices) + 5]]))
    with pytest.raises(quadzip.Error, match="references vertex"):
        bad.finish()  # the error stays


def test_decode_parts_raises_the_callers_and_the_streams_errors():
    mesh = quadzip.read(corpus("alec_horse.obj"))
    data = quadzip.encode(mesh.vertices, (mesh.face_sizes, mesh.corners), part_faces=8000)  # lossless: always in parts
    seen = []

    def stop_at_third(part):
        seen.append(part["index"])
        if part["index"] == 2:
            raise KeyError("enough")

    with pytest.raises(KeyError, match="enough"):
        quadzip.decode_parts(data, stop_at_third, threads=2)
    assert seen == [0, 1, 2]
    with pytest.raises(quadzip.Error):
        quadzip.decode_parts(data[: len(data) // 2], lambda part: None)
    with_uv = quadzip.encode(mesh.vertices, (mesh.face_sizes, mesh.corners), normals=mesh.normals)
    with pytest.raises(quadzip.Error, match="decode"):  # a mesh that needs the whole of it
        quadzip.decode_parts(with_uv, lambda part: None)


def test_stream_decoder_hands_out_parts_while_the_bytes_arrive():
    mesh = quadzip.read(corpus("alec_horse.obj"))
    data = quadzip.encode(mesh.vertices, (mesh.face_sizes, mesh.corners), part_faces=8000)  # lossless: always in parts
    whole = quadzip.decode(data)
    parts, fed_when = [], []
    fed = [0]

    def on_part(part):
        parts.append(part)
        fed_when.append(fed[0])

    d = quadzip.StreamDecoder(on_part, threads=2)
    for at in range(0, len(data), 4096):
        chunk = data[at:at + 4096]
        fed[0] = at + len(chunk)
        d.feed(memoryview(chunk))
    d.finish()
    assert d.parts_done == d.part_count == len(parts) == quadzip.inspect(data)["parts"] >= 6
    assert fed_when[0] < len(data) // 2  # the first part long before the last byte
    assert np.array_equal(np.concatenate([p["positions"] for p in parts]).view(np.uint32), whole.vertices.view(np.uint32))
    assert np.array_equal(np.concatenate([p["corners"] for p in parts]), whole.corners)
    # a stream cut short, or corrupted late, raises at the end; the error sticks
    cut = quadzip.StreamDecoder(lambda part: None)
    cut.feed(data[: len(data) - 100])
    with pytest.raises(quadzip.Error, match="truncated"):
        cut.finish()
    with pytest.raises(quadzip.Error, match="truncated"):
        cut.feed(b"x")
    bad = bytearray(data)
    bad[-50] ^= 1
    late = quadzip.StreamDecoder(lambda part: None)
    with pytest.raises(quadzip.Error):
        late.feed(bytes(bad))
        late.finish()
    seen = []

    def stop_at_second(part):
        seen.append(part["index"])
        if part["index"] == 1:
            raise KeyError("enough")

    stopped = quadzip.StreamDecoder(stop_at_second)
    with pytest.raises(KeyError, match="enough"):
        stopped.feed(data)
    assert seen == [0, 1]


def test_pip_installs_it_into_a_venv(tmp_path):
    """The Python way: a venv over Debian's packages, pip with Debian's setuptools and pybind11."""
    venv = tmp_path / "v"
    subprocess.run(["/usr/bin/python3", "-m", "venv", "--system-site-packages", str(venv)], check=True)
    pip = subprocess.run([str(venv / "bin" / "pip"), "install", "--no-build-isolation", "--no-index", "-q",
                          os.path.join(ROOT, "python")], capture_output=True, text=True)
    assert pip.returncode == 0, pip.stdout + pip.stderr
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    run = subprocess.run([str(venv / "bin" / "python"), "-c",
                          "import quadzip, numpy as np; "
                          "v = np.zeros((4, 3), np.float32); v[1, 0] = v[2, 0] = v[2, 1] = v[3, 1] = 1; "
                          "m = quadzip.decode(quadzip.encode(v, np.array([[0, 1, 2, 3]]))); "
                          "print(quadzip.__file__, m.faces.shape)"],
                         capture_output=True, text=True, cwd=str(tmp_path), env=env)
    assert run.returncode == 0, run.stderr
    assert str(venv) in run.stdout and "(1, 4)" in run.stdout


def test_meshio_reads_and_writes_qz(tmp_path):
    import meshio  # Debian's python3-meshio (scripts/install_deps.sh)
    import quadzip.meshio  # noqa: F401  registers .qz

    m = quadzip.read(corpus("osd_catmark_nonquads.obj"))  # triangles, quads and n-gons
    assert set(m.face_sizes.tolist()) - {3, 4}, "the mesh should have n-gons"
    starts = np.concatenate([[0], np.cumsum(m.face_sizes, dtype=np.int64)[:-1]])
    cells = []
    for k in sorted(set(m.face_sizes.tolist())):
        rows = starts[m.face_sizes == k]
        cells.append(("triangle" if k == 3 else "quad" if k == 4 else "polygon",
                      m.corners[rows[:, None] + np.arange(k)[None, :]]))
    meshio.write(tmp_path / "m.qz", meshio.Mesh(m.vertices, cells))
    back = meshio.read(tmp_path / "m.qz")
    assert {c.type for c in back.cells} == {c[0] for c in cells}
    sizes = np.concatenate([np.full(len(c.data), c.data.shape[1]) for c in back.cells])
    corners = np.concatenate([c.data.reshape(-1) for c in back.cells])
    same_mesh(m, quadzip.Mesh(np.asarray(back.points, dtype=np.float32), sizes, corners))
    meshio.write(tmp_path / "q.qz", meshio.Mesh(m.vertices, cells), bits=12)
    assert quadzip.read(tmp_path / "q.qz").info["quantization_bits"] == 12
    with pytest.raises(quadzip.Error, match="tetra"):
        meshio.write(tmp_path / "t.qz", meshio.Mesh(m.vertices[:4], [("tetra", np.array([[0, 1, 2, 3]]))]))
    assert not (tmp_path / "t.qz").exists()


def test_dask_compresses_a_tree_on_a_local_cluster(tmp_path):
    """Two worker processes on 127.0.0.1, started and stopped inside the test."""
    from distributed import Client

    from quadzip.dask import compress_tree, decompress_tree, format_table, local_cluster

    src = tmp_path / "in"
    (src / "a" / "b").mkdir(parents=True)
    names = ["pmp_fandisk_quads.obj", "osd_catmark_bishop.obj", "igl_3holes.obj"]
    for i, name in enumerate(names):
        folder = src / ("a" if i == 1 else "a/b" if i == 2 else "")
        (folder / name).write_bytes(open(corpus(name), "rb").read())
    (src / "a" / "broken.obj").write_text("v 0 0 0\nf 1 2 3\n")
    (src / "notes.txt").write_text("not a mesh")
    with local_cluster(2) as cluster, Client(cluster) as client:
        # Dask's default MALLOC_TRIM_THRESHOLD_ makes the codec 2.4x slower; our workers go without it
        environ = client.run(lambda: os.environ.get("MALLOC_TRIM_THRESHOLD_"))
        assert list(environ.values()) == [None, None]
        assert all(address.startswith("tcp://127.0.0.1:") for address in environ)
        rows = compress_tree(src, tmp_path / "out", client=client, bits=14)
        back = decompress_tree(tmp_path / "out", tmp_path / "back", client=client)
    by_path = {r["path"]: r for r in rows}
    assert sorted(by_path) == ["a/b/igl_3holes.obj", "a/broken.obj", "a/osd_catmark_bishop.obj", "pmp_fandisk_quads.obj"]
    assert "references vertex 2" in by_path["a/broken.obj"]["error"]
    assert not (tmp_path / "out" / "a" / "broken.qz").exists()
    for rel in ("pmp_fandisk_quads", "a/osd_catmark_bishop", "a/b/igl_3holes"):
        row = by_path[rel + ".obj"]
        assert row["error"] == "" and row["bytes_out"] == os.path.getsize(tmp_path / "out" / (rel + ".qz"))
        assert row["ratio"] > 3
        original = quadzip.read(src / (rel + ".obj"))
        decoded = quadzip.read(tmp_path / "back" / (rel + ".obj"))
        assert len(decoded.vertices) == len(original.vertices)
        assert sorted(decoded.face_sizes.tolist()) == sorted(original.face_sizes.tolist())
    assert [r["error"] for r in back] == ["", "", ""]
    assert "3 of 4 files" in format_table(rows)
