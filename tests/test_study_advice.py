"""Warnings, not errors: a time step coarser than the default settings', a record too
short for a stable MSI (optiride.study.advice)."""

import math

from optiride.cli import main
from optiride.conditions import SeaCondition
from optiride.simulate import DEFAULT_DT
from optiride.study.advice import (MIN_ENCOUNTER_PERIODS, MSI_SPREAD_PCT, dt_warning,
                                   periods_needed, record_warnings)


def test_only_a_step_coarser_than_the_default_settings_is_warned_about():
    assert dt_warning(DEFAULT_DT) is None and dt_warning(0.05) is None
    assert "coarser than the default settings' step 0.05 s" in dt_warning(0.1)


def test_the_record_warning_counts_encounter_periods_at_the_spectral_peak():
    """40 kn SSN5 head seas: omega_e = 1.455 rad/s at the peak (seed 000 eqs 3-7: 1.46),
    so the 100 periods a sea periodic on the simulation needs take 100 x 2 pi / 1.455 =
    432 s of record in all; periodic on the record (half the spread: 7.5 against 14
    points x sqrt(periods)), (7.5 / 1.4)^2 = 28.7 periods, 124 s."""
    assert periods_needed("simulation") == MIN_ENCOUNTER_PERIODS
    assert MSI_SPREAD_PCT["record"] < MSI_SPREAD_PCT["simulation"]

    def cond(seed, duration, period="simulation"):
        return SeaCondition(speed_kn=40.0, ssn=5, seed=seed, duration_s=duration,
                            period=period)

    assert record_warnings([cond(0, 120.0, "record")], [0])
    assert not record_warnings([cond(0, 128.0, "record")], [0])

    need = MIN_ENCOUNTER_PERIODS * 2 * math.pi / cond(0, 1.0).peak_encounter_frequency
    assert abs(need - 432.0) < 1.0
    assert record_warnings([cond(0, 430.0)], [0])
    assert not record_warnings([cond(0, 440.0)], [0])
    assert not record_warnings([cond(0, 220.0), cond(1, 220.0)], [0, 0])   # realisations add
    (line,) = record_warnings([cond(0, 60.0), cond(0, 900.0)], [0, 1])
    assert "1 of the 2 condition groups" in line and "1 x 60 s span 14 encounter" in line


FAST = ["--seeds", "1", "--n-jobs", "1", "--transient", "10"]


def test_evaluate_warns_on_stderr_and_still_scores(capsys):
    assert main(["evaluate", "--problem", "paper", "--duration", "60", "--dt", "0.1",
                 *FAST]) == 0
    out, err = capsys.readouterr()
    lines = err.splitlines()
    assert len(lines) == 2 and all(x.startswith("optiride: warning: ") for x in lines)
    assert "coarser than the default settings' step" in lines[0]
    assert "too short for a stable MSI" in lines[1] and "124 s" in lines[1]
    assert "obj_msi_pct" in out


def test_a_long_enough_record_at_the_default_step_is_not_warned_about(capsys):
    assert main(["evaluate", "--problem", "paper", "--duration", "450", *FAST]) == 0
    assert capsys.readouterr().err == ""


def test_a_run_says_its_warnings_in_its_log(tmp_path, capsys):
    run = tmp_path / "run"
    assert main(["run", "--out", str(run), "--gens", "1", "--pop", "4", "--duration", "60",
                 *FAST]) == 0
    out = capsys.readouterr().out
    log = (run / "run.log").read_text()
    assert "warning: record too short for a stable MSI" in log
    assert "warning: record too short for a stable MSI" in out.splitlines()[1]
