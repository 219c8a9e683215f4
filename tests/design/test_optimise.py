"""CMA-ES and NSGA-II: seeded, resumable, checkpoint guarded."""

from __future__ import annotations

import numpy as np
import pytest

from tawex_pin.design.evaluate import EvaluationSettings
from tawex_pin.design.optimise import OptimiseSettings, cmaes_optimise, nsga2_pareto
from tawex_pin.design.populations import Population
from tawex_pin.design.space import load_design_space
from tawex_pin.exceptions import ParameterError

EVS = EvaluationSettings(step_deg=15.0, collision=False)
POP = Population("random", 2, seed=5)


def _hist(r):
    return [(h["x"], h["loss"]) for h in r.history]


@pytest.mark.slow
def test_cmaes_is_reproducible_and_resumes(tmp_path, paper_params):
    sp = load_design_space()
    st = OptimiseSettings(budget=7, popsize=3, seed=4)
    full = cmaes_optimise(paper_params, sp, POP, EVS, settings=st, executor=None,
                          checkpoint=tmp_path / "a.pkl", progress=False)
    assert full.evaluations == 7
    again = cmaes_optimise(paper_params, sp, POP, EVS, settings=st, executor=None,
                           checkpoint=None, progress=False)
    assert _hist(again) == _hist(full)
    # interrupted after one generation, then resumed with the full budget
    ck = tmp_path / "b.pkl"
    part = cmaes_optimise(paper_params, sp, POP, EVS, settings=OptimiseSettings(
        budget=4, popsize=3, seed=4), executor=None, checkpoint=ck, progress=False)
    assert part.evaluations == 4
    resumed = cmaes_optimise(paper_params, sp, POP, EVS, settings=st, executor=None,
                             checkpoint=ck, progress=False)
    assert _hist(resumed) == _hist(full)
    other = cmaes_optimise(paper_params, sp, POP, EVS, settings=OptimiseSettings(
        budget=7, popsize=3, seed=5), executor=None, progress=False)
    assert _hist(other)[1:] != _hist(full)[1:]
    with pytest.raises(ParameterError, match="another problem"):
        cmaes_optimise(paper_params, sp, POP, EVS, settings=OptimiseSettings(
            budget=7, popsize=3, seed=5), executor=None, checkpoint=ck, progress=False)
    best_loss = min(h["loss"] for h in full.history)
    assert any(np.allclose(h["x"], full.x_best) and h["loss"] == best_loss
               for h in full.history)


@pytest.mark.slow
def test_nsga2_front_is_non_dominated_and_resumes(tmp_path, paper_params):
    sp = load_design_space()
    st = OptimiseSettings(pareto_budget=12, pareto_popsize=4, seed=1)
    ck = tmp_path / "p.pkl"
    r = nsga2_pareto(paper_params, sp, POP, EVS, settings=st, executor=None, checkpoint=ck,
                     progress=False)
    assert r.generations == 3 and len(r.evaluated) == 12
    again = nsga2_pareto(paper_params, sp, POP, EVS, settings=st, executor=None,
                         progress=False)
    assert [e["x"] for e in again.evaluated] == [e["x"] for e in r.evaluated]
    for e in r.front:
        assert e["feasible"]
        fe = np.array([-e["score"], e["link_length_m"], e["max_torque_nm"]])
        for o in r.evaluated:
            if o["feasible"]:
                fo = np.array([-o["score"], o["link_length_m"], o["max_torque_nm"]])
                assert not (np.all(fo <= fe) and np.any(fo < fe))
