#!/usr/bin/env python3
"""Times DTW of two 3,600-point 2-D random walks with dtw-python (the paper's package,
symmetric2) and dtaidistance's C implementation (dtw_ndim.distance_fast, its own step rule),
best of 5, for comparison with `cargo bench -p zcoach-core --bench dtw` on the same machine.

usage: bench_dtw_python.py
"""

import time

import numpy as np
from dtaidistance import dtw_ndim
from dtw import dtw

rng = np.random.default_rng(1)
a = np.cumsum(rng.normal(size=(3600, 2)), axis=0)
b = np.cumsum(rng.normal(size=(3600, 2)), axis=0)


def best(f, n=5):
    t = []
    for _ in range(n):
        t0 = time.perf_counter()
        f()
        t.append(time.perf_counter() - t0)
    return min(t)


t_py = best(lambda: dtw(a, b, dist_method="euclidean", step_pattern="symmetric2", distance_only=True), 3)
t_c = best(lambda: dtw_ndim.distance_fast(a, b, use_pruning=False))
t_cw = best(lambda: dtw_ndim.distance_fast(a, b, window=200, use_pruning=False))
print(f"dtw-python symmetric2 full:      {t_py * 1e3:8.1f} ms")
print(f"dtaidistance C full:             {t_c * 1e3:8.1f} ms")
print(f"dtaidistance C window 200:       {t_cw * 1e3:8.1f} ms")
