"""Input-Jacobian measures and workspace maps (paper Sec. 4.1, Eq. 34, Fig. 5).

For each wrist configuration the closure is solved and ``J_eps_u`` (2x2,
:func:`~tawex_pin.kinematics.input_jacobian`) evaluated. Reported per point:

- the eigenvalues ``κ_1, κ_2`` of ``J_eps_u`` (``|κ_1| <= |κ_2|``, moduli: they may be a complex
  pair), the paper's ratio ``γ = |κ_1| / |κ_2|`` (Eq. 34) and ``|κ_1|``;
- the singular values ``σ_max >= σ_min`` and ``σ_min / σ_max``: a complex eigenvalue pair gives
  ``γ = 1`` whatever the conditioning, so the singular values are the honest measure.

The circumduction envelope (conventions): ``(FE/65°)² + (RUD/r)² <= 1`` with ``r = 25°`` on the
radial side (RUD >= 0) and ``40°`` on the ulnar side.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..checks import check_memory
from ..description.params import Params, WristParams
from ..exceptions import ParameterError
from ..fileio import load_npz, save_npz
from . import closed_form as _cf
from .closure import resolve_closure_method, solve_closure, solve_closure_grid
from .continuation import solve_closure_grids

__all__ = [
    "FIG5_CASES",
    "GAMMA_POOR",
    "KAPPA1_POOR",
    "PointAnalysis",
    "WorkspaceMap",
    "envelope_radius",
    "fig5_maps",
    "jacobian_metrics",
    "point_analysis",
    "singular_values_2x2",
    "workspace_map",
    "workspace_maps",
]

BYTES_PER_POINT = 4096
"""Memory per grid point of :func:`workspace_map`, an upper estimate [bytes] (the batched
closure holds several 6x6 and 6x2 arrays per point)."""

GAMMA_POOR = 0.5
"""The paper's ``γ`` contour separating inadequate control conditions."""
KAPPA1_POOR = 0.25
"""The paper's ``|κ_1|`` threshold of the singular vicinity."""

#: Fig. 5 cases: (c_a, d_y,5 [m], d_x,6 [m]).
FIG5_CASES: dict[str, dict[str, float]] = {
    "a": {"wrist.c_a": 0.0, "exo.d_y5": 0.0, "exo.d_x6": 0.0},
    "b": {"wrist.c_a": 0.0, "exo.d_y5": 0.03, "exo.d_x6": 0.01},
    "c": {"wrist.c_a": 1.0, "exo.d_y5": 0.0, "exo.d_x6": 0.0},
    "d": {"wrist.c_a": 1.0, "exo.d_y5": 0.03, "exo.d_x6": 0.01},
}


def jacobian_metrics(J: np.ndarray) -> dict[str, np.ndarray]:
    """Eigen- and singular-value measures of ``(..., 2, 2)`` input Jacobians (Eq. 34).

    Returns:
        Dict of arrays: ``eigenvalues`` (complex, sorted by modulus), ``eigenvalues_abs``,
        ``gamma``, ``kappa1`` (= ``|κ_1|``), ``complex_pair``, ``singular_values`` (descending),
        ``sigma_ratio``.
    """
    J = np.asarray(J, dtype=float)
    tr = J[..., 0, 0] + J[..., 1, 1]
    det = J[..., 0, 0] * J[..., 1, 1] - J[..., 0, 1] * J[..., 1, 0]
    disc = (tr * 0.5) ** 2 - det
    root = np.sqrt(disc.astype(complex))
    lam = np.stack([tr * 0.5 - root, tr * 0.5 + root], axis=-1)
    order = np.argsort(np.abs(lam), axis=-1)
    lam = np.take_along_axis(lam, order, axis=-1)
    lam_abs = np.abs(lam)
    with np.errstate(divide="ignore", invalid="ignore"):
        gamma = np.where(lam_abs[..., 1] > 0, lam_abs[..., 0] / lam_abs[..., 1], 0.0)
    s = singular_values_2x2(J)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(s[..., 0] > 0, s[..., 1] / s[..., 0], 0.0)
    return {
        "eigenvalues": lam,
        "eigenvalues_abs": lam_abs,
        "gamma": gamma,
        "kappa1": lam_abs[..., 0],
        "complex_pair": disc < 0,
        "singular_values": s,
        "sigma_ratio": ratio,
    }


def singular_values_2x2(J: np.ndarray) -> np.ndarray:
    """Singular values ``(σ_max, σ_min)`` of ``(..., 2, 2)`` matrices in closed form.

    ``σ_max = (hypot(a+d, c-b) + hypot(a-d, b+c)) / 2`` and ``σ_min = |det| / σ_max`` (no
    cancellation for ill-conditioned matrices); 0 for a zero matrix.
    """
    J = np.asarray(J, dtype=float)
    a, b, c, d = J[..., 0, 0], J[..., 0, 1], J[..., 1, 0], J[..., 1, 1]
    smax = 0.5 * (np.hypot(a + d, c - b) + np.hypot(a - d, b + c))
    with np.errstate(divide="ignore", invalid="ignore"):
        smin = np.where(smax > 0, np.abs(a * d - b * c) / smax, 0.0)
    return np.stack([smax, smin], axis=-1)


@dataclass(frozen=True)
class PointAnalysis:
    """The input-Jacobian measures at one wrist configuration (Eq. 28, 34)."""

    theta_a: np.ndarray
    """Wrist configuration [RUD, FE] [rad]."""
    J_eps_u: np.ndarray
    """2x2 input Jacobian (rows actuated joints 1, 2; columns RUD, FE)."""
    eigenvalues_abs: np.ndarray
    """Moduli ``|κ_1| <= |κ_2|`` of its eigenvalues."""
    eigenvalues_complex_pair: bool
    """The eigenvalues are a complex pair (then ``γ = 1`` whatever the conditioning)."""
    gamma: float
    """``γ = |κ_1| / |κ_2|`` (Eq. 34)."""
    kappa1: float
    """``|κ_1|``."""
    singular_values: np.ndarray
    """``σ_max >= σ_min``."""
    sigma_ratio: float
    """``σ_min / σ_max``."""
    theta_e: np.ndarray
    """Closed exoskeleton configuration [rad]."""
    closure_residual: float
    """Closure residual (m and rad mixed)."""

    def to_dict(self) -> dict[str, Any]:
        """The fields as a dict (JSON-ready with :func:`tawex_pin.fileio.jsonable`)."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}


def point_analysis(params: Params, theta_a: np.ndarray) -> PointAnalysis:
    """All measures at one wrist configuration ``θ_a`` = [RUD, FE] [rad].

    Raises:
        ClosureError: when the closure does not exist or is singular there.
    """
    sol = solve_closure(params, np.asarray(theta_a, float))
    J = sol.J_eps_u
    m = jacobian_metrics(J)
    return PointAnalysis(
        theta_a=sol.theta_a, J_eps_u=J, eigenvalues_abs=m["eigenvalues_abs"],
        eigenvalues_complex_pair=bool(m["complex_pair"]), gamma=float(m["gamma"]),
        kappa1=float(m["kappa1"]), singular_values=m["singular_values"],
        sigma_ratio=float(m["sigma_ratio"]), theta_e=sol.theta_e,
        closure_residual=sol.residual)


def envelope_radius(rud: np.ndarray, fe: np.ndarray) -> np.ndarray:
    """Normalised circumduction-envelope radius (<= 1 inside) of ``(rud, fe)`` [rad]."""
    rud = np.asarray(rud, float)
    fe = np.asarray(fe, float)
    r = np.where(rud >= 0, math.radians(25.0), math.radians(40.0))
    return np.sqrt((fe / math.radians(65.0)) ** 2 + (rud / r) ** 2)


@dataclass(frozen=True)
class WorkspaceMap:
    """A workspace map on a RUD x FE grid; 2-D arrays are indexed ``[i_fe, j_rud]``."""

    rud: np.ndarray
    """RUD grid values [rad]."""
    fe: np.ndarray
    """FE grid values [rad]."""
    gamma: np.ndarray
    """``γ`` (Eq. 34); NaN where the closure failed (see ``valid``)."""
    kappa1: np.ndarray
    """``|κ_1|``."""
    sigma_ratio: np.ndarray
    """``σ_min / σ_max`` of ``J_eps_u``."""
    sigma_min: np.ndarray
    """``σ_min`` of ``J_eps_u``."""
    J_eps_u: np.ndarray
    """``(n_fe, n_rud, 2, 2)`` input Jacobians."""
    theta_e: np.ndarray
    """``(n_fe, n_rud, 6)`` closed joint angles [rad]."""
    residual: np.ndarray
    """Closure residual norms."""
    valid: np.ndarray
    """True where the closure converged and is regular."""
    seconds: float
    """Wall-clock time to compute the map [s]."""
    label: str = ""
    """Free text (preset and overrides)."""

    @property
    def envelope(self) -> np.ndarray:
        """Boolean mask of the grid points inside the circumduction envelope."""
        RUD, FE = np.meshgrid(self.rud, self.fe)
        return envelope_radius(RUD, FE) <= 1.0

    def summary(self) -> dict[str, Any]:
        """Summary statistics, with the ones the CLI promises."""
        env = self.envelope & self.valid
        poor = self.valid & ((self.gamma < GAMMA_POOR) | (self.kappa1 < KAPPA1_POOR))
        RUD, FE = np.meshgrid(self.rud, self.fe)
        rad = envelope_radius(RUD, FE)
        n_env = int(env.sum())

        def _min(a: np.ndarray, mask: np.ndarray) -> float | None:
            return float(np.min(a[mask])) if np.any(mask) else None

        return {
            "label": self.label,
            "n_points": int(self.valid.size),
            "n_valid": int(self.valid.sum()),
            "n_invalid": int((~self.valid).sum()),
            "n_points_in_envelope": n_env,
            "seconds": self.seconds,
            "max_closure_residual": _max_or_none(self.residual[self.valid]),
            "min_gamma": _min(self.gamma, self.valid),
            "min_gamma_in_envelope": _min(self.gamma, env),
            "fraction_gamma_below_0.5_in_envelope":
                float(np.mean(self.gamma[env] < GAMMA_POOR)) if n_env else None,
            "min_kappa1": _min(self.kappa1, self.valid),
            "min_kappa1_in_envelope": _min(self.kappa1, env),
            "fraction_kappa1_below_0.25_in_envelope":
                float(np.mean(self.kappa1[env] < KAPPA1_POOR)) if n_env else None,
            "min_sigma_ratio": _min(self.sigma_ratio, self.valid),
            "min_sigma_ratio_in_envelope": _min(self.sigma_ratio, env),
            "min_sigma_min_in_envelope": _min(self.sigma_min, env),
            "fraction_poor_in_envelope": float(np.mean(poor[env])) if n_env else None,
            "poor_region_min_envelope_radius": _min(rad, poor),
        }

    def save_npz(self, path: str | Path) -> Path:
        """Save all arrays (and the label/seconds) to an ``.npz`` file, atomically.

        The file is written at ``path`` exactly (no ``.npz`` appended).

        Raises:
            OutputError: if the file cannot be written.
        """
        return save_npz(path, {f.name: getattr(self, f.name) for f in dataclasses.fields(self)})

    @classmethod
    def load_npz(cls, path: str | Path) -> WorkspaceMap:
        """Load a map saved by :meth:`save_npz`.

        Raises:
            DataError: if the file cannot be read or misses arrays of a map.
        """
        arrays, _ = load_npz(path, "workspace map", [f.name for f in dataclasses.fields(cls)])
        kw: dict[str, Any] = dict(arrays)
        kw["seconds"] = float(kw["seconds"])
        kw["label"] = str(kw["label"])
        return cls(**kw)


def _max_or_none(a: np.ndarray) -> float | None:
    return float(np.max(a)) if a.size else None


def _check_grid_args(step_deg: float, rud_range_deg: tuple[float, float],
                     fe_range_deg: tuple[float, float]) -> None:
    if not (step_deg > 0 and math.isfinite(step_deg)):
        raise ParameterError("step", f"grid step must be > 0 deg, got {step_deg}")
    for name, rng in (("rud_range_deg", rud_range_deg), ("fe_range_deg", fe_range_deg)):
        lo, hi = (float(x) for x in rng)
        if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
            raise ParameterError(name, f"expected finite (lower, upper) with lower <= upper "
                                       f"[deg], got {tuple(rng)}")
    n_pts = (math.floor((rud_range_deg[1] - rud_range_deg[0]) / step_deg + 1e-9) + 1) * (
        math.floor((fe_range_deg[1] - fe_range_deg[0]) / step_deg + 1e-9) + 1)
    check_memory("workspace grid", n_pts * BYTES_PER_POINT,
                 f"{n_pts} points at a step of {step_deg:g} deg: use a coarser step")


def _measures(J_eps_u: np.ndarray, valid: np.ndarray) -> dict[str, np.ndarray]:
    """``gamma, kappa1, sigma_ratio, sigma_min`` of a (batch of) map(s), NaN where invalid."""
    m = jacobian_metrics(np.where(valid[..., None, None], J_eps_u, np.eye(2)))
    nan = np.where(valid, 1.0, np.nan)
    return {"gamma": m["gamma"] * nan, "kappa1": m["kappa1"] * nan,
            "sigma_ratio": m["sigma_ratio"] * nan,
            "sigma_min": m["singular_values"][..., 1] * nan}


def _map_from_arrays(rud: np.ndarray, fe: np.ndarray, J_eps_u: np.ndarray,
                     theta_e: np.ndarray, residual: np.ndarray, valid: np.ndarray,
                     seconds: float, label: str,
                     measures: dict[str, np.ndarray] | None = None) -> WorkspaceMap:
    m = _measures(J_eps_u, valid) if measures is None else measures
    return WorkspaceMap(
        rud=rud, fe=fe, gamma=m["gamma"], kappa1=m["kappa1"], sigma_ratio=m["sigma_ratio"],
        sigma_min=m["sigma_min"], J_eps_u=J_eps_u, theta_e=theta_e, residual=residual,
        valid=valid, seconds=seconds, label=label)


def workspace_map(params: Params, step_deg: float = 1.0,
                  rud_range_deg: tuple[float, float] = (-45.0, 30.0),
                  fe_range_deg: tuple[float, float] = (-85.0, 85.0),
                  method: str = "auto") -> WorkspaceMap:
    """Closure, ``J_eps_u`` and its measures over a grid (default: Sec. 4.1 at 1 degree).

    Args:
        params: Parameters.
        step_deg: Grid step [deg].
        rud_range_deg: RUD range [deg] (inclusive).
        fe_range_deg: FE range [deg] (inclusive).
        method: Closure method of :func:`~tawex_pin.kinematics.solve_closure_grid`:
            ``"auto"`` (closed form when ``R_2 .. R_6 = I``, else Newton continuation),
            ``"closed_form"`` or ``"newton"``.

    Raises:
        ParameterError: for a step that is not a positive number, a range that is not
            ``(lower, upper)`` with finite ``lower <= upper``, or a method that is unknown or
            does not apply.
        ClosureError: if the neutral pose itself cannot be closed (Newton) or no point closes.
    """
    _check_grid_args(step_deg, rud_range_deg, fe_range_deg)
    resolve_closure_method(params, method)
    t0 = time.perf_counter()
    rud = np.radians(_grid(*rud_range_deg, step_deg))
    fe = np.radians(_grid(*fe_range_deg, step_deg))
    g = solve_closure_grid(params, rud, fe, method=method)
    seconds = time.perf_counter() - t0
    return _map_from_arrays(rud, fe, g.J_eps_u, g.theta_e, g.residual, g.valid,
                            seconds, params.name)


def workspace_maps(params: Params, wrists: Sequence[WristParams | Params],
                   step_deg: float = 1.0,
                   rud_range_deg: tuple[float, float] = (-45.0, 30.0),
                   fe_range_deg: tuple[float, float] = (-85.0, 85.0),
                   method: str = "auto") -> list[WorkspaceMap]:
    """Workspace maps of a whole population of wrists (or designs) in one batched call.

    Every member is evaluated on the same grid as :func:`workspace_map`, and gives the same
    map (tests), but all members whose exoskeleton has the closed-form structure are solved
    together by :func:`tawex_pin.closed_form.closure_batch` (no loop over members or points),
    so a population costs the same per point as one map, on a coarse grid as on a fine one.
    Members outside the structure (``method="auto"``) or all members (``method="newton"``)
    run the Newton continuation of :func:`workspace_map`, all together in one
    :func:`tawex_pin.kinematics.continuation.newton_grids` call (each member's grid is its
    single grid, bit for bit).

    Args:
        params: The base parameter set; its exoskeleton is used with :class:`WristParams`
            members.
        wrists: The population: :class:`WristParams` (paired with ``params.exo``) or full
            :class:`Params` (own exoskeleton and wrist, e.g. Fig. 5 offsets), mixed freely.
        step_deg: Grid step [deg].
        rud_range_deg: RUD range [deg] (inclusive).
        fe_range_deg: FE range [deg] (inclusive).
        method: ``"auto"``, ``"closed_form"`` or ``"newton"`` (as :func:`workspace_map`).

    Returns:
        One :class:`WorkspaceMap` per member, in order; ``seconds`` is the member's share of
        the batched time (the total divided by the batch size), ``label`` the preset name and
        the member index (``paper[3]``), or the member's own name for a :class:`Params`.
        Each map's :meth:`WorkspaceMap.summary` gives the summary statistics. A member none of
        whose points closes (Newton: whose neutral pose does not close) gets an all-invalid map
        (:func:`workspace_map` raises instead).

    Raises:
        ParameterError: for an empty population, a member that is neither
            :class:`WristParams` nor :class:`Params`, bad grid arguments, or a method that is
            unknown or (``"closed_form"``) does not apply to some member.
    """
    _check_grid_args(step_deg, rud_range_deg, fe_range_deg)
    members: list[Params] = []
    labels: list[str] = []
    for k, w in enumerate(wrists):
        if isinstance(w, WristParams):
            members.append(dataclasses.replace(params, wrist=w))
            labels.append(f"{params.name}[{k}]")
        elif isinstance(w, Params):
            members.append(w)
            labels.append(w.name)
        else:
            raise ParameterError(f"wrists[{k}]", f"expected WristParams or Params, got "
                                                 f"{type(w).__name__}")
    if not members:
        raise ParameterError("wrists", "the population is empty (give at least one wrist)")
    how = [resolve_closure_method(p, method) for p in members]
    maps: list[WorkspaceMap | None] = [None] * len(members)
    rud = np.radians(_grid(*rud_range_deg, step_deg))
    fe = np.radians(_grid(*fe_range_deg, step_deg))
    fast = [k for k, h in enumerate(how) if h == "closed_form"]
    if fast:
        t0 = time.perf_counter()
        TA = np.stack(np.meshgrid(rud, fe), axis=-1)
        exos = [members[k].exo for k in fast]
        shared = all(e is exos[0] for e in exos)
        b = _cf.closure_batch(_cf.StackedExo.from_params(exos[:1] if shared else exos),
                              _cf.StackedWrist.from_params([members[k].wrist for k in fast]),
                              TA.reshape(-1, 2))
        shape = TA.shape[:2]
        W = len(fast)
        meas = _measures(b.J_eps_u, b.valid)
        J = b.J_eps_u.reshape(W, *shape, 2, 2)
        TH = b.theta_e.reshape(W, *shape, 6)
        RES = b.residual.reshape(W, *shape)
        OK = b.valid.reshape(W, *shape)
        meas = {k: v.reshape(W, *shape) for k, v in meas.items()}
        share = (time.perf_counter() - t0) / W
        for i, k in enumerate(fast):
            maps[k] = _map_from_arrays(rud, fe, J[i], TH[i], RES[i], OK[i], share, labels[k],
                                       {nm: v[i] for nm, v in meas.items()})
    slow = [k for k, h in enumerate(how) if h == "newton"]
    if slow:  # (a member whose neutral pose does not close gets its all-invalid grid)
        t0 = time.perf_counter()
        grids = solve_closure_grids([members[k] for k in slow], rud, fe, method="newton")
        share = (time.perf_counter() - t0) / len(slow)
        for k, g in zip(slow, grids, strict=True):
            maps[k] = _map_from_arrays(rud, fe, g.J_eps_u, g.theta_e, g.residual, g.valid,
                                       share, labels[k])
    return [m for m in maps if m is not None]


def _grid(lo: float, hi: float, step: float) -> np.ndarray:
    n = math.floor((hi - lo) / step + 1e-9)
    return lo + step * np.arange(n + 1)


def fig5_maps(params: Params, step_deg: float = 1.0, method: str = "auto"
              ) -> dict[str, WorkspaceMap]:
    """The four maps of Fig. 5 (cases a-d of :data:`FIG5_CASES`) from a base parameter set,
    in one :func:`workspace_maps` call (``method`` as there)."""
    cases = list(FIG5_CASES)
    maps = workspace_maps(params, [params.with_overrides(FIG5_CASES[k]) for k in cases],
                          step_deg, method=method)
    return dict(zip(cases, maps, strict=True))
