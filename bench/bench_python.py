"""The Python module's overhead and threads, against the C++ decoder in the same run.

    PYTHONPATH=OUT /usr/bin/python3 bench/bench_python.py MESH.obj QUADZIP_CLI [BITS]

Prints: the C++ in-process decode (from `quadzip verify`, min of 3), quadzip.decode (min of 5)
and their ratio; two Python threads decoding at once against two decodes in a row."""

import re
import subprocess
import sys
import threading
import time

import quadzip


def best(f, n):
    times = []
    for _ in range(n):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return min(times)


def main():
    path, cli = sys.argv[1], sys.argv[2]
    bits = int(sys.argv[3]) if len(sys.argv) > 3 else 14
    cpp = []
    for _ in range(3):
        out = subprocess.run([cli, "verify", "-q", str(bits), path], capture_output=True, text=True, check=True).stdout
        cpp.append(float(re.search(r"decode ([0-9.]+) ms", out).group(1)) / 1000)
    mesh = quadzip.read(path)
    data = quadzip.encode(mesh.vertices, (mesh.face_sizes, mesh.corners), bits=bits)
    py = best(lambda: quadzip.decode(data), 5)
    serial = best(lambda: (quadzip.decode(data), quadzip.decode(data)), 3)

    def two_threads():
        ts = [threading.Thread(target=quadzip.decode, args=(data,)) for _ in range(2)]
        for t in ts:
            t.start()
        for t in ts:
            t.join()

    parallel = best(two_threads, 3)
    print(f"{path}: {len(mesh.vertices)} vertices, {len(mesh.face_sizes)} faces, {len(data)} bytes at {bits} bits")
    print(f"  C++ decode {min(cpp) * 1000:.1f} ms, quadzip.decode {py * 1000:.1f} ms ({py / min(cpp):.3f}x)")
    print(f"  two decodes: in a row {serial * 1000:.1f} ms, two threads {parallel * 1000:.1f} ms "
          f"({parallel / serial:.3f}x)")


if __name__ == "__main__":
    main()
