"""Throughput of amcf.distributed: the shared sequences with frames (UAV123_10fps and OTB),
presets uav123 and uavdt (18 runs), on the Ray cluster at $AMCF_RAY_ADDRESS; prints one JSON
line (nodes, runs, frames, seconds, runs per minute, frames per second, the mean end-to-end
FPS of one run).

    unshare -n bash python/tests/ray_cluster.sh VENV/bin VENV/bin/python bench/ray_throughput.py
"""

import json
import os
import pathlib
import tempfile
import time

import ray

import amcf.distributed as d

ray.init(address=os.environ["AMCF_RAY_ADDRESS"], log_to_driver=False, logging_level="ERROR")
nodes = len([n for n in ray.nodes() if n["Alive"]])
shared = pathlib.Path(os.environ.get("AMCF_SHARED", "../shared")) / "benchmarks"
out = pathlib.Path(tempfile.mkdtemp())
start = time.monotonic()
configs = d.configurations(["uav123", "uavdt"])
reports = [
    r
    for ds in ("UAV123_10fps", "OTB")
    for r in d.evaluate(shared / ds, configs, results_dir=out / ds, progress=False).values()
]
seconds = time.monotonic() - start
seqs = [s for r in reports for s in r["sequences"]]
frames = sum(s["frames"] for s in seqs)
print(json.dumps({
    "nodes": nodes,
    "runs": len(seqs),
    "frames": frames,
    "seconds": round(seconds, 1),
    "runs_per_minute": round(len(seqs) / seconds * 60, 1),
    "frames_per_second": round(frames / seconds, 1),
    "mean_fps_end_to_end": round(sum(s["fps_end_to_end"] for s in seqs) / len(seqs), 1),
}))
ray.shutdown()
