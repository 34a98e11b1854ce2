"""A tree of meshes on a Dask ``distributed`` cluster, one task per file.

    from quadzip.dask import compress_tree, decompress_tree, format_table
    rows = compress_tree("scans/", "packed/", bits=14)              # a LocalCluster on this machine
    rows = compress_tree("scans/", "packed/", client=Client("tcp://scheduler:8786"))
    print(format_table(rows))

The output tree mirrors the input (``a/b.obj`` -> ``a/b.qz``); each worker writes its file
atomically (a temporary file renamed into place), so a failure never leaves half a file. A file
that fails is reported in its row (``error``) and never stops the others."""

from __future__ import annotations

import os
from typing import Iterable, List, Optional

import quadzip

_MESH_EXTENSIONS = (".obj", ".ply")


def _jobs(src: str, dst: str, extensions: Iterable[str], new_ext: str):
    jobs = []
    for folder, dirs, files in os.walk(src):
        dirs.sort()
        for name in sorted(files):
            if os.path.splitext(name)[1].lower() in extensions:
                path = os.path.join(folder, name)
                rel = os.path.relpath(path, src)
                jobs.append((path, os.path.join(dst, os.path.splitext(rel)[0] + new_ext), rel))
    return jobs


def _size(path):
    try:
        return os.path.getsize(path)
    except OSError:
        return 0


def _convert(job, options, compressing):
    """One file: read it, write it in the other form (atomically), and say how it went."""
    path, out, rel = job
    row = {"path": rel, "bytes_in": 0, "bytes_out": 0, "ratio": 0.0, "error": ""}
    try:
        row["bytes_in"] = os.path.getsize(path)
        mesh = quadzip.read(path)
        os.makedirs(os.path.dirname(out) or ".", exist_ok=True)
        quadzip.write(out, mesh, **options)
        row["bytes_out"] = os.path.getsize(out)
        small, large = (row["bytes_out"], row["bytes_in"]) if compressing else (row["bytes_in"], row["bytes_out"])
        row["ratio"] = large / small if small else 0.0
    except Exception as e:  # reported in the row: one bad file never stops the others
        row["error"] = str(e) if isinstance(e, quadzip.Error) else f"{type(e).__name__}: {e}"
    return row


def _compress_one(job, options):
    return _convert(job, options, True)


def _decompress_one(job, options):
    return _convert(job, options, False)


def local_cluster(workers: Optional[int] = None):
    """A ``distributed.LocalCluster`` on 127.0.0.1 for meshes: ``workers`` single-threaded processes
    (default: all cores), no dashboard, and glibc's own malloc tuning in the workers.

    Dask's nanny starts workers with ``MALLOC_TRIM_THRESHOLD_=65536``, which also turns off glibc's
    adaptive mmap threshold: every buffer above 128 KiB is then mapped afresh and faulted in page
    by page, and coding a mesh becomes about 2.4x slower (the corpus at 14 bits, one worker: 3.9 s
    against 1.6 s). The workers here start without it. For a cluster of your own, set
    ``distributed.nanny.pre-spawn-environ`` likewise in its Dask configuration."""
    import dask
    from distributed import LocalCluster

    environ = dict(dask.config.get("distributed.nanny.pre-spawn-environ", {}))
    environ.pop("MALLOC_TRIM_THRESHOLD_", None)
    with dask.config.set({"distributed.nanny.pre-spawn-environ": environ}):
        return LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
                            host="127.0.0.1", dashboard_address=None)


def _run(jobs, task, options, client, workers: Optional[int]):
    from distributed import Client

    if not jobs:
        return []
    own = client is None
    if own:
        cluster = local_cluster(workers)
        client = Client(cluster)
    try:
        # Largest files first, so that no big file starts last on a worker while the others idle;
        # the rows come back in path order.
        order = sorted(range(len(jobs)), key=lambda i: -_size(jobs[i][0]))
        futures = client.map(task, [jobs[i] for i in order], options=options, pure=False)
        rows = [None] * len(jobs)
        for i, row in zip(order, client.gather(futures)):
            rows[i] = row
        return rows
    finally:
        if own:
            client.close()
            cluster.close()


def compress_tree(src, dst, client=None, *, workers: Optional[int] = None, **options) -> List[dict]:
    """Compresses every .obj and .ply below ``src`` into the same tree below ``dst`` (as .qz).

    client: a ``distributed.Client``; None starts ``local_cluster(workers)`` (default: all cores,
    on 127.0.0.1) and stops it afterwards. options: as quadzip.encode's.
    Returns one row per file, in path order: path, bytes_in, bytes_out, ratio, error ("" if none)."""
    jobs = _jobs(os.fspath(src), os.fspath(dst), _MESH_EXTENSIONS, ".qz")
    return _run(jobs, _compress_one, options, client, workers)


def decompress_tree(src, dst, client=None, *, workers: Optional[int] = None, ext: str = ".obj") -> List[dict]:
    """Decompresses every .qz below ``src`` into ``dst`` as ``ext`` (.obj or .ply); rows as compress_tree's."""
    if ext not in _MESH_EXTENSIONS:
        raise ValueError(f"ext: .obj or .ply, not {ext!r}")
    jobs = _jobs(os.fspath(src), os.fspath(dst), (".qz",), ext)
    return _run(jobs, _decompress_one, {}, client, workers)


def format_table(rows: List[dict]) -> str:
    """The rows as a text table, with a total line."""
    lines = [f"{'path':40} {'bytes in':>12} {'bytes out':>12} {'ratio':>7}  error"]
    for r in rows:
        lines.append(f"{r['path'][:40]:40} {r['bytes_in']:>12} {r['bytes_out']:>12} {r['ratio']:>7.2f}  {r['error']}")
    ok = [r for r in rows if not r["error"]]
    tin, tout = sum(r["bytes_in"] for r in ok), sum(r["bytes_out"] for r in ok)
    lines.append(f"{len(ok)} of {len(rows)} files, {tin} -> {tout} bytes" + (f" ({tin / tout:.2f}x)" if tout else ""))
    return "\n".join(lines)
