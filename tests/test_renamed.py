"""Names the glossary (docs/design.md) settled: the new name is the class, the old one still
works for one release and says so with a DeprecationWarning."""

import pytest

import clmfit
from clmfit.soil import foundations


def test_the_row_of_soil_foundations_is_foundation_row():
    assert clmfit.FoundationRow is foundations.FoundationRow
    assert clmfit.soil.FoundationRow is foundations.FoundationRow
    row = clmfit.FoundationRow(foundation="rigid")
    assert row.foundation == "rigid" and isinstance(row, clmfit.soil.FoundationGeometry)


@pytest.mark.parametrize("home", [foundations, clmfit.soil], ids=["foundations", "soil"])
def test_the_old_name_warns_and_is_the_same_class(home):
    with pytest.warns(DeprecationWarning, match="FoundationRow"):
        old = home.Foundations
    assert old is foundations.FoundationRow


def test_an_unknown_name_is_still_an_attribute_error():
    with pytest.raises(AttributeError):
        foundations.Foundationz  # noqa: B018


def test_simulate_takes_parameters_and_the_old_keyword_warns():
    from clmfit.model import CLMParameters

    wrong = {"m_f": 1.0}  # not a set: the error names the parameter under its new name
    with pytest.raises(clmfit.InputError) as new:
        clmfit.simulate(parameters=wrong)
    assert new.value.field == "parameters" and str(new.value).startswith("parameters")
    with pytest.warns(DeprecationWarning, match="params is called parameters"), \
            pytest.raises(clmfit.InputError) as old:
        clmfit.simulate(params=wrong)
    assert str(old.value) == str(new.value)
    with pytest.raises(clmfit.InputError, match="give parameters only"):
        clmfit.simulate(parameters=wrong, params=CLMParameters(1, 1, 1, 0, 0))
    with pytest.warns(DeprecationWarning, match="lysmer_params is called lysmer_parameters"), \
            pytest.raises(clmfit.InputError, match="^lysmer_parameters"):
        clmfit.simulate(lysmer_params=wrong)
