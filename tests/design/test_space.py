"""Design space YAML, bounds, the bar mass model and best.yaml as a preset."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from tawex_pin.description.params import load_preset
from tawex_pin.design.space import (
    DesignSpace,
    exo_mass,
    link_length,
    load_design_space,
)
from tawex_pin.exceptions import ParameterError


def test_default_space_has_the_issue_variables_and_round_trips(tmp_path, paper_params):
    sp = load_design_space()
    for k in ("exo.d_y5", "exo.d_x6", "exo.d_y3", "exo.d_y4", "exo.d_1[0]", "exo.d_1[1]"):
        assert k in sp.keys
    np.testing.assert_allclose(sp.initial(paper_params),
                               [0.03, 0.01, 0.12, 0.12, -0.068, 0.012, -0.005, -0.03])
    p = sp.save(tmp_path / "space.yaml")
    again = load_design_space(p)
    assert again == sp
    assert again.to_dict() == yaml.safe_load(p.read_text())


def test_any_parameter_field_can_be_a_variable(paper_params):
    sp = DesignSpace.from_dict({"format": "tawex-design-space/1", "variables": [
        {"key": "exo.d_z2", "lower": 0.01, "upper": 0.04},
        {"key": "exo.d_7[2]", "lower": -0.01, "upper": 0.0}]})
    p = sp.apply(paper_params, [0.03, -0.002])
    assert p.exo.d_2[2] == 0.03 and p.exo.d_7[2] == -0.002


def test_bounds_and_malformed_spaces_raise(paper_params):
    sp = load_design_space()
    x = sp.initial(paper_params)
    x[0] = 0.2
    with pytest.raises(ParameterError, match=r"exo.d_y5.*outside the design bounds"):
        sp.apply(paper_params, x)
    with pytest.raises(ParameterError, match="below upper"):
        DesignSpace.from_dict({"format": "tawex-design-space/1",
                               "variables": [{"key": "exo.d_y5", "lower": 1, "upper": 0}]})
    with pytest.raises(ParameterError, match="unknown"):
        DesignSpace.from_dict({"format": "tawex-design-space/1", "variables": [
            {"key": "exo.nope", "lower": 0, "upper": 1}]}).validate_on(paper_params)
    with pytest.raises(ParameterError, match="not a tawex-design-space"):
        DesignSpace.from_dict({"variables": []})


def test_bar_mass_model(paper_params):
    sp = load_design_space()
    x = sp.initial(paper_params)
    same = sp.apply(paper_params, x)
    assert exo_mass(same) == pytest.approx(exo_mass(paper_params), abs=1e-15)
    x2 = x.copy()
    x2[2] += 0.02  # link 1 20 mm longer
    longer = sp.apply(paper_params, x2)
    dm = longer.inertia["link1"].mass - paper_params.inertia["link1"].mass
    assert dm == pytest.approx(sp.bar_density * 0.02, rel=1e-12)
    assert link_length(longer) == pytest.approx(link_length(paper_params) + 0.02, abs=1e-12)
    # COM moves distally along the bar
    assert longer.inertia["link1"].com[1] > paper_params.inertia["link1"].com[1]


def test_best_yaml_is_a_preset(tmp_path, paper_params):
    from tawex_pin.design.report import write_preset

    sp = load_design_space()
    x = sp.initial(paper_params)
    x[:2] = [0.02, 0.025]
    best = sp.apply(paper_params, x, name="best")
    path = write_preset(best, tmp_path / "best.yaml", "test")
    again = load_preset(path)
    assert again.to_dict() | {"name": "best"} == best.to_dict()


def test_the_shipped_optimised_design_is_a_preset():
    """urdf/design/optimised_200.yaml (issue 12's headline design) loads as a preset and differs
    from the paper's design where the optimiser moved it."""
    from pathlib import Path

    import numpy as np

    from tawex_pin.description.params import load_preset

    path = Path(__file__).resolve().parents[2] / "urdf" / "design" / "optimised_200.yaml"
    p, paper = load_preset(path), load_preset("paper")
    assert p.name == "design-optimised-200"
    assert p.exo.d_5[1] > paper.exo.d_5[1] and not np.allclose(p.exo.d_7, paper.exo.d_7)
