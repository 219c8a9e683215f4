"""Replay of a simulation log in the 3D view (paper Fig. 10-13 runs).

A log (:class:`~tawex_pin.simulation.log.SimulationLog` NPZ) is checked (closed, same model)
and resampled to the frame rate, then played as a meshcat animation, live or in a static page.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from ..description.params import Params
from ..exceptions import DataError
from ..model import TawexModel
from .scene import (
    MeshcatScene,
    _meshcat,
    _model,
    _write,
    caption_of,
    scene_points,
    visual_model,
)

__all__ = ["animation_html", "build_animation", "load_log"]


#: Largest closure error [m and rad] of a replayed configuration (E1 on A1, E2 on A2); the
#: simulator stops a run at 1e-4.
LOG_CLOSURE_TOL = 1e-3


def load_log(path: str | Path, model: TawexModel) -> tuple[np.ndarray, np.ndarray]:
    """Read ``(t, q)`` from a simulation log (NPZ).

    Accepted keys: ``t`` (N) [s] and either ``q`` (N x nq Pinocchio configurations) or
    ``theta_a`` (N x 2) with ``theta_e`` (N x 6) (both bases then at the identity).
    Every configuration must be closed for the model's parameters (E1 on A1 and E2 on A2
    within :data:`LOG_CLOSURE_TOL`): a log of another preset, or one that is not a
    configuration log at all, is refused rather than drawn as a broken assembly.

    Raises:
        DataError: missing file or keys, non-numeric arrays, wrong shapes, non-finite values,
            zero quaternions, decreasing time, or configurations that are not closed.
    """
    p = Path(path)
    if not p.is_file():
        raise DataError(f"simulation log {p} not found")
    try:
        with np.load(p, allow_pickle=False) as z:
            data = {k: np.asarray(z[k]) for k in z.files}
    except Exception as exc:
        raise DataError(f"{p}: not a readable NPZ file ({exc})") from exc
    if "t" not in data:
        raise DataError(f"{p}: no 't' array (keys: {sorted(data)}); a simulation log needs "
                        "'t' and 'q' (or 'theta_a' and 'theta_e')")

    def numeric(key: str) -> np.ndarray:
        try:
            return np.asarray(data[key], dtype=float)
        except (TypeError, ValueError) as exc:
            raise DataError(f"{p}: '{key}' is not numeric ({data[key].dtype})") from exc

    t = numeric("t").reshape(-1)
    nq = model.model.nq
    if "q" in data:
        q = numeric("q")
        if q.ndim != 2 or q.shape[1] != nq:
            raise DataError(f"{p}: 'q' has shape {q.shape}, expected (N, {nq})")
    elif "theta_a" in data and "theta_e" in data:
        ta = numeric("theta_a")
        te = numeric("theta_e")
        if ta.ndim != 2 or ta.shape[1] != 2 or te.shape != (ta.shape[0], 6):
            raise DataError(f"{p}: 'theta_a' {ta.shape} / 'theta_e' {te.shape} must be "
                            "(N, 2) / (N, 6)")
        q = np.stack([model.q_from(a, e) for a, e in zip(ta, te, strict=True)]) if len(ta) \
            else np.zeros((0, nq))
    else:
        raise DataError(f"{p}: no 'q' array (keys: {sorted(data)}); a simulation log needs "
                        "'t' and 'q' (or 'theta_a' and 'theta_e')")
    if q.shape[0] != t.shape[0]:
        raise DataError(f"{p}: 't' has {t.shape[0]} samples but 'q' has {q.shape[0]}")
    if t.shape[0] < 1:
        raise DataError(f"{p}: the log is empty")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(q))):
        raise DataError(f"{p}: the log has non-finite values")
    if np.any(np.diff(t) < 0):
        raise DataError(f"{p}: 't' is not increasing")
    for sl in (model.q_forearm, model.q_exo_base):
        norms = np.linalg.norm(q[:, sl.start + 3:sl.start + 7], axis=1)
        k = int(np.argmin(norms))
        if norms[k] < 0.5:
            raise DataError(f"{p}: sample {k}: a base quaternion has norm {norms[k]:.3g} "
                            "(not a rotation)")
    k, err = _worst_closure(model, q)
    if err > LOG_CLOSURE_TOL:
        raise DataError(f"{p}: sample {k} (t = {t[k]:.6g} s) is not a closed configuration of "
                        f"these parameters (closure error {err:.3g} m/rad > "
                        f"{LOG_CLOSURE_TOL:g}); a log of another preset, or not a "
                        "configuration log?")
    return t, q


def _worst_closure(model: TawexModel, q: np.ndarray) -> tuple[int, float]:
    """Sample index and value of the largest fixture error (E1-A1, E2-A2) of ``q`` (N x nq)."""
    import pinocchio as pin

    data = model.model.createData()
    ids = model.frame_ids
    worst, k_worst = -1.0, 0
    for k, qk in enumerate(q):
        pin.framesForwardKinematics(model.model, data, _normalised(model, qk))
        for a, b in (("E1", "A1"), ("E2", "A2")):
            M = data.oMf[ids[a]].actInv(data.oMf[ids[b]])
            err = max(float(np.linalg.norm(M.translation)),
                      float(np.linalg.norm(pin.log3(M.rotation))))
            if err > worst:
                worst, k_worst = err, k
    return k_worst, worst


def _normalised(model: TawexModel, q: np.ndarray) -> np.ndarray:
    q = np.array(q, dtype=float, copy=True)
    for sl in (model.q_forearm, model.q_exo_base):
        quat = q[sl.start + 3:sl.start + 7]
        n = np.linalg.norm(quat)
        q[sl.start + 3:sl.start + 7] = quat / n if n > 0 else [0.0, 0.0, 0.0, 1.0]
    return q


def _resample(t: np.ndarray, fps: float, max_frames: int) -> np.ndarray:
    """Indices of the log samples shown at each animation frame (latest sample at or before)."""
    duration = float(t[-1] - t[0])
    n = max(1, min(max_frames, math.floor(duration * fps) + 1))
    times = t[0] + np.arange(n) / fps
    return np.clip(np.searchsorted(t, times + 1e-12, side="right") - 1, 0, len(t) - 1)


def build_animation(scene: MeshcatScene, model: TawexModel, t: np.ndarray, q: np.ndarray,
                    fps: float = 30.0, max_frames: int = 900, repetitions: int = 1
                    ) -> dict[str, Any]:
    """Draw the assembly and attach a meshcat animation replaying ``q(t)`` in real time.

    Frames are taken at ``fps`` (at most ``max_frames``; a longer log is cut, the returned
    summary says so). The camera frames every pose of the replay.
    """
    meshcat = _meshcat()
    import pinocchio as pin

    idx = _resample(t, fps, max_frames)
    gm = visual_model(model)
    q0 = _normalised(model, q[idx[0]])
    viz = scene.add_assembly(model, q0, "replay", gm=gm)
    step = max(1, len(idx) // 40)
    scene.include_points(scene_points(model, gm, [_normalised(model, q[i]) for i in idx[::step]]))
    anim = meshcat.animation.Animation(default_framerate=fps)
    data = model.model.createData()
    gdata = pin.GeometryData(gm)
    paths = [viz.node_name(go) for go in gm.geometryObjects]
    for frame, i in enumerate(idx):
        pin.forwardKinematics(model.model, data, _normalised(model, q[i]))
        pin.updateGeometryPlacements(model.model, data, gm, gdata)
        with anim.at_frame(scene.vis, frame) as f:
            for k, path in enumerate(paths):
                f[path].set_transform(gdata.oMg[k].homogeneous)
    scene.vis.set_animation(anim, play=True, repetitions=repetitions)
    cam = scene.frame_camera()
    shown = float(t[idx[-1]] - t[0])
    return {"frames": len(idx), "fps": fps, "duration_shown": shown,
            "duration_log": float(t[-1] - t[0]), "truncated": bool(shown < t[-1] - t[0] - 1 / fps),
            **cam}


def animation_html(npz_path: str | Path, path: str | Path,
                   params: Params | TawexModel | None = None, fps: float = 30.0,
                   max_frames: int = 900) -> tuple[Path, dict[str, Any]]:
    """Write a static HTML replaying a simulation log (see :func:`load_log`) as an animation.

    Returns:
        The path written and a summary (frames, fps, durations, camera).
    """
    model = _model(params)
    t, q = load_log(npz_path, model)
    with MeshcatScene(live=False) as scene:
        info = build_animation(scene, model, t, q, fps, max_frames)
        return _write(path, scene.static_html(caption=caption_of(model))), info
