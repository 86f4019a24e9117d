"""Bad input raises ValueError naming the problem (gains, conditions, time step,
vessel files). Each case says what is wrong and checks the message names it, so a
user can fix the input from the message alone.
"""

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

try:
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as tomllib

from optiride import waves
from optiride.conditions import SeaCondition, prepare_condition
from optiride.controllers import validate_gains
from optiride.simulate import GAIN_COLUMNS
from optiride.simulate import BatchSimulator
from optiride.vessel import DEFAULT_VESSEL_FILE, load_vessel

SHORT = dict(duration_s=20.0, transient_s=5.0)


@pytest.fixture(scope="module")
def sim(ferry):
    return BatchSimulator(ferry, SeaCondition(40.0, 5, **SHORT))


# ---------------------------------------------------------------------------------------
# Gains


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
@pytest.mark.parametrize("col", range(len(GAIN_COLUMNS)))
def test_non_finite_gain_names_its_column(sim, bad, col):
    g = np.zeros((3, 7))
    g[2, col] = bad
    with pytest.raises(ValueError, match=re.escape(GAIN_COLUMNS[col])):
        sim.run(g)


@pytest.mark.parametrize("shape", [(3, 6), (3, 8), (7, 3), (2, 7, 1), (6,), ()])
def test_wrong_gain_shape(sim, shape):
    with pytest.raises(ValueError, match="shape"):
        sim.run(np.zeros(shape))


def test_empty_population(sim):
    with pytest.raises(ValueError, match="empty population"):
        sim.run(np.zeros((0, 7)))


def test_non_numeric_gains():
    with pytest.raises(ValueError, match="numeric"):
        validate_gains([["a"] * 7], GAIN_COLUMNS)


def test_one_row_is_a_population_of_one(sim):
    """The documented convenience: a (7,) row is (1, 7)."""
    assert validate_gains(np.zeros(7), GAIN_COLUMNS).shape == (1, 7)


@pytest.mark.parametrize("idx", [[5], [-1], [0, 3]])
def test_history_index_outside_the_population(sim, idx):
    with pytest.raises(ValueError, match="histories"):
        sim.run(np.zeros((3, 7)), histories=idx)


@pytest.mark.parametrize("n_jobs", [0, 1.5, True, "2"])
def test_bad_n_jobs(sim, n_jobs):
    with pytest.raises(ValueError, match="n_jobs"):
        sim.run(np.zeros((1, 7)), n_jobs=n_jobs)


# ---------------------------------------------------------------------------------------
# Sea conditions


@pytest.mark.parametrize("kwargs,match", [
    (dict(duration_s=0.0), "duration_s"),
    (dict(duration_s=-60.0), "duration_s"),
    (dict(duration_s=math.nan), "duration_s"),
    (dict(transient_s=-1.0), "transient_s"),
    (dict(transient_s=math.inf), "transient_s"),
    (dict(speed_kn=0.0), "speed_kn"),
    (dict(speed_kn=-40.0), "speed_kn"),
    (dict(ssn=9), "sea state"),
    (dict(ssn=0), "sea state"),
    (dict(ssn="five"), "sea state"),
    (dict(ssn=4.7), "sea state"),            # not a sea state number: must not become SSN4
    (dict(heading_deg=-1.0), r"SeaCondition\.heading_deg must be within 0-360 deg"),
    (dict(heading_deg=360.5), r"SeaCondition\.heading_deg must be within 0-360 deg"),
    (dict(heading_deg=math.nan), r"SeaCondition\.heading_deg must be a finite number"),
    (dict(heading_deg=math.inf), r"SeaCondition\.heading_deg must be a finite number"),
    (dict(heading_deg=30.0, method="shaping_filter"), r"SeaCondition\.method.*following"),
    (dict(ssn=None), "hs and tp"),
    (dict(ssn=None, hs=3.0), "hs and tp"),
    (dict(ssn=None, hs=-1.0, tp=10.0), "hs"),
    (dict(ssn=None, hs=3.0, tp=0.0), "tp"),
    (dict(ssn=5, tp=-10.0), "tp"),
    (dict(seed=-1), "seed"),
    (dict(seed=1.5), "seed"),
    (dict(spectrum="pierson-moskowitz"), "unknown spectrum"),
    (dict(method="fft"), "method"),
])
def test_bad_sea_condition(kwargs, match):
    with pytest.raises(ValueError, match=match):
        SeaCondition(**{**dict(speed_kn=40.0, ssn=5), **kwargs})


def test_unknown_sea_state_number():
    with pytest.raises(ValueError, match=r"ssn=9"):
        waves.sea_state(9)


def test_unknown_spectrum_name():
    with pytest.raises(ValueError, match="unknown spectrum 'pm'"):
        waves.spectrum_function("pm")


@pytest.mark.parametrize("dt", [0.0, -0.05, math.nan, math.inf, "0.05", None, True])
def test_bad_time_step(ferry, dt):
    cond = SeaCondition(40.0, 5, **SHORT)
    with pytest.raises(ValueError, match="dt"):
        BatchSimulator(ferry, cond, dt=dt)
    with pytest.raises(ValueError, match="dt"):
        prepare_condition(ferry, cond, dt)


def test_record_shorter_than_two_steps(ferry):
    with pytest.raises(ValueError, match="duration_s"):
        BatchSimulator(ferry, SeaCondition(40.0, 5, duration_s=0.05, transient_s=0.0), dt=0.05)


@pytest.mark.parametrize("conds,match", [([], "at least one"), ([{"speed_kn": 40}], "SeaCondition"),
                                         ([SeaCondition(), "SSN5"], r"conditions\[1\]")])
def test_bad_condition_list(ferry, conds, match):
    with pytest.raises(ValueError, match=match):
        BatchSimulator(ferry, conds)


def test_following_seas_are_not_invertible():
    """One omega_e is met by up to three wave frequencies in following seas: the single
    inverse refuses and names the function that gives all of them."""
    with pytest.raises(ValueError, match="following and quartering seas.*encounter_branches"):
        waves.wave_frequency(np.array([1.0]), 20.0, heading=0.0)


# ---------------------------------------------------------------------------------------
# Vessel files


@pytest.fixture(scope="module")
def vessel_text():
    """The ferry in the vessel file's older form ([tfoil], [flaps] tables): its errors
    name the table; the [[actuators]] form's are checked below."""
    return (Path(__file__).parent / "data" / "ferry110_legacy_form.toml").read_text()


@pytest.mark.parametrize("line,match", [
    (None, r"actuators\[0\]: missing field 'area'"),
    ('area = "7"', r"actuators\[0\]\.area must be a number"),
    ("area = 0.0", r"actuators\[0\]: tfoil\.area must be > 0"),
    ("area = 7.0\nstal = true", r"actuators\[0\]: unknown field\(s\) \['stal'\]"),
])
def test_toml_bad_actuator_entry_is_named(tmp_path, line, match):
    text = _edit(DEFAULT_VESSEL_FILE.read_text(), "area", line, "actuators")
    with pytest.raises(ValueError, match=match):
        load_vessel(_write(tmp_path, text))


@pytest.fixture(scope="module")
def vessel_dict():
    return tomllib.loads(DEFAULT_VESSEL_FILE.read_text())


def _edit(text, key, new_line, table):
    """Replace (new_line given) or remove (None) the line 'key = ...' inside [table]."""
    out, current, done = [], None, False
    for line in text.splitlines():
        m = re.match(r"\s*\[+([^\]]+)\]+", line)
        if m:
            current = m.group(1)
        if current == table and re.match(rf"\s*{re.escape(key)}\s*=", line) and not done:
            done = True
            if new_line is not None:
                out.append(new_line)
            continue
        out.append(line)
    assert done, f"{table}.{key} not found in the vessel file"
    return "\n".join(out) + "\n"


def _write(tmp_path, text, name="vessel.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_the_default_file_loads(vessel_text, tmp_path):
    """Premise of the cases below: the unedited file is valid."""
    v = load_vessel(_write(tmp_path, vessel_text))
    assert v.hull.b33 == 4150.0 and v.actuator("tfoil") is not None and v.actuator("flaps") is not None


@pytest.mark.parametrize("table,key,match", [
    ("hull", "b33", r"hull: missing field 'b33'"),
    ("hull", "m55", r"hull: missing field 'm55'"),
    ("tfoil", "area", r"tfoil: missing field 'area'"),
    ("flaps", "rate_max_deg_s", r"flaps: missing field 'rate_max_deg_s'"),
    ("forces", "heave_den", r"forces\[0\]: missing field 'heave_den'"),
    ("wva", "x", r"wva: missing field 'x'"),
])
def test_toml_missing_field_is_named(vessel_text, tmp_path, table, key, match):
    p = _write(tmp_path, _edit(vessel_text, key, None, table))
    with pytest.raises(ValueError, match=match):
        load_vessel(p)


@pytest.mark.parametrize("table,line,match", [
    ("hull", 'b33 = "large"', r"hull\.b33 must be a number"),
    ("hull", "b33 = true", r"hull\.b33 must be a number"),
    ("hull", "m33 = -1770.0", r"hull\.m33 must be > 0"),
    ("hull", "a33 = -1.0e6", r"inertia matrix"),
    ("tfoil", 'cl_alpha = "3"', r"tfoil\.cl_alpha must be a number"),
    ("tfoil", "area = 0.0", r"tfoil\.area must be > 0"),
    ("tfoil", "angle_min_deg = 20.0", r"tfoil: angle_min must be < angle_max"),
    ("tfoil", "feedback_sign = 0.5", r"tfoil\.feedback_sign must be \+1 or -1"),
    ("tfoil", 'flow_terms = "yes"', r"tfoil\.flow_terms must be true or false"),
    ("flaps", "depth = -1.0", r"flaps\.depth must be >= 0"),
    ("forces", "speed_kn = -40.0", r"forces\[0\]\.speed_kn must be > 0"),
    ("forces", "heave_num = []", r"forces\[0\]\.heave_num must be a non-empty list"),
    ("forces", 'pitch_num = [1.0, "x"]', r"forces\[0\]\.pitch_num\[1\] must be a finite number"),
])
def test_toml_bad_value_is_named(vessel_text, tmp_path, table, line, match):
    key = line.split("=")[0].strip()
    p = _write(tmp_path, _edit(vessel_text, key, line, table))
    with pytest.raises(ValueError, match=match):
        load_vessel(p)


def test_toml_unknown_hull_field_is_named(vessel_text, tmp_path):
    p = _write(tmp_path, vessel_text.replace("[hull]\n", "[hull]\nb34 = 1.0\n"))
    with pytest.raises(ValueError, match=r"hull: unknown field.*'b34'"):
        load_vessel(p)


def test_toml_unknown_foil_field_is_named(vessel_text, tmp_path):
    """A misspelt optional foil field (here the calibrated lift_scale) must not be
    dropped silently: the user would believe it applied. The hull already rejects
    unknown fields; the foils should too."""
    p = _write(tmp_path, vessel_text.replace("[tfoil]\n", "[tfoil]\nlift_scal = 1.2\n"))
    with pytest.raises(ValueError, match=r"tfoil.*lift_scal"):
        load_vessel(p)


def test_toml_unknown_top_level_table_is_named(vessel_text, tmp_path):
    """A misspelt actuator table ([flap] for [flaps]) silently builds a ship without
    flaps; it must be an error naming the table."""
    p = _write(tmp_path, vessel_text.replace("[flaps]\n", "[flap]\n"))
    with pytest.raises(ValueError, match=r"flap"):
        load_vessel(p)


def test_toml_unstable_force_denominator(vessel_text, tmp_path):
    """Eq. 9's denominator with a sign flipped has a right-half-plane pole: the wave
    force model would be unstable."""
    bad = "heave_den = [1.0, -1.93, 9.135, 10.81, 17.02, 7.537, 2.984]"
    p = _write(tmp_path, _edit(vessel_text, "heave_den", bad, "forces"))
    with pytest.raises(ValueError, match=r"forces\[0\]\.heave_den has poles with non-negative real part"):
        load_vessel(p)


def test_toml_improper_force_model(vessel_text, tmp_path):
    bad = "pitch_num = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]"
    p = _write(tmp_path, _edit(vessel_text, "pitch_num", bad, "forces"))
    with pytest.raises(ValueError, match="improper"):
        load_vessel(p)


def test_toml_unparseable(tmp_path):
    p = _write(tmp_path, "[hull\nm33 = = 1\n")
    with pytest.raises(ValueError, match="cannot parse"):
        load_vessel(p)


def test_missing_file(tmp_path):
    with pytest.raises(ValueError, match="no such file"):
        load_vessel(tmp_path / "nowhere.toml")


def test_json_missing_field_is_named(vessel_dict, tmp_path):
    d = json.loads(json.dumps(vessel_dict))
    del d["hull"]["b33"]
    p = _write(tmp_path, json.dumps(d), "vessel.json")
    with pytest.raises(ValueError, match=r"hull: missing field 'b33'"):
        load_vessel(p)


def test_json_loads_like_toml(vessel_dict, tmp_path):
    v = load_vessel(_write(tmp_path, json.dumps(vessel_dict), "vessel.json"))
    w = load_vessel(DEFAULT_VESSEL_FILE)
    assert v.hull == w.hull and v.actuator("tfoil") == w.actuator("tfoil") and v.actuator("flaps") == w.actuator("flaps")


@pytest.mark.parametrize("value,match", [("NaN", r"hull\.b55 must be finite"),
                                         ('"2.9e6"', r"hull\.b55 must be a number"),
                                         ("null", r"hull\.b55 must be a number")])
def test_json_bad_value_is_named(vessel_dict, tmp_path, value, match):
    d = json.loads(json.dumps(vessel_dict))
    d["hull"]["b55"] = "@@"
    text = json.dumps(d).replace('"@@"', value)
    p = _write(tmp_path, text, "vessel.json")
    with pytest.raises(ValueError, match=match):
        load_vessel(p)


@pytest.mark.parametrize("text,match", [("{not json", "cannot parse"),
                                        ("[1, 2, 3]", "top level"),
                                        ('{"hull": 3}', "'hull' must be a table"),
                                        ("{}", "missing table 'hull'")])
def test_json_malformed(tmp_path, text, match):
    with pytest.raises(ValueError, match=match):
        load_vessel(_write(tmp_path, text, "vessel.json"))
