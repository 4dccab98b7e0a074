#!/usr/bin/env python3
"""Issue 24's measurements, all in one run on this machine: one power study (default: four
studies of 50, `proximal`; 200 participants) run

  - by one zcoach (`--jobs 1` and `--jobs 2`): the peer;
  - by hand as 8 shards, one after another (`--jobs 1`) and two at a time (xargs -P 2);
  - through Ray (scripts/ray_study.py, 8 shards, one CPU each) on a local head with 1 and
    with 2 CPUs (workers);

and prints the wall times, the ratio of 1 to 2 Ray workers, and Ray's overhead per task
(Ray's time minus the same shards by hand at the same parallelism, over the tasks). Every
merged result is checked equal to the one-machine run. Then, on a 50-participant study
directory if given, `zcoach study report` against `export parquet --study` plus the DuckDB
queries.

usage: bench_ray.py ZCOACH_RELEASE_BINARY [--study-dir DIR]   (with the Python that has Ray)
"""

import os
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from check_ray_study import HERE, start_head, stop_head  # noqa: E402

STUDY = ["--studies", "4", "--sizes", "50", "--models", "proximal", "--json"]
SHARDS = 8


def timed(cmd, **kw):
    started = time.time()
    out = subprocess.run(cmd, check=True, capture_output=True, **kw)
    return time.time() - started, out.stdout


def main():
    zcoach = os.path.abspath(sys.argv[1])
    study_dir = sys.argv[sys.argv.index("--study-dir") + 1] if "--study-dir" in sys.argv else None
    rows = []
    with tempfile.TemporaryDirectory() as work:
        t1, one = timed([zcoach, "study", "power", *STUDY, "--jobs", "1"])
        t2, two = timed([zcoach, "study", "power", *STUDY, "--jobs", "2"])
        assert one == two
        rows += [("one zcoach, --jobs 1", t1), ("one zcoach, --jobs 2", t2)]

        def by_hand(parallel):
            out = os.path.join(work, f"hand-{parallel}")
            cmds = "\n".join(
                " ".join([zcoach, "study", "power", *STUDY, "--jobs", "1", "--shard",
                          f"{k}/{SHARDS}", "--out", out]) for k in range(1, SHARDS + 1))
            started = time.time()
            subprocess.run(["xargs", "-P", str(parallel), "-I", "{}", "sh", "-c", "{} >/dev/null"],
                           input=cmds, text=True, check=True, capture_output=True)
            spent = time.time() - started
            merged = subprocess.run([zcoach, "study", "power", "--merge", out, "--json"],
                                    check=True, capture_output=True).stdout
            assert merged == one, "shards by hand differ from one run"
            return spent

        hand = {p: by_hand(p) for p in (1, 2)}
        rows += [(f"{SHARDS} shards by hand, {p} at a time", hand[p]) for p in (1, 2)]
        ray = {}
        for cpus in (1, 2):
            head_dir = os.path.join(work, f"head-{cpus}")
            os.mkdir(head_dir)
            address, env, temp = start_head(head_dir, cpus)
            try:
                out = os.path.join(work, f"ray-{cpus}")
                spent, merged = timed(
                    [sys.executable, os.path.join(HERE, "ray_study.py"), "power", "--zcoach", zcoach,
                     "--shards", str(SHARDS), "--out", out, "--address", address, "--", *STUDY],
                    env=env)
                assert merged == one, "Ray's merged result differs from one run"
                ray[cpus] = spent
            finally:
                stop_head(temp)
        rows += [(f"{SHARDS} shards on Ray, {c} worker{'s' if c > 1 else ''}", ray[c]) for c in (1, 2)]
    print("power study: " + " ".join(STUDY[:-1]) + f" ({SHARDS} shards where sharded)")
    for name, t in rows:
        print(f"  {name:<34} {t:7.1f} s")
    print(f"  Ray, 1 worker / 2 workers: {ray[1] / ray[2]:.2f}")
    for p in (1, 2):
        print(f"  Ray overhead per task at {p} at a time: {(ray[p] - hand[p]) / SHARDS:+.2f} s "
              f"(Ray {ray[p]:.1f} s against by hand {hand[p]:.1f} s, the driver's start included)")
    if study_dir:
        subprocess.run(["python3", os.path.join(HERE, "check_study_sql.py"), zcoach, study_dir,
                        "--time"], check=True)


if __name__ == "__main__":
    main()
