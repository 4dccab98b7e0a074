#!/usr/bin/env python3
"""DTW of two 3,600-point 2-D random walks (two 3-minute trials at 20 Hz), timed in one run on
the same data: dtw-python (the paper's package, symmetric2, distance only), dtaidistance's C
implementation (dtw_ndim.distance_fast, its own step rule, no pruning), and core's DTW through
`zcoach dtw --repeat` (the kernel's time, not the CSV parsing). Full matrix and a 200-point
Sakoe-Chiba band; best of 5 (dtw-python: best of 3). Also checks that zcoach's distance equals
dtw-python's to 1e-9.

usage: bench_dtw_python.py ZCOACH_BINARY (a release build)
"""

import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
from dtaidistance import dtw_ndim
from dtw import dtw


def best(f, n=5):
    t = []
    for _ in range(n):
        t0 = time.perf_counter()
        f()
        t.append(time.perf_counter() - t0)
    return min(t)


def main():
    zcoach = sys.argv[1]
    rng = np.random.default_rng(1)
    a = np.cumsum(rng.normal(size=(3600, 2)), axis=0)
    b = np.cumsum(rng.normal(size=(3600, 2)), axis=0)
    rows = []
    with tempfile.TemporaryDirectory() as d:
        paths = []
        for name, pts in [("a", a), ("b", b)]:
            p = os.path.join(d, f"{name}.csv")
            with open(p, "w") as f:
                f.write("x,y\n")
                for x, y in pts:
                    f.write(f"{float(x)!r},{float(y)!r}\n")
            paths.append(p)
        for band in [None, 200]:
            kw = dict(dist_method="euclidean", step_pattern="symmetric2", distance_only=True)
            args = [zcoach, "dtw", *paths, "--json", "--repeat", "5"]
            if band is not None:
                kw.update(window_type="sakoechiba", window_args={"window_size": band})
                args += ["--band", str(band)]
            ref = dtw(a, b, **kw)
            t_py = best(lambda: dtw(a, b, **kw), 3)
            t_c = best(lambda: dtw_ndim.distance_fast(a, b, window=band, use_pruning=False))
            ours = json.loads(subprocess.run(args, check=True, capture_output=True, text=True).stdout)
            if abs(ours["distance"] - ref.distance) > 1e-9 * ref.distance:
                print(f"zcoach {ours['distance']} differs from dtw-python {ref.distance}")
                return 1
            rows.append((band, ours["seconds"], t_c, t_py))
    print("band   zcoach      dtaidistance C   dtw-python   vs C    vs dtw-python")
    for band, z, c, p in rows:
        print(f"{str(band or 'full'):<6} {z * 1e3:7.1f} ms  {c * 1e3:9.1f} ms    {p * 1e3:8.1f} ms   {c / z:5.1f}x  {p / z:6.1f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
