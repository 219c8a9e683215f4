"""Kinematics of the forearm-TAWEx chain (paper Sec. 3.1, 4.1, Eq. 3, 11-13, 28, 31-34).

* :mod:`.wrist`: the wrist model of Eq. 31-33 (pose and Jacobian of A2 in A1).
* :mod:`.exo`: the exoskeleton chain of Table 1 (FK, LOCAL Jacobian, IK) and the package's one
  singularity measure.
* :mod:`.closure`: the loop closure E2 = A2 (Eq. 3) and the input Jacobian ``J_eps_u``.
* :mod:`.workspace`: Eq. 34 measures and workspace maps (Fig. 5); figures in
  :mod:`.workspace_plots`.
"""

from .closure import (
    ELBOW_RAISED_GUESS,
    ClosureGrid,
    ClosureSolution,
    InputJacobianSolver,
    closure_residual,
    input_jacobian,
    solve_closure,
    solve_closure_grid,
    wrap_angles,
)
from .exo import SINGULAR_RATIO, exo_fk, exo_ik, exo_jacobian, exo_joint_frames, sigma_ratio
from .workspace import (
    FIG5_CASES,
    PointAnalysis,
    WorkspaceMap,
    envelope_radius,
    fig5_maps,
    jacobian_metrics,
    point_analysis,
    workspace_map,
)
from .wrist import WRIST_JOINT_AXES, wrist_jacobian, wrist_joint_angles, wrist_transform

__all__ = [
    "ELBOW_RAISED_GUESS",
    "FIG5_CASES",
    "SINGULAR_RATIO",
    "WRIST_JOINT_AXES",
    "ClosureGrid",
    "ClosureSolution",
    "InputJacobianSolver",
    "PointAnalysis",
    "WorkspaceMap",
    "closure_residual",
    "envelope_radius",
    "exo_fk",
    "exo_ik",
    "exo_jacobian",
    "exo_joint_frames",
    "fig5_maps",
    "input_jacobian",
    "jacobian_metrics",
    "point_analysis",
    "sigma_ratio",
    "solve_closure",
    "solve_closure_grid",
    "workspace_map",
    "wrap_angles",
    "wrist_jacobian",
    "wrist_joint_angles",
    "wrist_transform",
]
