#!/usr/bin/env python3
"""CompILE's reference toy task timed in one run: the authors' PyTorch implementation
(github.com/tkipf/compile, its unchanged train.py on the CPU: 100 iterations, batch 512, Adam
1e-2, hidden 64, latent 32, evaluation every 5 iterations) against `zcoach segments toy` with
the same settings. Each side's time covers the same work: data generation, training steps and
the evaluations, after imports. PyTorch is timed twice, as shipped and with
torch.set_flush_denormal(True) (zcoach flushes subnormals while training; see
tools/compile/src/denormals.rs), so the comparison does not hinge on that alone.

usage: bench_compile_toy.py COMPILE_CHECKOUT ZCOACH_BINARY [RUNS]
  COMPILE_CHECKOUT: a checkout of github.com/tkipf/compile (not part of this repository)
  needs: torch (CPU), numpy
"""

import contextlib
import io
import json
import os
import re
import runpy
import subprocess
import sys
import time

import torch


def authors(checkout, flush):
    torch.set_flush_denormal(flush)
    out = io.StringIO()
    sys.argv = ["train.py", "--no-cuda"]
    sys.path.insert(0, checkout)
    cwd = os.getcwd()
    os.chdir(checkout)
    try:
        t0 = time.perf_counter()
        with contextlib.redirect_stdout(out):
            runpy.run_path("train.py", run_name="__main__")
        seconds = time.perf_counter() - t0
    finally:
        os.chdir(cwd)
        sys.path.remove(checkout)
        torch.set_flush_denormal(False)
    accs = [float(a) for a in re.findall(r"rec_acc_eval: ([0-9.]+)", out.getvalue())]
    return seconds, accs[-1]


def ours(zcoach, seed):
    r = subprocess.run(
        [zcoach, "segments", "toy", "--seed", str(seed), "--json"],
        check=True,
        capture_output=True,
        text=True,
    )
    report = json.loads(r.stdout)
    return report["seconds"], report["log"][-1]["rec_acc_eval"], report["held_out_accuracy"]


def main():
    checkout, zcoach = sys.argv[1], sys.argv[2]
    runs = int(sys.argv[3]) if len(sys.argv) > 3 else 3
    print(f"torch {torch.__version__}, {torch.get_num_threads()} threads; {os.cpu_count()} cores")
    rows = []
    for run in range(runs):
        for name, f in [
            ("authors' PyTorch", lambda: authors(checkout, False)),
            ("authors' PyTorch, flush denormals", lambda: authors(checkout, True)),
            ("zcoach segments toy", lambda: ours(zcoach, run + 1)[:2]),
        ]:
            seconds, acc = f()
            rows.append((name, seconds, acc))
            print(
                f"run {run + 1}: {name:36s} {seconds:7.2f} s, {seconds * 10:7.1f} ms/iteration,"
                f" last rec_acc_eval {acc:.3f}",
                flush=True,
            )
    print("\nper iteration, over runs (min .. max):")
    for name in dict.fromkeys(r[0] for r in rows):
        t = [r[1] * 10 for r in rows if r[0] == name]
        print(f"  {name:36s} {min(t):7.1f} .. {max(t):7.1f} ms")


if __name__ == "__main__":
    main()
