#!/usr/bin/env python3
"""Renders `zcoach rerun`'s views in rerun's own viewer, headless, and checks that every view
of the blueprint draws data.

The viewer of rerun-sdk (the crate's version) runs under Xvfb with Mesa's Vulkan driver
(lavapipe): `rerun --headless --renderer vulkan`. Two .rrd files are shown in turn with the
same blueprint: the session's, and the same file with every data entity filtered out
(`rerun rrd filter --drop-entity`) and one entity no view draws kept at the first and last time
of each timeline, so an empty recording with identical views and time panel. Each view is
photographed by its id (`rerun.experimental.ViewerClient.save_screenshot`) once the viewer
has settled (two screenshots in a row alike); a view draws data when at least MIN_SHARE of
its pixels differ from the same view of the empty recording. The MCAP itself is then opened
directly (rerun's importer and its own layout): its viewport must draw (at least
MIN_VIEWPORT_SHARE of it standing out from the background; the derived viz/ channels make
it draw). Exits non-zero naming each view that does not, and when the viewer cannot be
started.

usage: check_views.py ZCOACH_BINARY RECORDING.mcap [--keep DIR] [--rrd FILE.rrd] [--min-views N]
  --keep DIR  also write the screenshots (viewer.png and one PNG per view) to DIR
  --rrd FILE  check an .rrd made before (by an older zcoach, or `zcoach study report --rrd`)
              instead; the MCAP is then not opened directly
  --min-views N  the blueprint must have N views (9, zcoach rerun's; 4 for a study report; 6 and 9 live)
"""

import argparse
import hashlib
import os
import shutil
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

# Share of a view's pixels that must differ from the empty recording's view.
MIN_SHARE = 0.002
# A pixel differs when one of its channels differs by more than this.
MIN_DIFF = 40


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def views_of(rrd):
    """(name, id) of every view in the .rrd's blueprint."""
    reader = rrx.RrdReader(rrd)
    blueprints = reader.blueprints()
    if not blueprints:
        raise SystemExit(f"check_views: {rrd} has no blueprint")
    out = []
    for chunk in reader.store(store=blueprints[0]).stream():
        path = chunk.entity_path
        if not (path.startswith("/view/") and path.count("/") == 2):
            continue
        batch = chunk.to_record_batch()
        if "ViewBlueprint:display_name" not in batch.schema.names:
            continue
        for name in batch.column("ViewBlueprint:display_name").to_pylist():
            name = name[0] if isinstance(name, list) else name
            if name:
                out.append((str(name), path.split("/")[-1]))
    return out


def data_entities(rrd):
    reader = rrx.RrdReader(rrd)
    if not reader.recordings():
        return []
    return sorted({c.entity_path for c in reader.store().schema().component_columns()})


def time_ranges(rrd):
    """{timeline: (first, last)} of the recording's data, as the raw integers (ns for
    durations and timestamps, the number for sequences)."""
    reader = rrx.RrdReader(rrd)
    names = [c.name for c in reader.store().schema().index_columns()]
    out = {}
    for chunk in reader.stream():
        batch = chunk.to_record_batch()
        for name in names:
            if name in batch.schema.names:
                col = batch.column(name)
                kind = str(col.type)
                values = [v for v in col.cast("int64").to_pylist() if v is not None]
                if values:
                    lo, hi, _ = out.get(name, (min(values), max(values), kind))
                    out[name] = (min(lo, min(values)), max(hi, max(values)), kind)
    return out


def write_clock(full, path):
    """An .rrd of the same recording with one entity no view draws (an AnyValues component) at
    the first and last time of every timeline, so that the empty recording has the same
    timelines and range as the full one, and its time panel (following the newest time, on
    `sim_time`) lays out the views at the same sizes."""
    entry = rrx.RrdReader(full).recordings()[0]
    rec = rr.RecordingStream(entry.application_id, recording_id=entry.recording_id)
    rec.save(path)
    for name, (lo, hi, kind) in time_ranges(full).items():
        for t in (lo, hi):
            if "duration" in kind:
                rec.set_time(name, duration=np.timedelta64(t, "ns"))
            elif "timestamp" in kind:
                rec.set_time(name, timestamp=np.datetime64(t, "ns"))
            else:
                rec.set_time(name, sequence=t)
            rec.log("check_views_clock", rr.AnyValues(check_views_clock=[0]))
            rec.reset_time()
    rec.flush()
    rec.disconnect()


class Viewer:
    """A headless viewer on its own X display, showing .rrd files (one recording)."""

    def __init__(self, rrd, workdir):
        rrds = rrd if isinstance(rrd, list) else [rrd]
        self.display = free_display()
        self.xvfb = start_xvfb(self.display)
        self.port = free_port()
        env = dict(os.environ, DISPLAY=f":{self.display}")
        self.log = open(os.path.join(workdir, f"viewer-{self.port}.log"), "w")
        self.proc = subprocess.Popen(
            ["rerun", "--headless", "--renderer", "vulkan", "--bind", "127.0.0.1",
             "--port", str(self.port), *rrds],
            env=env,
            stdout=self.log,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )
        self.client = None
        deadline = time.time() + 60
        while time.time() < deadline:
            if self.proc.poll() is not None:
                raise SystemExit(f"check_views: the viewer exited with {self.proc.returncode}; "
                                 f"see {self.log.name}")
            try:
                with socket.create_connection(("127.0.0.1", self.port), timeout=1):
                    break
            except OSError:
                time.sleep(0.5)
        else:
            raise SystemExit("check_views: the viewer did not listen within 60 s")
        self.client = rrx.ViewerClient(f"rerun+http://127.0.0.1:{self.port}/proxy")

    def shot(self, path, view_id=None):
        if os.path.exists(path):
            os.remove(path)
        # The call blocks in the viewer client; bounded here so that a viewer that never
        # answers fails the check instead of hanging it.
        done = threading.Event()
        errors = []

        def take():
            try:
                self.client.save_screenshot(path, view_id)
            except Exception as e:  # reported below
                errors.append(e)
            done.set()

        threading.Thread(target=take, daemon=True).start()
        if not done.wait(60):
            self.close()
            print(f"check_views: the viewer did not take a screenshot of {view_id or 'the viewer'} "
                  f"within 60 s", file=sys.stderr)
            os._exit(1)
        if errors:
            raise SystemExit(f"check_views: screenshot of {view_id or 'the viewer'}: {errors[0]}")
        deadline = time.time() + 30
        while not os.path.exists(path) and time.time() < deadline:
            time.sleep(0.2)
        if not os.path.exists(path):
            raise SystemExit(f"check_views: no screenshot {path} within 30 s")
        # Wait until the file is complete (the viewer writes it asynchronously).
        size = -1
        while os.path.getsize(path) != size:
            size = os.path.getsize(path)
            time.sleep(0.3)
        return np.asarray(Image.open(path).convert("RGB"))

    def settle(self, path):
        """Screenshots until two in a row are alike (the recording is loaded and drawn)."""
        last = None
        for _ in range(40):
            img = self.shot(path)
            h = hashlib.sha256(img.tobytes()).hexdigest()
            if h == last:
                return img
            last = h
            time.sleep(1.5)
        raise SystemExit("check_views: the viewer never settled in 60 s")

    def close(self):
        try:
            os.killpg(self.proc.pid, 15)
        except ProcessLookupError:
            pass
        self.proc.wait(timeout=30)
        self.xvfb.terminate()
        self.xvfb.wait(timeout=30)
        self.log.close()


def photograph(rrd, views, workdir, tag):
    v = Viewer(rrd, workdir)
    try:
        shots = {"viewer": v.settle(os.path.join(workdir, f"{tag}-viewer.png"))}
        for name, vid in views:
            shots[name] = v.shot(os.path.join(workdir, f"{tag}-{vid}.png"), vid)
        return shots
    finally:
        v.close()


# The viewport of a 1920 x 1080 viewer with its default panels (rows, columns).
VIEWPORT = (slice(45, 820), slice(205, 1615))
# Share of the viewport's pixels that must stand out from its background.
MIN_VIEWPORT_SHARE = 0.02


def direct_view(recording, workdir, keep):
    """The MCAP opened directly (rerun's own importer, its own layout): its viewport must draw
    data (the viz/ channels); an empty viewport is one uniform colour."""
    v = Viewer(recording, workdir)
    try:
        img = v.settle(os.path.join(workdir, "direct.png"))
    finally:
        v.close()
    port = img[VIEWPORT].astype(int)
    background = np.median(port.reshape(-1, 3), axis=0)
    share = (np.abs(port - background).max(axis=2) > MIN_DIFF).mean()
    print(f"  the MCAP opened directly: {100 * share:.2f} % of the viewport stands out from its background")
    if keep:
        os.makedirs(keep, exist_ok=True)
        Image.fromarray(img).save(os.path.join(keep, "mcap-direct.png"))
    return share >= MIN_VIEWPORT_SHARE


def slug(name):
    return "".join(c if c.isalnum() else "-" for c in name.lower()).strip("-")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("zcoach")
    ap.add_argument("recording")
    ap.add_argument("--keep")
    ap.add_argument("--rrd", help="check this .rrd instead of one made from the recording")
    ap.add_argument("--min-views", type=int, default=9,
                    help="views the blueprint must have (zcoach rerun's: 9; study report's: 4)")
    args = ap.parse_args()
    for tool in ["Xvfb", "rerun"]:
        if shutil.which(tool) is None:
            print(f"check_views: {tool} is not on the PATH (Xvfb: Debian's xvfb; the Vulkan "
                  f"driver: mesa-vulkan-drivers; rerun: pip install rerun-sdk=={rr.__version__})",
                  file=sys.stderr)
            return 2
    with tempfile.TemporaryDirectory() as d:
        full = os.path.join(d, "full.rrd")
        if args.rrd:
            shutil.copy(args.rrd, full)
        else:
            subprocess.run([args.zcoach, "rerun", args.recording, "--save", full], check=True,
                           capture_output=True)
        empty = os.path.join(d, "empty.rrd")
        # The mirror transforms of /map, /spectra and /live/map and the axes of /live/world
        # stay (they draw nothing), so that the empty file still has a recording for the
        # blueprint to lay out.
        entities = data_entities(full)
        frames = ["/map", "/spectra", "/about", "/live/map", "/live/world"]
        kept = [e for e in frames if e in entities] or entities[:1]
        drop = []
        for e in entities:
            if e not in kept:
                drop += ["--drop-entity", e]
        subprocess.run(["rerun", "rrd", "filter", *drop, "-o", empty, full], check=True,
                       capture_output=True)
        left = [e for e in data_entities(empty) if e not in kept]
        if left:
            print(f"check_views: the empty recording still holds {left}", file=sys.stderr)
            return 1
        clock = os.path.join(d, "clock.rrd")
        write_clock(full, clock)
        views = views_of(full)
        if len(views) < args.min_views:
            print(f"check_views: {len(views)} views found in the blueprint: {views}", file=sys.stderr)
            return 1
        with_data = photograph(full, views, d, "full")
        without = photograph([empty, clock], views, d, "empty")
        bad = []
        for name, _ in [("viewer", None)] + views:
            a, b = with_data[name], without[name]
            if a.shape != b.shape:
                bad.append(f"{name}: screenshots of {a.shape} and {b.shape}")
                continue
            differ = (np.abs(a.astype(int) - b.astype(int)).max(axis=2) > MIN_DIFF).mean()
            status = "draws data" if differ >= MIN_SHARE else "EMPTY"
            print(f"  {name:<20} {a.shape[1]:>4} x {a.shape[0]:<4} {100 * differ:6.2f} % of pixels "
                  f"differ from the empty recording: {status}")
            if differ < MIN_SHARE:
                bad.append(f"{name}: only {100 * differ:.3f} % of its pixels differ from the empty view")
        if args.keep:
            os.makedirs(args.keep, exist_ok=True)
            Image.fromarray(with_data["viewer"]).save(os.path.join(args.keep, "viewer.png"))
            for name, _ in views:
                Image.fromarray(with_data[name]).save(os.path.join(args.keep, f"{slug(name)}.png"))
        if not args.rrd and not direct_view(args.recording, d, args.keep):
            bad.append("the MCAP opened directly in rerun: an empty viewport")
        if bad:
            print(f"{len(bad)} views draw nothing (rerun {rr.__version__}, headless, vulkan):")
            for b in bad:
                print("  " + b)
            return 1
        print(f"all {len(views)} views draw data in rerun {rr.__version__}'s viewer (headless, vulkan)")
        return 0


if __name__ == "__main__":
    sys.exit(main())
