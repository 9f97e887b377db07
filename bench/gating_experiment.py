#!/usr/bin/env python3
"""Confidence-gated memory and model updates (issue 6): AUC on the nine shared sequences.

Runs `amcf eval` on the six UAV123@10fps and the three OTB sequences for each gate setting and
preset, and prints the per-sequence success AUC (MATLAB protocol) against the ungated tracker.

Usage: python3 bench/gating_experiment.py [--amcf target/release/amcf] [--shared ../shared]
       [--presets uav123,uavdt] [--memory 0.22,0.25,0.30] [--update 0.15,0.18,0.22]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path


def evaluate(amcf, shared, preset, flags, tmp):
    aucs = {}
    for bench in ("UAV123_10fps", "OTB/sequences"):
        root = Path(shared) / "benchmarks" / bench
        tag = "-".join([preset, bench.replace("/", "_")] + [f.strip("-") for f in flags])
        out = Path(tmp) / tag
        js = out.with_suffix(".json")
        subprocess.run([amcf, "eval", str(root), "--preset", preset, "--results-dir", str(out),
                        "-j", "2", "-q", "--json", str(js)] + flags,
                       check=True, stdout=subprocess.DEVNULL)
        for s in json.load(open(js))["sequences"]:
            aucs[s["name"]] = s["auc"]
    return aucs


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--amcf", default="target/release/amcf")
    ap.add_argument("--shared", default=os.environ.get("AMCF_SHARED", "../shared"))
    ap.add_argument("--presets", default="uav123,uavdt")
    ap.add_argument("--memory", default="0.22,0.25,0.30", help="--gate-memory values")
    ap.add_argument("--update", default="0.15,0.18,0.22", help="--gate-update values")
    ap.add_argument("--both", default="0.25:0.18", help="MEM:UPD pairs, comma-separated")
    args = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="amcf-gating-")
    settings = [("ungated", [])]
    settings += [(f"memory>={v}", ["--gate-memory", v]) for v in args.memory.split(",") if v]
    settings += [(f"update>={v}", ["--gate-update", v]) for v in args.update.split(",") if v]
    for pair in filter(None, args.both.split(",")):
        m, u = pair.split(":")
        settings.append((f"memory>={m}, update>={u}", ["--gate-memory", m, "--gate-update", u]))
    for preset in args.presets.split(","):
        rows = [(name, evaluate(args.amcf, args.shared, preset, flags, tmp))
                for name, flags in settings]
        seqs = list(rows[0][1].keys())
        print(f"\npreset {preset} (success AUC, MATLAB protocol)\n")
        print("| setting | " + " | ".join(seqs) + " | mean | Δ mean |")
        print("|---|" + "---:|" * (len(seqs) + 2))
        base = sum(rows[0][1].values()) / len(seqs)
        for name, a in rows:
            mean = sum(a[s] for s in seqs) / len(seqs)
            cells = " | ".join(f"{a[s]:.3f}" for s in seqs)
            print(f"| {name} | {cells} | {mean:.4f} | {mean - base:+.4f} |")
    print(f"\n(results in {tmp})")


if __name__ == "__main__":
    sys.exit(main())
