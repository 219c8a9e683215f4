"""Recording files (CSV, NPZ): exact round trips and clear errors for bad data."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from tawex_pin.exceptions import DataError
from tawex_pin.identification.data import (
    REQUIRED_COLUMNS,
    Recording,
    load_recording,
    save_recording,
)
from tawex_pin.identification.synth import synth_recording


@pytest.fixture(scope="module")
def rec() -> Recording:
    return synth_recording(3, noise="noisy", duration=1.0)


def _same(a: Recording, b: Recording) -> None:
    for k, v in a.columns().items():
        np.testing.assert_array_equal(b.columns()[k], v, err_msg=k)
    assert a.columns().keys() == b.columns().keys()
    assert b.meta["wrist"] == a.meta["wrist"]


@pytest.mark.parametrize("suffix", [".csv", ".npz"])
def test_round_trip_is_exact(rec: Recording, tmp_path: Path, suffix: str) -> None:
    p = save_recording(rec, tmp_path / f"r{suffix}")
    back = load_recording(p)
    _same(rec, back)
    assert back.meta["format"] == "tawex_pin recording"
    w, w2 = rec.wrist(), back.wrist()
    assert w is not None and w2 is not None
    np.testing.assert_array_equal(w.R_S2, w2.R_S2)
    assert w.c_a == w2.c_a


def test_minimal_recording_without_optional_columns(tmp_path: Path) -> None:
    t = np.arange(20) * 0.01
    rec = Recording(t=t, theta=np.zeros((20, 3)), d_w=np.full((20, 3), 0.05))
    back = load_recording(save_recording(rec, tmp_path / "m.csv"))
    assert back.theta_dot is None and back.theta_a_true is None and back.wrist() is None
    assert list(back.columns()) == list(REQUIRED_COLUMNS)
    assert back.theta_a.shape == (20, 2)


def _write_csv(path: Path, header: str, rows: np.ndarray) -> Path:
    lines = [header] + [",".join(f"{x:.17g}" for x in r) for r in rows]
    path.write_text("\n".join(lines) + "\n")
    return path


def _rows(n: int = 30) -> np.ndarray:
    t = np.arange(n) * 0.005
    return np.column_stack([t, 0.1 * np.sin(t), 0.01 * t, 0.2 * np.cos(t),
                            np.full(n, 0.01), np.full(n, 0.13), np.full(n, -0.01)])


HEADER = ",".join(REQUIRED_COLUMNS)


def test_valid_handwritten_csv_loads(tmp_path: Path) -> None:
    rec = load_recording(_write_csv(tmp_path / "ok.csv", HEADER, _rows()))
    assert rec.n_samples == 30 and rec.duration == pytest.approx(29 * 0.005)


@pytest.mark.parametrize("case, pattern", [
    ("nan", r"line 7 \(data row 5\).*'theta_y' is not finite"),
    ("time", r"line 10 \(data row 8\).*not strictly increasing"),
    ("degrees", r"'theta_x'.*radians \(degrees given\?\)"),
    ("millimetres", r"'d_y'.*metres \(millimetres given\?\)"),
    ("theta_y_range", r"theta_y .* outside \[-pi/2, pi/2\]"),
    ("few", r"too few samples \(5\)"),
])
def test_bad_values_name_column_and_row(tmp_path: Path, case: str, pattern: str) -> None:
    rows = _rows()
    if case == "nan":
        rows[5, 2] = math.nan
    elif case == "time":
        rows[8, 0] = rows[7, 0]
    elif case == "degrees":
        rows[:, 1] = np.degrees(rows[:, 1]) + 10.0
    elif case == "millimetres":
        rows[:, 5] *= 1000.0
    elif case == "theta_y_range":
        rows[3, 2] = 1.7
    elif case == "few":
        rows = rows[:5]
    with pytest.raises(DataError, match=pattern):
        load_recording(_write_csv(tmp_path / f"{case}.csv", HEADER, rows))


@pytest.mark.parametrize("header, pattern", [
    ("t,theta_x,theta_y,theta_z,d_x,d_y", r"missing required column\(s\) \['d_z'\]"),
    ("t,theta_x,theta_x,theta_z,d_x,d_y,d_z", r"'theta_x' appears twice"),
    (HEADER + ",theta_x_dot", r"are all-or-none; missing \['theta_y_dot'"),
])
def test_bad_headers(tmp_path: Path, header: str, pattern: str) -> None:
    rows = _rows()
    ncol = len(header.split(","))
    rows = np.column_stack([rows, np.zeros((rows.shape[0], max(0, ncol - 7)))])[:, :ncol]
    with pytest.raises(DataError, match=pattern):
        load_recording(_write_csv(tmp_path / "h.csv", header, rows))


def test_extra_columns_and_trailing_blank_lines_are_accepted(tmp_path: Path) -> None:
    """Issue 10: extra columns ignored with a note; an editor's trailing blank lines accepted;
    the same numbers as the clean file (read back by the slow, line-by-line path too)."""
    from tawex_pin.exceptions import TawexNote

    rows = _rows()
    clean = load_recording(_write_csv(tmp_path / "clean.csv", HEADER, rows))
    extra = np.column_stack([rows, np.arange(rows.shape[0])])
    p = _write_csv(tmp_path / "extra.csv", HEADER + ",temperature", extra)
    p.write_text(p.read_text() + "\n\n  \n")
    with pytest.warns(TawexNote, match=r"extra column\(s\) 'temperature' ignored"):
        rec = load_recording(p)
    np.testing.assert_array_equal(rec.theta, clean.theta)
    np.testing.assert_array_equal(rec.d_w, clean.d_w)
    # a blank line inside the data is still an error naming the line
    lines = p.read_text().splitlines()
    lines.insert(4, "")
    p.write_text("\n".join(lines) + "\n")
    with pytest.raises(DataError, match=r"line 5: blank or comment line inside the data"):
        load_recording(p)


def test_units_are_blamed_only_for_a_unit_factor(rec: Recording) -> None:
    """A velocity mismatch that is no unit factor does not say "check the units"."""
    assert rec.theta_dot is not None
    with pytest.raises(DataError, match=r"factor of degrees against rad/s\. Check the units"):
        dataclasses.replace(rec, theta_dot=rec.theta_dot / (180 / np.pi))
    with pytest.raises(DataError) as info:
        dataclasses.replace(rec, theta_dot=rec.theta_dot / 20.0)
    assert "not a unit factor" in str(info.value) and "units" not in str(info.value)


def test_malformed_csv_lines(tmp_path: Path) -> None:
    p = _write_csv(tmp_path / "x.csv", HEADER, _rows())
    lines = p.read_text().splitlines()
    lines[4] = lines[4].replace(lines[4].split(",")[3], "abc", 1)
    p.write_text("\n".join(lines) + "\n")
    with pytest.raises(DataError, match=r"line 5: column 'theta_z': 'abc' is not a number"):
        load_recording(p)
    lines[4] = "0.1,0.2"
    p.write_text("\n".join(lines) + "\n")
    with pytest.raises(DataError, match=r"line 5: 2 fields, the header has 7"):
        load_recording(p)
    p.write_text("\n".join(",".join(["1"] * 7) for _ in range(20)))
    with pytest.raises(DataError, match="numbers, not a header"):
        load_recording(p)
    p.write_text("# meta: {not json\n" + HEADER + "\n")
    with pytest.raises(DataError, match="metadata is not valid JSON"):
        load_recording(p)


def test_velocity_units_mismatch_is_caught(rec: Recording) -> None:
    assert rec.theta_dot is not None
    with pytest.raises(DataError, match=r"angle columns .* disagree: d/dt of the former is 5"):
        dataclasses.replace(rec, theta_dot=rec.theta_dot / 57.3)  # construction validates
    assert rec.d_w_dot is not None
    with pytest.raises(DataError, match=r"'d_x_dot'.*m/s \(mm/s given\?\)"):
        dataclasses.replace(rec, d_w_dot=rec.d_w_dot * 1000)


def test_bad_files(tmp_path: Path, rec: Recording) -> None:
    with pytest.raises(DataError, match="no such recording file"):
        load_recording(tmp_path / "missing.csv")
    with pytest.raises(DataError, match=r"unknown recording format '\.txt'"):
        save_recording(rec, tmp_path / "r.txt")
    (tmp_path / "junk.npz").write_bytes(b"not a zip")
    with pytest.raises(DataError, match="not a readable NPZ"):
        load_recording(tmp_path / "junk.npz")
    cols: dict[str, Any] = {k: v for k, v in rec.columns().items() if k != "d_z"}
    np.savez(tmp_path / "short.npz", **cols)
    with pytest.raises(DataError, match=r"missing required column.*'d_z'"):
        load_recording(tmp_path / "short.npz")
    cols = dict[str, Any](rec.columns())
    cols["d_z"] = cols["d_z"][:-1]
    np.savez(tmp_path / "len.npz", **cols)
    with pytest.raises(DataError, match=r"column 'd_z' has 199 samples, 't' has 200"):
        load_recording(tmp_path / "len.npz")


def test_bad_wrist_metadata_is_named(rec: Recording) -> None:
    meta = {**rec.meta, "wrist": {**rec.meta["wrist"], "c_a": 1.5}}
    with pytest.raises(DataError, match=r"meta.wrist: wrist.c_a: must lie in \[0, 1\]"):
        dataclasses.replace(rec, meta=meta)
    meta = {**rec.meta, "wrist": {**rec.meta["wrist"], "d_S9": [0, 0, 0]}}
    with pytest.raises(DataError, match="unknown wrist parameter 'd_S9'"):
        dataclasses.replace(rec, meta=meta)


def test_arrays_are_read_only(rec: Recording) -> None:
    with pytest.raises(ValueError):
        rec.theta[0, 0] = 1.0


@pytest.mark.parametrize("suffix", [".csv", ".npz"])
def test_save_recording_is_atomic(rec: Recording, tmp_path: Path, monkeypatch,
                                  suffix: str) -> None:
    """A write that fails half-way leaves the previous file intact and no partial file."""
    from tawex_pin.exceptions import OutputError

    path = save_recording(rec, tmp_path / f"r{suffix}")
    before = path.read_bytes()

    def fail(*a: Any, **kw: Any) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(Path, "write_text", lambda self, *a, **kw: (
        self.write_bytes(b"partial"), fail()))
    monkeypatch.setattr(np, "savez", lambda f, **kw: (Path(f).write_bytes(b"PK"), fail()))
    with pytest.raises(OutputError, match="No space left"):
        save_recording(rec, path)
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == [path.name]
    monkeypatch.undo()
    (tmp_path / f"dir{suffix}").mkdir()
    with pytest.raises(OutputError, match="directory"):
        save_recording(rec, tmp_path / f"dir{suffix}")
