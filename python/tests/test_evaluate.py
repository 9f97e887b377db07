"""amcf.evaluate and amcf.track_run: the files and the report of `amcf eval`, assembled from
runs made one sequence at a time as the workers of a distributed evaluation make them."""

from __future__ import annotations

import json
import os
import subprocess

import pytest

import amcf
from helpers import moving_square, require, result_files, shared_dir, without_times


@pytest.fixture(scope="module")
def otb():
    return require(shared_dir() / "benchmarks" / "OTB")


def test_evaluate_writes_what_amcf_eval_writes(cli, tmp_path, otb):
    subprocess.run(
        [str(cli), "eval", str(otb), "--preset", "robust", "--sequences", "Couple,Dog1", "-q",
         "--results-dir", str(tmp_path / "cli"), "--json", str(tmp_path / "cli.json")],
        check=True, capture_output=True,
    )
    report = amcf.evaluate(otb, preset="robust", sequences=["Couple", "Dog1"],
                           results_dir=tmp_path / "py", json=tmp_path / "py.json", jobs=2)
    assert result_files(tmp_path / "py" / "AMCF") == result_files(tmp_path / "cli" / "AMCF")
    assert report == json.loads((tmp_path / "py.json").read_text())
    cli_report = json.loads((tmp_path / "cli.json").read_text())
    assert without_times(report) == without_times(cli_report)
    assert report["preset"] == "robust" and [s["name"] for s in report["sequences"]] == [
        "Couple", "Dog1"]


def test_runs_made_one_at_a_time_assemble_into_the_same_report(tmp_path, otb):
    whole = amcf.evaluate(otb, preset="uavdt", limit=2, results_dir=tmp_path / "whole",
                          protocol="vot-lt")
    for seq in ("Couple", "Dog1"):
        frames = amcf.track_run(otb, seq, preset="uavdt", results_dir=tmp_path / "parts")
        assert frames == len(amcf.Sequence(otb / "sequences" / seq))
    # Only the result files are missing, so resume tracks nothing and reports the stored runs.
    stored = (tmp_path / "parts" / "AMCF" / ".runs" / "Couple.json").read_bytes()
    parts = amcf.evaluate(otb, preset="uavdt", limit=2, results_dir=tmp_path / "parts",
                          protocol="vot-lt", resume=True)
    assert (tmp_path / "parts" / "AMCF" / ".runs" / "Couple.json").read_bytes() == stored
    assert without_times(parts) == without_times(whole)
    assert result_files(tmp_path / "parts" / "AMCF") == result_files(tmp_path / "whole" / "AMCF")
    # A run of other parameters is not reused.
    amcf.track_run(otb, "Couple", preset="uavdt", learning_rate_cf=0.01,
                   results_dir=tmp_path / "parts", resume=True)
    assert (tmp_path / "parts" / "AMCF" / ".runs" / "Couple.json").read_bytes() != stored


def test_bad_arguments_are_clear_errors(tmp_path, otb):
    with pytest.raises(ValueError, match='no sequence "Nope"'):
        amcf.evaluate(otb, sequences=["Nope"], results_dir=tmp_path)
    with pytest.raises(ValueError, match="limit"):
        amcf.evaluate(otb, limit=0, results_dir=tmp_path)
    with pytest.raises(ValueError, match="protocol"):
        amcf.evaluate(otb, protocol="nope", results_dir=tmp_path)
    with pytest.raises(TypeError, match=r"track_run\(\) got an unexpected keyword"):
        amcf.track_run(otb, "Couple", no_such_parameter=1, results_dir=tmp_path)
    with pytest.raises(FileNotFoundError):
        amcf.evaluate(tmp_path / "missing", results_dir=tmp_path)


def _got10k(root, n=6):
    """A GOT-10k root with one val sequence (the target hidden in frame 3) and one test
    sequence (only the first box), of moving-square frames."""
    import cv2

    frames, (x, y, w, h) = moving_square(n)
    for split, name in (("val", "GOT-10k_Val_000001"), ("test", "GOT-10k_Test_000001")):
        seq = root / split / name
        seq.mkdir(parents=True)
        for i, f in enumerate(frames):
            cv2.imwrite(str(seq / f"{i + 1:08d}.jpg"), f[:, :, ::-1])
        rows = [f"{x + 1 + 2 * i},{y + 1 + i},{w},{h}" for i in range(n)]
        (seq / "groundtruth.txt").write_text("\n".join(rows if split == "val" else rows[:1]) + "\n")
        (seq / "cover.label").write_text("8\n8\n0\n8\n8\n8\n")
        (seq / "absence.label").write_text("0\n0\n1\n0\n0\n0\n")
        (seq / "cut_by_image.label").write_text("0\n" * n)
        (seq / "meta_info.ini").write_text("[METAINFO]\nresolution: (128, 96)\n")
        (root / split / "list.txt").write_text(name + "\n")
    return root


def test_evaluate_reads_benchmark_layouts_with_their_rules(tmp_path):
    root = _got10k(tmp_path / "GOT-10k")
    with pytest.raises(ValueError, match="GOT-10k splits"):
        amcf.evaluate(root, results_dir=tmp_path / "r")
    assert amcf.dataset_sequences(root / "val") == ["GOT-10k_Val_000001"]
    report = amcf.evaluate(root / "val", results_dir=tmp_path / "r")
    assert report["protocol"] == "got10k"
    got = tmp_path / "r" / "GOT-10k" / "AMCF" / "GOT-10k_Val_000001"
    assert (got / "GOT-10k_Val_000001_001.txt").read_text() == (
        tmp_path / "r" / "AMCF" / "GOT-10k_Val_000001.txt").read_text()
    assert len((got / "GOT-10k_Val_000001_time.txt").read_text().split()) == 6
    # The test split's ground truth is withheld: tracked and written, not scored.
    test = amcf.evaluate(root / "test", results_dir=tmp_path / "r", name="T")
    assert test == {"tracker": "T", "scored": False, "sequences": ["GOT-10k_Test_000001"]}
    assert (tmp_path / "r" / "GOT-10k" / "T" / "GOT-10k_Test_000001"
            / "GOT-10k_Test_000001_001.txt").is_file()


def test_the_got10k_toolkit_reads_the_results(tmp_path):
    """The got10k toolkit (PyPI) scores the files amcf.evaluate writes for a GOT-10k split."""
    try:
        from got10k import experiments
        from got10k.utils.metrics import rect_iou
    except ImportError:
        if os.environ.get("CI") == "true":
            raise
        pytest.skip("the got10k toolkit is not installed (pip install got10k six)")
    import numpy as np

    root = _got10k(tmp_path / "GOT-10k")
    amcf.evaluate(root / "val", results_dir=tmp_path / "r")
    exp = experiments.ExperimentGOT10k(str(root), subset="val", result_dir=str(tmp_path / "r"),
                                       report_dir=str(tmp_path / "reports"))
    perf = exp.report(["AMCF"])["AMCF"]["seq_wise"]["GOT-10k_Val_000001"]
    assert perf["length"] == 5
    boxes = np.loadtxt(tmp_path / "r" / "AMCF" / "GOT-10k_Val_000001.txt", delimiter=",")
    anno = np.loadtxt(root / "val" / "GOT-10k_Val_000001" / "groundtruth.txt", delimiter=",")
    visible = np.array([8, 8, 0, 8, 8, 8])[1:] > 0
    ious = rect_iou(boxes[1:], anno[1:], bound=(128, 96))[visible]
    assert perf["ao"] == pytest.approx(float(np.mean(ious)), abs=1e-12)
    assert perf["ao"] > 0.5

