"""`amcf serve` in a real browser (headless Chromium through chromedriver and selenium): open a
shared sequence, draw the box with the mouse, track, export, and compare the exported boxes with
`amcf track`; then scrub to a frame, draw a new box there, re-track, and compare the boxes from
that frame on with `amcf track --start N --init BOX`; add a second target and compare its
boxes too; the GIF export downloads. Screenshots of the main states are saved
(in $AMCF_SCREENSHOTS if set, else in the test's temporary folder)."""

from __future__ import annotations

import os
import shutil
import subprocess
import time
from pathlib import Path

import pytest

from helpers import IN_CI, require, shared_dir

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
CHROMEDRIVER = shutil.which("chromedriver")


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    if not (CHROMIUM and CHROMEDRIVER):
        if IN_CI:
            pytest.fail("chromium and chromium-driver are not installed")
        pytest.skip("needs Debian's chromium and chromium-driver")
    if IN_CI:
        from selenium import webdriver
    else:
        webdriver = pytest.importorskip("selenium.webdriver")
    from selenium.webdriver.chrome.service import Service

    downloads = tmp_path_factory.mktemp("downloads")
    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                "--window-size=1400,1000", "--force-device-scale-factor=1"):
        opts.add_argument(arg)
    opts.add_experimental_option("prefs", {"download.default_directory": str(downloads),
                                           "download.prompt_for_download": False})
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=opts)
    driver.downloads = downloads
    yield driver
    driver.quit()


@pytest.fixture(scope="module")
def server(cli):
    root = require(shared_dir() / "benchmarks" / "OTB" / "sequences")
    proc = subprocess.Popen([str(cli), "serve", "--root", str(root), "--port", "0"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    url = proc.stdout.readline().strip()
    assert url.startswith("http://127.0.0.1:"), url
    yield url, root
    proc.terminate()
    proc.wait(timeout=10)


def _shots() -> Path | None:
    d = os.environ.get("AMCF_SCREENSHOTS")
    return Path(d) if d else None


def _wait(driver, cond, timeout=60.0, what="condition"):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        v = cond(driver)
        if v:
            return v
        time.sleep(0.1)
    raise AssertionError(f"timed out waiting for {what}; page error: "
                         f"{driver.find_element('id', 'error').text!r}")


def _drag(driver, canvas, start, end):
    """Drags on the canvas between two points in image pixels (the canvas is shown 1:1)."""
    from selenium.webdriver.common.action_chains import ActionChains

    w, h = canvas.size["width"], canvas.size["height"]
    ActionChains(driver).move_to_element_with_offset(
        canvas, int(start[0] - w / 2), int(start[1] - h / 2)).click_and_hold().move_by_offset(
        int(end[0] - start[0]), int(end[1] - start[1])).release().perform()


def _download(driver, before: set) -> Path:
    def new_file(_):
        files = set(driver.downloads.iterdir())
        # Chromium writes a download to a hidden or .crdownload file, then renames it.
        if any(p.name.startswith(".") or p.name.endswith(".crdownload") for p in files):
            return None
        fresh = [p for p in files - before if p.stat().st_size > 0]
        return fresh[0] if fresh else None
    return _wait(driver, new_file, 20, "the export download")


def _export_txt(driver) -> list[str]:
    """Clicks the OTB export and returns the downloaded file's rows."""
    from selenium.webdriver.common.by import By

    before = {p for p in driver.downloads.iterdir() if not p.name.startswith(".")}
    driver.find_element(By.ID, "export-txt").click()
    return _download(driver, before).read_text().splitlines()


def _track_cli(cli, seq: Path, box: str, start: int = 1) -> list[str]:
    args = [str(cli), "track", str(seq), "--init", box, "--preset", "uavdt"]
    if start > 1:
        args += ["--start", str(start)]
    out = subprocess.run(args, check=True, capture_output=True, text=True).stdout
    return out.splitlines()


def test_draw_track_export_and_reinit_in_a_browser(browser, server, cli, tmp_path):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import Select

    url, root = server
    shots = _shots() or tmp_path
    shots.mkdir(parents=True, exist_ok=True)
    d = browser
    d.get(url)
    entry = _wait(d, lambda d: d.find_elements(By.CSS_SELECTOR, 'li.entry[data-path="Couple"]'),
                  what="the sequence list")[0]
    entry.click()
    _wait(d, lambda d: d.find_element(By.ID, "frame-label").text == "1 / 140", what="frame 1")
    canvas = d.find_element(By.ID, "canvas")
    assert canvas.size["width"] == 320  # shown 1:1, so the drag is in image pixels
    _drag(d, canvas, (50, 46), (75, 108))
    box = d.find_element(By.ID, "box").get_attribute("value")
    assert box == "51,47,25,62", box
    d.save_screenshot(str(shots / "serve-drawn.png"))
    Select(d.find_element(By.ID, "preset")).select_by_value("uavdt")
    d.find_element(By.ID, "track").click()
    _wait(d, lambda d: d.find_element(By.ID, "status").text == "done", what="the end of tracking")
    assert d.find_element(By.ID, "frame-label").text == "140 / 140"
    assert "FPS" in d.find_element(By.ID, "fps").text
    assert "mean IoU" in d.find_element(By.ID, "scores").text
    d.save_screenshot(str(shots / "serve-tracked.png"))

    first = _export_txt(d)
    assert first == _track_cli(cli, root / "Couple", box)
    before = {p for p in d.downloads.iterdir() if not p.name.startswith(".")}
    d.find_element(By.ID, "export-gif").click()
    gif = _download(d, before)
    assert gif.name == "Couple.gif" and gif.read_bytes()[:6] == b"GIF89a"

    # Scrub to frame 60, draw another box there and track again from it.
    d.execute_script("const s = document.getElementById('scrub'); s.value = 60;"
                     "s.dispatchEvent(new Event('input'));")
    _wait(d, lambda d: d.find_element(By.ID, "frame-label").text == "60 / 140", what="frame 60")
    _drag(d, canvas, (120, 60), (146, 122))
    box2 = d.find_element(By.ID, "box").get_attribute("value")
    assert box2 == "121,61,26,62", box2
    d.find_element(By.ID, "track").click()
    _wait(d, lambda d: d.find_element(By.ID, "status").text == "done"
          and d.find_element(By.ID, "frame-label").text == "140 / 140", what="the re-track")
    d.save_screenshot(str(shots / "serve-reinit.png"))
    second = _export_txt(d)
    assert second[:59] == first[:59]
    assert second[59:] == _track_cli(cli, root / "Couple", box2, start=60)
    assert len(second) == 140

    # A second target from frame 1, tracked beside the first.
    d.find_element(By.ID, "new-target").click()
    d.execute_script("const s = document.getElementById('scrub'); s.value = 1;"
                     "s.dispatchEvent(new Event('input'));")
    _wait(d, lambda d: d.find_element(By.ID, "frame-label").text == "1 / 140", what="frame 1")
    _drag(d, canvas, (250, 60), (280, 100))
    box3 = d.find_element(By.ID, "box").get_attribute("value")
    assert box3 == "251,61,30,40", box3
    d.find_element(By.ID, "track").click()
    _wait(d, lambda d: d.find_element(By.ID, "status").text == "done"
          and d.find_element(By.ID, "frame-label").text == "140 / 140", what="target 2")
    assert len(d.find_elements(By.CSS_SELECTOR, "#targets li")) == 2
    d.save_screenshot(str(shots / "serve-targets.png"))
    third = _export_txt(d)
    assert third == _track_cli(cli, root / "Couple", box3)
    # The first target is unchanged.
    d.find_element(By.CSS_SELECTOR, '#targets li[data-target="1"]').click()
    assert _export_txt(d) == second
