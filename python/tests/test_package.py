"""The package as a user meets it: the example script, type stubs and docstrings."""

from __future__ import annotations

import ast
import inspect
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import amcf
from helpers import REPO, moving_square

STUB = Path(amcf.__file__).with_name("_amcf.pyi")


def test_example_tracks_a_video(tmp_path):
    cv2 = pytest.importorskip("cv2", reason="the example needs opencv-python-headless")
    frames, (x0, y0, w, h) = moving_square(15, size=(96, 128), step=(2, 1))
    video = tmp_path / "clip.avi"
    out = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"MJPG"), 10, (128, 96))
    assert out.isOpened()
    for f in frames:
        out.write(np.ascontiguousarray(f[:, :, ::-1]))
    out.release()
    boxes = tmp_path / "boxes.txt"
    r = subprocess.run(
        [sys.executable, str(REPO / "python" / "examples" / "track_video.py"), str(video),
         "--box", f"{x0},{y0},{w},{h}", "--output", str(boxes),
         "--annotated", str(tmp_path / "annotated.avi")],
        capture_output=True, text=True, timeout=300,
    )
    assert r.returncode == 0, r.stderr
    assert "15 frames tracked" in r.stdout
    rows = amcf.read_results(boxes)  # 0-based again
    assert rows.shape == (15, 4)
    # The block moved 28 px right and 14 down; MJPG is lossy, so allow a pixel or two.
    assert abs(rows[-1, 0] - (x0 + 28)) <= 2 and abs(rows[-1, 1] - (y0 + 14)) <= 2
    assert (tmp_path / "annotated.avi").stat().st_size > 0


def _stub_tree():
    tree = ast.parse(STUB.read_text())
    funcs = {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}
    classes = {
        n.name: {m.name for m in n.body if isinstance(m, ast.FunctionDef)}
        for n in tree.body
        if isinstance(n, ast.ClassDef)
    }
    return funcs, classes


def test_stubs_describe_the_compiled_module():
    funcs, classes = _stub_tree()
    runtime = {n for n in dir(amcf._amcf) if not n.startswith("__")}
    assert funcs | set(classes) == runtime
    for name, members in classes.items():
        cls = getattr(amcf._amcf, name)
        public = {m for m in vars(cls) if not m.startswith("_") or m in ("__len__", "__iter__")}
        assert members - {"__init__"} == public, name


def test_stub_parameters_match_the_runtime():
    _, classes = _stub_tree()
    tree = ast.parse(STUB.read_text())
    init = next(
        m for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "Tracker"
        for m in n.body if isinstance(m, ast.FunctionDef) and m.name == "__init__"
    )
    kwonly = [a.arg for a in init.args.kwonlyargs]
    assert kwonly == ["variant", "min_confidence", *amcf.Tracker().params]
    for fname in ("load_frame", "read_results", "write_results", "score", "score_all",
                  "score_sequence", "evaluate", "track_run", "stored_run",
                  "dataset_sequences", "dataset_frames"):
        stub = next(n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == fname)
        names = [a.arg for a in stub.args.args + stub.args.kwonlyargs]
        if stub.args.kwarg:
            names.append(stub.args.kwarg.arg)
        sig = inspect.signature(getattr(amcf, fname))
        assert names == list(sig.parameters), fname


def test_everything_public_is_documented():
    for name in amcf.__all__:
        obj = getattr(amcf, name)
        if name == "__version__":
            assert obj == amcf._amcf.__version__ and obj.count(".") == 2
            continue
        assert obj.__doc__ and len(obj.__doc__) > 20, name
        if inspect.isclass(obj):
            for m, v in vars(obj).items():
                if not m.startswith("_"):
                    assert v.__doc__, f"{name}.{m}"
    assert (Path(amcf.__file__).parent / "py.typed").is_file()
