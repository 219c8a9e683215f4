"""Atomic output: a file appears whole or not at all; write errors name the path."""

from __future__ import annotations

import numpy as np
import pytest

from tawex_pin.exceptions import DataError, OutputError, TawexError
from tawex_pin.fileio import atomic_path, ensure_dir, load_npz, save_npz


def test_atomic_path_writes_and_keeps_nothing_else(tmp_path):
    p = tmp_path / "sub" / "a.txt"
    with atomic_path(p) as tmp:
        assert tmp.parent == p.parent and tmp.suffix == ".txt" and tmp != p
        tmp.write_text("new")
        assert not p.exists()  # nothing visible before the body finishes
    assert p.read_text() == "new"
    assert sorted(x.name for x in p.parent.iterdir()) == ["a.txt"]


def test_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    p = tmp_path / "a.txt"
    p.write_text("old")
    with pytest.raises(RuntimeError, match="boom"), atomic_path(p) as tmp:
        tmp.write_text("half")
        raise RuntimeError("boom")
    assert p.read_text() == "old"
    assert [x.name for x in tmp_path.iterdir()] == ["a.txt"]


def test_unwritable_targets_raise_output_error(tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    with pytest.raises(OutputError, match="file") as info:
        ensure_dir(f)
    assert isinstance(info.value, TawexError) and isinstance(info.value, OSError)
    with pytest.raises(OutputError, match="cannot create"), atomic_path(f / "x.json") as tmp:
        tmp.write_text("never")
    d = tmp_path / "dir"
    d.mkdir()
    with pytest.raises(OutputError, match="is a directory"), atomic_path(d) as tmp:
        tmp.write_text("never")


def test_npz_round_trip_and_errors(tmp_path):
    p = save_npz(tmp_path / "a.npz", {"x": np.arange(3.0)}, {"meta": {"k": 1}})
    arrays, js = load_npz(p, "thing", ["x"], ["meta"])
    np.testing.assert_array_equal(arrays["x"], [0.0, 1.0, 2.0])
    assert js == {"meta": {"k": 1}}
    with pytest.raises(DataError, match=r"not a thing \(missing \['y'\]\)"):
        load_npz(p, "thing", ["x", "y"])
    (tmp_path / "bad.npz").write_text("no zip")
    with pytest.raises(DataError, match="cannot read a thing"):
        load_npz(tmp_path / "bad.npz", "thing", ["x"])


def _same(a, b) -> bool:
    """Equal values and equal types all the way down (1 is not 1.0, a str is not a float)."""
    if type(a) is not type(b):
        return False
    if isinstance(a, dict):
        return list(a) == list(b) and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    return bool(a == b) or (a != a and b != b)  # NaN


def test_yaml_load_is_safe_load_on_every_shipped_yaml_file():
    """libyaml's parse (when present) gives the objects PyYAML's pure-Python safe_load gives,
    on every YAML file of the repository and on override-style snippets."""
    import yaml

    from tawex_pin.description.resources import urdf_root
    from tawex_pin.fileio import SAFE_LOADER, yaml_load

    files = sorted(urdf_root().rglob("*.yaml"))
    assert len(files) >= 7
    texts = [f.read_text() for f in files] + [
        "0.37", "[0.06, 0.15, 0.028]", "{rpy_deg: [1, -2.5e-3, 30]}", "1e-3", ".inf", "~",
        "yes", "'0.1'", "0x1F", "2026-12-16", "- a\n- 1\n- 1.0\n", ""]
    for text in texts:
        assert _same(yaml_load(text), yaml.safe_load(text)), text[:60]
    with pytest.raises(yaml.YAMLError):
        yaml_load("a: [1, 2\nb: 3")
    assert SAFE_LOADER is getattr(yaml, "CSafeLoader", yaml.SafeLoader)
