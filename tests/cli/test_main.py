"""The ``tawex`` command line: JSON keys, units, errors, drift check."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tawex_pin.cli.main import build_parser, main

ROOT = Path(__file__).resolve().parents[2]


def run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_jacobian_json_keys(capsys):
    code, out, _ = run(capsys, "jacobian", "--rud", "10", "--fe", "-30", "--json")
    assert code == 0
    d = json.loads(out)
    for key in ("J_eps_u", "eigenvalues_abs", "gamma", "kappa1", "singular_values", "theta_e",
                "closure_residual"):
        assert key in d
    assert np.shape(d["J_eps_u"]) == (2, 2) and len(d["theta_e"]) == 6
    assert d["closure_residual"] < 1e-10
    np.testing.assert_allclose(d["theta_a"], np.radians([10, -30]))


def test_set_overrides_change_the_result(capsys):
    _, a, _ = run(capsys, "jacobian", "--rud", "0", "--fe", "40", "--json")
    _, b, _ = run(capsys, "jacobian", "--rud", "0", "--fe", "40", "--json",
                  "--set", "wrist.c_a=1", "--set", "exo.d_y5=0.02")
    assert json.loads(a)["J_eps_u"] != json.loads(b)["J_eps_u"]


@pytest.mark.parametrize(("argv", "needle"), [
    (["jacobian", "--rud", "0", "--fe", "0", "--set", "wrist.c_a=3"], "wrist.c_a"),
    (["jacobian", "--rud", "0", "--fe", "0", "--set", "wrist.bogus=3"], "wrist.bogus"),
    (["jacobian", "--rud", "0", "--fe", "0", "--set", "nonsense"], "KEY=VALUE"),
    (["jacobian", "--rud", "0", "--fe", "0", "--preset", "nope"], "not found"),
    (["jacobian", "--rud", "-45", "--fe", "0", "--set", "wrist.d_S3=[0.06,0.15,0.028]"],
     "no closure"),
])
def test_errors_are_one_line(capsys, argv, needle):
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and needle in err and err.startswith("tawex: error:")


def test_workspace_json(capsys, tmp_path):
    png = tmp_path / "w.png"
    code, out, _ = run(capsys, "workspace", "--step", "5", "--json", "--png", str(png))
    assert code == 0 and png.stat().st_size > 1000
    d = json.loads(out)
    for key in ("min_gamma_in_envelope", "fraction_gamma_below_0.5_in_envelope",
                "min_kappa1_in_envelope", "min_gamma", "n_points", "seconds"):
        assert key in d


@pytest.fixture(scope="module")
def fig5_run(tmp_path_factory):
    """One ``workspace --fig5 --step 5 --png DIR/my_fig.png`` (text output) for the two tests
    below (each used to run its own Fig. 5; the ``--json`` output is checked by
    test_fig5_json_needs_no_png_and_no_matplotlib): ``(code, stdout, stderr, dir, png)``."""
    import contextlib
    import io

    d = tmp_path_factory.mktemp("fig5")
    png = d / "my_fig.png"
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(["workspace", "--fig5", "--step", "5", "--png", str(png)])
    return code, out.getvalue(), err.getvalue(), d, png


def test_workspace_fig5(fig5_run):
    code, out, _, d, png = fig5_run
    assert code == 0 and png.is_file() and png.stat().st_size > 1000
    doc = json.loads((d / "fig5.json").read_text())
    assert set(doc["cases"]) == {"a", "b", "c", "d"}
    assert [line[:3] for line in out.splitlines()[:4]] == ["(a)", "(b)", "(c)", "(d)"]
    assert f"wrote {png}" in out


def test_urdf_write_and_check(capsys, tmp_path):
    assert run(capsys, "urdf", "-o", str(tmp_path))[0] == 0
    assert run(capsys, "urdf", "-o", str(tmp_path), "--check")[0] == 0
    assert run(capsys, "urdf", "-o", str(tmp_path), "--check", "--set", "exo.d_y5=0.05")[0] == 1
    assert run(capsys, "urdf", "--check")[0] == 0  # the committed URDFs


@pytest.fixture(scope="module")
def help_process() -> tuple[str, list[str]]:
    """One fresh console process ``python -X importtime -m tawex_pin jacobian --help`` for the
    two tests below (each started its own interpreter: a --help one and one that built the
    parser): its stdout and the modules it imported (``-X importtime`` names each one on
    stderr, indented by depth)."""
    r = subprocess.run([sys.executable, "-X", "importtime", "-m", "tawex_pin", "jacobian",
                        "--help"], capture_output=True, text=True, check=True,
                       env={**os.environ, "PYTHONPATH": str(ROOT)})
    modules = [line.rsplit("|", 1)[1].strip() for line in r.stderr.splitlines()
               if line.startswith("import time:") and "|" in line]
    assert "tawex_pin.cli.main" in modules and "argparse" in modules, r.stderr[-2000:]
    return r.stdout, modules


def test_help_documents_units(help_process):
    text = build_parser().format_help()
    assert "degrees" in text and "metres" in text
    sub = help_process[0]
    assert "[deg]" in sub and "SI units" in sub


def test_parser_constants_match_their_packages_and_the_parser_imports_none_of_them(
        help_process):
    """The simulate choices are named in the CLI and the view poses and identify-fit defaults
    come from tawex_pin.references, so that building the parser does not import the
    scenarios, viewer or identification packages (Pinocchio, SciPy, the controllers): they are
    the packages' values, and a fresh process that builds the parser (what ``--help`` and
    usage errors do; here the ``jacobian --help`` console process) imports none of them."""
    from tawex_pin.cli import identify, simulate, view
    from tawex_pin.identification.models import PAPER_C_D, PAPER_C_THETA
    from tawex_pin.scenarios import SCENARIOS
    from tawex_pin.viewer.poses import POSES

    assert simulate.SCENARIO_NAMES == tuple(sorted(SCENARIOS))
    # the poses and the Eq. 57 weights are the packages' own objects (tawex_pin.references)
    assert view.POSES is POSES
    assert identify.PAPER_C_D is PAPER_C_D and identify.PAPER_C_THETA is PAPER_C_THETA
    heavy = sorted(m for m in help_process[1] if m.split(".")[0] in ("pinocchio", "scipy")
                   or m.startswith(("tawex_pin.scenarios", "tawex_pin.viewer",
                                    "tawex_pin.identification", "tawex_pin.model",
                                    "tawex_pin.control")))
    assert heavy == [], heavy


def test_file_system_errors_are_one_line(capsys, tmp_path):
    f = tmp_path / "a_file"
    f.write_text("x")
    code, out, err = run(capsys, "urdf", "-o", str(f))
    assert code == 2 and out == "" and err.count("\n") == 1 and "a_file" in err
    assert f.read_text() == "x"


def test_multi_line_messages_are_one_line(capsys, tmp_path):
    p = tmp_path / "broken.yaml"
    p.write_text(":\n - : [\n")
    code, _, err = run(capsys, "jacobian", "--rud", "0", "--fe", "0", "--preset", str(p))
    assert code == 2 and err.count("\n") == 1 and "not valid YAML" in err


def test_workspace_step_must_be_positive(capsys):
    assert main(["workspace", "--step", "0"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--step: 0 deg outside [0.1, 90] deg" in err


def test_workspace_fig5_too_coarse_writes_nothing(capsys, tmp_path):
    """Checked before the first file: no stray fig5_*.npz beside a failed figure."""
    out = tmp_path / "f5"
    code, _, err = run(capsys, "workspace", "--fig5", "--step", "80", "--png",
                       str(out / "fig.png"))
    assert code == 2 and "too coarse" in err and err.count("\n") == 1
    assert not out.exists() or list(out.iterdir()) == []


def test_workspace_fig5_png_path_in_json(fig5_run):
    """fig5.json names the PNG where it really is (no move after writing)."""
    code, _, _, tmp_path, png = fig5_run
    assert code == 0 and png.is_file() and not (tmp_path / "fig5.png").exists()
    doc = json.loads((tmp_path / "fig5.json").read_text())
    assert doc["png"] == str(png)
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "fig5.json", "fig5_a.npz", "fig5_b.npz", "fig5_c.npz", "fig5_d.npz", "my_fig.png"]


def test_fig5_json_needs_no_png_and_no_matplotlib(capsys, tmp_path, monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "matplotlib", None)  # import fails like a missing package
    monkeypatch.chdir(tmp_path)
    code, out, _ = run(capsys, "workspace", "--fig5", "--step", "5", "--json")
    assert code == 0
    doc = json.loads(out)
    assert set(doc["cases"]) == set("abcd") and doc["png"] is None
    assert doc["findings"]["b_satisfying_in_envelope"] is True
    assert list(tmp_path.iterdir()) == []
