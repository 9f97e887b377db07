"""amcf.remote: a dataset served over HTTP on 127.0.0.1 (fsspec) is mirrored as a skeleton of
annotations and empty frame placeholders, the frames of a sequence are fetched on demand, and
evaluating the mirror gives the files of evaluating the dataset itself."""

from __future__ import annotations

import pytest

import amcf
from helpers import IN_CI, http_server, require, result_files, shared_dir, without_times

if not IN_CI:
    pytest.importorskip("fsspec")
    pytest.importorskip("aiohttp")
from amcf.remote import Mirror, is_url  # noqa: E402


@pytest.fixture(scope="module")
def otb():
    return require(shared_dir() / "benchmarks" / "OTB")


def test_a_mirror_fetches_only_the_frames_tracked_and_evaluates_alike(otb, tmp_path):
    with http_server(otb) as url:
        assert is_url(url) and not is_url(str(otb))
        mirror = Mirror(url, tmp_path / "cache")
        local = mirror.skeleton()
        assert local == mirror.skeleton()  # built once
        assert amcf.dataset_sequences(local) == amcf.dataset_sequences(otb)
        couple = amcf.dataset_frames(local, "Couple")
        assert [f.name for f in couple] == [f.name for f in amcf.dataset_frames(otb, "Couple")]
        # Annotations are copied, frames are empty placeholders until fetched.
        gt = local / "sequences" / "Couple" / "groundtruth_rect.txt"
        assert gt.read_bytes() == (otb / "sequences" / "Couple" / "groundtruth_rect.txt").read_bytes()
        assert all(f.stat().st_size == 0 for f in couple)
        assert mirror.fetch(couple) == len(couple)
        assert mirror.fetch(couple) == 0
        original = otb / "sequences" / "Couple" / "img" / couple[7].name
        assert couple[7].read_bytes() == original.read_bytes()
        dog = amcf.dataset_frames(local, "Dog1")
        assert all(f.stat().st_size == 0 for f in dog)

    a = amcf.evaluate(local, preset="uavdt", sequences=["Couple"], results_dir=tmp_path / "m")
    b = amcf.evaluate(otb, preset="uavdt", sequences=["Couple"], results_dir=tmp_path / "o")
    assert result_files(tmp_path / "m" / "AMCF") == result_files(tmp_path / "o" / "AMCF")
    assert without_times(a) == without_times(b)


def test_a_listing_cannot_write_outside_the_mirror(tmp_path):
    src = tmp_path / "src"
    (src / "seq").mkdir(parents=True)
    (src / "seq" / "groundtruth_rect.txt").write_text("1,1,2,2\n")
    mirror = Mirror(src.as_uri(), tmp_path / "cache")
    assert (mirror.skeleton() / "seq" / "groundtruth_rect.txt").read_text() == "1,1,2,2\n"
    for bad in (mirror.root + "/../escape.txt", "/etc/passwd"):
        with pytest.raises(ValueError):
            mirror._local_path(bad)
    with pytest.raises(ValueError, match="not a URL"):
        Mirror(str(src))
