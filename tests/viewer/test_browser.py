"""The static pages rendered by a real headless Chromium (WebGL via SwiftShader), offline."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tawex_pin import viewer as viz
from tawex_pin.description.geometry import MATERIALS
from tawex_pin.exceptions import TawexError, TawexWarning
from tawex_pin.scenarios.reproduce import _poses
from tawex_pin.viewer.browser import (
    BrowserSession,
    colour_mask,
    difference_share,
    find_chromium,
    load_rgb,
    screenshot,
)

pytestmark = [
    pytest.mark.browser,
    pytest.mark.skipif(find_chromium() is None,
                       reason="headless Chromium not installed "
                              "(apt-get install -y chromium chromium-driver)"),
]

W, H = 1600, 900
SKIN, EXO = MATERIALS["skin"][:3], MATERIALS["exo_bar"][:3]


@pytest.fixture(scope="module")
def browser():
    """One headless Chromium (network blocked) for the module's offline screenshots: each shot
    is a fresh tab with the budget of ``--virtual-time-budget``, so it sees what a launch of
    its own would (checked by ``test_session_shot_equals_a_launch_of_its_own``)."""
    with BrowserSession() as b:
        yield b
    # on exit Chromium (its process group) is gone and its temporary profile removed
    assert b._proc.poll() is not None
    assert not Path(b._tmp.name).exists()


@pytest.fixture(scope="module")
def shots(tmp_path_factory, paper_model, browser):
    """``reproduce`` (poses page + screenshot, a Chromium launch of its own), an empty scene
    and one pose (in the shared browser), all offline."""
    d = tmp_path_factory.mktemp("browser")
    doc = _poses(paper_model.params, d, True)
    empty = browser.screenshot(viz.empty_scene_html(d / "empty.html"), d / "empty.png", W, H)
    one = browser.screenshot(viz.view_html(d / "default.html", paper_model), d / "default.png",
                             W, H)
    return {"doc": doc, "poses": load_rgb(d / "poses.png"), "empty": load_rgb(empty.path),
            "default": load_rgb(one.path), "cmd": empty.command, "dir": d}


def test_session_shot_equals_a_launch_of_its_own(shots, browser):
    """The shared browser's screenshot of ``poses.html`` against ``reproduce``'s own Chromium
    launch (:func:`screenshot`) of the same page: the same picture (measured: identical pixels;
    allowed: 0.1 % of the pixels differing by more than 24 of 255), so the checks below on
    the session's shots are the checks of the single-launch route."""
    d = shots["dir"]
    again = load_rgb(browser.screenshot(d / "poses.html", d / "poses_session.png", W, H).path)
    assert again.shape == shots["poses"].shape
    assert difference_share(again, shots["poses"]) <= 1e-3
    assert colour_mask(again, SKIN).sum() == shots["doc"]["pixels"]["skin"]
    for flag in ("--host-resolver-rules=MAP * ~NOTFOUND", "--use-angle=swiftshader",
                 "--remote-debugging-pipe"):
        assert flag in browser.command
    with pytest.raises(TawexError, match="no such page"):
        browser.screenshot(d / "none.html", d / "none.png")
    assert not (d / "none.png").exists()


def test_poses_page_renders_the_assembly(shots):
    doc, img, empty = shots["doc"], shots["poses"], shots["empty"]
    assert doc["png"] and img.shape == (H, W, 3)
    share = difference_share(img, empty)
    skin, exo = colour_mask(img, SKIN).sum(), colour_mask(img, EXO).sum()
    # measured: ~14 % of the pixels differ, ~9.6 % skin, ~1.1 % exo bars (1600 x 900)
    assert share > 0.08, share
    assert skin > 0.04 * W * H and exo > 0.005 * W * H, (skin, exo)
    assert colour_mask(empty, SKIN).sum() == 0 and colour_mask(empty, EXO).sum() == 0
    assert doc["pixels"]["skin"] == skin


def test_one_pose_fills_the_view(shots):
    img, empty = shots["default"], shots["empty"]
    diff = np.abs(img.astype(int) - empty.astype(int)).max(axis=-1) > 24
    diff[:40, int(0.75 * W):] = False  # meshcat's "Open Controls" button
    assert diff.mean() > 0.15, diff.mean()  # measured ~25 %
    rows, cols = np.nonzero(diff)
    width = (cols.max() - cols.min()) / W
    height = (rows.max() - rows.min()) / H
    assert max(width, height) > 0.75, (width, height)  # not a speck in the default view
    assert colour_mask(img, SKIN).sum() > 0.05 * W * H
    assert colour_mask(img, EXO).sum() > 0.01 * W * H


def test_rendered_with_the_network_blocked(shots, browser, tmp_path):
    cmd = shots["cmd"]
    assert "--host-resolver-rules=MAP * ~NOTFOUND" in cmd
    assert any(c.startswith("--proxy-server=") for c in cmd)
    # control: under the same flags a page that needs the network does not get it
    page = tmp_path / "net.html"
    page.write_text('<html><body style="margin:0;background:#0f0">'
                    '<img src="https://example.org/x.png" '
                    'onerror="document.body.style.background=\'#f00\'"></body></html>')
    img = load_rgb(browser.screenshot(page, tmp_path / "net.png", 200, 200, budget_ms=3000).path)
    assert img.shape == (200, 200, 3)
    red = (img[..., 0] > 200) & (img[..., 1] < 60)
    assert red.mean() > 0.9
    # and a page on the network is not opened at all (one error, no PNG; not a 90 s wait)
    with pytest.raises(TawexError, match=r"could not open https://example\.org/: net::ERR_"):
        browser.screenshot("https://example.org/", tmp_path / "web.png", 200, 200)
    assert not (tmp_path / "web.png").exists()


def test_animation_plays(tmp_path, paper_model, browser):
    """One load of the replay page in the shared browser, captured 0.3 s and 1.1 s of virtual
    time after its ``load`` event (:meth:`BrowserSession.screenshots`: the steps of the
    command line's ``--virtual-time-budget``, with virtual time paused at each capture, so
    each picture is its instant however long the capture takes on the loaded machine; this
    test used two launches of their own at the two budgets)."""
    from helpers.logs import closed_log

    path, *_ = closed_log(paper_model, tmp_path)
    html, _ = viz.animation_html(path, tmp_path / "anim.html", paper_model)
    a, b = (load_rgb(s.path) for s in browser.screenshots(
        html, [(tmp_path / "a.png", 300), (tmp_path / "b.png", 1100)], 800, 450))
    assert colour_mask(a, SKIN).sum() > 0.03 * a.shape[0] * a.shape[1]
    assert difference_share(a, b) > 0.01  # the replay moved the drawing
    c, d = tmp_path / "c.png", tmp_path / "d.png"
    for bad in ([(c, 500), (d, 500)], [], [(c, 0)]):
        with pytest.raises(TawexError, match="budgets must be >= 1 ms and increasing"):
            browser.screenshots(html, bad, 800, 450)
    assert not c.exists() and not d.exists()


def test_live_viewer_renders_framed(paper_model, tmp_path):
    with viz.live_viewer(paper_model, pose="extension") as scene:
        shot = screenshot(scene.url, tmp_path / "live.png", 800, 450, budget_ms=2500,
                          block_network=False)
    img = load_rgb(shot.path)
    assert colour_mask(img, SKIN).sum() > 0.05 * img.shape[0] * img.shape[1]
    assert colour_mask(img, EXO).sum() > 0.01 * img.shape[0] * img.shape[1]


def test_a_stalled_capture_restarts_chromium_once(browser, tmp_path, monkeypatch):
    """A capture that does not answer in time (here: given no time at all, the first time)
    is taken again in a fresh Chromium, to the same picture; a second stall is one error and
    writes no PNG."""
    page = tmp_path / "green.html"
    page.write_text('<html><body style="margin:0;background:#0f0"></body></html>')
    plain = load_rgb(browser.screenshot(page, tmp_path / "plain.png", 200, 200, 50).path)
    real = BrowserSession._call
    stalls = []

    def call(self, method, params=None, session=None, limit=None):
        if method == "Page.captureScreenshot" and len(stalls) < allowed:
            stalls.append(method)
            limit = 1e-9  # the answer cannot be there yet: a stall
        return real(self, method, params, session, limit)

    monkeypatch.setattr(BrowserSession, "_call", call)
    allowed, before, pid = 1, browser.restarts, browser._proc.pid
    with pytest.warns(TawexWarning, match="taken again in a fresh Chromium"):
        again = load_rgb(browser.screenshot(page, tmp_path / "again.png", 200, 200, 50).path)
    assert browser.restarts == before + 1 and browser._proc.pid != pid and len(stalls) == 1
    assert np.array_equal(again, plain) and again[..., 1].min() > 200
    allowed = 3
    with pytest.raises(TawexError, match=r"did not answer within 1e-09 s"), \
            pytest.warns(TawexWarning):
        browser.screenshot(page, tmp_path / "never.png", 200, 200, 50)
    assert len(stalls) == 3 and not (tmp_path / "never.png").exists()
