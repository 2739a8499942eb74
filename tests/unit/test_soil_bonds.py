"""The tillage soil's bond strengths come from data/tillage/soil_bonds.json (value, unit, source),
and a bad file gives one clear line naming the file and the field."""
import json

import pytest

from paddydem import parameters
from paddydem.specs import tillage as spec


def test_defaults_come_from_the_data_file():
    data = json.loads(spec.SOIL_BONDS_FILE.read_text())
    params = parameters.scene_params("tillage")
    for name in ("bond_normal", "bond_shear", "pan_bond_factor"):
        assert params[name].default == data[name]["value"]
        assert params[name].source == data[name]["source"]
    # the calibrated plough bond and a stronger pan (seed 001 §4.2.1)
    assert "calibrate_tillage_bonds" in params["bond_normal"].source
    assert params["pan_bond_factor"].default > 1.0


@pytest.mark.parametrize("entry, match", [
    ({"value": -5.0, "unit": "Pa", "source": "x"}, "bond_normal: value -5.0"),
    ({"value": 1e5, "unit": "kPa", "source": "x"}, "bond_normal: value"),
    ({"value": 1e5, "unit": "Pa"}, "bond_normal: needs"),
])
def test_bad_file_names_file_and_field(tmp_path, entry, match):
    good = json.loads(spec.SOIL_BONDS_FILE.read_text())
    good["bond_normal"] = entry
    f = tmp_path / "soil_bonds.json"
    f.write_text(json.dumps(good))
    with pytest.raises(ValueError, match=match) as exc:
        spec.load_soil_bonds(f)
    assert str(f) in str(exc.value)
    f.write_text("{not json")
    with pytest.raises(ValueError, match="cannot read"):
        spec.load_soil_bonds(f)
