"""quadzip.dask.compress_tree over a folder with one worker process and with two, same run.

    PYTHONPATH=OUT /usr/bin/python3 bench/bench_dask.py FOLDER [BITS] [ROUNDS]

Both clusters stay up for the whole run and take turns (ROUNDS each, default 5), so that the
machine's drift (page cache, other load) falls on both alike; prints the best wall time of each
(cluster start excluded) and their ratio."""

import sys
import tempfile
import time

from distributed import Client

from quadzip.dask import compress_tree, local_cluster


def cluster(workers):
    c = local_cluster(workers)
    return c, Client(c)


def once(client, src, bits):
    with tempfile.TemporaryDirectory() as out:
        t = time.perf_counter()
        rows = compress_tree(src, out, client=client, bits=bits)
        return time.perf_counter() - t, rows


def main():
    src = sys.argv[1]
    bits = int(sys.argv[2]) if len(sys.argv) > 2 else 14
    rounds = int(sys.argv[3]) if len(sys.argv) > 3 else 5
    (c1, one), (c2, two) = cluster(1), cluster(2)
    try:
        once(one, src, bits)  # warms the page cache and both clusters' imports
        once(two, src, bits)
        t1, t2 = [], []
        for _ in range(rounds):
            t, rows = once(one, src, bits)
            t1.append(t)
            t2.append(once(two, src, bits)[0])
    finally:
        for c in (one, two, c1, c2):
            c.close()
    failed = sum(1 for r in rows if r["error"])
    print(f"{src}: {len(rows)} files ({failed} failed) at {bits} bits: one worker {min(t1):.2f} s, "
          f"two {min(t2):.2f} s, speed-up {min(t1) / min(t2):.2f}x (best of {rounds} each, interleaved)")


if __name__ == "__main__":
    main()
