#!/usr/bin/env python3
"""Calibrate AMCF's confidence and lost state on the shared sequences (issue 6).

Runs `amcf track --trace` on the nine shared sequences and on target-absent proxies built from
them, then reports how well each candidate measure separates
  - frames tracked correctly (IoU > 0.5) from the rest (ROC AUC, pooled and per sequence), and
  - frames where the target is present from frames where it is absent.
The shared sequences have no absent-target (NaN) ground truth, so absence is simulated two ways:
  splice     the first 60 frames of one UAV sequence, then 60 frames of another (same frame size):
             the target is not in the second part;
  occlusion  frames 41-70 of a UAV sequence with the ground-truth box (grown by 30%) painted in
             the frame's mean colour, then the sequence goes on: the target is hidden, then back.

Usage: python3 bench/calibrate_confidence.py [--amcf target/release/amcf] [--shared ../shared]
       [--preset uav123] [--json out.json]
Needs numpy and opencv-python-headless (for the occlusion proxy's frames).
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

UAV = ["boat1", "building4", "person12_1", "truck4_1", "wakeboard7", "wakeboard10"]
OTB = ["Couple", "Dog1", "Jogging-1"]


def load_boxes(path):
    rows = []
    for line in open(path):
        line = line.strip()
        if not line:
            continue
        vals = [float(v) for v in line.replace("\t", ",").replace(" ", ",").split(",") if v][:4]
        rows.append(vals)
    return np.array(rows, dtype=float)


def iou(a, b):
    ax2, ay2 = a[:, 0] + a[:, 2], a[:, 1] + a[:, 3]
    bx2, by2 = b[:, 0] + b[:, 2], b[:, 1] + b[:, 3]
    iw = np.clip(np.minimum(ax2, bx2) - np.maximum(a[:, 0], b[:, 0]), 0, None)
    ih = np.clip(np.minimum(ay2, by2) - np.maximum(a[:, 1], b[:, 1]), 0, None)
    inter = iw * ih
    union = a[:, 2] * a[:, 3] + b[:, 2] * b[:, 3] - inter
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(union > 0, inter / union, 0.0)


def roc_auc(pos, neg):
    """P(score of a positive > score of a negative), ties counted half (Mann-Whitney U)."""
    pos, neg = np.asarray(pos, float), np.asarray(neg, float)
    if len(pos) == 0 or len(neg) == 0:
        return float("nan")
    allv = np.concatenate([pos, neg])
    order = allv.argsort(kind="mergesort")
    ranks = np.empty(len(allv))
    sv = allv[order]
    i = 0
    while i < len(sv):
        j = i
        while j + 1 < len(sv) and sv[j + 1] == sv[i]:
            j += 1
        ranks[order[i : j + 1]] = (i + j) / 2.0 + 1.0
        i = j + 1
    u = ranks[: len(pos)].sum() - len(pos) * (len(pos) + 1) / 2.0
    return float(u / (len(pos) * len(neg)))


def run_track(amcf, folder, preset, workdir, name, gt=None):
    trace = Path(workdir) / f"{name}.trace.csv"
    out = Path(workdir) / f"{name}.txt"
    cmd = [amcf, "track", str(folder), "--preset", preset, "--trace", str(trace), "-o", str(out),
           "--confidence", "-q"]
    if gt is not None:
        cmd += ["--groundtruth", str(gt)]
    subprocess.run(cmd, check=True)
    rows = list(csv.DictReader(open(trace)))
    conf = load_boxes_conf(out)
    return rows, conf


def load_boxes_conf(path):
    boxes, conf = [], []
    for line in open(path):
        vals = [float(v) for v in line.strip().split(",")]
        boxes.append(vals[:4])
        conf.append(vals[4])
    return np.array(boxes), np.array(conf)


def measures(rows, conf_col):
    """Per-frame candidate measures (frame 1, the initial frame, is NaN)."""
    f = lambda k: np.array([float(r[k]) for r in rows])
    peak, psr, apce = f("peak_value"), f("psr"), f("apce")
    out = {"peak": peak, "psr": psr, "apce": apce, "confidence": conf_col}
    for key in ("peak", "apce", "psr"):
        v = out[key]
        rel = np.full(len(v), np.nan)
        hist = []
        for i in range(len(v)):
            if math.isnan(v[i]):
                continue
            if hist and np.mean(hist) > 0:
                rel[i] = v[i] / np.mean(hist)
            hist.append(v[i])
        out["rel_" + key] = rel
    out["rel_min"] = np.minimum(out["rel_peak"], out["rel_apce"])
    return out


def splice_folder(shared, a, b, tmp, n=60):
    seqs = Path(shared) / "benchmarks/UAV123_10fps/sequences"
    d = Path(tmp) / f"splice_{a}_{b}"
    (d / "img").mkdir(parents=True, exist_ok=True)
    fa = sorted((seqs / a / "img").iterdir())[:n]
    fb = sorted((seqs / b / "img").iterdir())[:n]
    for i, src in enumerate(fa + fb):
        dst = d / "img" / f"{i + 1:06d}{src.suffix}"
        if not dst.exists():
            os.symlink(src, dst)
    gt = load_boxes(seqs / a / "groundtruth_rect.txt")[:n]
    with open(d / "groundtruth_rect.txt", "w") as fh:
        for r in gt:
            fh.write(",".join(f"{v:g}" for v in r) + "\n")
        for _ in fb:
            fh.write("NaN,NaN,NaN,NaN\n")
    return d, n, len(fb)


def occlusion_folder(shared, a, tmp, first=41, last=70, grow=1.3):
    import cv2

    seqs = Path(shared) / "benchmarks/UAV123_10fps/sequences"
    d = Path(tmp) / f"occl_{a}"
    (d / "img").mkdir(parents=True, exist_ok=True)
    frames = sorted((seqs / a / "img").iterdir())
    gt = load_boxes(seqs / a / "groundtruth_rect.txt")
    absent = np.zeros(len(frames), bool)
    for i, src in enumerate(frames):
        dst = d / "img" / src.name
        if first <= i + 1 <= last and not math.isnan(gt[i, 0]):
            img = cv2.imread(str(src))
            x, y, w, h = gt[i]
            cx, cy = x - 1 + w / 2, y - 1 + h / 2
            x0, x1 = int(max(0, cx - grow * w / 2)), int(min(img.shape[1], cx + grow * w / 2 + 1))
            y0, y1 = int(max(0, cy - grow * h / 2)), int(min(img.shape[0], cy + grow * h / 2 + 1))
            img[y0:y1, x0:x1] = img.reshape(-1, 3).mean(0).astype(np.uint8)
            cv2.imwrite(str(dst.with_suffix(".png")), img)
            absent[i] = True
        elif not dst.exists():
            os.symlink(src, dst)
    with open(d / "groundtruth_rect.txt", "w") as fh:
        for i, r in enumerate(gt):
            fh.write("NaN,NaN,NaN,NaN\n" if absent[i] else ",".join(f"{v:g}" for v in r) + "\n")
    return d, absent


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--amcf", default="target/release/amcf")
    ap.add_argument("--shared", default=os.environ.get("AMCF_SHARED", "../shared"))
    ap.add_argument("--preset", default="uav123")
    ap.add_argument("--json", help="write every per-frame measure and label here")
    args = ap.parse_args()
    shared = Path(args.shared)
    tmp = tempfile.mkdtemp(prefix="amcf-calib-")
    records = []  # (sequence, kind, label, measures-dict-of-floats)

    def add(name, kind, rows, conf, labels):
        m = measures(rows, conf)
        for i, lab in enumerate(labels):
            if i == 0 or lab is None or math.isnan(m["peak"][i]):
                continue
            records.append((name, kind, lab, {k: float(v[i]) for k, v in m.items()}))

    for s in UAV + OTB:
        bench = "UAV123_10fps" if s in UAV else "OTB"
        folder = shared / "benchmarks" / bench / "sequences" / s
        rows, (boxes, conf) = run_track(args.amcf, folder, args.preset, tmp, s)
        gt = load_boxes(folder / "groundtruth_rect.txt")[: len(boxes)]
        ov = iou(boxes, gt)
        add(s, "real", rows, conf, ["good" if o > 0.5 else "bad" for o in ov])
    for a, b in zip(UAV, UAV[1:] + UAV[:1]):
        d, na, nb = splice_folder(shared, a, b, tmp)
        rows, (boxes, conf) = run_track(args.amcf, d, args.preset, tmp, d.name)
        gt = load_boxes(d / "groundtruth_rect.txt")
        ov = iou(boxes[:na], gt[:na])
        labels = ["good" if o > 0.5 else "bad" for o in ov] + ["absent"] * nb
        add(d.name, "splice", rows, conf, labels)
    for a in UAV:
        d, absent = occlusion_folder(shared, a, tmp)
        rows, (boxes, conf) = run_track(args.amcf, d, args.preset, tmp, d.name)
        gt = load_boxes(d / "groundtruth_rect.txt")
        ov = iou(boxes, np.nan_to_num(gt))
        labels = ["absent" if absent[i] else ("good" if ov[i] > 0.5 else "bad")
                  for i in range(len(boxes))]
        add(d.name, "occlusion", rows, conf, labels)

    keys = list(records[0][3].keys())
    real = [r for r in records if r[1] == "real"]
    print(f"preset {args.preset}: {len(real)} real frames "
          f"({sum(r[2] == 'good' for r in real)} IoU>0.5), "
          f"{sum(r[2] == 'absent' for r in records)} absent-target proxy frames\n")
    print("| measure | AUC good vs bad (pooled) | AUC good vs bad (mean per sequence) "
          "| AUC present vs absent (splice) | AUC present vs absent (occlusion) "
          "| median good / bad / absent |")
    print("|---|---:|---:|---:|---:|---|")
    for k in keys:
        good = [r[3][k] for r in real if r[2] == "good"]
        bad = [r[3][k] for r in real if r[2] == "bad"]
        per = []
        for s in UAV + OTB:
            g = [r[3][k] for r in real if r[0] == s and r[2] == "good"]
            b = [r[3][k] for r in real if r[0] == s and r[2] == "bad"]
            if len(g) >= 5 and len(b) >= 5:
                per.append(roc_auc(g, b))
        pa = {}
        for kind in ("splice", "occlusion"):
            pres = [r[3][k] for r in records if r[1] == kind and r[2] == "good"]
            absn = [r[3][k] for r in records if r[1] == kind and r[2] == "absent"]
            pa[kind] = roc_auc(pres, absn)
        absall = [r[3][k] for r in records if r[2] == "absent"]
        med = lambda v: float(np.nanmedian(v)) if len(v) else float("nan")
        print(f"| {k} | {roc_auc(good, bad):.3f} | {np.mean(per):.3f} ({len(per)} seq.) "
              f"| {pa['splice']:.3f} | {pa['occlusion']:.3f} "
              f"| {med(good):.3f} / {med(bad):.3f} / {med(absall):.3f} |")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump([{"sequence": s, "kind": kd, "label": lab, **m} for s, kd, lab, m in records],
                      fh)
    print(f"\n(frames and traces in {tmp})")


if __name__ == "__main__":
    sys.exit(main())
