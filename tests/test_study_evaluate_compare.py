"""optiride evaluate and optiride compare, in-process through ``optiride.cli.main``."""

import csv
import json
import math
import shutil

import numpy as np
import pytest

from optiride.cli import main
from optiride.conditions import SeaCondition
from optiride.simulate import GAIN_COLUMNS
from optiride.simulate import BatchSimulator
from optiride.study import compare as cmp
from optiride.study import evaluate as ev
from optiride.study.results import read_front
from optiride.vessel import default_vessel

FAST = ["--duration", "60", "--transient", "20", "--seeds", "1", "--n-jobs", "1"]


def run_cli(capsys, *args):
    code = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def assert_clean_error(code, err, *needles):
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("optiride: error:"), err
    for n in needles:
        assert n in lines[0], lines[0]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Two short runs of the paper problem with different optimiser seeds."""
    base = tmp_path_factory.mktemp("evalcmp")
    out = []
    for seed in (3, 4):
        folder = base / f"run{seed}"
        assert main(["run", "--out", str(folder), "--gens", "3", "--pop", "12", "--seed",
                     str(seed), "--quiet", *FAST]) == 0
        out.append(folder)
    return out


def _front(folder):
    cols, A = read_front(folder)
    return cols, A


def test_a_value_copied_from_the_report_into_set_gives_the_reports_score(runs, capsys):
    """The report shows gains in degrees (``tf_kp_deg_per_ms2``); those names and values,
    copied from the report's data into ``evaluate --set``, score that solution as the
    report shows it (its front.csv objectives, to the last digits the degree-radian
    round trip leaves), and the same values typed under the radian names are 57 times
    off and score differently."""
    from optiride.study.report import run_data

    run = runs[0]
    data = run_data(run, histories=0)
    table = data["table"]
    assert "tf_kp_deg_per_ms2" in data["gains"] and "fl_mean_deg" in data["gains"]
    k = next(i for i, f in enumerate(table["feasible"]) if f
             and table["tf_kp_deg_per_ms2"][i] != 0.0)
    sets = []
    for g in data["gains"]:
        sets += ["--set", f"{g}={table[g][k]!r}"]
    code, out, err = run_cli(capsys, "evaluate", run, *sets, "--json")
    assert code == 0, err
    rec = json.loads(out)
    for c in data["objectives"]:
        assert rec["objectives"][c] == pytest.approx(table[c][k], rel=1e-9, abs=1e-12), c
    # the feedback gains typed under the radian names are 57 times off and score
    # differently; the flaps' mean deflection so typed (4.2 "rad") is off their travel
    # and refused, naming it
    wrong = [s.replace("_deg", "_rad") if s.startswith(("tf_", "fl_")) and "_mean_" not in s
             else s for s in sets]
    code, out, err = run_cli(capsys, "evaluate", run, *wrong, "--json")
    assert code == 0, err
    assert json.loads(out)["objectives"] != rec["objectives"]
    mean = next(s for s in sets if s.startswith("fl_mean_deg="))
    code, _, err = run_cli(capsys, "evaluate", run, "--set", mean.replace("_deg", "_rad"))
    if float(mean.partition("=")[2]) > 15.0 * 3.141592653589793 / 180.0:
        assert_clean_error(code, err, "fl_mean_rad", "travel")
    # one quantity given twice, once per unit, is refused
    code, _, err = run_cli(capsys, "evaluate", run, "--set", "fl_mean_deg=7.5",
                           "--set", "fl_mean_rad=0.13")
    assert_clean_error(code, err, "fl_mean_deg", "fl_mean_rad", "give it once")


def test_evaluate_an_exported_solution_reproduces_its_front_row(runs, capsys, tmp_path):
    """Gains exported from a run, scored on that run's conditions, give the objectives of
    front.csv bit for bit (same seas, same kernel lane arithmetic), and a front solution
    is dominated by no other front solution."""
    run = runs[0]
    exported = tmp_path / "knee.json"
    code, _, err = run_cli(capsys, "export", run, "--pick", "knee", "-o", exported)
    assert code == 0, err
    solution = json.loads(exported.read_text())["front_solution"]
    code, out, err = run_cli(capsys, "evaluate", run, "--gains", exported, "--json")
    assert code == 0, err
    rec = json.loads(out)
    cols, A = _front(run)
    row = dict(zip(cols, A[list(A[:, cols.index("solution")]).index(solution)]))
    for name, value in rec["objectives"].items():
        assert value == row[name], name
    for name in ("msi_pct", "tf_rate_rms_rad_s", "fl_frac_rate_limit"):
        assert rec["metrics"][name] == row[name]
    assert rec["front"]["dominated"] is False and rec["front"]["dominated_by"] is None
    assert rec["feasible"] is True and set(rec["gains"]) == set(GAIN_COLUMNS)
    # the TOML and CSV exports carry the same gains
    for fmt in ("toml", "csv"):
        path = tmp_path / f"knee.{fmt}"
        assert run_cli(capsys, "export", run, "--pick", "knee", "--format", fmt, "-o", path)[0] == 0
        assert ev.read_gains_file(path) == ev.read_gains_file(exported)
    # text output: every number with a unit, the binding constraint named
    code, out, _ = run_cli(capsys, "evaluate", run, "--gains", exported)
    assert code == 0
    assert "binding constraint:" in out and "not dominated" in out
    assert "obj_msi_pct" in out and " %" in out and "deg/(m/s^2)" in out
    assert "tf_kp_deg_per_ms2" in out and "tf_kp_rad_per_ms2" not in out     # degrees for people


def test_evaluate_problem_alone_scores_the_fixed_actuator_ship(capsys):
    """No gains = the fixed-actuator ship (optiride.baseline: T-foil 0, flaps held at
    mid-travel, 7.5 deg of their 0-15 deg, seed 000 eq. 16): zero effort and zero
    actuator motion exactly, the flaps' mean angle 7.5 deg; MSI and |WVA| equal the batch
    simulator's run on the same sea condition through the public API with those gains
    written out by hand; the text output says it is the fixed ship."""
    code, out, err = run_cli(capsys, "evaluate", "--problem", "paper", "--json", *FAST)
    assert code == 0, err
    rec = json.loads(out)
    assert rec["is_fixed_actuator_ship"] is True
    assert set(rec["gains_not_given"]) == set(GAIN_COLUMNS)
    assert rec["objectives"]["obj_effort_frac"] == 0.0
    assert rec["metrics"]["tf_angle_rms_rad"] == 0.0 and rec["metrics"]["fl_rate_rms_rad_s"] == 0.0
    assert rec["metrics"]["fl_angle_mean_rad"] == pytest.approx(math.radians(7.5), rel=1e-12)
    from optiride.sea_settings import SETTINGS

    sim = BatchSimulator(default_vessel(), [SeaCondition(speed_kn=40.0, ssn=5, seed=0,
                                                         duration_s=60.0, transient_s=20.0)],
                         dt=SETTINGS["default"].dt_s)       # the command's default step
    by_hand = np.zeros((1, len(GAIN_COLUMNS)))
    by_hand[0, list(GAIN_COLUMNS).index("fl_mean_rad")] = math.radians(7.5)
    res = sim.run(by_hand)
    assert rec["objectives"]["obj_msi_pct"] == pytest.approx(float(res.metrics["msi_pct"][0, 0]),
                                                             rel=1e-12)
    assert rec["metrics"]["wva_mean_abs_ms2"] == pytest.approx(
        float(res.metrics["wva_mean_abs_ms2"][0, 0]), rel=1e-12)
    # the binding constraint with no actuator motion: both limit constraints have the
    # full allowance as margin, the divergence constraint is met exactly (g = 0)
    assert rec["constraints"]["rate_limit_frac_excess"]["margin"] == pytest.approx(0.2)
    assert rec["constraints"]["diverged_frac"] == {"g": 0.0, "margin": 0.0, "met": True}
    assert "front" not in rec
    code, out, _ = run_cli(capsys, "evaluate", "--problem", "paper", *FAST)
    assert code == 0 and "no gains given: this is the fixed-actuator ship" in out
    assert "flaps at 7.5 deg (mid-travel of 0..15 deg)" in out


def test_evaluate_set_gains_by_name(capsys):
    """--set NAME=VALUE: a flap mean of 7.5 deg alone holds the flaps there (angle mean
    equal to the command, effort exactly 0); a T-foil Kp alone moves the T-foil."""
    code, out, err = run_cli(capsys, "evaluate", "--problem", "paper", "--json", *FAST,
                             "--set", "fl_mean_rad=0.1308996938995747")
    assert code == 0, err
    rec = json.loads(out)
    assert rec["gains"]["fl_mean_rad"] == 0.1308996938995747
    assert rec["metrics"]["fl_angle_mean_rad"] == pytest.approx(0.1308996938995747, rel=1e-12)
    assert rec["objectives"]["obj_effort_frac"] == 0.0
    code, out, err = run_cli(capsys, "evaluate", "--problem", "paper", "--json", *FAST,
                             "--set", "tf_kp_rad_per_ms2=0.05")
    assert code == 0, err
    rec = json.loads(out)
    assert rec["objectives"]["obj_effort_frac"] > 0.0 and rec["metrics"]["tf_angle_rms_rad"] > 0.0


@pytest.mark.parametrize("args, needles", [
    (["--set", "tf_kq=1"], ["unknown gain 'tf_kq'", "tf_kp_rad_per_ms2", "fl_mean_rad"]),
    (["--set", "tf_kp_rad_per_ms2"], ["--set", "NAME=VALUE"]),
    (["--set", "tf_kp_rad_per_ms2=nan"], ["finite"]),
    (["--gains", "/no/such/file.json"], ["no such file"]),
])
def test_evaluate_bad_gains_are_clean_errors(capsys, args, needles):
    code, _, err = run_cli(capsys, "evaluate", "--problem", "paper", *FAST, *args)
    assert_clean_error(code, err, *needles)


def test_evaluate_needs_exactly_one_source_of_conditions(capsys, runs):
    assert_clean_error(*run_cli(capsys, "evaluate")[::2], "run folder or --problem")
    assert_clean_error(*run_cli(capsys, "evaluate", runs[0], "--problem", "paper")[::2],
                       "one of them")
    assert_clean_error(*run_cli(capsys, "evaluate", runs[0], "--duration", "30")[::2],
                       "--duration", "--problem")
    assert_clean_error(*run_cli(capsys, "evaluate", "--problem", "nope")[::2], "paper, grid")


def test_evaluate_names_the_front_solution_that_dominates(runs, capsys, tmp_path):
    """A front with a feasible solution better in every objective: the evaluated gains
    are dominated by it, and it is named."""
    run = tmp_path / "run"
    shutil.copytree(runs[0], run)
    cols, A = _front(run)
    extra = A[0].copy()
    extra[cols.index("solution")] = 99
    for c in cols:
        if c.startswith("obj_"):
            extra[cols.index(c)] = 0.0
    with open(run / "front.csv", "a", newline="") as fh:
        csv.writer(fh, lineterminator="\n").writerow([repr(float(v)) for v in extra])
    code, out, err = run_cli(capsys, "evaluate", run, "--json")
    assert code == 0, err
    front = json.loads(out)["front"]
    assert front["dominated"] is True and front["dominated_by"]["solution"] == 99
    code, out, _ = run_cli(capsys, "evaluate", run)
    assert "dominated by" in out and "solution 99" in out


def test_dominators_against_a_brute_force_reference():
    rng = np.random.default_rng(7)
    F = rng.integers(0, 4, size=(60, 3)).astype(float)
    feas = rng.random(60) > 0.2
    for f in rng.integers(0, 4, size=(20, 3)).astype(float):
        expect = [i for i in range(60) if feas[i] and all(F[i] <= f) and any(F[i] < f)]
        assert list(ev.dominators(F, feas, f)) == expect


def test_binding_constraint():
    assert ev.binding_constraint({"a": -0.1, "b": -0.05, "c": 0.0}) == "b"
    assert ev.binding_constraint({"a": 0.3, "b": 0.1, "c": 0.0}) == "a"
    assert ev.binding_constraint({"a": 0.0}) is None


def _pareto_hv_monte_carlo(F, ref, n=200_000, seed=0):
    """A plain Monte Carlo estimate of the hypervolume of F / ref against 1."""
    rng = np.random.default_rng(seed)
    P = rng.random((n, F.shape[1]))
    G = F / ref
    dominated = np.zeros(n, bool)
    for g in G:
        dominated |= np.all(P >= g, axis=1)
    return dominated.mean()


def test_compare_two_runs(runs, capsys, tmp_path):
    plot = tmp_path / "fronts.png"
    code, out, err = run_cli(capsys, "compare", *runs, "--json", "--plot", plot)
    assert code == 0, err
    rec = json.loads(out)
    assert rec["objectives"] == ["obj_msi_pct", "obj_cavitation_frac", "obj_effort_frac"]
    assert plot.stat().st_size > 5000
    ref = np.array(rec["hv_reference"])
    for folder, row in zip(runs, rec["runs"]):
        cols, A = _front(folder)
        feas = A[:, cols.index("feasible")] > 0
        F = A[feas][:, [cols.index(c) for c in rec["objectives"]]]
        assert row["n_feasible"] == int(feas.sum())
        # best of each objective: the feasible minimum of its column
        for j, c in enumerate(rec["objectives"]):
            assert row["best"][c]["value"] == F[:, j].min()
        # hypervolume: against a plain Monte Carlo estimate (3 sigma of 200 000 samples)
        mc = _pareto_hv_monte_carlo(F, ref)
        assert abs(row["hypervolume"] - mc) < 3 * np.sqrt(mc * (1 - mc) / 200_000) + 1e-9
    code, out, _ = run_cli(capsys, "compare", *runs)
    assert code == 0 and "hypervolume" in out and "best msi_pct" in out


def test_compare_refuses_different_objectives_and_single_runs(runs, capsys, tmp_path):
    other = tmp_path / "msdv"
    shutil.copytree(runs[1], other)
    text = (other / "front.csv").read_text().replace("obj_msi_pct", "obj_msdv_ms15", 1)
    (other / "front.csv").write_text(text)
    assert_clean_error(*run_cli(capsys, "compare", runs[0], other)[::2], "not comparable")
    assert_clean_error(*run_cli(capsys, "compare", runs[0])[::2], "at least two")
    assert_clean_error(*run_cli(capsys, "compare", *runs, "--plot", tmp_path / "x.pdf")[::2],
                       ".png")


def test_hypervolume_of_any_number_of_objectives():
    """Analytic boxes: one point at f in [0, 1]^m covers prod(1 - f_i)."""
    for m in (2, 3, 4):
        f = np.linspace(0.1, 0.5, m)
        assert cmp.hypervolume(f[None, :], np.ones(m)) == pytest.approx(np.prod(1 - f))
    assert cmp.hypervolume(np.array([[2.0, 0.1]]), np.ones(2)) == 0.0
    # two points: inclusion-exclusion
    F = np.array([[0.2, 0.6], [0.5, 0.3]])
    assert cmp.hypervolume(F, np.ones(2)) == pytest.approx(0.8 * 0.4 + 0.5 * 0.7 - 0.5 * 0.4)


def test_every_option_of_every_command_has_a_help_text_and_its_default(capsys):
    from optiride import cli

    for name in ("run_parser", "inspect_parser", "export_parser", "evaluate_parser",
                 "compare_parser"):
        parser = getattr(cli, name)()
        for action in parser._actions:
            assert action.help, (name, action.option_strings or action.dest)
    assert main(["--help"]) == 0
    out = capsys.readouterr().out
    for command in ("run", "inspect", "export", "evaluate", "compare"):
        assert f"  {command} " in out
    with pytest.raises(SystemExit):
        main(["run", "--help"])
    assert "(default: 64)" in capsys.readouterr().out
