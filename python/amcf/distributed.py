"""Evaluations on a Ray cluster: every (sequence, configuration) is one Ray task.

Each task calls :func:`amcf.track_run` on a worker: the Rust tracker reads the frames where they
are and stores the run under the results folder. The dataset is either a path every node sees (a
shared file system; the results folder must be one too) or a URL that fsspec opens (``s3://``,
``gs://``, ``http://``...: :mod:`amcf.remote`): then each node keeps a local skeleton of the
dataset, fetches from the store the frames of the sequences it tracks, and returns each run's
record (a few kilobytes) to the driver, which stores it; the results folder is the driver's. No
frame goes through the driver. When every task is done the driver gathers the stored runs with
:func:`amcf.evaluate` (``resume=True``), which tracks nothing and writes what ``amcf eval``
writes: ``<results>/<name>/<seq>.txt``, ``<seq>_confidence.value``, ``fps_len.json`` and the
JSON report. The boxes are byte-identical to a local ``amcf eval``.

Tasks already done are found on disk and skipped, so an interrupted run resumes; a task whose
worker dies is retried by Ray (``--retries``), and a stored run is written atomically, so a
killed worker loses nothing.

Command line::

    python -m amcf.distributed eval DATASET_OR_URL --address 127.0.0.1:6379 --preset uav123 \\
        --preset robust [--variant full]... [--param learning_rate_cf=0.01,0.02]... \\
        [--results-dir DIR] [--json-dir DIR] [--protocol P] [--sequences a,b] [--limit N]
        [--cache-dir DIR]
"""

from __future__ import annotations

import argparse
import itertools
import os
import shutil
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, Iterable, List, Optional, Sequence

import amcf
from amcf.remote import Mirror, is_url


@dataclass(frozen=True)
class Config:
    """One tracker configuration: a preset, a Table I variant and parameter overrides."""

    preset: str
    variant: str = "full"
    params: Dict[str, Any] = field(default_factory=dict)

    def name(self, prefix: str = "AMCF", alone: bool = False) -> str:
        """The results folder name: ``prefix`` alone for a single configuration, else the
        prefix with the preset, the variant (when not "full") and the overrides."""
        if alone:
            return prefix
        parts = [prefix, self.preset]
        if self.variant != "full":
            parts.append(self.variant.replace("+", "-"))
        parts += [f"{k}={v}" for k, v in sorted(self.params.items())]
        return "_".join(parts)


def configurations(
    presets: Sequence[str],
    variants: Sequence[str] = ("full",),
    grid: Optional[Dict[str, Sequence[Any]]] = None,
) -> List[Config]:
    """Every combination of the presets, the variants and the values of each parameter."""
    grid = grid or {}
    keys = sorted(grid)
    out = []
    for preset, variant in itertools.product(presets, variants):
        for values in itertools.product(*(grid[k] for k in keys)):
            out.append(Config(preset, variant, dict(zip(keys, values))))
    return out


def _value(text: str) -> Any:
    """A parameter value from the command line: bool, int, float, else the text."""
    low = text.strip().lower()
    if low in ("true", "false"):
        return low == "true"
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text.strip()


def _track(dataset: str, sequence: str, config: Config, name: str, results_dir: str,
           pid_dir: Optional[str]) -> int:
    """The task on a shared file system: track one sequence with one configuration and store
    the run in the results folder."""
    if pid_dir:
        Path(pid_dir, f"{os.getpid()}.pid").write_text(f"{name}/{sequence}\n")
    return amcf.track_run(dataset, sequence, preset=config.preset, variant=config.variant,
                          name=name, results_dir=results_dir, resume=True, **config.params)


def _track_remote(url: str, sequence: str, config: Config, name: str,
                  cache_dir: Optional[str], pid_dir: Optional[str]) -> bytes:
    """The task on a dataset behind a URL: fetch the sequence's frames into this node's
    mirror, track it, and return the stored run's record for the driver to keep."""
    if pid_dir:
        Path(pid_dir, f"{os.getpid()}.pid").write_text(f"{name}/{sequence}\n")
    mirror = Mirror(url, cache_dir)
    local = mirror.skeleton()
    mirror.fetch(amcf.dataset_frames(local, sequence))
    out = tempfile.mkdtemp(prefix="amcf-run-")
    try:
        amcf.track_run(local, sequence, preset=config.preset, variant=config.variant,
                       name=name, results_dir=out, **config.params)
        return _record_path(out, name, sequence).read_bytes()
    finally:
        shutil.rmtree(out, ignore_errors=True)


def _record_path(results_dir: os.PathLike | str, name: str, sequence: str) -> Path:
    """Where evaluate() and track_run() keep a run (``<results>/<name>/.runs/<seq>.json``)."""
    return Path(results_dir) / name / ".runs" / f"{sequence}.json"


def _store(path: Path, record: bytes) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f"{path.name}.{os.getpid()}.part")
    tmp.write_bytes(record)
    os.replace(tmp, path)


def evaluate(
    dataset: os.PathLike | str,
    configs: Iterable[Config],
    *,
    results_dir: os.PathLike | str = "amcf-results",
    json_dir: Optional[os.PathLike | str] = None,
    protocol: Optional[str] = None,
    sequences: Optional[Sequence[str]] = None,
    limit: Optional[int] = None,
    prefix: str = "AMCF",
    retries: int = 3,
    progress: bool = True,
    pid_dir: Optional[os.PathLike | str] = None,
    cache_dir: Optional[os.PathLike | str] = None,
) -> Dict[str, Dict[str, Any]]:
    """Runs the evaluation of every configuration on the Ray cluster ``ray.init`` connected
    to (call it first) and returns each configuration's report (the JSON of ``amcf eval``) by
    results name. ``dataset`` is a path every node sees or a URL (see the module's text);
    ``cache_dir`` holds each node's mirror of a URL's dataset (default ``$AMCF_CACHE``, else
    ``~/.cache/amcf``). ``pid_dir``: each task writes its worker's PID there (for tests that
    kill one)."""
    import ray

    remote = is_url(dataset)
    url = str(dataset)
    cache = str(Path(cache_dir).resolve()) if cache_dir else None
    dataset = Mirror(url, cache).skeleton() if remote else Path(dataset).resolve()
    results_dir = Path(results_dir).resolve()
    configs = list(configs)
    if not configs:
        raise ValueError("no configuration to evaluate")
    names = [c.name(prefix, alone=len(configs) == 1) for c in configs]
    if len(set(names)) != len(names):
        raise ValueError("two configurations have the same name: " + ", ".join(names))
    seqs = amcf.dataset_sequences(dataset, sequences=list(sequences or ()), limit=limit)
    if not seqs:
        raise ValueError(f"{dataset} holds no sequence with frames to track")
    task = ray.remote(max_retries=retries, retry_exceptions=False)(
        _track_remote if remote else _track)
    pending = []
    records: Dict[Any, Path] = {}
    skipped = 0
    for config, name in zip(configs, names):
        for seq in seqs:
            stored = amcf.stored_run(seq, preset=config.preset, variant=config.variant,
                                     name=name, results_dir=results_dir, **config.params)
            if stored is not None:
                skipped += 1
                continue
            pid = str(pid_dir) if pid_dir else None
            if remote:
                ref = task.remote(url, seq, config, name, cache, pid)
                records[ref] = _record_path(results_dir, name, seq)
            else:
                ref = task.remote(str(dataset), seq, config, name, str(results_dir), pid)
            pending.append(ref)
    total = len(pending) + skipped
    done = skipped
    started = time.monotonic()
    while pending:
        ready, pending = ray.wait(pending, num_returns=1)
        for ref, value in zip(ready, ray.get(ready)):
            if ref in records:
                _store(records[ref], value)
        done += len(ready)
        if progress:
            rate = (done - skipped) / max(time.monotonic() - started, 1e-9) * 60
            print(f"\r{done}/{total} runs ({skipped} found on disk), {rate:.1f} per minute",
                  end="", file=sys.stderr, flush=True)
    if progress:
        print(file=sys.stderr)
    reports = {}
    for config, name in zip(configs, names):
        json_path = Path(json_dir) / f"{name}.json" if json_dir else None
        reports[name] = amcf.evaluate(
            dataset, preset=config.preset, variant=config.variant, name=name,
            results_dir=results_dir, protocol=protocol, sequences=seqs, resume=True,
            json=json_path, **config.params,
        )
    return reports


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m amcf.distributed",
                                     description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    ev = sub.add_parser("eval", help="evaluate configurations on a dataset on a Ray cluster")
    ev.add_argument("dataset", help="a path every node sees, or a URL fsspec opens")
    ev.add_argument("--address", default=None,
                    help="the Ray cluster (e.g. 127.0.0.1:6379); default: RAY_ADDRESS, else a "
                         "local Ray instance")
    ev.add_argument("--preset", action="append", default=None,
                    help="uav123, uavdt or robust; repeatable (default uav123)")
    ev.add_argument("--variant", action="append", default=None,
                    help="a Table I variant; repeatable (default full)")
    ev.add_argument("--param", action="append", default=[], metavar="NAME=V1,V2",
                    help="a tracker parameter and the values to try; repeatable")
    ev.add_argument("--results-dir", type=Path, default=Path("amcf-results"))
    ev.add_argument("--json-dir", type=Path, default=None,
                    help="write each configuration's report as <name>.json here")
    ev.add_argument("--name", default="AMCF", help="results name (prefix with several configs)")
    ev.add_argument("--protocol", default=None,
                    help="scoring rules (default: the benchmark toolkit's, else otb-matlab)")
    ev.add_argument("--sequences", default=None, help="comma-separated names")
    ev.add_argument("--limit", type=int, default=None)
    ev.add_argument("--retries", type=int, default=3,
                    help="times a task is retried when its worker dies")
    ev.add_argument("--cache-dir", type=Path, default=None,
                    help="each node's mirror of a URL's dataset (default $AMCF_CACHE, else "
                         "~/.cache/amcf)")
    ev.add_argument("-q", "--quiet", action="store_true")
    a = parser.parse_args(argv)
    grid: Dict[str, List[Any]] = {}
    for p in a.param:
        key, sep, values = p.partition("=")
        if not sep or not values:
            parser.error(f"--param {p!r}: expected NAME=V1,V2,...")
        grid[key.strip()] = [_value(v) for v in values.split(",")]
    configs = configurations(a.preset or ["uav123"], a.variant or ["full"], grid)
    import ray

    ray.init(address=a.address or os.environ.get("RAY_ADDRESS"), log_to_driver=False,
             logging_level="ERROR")
    try:
        reports = evaluate(
            a.dataset, configs, results_dir=a.results_dir, json_dir=a.json_dir,
            protocol=a.protocol, prefix=a.name,
            sequences=a.sequences.split(",") if a.sequences else None, limit=a.limit,
            retries=a.retries, progress=not a.quiet, cache_dir=a.cache_dir,
        )
    finally:
        ray.shutdown()
    for name, r in reports.items():
        if not r.get("scored", True):
            print(f"{name:<40} {len(r['sequences']):>4} sequences  (ground truth withheld: "
                  "not scored)")
            continue
        m = r["mean"]
        figures = (f"P@20 {m['precision_20']:.3f}  AUC {m['auc']:.3f}" if "auc" in m
                   else f"F {m['f']:.3f}  Pr {m['precision']:.3f}  Re {m['recall']:.3f}")
        print(f"{name:<40} {len(r['sequences']):>4} sequences  {figures}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
