"""Clearance between the exoskeleton and the forearm/hand over a set of closed poses (coal).

The primitives are those written into the URDFs (:mod:`tawex_pin.collision_geometry`); the body
placements come from the batched kinematics (Table 1 chain for the exoskeleton, Eq. 31-33 for
the wrist) in the forearm frame A1 = E1, and every distance is ``coal.distance`` (signed:
negative is a penetration depth). To keep the number of exact queries small, each
(pose, primitive pair) gets the lower bound ``|c_a - c_b| - r_a - r_b`` of its bounding spheres;
the pairs are queried in increasing order of the bound and the search stops when the bound
exceeds the smallest distance found, so the minimum is exact.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..description.collision import CHECKED_PAIRS, CollisionShape, collision_shapes
from ..description.params import Params
from ..kinematics.exo import exo_joint_frames
from ..kinematics.wrist import wrist_carpal_transform, wrist_transform

__all__ = ["Clearance", "body_placements", "min_clearance", "shape_distance"]

CLEARANCE_DECIMALS = 12
"""The clearance is rounded to 1e-12 m. coal's distance for the same primitives and the same
transform bytes differs by ~1e-18..1e-16 m between processes (seen on dask workers against the
parent process: same pair, same pose, same closure bits); the likely cause is Eigen's vectorised
kernels inside coal taking alignment-dependent paths (heap layout differs per process). The
rounding keeps the arrays bitwise identical whatever the executor."""

SAMPLE_SPACING = 0.005
"""Spacing of the samples along an exoskeleton primitive's axis for the lower bounds [m]."""

_EXO_CHAIN = ("pan", "link1", "link2", "link3", "link4", "link_joint")


def body_placements(params: Params, theta_a: np.ndarray, theta_e: np.ndarray
                    ) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Placements in A1 (= E1) of the ten bodies at closed poses.

    Args:
        params: Parameters.
        theta_a: ``(N, 2)`` wrist configurations [rad].
        theta_e: ``(N, 6)`` closed exoskeleton joint angles [rad].

    Returns:
        ``{body: (R (N, 3, 3), p (N, 3) [m])}``.
    """
    theta_a = np.asarray(theta_a, float)
    n = theta_a.shape[0]
    eye = np.broadcast_to(np.eye(3), (n, 3, 3))
    zero = np.zeros((n, 3))
    out = {"forearm": (eye, zero), "exo_base": (eye, zero)}
    out["carpal"] = wrist_carpal_transform(params.wrist, theta_a)
    out["hand"] = wrist_transform(params.wrist, theta_a)
    R_L, p_L, _, _ = exo_joint_frames(params.exo, np.asarray(theta_e, float))
    for k, name in enumerate(_EXO_CHAIN):
        out[name] = (R_L[:, k], p_L[:, k])
    return out


def _axis_segment(s: CollisionShape) -> tuple[float, float]:
    """Half-length of the axis segment and radius of the ball swept along it, covering ``s``."""
    if s.shape in ("capsule", "cylinder"):
        return 0.5 * s.length, s.radius
    return 0.0, s.bounding_radius()


def _point_distance(s: CollisionShape, R: np.ndarray, p: np.ndarray, X: np.ndarray
                    ) -> np.ndarray:
    """Lower bound of the distance from points ``X (N, k, 3)`` to the placed primitive ``s``.

    Exact for a box and a sphere; the distance to the capsule containing a cylinder.
    """
    Rs = R @ s.rotation  # (N, 3, 3)
    c = p + R @ s.translation  # (N, 3)
    local = (X - c[:, None, :]) @ Rs  # X in the primitive frame
    if s.shape == "box":
        assert s.size is not None
        q = np.abs(local) - 0.5 * s.size
        return np.linalg.norm(np.maximum(q, 0.0), axis=-1)
    if s.shape in ("cylinder", "capsule"):
        z = np.clip(local[..., 2], -0.5 * s.length, 0.5 * s.length)
        d = local.copy()
        d[..., 2] -= z
        return np.linalg.norm(d, axis=-1) - s.radius
    return np.linalg.norm(local, axis=-1) - s.bounding_radius()


def _lower_bound(a: CollisionShape, pose_a: tuple[np.ndarray, np.ndarray], b: CollisionShape,
                 pose_b: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    """Per pose a lower bound of the distance between ``a`` (sampled) and ``b`` [m]."""
    half, r = _axis_segment(a)
    k = max(1, int(np.ceil(2.0 * half / SAMPLE_SPACING)) + 1)
    t = np.linspace(-half, half, k) if k > 1 else np.zeros(1)
    h = 2.0 * half / (k - 1) if k > 1 else 0.0
    R, p = pose_a
    axis = (R @ a.rotation)[..., :, 2]  # (N, 3)
    c = p + R @ a.translation
    X = c[:, None, :] + t[None, :, None] * axis[:, None, :]
    return np.min(_point_distance(b, *pose_b, X), axis=-1) - 0.5 * h - r


def shape_distance(a: CollisionShape, Ra: np.ndarray, pa: np.ndarray, b: CollisionShape,
                   Rb: np.ndarray, pb: np.ndarray) -> float:
    """Signed ``coal`` distance [m] between two primitives placed by their bodies' poses."""
    import coal

    Ta = coal.Transform3s(Ra @ a.rotation, pa + Ra @ a.translation)
    Tb = coal.Transform3s(Rb @ b.rotation, pb + Rb @ b.translation)
    res = coal.DistanceResult()
    return float(coal.distance(a.coal_geometry(), Ta, b.coal_geometry(), Tb,
                               coal.DistanceRequest(), res))


@dataclass(frozen=True)
class Clearance:
    """Smallest exoskeleton-to-skin distance over a set of poses."""

    distance: float
    """Smallest signed distance [m] (negative: penetration), rounded to
    :data:`CLEARANCE_DECIMALS` decimals."""
    pose_index: int
    """Index of the pose where it occurs."""
    exo_shape: str
    """``body/primitive`` on the exoskeleton side."""
    human_shape: str
    """``body/primitive`` on the forearm/hand side."""
    queries: int
    """Number of exact ``coal`` queries made."""


def min_clearance(params: Params, theta_a: np.ndarray, theta_e: np.ndarray,
                  shapes: dict[str, list[CollisionShape]] | None = None) -> Clearance:
    """Smallest distance between exoskeleton and skin primitives over ``N`` closed poses.

    Args:
        params: Parameters (geometry of the primitives and kinematics).
        theta_a: ``(N, 2)`` wrist configurations [rad], ``N >= 1``.
        theta_e: ``(N, 6)`` closed exoskeleton angles [rad].
        shapes: Primitives (default :func:`collision_shapes` of ``params``).

    Raises:
        ValueError: no poses (a programming error; callers check first).
    """
    import coal

    theta_a = np.atleast_2d(np.asarray(theta_a, float))
    if theta_a.shape[0] == 0:
        raise ValueError("min_clearance needs at least one pose")
    sh = shapes if shapes is not None else collision_shapes(params)
    pl = body_placements(params, theta_a, theta_e)
    pairs: list[tuple[CollisionShape, CollisionShape]] = [
        (a, b) for be, bh in CHECKED_PAIRS for a in sh[be] for b in sh[bh]]
    geoms: dict[int, Any] = {}
    req = coal.DistanceRequest()
    res = coal.DistanceResult()
    queries = 0
    best = np.inf
    best_at = (0, 0)

    def exact(i: int, j: int) -> None:
        nonlocal best, best_at, queries
        a, b = pairs[j]
        for s in (a, b):
            if id(s) not in geoms:
                geoms[id(s)] = s.coal_geometry()
        Ra, pa = pl[a.body]
        Rb, pb = pl[b.body]
        Ta = coal.Transform3s(Ra[i] @ a.rotation, pa[i] + Ra[i] @ a.translation)
        Tb = coal.Transform3s(Rb[i] @ b.rotation, pb[i] + Rb[i] @ b.translation)
        res.clear()
        d = float(coal.distance(geoms[id(a)], Ta, geoms[id(b)], Tb, req, res))
        queries += 1
        if d < best:
            best, best_at = d, (i, j)

    # 1) bounding spheres: a crude bound, and a first exact distance (an upper bound of the min)
    centres = {id(s): pl[s.body][1] + pl[s.body][0] @ s.translation
               for be, bh in CHECKED_PAIRS for s in (*sh[be], *sh[bh])}
    crude = np.stack([np.linalg.norm(centres[id(a)] - centres[id(b)], axis=-1)
                      - a.bounding_radius() - b.bounding_radius() for a, b in pairs], axis=-1)
    for flat in np.argsort(crude, axis=None, kind="stable")[:4]:
        exact(*divmod(int(flat), len(pairs)))
    # 2) sampled bounds where the crude one does not exclude the pair
    cand_lb, cand_i, cand_j = [], [], []
    for j, (a, b) in enumerate(pairs):
        rows = np.flatnonzero(crude[:, j] <= best)
        if rows.size == 0:
            continue
        pa = (pl[a.body][0][rows], pl[a.body][1][rows])
        pb = (pl[b.body][0][rows], pl[b.body][1][rows])
        lbj = _lower_bound(a, pa, b, pb)
        keep = lbj <= best
        cand_lb.append(lbj[keep])
        cand_i.append(rows[keep])
        cand_j.append(np.full(int(keep.sum()), j))
    # 3) exact distances in increasing order of the bound, until the bound exceeds the min
    if cand_lb:
        lb = np.concatenate(cand_lb)
        ii = np.concatenate(cand_i)
        jj = np.concatenate(cand_j)
        for k in np.argsort(lb, kind="stable"):
            if lb[k] > best:
                break
            exact(int(ii[k]), int(jj[k]))
    a, b = pairs[best_at[1]]
    return Clearance(distance=float(np.round(best, CLEARANCE_DECIMALS)), pose_index=best_at[0],
                     exo_shape=f"{a.body}/{a.name}", human_shape=f"{b.body}/{b.name}",
                     queries=queries)
