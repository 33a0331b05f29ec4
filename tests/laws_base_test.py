"""dlc.laws.base helpers of the hot path: slots_constructor, SurfaceLimits' cached limits."""

import dataclasses
import math

import numpy as np
import pytest

from dlc.laws.base import Commands, Measurement, PilotInput, SurfaceLimits, slots_constructor


@pytest.mark.parametrize("cls", [Measurement, PilotInput, Commands])
def test_slots_constructor_makes_an_equal_frozen_instance(cls):
    n = len(dataclasses.fields(cls))
    vals = tuple(float(i) + 0.5 for i in range(n))
    mk = slots_constructor(cls)
    a, b = mk(*vals), cls(*vals)
    assert type(a) is cls and a == b and hash(dataclasses.astuple(a)) == hash(dataclasses.astuple(b))
    with pytest.raises(dataclasses.FrozenInstanceError):
        a.__setattr__(dataclasses.fields(cls)[0].name, 1.0)
    with pytest.raises(TypeError):
        mk(*vals[:-1])  # every field is required (no defaults on the fast path)


def test_surface_limits_are_radians_of_the_degrees_and_copies():
    lim = SurfaceLimits(canard_min_deg=-40.0, canard_max_deg=20.0, elevator_min_deg=-25.0, elevator_max_deg=25.0)
    np.testing.assert_array_equal(lim.lower_rad, [math.radians(-40.0), math.radians(-25.0)])
    np.testing.assert_array_equal(lim.upper_rad, [math.radians(20.0), math.radians(25.0)])
    lo = lim.lower_rad
    lo[0] = 0.0  # a caller's array: the limits stay
    assert lim.lower_rad[0] == math.radians(-40.0)
    assert dataclasses.replace(lim, canard_max_deg=10.0).upper_rad[0] == math.radians(10.0)
    assert lim == SurfaceLimits(-40.0, 20.0, -25.0, 25.0)


def test_the_fast_constructors_make_ordinary_instances():
    """The twin-class fill (same slots, then ``__class__``): the instance has the class's slots only,
    pickles, copies, replaces and hashes like one made by the dataclass's ``__init__``."""
    import copy
    import pickle

    from dlc.laws.base import make_measurement

    v = tuple(0.25 * i for i in range(len(dataclasses.fields(Measurement)) - 1)) + (False,)
    m, ref = make_measurement(v), Measurement(*v)
    assert type(m) is Measurement and not hasattr(m, "__dict__")
    assert pickle.loads(pickle.dumps(m)) == ref and copy.copy(m) == ref and hash(m) == hash(ref)
    assert dataclasses.replace(m, t_s=9.0) == dataclasses.replace(ref, t_s=9.0)
    assert dataclasses.astuple(m) == dataclasses.astuple(ref)
    c = slots_constructor(Commands)(0.1, None, 0.2, None, None)
    assert type(c) is Commands and c == Commands(0.1, None, 0.2) and pickle.loads(pickle.dumps(c)) == c
