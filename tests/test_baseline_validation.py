"""The fixed-actuator baseline (optiride.baseline), scores on unseen seas
(optiride.study.validation) and picks that beat the fixed ship, through
``optiride.cli.main`` in-process on short records."""

import csv
import dataclasses
import json
import math
import re
import shutil

import numpy as np
import pytest

from optiride import calibrate
from optiride.baseline import description, fixed_gains, fixed_gains_by_name, held_angles
from optiride.cli import main
from optiride.conditions import SeaCondition
from optiride.heave_pitch import vessel_layout
from optiride.simulate import BatchSimulator
from optiride.study import export as ex
from optiride.study.results import read_csv, read_front
from optiride.vessel import default_vessel

# The calibration's own sea (40 kn SSN5, seed 0) cut short: 60 s scored after its
# default 50 s transient (SeaCondition), so calibrate, evaluate and inspect share it.
# The calibration's seas: dt 0.025 s, periodic on the whole simulated time
# (optiride.calibrate.conditions), which the runs here share.
SEA = ["--duration", "60", "--transient", "50", "--seeds", "1", "--n-jobs", "1",
       "--dt", "0.025", "--sea-period", "simulation"]
RUN = ["--duration", "40", "--transient", "10", "--seeds", "2", "--n-jobs", "1",
       "--pop", "8", "--quiet", "--dt", "0.025", "--sea-period", "simulation"]
VAL = ["--validation-seeds", "2", "--validation-duration", "60"]


def cli(capsys, *args):
    code = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Two short runs of the paper problem: one on the shared sea, validation off; one
    validated on 2 x 60 s new seas."""
    base = tmp_path_factory.mktemp("baseline")
    plain, validated = base / "plain", base / "validated"
    assert main(["run", "--out", str(plain), "--gens", "3", "--pop", "12", "--quiet",
                 "--validation-seeds", "0", *SEA]) == 0
    assert main(["run", "--out", str(validated), "--gens", "3", *RUN, *VAL]) == 0
    return {"plain": plain, "validated": validated}


# -- the definition --------------------------------------------------------------------

def test_fixed_gains_of_the_ferry_layout():
    """Every feedback gain 0 and the flaps' mean at 7.5 deg = mid-travel of eq. 16's
    0-15 deg (seed 000), in radians; the T-foil (no mean gain, -15..15 deg) at 0; the
    same for the MIMO structure, whatever its number of gains."""
    for structure in ("wva-pid", "wva-pitch-pid"):
        layout = vessel_layout(default_vessel(), structure)
        g = fixed_gains_by_name(layout)
        assert list(g) == list(layout.gain_names)
        assert g["fl_mean_rad"] == math.radians(7.5)
        assert all(v == 0.0 for n, v in g.items() if n != "fl_mean_rad")
        assert fixed_gains(layout).shape == (layout.n_gains,)
    assert calibrate.FLAPS_FIXED_DEG == 7.5
    np.testing.assert_array_equal(calibrate.fixed_gains()[0],
                                  fixed_gains(vessel_layout(default_vessel())))
    text = description(vessel_layout(default_vessel()))
    assert "flaps at 7.5 deg (mid-travel of 0..15 deg)" in text
    assert "tfoil at 0 deg (initial angle, no mean gain" in text


def test_actuator_without_mean_gain_keeps_its_initial_angle():
    """A foil without a bias gain whose travel excludes 0 (5..10 deg) is held at the
    loop's initial angle clip(0, lo, hi) = 5 deg, not at its mid-travel, and says so."""
    layout = vessel_layout(default_vessel())
    tf = layout.actuator("tfoil")
    moved = dataclasses.replace(tf, angle_min=math.radians(5.0), angle_max=math.radians(10.0))
    other = dataclasses.replace(layout, actuators=tuple(moved if a.name == "tfoil" else a
                                                        for a in layout.actuators))
    angle, how = held_angles(other)["tfoil"]
    assert angle == math.radians(5.0) and how == "initial angle"
    assert held_angles(other)["flaps"] == (math.radians(7.5), "mid-travel")


def _row_value(out, label):
    """The first number of the summary row ``label`` of inspect's output."""
    m = re.search(rf"^\s+{re.escape(label)}\s+(\S+)", out, re.M)
    assert m, out
    return float(m.group(1))



def test_standard_error_columns_equal_the_spread_of_the_validation_seas(runs):
    """val_se_obj_msi_pct is the standard error of the mean MSI over the 2 new seas
    (sample standard deviation over them / sqrt 2, from an independent re-simulation);
    se_obj_msi_pct is that spread for the run's own 2 realisations of 40 s: the
    variance of a time mean falls as 1/T, so it is larger by sqrt(60/40)."""
    folder = runs["validated"]
    cols, A = read_front(folder)
    for c in ("val_se_obj_msi_pct", "se_obj_msi_pct", "val_se_obj_cavitation_frac",
              "se_obj_effort_frac"):
        assert c in cols, c
    sim = BatchSimulator(default_vessel(), [SeaCondition(40.0, 5, seed=s, duration_s=60.0,
                                                         transient_s=10.0, period="simulation")
                                  for s in (2, 3)])
    msi = sim.run(A[:, [cols.index(n) for n in sim.gain_names]]).metrics["msi_pct"]
    spread = msi.std(axis=1, ddof=1)
    np.testing.assert_allclose(A[:, cols.index("val_se_obj_msi_pct")], spread / math.sqrt(2),
                               rtol=1e-9)
    np.testing.assert_allclose(A[:, cols.index("se_obj_msi_pct")],
                               spread * math.sqrt(60.0 / 40.0) / math.sqrt(2), rtol=1e-9)
    assert np.all(A[:, cols.index("val_se_obj_msi_pct")] > 0)

@pytest.mark.slow
def test_evaluate_inspect_calibrate_give_the_same_fixed_ship(runs, capsys):
    """The fixed ship's MSI on one sea (40 kn SSN5, seed 0, 60 s after 50 s): the
    calibration's gains run through the public simulator, ``evaluate --problem paper``
    without gains, and the run's fixed-actuator row in inspect and run.json agree."""
    conds = calibrate.conditions(1, 60.0)
    assert conds[0].transient_s == 50.0 and conds[0].seed == 0
    res = BatchSimulator(default_vessel(), conds).run(calibrate.fixed_gains())
    msi_cal = float(res.metrics["msi_pct"][0, 0])
    wva_cal, _, _ = calibrate.mean_abs_wva(default_vessel(), conds, gains=calibrate.fixed_gains())

    code, out, err = cli(capsys, "evaluate", "--problem", "paper", "--json", *SEA)
    assert code == 0, err
    rec = json.loads(out)
    assert rec["objectives"]["obj_msi_pct"] == pytest.approx(msi_cal, rel=1e-12)
    assert rec["metrics"]["wva_mean_abs_ms2"] == pytest.approx(wva_cal, rel=1e-12)

    code, out, err = cli(capsys, "inspect", runs["plain"])
    assert code == 0, err
    assert _row_value(out, "fixed actuators") == pytest.approx(msi_cal, rel=5e-4)  # 4 digits
    assert "flaps at 7.5 deg (mid-travel of 0..15 deg)" in out
    stored = json.loads((runs["plain"] / "run.json").read_text())
    assert "validation" not in stored       # --validation-seeds 0: none made
    fixed = ex.fixed_reference(stored)
    assert fixed["objectives"]["obj_msi_pct"] == pytest.approx(msi_cal, rel=1e-12)


# -- scores on unseen seas ----------------------------------------------------------------

def test_validation_columns_equal_an_independent_resimulation(runs):
    """val_obj_msi_pct of every front row is the mean MSI over the 2 new seas (seeds 2
    and 3, just after the run's 0 and 1) simulated here with BatchSimulator; the
    divergence constraint and the feasibility flag follow from the val_g columns."""
    folder = runs["validated"]
    cols, A = read_front(folder)
    rec = json.loads((folder / "run.json").read_text())
    v = rec["validation"]
    assert v["wave_seeds"] == [2, 3] and v["duration_s"] == 60.0 and v["n_seeds"] == 2
    assert rec["validation_settings"] == {"n_seeds": 2, "duration_s": 60.0}
    log = (folder / "run.log").read_text()       # the extra cost, in the progress output
    assert "candidate-steps" in log and "validation done in" in log
    assert v["n_solutions"] == len(A) and v["candidate_steps"] > 0
    for c in ("val_obj_msi_pct", "val_obj_cavitation_frac", "val_obj_effort_frac",
              "val_g_diverged_frac", "val_g_amp_limit_frac_excess",
              "val_g_rate_limit_frac_excess", "val_feasible"):
        assert c in cols, c
    vessel = default_vessel()
    sim = BatchSimulator(vessel, [SeaCondition(40.0, 5, seed=s, duration_s=60.0,
                                               transient_s=10.0, period="simulation")
                                  for s in (2, 3)])
    gains = A[:, [cols.index(n) for n in sim.gain_names]]
    res = sim.run(gains)
    np.testing.assert_allclose(A[:, cols.index("val_obj_msi_pct")],
                               res.metrics["msi_pct"].mean(axis=1), rtol=1e-12)
    np.testing.assert_array_equal(A[:, cols.index("val_g_diverged_frac")],
                                  res.diverged.mean(axis=1))
    g = A[:, [cols.index(c) for c in cols if c.startswith("val_g_")]]
    np.testing.assert_array_equal(A[:, cols.index("val_feasible")] > 0, np.all(g <= 0, axis=1))
    # the fixed ship on the new seas, by hand
    by_hand = np.zeros((1, len(sim.gain_names)))
    by_hand[0, list(sim.gain_names).index("fl_mean_rad")] = math.radians(7.5)
    fixed = sim.run(by_hand).metrics["msi_pct"].mean()
    assert rec["fixed_actuators"]["validation"]["objectives"]["obj_msi_pct"] == \
        pytest.approx(fixed, rel=1e-12)


@pytest.mark.slow
def test_inspect_adds_missing_validation_and_flags(runs, capsys, tmp_path):
    """An older run (front.csv without validation columns, run.json without the block)
    gets them on inspect, equal to the run's own, the original columns kept byte for
    byte; inspect prints in-sample against validation."""
    old = tmp_path / "old"
    shutil.copytree(runs["validated"], old)
    cols, rows = read_csv(old / "front.csv")
    # a run from before the validation: neither its val_* nor its se_* columns
    keep = [i for i, c in enumerate(cols) if not c.startswith(("val_", "se_"))]
    with open(old / "front.csv", "w", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow([cols[i] for i in keep])
        w.writerows([[r[i] for i in keep] for r in rows])
    stripped = (old / "front.csv").read_text()
    rec = json.loads((old / "run.json").read_text())
    for key in ("validation", "fixed_actuators"):
        rec.pop(key)
    (old / "run.json").write_text(json.dumps(rec))
    code, out, err = cli(capsys, "inspect", old)
    assert code == 0, err
    assert "validation: " in out and "in-sample against validation" in out
    assert "mean shift" in out and "worst" in out
    new_cols, new_rows = read_csv(old / "front.csv")
    assert new_cols == cols and new_rows == rows
    lines = (old / "front.csv").read_text().splitlines()
    assert [ln.split(",")[:len(keep)] for ln in lines] == \
        [ln.split(",") for ln in stripped.splitlines()]
    _, A = read_front(old)
    bad = A[(A[:, cols.index("feasible")] > 0) & (A[:, cols.index("val_feasible")] == 0)]
    if len(bad):
        assert "FLAGGED" in out
    else:
        assert "every feasible solution is feasible on the validation seas too" in out


# -- picks that help ------------------------------------------------------------------------

def _set_column(folder, column, values):
    cols, rows = read_csv(folder / "front.csv")
    j = cols.index(column)
    for r, v in zip(rows, values):
        r[j] = repr(float(v))
    with open(folder / "front.csv", "w", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(cols)
        w.writerows(rows)


def test_picks_never_worse_than_the_fixed_ship(runs, capsys, tmp_path):
    """A front where every solution but one is made worse than the fixed ship in MSI
    (and better in the others): knee, min-msi and asf all return the one that beats it,
    where a pick over the whole front would not always have."""
    folder = tmp_path / "worse"
    shutil.copytree(runs["plain"], folder)
    rec = json.loads((folder / "run.json").read_text())
    fixed = ex.fixed_reference(rec)["objectives"]["obj_msi_pct"]
    cols, A = read_front(folder)
    assert len(A) >= 3
    good = int(np.argmax(A[:, cols.index("obj_effort_frac")]))
    msi = np.where(np.arange(len(A)) == good, fixed - 1.0, fixed + 1.0 + np.arange(len(A)))
    _set_column(folder, "obj_msi_pct", msi)
    _set_column(folder, "feasible", np.ones(len(A)))
    _, A = read_front(folder)
    F = A[:, [cols.index(c) for c in cols if c.startswith("obj_")]]
    unfiltered = {m: int(A[ex.pick(F, m), cols.index("solution")]) for m in ex.PICKS}
    target = int(A[good, cols.index("solution")])
    assert any(s != target for s in unfiltered.values())    # the filter matters here
    for method in ex.PICKS:
        out_file = tmp_path / f"{method}.json"
        code, _, err = cli(capsys, "export", folder, "--pick", method, "-o", out_file)
        assert code == 0, err
        got = json.loads(out_file.read_text())
        assert got["front_solution"] == target
        assert got["objectives"]["obj_msi_pct"] < got["fixed_actuators"]["value"] == fixed


@pytest.mark.slow
def test_none_beats_the_fixed_ship(runs, capsys, tmp_path):
    """Every solution worse than the fixed ship: export refuses with one line and exit
    2 (nothing written), inspect says so and draws the baselines only."""
    folder = tmp_path / "none"
    shutil.copytree(runs["plain"], folder)
    rec = json.loads((folder / "run.json").read_text())
    fixed = ex.fixed_reference(rec)["objectives"]["obj_msi_pct"]
    _, A = read_front(folder)
    _set_column(folder, "obj_msi_pct", np.full(len(A), fixed + 0.5))
    target = tmp_path / "knee.json"
    code, out, err = cli(capsys, "export", folder, "--pick", "knee", "-o", target)
    assert code == 2 and not target.exists()
    line = err.strip().splitlines()
    assert len(line) == 1 and line[0].startswith("optiride: error:")
    assert "no candidate solution beats the fixed-actuator ship in obj_msi_pct" in line[0]
    assert "nothing to pick" in line[0]
    code, out, err = cli(capsys, "inspect", folder)
    assert code == 0, err
    assert "knee: none (no feasible solution beats the fixed-actuator ship)" in out
    assert "knee: no candidate solution beats the fixed-actuator ship" in out


def test_helping_uses_the_validation_seas_too():
    """A solution better than the fixed ship on the run's seas but worse (or infeasible)
    on the validation seas is not a candidate."""
    cols = ["solution", "obj_msi_pct", "feasible", "val_obj_msi_pct", "val_feasible"]
    A = np.array([[0, 30.0, 1, 31.0, 1],     # better on both
                  [1, 30.0, 1, 41.0, 1],     # worse on the new seas
                  [2, 30.0, 1, 31.0, 0],     # infeasible on the new seas
                  [3, 45.0, 1, 31.0, 1]])    # worse on the run's seas
    record = {"config": {"objectives": {"sickness": "msi"}}}
    fixed = {"objectives": {"obj_msi_pct": 40.0}, "metrics": {},
             "validation": {"objectives": {"obj_msi_pct": 40.0}, "metrics": {}}}
    mask, none = ex.helping(cols, A, np.ones(4, bool), record, fixed)
    assert none is None and mask.tolist() == [True, False, False, False]
    mask, none = ex.helping(cols, A[1:], np.ones(3, bool), record, fixed)
    assert not mask.any() and "no candidate solution beats" in none
