"""amcf.distributed on a real Ray cluster (two nodes on 127.0.0.1; .ci/run starts them with
python/tests/ray_cluster.sh): the results and reports of a local `amcf eval`, resumed runs
skipped, nothing lost when a worker is killed in the middle of a run, and a dataset behind a URL
(HTTP on 127.0.0.1, through fsspec) fetched by the workers themselves."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time

import pytest

import amcf
import amcf.distributed
from helpers import IN_CI, http_server, require, result_files, shared_dir, without_times

ADDRESS = os.environ.get("AMCF_RAY_ADDRESS")
pytestmark = pytest.mark.skipif(
    not ADDRESS,
    reason="needs a Ray cluster: run under python/tests/ray_cluster.sh (sets AMCF_RAY_ADDRESS)",
)
PRESETS = ("uavdt", "robust")


@pytest.fixture(scope="module")
def ray_cluster():
    ray = pytest.importorskip("ray") if not IN_CI else __import__("ray")
    ray.init(address=ADDRESS, log_to_driver=False, logging_level="ERROR")
    assert len([n for n in ray.nodes() if n["Alive"]]) >= 1
    yield ray
    ray.shutdown()


@pytest.fixture(scope="module")
def otb():
    return require(shared_dir() / "benchmarks" / "OTB")


@pytest.fixture(scope="module")
def local(cli, otb, tmp_path_factory):
    """`amcf eval` of each preset, run locally."""
    out = tmp_path_factory.mktemp("local")
    for preset in PRESETS:
        name = amcf.distributed.Config(preset).name()
        subprocess.run(
            [str(cli), "eval", str(otb), "--preset", preset, "--name", name, "-q",
             "--results-dir", str(out), "--json", str(out / f"{name}.json")],
            check=True, capture_output=True,
        )
    return out


def test_a_cluster_run_equals_local_amcf_eval_and_resumes(ray_cluster, otb, local, tmp_path):
    configs = amcf.distributed.configurations(PRESETS)
    reports = amcf.distributed.evaluate(otb, configs, results_dir=tmp_path / "res",
                                        json_dir=tmp_path / "json", progress=False)
    assert sorted(reports) == ["AMCF_robust", "AMCF_uavdt"]
    for name, report in reports.items():
        assert result_files(tmp_path / "res" / name) == result_files(local / name), name
        want = json.loads((local / f"{name}.json").read_text())
        assert without_times(report) == without_times(want), name
        assert json.loads((tmp_path / "json" / f"{name}.json").read_text()) == report
    # Every task is found on disk: nothing runs again, the stored runs are untouched.
    runs = tmp_path / "res" / "AMCF_uavdt" / ".runs"
    stamps = {p.name: p.stat().st_mtime_ns for p in runs.iterdir()}
    again = amcf.distributed.evaluate(otb, configs, results_dir=tmp_path / "res",
                                      progress=False, pid_dir=tmp_path)
    assert not list(tmp_path.glob("*.pid")), "a finished task ran again"
    assert {p.name: p.stat().st_mtime_ns for p in runs.iterdir()} == stamps
    assert again == reports


def test_a_killed_worker_loses_nothing(ray_cluster, otb, local, tmp_path):
    pids = tmp_path / "pids"
    pids.mkdir()
    killed = []

    def kill_the_first_worker():
        # Dog1's 1350 frames take seconds: the first task seen is still running when killed.
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and not killed:
            for p in sorted(pids.glob("*.pid")):
                if "Dog1" in p.read_text():
                    pid = int(p.stem)
                    os.kill(pid, signal.SIGKILL)
                    killed.append((pid, p.read_text().strip()))
                    break
            time.sleep(0.05)

    killer = threading.Thread(target=kill_the_first_worker)
    killer.start()
    configs = amcf.distributed.configurations(["uavdt"])
    reports = amcf.distributed.evaluate(otb, configs, results_dir=tmp_path / "res",
                                        prefix="AMCF_uavdt", progress=False, pid_dir=pids)
    killer.join()
    assert killed, "no worker was killed"
    assert result_files(tmp_path / "res" / "AMCF_uavdt") == result_files(local / "AMCF_uavdt")
    want = json.loads((local / "AMCF_uavdt.json").read_text())
    assert without_times(reports["AMCF_uavdt"]) == without_times(want)


def test_the_command_line_sweeps_parameters(ray_cluster, otb, tmp_path):
    r = subprocess.run(
        [sys.executable, "-m", "amcf.distributed", "eval", str(otb), "--address", ADDRESS,
         "--preset", "uavdt", "--param", "learning_rate_cf=0.01,0.02", "--sequences", "Couple",
         "--results-dir", str(tmp_path / "res"), "--json-dir", str(tmp_path / "json"), "-q"],
        capture_output=True, text=True, timeout=600,
    )
    assert r.returncode == 0, r.stderr
    names = ["AMCF_uavdt_learning_rate_cf=0.01", "AMCF_uavdt_learning_rate_cf=0.02"]
    assert sorted(p.stem for p in (tmp_path / "json").iterdir()) == names
    for name in names:
        assert (tmp_path / "res" / name / "Couple.txt").is_file()
        assert name in r.stdout and "1 sequences" in r.stdout
    one = amcf.evaluate(otb, preset="uavdt", learning_rate_cf=0.01, sequences=["Couple"],
                        results_dir=tmp_path / "local")
    got = json.loads((tmp_path / "json" / f"{names[0]}.json").read_text())
    assert without_times(got)["sequences"] == without_times(one)["sequences"]


def test_a_dataset_behind_a_url_is_fetched_by_the_workers(ray_cluster, otb, local, tmp_path):
    """The workers mirror the dataset served over HTTP and fetch the frames they track; the
    driver stores the runs they return. The files equal local `amcf eval`'s."""
    with http_server(otb) as url:
        reports = amcf.distributed.evaluate(
            url, [amcf.distributed.Config("uavdt")], prefix="AMCF_uavdt",
            results_dir=tmp_path / "res", cache_dir=tmp_path / "cache", progress=False)
        assert result_files(tmp_path / "res" / "AMCF_uavdt") == result_files(local / "AMCF_uavdt")
        want = json.loads((local / "AMCF_uavdt.json").read_text())
        assert without_times(reports["AMCF_uavdt"]) == without_times(want)
        mirrors = list((tmp_path / "cache" / "datasets").iterdir())
        mirror = next(m for m in mirrors if m.is_dir())
        frames = list((mirror / "sequences" / "Dog1" / "img").iterdir())
        assert frames and all(f.stat().st_size > 0 for f in frames)
        # Resumed: every run is on the driver's disk, no task runs.
        again = amcf.distributed.evaluate(
            url, [amcf.distributed.Config("uavdt")], prefix="AMCF_uavdt",
            results_dir=tmp_path / "res", cache_dir=tmp_path / "cache", progress=False,
            pid_dir=tmp_path)
        assert not list(tmp_path.glob("*.pid"))
        assert again == reports
