"""Design optimisation of the exoskeleton over populations of wrists (issue 12).

* :mod:`.populations`: wrists with one seed per member (Sec. 6.1 random, anatomical, files).
* :mod:`.space`: the adjustable parameters with bounds (``urdf/design/design_space.yaml``) and
  the bar mass model.
* :mod:`.collision`, :mod:`.torque`: clearance (coal) and gravity holding torque (Eq. 28).
* :mod:`.evaluate`: one design over a population, per wrist and as percentiles.
* :mod:`.executors`: serial, process-pool and dask.distributed executors.
* :mod:`.optimise`: CMA-ES of a robust scalar and an NSGA-II Pareto front (checkpoints).
* :mod:`.report`: best preset, Pareto front, Fig. 5-style maps and the JSON report.
"""

from .evaluate import (
    Constraints,
    DesignEvaluation,
    EvaluationSettings,
    closure_grids,
    evaluate_design,
    evaluate_designs,
)
from .executors import SerialExecutor, dask_executor, executor_for, local_executor
from .populations import Population, anatomical_wrist, population_from_spec
from .space import DesignSpace, Variable, load_design_space

__all__ = [
    "Constraints",
    "DesignEvaluation",
    "DesignSpace",
    "EvaluationSettings",
    "Population",
    "SerialExecutor",
    "Variable",
    "anatomical_wrist",
    "closure_grids",
    "dask_executor",
    "evaluate_design",
    "evaluate_designs",
    "executor_for",
    "load_design_space",
    "local_executor",
    "population_from_spec",
]
