#!/usr/bin/env python3
"""AMCF against OpenCV's KCF and CSRT on the same frames, one thread each, in one run.

Prerequisites (installed by hand, never by this script):
    pip install opencv-contrib-python-headless numpy
    cargo build --release -p amcf-cli

AMCF is timed by `amcf eval` itself (init + update only, decoding excluded, one thread). KCF and
CSRT run here with cv2.setNumThreads(1) on the frames decoded by OpenCV beforehand, timing only
init + update. By default `amcf eval --preload` likewise decodes all frames of a sequence into
memory before tracking it, so that nothing else runs beside any of the three trackers;
`--amcf-prefetch 0` makes it decode each frame on the tracking thread before its step (which
evicts the tracker's data from the caches between steps) and `--amcf-prefetch 3` on a second
thread, as `amcf eval` does by default. The boxes of all three are written as OTB result files
and scored by `amcf score`, so they get the same MATLAB-protocol metrics.

FPS is total frames / total tracking time over all sequences. Each round tracks every sequence
with the three trackers in turn (AMCF, KCF and CSRT on one sequence, then the next), so that the
slower and faster phases of a shared machine reach all three alike; FPS and the ratios are the
medians over the rounds (each round's ratio from that round's times), the ratios' range beside.

    python3 bench/compare_opencv.py [--dataset DIR] [--amcf PATH] [--preset uav123] [--amcf-prefetch N] [--rounds N]
        [--out DIR]
"""

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


def parse_args():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--dataset", type=Path, default=REPO.parent / "shared/benchmarks/UAV123_10fps",
                   help="benchmark root with sequences/ and anno/ (default: ../shared/benchmarks/UAV123_10fps)")
    p.add_argument("--amcf", type=Path, default=None,
                   help="the amcf binary (default: $CARGO_TARGET_DIR or target/, release)")
    p.add_argument("--preset", default="uav123", help="AMCF parameter preset (default: uav123)")
    p.add_argument("--amcf-prefetch", type=int, default=None,
                   help="frames amcf eval decodes ahead on a second thread, 0: in turn "
                        "(default: all frames before tracking, --preload)")
    p.add_argument("--rounds", type=int, default=3,
                   help="rounds over all sequences; FPS and ratios are their medians (default: 3)")
    p.add_argument("--out", type=Path, default=Path("bench-out"), help="where results and JSON go")
    return p.parse_args()


def amcf_binary(arg):
    if arg is not None:
        return arg
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    return target / "release" / "amcf"


def read_boxes(path):
    rows = []
    for line in path.read_text().splitlines():
        line = line.strip()
        if line:
            rows.append([float(v) for v in line.replace("\t", ",").replace(" ", ",").split(",") if v])
    return rows


def first_box(dataset, seq):
    """The initial box `amcf eval` of the sequence folder starts from: the first row of its
    groundtruth_rect.txt (1-based OTB convention), else of the benchmark's annotation."""
    for path in (dataset / "sequences" / seq / "groundtruth_rect.txt", dataset / "anno" / f"{seq}.txt"):
        if path.is_file():
            return read_boxes(path)[0]
    raise SystemExit(f"no annotation for {seq}")


def frame_paths(dataset, seq):
    img = dataset / "sequences" / seq / "img"
    return sorted(p for p in img.iterdir() if p.suffix.lower() in (".jpg", ".jpeg", ".png"))


def make_tracker(cv2, name):
    for factory in (getattr(cv2, f"Tracker{name}_create", None),
                    getattr(getattr(cv2, f"Tracker{name}", None), "create", None)):
        if factory is not None:
            return factory()
    raise SystemExit(f"this OpenCV has no {name} tracker (install opencv-contrib-python-headless)")


def run_opencv(cv2, name, frames, init):
    """Tracks decoded frames; returns (1-based boxes, seconds of init + update)."""
    x, y, w, h = init
    box = (int(round(x - 1)), int(round(y - 1)), int(round(w)), int(round(h)))
    tracker = make_tracker(cv2, name)
    t0 = time.perf_counter()
    tracker.init(frames[0], box)
    elapsed = time.perf_counter() - t0
    boxes = [list(init)]
    last = box
    for f in frames[1:]:
        t0 = time.perf_counter()
        ok, b = tracker.update(f)
        elapsed += time.perf_counter() - t0
        if ok:
            last = b
        boxes.append([last[0] + 1, last[1] + 1, last[2], last[3]])
    return boxes, elapsed


def score(amcf, dataset, results_dir, json_path):
    subprocess.run([str(amcf), "score", str(dataset), str(results_dir), "--json", str(json_path)],
                   check=True, stdout=subprocess.DEVNULL)
    return json.loads(json_path.read_text())


def tracker_means(report, name):
    """Mean P@20 and AUC of `name` from an `amcf score --json` report."""
    trackers = report["trackers"]
    t = next((t for t in trackers if t["name"] == name), trackers[0] if len(trackers) == 1 else None)
    if t is None:
        raise SystemExit(f"{name} missing from the score report")
    return t["precision_20"], t["auc"]


def run_amcf(amcf, args, seq, results):
    """Tracks one sequence with `amcf eval`; returns (frames, seconds of init + update)."""
    js = args.out / "amcf-sequence.json"
    decoding = ["--preload"] if args.amcf_prefetch is None else ["--prefetch", str(args.amcf_prefetch)]
    subprocess.run([str(amcf), "eval", str(args.dataset / "sequences" / seq), "--preset", args.preset,
                    *decoding, "--results-dir", str(results),
                    "--json", str(js), "-q"], check=True, stdout=subprocess.DEVNULL)
    s = json.loads(js.read_text())["sequences"][0]
    return s["frames"], s["frames"] / s["fps"]


def median(values):
    v = sorted(values)
    n = len(v)
    return v[n // 2] if n % 2 else 0.5 * (v[n // 2 - 1] + v[n // 2])


def main():
    args = parse_args()
    try:
        import cv2  # noqa: F401 (imported here so that --help works without it)
    except ImportError:
        raise SystemExit("needs OpenCV: pip install opencv-contrib-python-headless numpy")
    import cv2
    cv2.setNumThreads(1)
    amcf = amcf_binary(args.amcf)
    if not amcf.is_file():
        raise SystemExit(f"{amcf} not found: cargo build --release -p amcf-cli")
    if args.rounds < 1:
        raise SystemExit("--rounds must be at least 1")
    out = args.out
    results = out / "results"
    results.mkdir(parents=True, exist_ok=True)
    seqs = sorted(d.name for d in (args.dataset / "sequences").iterdir() if (d / "img").is_dir())
    if not seqs:
        raise SystemExit(f"no sequence with an img/ folder in {args.dataset / 'sequences'}")
    names = ("AMCF", "KCF", "CSRT")

    # Each round tracks every sequence with the three trackers one after the other, so that a
    # slower or faster phase of a shared machine reaches all three alike.
    secs = {name: [0.0] * args.rounds for name in names}
    frames_total = 0
    for r in range(args.rounds):
        for seq in seqs:
            n, t = run_amcf(amcf, args, seq, results)
            if r == 0:
                frames_total += n
            seq_secs = {"AMCF": t}
            frames = [cv2.imread(str(p), cv2.IMREAD_COLOR) for p in frame_paths(args.dataset, seq)]
            init = first_box(args.dataset, seq)
            for name in names[1:]:
                boxes, seq_secs[name] = run_opencv(cv2, name, frames, init)
                d = results / name
                d.mkdir(parents=True, exist_ok=True)
                (d / f"{seq}.txt").write_text("".join(",".join(f"{v:g}" for v in b) + "\n" for b in boxes))
            del frames
            for name in names:
                secs[name][r] += seq_secs[name]
            print(f"round {r + 1}: {seq:16} " +
                  "  ".join(f"{name} {n / max(seq_secs[name], 1e-9):7.1f} FPS" for name in names),
                  file=sys.stderr)
        fps = {name: frames_total / secs[name][r] for name in names}
        print(f"round {r + 1}: " + ", ".join(f"{name} {fps[name]:.1f} FPS" for name in names) +
              f"; AMCF/KCF {fps['AMCF'] / fps['KCF']:.2f}, AMCF/CSRT {fps['AMCF'] / fps['CSRT']:.2f}",
              file=sys.stderr)

    rows = []
    for name in names:
        rep = score(amcf, args.dataset, results / name, out / f"{name}.json")
        p20, auc = tracker_means(rep, name)
        fps = [frames_total / t for t in secs[name]]
        ratio = [secs[name][r] / secs["AMCF"][r] for r in range(args.rounds)]
        rows.append((name, median(fps), median(ratio), min(ratio), max(ratio), p20, auc))

    amcf_decoding = ("all frames before tracking" if args.amcf_prefetch is None
                     else f"--prefetch {args.amcf_prefetch}")
    print(f"{len(seqs)} sequences of {args.dataset.name}, {frames_total} frames, one thread per tracker, "
          f"{args.rounds} round(s); FPS and AMCF/x are medians over the rounds; "
          f"AMCF decoding: {amcf_decoding}")
    print(f"{'tracker':8} {'frames':>7} {'FPS':>9} {'AMCF/x':>7} {'range':>13} {'P@20':>7} {'AUC':>7}")
    for name, fps, ratio, lo, hi, p20, auc in rows:
        span = f"{lo:.2f}-{hi:.2f}"
        print(f"{name:8} {frames_total:7d} {fps:9.1f} {ratio:7.2f} {span:>13} {p20:7.3f} {auc:7.3f}")


if __name__ == "__main__":
    main()
