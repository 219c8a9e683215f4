"""The package's exception hierarchy: every error a user can cause derives from `TawexError`."""

from __future__ import annotations


class TawexError(Exception):
    """Base class of every error raised on purpose by tawex_pin."""


class ParameterError(TawexError, ValueError):
    """An invalid parameter value; the message names the field (e.g. ``wrist.c_a``)."""

    def __init__(self, field: str, message: str) -> None:
        self.field = field
        super().__init__(f"{field}: {message}")


class PresetError(TawexError):
    """A preset file that cannot be found or read."""


class UrdfError(TawexError):
    """A URDF that cannot be rendered, fails validation, or drifted from its template."""


class ModelError(TawexError):
    """A model that cannot be built, or a state that does not fit the model."""


class ClosureError(TawexError):
    """No loop closure found (out of reach) or the closure is singular.

    Attributes:
        theta_a: The wrist configuration [RUD, FE] in rad where it failed.
        residual: The closure residual norm reached (m and rad mixed, ``||log6||``).
        reason: ``"unreachable"``, ``"singular"``, ``"joint_limit"`` or ``"not_converged"``.
    """

    def __init__(self, message: str, theta_a: object = None, residual: float = float("nan"),
                 reason: str = "not_converged") -> None:
        self.theta_a = theta_a
        self.residual = residual
        self.reason = reason
        super().__init__(message)


class DynamicsError(TawexError):
    """A failed dynamics evaluation: singular constraint Jacobian, non-finite input or result."""


class SimulationError(TawexError):
    """A simulation that cannot start (e.g. a non-closing initial state) or diverged."""


class DataError(TawexError):
    """A recording that cannot be loaded or used (format, NaNs, too few samples...)."""


class IdentificationError(TawexError):
    """A regression that failed or whose parameters are not identifiable."""


class ControlError(TawexError):
    """A controller configuration that is unsafe (e.g. gains failing Routh-Hurwitz)."""


class EstimationError(TawexError):
    """A state estimator that diverged or was configured inconsistently."""


class DependencyError(TawexError, ImportError):
    """An optional dependency is missing; the message gives the install command."""


class OutputError(TawexError, OSError):
    """An output file or directory that cannot be written (the message names the path)."""


class TawexWarning(UserWarning):
    """Implausible but usable input or result (a length that looks like millimetres, an angle
    that looks like degrees, a pose outside the examined range of motion).

    Raised with :func:`warnings.warn`; the ``tawex`` command prints it as one
    ``tawex: warning: ...`` line.
    """


class TawexNote(TawexWarning):
    """Information about a choice made for the user (extra columns ignored, a seed drawn...);
    printed by the ``tawex`` command as one ``tawex: note: ...`` line."""
