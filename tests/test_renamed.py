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
