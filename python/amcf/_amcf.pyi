"""Type stubs of the compiled module amcf._amcf (re-exported by the amcf package)."""

from __future__ import annotations

import os
import pathlib
from typing import Any, Dict, Iterable, Iterator, List, Optional, Sequence as _Seq, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

_Path = Union[str, "os.PathLike[str]"]
_Box = Union[Tuple[float, float, float, float], _Seq[float], npt.ArrayLike]
_Boxes = Union[Iterable[_Box], npt.ArrayLike]
_Frame = npt.NDArray[np.uint8]

class Tracker:
    """The AMCF tracker (augmented-memory correlation filter, Li et al., IROS 2020).

    preset: "uav123" or "uavdt", the reference code's two parameter sets (the command line's
    default is "uavdt"), or "robust" (AMCF with re-detection after a loss, motion prediction and
    a larger search area; README "The robust preset"). color: channel order of 3-channel frames, "bgr" (OpenCV) or "rgb"; gray
    HxW frames need no order. variant: a module combination of the paper's Table I ("full",
    "baseline", "baseline+cw", "baseline+cc+am", "baseline+cw+cc"). min_confidence: update()
    also reports ok=False when the confidence is below it (0: only lost frames are not ok). params:
    any field of `Tracker.params`, e.g. learning_rate_cf=0.01, overriding the preset.

    Boxes are (x, y, w, h) floats in pixels with a 0-based top-left corner, as in OpenCV.
    init and update release the GIL: one tracker per thread tracks several targets at once.
    """

    def __init__(
        self,
        preset: str = "uav123",
        color: str = "bgr",
        *,
        variant: str = "full",
        min_confidence: float = 0.0,
        learning_rate_cf: float = ...,
        weight_lr: float = ...,
        learning_rate_pwp: float = ...,
        lambda1: float = ...,
        lambda2: float = ...,
        lambda3: float = ...,
        output_sigma_factor: float = ...,
        gaussian_var_view: float = ...,
        gaussian_peak_view: float = ...,
        gaussian_var_first: float = ...,
        gaussian_peak_first: float = ...,
        max_num_view: int = ...,
        view_threshold: float = ...,
        hash_percent: float = ...,
        merge_factor: float = ...,
        num_scales: int = ...,
        scale_step: float = ...,
        scale_sigma_factor: float = ...,
        learning_rate_scale: float = ...,
        lambda_scale: float = ...,
        scale_model_max_area: float = ...,
        use_channel_weights: bool = ...,
        use_context: bool = ...,
        use_memory: bool = ...,
        memory_numerator: str = ...,
        report_updated_size: bool = ...,
        keep_centre_in_frame: bool = ...,
        lost_below: float = ...,
        uncertain_below: float = ...,
        memory_min_confidence: float = ...,
        update_min_confidence: float = ...,
        search_padding: float = ...,
        motion_smoothing: float = ...,
        motion_max_step: float = ...,
        redetect: bool = ...,
        redetect_below: float = ...,
        reacquire_above: float = ...,
        redetect_margin: float = ...,
        redetect_refine: int = ...,
        redetect_verify: float = ...,
        confidence_mean_rate: float = ...,
        redetect_growth: float = ...,
        redetect_budget: int = ...,
        redetect_step: float = ...,
        support_iterations: int = ...,
        support_penalty: float = ...,
        support_margin: float = ...,
    ) -> None: ...
    def init(self, frame: _Frame, bbox: _Box) -> None:
        """Starts tracking the object in `bbox` = (x, y, w, h) on `frame`; calling it again
        restarts. Raises ValueError for a box outside the frame or a frame too small (the
        tracker is then left uninitialised)."""
    def update(self, frame: _Frame) -> Tuple[bool, Tuple[float, float, float, float]]:
        """Tracks the object into `frame`: returns (ok, (x, y, w, h)). ok is False when the
        state is "lost" or the confidence is below min_confidence. Raises ValueError before init() or when the frame
        size differs from init's."""
    @property
    def confidence(self) -> Optional[float]:
        """Confidence of the last frame in [0, 1] (1.0 right after init, None before it): the
        peak of the merged response; correctly tracked frames have a median of about 0.4,
        frames without the target about 0.2 (docs/reliability.md)."""
    @property
    def state(self) -> Optional[str]:
        """The tracker's verdict on the last box: "tracking", "uncertain" or "lost"
        ("tracking" right after init, None before it); thresholds `lost_below` and
        `uncertain_below`."""
    @property
    def bbox(self) -> Optional[Tuple[float, float, float, float]]:
        """The current box (x, y, w, h): after init the tracker's initial box, then the last
        update's; None before init."""
    @property
    def params(self) -> Dict[str, Any]:
        """All tracker parameters as a dict; `Tracker(**t.params)` builds the same tracker."""
    @property
    def color(self) -> str:
        """Channel order of 3-channel frames: "bgr" or "rgb"."""
    @property
    def min_confidence(self) -> float:
        """update() reports ok=False below this confidence."""
    @property
    def initialized(self) -> bool:
        """Whether init() has succeeded."""

class TargetTrack:
    """One target's result of a frame: id, ok, bbox (x, y, w, h), confidence and state. It
    unpacks as ``id, ok, bbox = t`` like the tuple of ``Tracker.update`` with the id in front."""

    @property
    def id(self) -> int: ...
    @property
    def ok(self) -> bool: ...
    @property
    def bbox(self) -> Tuple[float, float, float, float]: ...
    @property
    def confidence(self) -> float: ...
    @property
    def state(self) -> str: ...
    def __iter__(self) -> Iterator[Any]: ...

class MultiTracker:
    """Several targets in one video, each followed by its own AMCF tracker.

    preset, color, variant, min_confidence and params are those of ``Tracker`` and apply to
    every target. threads: 0 uses one thread per core, 1 tracks in the calling thread, n > 1 a
    pool of n threads. The boxes do not depend on it: each target's are those of a ``Tracker``
    of its own.
    """

    def __init__(
        self,
        preset: str = "uav123",
        color: str = "bgr",
        *,
        threads: int = 0,
        variant: str = "full",
        min_confidence: float = 0.0,
        **params: Any,
    ) -> None: ...
    def add(self, frame: _Frame, bbox: _Box) -> int:
        """Adds a target with ``bbox`` on ``frame`` and returns its id (ids count up from 1 and
        are never reused)."""
    def reinit(self, id: int, frame: _Frame, bbox: _Box) -> None:
        """Starts target ``id`` again from ``bbox`` on ``frame``; ValueError for an unknown id."""
    def remove(self, id: int) -> bool:
        """Removes target ``id``; whether it was there."""
    def update(self, frame: _Frame) -> List[TargetTrack]:
        """Tracks every target into ``frame``: one TargetTrack per target, in the order they
        were added."""
    def bbox(self, id: int) -> Optional[Tuple[float, float, float, float]]:
        """Target ``id``'s current box, or None for an unknown id."""
    @property
    def ids(self) -> List[int]: ...
    @property
    def color(self) -> str: ...
    def __len__(self) -> int: ...

class SequenceScore:
    """Scores of one sequence: precision and success curves and their headline figures.

    precision_curve[t] is the fraction of frames with centre error <= t px (t = 0..50);
    success_curve[k] the fraction with overlap > k/20 (k = 0..20); precision_20 is
    precision_curve[20], auc the mean of success_curve, success_50 success_curve[10].
    centre_error and iou are per frame (-1 where the ground truth is invalid, NaN where
    undefined).
    """

    @property
    def name(self) -> str:
        """Sequence name."""
    @property
    def frames(self) -> int:
        """Frames scored."""
    @property
    def precision_20(self) -> float:
        """Precision at 20 pixels."""
    @property
    def auc(self) -> float:
        """Success score: the mean of the 21 success values ("AUC")."""
    @property
    def success_50(self) -> float:
        """Success rate at overlap 0.5."""
    @property
    def precision_curve(self) -> npt.NDArray[np.float64]:
        """Precision at 0, 1, ..., 50 pixels (51 values)."""
    @property
    def success_curve(self) -> npt.NDArray[np.float64]:
        """Success at overlap 0, 0.05, ..., 1 (21 values)."""
    @property
    def centre_error(self) -> npt.NDArray[np.float64]:
        """Centre error of each frame in pixels."""
    @property
    def iou(self) -> npt.NDArray[np.float64]:
        """Overlap (IoU) of each frame."""

class Score:
    """One tracker's scores on a set of sequences: per sequence, and the benchmark figures (the
    mean curves over the sequences, as the MATLAB toolkits and the `amcf score` command
    compute)."""

    @property
    def name(self) -> str:
        """Tracker name (the result folder's name)."""
    @property
    def protocol(self) -> str:
        """"otb-matlab" or "got10k"."""
    @property
    def sequences(self) -> List[SequenceScore]:
        """Per-sequence scores, in natural order of the names."""
    @property
    def precision_20(self) -> float:
        """Precision score: the mean precision curve at 20 pixels."""
    @property
    def auc(self) -> float:
        """Success score ("AUC"): the mean of the 21 mean success values."""
    @property
    def success_50(self) -> float:
        """Mean success rate at overlap 0.5."""
    @property
    def precision_curve(self) -> npt.NDArray[np.float64]:
        """Mean precision curve (51 values, 0..50 px)."""
    @property
    def success_curve(self) -> npt.NDArray[np.float64]:
        """Mean success curve (21 values, overlap 0..1)."""
    @property
    def attributes(self) -> Optional[Dict[str, Dict[str, Any]]]:
        """With attributes=...: {code: {"name", "sequences", "ranked_by_toolkit",
        "precision_20", "auc", "success_50"}} for the 12 UAV123 attributes (figures None where
        the tracker has none of the attribute's sequences; subsets of fewer than 2 sequences
        are not ranked by the UAV123 toolkit); else None."""

class LongTermSequenceScore:
    """The VOT long-term measures of one sequence (see LongTermScore), at the tracker's
    thresholds."""

    @property
    def name(self) -> str:
        """Sequence name."""
    @property
    def frames(self) -> int:
        """Result rows (frame 1, which the measures leave out, included)."""
    @property
    def precision(self) -> float:
        """Tracking precision at the sequence's threshold of maximum F."""
    @property
    def recall(self) -> float:
        """Tracking recall there."""
    @property
    def f(self) -> float:
        """The maximum of F over the thresholds."""
    @property
    def threshold(self) -> float:
        """The threshold of maximum F (inf or -inf possible)."""
    @property
    def confidence(self) -> str:
        """Where the confidences came from: "column", "file" or "constant" (none: 1
        everywhere)."""
    @property
    def precision_curve(self) -> npt.NDArray[np.float64]:
        """Tracking precision at each of the tracker's thresholds."""
    @property
    def recall_curve(self) -> npt.NDArray[np.float64]:
        """Tracking recall at each threshold."""
    @property
    def f_curve(self) -> npt.NDArray[np.float64]:
        """F at each threshold."""

class LongTermScore:
    """One tracker's VOT long-term measures (Lukezic et al., "Now you see me", 2020), as
    `amcf score --protocol vot-lt` computes them: tracking precision (mean overlap over the
    frames whose confidence reaches a threshold, a confident box where the target is absent
    counting 0), tracking recall (the same overlaps over the frames with the target) and F, at
    up to 100 thresholds taken from all the tracker's confidences (+inf first, -inf last);
    per-sequence curves averaged with equal weight, F of the mean curves, and precision,
    recall and threshold at its maximum. Frame 1 is left out."""

    @property
    def name(self) -> str:
        """Tracker name (the result folder's name)."""
    @property
    def protocol(self) -> str:
        """"vot-lt"."""
    @property
    def sequences(self) -> List[LongTermSequenceScore]:
        """Per-sequence figures, in natural order of the names."""
    @property
    def precision(self) -> float:
        """Tracking precision at the threshold of maximum F of the mean curves."""
    @property
    def recall(self) -> float:
        """Tracking recall there."""
    @property
    def f(self) -> float:
        """The F-score: the maximum of F of the mean curves."""
    @property
    def threshold(self) -> float:
        """The threshold of maximum F (inf or -inf possible)."""
    @property
    def thresholds(self) -> npt.NDArray[np.float64]:
        """The thresholds, decreasing, +inf first and -inf last."""
    @property
    def precision_curve(self) -> npt.NDArray[np.float64]:
        """Mean tracking precision at each threshold."""
    @property
    def recall_curve(self) -> npt.NDArray[np.float64]:
        """Mean tracking recall at each threshold."""
    @property
    def f_curve(self) -> npt.NDArray[np.float64]:
        """F of the mean curves at each threshold."""
    @property
    def attributes(self) -> Optional[Dict[str, Dict[str, Any]]]:
        """With attributes=...: {code: {"name", "sequences", "ranked_by_toolkit",
        "precision", "recall", "f"}} for the 12 UAV123 attributes (figures None where the
        tracker has none of the attribute's sequences; thresholds from the subset's own
        confidences); else None."""

class Sequence:
    """A sequence folder: `img/` frames (natural order, as the command line lists them) and the
    optional `groundtruth_rect.txt`."""

    def __init__(self, path: _Path) -> None: ...
    @property
    def name(self) -> str:
        """Folder name."""
    @property
    def path(self) -> pathlib.Path:
        """The sequence folder."""
    @property
    def frames(self) -> List[pathlib.Path]:
        """Frame files in tracking order."""
    @property
    def groundtruth(self) -> Optional[npt.NDArray[np.float64]]:
        """Ground truth as an (N, 4) float64 array of 0-based boxes, or None without a file."""
    def __len__(self) -> int: ...
    def frame(self, index: int, color: str = "rgb") -> _Frame:
        """Frame `index` (negative counts from the end) decoded as `amcf.load_frame` does."""
    def score(self, boxes: _Boxes, *, protocol: str = "otb-matlab") -> SequenceScore:
        """Scores 0-based `boxes` (one per frame, as Tracker.update returns them; row 0 is the
        initial box) against this sequence's ground truth file."""

def load_frame(path: _Path, color: str = "rgb") -> _Frame:
    """Decodes a JPEG or PNG file exactly as the `amcf` command line does (libjpeg-turbo's
    decoder for JPEG): an HxWx3 uint8 array in `color` order ("rgb" or "bgr"), or HxW for gray
    images."""

def read_results(path: _Path) -> npt.NDArray[np.float64]:
    """Reads a result or ground-truth file (`x,y,w,h` lines, 1-based; a 5th confidence column
    is dropped) as an (N, 4) float64 array of 0-based boxes. NaN marks an absent target."""

def write_results(
    path: _Path, boxes: _Boxes, confidence: Optional[_Seq[float]] = None
) -> None:
    """Writes 0-based boxes as a result file of 1-based `x,y,w,h` lines, exactly as
    `amcf track -o` does (with `confidence`, one value per box, as a 5th column)."""

_Attributes = Union[None, bool, _Path]

def score(
    annotations: _Path,
    results: _Path,
    *,
    protocol: str = "otb-matlab",
    sequences: Optional[List[str]] = None,
    attributes: _Attributes = None,
) -> Union[Score, LongTermScore]:
    """Scores one tracker's result folder (`<seq>.txt` files) against annotations, like
    `amcf score ANNOTATIONS RESULTS`.

    annotations: a benchmark root, an anno/ folder of `<seq>.txt` files, a folder of sequence
    folders or one sequence folder. Every annotated sequence with a result file is scored, or
    exactly `sequences` when given. protocol: "otb-matlab" (the papers' toolkits) or "got10k",
    giving a Score, or "vot-lt" (the VOT long-term measures), giving a LongTermScore.
    attributes: True for the per-attribute figures of the UAV123 attribute files
    (anno/att/<seq>.txt of the benchmark, or one beside the annotations), or their folder."""

def score_all(
    annotations: _Path,
    results: _Path,
    *,
    protocol: str = "otb-matlab",
    attributes: _Attributes = None,
) -> Dict[str, Union[Score, LongTermScore]]:
    """Scores every tracker folder under `results` (or `results` itself when it holds
    `<seq>.txt` files), like `amcf score ANNOTATIONS RESULTS`: a dict from tracker name to
    Score (or LongTermScore with protocol="vot-lt"), in natural order. Folders with no result
    for an annotated sequence are left out. attributes: as for score()."""

def dataset_sequences(
    dataset: _Path, *, sequences: _Seq[str] = (), limit: Optional[int] = None
) -> List[str]:
    """The names of the sequences evaluate() would track in `dataset` (those with frames,
    natural order), selected by `sequences` and `limit` as it selects them."""

def dataset_frames(dataset: _Path, sequence: str) -> List[pathlib.Path]:
    """The frame files of `sequence` in `dataset`, in the order they are tracked (what a worker
    of a distributed evaluation fetches from an object store before tracking it)."""

def evaluate(
    dataset: _Path,
    *,
    preset: str = "uav123",
    variant: str = "full",
    name: str = "AMCF",
    results_dir: _Path = "amcf-results",
    protocol: Optional[str] = None,
    compare: _Seq[str] = (),
    jobs: int = 1,
    sequences: _Seq[str] = (),
    limit: Optional[int] = None,
    resume: bool = False,
    json: Optional[_Path] = None,
    attributes: _Attributes = None,
    **params: Any,
) -> Dict[str, Any]:
    """Tracks and scores the sequences of `dataset` as `amcf eval` does and returns its JSON
    report as a dict: results in `results_dir/name/<seq>.txt` (with `<seq>_confidence.value`,
    the stored runs in `.runs/` and `fps_len.json`), the report also written to `json` if given.

    preset, variant and params choose the tracker as for Tracker; protocol is "otb-matlab",
    "got10k", "lasot" or "vot-lt" (default: the benchmark toolkit's rules for a GOT-10k or
    LaSOT layout, else "otb-matlab"); compare names trackers of the benchmark's results/ (or
    folders); sequences and limit select (all, in natural order, by default); jobs tracks that
    many sequences at once; resume reuses the stored runs made with the same parameters (a
    resumed or a distributed evaluation reports exactly what one uninterrupted run would);
    attributes as for score(). A split whose ground truth is withheld (GOT-10k or TrackingNet
    test) is tracked and written, and the dict is {"tracker": name, "scored": False,
    "sequences": [...]}. The GIL is released while it runs."""

def track_run(
    dataset: _Path,
    sequence: str,
    *,
    preset: str = "uav123",
    variant: str = "full",
    name: str = "AMCF",
    results_dir: _Path = "amcf-results",
    resume: bool = False,
    **params: Any,
) -> int:
    """Tracks one sequence of `dataset` as evaluate() does and stores its run in
    `results_dir/name/.runs/<sequence>.json` (the task of a worker of a distributed evaluation;
    evaluate(..., resume=True) then gathers the runs). With resume, a stored run made with the
    same parameters is kept. Returns the number of frames. The GIL is released while it runs."""

def stored_run(
    sequence: str,
    *,
    preset: str = "uav123",
    variant: str = "full",
    name: str = "AMCF",
    results_dir: _Path = "amcf-results",
    **params: Any,
) -> Optional[int]:
    """The frames of the run of `sequence` stored by track_run() or evaluate() with these
    parameters, or None when there is none (a distributed evaluation skips such tasks)."""

def score_sequence(
    boxes: _Boxes,
    groundtruth: _Boxes,
    *,
    protocol: str = "otb-matlab",
    name: str = "",
) -> SequenceScore:
    """Scores 0-based boxes against 0-based ground truth of the same length (one sequence),
    with the command line's metrics. Both are converted to the 1-based convention first (the
    MATLAB protocol treats ground truth with x <= 0 or y <= 0 there as invalid)."""

def _frame_is_borrowed(frame: _Frame, color: str = "bgr") -> bool:
    """Whether a frame is read in place (True) or copied (False) by a tracker with this
    `color`."""
