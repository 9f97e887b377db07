"""Tracking a real sequence in Python gives exactly the boxes of `amcf track`."""

from __future__ import annotations

import subprocess

import numpy as np
import pytest

import amcf
from helpers import require, shared_dir


def cli_track(cli, seq_dir, preset, out, *extra):
    subprocess.run(
        [str(cli), "track", str(seq_dir), "--preset", preset, "--quiet", "--output", str(out)]
        + list(extra),
        check=True,
        capture_output=True,
    )
    rows = [line.split(",") for line in out.read_text().splitlines()]
    return np.array([[float(v) for v in r[:4]] for r in rows]), rows


def python_track(seq, preset, color, frame=None, states=None):
    """Boxes of every frame, row 0 the box after init, as the CLI's runner records them; the
    (ok, confidence, state) of every frame are appended to `states` if given."""
    frame = frame or (lambda i: seq.frame(i, color))
    t = amcf.Tracker(preset=preset, color=color)
    t.init(frame(0), seq.groundtruth[0])
    boxes = [t.bbox]
    if states is not None:
        states.append((True, t.confidence, t.state))
    for i in range(1, len(seq)):
        ok, b = t.update(frame(i))
        boxes.append(b)
        if states is not None:
            states.append((ok, t.confidence, t.state))
    return boxes


@pytest.mark.parametrize(
    "sequence, preset, color",
    [
        ("OTB/sequences/Couple", "uavdt", "rgb"),
        ("UAV123_10fps/sequences/wakeboard7", "uav123", "bgr"),
    ],
)
def test_python_boxes_equal_the_cli_boxes(cli, tmp_path, sequence, preset, color):
    seq_dir = require(shared_dir() / "benchmarks" / sequence)
    expected, rows = cli_track(
        cli, seq_dir, preset, tmp_path / "cli.txt", "--confidence", "--state"
    )
    seq = amcf.Sequence(seq_dir)
    states = []
    boxes = python_track(seq, preset, color, states=states)
    got = np.array(boxes)
    got[:, :2] += 1.0  # 0-based (OpenCV) to the CLI's 1-based OTB convention
    assert got.shape == expected.shape == (len(seq), 4)
    mismatched = np.flatnonzero((got != expected).any(axis=1))
    assert mismatched.size == 0, f"first differing frame {mismatched[:1] + 1}"
    # The same states, and ok is False exactly on the lost frames.
    assert [s for _, _, s in states] == [r[5] for r in rows]
    assert [ok for ok, _, _ in states] == [r[5] != "lost" for r in rows]
    # The same boxes and confidences written from Python are the CLI's file, byte for byte.
    amcf.write_results(tmp_path / "py.txt", boxes, [c for _, c, _ in states])
    cli_numbers = "".join(line.rsplit(",", 1)[0] + "\n" for line in
                          (tmp_path / "cli.txt").read_text().splitlines())
    assert (tmp_path / "py.txt").read_text() == cli_numbers
    # And the tracker moved: the test compares real tracking, not copies of the first box.
    assert len({tuple(b) for b in boxes}) > len(boxes) // 2


def test_copied_and_strided_frames_give_the_cli_boxes_too(cli, tmp_path):
    seq_dir = require(shared_dir() / "benchmarks" / "OTB" / "sequences" / "Couple")
    expected, _ = cli_track(cli, seq_dir, "uavdt", tmp_path / "cli.txt")
    seq = amcf.Sequence(seq_dir)

    def framed(i):
        # BGR, inside a larger canvas and flipped twice: a copy with negative channel stride.
        f = seq.frame(i, "bgr")
        canvas = np.zeros((f.shape[0] + 9, f.shape[1] + 13, 3), np.uint8)
        canvas[4 : 4 + f.shape[0], 5 : 5 + f.shape[1]] = f[:, :, ::-1]
        return canvas[4 : 4 + f.shape[0], 5 : 5 + f.shape[1], ::-1]

    got = np.array(python_track(seq, "uavdt", "bgr", framed))
    got[:, :2] += 1.0
    np.testing.assert_array_equal(got, expected)
