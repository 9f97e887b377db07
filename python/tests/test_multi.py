"""amcf.MultiTracker: several targets in one video give the boxes of separate trackers."""

from __future__ import annotations

import numpy as np
import pytest

import amcf
from helpers import moving_square, require, shared_dir


def separate(seq, boxes, preset, starts):
    """Per target: the boxes of a Tracker of its own, started at frame `starts[k]`."""
    out = []
    for box, start in zip(boxes, starts):
        t = amcf.Tracker(preset=preset, color="rgb")
        t.init(seq.frame(start, "rgb"), box)
        out.append([t.update(seq.frame(i, "rgb")) for i in range(start + 1, len(seq))])
    return out


@pytest.mark.parametrize("threads", [1, 2])
def test_targets_on_a_real_video_equal_separate_trackers(threads):
    seq = amcf.Sequence(require(shared_dir() / "benchmarks" / "OTB" / "sequences" / "Couple"))
    gt = seq.groundtruth[0]
    # The couple, a patch of background beside them, and the couple again from frame 20.
    boxes = [tuple(gt), (10.0, 20.0, 40.0, 30.0), tuple(seq.groundtruth[20])]
    starts = [0, 0, 20]
    want = separate(seq, boxes, "robust", starts)
    multi = amcf.MultiTracker(preset="robust", color="rgb", threads=threads)
    ids = [multi.add(seq.frame(0, "rgb"), boxes[0]), multi.add(seq.frame(0, "rgb"), boxes[1])]
    got = {k: [] for k in range(3)}
    for i in range(1, len(seq)):
        frame = seq.frame(i, "rgb")
        for t in multi.update(frame):
            k = ids.index(t.id)
            tid, ok, bbox = t
            assert (tid, ok, bbox) == (t.id, t.ok, t.bbox)
            assert t.state in ("tracking", "uncertain", "lost") and 0.0 <= t.confidence <= 1.0
            got[k].append((t.ok, t.bbox))
        if i == 20:
            ids.append(multi.add(frame, boxes[2]))
    assert ids == [1, 2, 3] and len(multi) == 3 and multi.ids == ids
    for k in range(3):
        assert got[k] == want[k], f"target {k}"
    assert multi.bbox(ids[0]) == want[0][-1][1]


def test_ids_removal_and_errors():
    frames, box = moving_square(4)
    multi = amcf.MultiTracker(color="rgb", threads=2)
    assert multi.update(frames[0]) == [] and len(multi) == 0
    a = multi.add(frames[0], box)
    b = multi.add(frames[0], (5, 5, 20, 20))
    assert multi.remove(b) and not multi.remove(b) and multi.bbox(b) is None
    c = multi.add(frames[0], (5, 5, 20, 20))
    assert (a, c) == (1, 3)
    tracks = multi.update(frames[1])
    assert [t.id for t in tracks] == [1, 3]
    assert "MultiTracker" in repr(multi) and "TargetTrack(id=1" in repr(tracks[0])
    with pytest.raises(ValueError, match="no target 9"):
        multi.reinit(9, frames[1], box)
    with pytest.raises(ValueError, match="frame size changed"):
        multi.update(np.zeros((50, 60, 3), np.uint8))
    with pytest.raises(ValueError, match="invalid box"):
        multi.add(frames[1], (1000, 1000, 10, 10))
    with pytest.raises(TypeError, match=r"MultiTracker\(\) got an unexpected keyword"):
        amcf.MultiTracker(no_such_parameter=1)
    with pytest.raises(ValueError):
        amcf.MultiTracker(preset="nope")
    # A correction restarts the target where it is told.
    multi.reinit(a, frames[1], (30, 30, 20, 16))
    assert multi.bbox(a) == (30.0, 30.0, 20.0, 16.0)
    after = multi.update(frames[2])
    assert [t.id for t in after] == [1, 3]
