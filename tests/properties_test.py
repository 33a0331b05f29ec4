"""The property table against the aircraft's catalogue: a misspelt name is caught."""

import pytest

from dlc import properties as P
from dlc.sim import Simulator


@pytest.fixture(scope="module")
def catalog():
    s = Simulator()
    return s.catalog


def test_every_required_property_is_in_the_model(catalog):
    P.check_catalog(catalog)  # raises if one is missing


def test_misspelt_name_is_caught_and_named(catalog):
    bad = P.Prop("fcs/ext/pitch-engaged", "0/1", "rw", "misspelt")
    with pytest.raises(P.PropertyCatalogError) as exc:
        P.check_catalog(catalog, props=P.REQUIRED + (bad,))
    assert "fcs/ext/pitch-engaged" in str(exc.value)
    assert "1 missing" in str(exc.value)


def test_writing_a_read_only_property_is_caught(catalog):
    ro = [e.rsplit(" (", 1)[0] for e in catalog if e.endswith("(R)")]
    assert ro, "the catalogue should list read-only properties"
    bad = P.Prop(ro[0], "-", "w", "written but read-only")
    with pytest.raises(P.PropertyCatalogError, match="read-only"):
        P.check_catalog(catalog, props=(bad,))


def test_index_zero_is_implicit_in_the_catalogue():
    P.check_catalog(["gear/unit/WOW (RW)"], props=(P.Prop("gear/unit[0]/WOW", "0/1", "r", "nose wheel"),))
    with pytest.raises(P.PropertyCatalogError):
        P.check_catalog(["gear/unit/WOW (RW)"], props=(P.Prop("gear/unit[1]/WOW", "0/1", "r", "main"),))


def test_simulator_refuses_a_model_missing_a_required_property(monkeypatch):
    extra = P.Prop("fcs/ext/no-such-channel", "deg", "rw", "not in the model")
    monkeypatch.setattr(P, "REQUIRED", P.REQUIRED + (extra,))
    monkeypatch.setattr(P.check_catalog, "__defaults__", (P.REQUIRED,))
    with pytest.raises(P.PropertyCatalogError, match="fcs/ext/no-such-channel"):
        Simulator()


def test_prop_validation():
    with pytest.raises(ValueError, match="access"):
        P.Prop("a/b", "-", "x", "bad access")
    with pytest.raises(ValueError, match="name"):
        P.Prop("a b", "-", "r", "space")
