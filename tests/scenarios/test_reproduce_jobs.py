"""``tawex reproduce --jobs N``: the steps on worker processes give the numbers of ``--jobs 1``;
a failing or dying step is recorded and the others run; output lines carry their step.
(Ctrl-C: tests/cli/test_user_params.py::test_interrupted_reproduce_leaves_no_summary, which
runs the default ``--jobs``.)"""

from __future__ import annotations

import io
import json
import os
from pathlib import Path
from typing import Any

import numpy as np
from helpers import reproduce_steps as hs

from tawex_pin.cli.main import main
from tawex_pin.scenarios import reproduce as rp
from tawex_pin.scenarios import reproduce_worker as rw


def _normalised(doc: Any, root: Path) -> Any:
    """``doc`` with the output directory replaced and without timings (the only differences
    allowed)."""
    def strip(x: Any) -> Any:
        if isinstance(x, dict):
            return {k: strip(v) for k, v in x.items() if "seconds" not in k}
        return [strip(v) for v in x] if isinstance(x, list) else x

    return strip(json.loads(json.dumps(doc).replace(str(root), "OUT")))


def test_workers_give_the_numbers_of_jobs_1_and_record_failing_and_dying_steps(
        tmp_path, paper_params, monkeypatch, capsys) -> None:
    """One pool run: the real Fig. 5 step (the cheapest with numbers) against its ``jobs = 1``
    run, and helper steps that print, fail, kill their worker, or cannot be pickled."""
    def here(params, out, quick):  # a closure: cannot go to a worker, runs in this process
        return {"pid": os.getpid()}

    fig5 = next(s for s in rp.STEPS if s.name == "fig5")
    monkeypatch.setattr(rp, "STEPS", (
        fig5, rp.Step("a", hs.ok), rp.Step("bad", hs.fails), rp.Step("dies", hs.dies),
        rp.Step("b", hs.ok, uses_params=False), rp.Step("here", here)))
    par_dir, seq_dir = tmp_path / "par", tmp_path / "seq"
    log = io.StringIO()
    doc = rp.reproduce(paper_params, par_dir, True, log=log, jobs=2)
    st = doc["steps"]
    assert doc["jobs"] == 2 and list(st) == ["fig5", "a", "bad", "dies", "b", "here"]
    assert doc["failed"] == ["bad", "dies"]
    assert json.loads((par_dir / "summary.json").read_text())["failed"] == ["bad", "dies"]
    assert st["bad"]["result"]["error"] == "boom"
    assert "worker process died (signal 9)" in st["dies"]["result"]["error"]
    for name in ("a", "b"):  # b ran on a fresh worker after "dies" took its worker down
        r = st[name]["result"]
        assert st[name]["status"] == "ok" and r["pid"] != os.getpid()
        assert r["pool"] == rw.inner_workers(2) and r["quick"] is True
        assert st[name]["cpu_seconds"] >= 0.0
    assert st["b"]["preset"] == "own" and st["a"]["preset"] == paper_params.name
    assert st["here"]["result"]["pid"] == os.getpid()
    out = log.getvalue().splitlines()
    assert "[a] a line on stdout" in out and "[b] a line on stdout" in out
    assert "[a] a line on stderr" in capsys.readouterr().err

    seq = rp.reproduce(paper_params, seq_dir, True, only=("fig5",), log=io.StringIO(), jobs=1)
    assert seq["jobs"] == 1 and seq["failed"] == []
    assert _normalised(st["fig5"]["result"], par_dir) == \
        _normalised(seq["steps"]["fig5"]["result"], seq_dir)
    files = sorted(seq_dir.glob("fig5_*.npz"))
    assert len(files) == 4
    for f in files:
        with np.load(f) as x, np.load(par_dir / f.name) as y:
            assert sorted(x.files) == sorted(y.files)
            for k in (k for k in x.files if "seconds" not in k):
                np.testing.assert_array_equal(y[k], x[k], err_msg=f"{f.name}: {k}")


def test_schedule_is_short_steps_then_longest_first() -> None:
    for quick in (False, True):
        order = [s.name for s in rp.schedule(list(rp.STEPS), quick)]
        steps = {s.name: s for s in rp.STEPS}
        short = [s.name for s in rp.STEPS if s.cost < rp.SHORT_STEP_S]
        assert short and order[:len(short)] == short and sorted(order) == sorted(steps)
        rest = [(steps[n].quick_cost or steps[n].cost) if quick else steps[n].cost
                for n in order[len(short):]]
        assert rest == sorted(rest, reverse=True)


def test_bad_jobs_is_one_line(capsys, tmp_path) -> None:
    assert main(["reproduce", "--out", str(tmp_path), "--jobs", "0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--jobs" in err[0] and "0" in err[0]
