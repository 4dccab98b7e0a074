#!/usr/bin/env python3
"""CI check of issue 24 on a local Ray cluster: a small power study (two studies of ten, one
hypothesis) run once by one zcoach and once as four shards through Ray (scripts/ray_study.py)
gives identical merged results, also when one shard's worker is killed mid-run (it is retried);
a merge with a shard missing names it. Starts `ray start --head` with a token of its own and
stops it at the end. Exits non-zero on any difference.

usage: check_ray_study.py ZCOACH_BINARY   (run with the Python that has Ray installed)
"""

import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
STUDY = ["--studies", "2", "--sizes", "10", "--models", "proximal", "--json"]


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def stop_head(temp_dir):
    """Stops this check's Ray processes only (`ray stop` would stop every Ray on the machine):
    those whose command line names its temporary directory."""
    mine = []
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                if temp_dir.encode() in f.read():
                    mine.append(int(pid))
        except OSError:
            continue
    for sig in (signal.SIGTERM, signal.SIGKILL):
        for pid in mine:
            try:
                os.kill(pid, sig)
            except ProcessLookupError:
                pass
        time.sleep(1.0)


def fail(msg):
    print(f"check_ray_study: {msg}", file=sys.stderr)
    sys.exit(1)


def start_head(work, cpus):
    """`ray start --head` with `cpus` CPUs, a token and a temporary directory of its own under
    `work`: returns (address, environment for Ray's clients, its temporary directory)."""
    env = dict(os.environ)
    # Ray 2.61 clusters require a token; this one is the head's own.
    token = os.path.join(work, "token")
    with open(token, "w") as f:
        f.write(secrets.token_hex(32))
    os.chmod(token, 0o600)
    env["RAY_AUTH_TOKEN_PATH"] = token
    ray = shutil.which("ray", path=os.path.dirname(sys.executable)) or "ray"
    port = free_port()
    temp = os.path.join(work, "ray")
    head = [ray, "start", "--head", "--num-cpus", str(cpus), "--node-ip-address", "127.0.0.1",
            "--port", str(port), "--include-dashboard=false", "--disable-usage-stats",
            "--temp-dir", temp]
    started = subprocess.run(head, env=env, capture_output=True, text=True)
    if started.returncode != 0:
        fail(f"ray start failed: {started.stderr[-3000:]}")
    return f"127.0.0.1:{port}", env, temp


SHORT_STUDY = ("seed = 7\ntime_limit = 60.0\npractice_duration = 20.0\n\n[trials]\nbaseline = 1\n"
               "assisted = 1\nunassisted = 1\npractice = 1\nevaluation = 1\n")


def check_run(zcoach, address, env, work):
    """`ray_study.py run`: two shards of a 4-participant study through Ray, shard 1's worker
    killed mid-run, against a whole run in a directory of the same name (session names come
    from it): the recordings byte for byte."""
    study = os.path.join(work, "short.toml")
    with open(study, "w") as f:
        f.write(SHORT_STUDY)
    whole = os.path.join(work, "whole", "ray-study")
    sharded = os.path.join(work, "sharded", "ray-study")
    args = ["--participants", "4", "--study", study]
    subprocess.run([zcoach, "study", "run", whole, *args], check=True, capture_output=True)
    ray_run = subprocess.run(
        [sys.executable, os.path.join(HERE, "ray_study.py"), "run", "--zcoach", zcoach,
         "--shards", "2", "--dir", sharded, "--address", address, "--kill-shard", "1", "--", *args],
        env=env, capture_output=True)
    log = ray_run.stderr.decode(errors="replace")
    if ray_run.returncode != 0 or "shard 1/2 done" not in log or "attempt 2" not in log:
        fail(f"ray_study.py run failed or did not retry shard 1 ({ray_run.returncode}):\n{log[-4000:]}")
    names = sorted(n for n in os.listdir(whole) if n.endswith(".mcap"))
    if len(names) != 4:
        fail(f"the whole run made {names}")
    for n in names:
        with open(os.path.join(whole, n), "rb") as a, open(os.path.join(sharded, n), "rb") as b:
            if a.read() != b.read():
                fail(f"{n}: the Ray shards' recording differs from the whole run's")
    if b"Table II" not in ray_run.stdout:
        fail("the driver did not print the study report")
    print("a study as two Ray shards, shard 1 killed mid-run and retried: the 4 recordings "
          "byte for byte the whole run's, and its report")


def main():
    zcoach = os.path.abspath(sys.argv[1])
    work = tempfile.mkdtemp(prefix="zcoach-ray-")
    address, env, temp = start_head(work, 2)
    try:
        one = subprocess.run([zcoach, "study", "power", *STUDY], capture_output=True, check=True).stdout
        out = os.path.join(work, "shards")
        ray_run = subprocess.run(
            [sys.executable, os.path.join(HERE, "ray_study.py"), "power", "--zcoach", zcoach,
             "--shards", "4", "--out", out, "--address", address, "--kill-shard", "2", "--", *STUDY],
            env=env, capture_output=True)
        log = ray_run.stderr.decode(errors="replace")
        if ray_run.returncode != 0:
            fail(f"ray_study.py failed ({ray_run.returncode}):\n{log[-4000:]}")
        if ray_run.stdout != one:
            fail("the merged result of four Ray shards differs from one machine's")
        if "killed shard 2/4's first attempt" not in log or "shard 2/4 done" not in log \
                or "attempt 2" not in log:
            fail(f"shard 2/4 was not killed and retried:\n{log}")
        left = [n for n in os.listdir(out) if not n.startswith("power-shard-")]
        if left:
            fail(f"the killed attempt left files behind in {out}: {left}")
        print("four Ray shards, shard 2 killed mid-run and retried: merged result identical "
              f"({len(one)} bytes of JSON)")
        # A shard missing is named by the merge.
        partial = os.path.join(work, "three")
        os.mkdir(partial)
        for k in (1, 3, 4):
            name = f"power-shard-{k}-of-4.parquet"
            shutil.copy(os.path.join(out, name), os.path.join(partial, name))
        merged = subprocess.run([zcoach, "study", "power", "--merge", partial], capture_output=True, text=True)
        if merged.returncode == 0 or "shard 2/4 of this study missing" not in merged.stderr:
            fail(f"a merge without shard 2 was not refused naming it: {merged.stderr}")
        print(f"a merge without shard 2 refused: {merged.stderr.strip()}")
        check_run(zcoach, address, env, work)
    finally:
        stop_head(temp)
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
