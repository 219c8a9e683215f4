"""Closed-loop dynamics of the forearm-TAWEx assembly (paper Sec. 3.2-3.3, Eq. 6-30).

* :mod:`.coordinates`: reduced/full velocities, index orders, input Jacobians (Eq. 6-8).
* :mod:`.reduction`: the paper's reduced formulation (Eq. 9-16) and closed initial states.
* :mod:`.error_system`: the wrist error system (Eq. 17-30).
* :mod:`.engine`: Pinocchio's constrained solvers (the simulator's engine).

The human muscle input (Eq. 21, 29) is :mod:`tawex_pin.human`.
"""

from .coordinates import (
    A_ORDER,
    E_ORDER,
    coupling_null_space,
    disturbance_jacobian,
    exo_input_jacobian,
    forearm_input_jacobian,
    full_velocity,
    generalized_forces,
    reduced_velocity,
)
from .engine import ConstrainedDynamics
from .error_system import (
    WristErrorSystem,
    disturbance_path,
    output_inertia,
    output_jacobian,
    output_jacobian_rate,
    wrist_error_inertia,
    wrist_error_system,
    wrist_input_jacobian,
)
from .reduction import (
    ConstraintJacobians,
    ConstraintTerms,
    CoupledDynamics,
    SubsystemDynamics,
    constraint_force,
    constraint_jacobians,
    constraint_terms,
    coupled_dynamics,
    coupled_forces,
    coupled_inertia,
    energy,
    exo_acceleration,
    initial_state,
    inverse_dynamics,
    project_velocity,
    subsystem_dynamics,
    velocity_map,
)

__all__ = [
    "A_ORDER",
    "E_ORDER",
    "ConstrainedDynamics",
    "ConstraintJacobians",
    "ConstraintTerms",
    "CoupledDynamics",
    "SubsystemDynamics",
    "WristErrorSystem",
    "constraint_force",
    "constraint_jacobians",
    "constraint_terms",
    "coupled_dynamics",
    "coupled_forces",
    "coupled_inertia",
    "coupling_null_space",
    "disturbance_jacobian",
    "disturbance_path",
    "energy",
    "exo_acceleration",
    "exo_input_jacobian",
    "forearm_input_jacobian",
    "full_velocity",
    "generalized_forces",
    "initial_state",
    "inverse_dynamics",
    "output_inertia",
    "output_jacobian",
    "output_jacobian_rate",
    "project_velocity",
    "reduced_velocity",
    "subsystem_dynamics",
    "velocity_map",
    "wrist_error_inertia",
    "wrist_error_system",
    "wrist_input_jacobian",
]
