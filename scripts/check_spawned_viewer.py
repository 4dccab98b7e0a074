#!/usr/bin/env python3
"""A real-time session with `zcoach up --view spawn` under a virtual display: does the viewer
the session spawns show the session's time, or does it sit paused at +0 s or fall behind?
(Issue 21, item 11.)

Xvfb and Mesa's software Vulkan driver give the spawned `rerun` viewer a screen (a `rerun` on
a private PATH adds `--renderer vulkan` and runs the rerun-sdk one). The session runs in real
time with the simulated student and `--tick-times`, so the sim notes the monotonic time of
every state it publishes. The whole viewer is photographed (rerun-sdk's
`ViewerClient.save_screenshot`, through the viewer's own port) on a schedule counted from the
moment the viewer listens, and the moment asked is noted on the same clock. After the session,
each screenshot's time panel is read (RapidOCR: the collapsed time panel of the driver's layout
still shows the current time, "+12.350s") and compared with the session's time: the newest tick
the sim had published, times its control period. The viewer draws the picture some time after it
is asked (seconds to tens of seconds on a software renderer sharing two cores with the session),
so a screenshot's session time is a bracket, from the moment it was asked to the moment the file
was complete. The two screenshots that count are asked at 10 s and 30 s (or as soon after as the
one before allows; the others are taken only when the schedule has room): each passes when the
viewer's time is at most TOLERANCE_S before its bracket and not after it. Every reading is
printed either way.

usage: check_spawned_viewer.py ZCOACH_BINARY [--keep DIR] [--seconds S]
"""

import argparse
import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time

import numpy as np
import rerun as rr
import rerun.experimental as rrx
from PIL import Image
from xdisplay import free_display, start_xvfb

TOLERANCE_S = 1.0
# Seconds after the viewer listens when a screenshot is asked, and whether it is one that counts.
# Only the two that count: on a software renderer a picture takes longer the longer the session
# has run (8-40 s by 25 s), and one asked in between pushed the one at 30 s to 65 s, where it
# did not come within the timeout (a `.ci/run`).
SCHEDULE = [(10.0, True), (30.0, True)]
# The spawned viewer's port (rerun's default, what `spawn` connects to).
PORT = 9876
# Where the time panel's current time is drawn (rows, columns from the bottom right corner:
# the spawned window is not the screen's size): the bottom bar, right of the slider.
TIME_TEXT = (slice(-40, None), slice(-340, None))
TIME_RE = re.compile(r"\+?(?:(\d+)m\s*)?(\d+(?:[.,]\d+)?)s")


def port_is_free(port):
    with socket.socket() as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            s.bind(("127.0.0.1", port))
            return True
        except OSError:
            return False


def vulkan_rerun(bindir):
    """A `rerun` that runs rerun-sdk's viewer on the Vulkan renderer (lavapipe here)."""
    real = shutil.which("rerun")
    if real is None:
        raise SystemExit(f"check_spawned_viewer: rerun is not on the PATH "
                         f"(pip install rerun-sdk=={rr.__version__})")
    path = os.path.join(bindir, "rerun")
    with open(path, "w") as f:
        f.write(f"#!/bin/sh\nexec {real} --renderer vulkan \"$@\"\n")
    os.chmod(path, 0o755)


def screenshot(client, path, timeout=240):
    """The whole viewer, or None when it does not answer in time."""
    done, errors = threading.Event(), []

    def take():
        try:
            client.save_screenshot(path)
        except Exception as e:  # reported by the caller
            errors.append(e)
        done.set()

    threading.Thread(target=take, daemon=True).start()
    if not done.wait(timeout) or errors:
        return None
    deadline = time.time() + 10
    size = -1
    while time.time() < deadline:
        if os.path.exists(path) and os.path.getsize(path) == size and size > 0:
            return np.asarray(Image.open(path).convert("RGB"))
        size = os.path.getsize(path) if os.path.exists(path) else -1
        time.sleep(0.3)
    return None


def viewer_time(ocr, image):
    """The time the viewer's time panel shows (s), or None when it cannot be read."""
    crop = np.ascontiguousarray(image[TIME_TEXT])
    found, _ = ocr(crop)
    for _box, text, _score in found or []:
        m = TIME_RE.search(text.replace(" ", ""))
        if m:
            return int(m.group(1) or 0) * 60 + float(m.group(2).replace(",", "."))
    return None


def session_time(published, at_ns, period):
    """The session's time at `at_ns`: the newest tick published by then, times the period."""
    ticks = [t for t, ns in published if ns <= at_ns]
    return max(ticks) * period if ticks else None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("zcoach")
    ap.add_argument("--keep", help="write the screenshots nearest 10 s and 30 s here")
    args = ap.parse_args()
    from rapidocr_onnxruntime import RapidOCR  # imported late: it is slow to load

    for tool in ["Xvfb", "rerun"]:
        if shutil.which(tool) is None:
            print(f"check_spawned_viewer: {tool} is not on the PATH", file=sys.stderr)
            return 2
    if not port_is_free(PORT):
        print(f"check_spawned_viewer: port {PORT} is taken (another rerun viewer?): the "
              f"spawned viewer would not be the session's", file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory() as d:
        bindir = os.path.join(d, "bin")
        os.makedirs(bindir)
        vulkan_rerun(bindir)
        display = free_display()
        xvfb = start_xvfb(display)
        env = dict(os.environ, DISPLAY=f":{display}", PATH=bindir + os.pathsep + os.environ["PATH"])
        out = os.path.join(d, "rec")
        session = f"spawn-{os.getpid()}"
        log = open(os.path.join(d, "up.log"), "w")
        up = subprocess.Popen([args.zcoach, "up", "--study", "recordings/sample/study.toml",
                               "--participant", "P-05", "--session", session, "--out", out,
                               "--realtime", "--view", "spawn", "--tick-times"],
                              env=env, stdout=log, stderr=subprocess.STDOUT,
                              start_new_session=True)
        shots = []
        try:
            deadline = time.time() + 120
            while time.time() < deadline and port_is_free(PORT):
                if up.poll() is not None:
                    break
                time.sleep(0.5)
            if port_is_free(PORT):
                log.close()
                print(open(log.name).read(), file=sys.stderr)
                print("check_spawned_viewer: the spawned viewer never listened", file=sys.stderr)
                return 1
            client = rrx.ViewerClient(f"rerun+http://127.0.0.1:{PORT}/proxy")
            started = time.monotonic()
            for k, (when, counts) in enumerate(SCHEDULE):
                late = time.monotonic() - started - when
                if late > 1.0 and not counts:
                    continue  # the screenshot before took the room this one had
                time.sleep(max(0.0, -late))
                if up.poll() is not None:
                    break
                path = os.path.join(d, f"shot-{k:02}.png")
                at = time.monotonic_ns()
                img = screenshot(client, path)
                shots.append(((at, time.monotonic_ns()), path, img, when if counts else None))
        finally:
            if up.poll() is None:
                os.killpg(up.pid, signal.SIGINT)
            try:
                up.wait(timeout=120)
            except subprocess.TimeoutExpired:
                os.killpg(up.pid, signal.SIGKILL)
                up.wait()
            # The viewer the session spawned (it outlives the session, as for a person).
            subprocess.run(["pkill", "-f", f"rerun --renderer vulkan .*--port {PORT}"], check=False)
            xvfb.terminate()
            xvfb.wait(timeout=30)
            log.close()
        stats_path = os.path.join(out, "logs", session, "sim-stats.json")
        if not os.path.exists(stats_path):
            print(open(log.name).read(), file=sys.stderr)
            print(f"check_spawned_viewer: no {stats_path}", file=sys.stderr)
            return 1
        stats = json.load(open(stats_path))
        published = [(int(t[0]), int(t[1])) if isinstance(t, list) else (int(t["tick"]), int(t["ns"]))
                     for t in stats["state_published_ns"]]
        period = float(stats["control_period_s"])
        ocr = RapidOCR()
        bad = []
        for (asked, done), path, img, counts in shots:
            shown = None if img is None else viewer_time(ocr, img)
            lo, hi = session_time(published, asked, period), session_time(published, done, period)
            where = ("no picture" if img is None else "unreadable" if shown is None
                     else f"{shown:8.3f} s")
            behind = "" if shown is None or lo is None else f"  behind by {lo - shown:+.3f} s"
            print(f"  session {lo if lo is not None else float('nan'):8.3f}"
                  f"..{hi if hi is not None else float('nan'):8.3f} s  viewer {where}{behind}"
                  f"{'  (counts)' if counts is not None else ''}")
            if counts is None:
                continue
            if args.keep and img is not None:
                os.makedirs(args.keep, exist_ok=True)
                shutil.copy(path, os.path.join(args.keep, f"spawned-viewer-{counts:.0f}s.png"))
            if lo is None or hi is None:
                bad.append(f"the screenshot asked at {counts:.0f} s came before the first tick")
            elif img is None:
                bad.append(f"the viewer gave no screenshot asked at session time {lo:.2f} s")
            elif shown is None:
                bad.append(f"at session time {lo:.2f} s the viewer's time could not be read")
            elif shown < lo - TOLERANCE_S or shown > hi + 0.1:
                bad.append(f"at session time {lo:.2f}..{hi:.2f} s the viewer showed {shown:.2f} s")
        taken = {counts for *_, counts in shots if counts is not None}
        for when, counts in SCHEDULE:
            if counts and when not in taken:
                bad.append(f"the session ended before the screenshot at {when:.0f} s")
        if bad:
            print(f"the spawned viewer did not keep up (rerun {rr.__version__}, Xvfb, lavapipe):")
            for b in bad:
                print("  " + b)
            return 1
        print(f"the spawned viewer (rerun {rr.__version__}, Xvfb, lavapipe) showed the session's "
              f"time within {TOLERANCE_S:.0f} s at 10 s and 30 s")
        return 0


if __name__ == "__main__":
    sys.exit(main())
