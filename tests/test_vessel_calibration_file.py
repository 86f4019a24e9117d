"""The calibration travels with the vessel file: a copy of the ferry's file behaves
exactly like the default vessel, and a user's calibration is written outside the
package and named by the user's vessel file."""

import json
import re

import pytest

from optiride import calibrate
from optiride.cli import main
from optiride.vessel import DEFAULT_CALIBRATION_FILE, DEFAULT_VESSEL_FILE, default_vessel, load_vessel

try:
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as tomllib

FAST = ["--duration", "60", "--transient", "20", "--seeds", "1", "--n-jobs", "1"]
UNCALIBRATED_TABLE = re.compile(r"\n\[calibration\]\n.*", re.S)


def _evaluate(capsys, *extra):
    assert main(["evaluate", "--problem", "paper", "--json", *FAST, *map(str, extra)]) == 0
    return json.loads(capsys.readouterr().out)


def test_the_ferry_file_carries_the_stored_calibration():
    own = tomllib.loads(DEFAULT_VESSEL_FILE.read_text())["calibration"]
    stored = json.loads(DEFAULT_CALIBRATION_FILE.read_text())
    assert own["damping_scale"] == stored["damping_scale"]
    assert own["tfoil_area_scale"] == stored["tfoil_area_scale"]


def test_a_copy_of_the_ferry_file_scores_like_the_default(tmp_path, capsys):
    """Evaluated through the CLI on the same seas, the copy gives the default ferry's
    numbers exactly; the same file without its calibration does not (the ship alone is
    then over-damped: MSI differs by more than a point)."""
    copy = tmp_path / "copy.toml"
    copy.write_text(DEFAULT_VESSEL_FILE.read_text())
    default = _evaluate(capsys)
    copied = _evaluate(capsys, "--vessel", copy)
    assert copied["objectives"] == default["objectives"]
    assert copied["metrics"] == default["metrics"]
    bare = tmp_path / "uncalibrated.toml"
    bare.write_text(UNCALIBRATED_TABLE.sub("\n", DEFAULT_VESSEL_FILE.read_text()))
    assert "[calibration]" not in bare.read_text()
    uncal = _evaluate(capsys, "--vessel", bare)
    assert abs(uncal["objectives"]["obj_msi_pct"] - default["objectives"]["obj_msi_pct"]) > 1.0
    v = load_vessel(copy)
    d = default_vessel()
    assert v.hull == d.hull and v.actuator("tfoil") == d.actuator("tfoil") and v.actuator("flaps") == d.actuator("flaps")
    assert load_vessel(copy, calibrated=False).hull.damping_scale == 1.0


@pytest.mark.slow
def test_calibrate_a_users_vessel_and_name_the_result(tmp_path, capsys):
    """python -m optiride.calibrate --vessel FILE -o FILE: a short calibration (2 seeds
    of 30 s) meets its two targets on its own seas, and a vessel file that names the
    record by a relative path gets exactly its two scales."""
    mine = tmp_path / "mine.toml"
    text = UNCALIBRATED_TABLE.sub("\n", DEFAULT_VESSEL_FILE.read_text())
    mine.write_text(text.replace("area = 7.0", "area = 9.0", 1))
    assert "area = 9.0" in mine.read_text()
    out = tmp_path / "mine_cal.json"
    assert calibrate.main(["--vessel", str(mine), "--seeds", "2", "--duration", "30",
                           "-o", str(out)]) == 0
    rec = json.loads(out.read_text())
    assert rec["vessel_file"] == str(mine.resolve())
    assert rec["achieved"]["wva_mean_abs_no_actuators_ms2"] == pytest.approx(1.62, abs=1e-4)
    assert rec["achieved"]["wva_mean_abs_fixed_actuators_ms2"] == pytest.approx(1.37, abs=1e-4)
    named = tmp_path / "mine_calibrated.toml"
    named.write_text('calibration = "mine_cal.json"\n' + mine.read_text())
    v = load_vessel(named)
    assert v.hull.damping_scale == rec["damping_scale"]
    assert v.actuator("tfoil").area == 9.0 * rec["tfoil_area_scale"] == rec["tfoil_area_m2"]
    assert "written to" in capsys.readouterr().out


def test_calibrate_never_writes_into_the_package(capsys):
    target = DEFAULT_CALIBRATION_FILE.parent / "mine.json"
    assert calibrate.main(["--seeds", "2", "-o", str(target)]) == 2
    err = capsys.readouterr().err
    assert "refusing to write into the optiride package" in err and len(err.splitlines()) == 1
    assert not target.exists()


@pytest.mark.parametrize("line, needle", [
    ('calibration = "nowhere.json"', "nowhere.json"),
    ("calibration = 3", "'calibration' must be a table"),
])
def test_a_bad_calibration_entry_is_named(tmp_path, line, needle):
    p = tmp_path / "v.toml"
    p.write_text(line + "\n" + UNCALIBRATED_TABLE.sub("\n", DEFAULT_VESSEL_FILE.read_text()))
    with pytest.raises(ValueError, match=re.escape(needle)):
        load_vessel(p)


def test_a_bad_calibration_table_is_named(tmp_path):
    p = tmp_path / "v.toml"
    p.write_text(DEFAULT_VESSEL_FILE.read_text().replace("damping_scale = 1.3513",
                                                         "damping_scale = -1.3513"))
    assert "damping_scale = -1.3513" in p.read_text()
    with pytest.raises(ValueError, match=r"calibration: 'damping_scale' must be a positive number"):
        load_vessel(p)


def test_a_target_the_vessel_cannot_meet_is_one_line(tmp_path, capsys):
    """A ship whose waves-to-forces are a fifth of the seed's (eqs 9-10's numerators x
    0.2): its accelerations are a fifth, so no damping scale of the bracket brings the
    ship alone to 1.62 m/s^2 (its mean |WVA| is about 0.8 m/s^2 at the bracket's least
    damping); the calibration says so on one line, exit status 2."""
    weak = tmp_path / "weak.toml"
    text = (DEFAULT_VESSEL_FILE.parent / "ferry110_seed.toml").read_text()
    scaled, n = re.subn(r"^((?:heave|pitch)_num = )\[([^\]]*)\]",
                        lambda m: m.group(1) + repr([0.2 * float(v) for v in m.group(2).split(",")]),
                        text, flags=re.M)
    assert n == 2
    weak.write_text(scaled)
    out = tmp_path / "cal.json"
    assert calibrate.main(["--vessel", str(weak), "--seeds", "2", "--duration", "20",
                           "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("optiride.calibrate: error:") and "not bracketed" in err
    assert len(err.splitlines()) == 1 and not out.exists()


def test_the_vessel_block_of_run_json_loads_back(tmp_path, capsys):
    """A run on a user's vessel file: its run.json loads as a vessel file (the whole
    record or its vessel block alone) that describes itself identically, and a problem
    on it scores exactly like the original file."""
    from optiride.problems.base import vessel_fingerprint

    mine = tmp_path / "mine.toml"
    mine.write_text(DEFAULT_VESSEL_FILE.read_text().replace("area = 7.0", "area = 9.0", 1))
    run = tmp_path / "run"
    assert main(["run", "--out", str(run), "--gens", "1", "--pop", "8", "--quiet",
                 "--vessel", str(mine), *FAST]) == 0
    capsys.readouterr()
    record = json.loads((run / "run.json").read_text())
    block = tmp_path / "vessel_block.json"
    block.write_text(json.dumps(record["vessel"]))
    for path in (run / "run.json", block):
        v = load_vessel(path)
        assert v.describe() == load_vessel(mine).describe()
        assert vessel_fingerprint(v) == record["config"]["vessel_sha256"]
    assert _evaluate(capsys, "--vessel", block) == _evaluate(capsys, "--vessel", mine)
    damaged = tmp_path / "damaged.json"
    damaged.write_text(json.dumps({k: v for k, v in record["vessel"].items() if k != "hull"}))
    with pytest.raises(ValueError, match=r"damaged.json: vessel description lacks 'hull'"):
        load_vessel(damaged)
