"""AMCF visual object tracker: augmented-memory correlation filters (Li et al., IROS 2020).

A Rust implementation with an OpenCV-style API::

    import cv2, amcf

    tracker = amcf.Tracker()                  # or amcf.TrackerAMCF_create() for cv2's contract
    tracker.init(first_frame, (x, y, w, h))   # frames: numpy HxWx3 uint8 BGR (or HxW gray)
    ok, (x, y, w, h) = tracker.update(frame)

Boxes are (x, y, w, h) in pixels with a 0-based top-left corner, as in OpenCV. Benchmark files
use the 1-based OTB convention; read_results, write_results, Sequence and the scoring functions
convert. init and update release the GIL, so several trackers can run in threads.
"""

from __future__ import annotations

from typing import Any, Tuple

from ._amcf import (
    LongTermScore,
    LongTermSequenceScore,
    MultiTracker,
    Score,
    Sequence,
    SequenceScore,
    TargetTrack,
    Tracker,
    __version__,
    dataset_frames,
    dataset_sequences,
    evaluate,
    load_frame,
    read_results,
    score,
    score_all,
    score_sequence,
    stored_run,
    track_run,
    write_results,
)

__all__ = [
    "LongTermScore",
    "LongTermSequenceScore",
    "MultiTracker",
    "Score",
    "Sequence",
    "SequenceScore",
    "TargetTrack",
    "Tracker",
    "TrackerAMCF",
    "TrackerAMCF_create",
    "__version__",
    "dataset_frames",
    "dataset_sequences",
    "evaluate",
    "load_frame",
    "read_results",
    "score",
    "score_all",
    "score_sequence",
    "stored_run",
    "track_run",
    "write_results",
]


class TrackerAMCF:
    """AMCF with the init/update contract of OpenCV's trackers (cv2.TrackerCSRT and friends).

    A drop-in replacement: ``cv2.TrackerCSRT_create()`` becomes ``amcf.TrackerAMCF_create()``.
    Frames are BGR (as cv2.imread and cv2.VideoCapture give) or gray; boxes are integer
    (x, y, w, h) rectangles like cv2.Rect. Keyword arguments go to :class:`Tracker`.
    """

    def __init__(self, preset: str = "uav123", **params: Any) -> None:
        self._tracker = Tracker(preset, "bgr", **params)

    @staticmethod
    def create(preset: str = "uav123", **params: Any) -> "TrackerAMCF":
        """A new tracker, like cv2.TrackerCSRT.create()."""
        return TrackerAMCF(preset, **params)

    def init(self, image: Any, boundingBox: Any) -> None:
        """Starts tracking the object in ``boundingBox`` = (x, y, w, h) on ``image``."""
        self._tracker.init(image, boundingBox)

    def update(self, image: Any) -> Tuple[bool, Tuple[int, int, int, int]]:
        """Tracks into ``image``: returns (ok, (x, y, w, h)) with the box rounded to ints."""
        ok, (x, y, w, h) = self._tracker.update(image)
        return ok, (round(x), round(y), round(w), round(h))

    @property
    def confidence(self) -> float | None:
        """Confidence of the last frame in [0, 1] (see Tracker.confidence)."""
        return self._tracker.confidence

    @property
    def params(self) -> dict[str, Any]:
        """All tracker parameters (see Tracker.params)."""
        return self._tracker.params

    def __repr__(self) -> str:
        return f"amcf.TrackerAMCF(initialized={self._tracker.initialized})"


def TrackerAMCF_create(preset: str = "uav123", **params: Any) -> TrackerAMCF:
    """A new :class:`TrackerAMCF`, named like OpenCV's factories (cv2.TrackerCSRT_create)."""
    return TrackerAMCF(preset, **params)
