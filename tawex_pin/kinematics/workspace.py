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
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..checks import check_memory
from ..description.params import Params
from ..exceptions import ParameterError
from ..fileio import load_npz, save_npz
from .closure import solve_closure, solve_closure_grid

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
    "workspace_map",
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
    s = np.linalg.svd(J, compute_uv=False)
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


def workspace_map(params: Params, step_deg: float = 1.0,
                  rud_range_deg: tuple[float, float] = (-45.0, 30.0),
                  fe_range_deg: tuple[float, float] = (-85.0, 85.0)) -> WorkspaceMap:
    """Closure, ``J_eps_u`` and its measures over a grid (default: Sec. 4.1 at 1 degree).

    Args:
        params: Parameters.
        step_deg: Grid step [deg].
        rud_range_deg: RUD range [deg] (inclusive).
        fe_range_deg: FE range [deg] (inclusive).

    Raises:
        ParameterError: for a step that is not a positive number, a range that is not
            ``(lower, upper)`` with finite ``lower <= upper``, or a grid whose estimated
            memory exceeds :func:`~tawex_pin.checks.memory_limit` (before any work).
        ClosureError: if the neutral pose itself cannot be closed.
    """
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
    t0 = time.perf_counter()
    rud = np.radians(_grid(*rud_range_deg, step_deg))
    fe = np.radians(_grid(*fe_range_deg, step_deg))
    g = solve_closure_grid(params, rud, fe)
    m = jacobian_metrics(np.where(g.valid[..., None, None], g.J_eps_u, np.eye(2)))
    nan = np.where(g.valid, 1.0, np.nan)
    seconds = time.perf_counter() - t0
    return WorkspaceMap(
        rud=rud, fe=fe, gamma=m["gamma"] * nan, kappa1=m["kappa1"] * nan,
        sigma_ratio=m["sigma_ratio"] * nan, sigma_min=m["singular_values"][..., 1] * nan,
        J_eps_u=g.J_eps_u, theta_e=g.theta_e, residual=g.residual, valid=g.valid,
        seconds=seconds, label=params.name)


def _grid(lo: float, hi: float, step: float) -> np.ndarray:
    n = math.floor((hi - lo) / step + 1e-9)
    return lo + step * np.arange(n + 1)


def fig5_maps(params: Params, step_deg: float = 1.0) -> dict[str, WorkspaceMap]:
    """The four maps of Fig. 5 (cases a-d of :data:`FIG5_CASES`) from a base parameter set."""
    return {k: workspace_map(params.with_overrides(ov), step_deg) for k, ov in
            FIG5_CASES.items()}
