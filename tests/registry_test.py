"""The law registry: known names, missing modules skipped, real errors raised."""

import sys
import types

import pytest

from dlc.laws import registry


def test_known_laws_registered():
    names = registry.law_names()
    assert {"lq", "conventional"} <= set(names)
    assert callable(registry.get_law("lq"))
    with pytest.raises(ValueError, match="known laws"):
        registry.get_law("no-such-law")


def test_missing_module_is_skipped(monkeypatch):
    monkeypatch.setattr(registry, "LAW_MODULES", ("dlc.laws.does_not_exist_yet",))
    registry.load_known_laws()  # no error


def test_error_inside_a_law_module_is_raised(monkeypatch, tmp_path):
    pkg = tmp_path / "brokenlaws"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "bad.py").write_text("import numpy\nraise RuntimeError('bug in the law module')\n")
    (pkg / "baddep.py").write_text("import a_dependency_that_is_not_installed_xyz\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setattr(registry, "LAW_MODULES", ("brokenlaws.bad",))
    with pytest.raises(RuntimeError, match="bug in the law module"):
        registry.load_known_laws()
    monkeypatch.setattr(registry, "LAW_MODULES", ("brokenlaws.baddep",))
    with pytest.raises(ModuleNotFoundError, match="a_dependency_that_is_not_installed_xyz"):
        registry.load_known_laws()
    for m in ("brokenlaws", "brokenlaws.bad", "brokenlaws.baddep"):
        sys.modules.pop(m, None)


def test_register_validation():
    with pytest.raises(ValueError, match="name"):
        registry.register_law("", lambda *a: [])
    with pytest.raises(ValueError, match="callable"):
        registry.register_law("x_law", 3)
