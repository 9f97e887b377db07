"""Bad input through the Python API, the cases of docs/reliability.md's checklist that the
other test files do not cover: ground truth with blank lines, NaN rows and bad rows, gray /
RGBA / 16-bit PNG, corrupt and truncated JPEG, tiny frames, odd boxes, folders without images.
Every case either works or raises an exception with a message; none crashes."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

import amcf
from helpers import moving_square


def _sequence(tmp_path, gt_text=None, n=3):
    """A sequence folder of `n` 96x128 PNG frames (BGR on disk), with groundtruth_rect.txt."""
    frames, box = moving_square(n)
    img = tmp_path / "seq" / "img"
    img.mkdir(parents=True)
    for k, f in enumerate(frames):
        assert cv2.imwrite(str(img / f"{k + 1:04d}.png"), f[:, :, ::-1])
    if gt_text is not None:
        (tmp_path / "seq" / "groundtruth_rect.txt").write_text(gt_text)
    return tmp_path / "seq", frames, box


def test_ground_truth_trailing_blank_lines_and_nan_rows(tmp_path):
    seq, _, _ = _sequence(tmp_path, "31,36,20,16\nNaN,NaN,NaN,NaN\nnan nan nan nan\n\n  \n")
    gt = amcf.Sequence(seq).groundtruth
    assert gt.shape == (3, 4)
    assert tuple(gt[0]) == (30.0, 35.0, 20.0, 16.0)
    assert np.isnan(gt[1:]).all()


@pytest.mark.parametrize(
    "text, match",
    [
        ("31,36,20,16\n\n33,36,20,16\n", "groundtruth_rect.txt:2.*blank line"),
        ("31,36,20,16\n33,36,20\n", "groundtruth_rect.txt:2.*3 values"),
        ("31,36,20,16,1\n", "groundtruth_rect.txt:1"),
        ("31,36,x,16\n", "`x` is not a number"),
        ("31,36,inf,16\n", "not a finite number"),
        ("31,,20,16\n", "empty value"),
        ("", "no boxes"),
    ],
)
def test_bad_ground_truth_raises_value_error_naming_file_and_line(tmp_path, text, match):
    seq, _, _ = _sequence(tmp_path, text)
    with pytest.raises(ValueError, match=match):
        amcf.Sequence(seq)


def test_folders_without_images(tmp_path):
    (tmp_path / "empty" / "img").mkdir(parents=True)
    (tmp_path / "empty" / "img" / "notes.txt").write_text("x")
    with pytest.raises((ValueError, FileNotFoundError), match="no .jpg"):
        amcf.Sequence(tmp_path / "empty")
    (tmp_path / "bare").mkdir()
    with pytest.raises((ValueError, FileNotFoundError), match="img"):
        amcf.Sequence(tmp_path / "bare")


def test_gray_rgba_and_16_bit_png_load_as_8_bit(tmp_path):
    rng = np.random.default_rng(1)
    rgb = rng.integers(0, 256, size=(10, 12, 3), dtype=np.uint8)
    gray = rgb[:, :, 0].copy()
    cases = {
        "gray8.png": (gray, gray),
        "gray16.png": (gray.astype(np.uint16) * 257, gray),
        "bgr8.png": (rgb[:, :, ::-1], rgb),
        "bgr16.png": (rgb[:, :, ::-1].astype(np.uint16) * 257, rgb),
        "bgra8.png": (np.dstack([rgb[:, :, ::-1], np.full((10, 12), 77, np.uint8)]), rgb),
    }
    for name, (on_disk, want) in cases.items():
        assert cv2.imwrite(str(tmp_path / name), on_disk)
        got = amcf.load_frame(tmp_path / name)
        assert got.dtype == np.uint8 and got.shape == want.shape, name
        np.testing.assert_array_equal(got, want, err_msg=name)
    # Gray frames (HxW) and the same picture as RGB track alike.
    frames, box = moving_square(4)
    grays = [np.ascontiguousarray(f[:, :, 1]) for f in frames]
    a, b = amcf.Tracker(color="rgb"), amcf.Tracker(color="rgb")
    a.init(grays[0], box)
    b.init(np.dstack([grays[0]] * 3), box)
    for g in grays[1:]:
        assert a.update(g) == b.update(np.dstack([g] * 3))


def test_truncated_and_corrupt_jpeg(tmp_path):
    frames, _ = moving_square(1)
    ok, jpg = cv2.imencode(".jpg", frames[0])
    assert ok
    jpg = jpg.tobytes()
    for name, data in [
        ("half.jpg", jpg[: len(jpg) // 2]),
        ("headers.jpg", jpg[:400]),
        ("empty.jpg", b""),
        ("garbage.jpg", b"\xff\xd8\xff\xe0" + bytes(range(256)) * 8),
    ]:
        p = tmp_path / name
        p.write_bytes(data)
        with pytest.raises(ValueError, match=name):
            amcf.load_frame(p)
    # A truncated frame in a sequence: its frame() raises, the others load.
    seq, _, _ = _sequence(tmp_path, "31,36,20,16\n" * 3)
    (seq / "img" / "0002.png").write_bytes(b"\x89PNG\r\n\x1a\n" + b"\0" * 20)
    s = amcf.Sequence(seq)
    assert s.frame(0).shape == (96, 128, 3)
    with pytest.raises(ValueError, match="0002.png"):
        s.frame(1)


@pytest.mark.parametrize("shape", [(1, 1, 3), (2, 2, 3), (1, 1), (2, 2), (7, 64, 3), (64, 7)])
def test_tiny_frames_raise(shape):
    t = amcf.Tracker()
    with pytest.raises(ValueError, match="too small"):
        t.init(np.zeros(shape, np.uint8), (0, 0, 1, 1))
    assert not t.initialized


@pytest.mark.parametrize(
    "box, match",
    [
        ((float("inf"), 10, 20, 20), "non-finite"),
        ((10, 10, 20, float("-inf")), "non-finite"),
        ((10, 10, 0.4, 20), "smaller than one pixel"),
        ((10, 10, 1e300, 1e300), "more than twice"),
        ((1e300, 10, 20, 20), "outside"),
        ((-1e300, 10, 20, 20), "outside"),
    ],
)
def test_more_bad_boxes(box, match):
    frames, _ = moving_square(1)
    t = amcf.Tracker()
    with pytest.raises(ValueError, match=match):
        t.init(frames[0], box)
    assert not t.initialized


@pytest.mark.parametrize("box", [(-5, -5, 20, 20), (118, 86, 20, 20), (0, 0, 128, 96), (-30, -20, 180, 130)])
def test_boxes_partly_outside_the_frame_track(box):
    frames, _ = moving_square(4)
    t = amcf.Tracker()
    t.init(frames[0], box)
    for f in frames[1:]:
        _, (x, y, w, h) = t.update(f)
        assert all(math.isfinite(v) for v in (x, y, w, h))
        assert w > 0 and h > 0
        assert 0 <= x + w / 2 <= 128 and 0 <= y + h / 2 <= 96
        assert 0.0 <= t.confidence <= 1.0
