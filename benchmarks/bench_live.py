"""Times the estimate command on live 1280x720 video, each pose sent over MAVLink.

    python benchmarks/bench_live.py [--runs 3] [--json FILE] [--markdown FILE]

The footage: the simulator's realistic camera on straight_2mps (8 s, a frame a tick),
re-encoded as Motion JPEG at 30 frames/s (a USB camera's format) and played as a live
source (``--live``) by ``python -m drake_landing.estimate ... --mavlink
udpout:127.0.0.1:PORT`` to a pymavlink listener in this process. Per run: frames processed a
second and dropped, the capture-to-send latency (p50, p95: every frame, and while tracking),
the first pose after the cue comes into view (the first frame the estimator finds in the
recording), LANDING_TARGETs received against sent. The baseline, in the same process: the
same file estimated as a recording (not paced), its frames a second. Medians over the runs.
``--markdown FILE`` writes the table of docs/real_vehicle.md.
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import io
import json
import os
import socket
import sys
import tempfile
import threading
import time
from pathlib import Path

import cv2
import numpy as np

os.environ.setdefault("MAVLINK20", "1")
from pymavlink import mavutil  # noqa: E402

from drake_landing.cli import estimate as estimate_cli  # noqa: E402
from drake_landing.cli import simulate  # noqa: E402

FPS = 30.0


def make_footage(folder: Path) -> tuple[Path, Path]:
    """The realistic camera's flight, as a 30 frames/s MJPEG file, and its calibration."""
    code = simulate.main(["--scenario", "straight_2mps", "--video", "--no-figures", "--quiet",
                          "--set", "duration_s: 8", "--set", "camera.render_window: false",
                          "--output", str(folder / "flight")])
    assert code == 0
    capture = cv2.VideoCapture(str(folder / "flight" / "camera.avi"))
    writer = cv2.VideoWriter(str(folder / "live.avi"), cv2.VideoWriter_fourcc(*"MJPG"), FPS,
                             (1280, 720))
    while True:
        ok, frame = capture.read()
        if not ok:
            break
        writer.write(frame)
    writer.release()
    return folder / "live.avi", folder / "flight" / "camera_calibration.yaml"


def listen(port: int, stop: threading.Event, counts: dict) -> None:
    conn = mavutil.mavlink_connection(f"udpin:127.0.0.1:{port}")
    while not stop.is_set():
        msg = conn.recv_match(blocking=True, timeout=0.05)
        if msg is not None:
            counts[msg.get_type()] = counts.get(msg.get_type(), 0) + 1
    conn.close()


def rows(path: Path) -> list[dict]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def live_run(video: Path, calib: Path, out: Path, cue_in_view_s: float) -> dict:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    stop, counts = threading.Event(), {}
    thread = threading.Thread(target=listen, args=(port, stop, counts), daemon=True)
    thread.start()
    time.sleep(0.2)
    with contextlib.redirect_stdout(io.StringIO()):  # the command's own summary lines
        code = estimate_cli.main([str(video), "--live", "--calibration", str(calib),
                                  "--quiet", "--mavlink", f"udpout:127.0.0.1:{port}",
                                  "--output", str(out)])
    time.sleep(0.3)
    stop.set()
    thread.join()
    assert code == 0
    summary = json.loads((out / "summary.json").read_text())
    poses = rows(out / "poses.csv")
    latency = np.array([float(r["latency_ms"]) for r in poses])
    tracking = np.array([r["valid"] == "1" for r in poses])
    return {"processed_fps": summary["processed_fps"], "dropped": summary["dropped"],
            "frames": summary["frames"], "latency_p50_ms": float(np.median(latency)),
            "latency_p95_ms": float(np.percentile(latency, 95)),
            "tracking_latency_p50_ms": float(np.median(latency[tracking])),
            "tracking_latency_p95_ms": float(np.percentile(latency[tracking], 95)),
            "first_pose_after_cue_in_view_s": summary["first_pose_s"] - cue_in_view_s,
            "landing_targets_sent": summary["mavlink"]["landing_targets"],
            "landing_targets_received": counts.get("LANDING_TARGET", 0)}


def markdown(result: dict) -> str:
    """docs/real_vehicle.md's table of the medians."""
    r = result
    return "\n".join([
        "| | |", "|---|---|",
        f"| frames processed a second | {r['processed_fps']:.1f} (the source's "
        f"{r['source_fps']:g}; {r['dropped']:.0f} dropped) |",
        f"| capture to send, every frame: p50, p95 | {r['latency_p50_ms']:.1f} ms, "
        f"{r['latency_p95_ms']:.1f} ms |",
        f"| capture to send, while tracking: p50, p95 | {r['tracking_latency_p50_ms']:.1f} ms, "
        f"{r['tracking_latency_p95_ms']:.1f} ms |",
        f"| first pose after the cue comes fully into view | "
        f"{r['first_pose_after_cue_in_view_s']:.2f} s |",
        f"| LANDING_TARGETs received of those sent | {r['landing_targets_received']:.0f} of "
        f"{r['landing_targets_sent']:.0f} |",
        f"| the same file as a recording (not paced) | {r['recording_fps']:.0f} frames/s |"]) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--json", type=Path, metavar="FILE")
    parser.add_argument("--markdown", type=Path, metavar="FILE")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        video, calib = make_footage(tmp)
        start = time.perf_counter()
        with contextlib.redirect_stdout(io.StringIO()):
            assert estimate_cli.main([str(video), "--calibration", str(calib), "--quiet",
                                      "--no-annotated", "--output", str(tmp / "recording")]) == 0
        recording = rows(tmp / "recording" / "poses.csv")
        baseline_fps = len(recording) / (time.perf_counter() - start)
        first_seen = next(int(r["frame"]) for r in recording if r["valid"] == "1")
        runs = [live_run(video, calib, tmp / f"live{i}", first_seen / FPS)
                for i in range(args.runs)]
    result = {key: float(np.median([r[key] for r in runs])) for key in runs[0]}
    result.update(runs=runs, recording_fps=baseline_fps, source_fps=FPS,
                  frames_in_file=len(recording))
    print(f"live 1280x720 MJPEG at {FPS:g} frames/s, {len(recording)} frames, "
          f"median of {args.runs} runs:")
    for key in runs[0]:
        print(f"  {key:34s} {result[key]:8.2f}")
    print(f"  {'recording (not paced) frames/s':34s} {baseline_fps:8.2f}")
    if args.json:
        args.json.write_text(json.dumps(result, indent=2) + "\n")
    if args.markdown:
        args.markdown.write_text(markdown(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
