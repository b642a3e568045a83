"""A parameter's valid range (Parameter.restrict): refused values name the parameter, the value, the range and why.

The rule of the project: a value outside what a model is valid for (a reduced basis, a design box, a
linearisation) is refused with an error naming the parameter, the value and the valid range — wherever a
value enters: a value checked by the model, a new default assigned, or a restriction that would leave out
the current value.
"""

from __future__ import annotations

import pytest

from gearsym import ModelError, Parameter, System
from gearsym.symbols import VALID_RANGE_ROUNDING
from components.rigid_body import RigidBody


def _gamma() -> Parameter:
    return Parameter("ring.gamma", 1.1, "1", "thickness ratio", lower=1.0, lower_inclusive=False)


def test_parameter_valid_range_refuses_values_outside_naming_range_and_reason():
    gamma = _gamma()
    gamma.restrict(1.06, 1.30, "the design box of the basis")
    assert gamma.check(1.30) == 1.30
    with pytest.raises(ModelError, match=r"^parameter ring.gamma = 1.35 is outside \[1.06, 1.3\]: the design box of the basis$"):
        gamma.check(1.35)
    with pytest.raises(ModelError, match=r"breaks the rule ring.gamma > 1"):  # the physical bound still comes first
        gamma.check(0.9)


def test_parameter_pinned_value_allows_only_rounding():
    stiffness = Parameter("ring.support_axial", 6e10, "N/m", "axial support", lower=0.0)
    stiffness.restrict(6e10, 6e10, "the basis was computed there only")
    assert stiffness.check(6e10 * (1 + 0.5 * VALID_RANGE_ROUNDING)) > 0
    with pytest.raises(ModelError, match=r"ring.support_axial = 6.0001e\+10 N/m is not 6e\+10 N/m: the basis was computed"):
        stiffness.check(6.0001e10)


def test_parameter_new_default_outside_its_range_is_refused():
    gamma = _gamma()
    gamma.restrict(1.06, 1.30, "box")
    gamma.value = 1.2
    with pytest.raises(ModelError, match="is outside"):
        gamma.value = 1.4
    assert gamma.value == 1.2


def test_parameter_restrictions_narrow_and_must_keep_the_value():
    gamma = _gamma()
    gamma.restrict(1.0, 1.2, "first model")
    gamma.restrict(1.05, 1.5, "second model")
    assert gamma.valid_range[:2] == (1.05, 1.2)
    assert "first model" in gamma.valid_range[2] and "second model" in gamma.valid_range[2]
    with pytest.raises(ModelError, match="does not meet the earlier one"):
        gamma.restrict(1.3, 1.4, "third model")
    with pytest.raises(ModelError, match=r"ring.gamma = 1.1 is outside \[1.15, 1.2\]"):
        gamma.restrict(1.15, 1.2, "a range without the current value")
    assert gamma.valid_range[:2] == (1.05, 1.2)  # a refused restriction leaves the earlier one
    with pytest.raises(ModelError, match="lower ≤ upper"):
        gamma.restrict(1.2, 1.1, "empty")


def test_model_parameter_values_apply_the_valid_range():
    """Model.parameter_values checks every given value against the range (a model of one rigid body)."""
    body = RigidBody("body", 2.0, 1.0, planar=True)
    system = System()
    system.add(body)
    model = system.assemble()
    mass = model.parameter("body.mass")
    mass.restrict(1.5, 2.5, "a linearisation made for this mass range")
    model.parameter_values({"body.mass": 2.4})
    with pytest.raises(ModelError, match=r"body.mass = 3 kg is outside \[1.5, 2.5\] kg: a linearisation"):
        model.parameter_values({"body.mass": 3.0})
