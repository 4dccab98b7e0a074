#!/usr/bin/env python3
"""Checks core's DTW against dtw-python, the Python port of the R `dtw` package the paper
cites: seeded random 2-D trajectories of different lengths, full and in Sakoe-Chiba bands,
step pattern symmetric2, Euclidean local distance. Compares the distance and the normalised
distance (relative 1e-9). Exits non-zero on any difference.

usage: check_dtw_python.py ZCOACH_BINARY
"""

import json
import os
import subprocess
import sys
import tempfile

import numpy as np
from dtw import dtw


def write_csv(path, pts):
    with open(path, "w") as f:
        f.write("x,y\n")
        for x, y in pts:
            f.write(f"{float(x)!r},{float(y)!r}\n")


def main():
    zcoach = sys.argv[1]
    rng = np.random.default_rng(20251213)
    cases = 0
    bad = []
    with tempfile.TemporaryDirectory() as d:
        a_path, b_path = os.path.join(d, "a.csv"), os.path.join(d, "b.csv")
        for k in range(40):
            n, m = rng.integers(5, 120, size=2)
            # A random walk and a noisy, time-warped copy of a second one.
            a = np.cumsum(rng.normal(size=(n, 2)), axis=0)
            b = np.cumsum(rng.normal(size=(m, 2)), axis=0) + rng.normal(scale=0.3, size=(m, 2))
            write_csv(a_path, a)
            write_csv(b_path, b)
            for band in [None, int(abs(n - m)) + int(rng.integers(0, 10))]:
                kwargs = dict(dist_method="euclidean", step_pattern="symmetric2", distance_only=True)
                args = [zcoach, "dtw", a_path, b_path, "--json"]
                if band is not None:
                    kwargs.update(window_type="sakoechiba", window_args={"window_size": band})
                    args += ["--band", str(band)]
                ref = dtw(a, b, **kwargs)
                ours = json.loads(subprocess.run(args, capture_output=True, check=True, text=True).stdout)
                for name, r, o in [("distance", ref.distance, ours["distance"]),
                                   ("normalized", ref.normalizedDistance, ours["normalized"])]:
                    if abs(r - o) > 1e-9 * max(1.0, abs(r)):
                        bad.append(f"case {k} ({n}x{m}, band {band}): {name} {o} vs dtw-python {r}")
                cases += 1
    if bad:
        print(f"{len(bad)} differences from dtw-python:")
        for b in bad[:20]:
            print("  " + b)
        return 1
    print(f"DTW: {cases} cases (full and Sakoe-Chiba) equal to dtw-python's symmetric2 distance and normalised distance")
    return 0


if __name__ == "__main__":
    sys.exit(main())
