"""The time series of one simulation run (paper Sec. 6.2, Fig. 10-13): arrays, summary numbers,
NPZ/CSV files and the figure, drawn on the shared plotting helper."""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..fileio import atomic_path, load_npz, save_npz

__all__ = ["SimulationLog"]


@dataclass
class SimulationLog:
    """Time series of one run (row k at ``t[k]``); SI units."""

    t: np.ndarray
    """Times (n) [s]."""
    q: np.ndarray
    """Configurations (n, 24)."""
    v: np.ndarray
    """Velocities (n, 22)."""
    theta_a: np.ndarray
    """Wrist coordinates (n, 2) [rad]."""
    theta_a_dot: np.ndarray
    """(n, 2) [rad/s]."""
    theta_e: np.ndarray
    """Exo joint angles (n, 6) [rad]."""
    theta_e_dot: np.ndarray
    """(n, 6) [rad/s]."""
    u_a: np.ndarray
    """Muscle input held over the step starting at ``t`` (n, 8), ``q_a`` order."""
    u_e: np.ndarray
    """Exo torques (n, 2) [N m]."""
    w: np.ndarray
    """Disturbance (n, 8)."""
    residual_position: np.ndarray
    """Largest translational closure error (n) [m]."""
    residual_rotation: np.ndarray
    """Largest rotational closure error (n) [rad]."""
    lambda_c: np.ndarray
    """Closure forces (n, 12 or 18 on the full route; 6 on the held route, the E2 = A2 weld
    only), Pinocchio's rows (LOCAL wrenches per weld, in the order of ``meta["lambda_rows"]``)."""
    kinetic: np.ndarray
    """Kinetic energy ``½ vᵀ M v`` (n) [J]."""
    potential: np.ndarray
    """Potential energy (n) [J]."""
    meta: dict[str, Any] = field(default_factory=dict)
    """Settings and timing of the run."""

    ARRAYS = ("t", "q", "v", "theta_a", "theta_a_dot", "theta_e", "theta_e_dot", "u_a", "u_e",
              "w", "residual_position", "residual_rotation", "lambda_c", "kinetic", "potential")

    def continued(self, later: SimulationLog) -> SimulationLog:
        """This log's rows before ``later`` begins, then ``later``'s: the log of a run
        continued from one of its rows (:meth:`~tawex_pin.simulation.Simulator.run` with
        ``start_step``). ``later`` must begin at one of this log's times, bit for bit.

        Raises:
            SimulationError: ``later`` does not begin at a time of this log.
        """
        from ..exceptions import SimulationError

        t1 = float(later.t[0]) if later.t.size else float("nan")
        k = int(np.searchsorted(self.t, t1))
        if not (k < self.t.size and self.t[k] == t1):
            raise SimulationError(f"the continued log begins at t = {t1:.9g} s, not at a time "
                                  f"of this log (t in [{self.t[0]:.6g}, {self.t[-1]:.6g}] s)")
        arrays = {name: np.concatenate([getattr(self, name)[:k], getattr(later, name)])
                  for name in self.ARRAYS}
        meta = {**later.meta, "steps": int(self.meta.get("steps", 0)),
                "continued_at_s": t1}
        return SimulationLog(**arrays, meta=meta)

    @property
    def energy(self) -> np.ndarray:
        """Total mechanical energy (n) [J]."""
        return self.kinetic + self.potential

    @property
    def conservative(self) -> bool:
        """Whether the run conserves mechanical energy: no damping and no inputs (``meta``)."""
        return bool(self.meta.get("conservative", False))

    def summary(self) -> dict[str, Any]:
        """Key numbers: closure residual, energy, times.

        The energy drift (``energy_drift_relative``: largest ``|E - E(0)|`` over the peak
        kinetic energy, and ``energy_drift_J``) is a conservation check, reported only for
        :attr:`conservative` runs. A damped or driven run reports ``energy_change_J``
        (``E(end) - E(0)``: the net work of the inputs and the damping) instead.
        """
        E = self.energy
        peak_T = float(np.max(self.kinetic)) if self.kinetic.size else 0.0
        out: dict[str, Any] = {
            "max_closure_residual": float(np.max(self.residual_position, initial=0.0)),
            "max_closure_residual_rotation": float(np.max(self.residual_rotation,
                                                          initial=0.0)),
        }
        if self.conservative:
            drift = float(np.max(np.abs(E - E[0]))) if E.size else 0.0
            out["energy_drift_relative"] = drift / peak_T if peak_T > 0 else 0.0
            out["energy_drift_J"] = drift
        else:
            out["energy_change_J"] = float(E[-1] - E[0]) if E.size else 0.0
        return {
            **out,
            "conservative": self.conservative,
            "peak_kinetic_energy_J": peak_T,
            "simulated_seconds": float(self.t[-1] - self.t[0]) if self.t.size else 0.0,
            "seconds": float(self.meta.get("wall_seconds", float("nan"))),
            "steps": int(self.meta.get("steps", 0)),
            "rate_hz": float(self.meta.get("rate", float("nan"))),
            "integrator": self.meta.get("integrator"),
            "method": self.meta.get("method"),
        }

    def save_npz(self, path: str | Path) -> Path:
        """Write all arrays (and ``meta`` as JSON text) to ``path`` (NPZ format, atomically).

        Raises:
            OutputError: if the file cannot be written.
        """
        return save_npz(path, {k: getattr(self, k) for k in self.ARRAYS}, {"meta": self.meta})

    @classmethod
    def load_npz(cls, path: str | Path) -> SimulationLog:
        """Read a log written by :meth:`save_npz`.

        Raises:
            DataError: if the file cannot be read or is not a simulation log.
        """
        arrays, js = load_npz(path, "simulation log", cls.ARRAYS, ["meta"])
        return cls(**arrays, meta=js["meta"])

    def save_csv(self, path: str | Path, full: bool = False) -> Path:
        """Write a flat CSV (one column per scalar; headers name units).

        Args:
            path: File to write (atomically).
            full: Also write ``q``, ``v`` and the constraint forces (the NPZ has them all).

        Raises:
            OutputError: if the file cannot be written.
        """
        p = Path(path)
        cols: list[tuple[str, np.ndarray]] = [("t_s", self.t)]
        named: tuple[tuple[str, np.ndarray, str], ...] = (
            ("theta_a", self.theta_a, "rad"), ("theta_a_dot", self.theta_a_dot, "rad_s"),
            ("theta_e", self.theta_e, "rad"), ("theta_e_dot", self.theta_e_dot, "rad_s"),
            ("u_a", self.u_a, "SI"), ("u_e", self.u_e, "Nm"), ("w", self.w, "SI"))
        if full:
            named += (("lambda", self.lambda_c, "SI"), ("q", self.q, "SI"),
                      ("v", self.v, "SI"))
        for name, arr, unit in named:
            for j in range(arr.shape[1]):
                cols.append((f"{name}{j}_{unit}", arr[:, j]))
        cols += [("residual_position_m", self.residual_position),
                 ("residual_rotation_rad", self.residual_rotation),
                 ("kinetic_J", self.kinetic), ("potential_J", self.potential)]
        data = np.column_stack([c[1] for c in cols])
        with atomic_path(p) as tmp, tmp.open("w", newline="") as fh:
            wr = csv.writer(fh)
            wr.writerow([c[0] for c in cols])
            wr.writerows(data.tolist())
        return p

    def plot(self, path: str | Path, title: str | None = None,
             reference: np.ndarray | None = None) -> Path:
        """PNG with ``θ_a`` (and its reference), ``θ_e``, inputs, closure residual and energy
        (written atomically); every line labelled, angles in degrees, the preset and ``c_a``
        in the title.

        Args:
            path: The PNG.
            title: Title (the run's name); the preset and ``c_a`` are added.
            reference: ``(N, 2)`` reference ``θ_r`` [rad] at ``self.t``, drawn dashed.

        Raises:
            DependencyError: without matplotlib (``pip install 'tawex-pin[plot]'``).
            OutputError: if the file cannot be written.
        """
        from ..plotting import pyplot, save_figure

        plt = pyplot()  # matplotlib, or DependencyError with the install command
        p = Path(path)
        fig, ax = plt.subplots(5, 1, figsize=(8, 12), sharex=True)
        th = np.degrees(self.theta_a)
        ax[0].plot(self.t, th[:, 0], "C0", label="RUD $\\theta_{a,1}$")
        ax[0].plot(self.t, th[:, 1], "C1", label="FE $\\theta_{a,2}$")
        if reference is not None:
            r = np.degrees(np.asarray(reference, dtype=float))
            ax[0].plot(self.t, r[:, 0], "C0--", lw=0.9, label="RUD reference $\\theta_{r,1}$")
            ax[0].plot(self.t, r[:, 1], "C1--", lw=0.9, label="FE reference $\\theta_{r,2}$")
        ax[0].set_ylabel("$\\theta_a$ [deg]")
        ax[0].legend(loc="best", fontsize=8, ncol=2)
        for k in range(6):
            ax[1].plot(self.t, np.degrees(self.theta_e[:, k]), label=f"joint {k + 1}")
        ax[1].set_ylabel("$\\theta_e$ [deg]")
        ax[1].legend(loc="center left", bbox_to_anchor=(1.0, 0.5), fontsize=8)
        ax[2].plot(self.t, self.u_a[:, 0], "C0", label="$u_a$ RUD (muscle)")
        ax[2].plot(self.t, self.u_a[:, 1], "C1", label="$u_a$ FE (muscle)")
        ax[2].plot(self.t, self.u_e[:, 0], "C2--", label="$u_e$ joint 1 (motor)")
        ax[2].plot(self.t, self.u_e[:, 1], "C3--", label="$u_e$ joint 2 (motor)")
        ax[2].set_ylabel("inputs [N m]")
        ax[2].legend(loc="center left", bbox_to_anchor=(1.0, 0.5), fontsize=8)
        ax[3].semilogy(self.t, np.maximum(self.residual_position, 1e-18), label="position")
        ax[3].set_ylabel("closure residual [m]")
        E = self.energy
        ax[4].plot(self.t, E - E[0], label="$E - E(0)$")
        ax[4].set_ylabel("E - E(0) [J]")
        ax[4].set_xlabel("t [s]")
        for a in ax:
            a.grid(True, alpha=0.3)
        pre = self.meta.get("preset")
        ca = self.meta.get("c_a")
        extra = ", ".join(x for x in (f"preset {pre}" if pre else "",
                                      f"$c_a$ = {ca:g}" if ca is not None else "",
                                      f"{self.meta.get('integrator', '')} at "
                                      f"{self.meta.get('rate', 0):g} Hz") if x)
        fig.suptitle(f"{title}\n{extra}" if title else extra, fontsize=10)
        fig.tight_layout()
        return save_figure(fig, p)
