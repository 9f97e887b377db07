"""Datasets behind a URL (``s3://``, ``gs://``, ``az://``, ``http://``, ... through fsspec),
for evaluations whose nodes share no file system.

A :class:`Mirror` keeps a local *skeleton* of the dataset: every file but the frames is copied
(annotations, sequence lists, frame labels: a few kilobytes per sequence), and every frame is an
empty placeholder with the frame's name. amcf recognises the layout and lists the sequences and
their frames from the skeleton without fetching a frame; :meth:`Mirror.fetch` then fills in the
frames of the sequences a node tracks, straight from the store. The skeleton is built once per
cache folder (delete it to see a changed dataset); building and fetching are safe from several
processes at once.

fsspec and the store's own package (``s3fs``, ``gcsfs``, ``adlfs``, ``aiohttp`` for HTTP) must be
installed: ``pip install "amcf[remote]"`` gives fsspec with HTTP.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
from pathlib import Path
from typing import Iterable, Iterator, Optional

#: Extensions of the files amcf reads as frames (the others are copied into the skeleton).
FRAME_EXTENSIONS = frozenset({".jpg", ".jpeg", ".png"})

_DONE = ".amcf-skeleton"


def is_url(dataset: object) -> bool:
    """Whether ``dataset`` names a dataset through fsspec (``scheme://...``) rather than a path."""
    return isinstance(dataset, str) and "://" in dataset


def default_cache() -> Path:
    """``$AMCF_CACHE``, else ``~/.cache/amcf``."""
    env = os.environ.get("AMCF_CACHE")
    return Path(env) if env else Path.home() / ".cache" / "amcf"


@contextlib.contextmanager
def _locked(path: Path) -> Iterator[None]:
    import fcntl

    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "a") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)


class Mirror:
    """The local skeleton of the dataset at ``url``, under ``cache_dir`` (default:
    :func:`default_cache`)."""

    def __init__(self, url: str, cache_dir: Optional[os.PathLike | str] = None):
        import fsspec

        if not is_url(url):
            raise ValueError(f"{url!r} is not a URL (scheme://...)")
        self.url = url.rstrip("/")
        self.fs, root = fsspec.core.url_to_fs(self.url)
        self.root = root.rstrip("/")
        digest = hashlib.sha256(self.url.encode()).hexdigest()[:16]
        self.local = Path(cache_dir or default_cache()).resolve() / "datasets" / digest

    def skeleton(self) -> Path:
        """Builds the skeleton if it is not there yet and returns its folder, which amcf's
        functions take as the dataset."""
        done = self.local / _DONE
        if done.is_file():
            return self.local
        with _locked(self.local.with_name(self.local.name + ".lock")):
            if done.is_file():
                return self.local
            listing = self.fs.find(self.root, detail=True)
            files = [p for p, info in listing.items() if info.get("type") != "directory"]
            if not files:
                raise FileNotFoundError(f"{self.url} holds no files")
            for path in sorted(files):
                dst = self._local_path(path)
                dst.parent.mkdir(parents=True, exist_ok=True)
                if dst.suffix.lower() in FRAME_EXTENSIONS:
                    dst.touch()
                else:
                    self._get(path, dst)
            done.write_text(self.url + "\n")
        return self.local

    def fetch(self, frames: Iterable[os.PathLike | str]) -> int:
        """Fills in the placeholders among ``frames`` (paths in the skeleton, as
        :func:`amcf.dataset_frames` gives them) from the store; returns how many were fetched."""
        fetched = 0
        for f in frames:
            f = Path(f)
            if f.stat().st_size > 0:
                continue
            rel = f.resolve().relative_to(self.local)
            self._get(f"{self.root}/{rel.as_posix()}", f)
            fetched += 1
        return fetched

    def _local_path(self, remote: str) -> Path:
        if not remote.startswith(self.root + "/"):
            raise ValueError(f"{remote!r} is not under {self.root!r}")
        rel = remote[len(self.root) + 1:]
        dst = (self.local / rel).resolve()
        # A listing must not place a file outside the mirror (`..` components, absolute names).
        if self.local != dst and self.local not in dst.parents:
            raise ValueError(f"{remote!r} would be written outside {self.local}")
        return dst

    def _get(self, remote: str, dst: Path) -> None:
        tmp = dst.with_name(f"{dst.name}.{os.getpid()}.part")
        self.fs.get_file(remote, str(tmp))
        os.replace(tmp, dst)
