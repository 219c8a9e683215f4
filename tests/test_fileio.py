"""Atomic output: a file appears whole or not at all; write errors name the path."""

from __future__ import annotations

import pytest

from tawex_pin.exceptions import OutputError, TawexError
from tawex_pin.fileio import atomic_path, ensure_dir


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
