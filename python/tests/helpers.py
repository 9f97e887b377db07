"""Helpers of the tests: synthetic frames, the shared benchmark data, the repository root."""

from __future__ import annotations

import contextlib
import os
import socket
import subprocess
import sys
import time
from pathlib import Path
from typing import Iterator, List, Tuple

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
IN_CI = os.environ.get("CI", "").lower() == "true"


def shared_dir() -> Path:
    """$AMCF_SHARED, else ../shared beside the repository."""
    env = os.environ.get("AMCF_SHARED")
    return Path(env) if env else REPO.parent / "shared"


def require(path: Path) -> Path:
    """`path` if it exists; otherwise skip the test, or fail it under CI=true."""
    if not path.exists():
        msg = f"shared data missing: {path} (set AMCF_SHARED to the shared/ folder)"
        if IN_CI:
            pytest.fail(msg)
        pytest.skip(msg)
    return path


def moving_square(
    n: int, size: Tuple[int, int] = (96, 128), step: Tuple[int, int] = (2, 1), seed: int = 3
) -> Tuple[List[np.ndarray], Tuple[int, int, int, int]]:
    """`n` textured RGB frames with a bright 20x16 patterned block moving by `step` (dx, dy)
    per frame, and the block's initial box."""
    h, w = size
    rng = np.random.default_rng(seed)
    background = rng.integers(20, 90, size=(h, w, 3), dtype=np.uint8)
    target = rng.integers(150, 255, size=(16, 20, 3), dtype=np.uint8)
    target[:, :, 2] = 60  # a colour the background lacks
    x0, y0 = 30, 35
    frames = []
    for i in range(n):
        f = background.copy()
        x, y = x0 + step[0] * i, y0 + step[1] * i
        f[y : y + 16, x : x + 20] = target
        frames.append(f)
    return frames, (x0, y0, 20, 16)


TIMES = ("fps", "fps_end_to_end", "frame_time", "jobs")


def without_times(report):
    """An `amcf eval` report without what depends on the machine's speed and the job count."""
    if isinstance(report, dict):
        return {k: without_times(v) for k, v in report.items() if k not in TIMES}
    if isinstance(report, list):
        return [without_times(v) for v in report]
    return report


def result_files(folder: Path):
    """The files of a results folder (not its stored runs), by name."""
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.is_file()}


@contextlib.contextmanager
def http_server(root: Path) -> Iterator[str]:
    """`python -m http.server` serving `root` on 127.0.0.1; yields its URL."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    proc = subprocess.Popen(
        [sys.executable, "-m", "http.server", str(port), "--bind", "127.0.0.1",
         "--directory", str(root)],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )
    try:
        for _ in range(100):
            with socket.socket() as s:
                if s.connect_ex(("127.0.0.1", port)) == 0:
                    break
            time.sleep(0.05)
        yield f"http://127.0.0.1:{port}/"
    finally:
        proc.terminate()
        proc.wait()
