"""``tawex view``: the assembly in meshcat (live or static HTML), the Fig. 2 poses, replays.

Also the ``reproduce`` step that writes ``poses.html`` (and ``poses.png`` when Chromium is
there) into the results directory.
"""

from __future__ import annotations

import argparse
import math
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from ..checks import check_output_path
from ..exceptions import DependencyError, ParameterError
from ..references import POSES
from .common import angle_deg, bounded_type, params_from_args

__all__ = ["add_parsers"]

def add_parsers(subparsers: Any, common: argparse.ArgumentParser) -> None:
    """Register ``view`` on the ``tawex`` sub-command parser."""
    p = subparsers.add_parser(
        "view", parents=[common], help="3D view of the assembly (meshcat, static HTML, PNG)",
        description="Show the forearm-TAWEx assembly closed at a wrist pose in meshcat and print "
                    "the viewer URL (Ctrl+C stops it), or write a self-contained static HTML "
                    "(--html) and/or a headless-Chromium screenshot (--png). Angles in degrees.")
    g = p.add_argument_group("pose")
    g.add_argument("--pose", choices=list(POSES), default=None,
                   help="named pose (Fig. 2): " + ", ".join(
                       f"{k} (RUD {r:g}, FE {f:g} deg)" for k, (r, f) in POSES.items()))
    g.add_argument("--rud", type=angle_deg, default=None, help="RUD angle [deg] (radial > 0)")
    g.add_argument("--fe", type=angle_deg, default=None, help="FE angle [deg] (extension > 0)")
    g.add_argument("--poses", action="store_true",
                   help="the five Fig. 2 poses side by side in one scene")
    g.add_argument("--animate", metavar="RESULT.npz", default=None,
                   help="replay a simulation log (NPZ with 't' and 'q') as a meshcat animation")
    o = p.add_argument_group("output")
    o.add_argument("--html", metavar="FILE", default=None,
                   help="write a self-contained static HTML instead of serving")
    o.add_argument("--png", metavar="FILE", default=None,
                   help="write a screenshot (headless Chromium) of the static HTML")
    o.add_argument("--size", default="1600x900", metavar="WxH",
                   help="screenshot size in pixels (default 1600x900)")
    o.add_argument("--serve-seconds", type=bounded_type(0.0, 86400.0, "s"), default=None,
                   metavar="S",
                   help="live viewer: stop after S seconds (default: until Ctrl+C)")
    p.set_defaults(func=_cmd_view)


def _pose_arg(args: argparse.Namespace) -> str | list[float]:
    modes = [args.poses, args.pose is not None, args.rud is not None or args.fe is not None,
             args.animate is not None]
    if sum(modes) > 1:
        raise ParameterError("view", "choose one of --pose, --rud/--fe, --poses and --animate")
    if args.rud is not None or args.fe is not None:
        return [math.radians(args.rud or 0.0), math.radians(args.fe or 0.0)]
    return args.pose or "default"


def _size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError as exc:
        raise ParameterError("--size", f"expects WxH in pixels, got {text!r}") from exc
    if not (16 <= w <= 8192 and 16 <= h <= 8192):
        raise ParameterError("--size", f"each side must lie in [16, 8192] px, got {text}")
    return w, h


def _cmd_view(args: argparse.Namespace) -> int:
    from .. import viewer as viz
    from ..model import build_model

    pose = _pose_arg(args)
    size = _size(args.size)  # bad options fail before any work is done
    for opt, what in ((args.html, "HTML"), (args.png, "PNG")):
        if opt:
            check_output_path(opt, what=what)
    if args.png:
        from ..viewer.browser import INSTALL_HINT, find_chromium

        if find_chromium() is None:
            raise DependencyError(f"--png needs headless Chromium: {INSTALL_HINT}")
    model = build_model(params_from_args(args))
    if args.html is None and args.png is None:
        return _live(args, model, pose)
    with tempfile.TemporaryDirectory(prefix="tawex_view_") as tmp:
        html = Path(args.html) if args.html else Path(tmp) / "view.html"
        if args.animate:
            _, info = viz.animation_html(args.animate, html, model)
            print(f"animation: {info['frames']} frames at {info['fps']:g} fps, "
                  f"{info['duration_shown']:.3f} s of {info['duration_log']:.3f} s"
                  + (" (truncated)" if info["truncated"] else ""))
        elif args.poses:
            viz.poses_html(html, model)
        else:
            p = viz.solve_pose(model, pose)
            _print_pose(p, model)
            viz.view_html(html, model, pose)
        if args.html:
            print(f"wrote {html}")
        if args.png:
            from ..viewer.browser import screenshot

            shot = screenshot(html, args.png, *size)
            print(f"wrote {shot.path} ({shot.seconds:.1f} s)")
    return 0


def _print_pose(p: Any, model: Any) -> None:
    # a pose outside the range of motion is drawn anyway: solve_closure has warned (one
    # "tawex: warning:" line)
    rud, fe = np.degrees(p.theta_a)
    print(f"pose {p.name}: RUD {rud:g} deg, FE {fe:g} deg; theta_e = "
          f"{np.round(p.theta_e, 6).tolist()} rad; closure residual {p.residual:.2e}")


def _live(args: argparse.Namespace, model: Any, pose: str | list[float]) -> int:
    from .. import viewer as viz

    if args.animate:
        t, q = viz.load_log(args.animate, model)
        with viz.MeshcatScene() as scene:
            viz.build_animation(scene, model, t, q)
            return _serve(scene, args.serve_seconds)
    if not args.poses:
        _print_pose(viz.solve_pose(model, pose), model)
    with viz.live_viewer(model, pose=pose, poses=args.poses) as scene:
        return _serve(scene, args.serve_seconds)


def _serve(scene: Any, seconds: float | None) -> int:
    print(f"meshcat viewer: {scene.url}", flush=True)
    if seconds is None:
        print("(Ctrl+C to stop)", flush=True)
        try:
            while True:
                time.sleep(0.5)
        except KeyboardInterrupt:
            pass
    else:
        time.sleep(max(0.0, seconds))
    return 0
