"""The networks' settings record the foundation model: a dataset of rigid sleepers is built,
its settings read back, and weights whose model block is malformed are refused."""

import json

import numpy as np
import pytest

from clmfit.errors import InputError
from clmfit.soil.foundations import FoundationRow
from clmfit.surrogate.dataset import sweep
from clmfit.surrogate.geometry import check_spectra_model, split_geometry
from clmfit.surrogate.sweep import SweepSettings, default_settings, soil_spectra
from clmfit.surrogate.weights import check_info


def test_default_settings_read_as_before_and_a_rigid_model_is_recorded():
    # Today's model leaves no trace: settings (and resumable datasets) read as before.
    assert "foundation" not in default_settings().as_dict()
    rigid = default_settings(geometry=FoundationRow(patch_y_m=2.6, rails=2, foundation="rigid"))
    d = rigid.as_dict()
    assert d["geometry"] == {"spacing_m": 0.6, "n": 20, "patch_x_m": 0.25, "patch_y_m": 2.6}
    assert d["foundation"]["foundation"] == "rigid" and d["foundation"]["rails"] == 2
    check_info({"settings": d}, "w.json")  # accepted
    back = SweepSettings(**{**d, "freq_hz": tuple(d["freq_hz"])})
    assert split_geometry(FoundationRow(**back.geometry, **back.foundation))[1] == d["foundation"]


def test_a_rigid_dataset_row_is_the_rigid_solvers(tmp_path):
    settings = default_settings(geometry=FoundationRow(n=3, foundation="rigid"))
    settings = SweepSettings(**{**settings.as_dict(),
                                "freq_hz": tuple(np.arange(2.0, 41.0, 2.0)), "fmax_hz": 40.0})
    soil = (160e6, 1600.0, 0.3, 4e-4)
    spectra = soil_spectra(soil, settings)
    assert spectra.metadata["foundation"] == "rigid"
    path = tmp_path / "d.csv"
    report = sweep(path, 1, settings=settings, workers=1)
    assert report.failed == 0
    header = json.loads(next(line for line in path.read_text().splitlines()
                             if line.startswith("# settings: "))[len("# settings: "):])
    assert header["foundation"]["foundation"] == "rigid"


@pytest.mark.parametrize(("block", "word"), [
    ({"foundation": "stiff"}, "foundation.foundation is 'stiff'"),
    ({"rails": 3}, "foundation.rails is 3"),
    ({"welded": "yes"}, "foundation.welded is 'yes'"),
    ({"colour": "red"}, "foundation.colour: unknown"),
    ("rigid", "expected an object"),
])
def test_a_malformed_model_block_is_refused_in_one_line(block, word):
    d = default_settings().as_dict()
    d["foundation"] = block
    with pytest.raises(InputError, match=word) as err:
        check_info({"settings": d}, "w.json")
    assert "\n" not in str(err.value)


def test_spectra_without_the_new_keys_are_todays_model():
    # An FE export or an older clmfit file: flexible, mean, one rail, free.
    check_spectra_model({"n": "20"}, default_settings().as_dict())
    with pytest.raises(InputError, match="receiver centre in the file, mean in the weights"):
        check_spectra_model({"receiver": "centre"}, None)
