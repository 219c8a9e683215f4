"""Wrist controllers of the TAWEx (paper Sec. 5, Fig. 6): PID, MRAC, design checks, safety.

* :mod:`.interfaces` - the estimator, reference and Jacobian protocols (the controller protocol
  and the loop types are :mod:`tawex_pin.signals`);
* :mod:`.references` - voluntary-motion reference providers;
* :mod:`.jacobians` - input-Jacobian providers and the torque map ``u_e = J^{-T} τ`` (Eq. 30);
* :mod:`.controller` - the wrist-controller base, zero and switched controllers;
* :mod:`.pid` - PID / PD (Eq. 46-47);
* :mod:`.stability` - Routh-Hurwitz (Eq. 48-49) and Lyapunov (Eq. 55) checks;
* :mod:`.mrac` - gravity (Eq. 50) and tremor (Eq. 51) MRAC with the update law of Eq. 53;
* :mod:`.safety` - saturation, rate limit and fault latch around any controller.
"""

from __future__ import annotations

from ..references import augmentation_reference
from ..signals import Controller, WristEstimate, as_estimate
from .controller import SwitchOn, WristController, ZeroController
from .interfaces import JacobianProvider, ReferenceProvider, StateEstimator
from .jacobians import (
    ConstantJacobian,
    IdentifiedJacobian,
    ModelJacobian,
    TabulatedJacobian,
    generalized_to_actuator,
)
from .mrac import (
    AdaptiveTerm,
    GravityRegressor,
    MRACController,
    Regressor,
    TremorRegressor,
    gravity_mrac,
    tremor_frequencies,
    tremor_mrac,
)
from .pid import PAPER_GAINS, PIDController, PIDGains
from .references import ConstantReference, FunctionReference
from .safety import Fault, SafetyLimiter, SafetyLimits, rate_limit, saturate
from .stability import (
    StabilityReport,
    check_gains,
    kappa_m,
    lyapunov_ok,
    pid_state_matrix,
    routh_hurwitz_margin,
    routh_hurwitz_ok,
)

__all__ = [
    "PAPER_GAINS",
    "AdaptiveTerm",
    "ConstantJacobian",
    "ConstantReference",
    "Controller",
    "Fault",
    "FunctionReference",
    "GravityRegressor",
    "IdentifiedJacobian",
    "JacobianProvider",
    "MRACController",
    "ModelJacobian",
    "PIDController",
    "PIDGains",
    "ReferenceProvider",
    "Regressor",
    "SafetyLimiter",
    "SafetyLimits",
    "StabilityReport",
    "StateEstimator",
    "SwitchOn",
    "TabulatedJacobian",
    "TremorRegressor",
    "WristController",
    "WristEstimate",
    "ZeroController",
    "as_estimate",
    "augmentation_reference",
    "check_gains",
    "generalized_to_actuator",
    "gravity_mrac",
    "kappa_m",
    "lyapunov_ok",
    "pid_state_matrix",
    "rate_limit",
    "routh_hurwitz_margin",
    "routh_hurwitz_ok",
    "saturate",
    "tremor_frequencies",
    "tremor_mrac",
]
