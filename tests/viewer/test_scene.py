"""Named poses, static HTML export, camera framing, animation logs, the ``view`` command."""

from __future__ import annotations

import base64
import re

import numpy as np
import pinocchio as pin
import pytest
import umsgpack
from helpers.logs import closed_log

from tawex_pin import viewer as viz
from tawex_pin.cli.main import main
from tawex_pin.exceptions import ClosureError, DataError, TawexError
from tawex_pin.kinematics.closure import closure_residual, solve_closure
from tawex_pin.kinematics.wrist import wrist_transform
from tawex_pin.model import build_model
from tawex_pin.viewer.scene import CAMERA_FOV_DEG, _view_axes

COMMAND = re.compile(r'fetch\("data:application/octet-binary;base64,([A-Za-z0-9+/=]+)"\)')


def commands(html: str) -> list[dict]:
    """The meshcat commands a static page replays (decoded from its data: URIs)."""
    return [umsgpack.unpackb(base64.b64decode(m)) for m in COMMAND.findall(html)]


@pytest.fixture(scope="module")
def poses_page(tmp_path_factory, paper_model) -> str:
    path = tmp_path_factory.mktemp("viz") / "poses.html"
    viz.poses_html(path, paper_model)
    return path.read_text()


@pytest.mark.parametrize("name", viz.FIG2_POSES)
def test_named_pose_closes_and_places_the_hand(paper_model, name):
    p = viz.solve_pose(paper_model, name)
    np.testing.assert_allclose(np.degrees(p.theta_a), viz.POSES[name], atol=1e-12)
    assert p.residual < 1e-10
    assert closure_residual(paper_model.params, p.theta_a, p.theta_e) < 1e-10
    # in the Pinocchio model the hand (A2) sits where the wrist model puts it, and E2 on it
    R_w, d_w = wrist_transform(paper_model.params.wrist, p.theta_a)
    A1 = paper_model.frame_placement(p.q, "A1")
    A2 = paper_model.frame_placement(p.q, "A2")
    E2 = paper_model.frame_placement(p.q, "E2")
    rel = A1.actInv(A2)
    np.testing.assert_allclose(rel.rotation, R_w, atol=1e-12)
    np.testing.assert_allclose(rel.translation, d_w, atol=1e-12)
    assert np.linalg.norm(pin.log6(A2.actInv(E2)).vector) < 1e-10


def test_rud_fe_pose_and_errors(paper_model):
    p = viz.solve_pose(paper_model, np.radians([10.0, -30.0]))
    assert p.residual < 1e-10 and "rud=10" in p.name
    with pytest.raises(TawexError, match="unknown pose"):
        viz.solve_pose(paper_model, "salute")


def test_unreachable_pose_raises_closure_error_and_draws_nothing(tmp_path, paper_params):
    short = build_model(paper_params.with_overrides({"exo.d_y3": 0.08, "exo.d_y4": 0.08}))
    with pytest.raises(ClosureError) as err:
        solve_closure(short.params, np.radians([0.0, -75.0]))
    assert err.value.reason == "unreachable"
    with pytest.raises(ClosureError):
        viz.poses_html(tmp_path / "p.html", short)
    with pytest.raises(ClosureError):
        viz.view_html(tmp_path / "v.html", short, "flexion")
    assert not list(tmp_path.iterdir())
    assert main(["view", "--set", "exo.d_y3=0.08", "--set", "exo.d_y4=0.08", "--pose",
                 "flexion", "--html", str(tmp_path / "c.html")]) == 2
    assert not (tmp_path / "c.html").exists()


def test_static_html_is_self_contained(poses_page):
    assert "MeshCat.Viewer" in poses_page and len(poses_page) > 300_000  # main.min.js inlined
    assert not re.search(r"<script[^>]*\bsrc\s*=", poses_page, re.I)
    assert not re.search(r"<link[^>]*\bhref\s*=", poses_page, re.I)
    assert not re.search(r"""url\(\s*['"]?https?:""", poses_page, re.I)
    urls = set(re.findall(r"https?://[^\s\"'()<>]+", poses_page))
    assert urls <= {"http://www.w3.org/1999/xhtml"}, urls  # XML namespace names, never fetched
    assert "websocket" not in poses_page.split("MeshCat.Viewer(")[-1].lower()


def test_static_html_draws_five_poses_and_frames_the_camera(poses_page, paper_model):
    cmds = commands(poses_page)
    objs = [c["path"] for c in cmds if c["type"] == "set_object"]
    for name in viz.FIG2_POSES:
        assert any(p.startswith(f"/meshcat/tawex/{name}/visuals/") for p in objs), name
    n_geoms = viz.visual_model(paper_model).ngeoms
    assert sum(p.startswith("/meshcat/tawex/flexion/visuals/") for p in objs) == n_geoms
    cams = [c for c in cmds if c["type"] == "set_object"
            and c["path"] == "/Cameras/default/rotated"]
    assert cams and cams[-1]["object"]["object"]["fov"] == CAMERA_FOV_DEG
    pos = [c for c in cmds if c["type"] == "set_property" and c["property"] == "position"
           and c["path"] == "/Cameras/default/rotated/<object>"]
    assert pos, "camera position not set"
    x, y, z = pos[-1]["value"]
    dist = np.linalg.norm([x, y, z])
    assert 0.3 < dist < 3.0  # framed on a ~1 m drawing, not meshcat's default 3.2 m
    assert y > 0  # above the drawing (y-up camera frame)


def test_camera_framing_is_tight():
    rng = np.random.default_rng(3)
    pts = rng.uniform(-1, 1, (400, 3)) * [0.3, 0.1, 0.05] + [1.0, 2.0, 0.5]
    target, off = viz.camera_framing(pts, aspect=16 / 9, fill=0.9)
    v, right, up = _view_axes(viz.VIEW_DIRECTION)
    cam = target + off
    rel = pts - cam
    depth = -(rel @ v)
    assert np.all(depth > 0)
    t = np.tan(np.radians(CAMERA_FOV_DEG) / 2)
    sx = np.abs(rel @ right) / depth / (t * 16 / 9)
    sy = np.abs(rel @ up) / depth / t
    assert max(sx.max(), sy.max()) <= 0.9 + 1e-9  # everything inside the view
    assert max(sx.max(), sy.max()) > 0.75  # and it fills most of it


def test_animation_html_replays_a_log(tmp_path, paper_model):
    path, _t, _q = closed_log(paper_model, tmp_path)
    out, info = viz.animation_html(path, tmp_path / "anim.html", paper_model, fps=20)
    assert info["frames"] == 31 and not info["truncated"]
    cmds = commands(out.read_text())
    (anim,) = [c for c in cmds if c["type"] == "set_animation"]
    clips = {a["path"]: a["clip"] for a in anim["animations"]}
    n_geoms = viz.visual_model(paper_model).ngeoms
    assert len(clips) == n_geoms
    hand = next(c for p, c in clips.items() if "hand_palm" in p)
    pos = next(tr for tr in hand["tracks"] if tr["name"] == ".position")
    assert len(pos["keys"]) == 31 and hand["fps"] == 20
    # the palm moves with the wrist: its positions differ across the replay
    xyz = np.array([k["value"] for k in pos["keys"]])
    assert np.ptp(xyz, axis=0).max() > 0.02


def test_load_log_accepts_theta_arrays(tmp_path, paper_model):
    _path, t, q = closed_log(paper_model, tmp_path, n=5)
    ta = np.array([paper_model.theta_a_of(x) for x in q])
    te = q[:, paper_model.q_exo]
    p2 = tmp_path / "angles.npz"
    np.savez(p2, t=t, theta_a=ta, theta_e=te)
    _t2, q2 = viz.load_log(p2, paper_model)
    np.testing.assert_allclose(q2, q, atol=1e-12)


@pytest.mark.parametrize(("arrays", "match"), [
    ({"q": np.zeros((3, 24))}, "no 't' array"),
    ({"t": np.arange(3.0)}, "no 'q' array"),
    ({"t": np.arange(3.0), "q": np.zeros((3, 7))}, r"expected \(N, 24\)"),
    ({"t": np.arange(4.0), "q": np.zeros((3, 24))}, "samples"),
    ({"t": np.array([0.0, 1.0, np.nan]), "q": np.zeros((3, 24))}, "non-finite"),
    ({"t": np.array(["a", "b"]), "q": np.zeros((2, 24))}, "'t' is not numeric"),
    ({"t": np.arange(3.0), "q": np.zeros((3, 24))}, "quaternion has norm 0"),
    ({"t": np.arange(3.0), "theta_a": np.full((3, 2), 0.1), "theta_e": np.zeros((3, 6))},
     r"sample 0 \(t = 0 s\) is not a closed configuration"),
])
def test_load_log_errors(tmp_path, paper_model, arrays, match):
    """Bad logs are DataErrors (a string array was a ValueError traceback; zero or unclosed
    configurations used to be drawn as a broken assembly without a word)."""
    p = tmp_path / "bad.npz"
    np.savez(p, **arrays)
    with pytest.raises(DataError, match=match):
        viz.load_log(p, paper_model)
    with pytest.raises(DataError, match="not found"):
        viz.load_log(tmp_path / "missing.npz", paper_model)


def test_log_of_another_preset_is_refused(tmp_path, paper_model):
    path, *_ = closed_log(paper_model, tmp_path, n=4)
    other = build_model(paper_model.params.with_overrides({"exo.d_y3": 0.13}))
    with pytest.raises(DataError, match="not a closed configuration of these parameters"):
        viz.load_log(path, other)
    viz.load_log(path, paper_model)  # its own model: fine


def test_view_notes_poses_beyond_the_range_of_motion(tmp_path, capsys):
    out = tmp_path / "v.html"
    assert main(["view", "--rud", "90", "--fe", "0", "--html", str(out)]) == 0
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith("tawex: warning: closure at theta_a = [90.0, 0.0]")
    assert "outside the examined range of motion (RUD 90 deg outside [-45, 30] deg)" in err[0]
    assert main(["view", "--rud", "-20", "--fe", "40", "--html", str(out)]) == 0
    assert "range of motion" not in capsys.readouterr().err
    # a bad --size fails at once, before anything is drawn or written
    code = main(["view", "--size", "10x10", "--html", str(tmp_path / "n.html"), "--png",
                 str(tmp_path / "n.png")])
    assert code == 2 and not (tmp_path / "n.html").exists()
    assert "--size" in capsys.readouterr().err


def test_failed_screenshot_leaves_the_previous_png(tmp_path):
    """Chromium failing (here /bin/false) leaves no partial PNG and keeps an older one."""
    from tawex_pin.viewer.browser import screenshot

    page = tmp_path / "p.html"
    page.write_text("<html></html>")
    png = tmp_path / "shot.png"
    png.write_bytes(b"old")
    with pytest.raises(TawexError, match="Chromium failed"):
        screenshot(page, png, exe="/bin/false")
    assert png.read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.html", "shot.png"]


def test_view_command_writes_html(tmp_path, capsys, paper_model):
    out = tmp_path / "v.html"
    assert main(["view", "--rud", "-20", "--fe", "40", "--html", str(out)]) == 0
    text = capsys.readouterr().out
    assert "closure residual" in text and str(out) in text
    assert out.stat().st_size > 300_000
    path, *_ = closed_log(paper_model, tmp_path, n=4)
    assert main(["view", "--animate", str(path), "--html", str(tmp_path / "a.html")]) == 0
    assert "animation: " in capsys.readouterr().out
    assert main(["view", "--poses", "--pose", "flexion", "--html", str(out)]) == 2


def test_live_viewer_serves_and_stops(paper_model):
    with viz.live_viewer(paper_model, pose="radial") as scene:
        assert scene.url.startswith("http://127.0.0.1:")
        proc = scene.vis.window.server_proc
        assert proc.poll() is None
    assert proc.poll() is not None  # the server this scene started is stopped


def test_in_process_scene_writes_the_servers_page(tmp_path, paper_model, monkeypatch):
    """``MeshcatScene(live=False)`` (the static pages' route: meshcat's server handler on a
    scene tree in this process) against a real ``meshcat-server`` fed the very same commands
    (the same objects, so the same UUIDs): the page is the server's, byte for byte. The scene
    holds one labelled pose and a log replay, so drawings, a textured label, camera,
    properties and an animation all go through both routes (one pose, not the five of
    ``poses.html``: every kind of command is there; more drawings only repeat them)."""
    import contextlib
    import io

    import meshcat

    from tawex_pin.viewer import scene as scene_mod

    sent: list = []

    class Recording(scene_mod.SceneTreeWindow):
        def send(self, command):
            sent.append(command)
            super().send(command)

    monkeypatch.setattr(scene_mod, "SceneTreeWindow", Recording)
    path, _t, _q = closed_log(paper_model, tmp_path, n=6)
    with scene_mod.MeshcatScene(live=False) as scene:
        assert scene.vis.window.server_proc is None
        viz.build_view(scene, paper_model, "flexion", label=True)
        viz.build_animation(scene, paper_model, *viz.load_log(path, paper_model))
        local = scene.vis.static_html()
        with pytest.raises(TawexError, match="no live viewer"):
            _ = scene.url
    types = {c.lower()["type"] for c in sent}
    assert {"set_object", "set_transform", "set_property", "set_animation"} <= types, types
    with contextlib.redirect_stdout(io.StringIO()):
        server = meshcat.Visualizer()
    try:
        for command in sent:
            server.window.send(command)
        served = server.static_html()
    finally:
        server.window.server_proc.terminate()
        server.window.server_proc.wait()
    assert served == local


def test_in_process_scene_refuses_what_it_cannot_do():
    from types import SimpleNamespace

    from tawex_pin.viewer.scene import MeshcatScene, SceneTreeWindow

    window = SceneTreeWindow()
    with pytest.raises(TawexError, match="frobnicate /x: error: unrecognized"):
        window.send(SimpleNamespace(lower=lambda: {"type": "frobnicate", "path": "/x"}))
    with pytest.raises(TawexError, match="no browser"):
        window.get_image()
    with pytest.raises(TawexError, match=r"zmq_url = 'tcp://127.0.0.1:6000'"):
        MeshcatScene(zmq_url="tcp://127.0.0.1:6000", live=False)
