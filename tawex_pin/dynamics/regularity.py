"""A cheap proof that an exo Jacobian is regular, for the simulators' per-tick guards.

The package's singularity measure is ``σ_min/σ_max`` of the LOCAL exo Jacobian at E2 (an SVD,
:data:`~tawex_pin.kinematics.exo.SINGULAR_RATIO`); a simulation asks it at every control
tick. :class:`RegularityProof` answers the same question with one 6x6 Cholesky factorisation
where it can, so the SVD runs only when the proof fails (no paper equation: a numerical
shortcut with the SVD's verdict).
"""

from __future__ import annotations

import math

import eigenpy
import numpy as np

__all__ = ["RegularityProof"]


class RegularityProof:
    """``proof(J, rcond_min)``: True when ``σ_min(J)/σ_max(J)`` is certainly ``>= rcond_min``.

    With ``τ = max(2 rcond_min, 1e-6)``, a successful Cholesky factorisation of
    ``JᵀJ - τ² ‖J‖_F² I`` proves ``σ_min² > τ² ‖J‖_F² - O(ε ‖J‖_F²) ≥ rcond_min² σ_max²``
    (``σ_max ≤ ‖J‖_F``; the floor 1e-6 keeps the rounding of ``JᵀJ`` and of the factorisation,
    about 1e-14 ‖J‖_F², far below the shift). False means "not proven" (near-singular or not
    finite): the caller then decides with the SVD, so a guard written ``proof(J, b) or
    rcond(J) >= b`` takes the SVD's decision alone. One factorisation object is reused.

    Args:
        n: The size of the square Jacobians (6 for the exoskeleton).
    """

    def __init__(self, n: int = 6) -> None:
        self._llt = eigenpy.LLT(n)
        self._eye = np.eye(n)

    def __call__(self, J: np.ndarray, rcond_min: float) -> bool:
        A = J.T.dot(J)
        fro2 = float(A.trace())  # ‖J‖_F²; NaN or inf when J is not finite
        if not (math.isfinite(fro2) and fro2 > 0.0):
            return False
        tau = max(2.0 * rcond_min, 1e-6)
        self._llt.compute(A - (tau * tau * fro2) * self._eye)
        return bool(self._llt.info() == eigenpy.ComputationInfo.Success)
