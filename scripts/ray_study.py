#!/usr/bin/env python3
"""Runs a Z-COACH power study or study as shards on a Ray cluster (issue 24).

One Ray task per shard runs the `zcoach` binary itself (`zcoach study power --shard K/N` or
`zcoach study run --shard K/N`): Ray places and retries the work, zcoach does it, so a shard
on a cluster node is byte for byte the shard on a laptop. Nothing here schedules anything.

  python3 scripts/ray_study.py power --shards 8 --out /shared/power-1 -- --studies 20 --models none
  python3 scripts/ray_study.py run   --shards 8 --dir /shared/study-1  -- --participants 50

- `--address` is Ray's: `auto` (default) joins the cluster this machine belongs to (a local
  `ray start --head`, or a cluster's node); `ray://HEAD:10001` a remote one through Ray Client;
  `local` starts a Ray of its own on this machine for the run.
- `--zcoach` is the binary every worker runs: a path all nodes reach (a shared filesystem),
  built once (`cargo build --release -p zcoach`).
- `--out` / `--dir` is where the shards write: a shared filesystem path every worker reaches
  (NFS, Lustre, or object storage mounted as a filesystem, e.g. s3fs or gcsfuse).
- A power shard writes into an attempt directory of its own (`OUT/.attempts/shard-K-of-N/
  attempt-A/`); only a finished attempt's file is moved into OUT, so the partial output of a
  failed or killed attempt is discarded, never merged. A failed task (zcoach's exit status, or
  its worker killed) is retried up to `--retries` times. A study shard resumes in place: its
  finished recordings are kept and an interrupted one is made again (`zcoach study run`'s own
  resume). A power shard whose file is already in OUT is kept, not run again: a driver run
  again after a failure does only what is missing.
- At the end the driver merges: `zcoach study power --merge OUT` (its output on stdout, JSON
  with `--json` among the study's arguments) or `zcoach study report DIR`.

`--kill-shard K` is for the test of the retry (CI): once shard K's first attempt has begun,
the driver kills that attempt's Ray worker with SIGKILL, as a node that fails mid-run.

Ray is pinned in scripts/ray-requirements.txt; the README's two commands need neither Ray nor
Python: this is the path for studies that outgrow one machine.
"""

import argparse
import ctypes
import os
import shutil
import signal
import subprocess
import sys
import time

PINNED_RAY = "2.61.0"


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("what", choices=["power", "run"], help="zcoach study power or study run")
    p.add_argument("--shards", type=int, required=True, help="number of shards (Ray tasks)")
    p.add_argument("--out", help="power: the directory the shards' Parquet files go to")
    p.add_argument("--dir", help="run: the study directory the recordings go to")
    p.add_argument("--address", default="auto", help="Ray cluster address (default: auto)")
    p.add_argument("--zcoach", default=None, help="the zcoach binary every worker runs")
    p.add_argument("--cpus-per-shard", type=int, default=1, help="CPUs per task, zcoach --jobs")
    p.add_argument("--retries", type=int, default=3, help="retries of a failed task")
    p.add_argument("--kill-shard", type=int, default=None, help="test: kill shard K's first attempt")
    p.epilog = "After --: zcoach study power's (or study run's) own arguments."
    # zcoach's arguments are everything after `--`, untouched.
    cut = argv.index("--") if "--" in argv else len(argv)
    a = p.parse_args(argv[:cut])
    a.study_args = argv[cut + 1 :]
    if a.shards < 1:
        p.error("--shards must be at least 1")
    if a.what == "power" and not a.out:
        p.error("power needs --out DIR")
    if a.what == "run" and not a.dir:
        p.error("run needs --dir DIR")
    for own in ("--shard", "--out", "--merge", "--jobs"):
        if own in a.study_args:
            p.error(f"{own} is the driver's to set, not among zcoach's arguments")
    if a.kill_shard is not None and not 1 <= a.kill_shard <= a.shards:
        p.error(f"--kill-shard must be 1 to {a.shards}")
    a.zcoach = os.path.abspath(a.zcoach or shutil.which("zcoach") or "target/release/zcoach")
    if not os.access(a.zcoach, os.X_OK):
        p.error(f"--zcoach: {a.zcoach} is not an executable (build it: cargo build --release -p zcoach)")
    return a


def die_with_parent():
    """In the child: SIGKILL when the Ray worker that started it dies (Linux prctl)."""
    try:
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except OSError:
        pass


def new_attempt(shard_dir):
    """attempt-1, attempt-2, ...: the first free one, made atomically (shared filesystems)."""
    os.makedirs(shard_dir, exist_ok=True)
    n = 1
    while True:
        path = os.path.join(shard_dir, f"attempt-{n}")
        try:
            os.mkdir(path)
            return n, path
        except FileExistsError:
            n += 1


def shard_task(what, zcoach, k, n, target, study_args):
    """One shard, in a Ray worker: zcoach itself, its output moved into place when it ends."""
    tag = f"{k}/{n}"
    if what == "power":
        shard_dir = os.path.join(target, ".attempts", f"shard-{k}-of-{n}")
        attempt, work = new_attempt(shard_dir)
        cmd = [zcoach, "study", "power", *study_args, "--shard", tag, "--out", work]
    else:
        shard_dir = os.path.join(target, ".zcoach-ray", f"shard-{k}-of-{n}")
        attempt, work = new_attempt(shard_dir)
        cmd = [zcoach, "study", "run", target, *study_args, "--shard", tag]
    with open(os.path.join(work, "worker.pid"), "w") as f:
        f.write(str(os.getpid()))
    started = time.time()
    done = subprocess.run(cmd, capture_output=True, text=True, preexec_fn=die_with_parent)
    if done.returncode != 0:
        raise RuntimeError(f"shard {tag} attempt {attempt}: zcoach exit {done.returncode}: {done.stderr[-2000:]}")
    if what == "power":
        name = f"power-shard-{k}-of-{n}.parquet"
        os.replace(os.path.join(work, name), os.path.join(target, name))
    return {"shard": k, "attempt": attempt, "seconds": time.time() - started, "stderr": done.stderr}


def kill_first_attempt(what, target, k, n):
    """Waits for shard k's first attempt to start, then kills its worker (SIGKILL)."""
    sub = ".attempts" if what == "power" else ".zcoach-ray"
    pid_file = os.path.join(target, sub, f"shard-{k}-of-{n}", "attempt-1", "worker.pid")
    deadline = time.time() + 120
    while time.time() < deadline:
        try:
            with open(pid_file) as f:
                pid = int(f.read().strip() or 0)
        except (FileNotFoundError, ValueError):
            pid = 0
        if pid:
            time.sleep(1.0)  # mid-run: zcoach has started simulating
            os.kill(pid, signal.SIGKILL)
            print(f"ray_study: killed shard {k}/{n}'s first attempt (worker {pid})", file=sys.stderr)
            return
        time.sleep(0.05)
    raise SystemExit(f"ray_study: shard {k}/{n} never started")


def main(argv):
    a = parse_args(argv)
    import ray  # after the arguments: --help needs no Ray

    if ray.__version__ != PINNED_RAY:
        print(f"ray_study: Ray {ray.__version__}, tested with {PINNED_RAY}", file=sys.stderr)
    target = os.path.abspath(a.out if a.what == "power" else a.dir)
    os.makedirs(target, exist_ok=True)
    # Ray's own messages (a worker that died, say) go to stderr; stdout is the merge's alone.
    sys.stdout.flush()
    result_out = os.dup(1)
    os.dup2(2, 1)
    if a.address == "local":
        ray.init(log_to_driver=False)  # a Ray of its own, on this machine, for this run
    else:
        ray.init(address=a.address, log_to_driver=False)
    task = ray.remote(num_cpus=a.cpus_per_shard, max_retries=a.retries, retry_exceptions=True)(shard_task)
    args = [*a.study_args, "--jobs", str(a.cpus_per_shard)]
    started = time.time()
    pending = {}
    for k in range(1, a.shards + 1):
        kept = os.path.join(target, f"power-shard-{k}-of-{a.shards}.parquet")
        if a.what == "power" and os.path.exists(kept):
            print(f"ray_study: shard {k}/{a.shards} kept ({kept})", file=sys.stderr)
            continue
        pending[task.remote(a.what, a.zcoach, k, a.shards, target, args)] = k
    if a.kill_shard is not None and a.kill_shard not in pending.values():
        raise SystemExit(f"ray_study: --kill-shard {a.kill_shard}: that shard is already done")
    if a.kill_shard is not None:
        kill_first_attempt(a.what, target, a.kill_shard, a.shards)
    failed = []
    finished = a.shards - len(pending)
    while pending:
        ready, _ = ray.wait(list(pending), num_returns=1)
        k = pending.pop(ready[0])
        try:
            r = ray.get(ready[0])
            finished += 1
            retried = f", attempt {r['attempt']}" if r["attempt"] > 1 else ""
            print(f"ray_study: shard {k}/{a.shards} done in {r['seconds']:.1f} s{retried} "
                  f"[{finished}/{a.shards}, {time.time() - started:.1f} s]", file=sys.stderr)
        except Exception as e:  # the task's last retry failed
            failed.append(k)
            print(f"ray_study: shard {k}/{a.shards} failed after {a.retries} retries: {e}", file=sys.stderr)
    print(f"ray_study: {finished} of {a.shards} shards in {time.time() - started:.1f} s", file=sys.stderr)
    if failed:
        print(f"ray_study: not merged; shards {', '.join(map(str, failed))} failed (run again: "
              "finished shards are kept)", file=sys.stderr)
        return 1
    # The attempts' scratch: finished files were moved out, a killed attempt's are discarded.
    shutil.rmtree(os.path.join(target, ".attempts" if a.what == "power" else ".zcoach-ray"),
                  ignore_errors=True)
    fmt = [f for f in ("--json", "--csv") if f in a.study_args]
    if a.what == "power":
        merge = [a.zcoach, "study", "power", "--merge", target, *fmt]
    else:
        merge = [a.zcoach, "study", "report", target, *fmt]
    return subprocess.run(merge, stdout=result_out).returncode


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
