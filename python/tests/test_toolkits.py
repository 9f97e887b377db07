"""The benchmark toolkits read what amcf writes: the VOT toolkit (vot-toolkit from PyPI, in its
own environment named by $AMCF_VOT_PYTHON, as it needs packages of its own) reads the trajectory
files of a VOT layout's evaluation, and its conversion of polygon and mask regions to rectangles
gives the boxes amcf starts from. (The got10k toolkit's check is in test_evaluate.py.)"""

from __future__ import annotations

import json
import os
import subprocess

import pytest

import amcf
from helpers import IN_CI, moving_square

VOT_PYTHON = os.environ.get("AMCF_VOT_PYTHON")

READ = """
import json, sys
from vot.region.io import parse_region, read_trajectory
from vot.region.shapes import Rectangle

def rect(region):
    # A mask converts to a polygon first, then to its rectangle.
    r = Rectangle.convert(Rectangle.convert(region))
    return [r.x, r.y, r.width, r.height]

out = {}
for seq, traj, gt in json.loads(sys.argv[1]):
    regions = read_trajectory(traj)
    out[seq] = {
        "first": getattr(regions[0], "code", None),
        "boxes": [rect(r) for r in regions[1:]],
        "gt1": rect(parse_region(open(gt).readline().strip())),
    }
print(json.dumps(out))
"""


def _vot_tree(root, n=6):
    """A VOT dataset of two moving-square sequences whose first region is a polygon and a
    mask (0-based coordinates), the others rectangles."""
    import cv2

    frames, (x, y, w, h) = moving_square(n)
    first = {"poly": f"{x},{y},{x + w},{y},{x + w},{y + h},{x},{y + h}",
             "mask": f"m{x},{y},{w},{h},0,{w * h}"}
    for seq, region in first.items():
        d = root / seq
        (d / "color").mkdir(parents=True)
        for i, f in enumerate(frames):
            cv2.imwrite(str(d / "color" / f"{i + 1:08d}.jpg"), f[:, :, ::-1])
        rows = [region] + [f"{x + 2 * i},{y + i},{w},{h}" for i in range(1, n)]
        (d / "groundtruth.txt").write_text("\n".join(rows) + "\n")
        (d / "sequence").write_text("channels.color=color/%08d.jpg\n")
    (root / "list.txt").write_text("poly\nmask\n")
    return root


def test_the_vot_toolkit_reads_the_trajectories_and_converts_regions_alike(tmp_path):
    if not VOT_PYTHON:
        if IN_CI:
            pytest.fail("AMCF_VOT_PYTHON must name a Python with vot-toolkit installed")
        pytest.skip("set AMCF_VOT_PYTHON to a Python with vot-toolkit (and attributee==0.1.9)")
    root = _vot_tree(tmp_path / "vot")
    amcf.evaluate(root, preset="uavdt", results_dir=tmp_path / "r")
    jobs = [(seq, str(tmp_path / "r" / "vot" / "AMCF" / "unsupervised" / seq / f"{seq}_001.txt"),
             str(root / seq / "groundtruth.txt")) for seq in ("poly", "mask")]
    out = subprocess.run([VOT_PYTHON, "-c", READ, json.dumps(jobs)], check=True,
                         capture_output=True, text=True).stdout
    read = json.loads(out)
    for seq, _, _ in jobs:
        otb = [[float(v) for v in line.split(",")] for line in
               (tmp_path / "r" / "AMCF" / f"{seq}.txt").read_text().splitlines()]
        r = read[seq]
        assert r["first"] == 1, seq  # the initialisation frame
        # The toolkit keeps regions in float32.
        want = [[b[0] - 1, b[1] - 1, b[2], b[3]] for b in otb[1:]]
        assert len(r["boxes"]) == len(want), seq
        for got, box in zip(r["boxes"], want):
            assert got == pytest.approx(box, abs=1e-4), seq
        # amcf starts from the toolkit's rectangle of the first region (moved to 1-based).
        g = r["gt1"]
        assert [g[0] + 1, g[1] + 1, g[2], g[3]] == otb[0], seq
    # The toolkit's mask rectangle is a pixel narrower than the mask: amcf keeps its rule.
    assert read["mask"]["gt1"] == [30.0, 35.0, 19.0, 15.0]
    assert read["poly"]["gt1"] == [30.0, 35.0, 20.0, 16.0]
