"""amcf.evaluate and amcf.track_run: the files and the report of `amcf eval`, assembled from
runs made one sequence at a time as the workers of a distributed evaluation make them."""

from __future__ import annotations

import json
import subprocess

import pytest

import amcf
from helpers import require, result_files, shared_dir, without_times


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
