"""Kinematics of the forearm-TAWEx chain (paper Sec. 3.1, 4.1, Eq. 3, 11-13, 28, 31-34).

* :mod:`.wrist`: the wrist model of Eq. 31-33 (pose and Jacobian of A2 in A1).
* :mod:`.exo`: the exoskeleton chain of Table 1 (FK, LOCAL Jacobian, IK) and the package's one
  singularity measure.
* :mod:`.closure`: the loop closure E2 = A2 (Eq. 3) and the input Jacobian ``J_eps_u``.
* :mod:`.continuation`: the Newton-continuation grids of :mod:`.closure` for a population at
  once (every member's grid bitwise its single grid).
* :mod:`.closed_form`: the closed-form closure when ``R_2..R_6 = I`` (``docs/closure.md``),
  batched over grids and parameter populations.
* :mod:`.workspace`: Eq. 34 measures and workspace maps (Fig. 5); figures in
  :mod:`.workspace_plots`.
"""

from .closed_form import (
    StackedExo,
    StackedWrist,
    closed_form_closure,
    closed_form_unsupported,
    closure_batch,
    has_closed_form,
)
from .closure import (
    CLOSURE_METHODS,
    ELBOW_RAISED_GUESS,
    ClosureGrid,
    ClosureSolution,
    InputJacobianSolver,
    closure_residual,
    input_jacobian,
    resolve_closure_method,
    solve_closure,
    solve_closure_grid,
    wrap_angles,
)
from .continuation import newton_grids, solve_closure_grids
from .exo import SINGULAR_RATIO, exo_fk, exo_ik, exo_jacobian, exo_joint_frames, sigma_ratio
from .workspace import (
    FIG5_CASES,
    PointAnalysis,
    WorkspaceMap,
    envelope_radius,
    fig5_maps,
    jacobian_metrics,
    point_analysis,
    singular_values_2x2,
    workspace_map,
    workspace_maps,
)
from .wrist import WRIST_JOINT_AXES, wrist_jacobian, wrist_joint_angles, wrist_transform

__all__ = [
    "CLOSURE_METHODS",
    "ELBOW_RAISED_GUESS",
    "FIG5_CASES",
    "SINGULAR_RATIO",
    "WRIST_JOINT_AXES",
    "ClosureGrid",
    "ClosureSolution",
    "InputJacobianSolver",
    "PointAnalysis",
    "StackedExo",
    "StackedWrist",
    "WorkspaceMap",
    "closed_form_closure",
    "closed_form_unsupported",
    "closure_batch",
    "closure_residual",
    "envelope_radius",
    "exo_fk",
    "exo_ik",
    "exo_jacobian",
    "exo_joint_frames",
    "fig5_maps",
    "has_closed_form",
    "input_jacobian",
    "jacobian_metrics",
    "newton_grids",
    "point_analysis",
    "resolve_closure_method",
    "sigma_ratio",
    "singular_values_2x2",
    "solve_closure",
    "solve_closure_grid",
    "solve_closure_grids",
    "workspace_map",
    "workspace_maps",
    "wrap_angles",
    "wrist_jacobian",
    "wrist_joint_angles",
    "wrist_transform",
]
