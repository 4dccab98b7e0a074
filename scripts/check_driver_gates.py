#!/usr/bin/env python3
"""The driver's view at a trial's gate, during the countdown, in a trial and at the result,
drawn by rerun's own viewer (headless: Xvfb, Mesa's Vulkan driver) and read back with OCR.

A real-time session with gates runs (`zcoach up --gates on --realtime --view driver.rrd`, the
simulated student at the wheel, this script in the experimenter's seat starting every trial
with `zcoach session NAME start`). The driver's view file is then cut at four moments on its
`log_time` timeline (a gate holds the session's clock, so the briefing, the countdown and the
go share one `sim_time` and only the wall clock tells them apart; the dashboard's rows logged
before the moment, in a file with the one view):
trial 2's gate (its briefing, with trial 1's result in a line above it), trial 2's countdown at 2, a
second into trial 2, and the last result. Each cut is shown in the viewer, which follows its
newest time, and the viewer is photographed and read by RapidOCR: its plain words
must be on screen; the experimenter's Trial panel at trial 2's gate too (its state, what the
participant was told). Exits non-zero naming each moment whose words are missing.

usage: check_driver_gates.py ZCOACH_BINARY [--keep DIR]
  --keep DIR  write the four screenshots there (docs/views/gates/ in the repository)
"""

import argparse
import os
import subprocess
import sys
import tempfile
import threading
import time

import rerun.experimental as rrx
from PIL import Image

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from check_views import Viewer, views_of  # noqa: E402

STUDY = """seed = 7
time_limit = 3.0
practice_duration = 3.0
reset_off_track = 3.0
stage4 = ["self-practice"]

[trials]
baseline = 1
assisted = 1
unassisted = 1
practice = 1
evaluation = 1
"""

# (moment, which dashboard row to cut after, words that must be read on screen)
MOMENTS = [
    ("gate", lambda t: "# Trial 2 of 5" in t and "Press Enter" in t,
     ["Trial 2 of 5", "Press Enter", "Trial 1: You drove"]),
    ("countdown", lambda t: t.strip() == "# Starting in 2", ["Starting in 2"]),
    ("trial", lambda t: t.startswith("# 0:01") and "trial 2 of 5" in t, ["km/h", "trial 2 of 5", "left"]),
    ("result", lambda t: "That was the last drive" in t, ["Trial 5 of 5", "last drive"]),
]


def run_session(zcoach, workdir):
    """A gated real-time session; every gate started by the experimenter. Returns driver.rrd."""
    study = os.path.join(workdir, "study.toml")
    with open(study, "w") as f:
        f.write(STUDY)
    session = f"gates-{os.getpid()}"
    rrd = os.path.join(workdir, "driver.rrd")
    up = subprocess.Popen(
        [zcoach, "up", "--study", study, "--participant", "P-01", "--session", session,
         "--out", os.path.join(workdir, "rec"), "--realtime", "--gates", "on",
         "--view", rrd, "--experimenter-view", os.path.join(workdir, "experimenter.rrd"),
         "--questionnaire", "off"],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    seen = []

    def read():
        for line in up.stderr:
            seen.append(line)

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    started = 0
    deadline = time.time() + 300
    while up.poll() is None and time.time() < deadline:
        gates = sum("── trial" in line for line in seen)
        if gates > started:
            time.sleep(0.7)
            subprocess.run([zcoach, "session", session, "start"], check=True,
                           stdout=subprocess.DEVNULL)
            started += 1
        time.sleep(0.1)
    if up.poll() is None:
        up.kill()
    up.wait()
    reader.join(timeout=10)
    if up.returncode != 0 or not os.path.exists(rrd):
        sys.stderr.write("".join(seen))
        raise SystemExit(f"check_driver_gates: the session failed ({up.returncode})")
    return rrd


def dashboard_rows(rrd, entity="/live/dashboard"):
    """(log_time ns, text) of every row of a text entity, in log order."""
    rows = []
    for chunk in rrx.RrdReader(rrd).store().stream():
        if chunk.entity_path != entity:
            continue
        b = chunk.to_record_batch()
        if "TextDocument:text" not in b.schema.names:
            continue
        for i in range(b.num_rows):
            text = b.column("TextDocument:text")[i].as_py()
            text = text[0] if isinstance(text, list) else text
            rows.append((b.column("log_time")[i].value, text))
    rows.sort(key=lambda r: r[0])
    return rows


def cut(rrd, at_ns, workdir, tag, entity="/live/dashboard"):
    """The driver's dashboard as it was logged before `at_ns` (log_time), in a file of its own
    with a layout of the one view (rerun's splitter keeps the blueprint store, but the viewer
    shows the cut's viewport empty)."""
    import pyarrow as pa
    import pyarrow.compute as pc
    import rerun as rr
    import rerun.blueprint as rrb

    def before(chunk):
        b = chunk.to_record_batch()
        if "log_time" not in b.schema.names:
            return [chunk]
        kept = b.filter(pc.less(pc.cast(b.column("log_time"), pa.int64()), at_ns))
        return [rrx.Chunk.from_record_batch(kept)] if kept.num_rows else []

    def flat(items):
        for item in items:
            if isinstance(item, (list, tuple)):
                yield from flat(item)
            else:
                yield item

    stream = rrx.RrdReader(rrd).stream().filter(content=entity)
    chunks = list(flat(before(chunk) for chunk in flat(stream.to_chunks())))
    out = os.path.join(workdir, f"cut-{tag}.rrd")
    # An application id of its own: a viewer keeps a layout per application, and this one is
    # the dashboard alone, over the whole viewport.
    rec = rr.RecordingStream("zcoach-gates-check", recording_id=f"cut-{tag}")
    rec.save(out, default_blueprint=rrb.Blueprint(
        rrb.TextDocumentView(origin=entity, name="Dashboard"), collapse_panels=True))
    rrx.send_chunks(chunks, recording=rec)
    rec.flush()
    rec.disconnect()
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("zcoach")
    ap.add_argument("--keep")
    args = ap.parse_args()
    from rapidocr_onnxruntime import RapidOCR  # imported late: it is slow to load

    ocr = RapidOCR()
    bad = []
    with tempfile.TemporaryDirectory() as d:
        rrd = run_session(args.zcoach, d)
        rows = dashboard_rows(rrd)
        if not any(name == "Dashboard" for name, _ in views_of(rrd)):
            raise SystemExit("check_driver_gates: the driver's layout has no Dashboard view")
        for tag, pick, words in MOMENTS:
            at = next((t for t, text in rows if pick(text)), None)
            if at is None:
                bad.append(f"{tag}: no such dashboard row in the view file")
                continue
            part = cut(rrd, at + 1, d, tag)
            viewer = Viewer(part, d)
            try:
                img = viewer.settle(os.path.join(d, f"{tag}.png"))
            finally:
                viewer.close()
            found, _ = ocr(img)
            read = " ".join(text for _box, text, _score in (found or []))
            missing = [w for w in words if w.lower().replace(" ", "") not in read.lower().replace(" ", "")]
            print(f"  {tag}: read {read[:160]!r}")
            if missing:
                bad.append(f"{tag}: {missing} not on screen")
            if args.keep:
                os.makedirs(args.keep, exist_ok=True)
                Image.fromarray(img).save(os.path.join(args.keep, f"driver-{tag}.png"))
        # The experimenter's Trial panel at trial 2's gate: the gate's state and what the
        # participant was told.
        exp = os.path.join(d, "experimenter.rrd")
        rows = dashboard_rows(exp, "/live/trial")
        at = next((t for t, text in rows if "Trial 2 of 5: waiting at its gate" in text), None)
        if at is None:
            bad.append("experimenter: no gate state in the Trial panel")
        else:
            viewer = Viewer(cut(exp, at + 1, d, "experimenter", "/live/trial"), d)
            try:
                img = viewer.settle(os.path.join(d, "experimenter.png"))
            finally:
                viewer.close()
            found, _ = ocr(img)
            read = " ".join(text for _box, text, _score in (found or []))
            print(f"  experimenter: read {read[:160]!r}")
            flat = read.lower().replace(" ", "")
            for w in ["waiting at its gate", "was told", "drives with you"]:
                if w.lower().replace(" ", "") not in flat:
                    bad.append(f"experimenter: {w!r} not on screen")
            if args.keep:
                Image.fromarray(img).save(os.path.join(args.keep, "experimenter-gate.png"))
    if bad:
        for b in bad:
            print(f"check_driver_gates: {b}", file=sys.stderr)
        return 1
    print("check_driver_gates: the driver's view shows the gate, the countdown, the trial and "
          "the result in plain words")
    return 0


if __name__ == "__main__":
    sys.exit(main())
