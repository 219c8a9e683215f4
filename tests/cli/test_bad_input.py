"""Issue 10: every bad input is refused up front with one ``tawex: error:`` line, exit code 2,
no traceback, within 10 s, and nothing left behind.

Each category of the issue (angles, durations, rates, grid steps, sizes, memory, output paths,
parameters, recordings) is a parametrised case run through :func:`tawex_pin.cli.main.main`;
a few run as real subprocesses (the console script's behaviour, traceback included).
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest
from helpers.guards import API_GUARD_S, HANG_GUARD_S

from tawex_pin.cli.main import main

ROOT = Path(__file__).resolve().parents[2]


def _degrees_csv(path: Path) -> None:
    rows = [f"{0.01 * i},{100.0 + i},0.1,0.2,0.05,0.06,0.07" for i in range(30)]
    path.write_text("t,theta_x,theta_y,theta_z,d_x,d_y,d_z\n" + "\n".join(rows) + "\n")


def _files(tmp: Path) -> None:
    (tmp / "a_file").write_text("not a directory\n")
    (tmp / "a_dir").mkdir()
    _degrees_csv(tmp / "degrees.csv")
    (tmp / "mm.yaml").write_text("name: mm\nexo:\n  d_3: [0, 120, 0]\n  d_4: [0, 120, 0]\n")


#: (category, argv with {t} for the temporary directory, text the error must contain)
CASES = [
    ("angle", "jacobian --rud 1e10 --fe 0", "--rud: 1e10 deg outside [-180, 180] deg"),
    ("angle", "jacobian --rud 0 --fe -500", "--fe: -500 deg outside [-180, 180] deg"),
    ("angle", "jacobian --rud nan --fe 0", "not a finite number"),
    ("angle", "view --rud 1e10 --html {t}/v.html", "--rud: 1e10 deg outside"),
    ("duration", "simulate passive --duration 1e9 --out {t}/sim", "--duration: 1e9 s outside"),
    ("duration", "simulate tremor --duration 0 --out {t}/sim", "--duration: 0 s outside (0"),
    ("duration", "validate --duration -1 --out {t}/val", "--duration: -1 s outside"),
    ("duration", "identify synth -o {t}/r.csv --duration 1e12", "--duration: 1e12 s outside"),
    ("duration", "patient {t}/degrees.csv -o {t}/p --tremor-duration 1",
     "tremor duration: must lie in [4, 600] s, got 1.0"),
    ("rate", "simulate tracking --rate 1e12 --out {t}/sim", "--rate: 1e12 Hz outside"),
    ("rate", "identify synth -o {t}/r.csv --rate 1e9", "--rate: 1e9 Hz outside"),
    ("grid step", "workspace --step 1e-6 --png {t}/w.png", "--step: 1e-6 deg outside [0.1"),
    ("grid step", "workspace --step 0", "--step: 0 deg outside [0.1, 90] deg"),
    ("grid step", "workspace --fig5 --step 80 --png {t}/f5/fig5.png", "too coarse to plot"),
    ("size", "view --size 100000x100000 --html {t}/v.html", "each side must lie in [16, 8192]"),
    ("size", "identify study --workers 100000 --out {t}/st", "--workers: 100000 outside [1,"),
    ("parameters", "design evaluate --scheduler-timeout 5 --population random:1",
     "--scheduler-timeout: applies to --scheduler ADDRESS only"),
    ("size", "identify evaluate m.json r.csv --jacobian-poses 1e9", "not an integer"),
    ("memory", "simulate passive --duration 3600 --rate 100000 --out {t}/sim",
     "simulation log: needs about"),
    ("memory", "simulate augmentation --duration 3600 --rate 100000 --out {t}/sim",
     "simulation log: needs about"),
    ("memory", "identify synth -o {t}/r.csv --duration 3600 --rate 100000",
     "at most 10000000 are generated"),
    ("output path", "identify synth -o {t}/a_file/r.csv", "a_file is a file, not a directory"),
    ("output path", "simulate passive --out {t}/a_file", "it is an existing file"),
    ("output path", "workspace --png {t}/a_dir", "it is a directory"),
    ("output path", "params --save {t}/a_dir", "it is a directory"),
    ("output path", "urdf -o {t}/a_file", "it is an existing file"),
    ("output path", "reproduce --quick --out {t}/a_file", "it is an existing file"),
    ("output path", "identify study --quick --out {t}/a_file", "it is an existing file"),
    ("parameters", "jacobian --rud 0 --fe 0 --preset nonexistent", "preset 'nonexistent' not"),
    ("parameters", "jacobian --rud 0 --fe 0 --set bogus=1", "bogus: unknown parameter key"),
    ("parameters", "jacobian --rud 0 --fe 0 --set wrist.c_a=2", "wrist.c_a: must lie in [0, 1]"),
    ("parameters", "identify fit {t}/degrees.csv -o {t}/m.json --preset paper",
     "identify fit takes no --preset/--set"),
    ("parameters", "simulate passive --seed 3", "scenario 'passive' has no --seed"),
    ("parameters", "simulate tracking --random-c-a", "scenario 'tracking' has no --random-c-a"),
    ("parameters", "workspace --fig5 --set wrist.c_a=0.5 --png {t}/f.png",
     "--set wrist.c_a would be replaced"),
    ("parameters", "identify synth -o {t}/r.csv --c-a 0.2 --set wrist.c_a=0.3",
     "--c-a: 0.2 contradicts --set wrist.c_a=0.3"),
    ("parameters", "identify robust-study --filter-model on --variant noisy --out {t}/rs",
     "--variant noisy has none"),
    ("recording", "identify fit {t}/none.csv -o {t}/m.json", "no such recording file"),
    ("recording", "identify fit {t}/degrees.csv -o {t}/m.json", "(degrees given?)"),
]


def _snapshot(tmp: Path) -> set[str]:
    return {str(p.relative_to(tmp)) for p in tmp.rglob("*")}


@pytest.mark.parametrize(("category", "argv", "needle"), CASES,
                         ids=[f"{c}:{a.split(' --')[0]}-{i}" for i, (c, a, _) in
                              enumerate(CASES)])
def test_bad_input_is_one_line_exit_2_fast_and_leaves_nothing(
        category: str, argv: str, needle: str, tmp_path: Path, capsys, monkeypatch) -> None:
    _files(tmp_path)
    monkeypatch.chdir(tmp_path)
    before = _snapshot(tmp_path)
    t0 = time.perf_counter()
    code = main(argv.format(t=tmp_path).split())
    dt = time.perf_counter() - t0
    out = capsys.readouterr()
    assert code == 2, (argv, out.err)
    lines = out.err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("tawex: error: "), out.err
    assert needle in lines[0], lines[0]
    assert "Traceback" not in out.err and out.out == ""
    assert dt < HANG_GUARD_S, f"{argv}: {dt:.1f} s"
    assert _snapshot(tmp_path) == before, "an output was left behind"


@pytest.mark.parametrize("argv", [
    "jacobian --rud 1e10 --fe 0",
    "jacobian --rud abc --fe 0",
    "simulate passive --duration 3600 --rate 100000",
])
def test_console_process_exits_2_with_one_line_and_no_traceback(argv: str, tmp_path: Path):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, "-m", "tawex_pin", *argv.split()], cwd=tmp_path,
                       env=env, capture_output=True, text=True, timeout=2 * HANG_GUARD_S)
    dt = time.perf_counter() - t0
    assert r.returncode == 2 and len(r.stderr.splitlines()) == 1, r.stderr
    assert "Traceback" not in r.stderr and r.stderr.startswith("tawex: error: ")
    assert dt < HANG_GUARD_S and list(tmp_path.iterdir()) == []


def test_api_refuses_a_far_closure_at_once(paper_params) -> None:
    """``solve_closure`` at 1e10 rad (or 1e10 degrees taken for radians) returns at once."""
    import numpy as np

    from tawex_pin.exceptions import ClosureError
    from tawex_pin.kinematics.closure import solve_closure

    for ta in ([1e10, 0.0], [0.0, np.radians(1e10)], [4.0, 0.0]):
        t0 = time.perf_counter()
        with pytest.raises(ClosureError, match=r"outside \[-3.142, 3.142\] rad .*degrees given"):
            solve_closure(paper_params, np.array(ta))
        assert time.perf_counter() - t0 < API_GUARD_S


def test_usage_errors_are_one_line(capsys) -> None:
    for argv in (["nosuchcommand"], ["jacobian"], ["identify"], ["simulate", "nope"]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert len(err.splitlines()) == 1 and err.startswith("tawex: error: "), err
