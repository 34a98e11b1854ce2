"""quadzip.dask.compress_tree over a folder with one worker process and with two, same run.

    PYTHONPATH=OUT /usr/bin/python3 bench/bench_dask.py FOLDER [BITS]

Prints both wall times (min of 2, cluster start excluded) and their ratio."""

import sys
import tempfile
import time

from distributed import Client, LocalCluster

from quadzip.dask import compress_tree


def timed(src, workers, bits):
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as cluster, Client(cluster) as client:
        best = None
        for _ in range(2):
            with tempfile.TemporaryDirectory() as out:
                t = time.perf_counter()
                rows = compress_tree(src, out, client=client, bits=bits)
                elapsed = time.perf_counter() - t
            best = elapsed if best is None else min(best, elapsed)
        return best, rows


def main():
    src = sys.argv[1]
    bits = int(sys.argv[2]) if len(sys.argv) > 2 else 14
    one, rows = timed(src, 1, bits)
    two, _ = timed(src, 2, bits)
    failed = sum(1 for r in rows if r["error"])
    print(f"{src}: {len(rows)} files ({failed} failed) at {bits} bits: one worker {one:.2f} s, two {two:.2f} s, "
          f"speed-up {one / two:.2f}x")


if __name__ == "__main__":
    main()
