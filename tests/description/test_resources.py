"""Locating the urdf/ data (source tree, installed share dir, TAWEX_URDF_DIR)."""

from __future__ import annotations

import shutil

import pytest

from tawex_pin.description import resources
from tawex_pin.description.params import load_preset
from tawex_pin.exceptions import PresetError


def test_source_tree_is_found():
    root = resources.urdf_root()
    assert (root / "presets" / "paper.yaml").is_file()
    assert (root / "xacro" / "assembly.urdf.xacro").is_file()


def test_environment_override(tmp_path, monkeypatch):
    shutil.copytree(resources.urdf_root(), tmp_path / "urdf")
    (tmp_path / "urdf" / "presets" / "mine.yaml").write_text(
        (tmp_path / "urdf" / "presets" / "paper.yaml").read_text().replace(
            "name: paper", "name: mine").replace("c_a: 0.0 ", "c_a: 0.25 "))
    monkeypatch.setenv("TAWEX_URDF_DIR", str(tmp_path / "urdf"))
    assert resources.urdf_root() == tmp_path / "urdf"
    assert load_preset("mine").wrist.c_a == 0.25


def test_missing_data_is_a_clear_error(tmp_path, monkeypatch):
    monkeypatch.setattr(resources, "_candidates", lambda: [tmp_path / "nowhere"])
    with pytest.raises(PresetError, match="TAWEX_URDF_DIR"):
        resources.urdf_root()
