"""URDF rendering speed-ups (issue 11): libyaml's emitter gives the same text as the pure-Python
one, and the in-process render cache returns the text a fresh xacro run gives, never a stale one."""

from __future__ import annotations

import dataclasses
import hashlib
import os
import shutil

import numpy as np
import pinocchio as pin
import pytest
import yaml

from tawex_pin import fileio
from tawex_pin.description import urdf
from tawex_pin.description.params import load_preset
from tawex_pin.exceptions import UrdfError
from tawex_pin.model import build_model


@pytest.fixture(autouse=True)
def _renders_of_the_other_tests_kept():
    """Several tests here empty the render cache to see xacro run; what the worker's other
    tests had rendered is put back afterwards (each entry would cost them a xacro run again,
    25-60 ms). The tests start from the same cache as before."""
    saved = [(cache, list(cache.items())) for cache in (urdf._render_cache, urdf._body_cache)]
    yield
    for cache, items in saved:
        for key, text in items:
            urdf._remember(cache, key, text)


def _variants(paper_params):
    rng = np.random.default_rng(11)
    out = [paper_params, load_preset("authors-code"), paper_params.with_overrides(
        {"wrist.c_a": 0.37, "exo.d_y5": float(rng.uniform(0.03, 0.06))})]
    for name in ("pàpér ünïcode", "it's \"quoted\": #1", "x" * 150, "yes", "0.5", ""):
        out.append(dataclasses.replace(paper_params, name=name))
    return out


@pytest.mark.skipif(not getattr(yaml, "__with_libyaml__", False), reason="libyaml absent")
def test_libyaml_dump_equals_the_python_dump(paper_params):
    for p in _variants(paper_params):
        doc = urdf.template_parameters(p)
        for sort_keys in (True, False):
            assert urdf._dump(doc, sort_keys) == yaml.safe_dump(doc, sort_keys=sort_keys), p.name


def test_cached_render_is_the_fresh_render_also_without_libyaml(monkeypatch, paper_params):
    urdf.clear_render_cache()
    first = urdf.render(paper_params, "exo")
    assert urdf.render(paper_params, "exo") is first  # from the cache: the same string
    urdf.clear_render_cache()
    monkeypatch.setattr(fileio, "SAFE_DUMPER", yaml.SafeDumper)  # libyaml absent
    fresh = urdf.render(paper_params, "exo")
    assert fresh is not first and fresh == first
    # the header's digest is the sha256 of the pure-Python dump, as before the cache
    want = hashlib.sha256(yaml.safe_dump(urdf.template_parameters(paper_params),
                                         sort_keys=True).encode()).hexdigest()[:16]
    assert f"sha256:{want}" in fresh.splitlines()[1]


def test_other_parameters_and_subsystems_are_other_entries(paper_params):
    urdf.clear_render_cache()
    a = urdf.render(paper_params, "assembly")
    other = paper_params.with_overrides({"exo.d_y5": 0.05})
    b = urdf.render(other, "assembly")
    assert a != b and urdf.render(paper_params, "exo") != a
    urdf.clear_render_cache()
    assert urdf.render(other, "assembly") == b  # a fresh xacro run gives the cached text


def test_an_edited_template_is_never_served_stale(tmp_path, monkeypatch, paper_params):
    root = tmp_path / "urdf"
    shutil.copytree(urdf.urdf_root(), root)
    monkeypatch.setenv("TAWEX_URDF_DIR", str(root))
    assert urdf.template_dir() == root / "xacro"
    before = urdf.render(paper_params, "exo")
    assert "exo_joint3" in before
    macro = root / "xacro" / "exo.xacro"
    st = macro.stat()
    text = macro.read_text()
    assert 'name="E2"' in text
    macro.write_text(text.replace('name="E2"', 'name="E2_edited"'))
    os.utime(macro, ns=(st.st_atime_ns, st.st_mtime_ns))  # same mtime: content decides
    after = urdf.render(paper_params, "exo")
    assert after != before
    assert "edited" in after and "edited" not in before


def test_the_cache_is_bounded(monkeypatch, paper_params):
    urdf.clear_render_cache()
    monkeypatch.setattr(urdf, "RENDER_CACHE_SIZE", 2)
    ps = [paper_params.with_overrides({"exo.d_y5": 0.04 + 0.001 * k}) for k in range(3)]
    texts = [urdf.render(p, "exo") for p in ps]
    assert len(urdf._render_cache) == 2
    assert urdf.render(ps[2], "exo") is texts[2]  # kept
    again = urdf.render(ps[0], "exo")  # dropped first (least recently used): rendered again
    assert again is not texts[0] and again == texts[0]


def test_two_built_models_share_no_mutable_state(paper_params):
    m1, m2 = build_model(paper_params), build_model(paper_params)
    assert m1.model is not m2.model
    g2 = m2.model.gravity.linear.copy()
    mass2 = m2.model.inertias[3].mass
    m1.model.gravity.linear = np.array([1.0, 2.0, 3.0])
    inertia = m1.model.inertias[3]
    inertia.mass = 123.0
    m1.model.inertias[3] = inertia
    m1.model.lowerPositionLimit[:] = -7.0
    np.testing.assert_array_equal(m2.model.gravity.linear, g2)
    assert m2.model.inertias[3].mass == mass2
    assert not np.any(m2.model.lowerPositionLimit == -7.0)
    # and the model equals the one parsed from a fresh render
    urdf.clear_render_cache()
    ref = pin.buildModelFromXML(urdf.render(paper_params, "assembly"))
    assert list(m2.model.names) == list(ref.names)
    for i in range(ref.njoints):
        np.testing.assert_array_equal(m2.model.inertias[i].inertia, ref.inertias[i].inertia)
        np.testing.assert_array_equal(m2.model.jointPlacements[i].homogeneous,
                                      ref.jointPlacements[i].homogeneous)


def test_texts_equal_the_minidom_header_route_and_names_share_one_xacro_run(
        monkeypatch, paper_params):
    """The header joined to a cached xacro output is the text of one xacro run with the
    comment inserted into its DOM (odd names, the other preset, two subsystems); parameter
    sets that differ only in their name (``c_a`` is in the closure file, not the URDF) run
    xacro once between them."""
    urdf.clear_render_cache()
    runs: list[str] = []
    real = urdf._xacro_output

    def counted(tparams, template):
        runs.append(template.name)
        return real(tparams, template)

    monkeypatch.setattr(urdf, "_xacro_output", counted)
    renamed = [dataclasses.replace(paper_params, name=n) for n in ("pàpér ünïcode",
                                                                   "it's \"quoted\": #1", "")]
    cases = [(paper_params, "assembly"), (paper_params, "exo"),
             (load_preset("authors-code"), "exo")] + [(p, "exo") for p in renamed]
    for p, which in cases:
        assert urdf.render(p, which) == urdf._render_with_minidom_header(p, which), p.name
    # one xacro run per document: the renamed papers reuse the paper's exo output
    assert runs == ["assembly.urdf.xacro", "exo.urdf.xacro", "exo.urdf.xacro"]
    c_a = paper_params.with_overrides({"wrist.c_a": 0.6})
    assert urdf.template_parameters(c_a)["preset"] != urdf.template_parameters(
        paper_params)["preset"]
    text = urdf.render(c_a, "assembly")
    assert len(runs) == 3 and "paper+wrist.c_a=0.6" in text.splitlines()[1]


def test_a_template_that_reads_the_name_keeps_it_in_the_key(tmp_path, monkeypatch, paper_params):
    root = tmp_path / "urdf"
    shutil.copytree(urdf.urdf_root(), root)
    monkeypatch.setenv("TAWEX_URDF_DIR", str(root))
    macro = root / "xacro" / "exo.urdf.xacro"
    text = macro.read_text()
    macro.write_text(text.replace("</robot>", '<link name="${P[\'preset\'][:1]}_named"/></robot>'))
    urdf.clear_render_cache()
    a = urdf.render(paper_params, "exo")
    b = urdf.render(dataclasses.replace(paper_params, name="zeta"), "exo")
    assert '<link name="p_named"/>' in a and '<link name="z_named"/>' in b


def test_in_memory_parameters_give_the_parameter_file_text(paper_params):
    """The templates read the document handed over as ``params_data`` as they read the YAML
    file the xacro command is given: the same data, the same text (the subsystem and the
    moved parameters the header-route test above, odd names included, does not run)."""
    for p in _variants(paper_params)[:3]:  # the three contents (the rest differ in the name)
        doc = urdf.template_parameters(p)
        assert yaml.safe_load(urdf._dump(doc, sort_keys=False)) == doc, p.name
    rng = np.random.default_rng(7)
    moved = paper_params.with_overrides({
        "exo.d_5": rng.uniform(-0.15, 0.15, 3).tolist(),
        "wrist.d_S1": rng.uniform(-0.15, 0.15, 3).tolist(),
        "exo.R_1": {"rpy_deg": rng.uniform(-30, 30, 3).tolist()},
        "wrist.R_S2": {"rpy_deg": rng.uniform(-30, 30, 3).tolist()}})
    for p, which in ((paper_params, "forearm"), (moved, "assembly")):
        assert urdf.render(p, which) == urdf._render_with_minidom_header(p, which), which


def test_generate_validates_a_text_once_and_digests_once(monkeypatch, tmp_path, paper_params):
    """write then check_drift validate each of the three texts once; a text not seen before
    is validated, and its three renders share one header digest (a renamed preset: new texts
    on the xacro outputs of the paper)."""
    seen: list[str] = []
    real = urdf.validate_urdf

    def counted(text, which="assembly"):
        seen.append(which)
        return real(text, which)

    monkeypatch.setattr(urdf, "validate_urdf", counted)
    urdf._validated.clear()
    first = urdf.write(paper_params, tmp_path)
    assert urdf.check_drift(paper_params, tmp_path) == []
    assert sorted(seen) == ["assembly", "exo", "forearm"]
    dumps: list[bool] = []
    real_dump = urdf._dump

    def dump(doc, sort_keys):
        dumps.append(sort_keys)
        return real_dump(doc, sort_keys)

    monkeypatch.setattr(urdf, "_dump", dump)
    renamed = urdf.generate(dataclasses.replace(paper_params, name="validated once"))
    assert dumps == [True, False] and len(seen) == 6  # one digest; the params file
    assert all("'validated once'" in renamed[f"{s}.urdf"] for s in urdf.SUBSYSTEMS.values())
    urdf._validated.clear()
    assert {p.name: p.read_text() for p in first} == urdf.generate(paper_params).files
    assert len(seen) == 9


def test_xacro_compiles_through_the_memo_only_during_a_run(tmp_path, paper_params):
    """The memoized ``compile`` is xacro's for the run alone, also when it fails; and the
    memo's texts equal the ones xacro compiles itself (the plain xacro command in
    tests/description/test_urdf.py)."""
    import xacro

    template = urdf.template_dir() / "exo.urdf.xacro"
    assert "compile" not in vars(xacro)
    urdf._memo_compile.cache_clear()
    text = urdf._xacro_output(urdf.template_parameters(paper_params), template)
    assert "compile" not in vars(xacro) and urdf._memo_compile.cache_info().hits > 0
    assert 'name="exo_joint6"' in text
    bad = tmp_path / "bad.urdf.xacro"
    bad.write_text('<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="${1 +}"/>')
    with pytest.raises(UrdfError, match=r"xacro failed on bad\.urdf\.xacro"):
        urdf._run_xacro(bad, {})
    assert "compile" not in vars(xacro)
