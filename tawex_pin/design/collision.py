"""Clearance between the exoskeleton and the forearm/hand over a set of closed poses (coal).

The primitives are those written into the URDFs (:mod:`tawex_pin.collision_geometry`); the body
placements come from the batched kinematics (Table 1 chain for the exoskeleton, Eq. 31-33 for
the wrist) in the forearm frame A1 = E1, and every distance is ``coal.distance`` (signed:
negative is a penetration depth). To keep the number of exact queries small, each
(pose, primitive pair) gets a lower bound: that of the bounding spheres
``|c_a - c_b| - r_a - r_b`` for all of them (vectorised over every pair and pose at once), then,
where it does not exclude the pair, the separation bound along a direction found by alternating
projections (support functions of the primitives, see :func:`_separation_bound`), which is
within ~1e-5 m of the distance. The pairs are queried in increasing order of the bound and the
search stops when the bound exceeds the smallest distance found, so the minimum is exactly
coal's minimum over all pairs and poses (typically a handful of queries per wrist instead of
the ~10^5 (pose, pair) combinations).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..description.collision import CHECKED_PAIRS, CollisionShape, collision_shapes
from ..description.params import Params
from .torque import PoseKinematics, pose_kinematics

__all__ = ["Clearance", "body_placements", "min_clearance", "shape_distance"]

CLEARANCE_DECIMALS = 12
"""The clearance is rounded to 1e-12 m. coal's distance for the same primitives and the same
transform bytes differs by ~1e-18..1e-16 m between processes (seen on dask workers against the
parent process: same pair, same pose, same closure bits); the likely cause is Eigen's vectorised
kernels inside coal taking alignment-dependent paths (heap layout differs per process). The
rounding keeps the arrays bitwise identical whatever the executor."""

REFINE_STEPS = 2
"""Alternating projections that aim the separation bound of the (pose, pair) combinations the
first one (one projection) does not exclude: tighter bounds, fewer exact queries."""

REFINE_BATCH = 256
"""Those combinations are refined in batches of this many, in increasing order of the first
bound, until the bounds exceed the smallest distance found (usually after the first batch)."""

BOUND_MARGIN = 1e-5
"""Safety margin [m] subtracted from every lower bound before it prunes an exact query: it
covers coal's own tolerance (GJK/EPA stop at a relative 1e-6; cylinder-box distances were seen
~3e-8 m above the true one), so a pruned pair can never hold coal's minimum."""

_EXO_CHAIN = ("pan", "link1", "link2", "link3", "link4", "link_joint")


def body_placements(params: Params, theta_a: np.ndarray, theta_e: np.ndarray,
                    kin: PoseKinematics | None = None
                    ) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Placements in A1 (= E1) of the ten bodies at closed poses.

    Args:
        params: Parameters.
        theta_a: ``(N, 2)`` wrist configurations [rad].
        theta_e: ``(N, 6)`` closed exoskeleton joint angles [rad].
        kin: :func:`~.torque.pose_kinematics` of these poses, if already computed.

    Returns:
        ``{body: (R (N, 3, 3), p (N, 3) [m])}``.
    """
    theta_a = np.asarray(theta_a, float)
    kin = kin if kin is not None else pose_kinematics(params, theta_a, theta_e)
    n = theta_a.shape[0]
    eye = np.broadcast_to(np.eye(3), (n, 3, 3))
    zero = np.zeros((n, 3))
    out = {"forearm": (eye, zero), "exo_base": (eye, zero)}
    out["carpal"] = kin.carpal
    out["hand"] = kin.hand
    R_L, p_L, _, _ = kin.exo_frames
    for k, name in enumerate(_EXO_CHAIN):
        out[name] = (R_L[:, k], p_L[:, k])
    return out


def _shape_terms(s: CollisionShape) -> tuple[float, float, float, float, float]:
    """``(h_x, h_y, h_z, r, ρ)`` of ``s`` as a Minkowski sum box ⊕ ball ⊕ disk about its centre.

    Box: half edges; sphere: ball ``r``; capsule: segment ``h_z`` ⊕ ball ``r``; cylinder:
    segment ``h_z`` ⊕ disk ``ρ`` in the local x-y plane. Every primitive is convex and
    symmetric about its centre, with support function (unit ``n``, ``m = Rᵀn``)
    ``h(n) = Σ h_i |m_i| + r + ρ √(m_x² + m_y²)`` and a closed-form projection.
    """
    if s.shape == "box":
        assert s.size is not None
        hx, hy, hz = (0.5 * float(x) for x in s.size)
        return hx, hy, hz, 0.0, 0.0
    if s.shape == "sphere":
        return 0.0, 0.0, 0.0, s.radius, 0.0
    if s.shape == "capsule":
        return 0.0, 0.0, 0.5 * s.length, s.radius, 0.0
    return 0.0, 0.0, 0.5 * s.length, 0.0, s.radius


def _project(T: np.ndarray, E: np.ndarray, c: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Closest points to ``x (3, M)`` in placed primitives: the exact Euclidean projection.

    Args:
        T: ``(5, M)`` :func:`_shape_terms` per column.
        E: ``(3, 3, M)`` world axes (``E[:, j]`` is local axis ``j``).
        c: ``(3, M)`` world centres.
        x: ``(3, M)`` points.
    """
    loc = np.einsum("ijm,im->jm", E, x - c)
    q = np.minimum(np.maximum(loc, -T[:3]), T[:3])
    d = loc - q
    nd = np.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
    nxy = np.sqrt(d[0] * d[0] + d[1] * d[1])
    with np.errstate(divide="ignore", invalid="ignore"):
        s_ball = np.where(nd > T[3], T[3] / nd, 1.0)
        s_disk = np.where(nxy > T[4], T[4] / nxy, 1.0)
    q += d * np.where(T[3] > 0.0, s_ball, 0.0)
    q[:2] += d[:2] * np.where(T[4] > 0.0, s_disk, 0.0)
    return c + np.einsum("ijm,jm->im", E, q)


def _support(T: np.ndarray, E: np.ndarray, n: np.ndarray) -> np.ndarray:
    """Support function ``max_{x in shape} n·(x - c)`` of centred primitives for unit ``n``
    (``(3, M)``; ``T``, ``E`` as in :func:`_project`)."""
    m = np.einsum("ijm,im->jm", E, n)
    return (T[0] * np.abs(m[0]) + T[1] * np.abs(m[1]) + T[2] * np.abs(m[2]) + T[3]
            + T[4] * np.sqrt(m[0] * m[0] + m[1] * m[1]))


def _separation_bound(Ta: np.ndarray, Ea: np.ndarray, ca: np.ndarray, Tb: np.ndarray,
                      Eb: np.ndarray, cb: np.ndarray, steps: int = 0) -> np.ndarray:
    """Lower bound of the signed distance between placed primitive pairs (one per column) [m].

    For any unit ``n``, ``n·(c_b - c_a) - h_a(n) - h_b(n)`` is a lower bound of the signed
    distance of two convex sets (separated: the gap of their projections on ``n``; overlapping:
    minus the overlap along ``n``, at least minus the penetration depth). ``n`` comes from
    the projection of ``c_a`` on ``b`` followed by ``steps`` alternating projections (towards the
    closest points, where the bound is the distance itself); the centre direction where they
    meet. Arrays as in :func:`_project`, ``a`` then ``b``.
    """
    a = ca
    for _ in range(steps):
        b = _project(Tb, Eb, cb, a)
        a = _project(Ta, Ea, ca, b)
    n = _project(Tb, Eb, cb, a) - a
    norm = np.sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2])
    met = norm < 1e-12
    if np.any(met):
        n[:, met] = (cb - ca)[:, met]
        norm[met] = np.sqrt(np.sum(n[:, met] ** 2, axis=0))
    with np.errstate(divide="ignore", invalid="ignore"):
        n = n / norm
        g = cb - ca
        lb = (n[0] * g[0] + n[1] * g[1] + n[2] * g[2]) - _support(Ta, Ea, n) \
            - _support(Tb, Eb, n)
    return np.where(np.isfinite(lb), lb, -np.inf)  # coincident centres: no bound


def _segment_box_bound(Ta: np.ndarray, ua: np.ndarray, ca: np.ndarray, Tb: np.ndarray,
                       Eb: np.ndarray, cb: np.ndarray) -> np.ndarray:
    """:func:`_separation_bound` with ``steps=0`` for a segment-type ``a`` (capsule or
    cylinder: ``h_x = h_y = 0``, world axis ``ua (3, M)``) and a box ``b``, in fewer
    operations (the same bound); NaN where ``c_a`` lies inside the box (no direction)."""
    loc = np.einsum("ijm,im->jm", Eb, ca - cb)  # c_a in the box frame
    dl = loc - np.minimum(np.maximum(loc, -Tb[:3]), Tb[:3])  # from the box's closest point
    nd = np.sqrt(dl[0] * dl[0] + dl[1] * dl[1] + dl[2] * dl[2])
    u = np.einsum("ijm,im->jm", Eb, ua)
    with np.errstate(divide="ignore", invalid="ignore"):
        m = (u[0] * dl[0] + u[1] * dl[1] + u[2] * dl[2]) / nd  # a's axis along -n
        gap = ((dl[0] * loc[0] + dl[1] * loc[1] + dl[2] * loc[2])
               - (Tb[0] * np.abs(dl[0]) + Tb[1] * np.abs(dl[1]) + Tb[2] * np.abs(dl[2]))) / nd
        lb = gap - Ta[2] * np.abs(m) - Ta[3] - Ta[4] * np.sqrt(np.maximum(1.0 - m * m, 0.0))
    return np.where(nd > 1e-12, lb, np.nan)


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


def _placed(pl: dict[str, tuple[np.ndarray, np.ndarray]], shapes: list[CollisionShape]
            ) -> tuple[np.ndarray, np.ndarray]:
    """World axes ``(9, S * N)`` (row ``3 i + j``: component ``i`` of local axis ``j``) and
    centres ``(3, S, N)`` of the primitives, column ``k N + pose`` for primitive ``k`` (for
    the bounds only; the exact queries build their transforms pose by pose)."""
    n = next(iter(pl.values()))[1].shape[0]
    E = np.empty((3, 3, len(shapes), n))
    C = np.empty((3, len(shapes), n))
    flat: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    for k, s in enumerate(shapes):
        if s.body not in flat:
            R, p = pl[s.body]
            flat[s.body] = (np.ascontiguousarray(np.broadcast_to(R, (n, 3, 3))).reshape(3 * n, 3),
                            p)
        R2, p = flat[s.body]
        E[:, :, k] = (R2 @ s.rotation).reshape(n, 3, 3).transpose(1, 2, 0)
        C[:, k] = (p + (R2 @ s.translation).reshape(n, 3)).T
    return E.reshape(9, -1), C


def min_clearance(params: Params, theta_a: np.ndarray, theta_e: np.ndarray,
                  shapes: dict[str, list[CollisionShape]] | None = None,
                  placements: dict[str, tuple[np.ndarray, np.ndarray]] | None = None
                  ) -> Clearance:
    """Smallest distance between exoskeleton and skin primitives over ``N`` closed poses.

    Every (pose, primitive pair) gets a lower bound: first that of the bounding spheres,
    then, where that does not exclude the pair, the separation bound of
    :func:`_separation_bound` (within ~1e-5 m of the distance for separated primitives). The
    exact ``coal`` queries run in increasing order of the bound (minus :data:`BOUND_MARGIN`)
    and stop when the bound exceeds the smallest distance found, so the result is coal's
    minimum over all pairs and poses (a brute-force test checks it).

    Args:
        params: Parameters (geometry of the primitives and kinematics).
        theta_a: ``(N, 2)`` wrist configurations [rad], ``N >= 1``.
        theta_e: ``(N, 6)`` closed exoskeleton angles [rad].
        shapes: Primitives (default :func:`collision_shapes` of ``params``).
        placements: :func:`body_placements` of these poses, if already computed.

    Raises:
        ValueError: no poses (a programming error; callers check first).
    """
    import coal

    theta_a = np.atleast_2d(np.asarray(theta_a, float))
    if theta_a.shape[0] == 0:
        raise ValueError("min_clearance needs at least one pose")
    sh = shapes if shapes is not None else collision_shapes(params)
    pl = placements if placements is not None else body_placements(params, theta_a, theta_e)
    pairs: list[tuple[CollisionShape, CollisionShape]] = [
        (a, b) for be, bh in CHECKED_PAIRS for a in sh[be] for b in sh[bh]]
    exo: dict[int, int] = {}
    hum: dict[int, int] = {}
    for a, b in pairs:
        exo.setdefault(id(a), len(exo))
        hum.setdefault(id(b), len(hum))
    ia = np.array([exo[id(a)] for a, _ in pairs])
    ib = np.array([hum[id(b)] for _, b in pairs])
    prims = list({id(a): a for a, _ in pairs}.values()) + list({id(b): b for _, b in pairs}
                                                                 .values())
    ne = len(exo)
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

    # 1) bounding spheres for every (pair, pose), and a first exact distance (an upper bound)
    E, C = _placed(pl, prims)
    n = theta_a.shape[0]
    radius = np.array([s.bounding_radius() for s in prims])
    Ce, Ch = C[:, :ne], C[:, ne:]
    d2 = (np.einsum("ien,ien->en", Ce, Ce)[:, None] + np.einsum("ihn,ihn->hn", Ch, Ch)[None]
          - 2.0 * np.einsum("ien,ihn->ehn", Ce, Ch))
    crude = (np.sqrt(np.maximum(d2[ia, ib], 0.0))
             - (radius[ia] + radius[ne + ib])[:, None]).ravel()  # index j * n + pose
    first = np.argpartition(crude, 3)[:4] if crude.size > 4 else np.arange(crude.size)
    for flat in first[np.argsort(crude[first], kind="stable")]:
        exact(int(flat) % n, int(flat) // n)
    # 2) separation bounds (one projection) where the spheres do not exclude the pair, and
    #    exact queries at the smallest of them (a better upper bound)
    terms = np.array([_shape_terms(s) for s in prims]).T
    sel = np.flatnonzero(crude - BOUND_MARGIN <= best)
    lb = crude[sel] - BOUND_MARGIN
    ii, jj = sel % n, sel // n
    box = np.array([s.shape == "box" for s in prims])
    segment = np.array([s.shape in ("capsule", "cylinder") for s in prims])
    C = C.reshape(3, -1)  # column k * n + pose, like E

    def cols(X: np.ndarray, k: np.ndarray, i: np.ndarray) -> np.ndarray:
        return np.take(X, k * n + i, axis=1)

    def bound(rows: np.ndarray, steps: int) -> np.ndarray:
        """:func:`_separation_bound` of the candidates ``rows``."""
        ra, rb, ri = ia[jj[rows]], ne + ib[jj[rows]], ii[rows]
        return _separation_bound(
            np.take(terms, ra, axis=1), cols(E, ra, ri).reshape(3, 3, -1), cols(C, ra, ri),
            np.take(terms, rb, axis=1), cols(E, rb, ri).reshape(3, 3, -1), cols(C, rb, ri),
            steps)

    ka, kb = ia[jj], ne + ib[jj]
    sep = np.full(ka.size, np.nan)
    fast = np.flatnonzero(box[kb] & segment[ka])
    if fast.size:
        fa, fb, fi = ka[fast], kb[fast], ii[fast]
        sep[fast] = _segment_box_bound(np.take(terms, fa, axis=1), cols(E[2::3], fa, fi),
                                       cols(C, fa, fi), np.take(terms, fb, axis=1),
                                       cols(E, fb, fi).reshape(3, 3, -1), cols(C, fb, fi))
    rest = np.flatnonzero(np.isnan(sep))
    if rest.size:
        sep[rest] = bound(rest, 0)
    lb = np.maximum(lb, sep - BOUND_MARGIN)
    if lb.size:
        few = np.argpartition(lb, min(3, lb.size - 1))[:4]
        for k in few[np.argsort(lb[few], kind="stable")]:
            exact(int(ii[k]), int(jj[k]))
        lb[few] = np.inf  # known exactly now
    # 3) in increasing order of that bound, batches of REFINE_BATCH get REFINE_STEPS more
    #    projections; exact distances in order of the refined bound, until the bounds exceed
    #    the smallest distance found
    cand = np.flatnonzero(lb <= best)
    order = cand[np.argsort(lb[cand], kind="stable")]
    for start in range(0, order.size, REFINE_BATCH):
        batch = order[start:start + REFINE_BATCH]
        batch = batch[lb[batch] <= best]
        if batch.size == 0:
            break
        fine = np.maximum(lb[batch], bound(batch, REFINE_STEPS) - BOUND_MARGIN)
        for k in np.argsort(fine, kind="stable"):
            if fine[k] > best:
                break
            exact(int(ii[batch[k]]), int(jj[batch[k]]))
    a, b = pairs[best_at[1]]
    return Clearance(distance=float(np.round(best, CLEARANCE_DECIMALS)), pose_index=best_at[0],
                     exo_shape=f"{a.body}/{a.name}", human_shape=f"{b.body}/{b.name}",
                     queries=queries)
