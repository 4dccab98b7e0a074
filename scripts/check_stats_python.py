#!/usr/bin/env python3
"""Checks core's statistics and steering spectrum against scipy and numpy on seeded random
data: Welch's t-test (scipy.stats.ttest_ind, equal_var=False: t, df, two-sided p), the paired
t-test (scipy.stats.ttest_rel), the t-based
95 % interval of a mean (scipy.stats.t.interval), and the one-sided amplitude spectrum
(numpy.fft.rfft, mean removed, 2|X|/N inside, |X|/N at DC and Nyquist). Exits non-zero on any
difference beyond 1e-9 relative.

usage: check_stats_python.py ZCOACH_BINARY
"""

import json
import os
import subprocess
import sys
import tempfile

import numpy as np
from scipy import stats


def write(path, xs):
    with open(path, "w") as f:
        f.write("value\n")
        for x in xs:
            f.write(f"{float(x)!r}\n")


def close(a, b):
    return abs(a - b) <= 1e-9 * max(1.0, abs(b))


def main():
    zcoach = sys.argv[1]
    rng = np.random.default_rng(20261213)
    bad = []
    welch_cases = spectrum_cases = 0
    with tempfile.TemporaryDirectory() as d:
        pa, pb = os.path.join(d, "a.csv"), os.path.join(d, "b.csv")
        for k in range(30):
            na, nb = rng.integers(2, 40, size=2)
            a = rng.normal(loc=rng.normal(), scale=rng.uniform(0.1, 3.0), size=na)
            b = rng.normal(loc=rng.normal(), scale=rng.uniform(0.1, 3.0), size=nb)
            write(pa, a)
            write(pb, b)
            ours = json.loads(subprocess.run([zcoach, "welch", pa, pb, "--json"],
                                             capture_output=True, check=True, text=True).stdout)
            ref = stats.ttest_ind(a, b, equal_var=False)
            for name, o, r in [("t", ours["t"], ref.statistic), ("df", ours["df"], ref.df), ("p", ours["p"], ref.pvalue)]:
                if not close(o, float(r)):
                    bad.append(f"welch case {k} ({na}, {nb}): {name} {o} vs scipy {r}")
            lo, hi = stats.t.interval(0.95, len(a) - 1, loc=np.mean(a), scale=stats.sem(a))
            for name, o, r in [("low", ours["a"]["low"], lo), ("high", ours["a"]["high"], hi)]:
                if not close(o, float(r)):
                    bad.append(f"interval case {k} (n {na}): {name} {o} vs scipy {r}")
            welch_cases += 1
        paired_cases = 0
        for k in range(20):
            n = int(rng.integers(2, 30))
            a = rng.normal(loc=rng.normal(), scale=rng.uniform(0.1, 3.0), size=n)
            b = a + rng.normal(loc=rng.normal(scale=0.5), scale=rng.uniform(0.05, 1.0), size=n)
            write(pa, a)
            write(pb, b)
            ours = json.loads(subprocess.run([zcoach, "welch", pa, pb, "--paired", "--json"],
                                             capture_output=True, check=True, text=True).stdout)
            ref = stats.ttest_rel(a, b)
            for name, o, r in [("t", ours["t"], ref.statistic), ("df", ours["df"], ref.df), ("p", ours["p"], ref.pvalue)]:
                if not close(o, float(r)):
                    bad.append(f"paired case {k} (n {n}): {name} {o} vs scipy {r}")
            paired_cases += 1
        for k in range(20):
            n = int(rng.integers(8, 600))
            x = np.cumsum(rng.normal(size=n)) * 0.01 + 0.2 * np.sin(np.arange(n) * rng.uniform(0.05, 1.0))
            write(pa, x)
            ours = json.loads(subprocess.run([zcoach, "spectrum", pa, "--dt", "0.05", "--json"],
                                             capture_output=True, check=True, text=True).stdout)
            X = np.abs(np.fft.rfft(x - np.mean(x))) / n
            X[1:] *= 2.0
            if n % 2 == 0:
                X[-1] /= 2.0
            f = np.fft.rfftfreq(n, d=0.05)
            if len(ours["amplitude"]) != len(X):
                bad.append(f"spectrum case {k}: {len(ours['amplitude'])} bins vs numpy {len(X)}")
                continue
            err = max(abs(o - r) for o, r in zip(ours["amplitude"], X))
            ferr = max(abs(o - r) for o, r in zip(ours["frequency"], f))
            if err > 1e-12 or ferr > 1e-12:
                bad.append(f"spectrum case {k} (n {n}): amplitude error {err}, frequency error {ferr}")
            spectrum_cases += 1
    if bad:
        print(f"{len(bad)} differences:")
        for b in bad[:20]:
            print("  " + b)
        return 1
    print(f"statistics: {welch_cases} Welch tests and intervals, {paired_cases} paired tests equal to scipy's; "
          f"spectrum: {spectrum_cases} signals equal to numpy.fft's")
    return 0


if __name__ == "__main__":
    sys.exit(main())
