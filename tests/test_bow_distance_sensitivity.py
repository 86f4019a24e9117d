"""examples/bow_distance_sensitivity.py: the vessel it builds at each bow distance, and a
short run of the script (2 seas x 60 s) that writes its JSON and table."""

import json
from pathlib import Path

import pytest

from optiride.vessel import default_vessel

SCRIPT = Path(__file__).resolve().parents[1] / "examples" / "bow_distance_sensitivity.py"


@pytest.fixture(scope="module")
def script(load_script):
    return load_script(SCRIPT)


def test_the_vessel_at_each_distance(script):
    ferry = default_vessel(calibrated=False)
    assert script.with_bow_distance(ferry, ferry.forces[0].bow_distance) == ferry
    at0 = script.with_bow_distance(ferry, 0.0).forces[0]
    assert (at0.phase_reference, at0.bow_distance) == ("cog", 0.0)
    at70 = script.with_bow_distance(ferry, 70.0).forces[0]
    assert (at70.phase_reference, at70.bow_distance, at70.pitch) == ("bow", 70.0,
                                                                      ferry.forces[0].pitch)


def test_a_short_run_writes_the_table(script, tmp_path, capsys):
    out = tmp_path / "bds"
    assert script.main(["--distances", "0", "55", "--seeds", "2", "--duration", "60",
                        "--out", str(out)]) == 0
    data = json.loads(out.with_suffix(".json").read_text())
    assert [r["bow_distance_m"] for r in data["rows"]] == [0.0, 55.0]
    for r in data["rows"]:
        a = r["calibration"]["achieved"]
        assert a["wva_mean_abs_no_actuators_ms2"] == pytest.approx(1.62, abs=1e-4)
        assert a["wva_mean_abs_fixed_actuators_ms2"] == pytest.approx(1.37, abs=1e-4)
    # the header and one row per distance
    table = out.with_suffix(".md").read_text()
    assert table.count("\n| ") == 3 and "| 0 |" in table and "| 55 |" in table
