"""Issue 10: run a list of bad or edge inputs through ``python -m tawex_pin`` and classify each.

Usage::

    python3 tools/bad_input_survey.py SOURCE_TREE [--only ID,ID] [--json OUT.json]

``SOURCE_TREE`` is the checkout to test (its ``tawex_pin`` is put on ``PYTHONPATH``), e.g. this
worktree, or ``git archive layout-done | tar -x -C /tmp/base`` for the state before issue 10.
Each case runs in a fresh directory holding the fixture files (a recording, its variants, a
preset in millimetres, a file and a directory in the way of outputs).

Verdicts: ``good`` (the expected behaviour: a one-line ``tawex: error:`` with exit 2 in under
10 s leaving nothing behind, a one-line warning, or a run that records what was given);
``partly`` (a clean exit but a misleading, late or noisy message: usage text over several lines,
a valid input refused, a missing warning before a related error); ``bad`` (a traceback, a hang
over 20 s, or a silently wrong or silently accepted result).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]
TIMEOUT = 20.0


def _fixtures(d: Path) -> None:
    """The recordings and files the cases refer to (made with this worktree's package)."""
    sys.path.insert(0, str(HERE))
    import numpy as np

    from tawex_pin.identification.data import save_recording
    from tawex_pin.identification.synth import synth_recording

    rec = synth_recording(1, duration=4.0)
    save_recording(rec, d / "rec.csv")
    text = (d / "rec.csv").read_text()
    (d / "trailing.csv").write_text(text + "\n\n")
    lines = text.splitlines()
    head = next(i for i, ln in enumerate(lines) if not ln.startswith("#"))
    extra = [*lines[:head], lines[head] + ",temperature",
             *(ln + ",21.5" for ln in lines[head + 1:])]
    (d / "extra.csv").write_text("\n".join(extra) + "\n")
    cols = lines[head].split(",")
    rows = np.array([[float(x) for x in ln.split(",")] for ln in lines[head + 1:]])
    deg = rows.copy()
    for c in ("theta_x", "theta_z"):
        deg[:, cols.index(c)] = np.degrees(deg[:, cols.index(c)]) + 20.0
    body = "\n".join(",".join(f"{x:.12g}" for x in r) for r in deg)
    (d / "degrees.csv").write_text(lines[head] + "\n" + body + "\n")
    vel = rows.copy()
    for c in ("theta_x_dot", "theta_y_dot", "theta_z_dot"):
        vel[:, cols.index(c)] /= 20.0
    body = "\n".join(",".join(f"{x:.12g}" for x in r) for r in vel)
    (d / "velocity20.csv").write_text(lines[head] + "\n" + body + "\n")
    (d / "empty.csv").write_text("")
    (d / "header_only.csv").write_text(lines[head] + "\n")
    (d / "rec.txt").write_text(text)
    (d / "mm.yaml").write_text("name: mm\nexo:\n  d_3: [0, 120, 0]\n  d_4: [0, 120, 0]\n")
    (d / "short.yaml").write_text("name: short\nwrist.c_a: 0.4\nexo:\n  d_y5: 0.025\n")
    (d / "a_file").write_text("in the way\n")
    (d / "a_dir").mkdir()


def _json_field(key: str, value: float) -> Callable[[str, Path], bool]:
    def check(out: str, cwd: Path) -> bool:
        try:
            return bool(abs(json.loads(out)[key] - value) < 1e-12)
        except (ValueError, KeyError, TypeError):
            return False
    return check


def _recorded_c_a(path: str, value: float) -> Callable[[str, Path], bool]:
    def check(out: str, cwd: Path) -> bool:
        import numpy as np

        try:
            with np.load(cwd / path) as z:
                meta = json.loads(str(z["meta_json"]))
            return bool(abs(meta["wrist"]["c_a"] - value) < 1e-12)
        except (OSError, KeyError, ValueError):
            return False
    return check


def _stdout_has(text: str) -> Callable[[str, Path], bool]:
    return lambda out, cwd: text in out


def _exists(path: str) -> Callable[[str, Path], bool]:
    return lambda out, cwd: (cwd / path).exists()


#: (id, category, argv, expectation, check); expectation: error | warn:TEXT | ok | either:TEXT
CASES: list[tuple[str, str, str, str, Callable[[str, Path], bool] | None]] = [
    ("A1", "angle", "jacobian --rud 1e10 --fe 0", "error", None),
    ("A2", "angle", "jacobian --rud 0 --fe -500", "error", None),
    ("A3", "angle", "jacobian --rud nan --fe 0", "error", None),
    ("A4", "angle", "jacobian --rud inf --fe 0", "error", None),
    ("A5", "angle", "jacobian --rud 40 --fe 0", "warn:range of motion", None),
    ("A6", "angle", "jacobian --rud 170 --fe 0", "either:range of motion", None),
    ("A7", "angle", "view --rud 1e10 --html v.html", "error", None),
    ("A8", "angle", "view --rud 90 --fe 0 --html v.html", "warn:range of motion", None),
    ("D1", "duration", "simulate passive --duration 1e9", "error", None),
    ("D2", "duration", "simulate passive --duration 0", "error", None),
    ("D3", "duration", "simulate passive --duration -1", "error", None),
    ("D4", "duration", "validate --duration 1e9", "error", None),
    ("D5", "duration", "identify synth -o r.csv --duration 1e12", "error", None),
    ("D6", "duration", "identify synth -o r.csv --duration 0.01", "error", None),
    ("R1", "rate", "simulate tracking --rate 1e12", "error", None),
    ("R2", "rate", "simulate passive --rate 333", "error", None),
    ("R3", "rate", "identify synth -o r.csv --rate 1e9", "error", None),
    ("R4", "rate", "identify synth -o r.csv --rate 1", "error", None),
    ("G1", "grid step", "workspace --step 1e-6", "error", None),
    ("G2", "grid step", "workspace --step 0", "error", None),
    ("G3", "grid step", "workspace --step 0.01", "error", None),
    ("G4", "grid step", "workspace --step 200 --png w.png", "error", None),
    ("G5", "grid step", "workspace --fig5 --step 80 --png f/fig.png", "error", None),
    ("S1", "size", "view --size 100000x100000 --html v.html", "error", None),
    ("S2", "size", "view --size abc --html v.html", "error", None),
    ("S3", "size", "identify evaluate m.json rec.csv --jacobian-poses -3", "error", None),
    ("S4", "size", "identify evaluate m.json rec.csv --jacobian-poses 1e9", "error", None),
    ("M1", "memory", "simulate passive --duration 3600 --rate 100000", "error", None),
    ("M2", "memory", "identify synth -o r.csv --duration 3600 --rate 100000", "error", None),
    ("M3", "memory", "simulate augmentation --duration 3600 --rate 100000", "error", None),
    ("O1", "output path", "identify synth -o a_file/r.csv", "error", None),
    ("O2", "output path", "simulate passive --duration 0.01 --out a_file", "error", None),
    ("O3", "output path", "workspace --step 5 --png a_dir", "error", None),
    ("O4", "output path", "params --save a_dir", "error", None),
    ("O5", "output path", "urdf -o a_file", "error", None),
    ("O6", "output path", "reproduce --quick --out a_file", "error", None),
    ("O7", "output path", "identify fit rec.csv -o a_dir", "error", None),
    ("O8", "output path", "validate --duration 0.01 --out a_file", "error", None),
    ("O9", "output path", "identify synth -o /proc/r.csv", "error", None),
    ("P1", "parameters", "jacobian --rud 0 --fe 0 --preset nonexistent", "error", None),
    ("P2", "parameters", "jacobian --rud 0 --fe 0 --set bogus=1", "error", None),
    ("P3", "parameters", "jacobian --rud 0 --fe 0 --set wrist.c_a=2", "error", None),
    ("P4", "parameters", "jacobian --rud 0 --fe 0 --set wrist.c_a", "error", None),
    ("P5", "parameters", "jacobian --rud 0 --fe 0 --preset mm.yaml", "warn:millimetres", None),
    ("P6", "parameters", "jacobian --rud 0 --fe 0 --set wrist.rud_range=[-45,30]",
     "warn:degrees", None),
    ("P7", "parameters", "identify fit rec.csv -o m.json --preset paper", "error", None),
    ("P8", "parameters", "simulate passive --seed 3", "error", None),
    ("P9", "parameters", "workspace --fig5 --step 10 --set wrist.c_a=0.5 --png f.png", "error",
     None),
    ("U1", "user's values", "simulate augmentation --duration 0.3 --rate 1000 --set "
     "wrist.c_a=0.4 --json", "ok", _json_field("c_a", 0.4)),
    ("U2", "user's values", "simulate tremor --duration 0.3 --rate 1000 --set wrist.c_a=0.4 "
     "--json", "ok", _json_field("c_a", 0.4)),
    ("U3", "user's values", "identify synth -o r.npz --duration 2 --set wrist.c_a=0.3", "ok",
     _recorded_c_a("r.npz", 0.3)),
    ("U4", "user's values", "params --set wrist.c_a=0.3", "ok", _stdout_has("c_a: 0.3")),
    ("U5", "user's values", "urdf", "ok", _exists("urdf_out")),
    ("U6", "user's values", "jacobian --rud 0 --fe 0 --preset short.yaml --json", "ok",
     _stdout_has('"J_eps_u"')),
    ("F1", "recording", "identify fit missing.csv -o m.json", "error", None),
    ("F2", "recording", "identify fit degrees.csv -o m.json", "error", None),
    ("F3", "recording", "identify fit trailing.csv -o m.json", "ok", _exists("m.json")),
    ("F4", "recording", "identify fit extra.csv -o m.json", "ok", _exists("m.json")),
    ("F5", "recording", "identify fit velocity20.csv -o m.json", "error", None),
    ("F6", "recording", "identify fit empty.csv -o m.json", "error", None),
    ("F7", "recording", "identify fit header_only.csv -o m.json", "error", None),
    ("F8", "recording", "identify fit rec.txt -o m.json", "error", None),
    ("C1", "usage", "nosuchcommand", "error", None),
    ("C2", "usage", "jacobian", "error", None),
    ("C3", "usage", "identify", "error", None),
    ("C4", "usage", "", "error", None),
]

#: Extra conditions on the error text (the "check the units" case must not blame units).
NOT_IN_ERROR = {"F5": "Check the units"}


def classify(case: tuple, rc: int | None, out: str, err: str, dt: float, new_files: set[str],
             cwd: Path) -> tuple[str, str]:
    cid, _, _, expect, check = case
    lines = [ln for ln in err.splitlines() if ln.strip()]
    progress = [ln for ln in lines if ln.startswith(("tawex: note:", "tawex: augmentation:",
                                                     "tawex: tremor:", "tawex: simulate:"))]
    if rc is None:
        return "bad", f"hang (> {TIMEOUT:g} s)"
    if "Traceback" in err:
        return "bad", "traceback"
    if expect == "error":
        if rc == 0:
            return "bad", "accepted silently"
        problems = []
        if rc != 2:
            problems.append(f"exit {rc}")
        errs = [ln for ln in lines if ln not in progress]
        if len(errs) != 1 or not errs[0].startswith("tawex: error:"):
            problems.append(f"{len(errs)} stderr lines")
        if dt > 10.0:
            problems.append(f"late ({dt:.0f} s)")
        if new_files:
            problems.append(f"left {sorted(new_files)}")
        bad_text = NOT_IN_ERROR.get(cid)
        if bad_text and bad_text in err:
            problems.append(f"misleading '{bad_text}'")
        return ("partly", "; ".join(problems)) if problems else ("good", lines[-1][:90])
    if expect.startswith(("warn:", "either:")):
        text = expect.split(":", 1)[1]
        if text in err and ("warning" in err or "note" in err):
            return "good", next(ln for ln in lines if text in ln)[:90]
        if expect.startswith("either:") and rc == 2 and len(lines) == 1:
            return "good", lines[0][:90]
        if rc == 0:
            return "bad", "no warning"
        return "partly", f"exit {rc} without the warning: {lines[-1][:70] if lines else ''}"
    # ok
    if rc != 0:
        return "partly", f"valid input refused (exit {rc}): {lines[-1][:70] if lines else ''}"
    if check is not None and not check(out, cwd):
        return "bad", "ran, but not on the values given"
    return "good", "ran as given"


def run_case(tree: Path, case: tuple, fixtures: Path) -> dict:
    cid, cat, argv, expect, _ = case
    with tempfile.TemporaryDirectory(prefix=f"survey_{cid}_") as tmp:
        cwd = Path(tmp)
        for f in fixtures.iterdir():
            (shutil.copytree if f.is_dir() else shutil.copy)(f, cwd / f.name)
        if cid.startswith("S3") or cid.startswith("S4"):
            subprocess.run([sys.executable, "-m", "tawex_pin", "identify", "fit", "rec.csv",
                            "-o", "m.json"], cwd=cwd, capture_output=True,
                           env={**os.environ, "PYTHONPATH": str(tree)}, timeout=60)
        before = {str(p.relative_to(cwd)) for p in cwd.rglob("*")}
        env = {**os.environ, "PYTHONPATH": str(tree)}
        t0 = time.perf_counter()
        try:
            r = subprocess.run([sys.executable, "-m", "tawex_pin", *argv.split()], cwd=cwd,
                               env=env, capture_output=True, text=True, timeout=TIMEOUT)
            rc, out, err = r.returncode, r.stdout, r.stderr
        except subprocess.TimeoutExpired as exc:
            rc, out = None, ""
            err = exc.stderr.decode() if isinstance(exc.stderr, bytes) else (exc.stderr or "")
        dt = time.perf_counter() - t0
        after = {str(p.relative_to(cwd)) for p in cwd.rglob("*")}
        new = after - before
        if expect != "error":
            new = set()
        verdict, why = classify(case, rc, out, err, dt, new, cwd)
    return {"id": cid, "category": cat, "argv": argv, "expect": expect, "exit": rc,
            "seconds": round(dt, 2), "verdict": verdict, "why": why}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("tree", type=Path)
    ap.add_argument("--only", default=None)
    ap.add_argument("--json", default=None)
    a = ap.parse_args()
    only = set(a.only.split(",")) if a.only else None
    with tempfile.TemporaryDirectory(prefix="survey_fixtures_") as fx:
        fixtures = Path(fx)
        _fixtures(fixtures)
        rows = [run_case(a.tree.resolve(), c, fixtures) for c in CASES
                if only is None or c[0] in only]
    for r in rows:
        print(f"{r['id']:<4} {r['verdict']:<7} {r['seconds']:6.1f} s  exit {r['exit']!s:<5} "
              f"{r['argv'][:60]:<60} {r['why']}")
    counts = {v: sum(r["verdict"] == v for r in rows) for v in ("good", "partly", "bad")}
    print(f"{len(rows)} tried: {counts['good']} good, {counts['partly']} partly, "
          f"{counts['bad']} bad")
    if a.json:
        Path(a.json).write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
