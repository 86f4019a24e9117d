"""optiride run --config: a study file, and a run's run.json that reproduces the run."""

import pytest

from optiride.cli import main

OPTIONS = ["--duration", "40", "--transient", "10", "--seeds", "1", "--wave-seed", "2",
           "--pop", "8", "--gens", "3", "--seed", "7", "--max-rate-limit", "0.3",
           "--bound", "tf_kp_rad_per_ms2=0.01,0.5", "--n-jobs", "1", "--quiet"]
STUDY = """
problem = "paper"

[sea]
seeds = 1
wave_seed = 2
duration_s = 40.0
transient_s = 10.0

[constraints]
max_rate_limit_frac = 0.3

[bounds]
tf_kp_rad_per_ms2 = [0.01, 0.5]

[algorithm]
name = "nsga2"
pop_size = 8
seed = 7

[budget]
n_gen = 3
"""


@pytest.fixture(scope="module")
def reference_run(tmp_path_factory):
    run = tmp_path_factory.mktemp("config") / "options"
    assert main(["run", "--out", str(run), *OPTIONS]) == 0
    return run


def test_run_json_reproduces_the_run(reference_run, tmp_path, capsys):
    again = tmp_path / "again"
    assert main(["run", "--config", str(reference_run / "run.json"), "--out", str(again),
                 "--n-jobs", "1", "--quiet"]) == 0
    assert (again / "front.csv").read_bytes() == (reference_run / "front.csv").read_bytes()
    assert "the study of" in capsys.readouterr().out


@pytest.mark.slow
def test_study_file_equals_the_same_options(reference_run, tmp_path, capsys):
    study = tmp_path / "study.toml"
    study.write_text(STUDY)
    out = tmp_path / "from_file"
    assert main(["run", "--config", str(study), "--out", str(out), "--quiet"]) == 0
    assert (out / "front.csv").read_bytes() == (reference_run / "front.csv").read_bytes()
    capsys.readouterr()


@pytest.mark.parametrize("text, needles", [
    (STUDY + "\n[weather]\nx = 1\n", ["unknown field(s) ['weather']"]),
    (STUDY.replace("seeds = 1", "seeds = 1.5"), ["sea.seeds must be an integer"]),
    (STUDY.replace("seeds = 1", "seeds = 1\nhs_m = 3"), ["sea: unknown field(s) ['hs_m']"]),
    (STUDY + "\n[[profile]]\nspeed_kn = 30\nssn = 5\nweight = 0.5\n",
     ["problem = 'paper' has its own conditions"]),
    (STUDY.replace('problem = "paper"', "") + "\n[[profile]]\nspeed_kn = 30\nssn = 5\n",
     ["profile[0]: give its weight"]),
    (STUDY.replace('problem = "paper"', "") + "\n[[profile]]\nspeed_kn = 30\nhs = 2\nweight = 1\n",
     ["profile[0]: give the sea as ssn, or as hs [m] and tp [s]"]),
    (STUDY.replace('problem = "paper"', "")
     + "\n[[profile]]\nspeed_kn = 30\nssn = 5\nheading_deg = 365\nweight = 1\n",
     ["profile[0].heading_deg must be in [0, 360]"]),
    (STUDY.replace('problem = "paper"', "")
     + "\n[[profile]]\nspeed_kn = 30\nssn = 5\nheading_deg = nan\nweight = 1\n",
     ["profile[0].heading_deg must be a finite number"]),
    (STUDY.replace("n_gen = 3", ""), ["budget: give n_gen"]),
    (STUDY.replace('problem = "paper"', 'problem = "fjord"'), ["unknown problem 'fjord'"]),
    (STUDY.replace("[0.01, 0.5]", "[0.5, 0.01]"), ["bound tf_kp_rad_per_ms2"]),
])
def test_bad_study_files_are_named_on_one_line(tmp_path, capsys, text, needles):
    study = tmp_path / "study.toml"
    study.write_text(text)
    assert main(["run", "--config", str(study), "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and err.startswith(f"optiride: error: --config {study}")
    for n in needles:
        assert n in err
    assert not (tmp_path / "r").exists()


def test_config_refuses_other_settings(reference_run, tmp_path, capsys):
    assert main(["run", "--config", str(reference_run / "run.json"), "--pop", "20",
                 "--out", str(tmp_path / "r")]) == 2
    assert "--pop" in capsys.readouterr().err


PROFILE = """
[sea]
seeds = 1
duration_s = 40.0
transient_s = 10.0

[[profile]]
speed_kn = 40.0
ssn = 5
heading_deg = 180.0
weight = 3.0

[[profile]]
speed_kn = 30.0
hs = 2.0
tp = 8.0
heading_deg = 150.0
weight = 1.0

[algorithm]
pop_size = 8

[budget]
n_gen = 2
"""


def test_an_operating_profile_weights_its_conditions_by_time_at_sea(tmp_path):
    """Weights 3 : 1 make every objective 0.75 x the first condition's + 0.25 x the
    second's, each scored alone (a one-entry profile at 40 kn SSN5 is the paper
    problem); 'worst' ignores a condition of weight 0."""
    import numpy as np

    from optiride.problems import make_problem, problem_from_config
    from optiride.study.config import read_study

    study = tmp_path / "profile.toml"
    study.write_text(PROFILE)
    problem = read_study(study)["problem"]
    assert problem.config["problem"] == "profile"
    assert [c.heading_deg for c in problem.conditions] == [180.0, 150.0]
    assert problem.conditions[1].hs == 2.0 and problem.conditions[1].tp == 8.0
    assert problem.group_weights.tolist() == [0.75, 0.25]
    sea = {"n_seeds": 1, "duration_s": 40.0, "transient_s": 10.0, "n_jobs": 1}
    first = make_problem("profile", profile=problem.profile[:1], **sea)
    second = make_problem("profile", profile=problem.profile[1:], **sea)
    paper = make_problem("paper", **sea)
    gains = np.array([[0.05, 0.02, 0.002, 0.03, 0.01, 0.001, 0.1],
                      [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.13]])
    F, G, _ = problem.score(problem.simulate(gains))
    F1, G1, _ = first.score(first.simulate(gains))
    F2, G2, _ = second.score(second.simulate(gains))
    Fp, _, _ = paper.score(paper.simulate(gains))
    assert np.array_equal(F1, Fp)
    assert np.allclose(F, 0.75 * F1 + 0.25 * F2, rtol=1e-12)
    assert np.allclose(G[:, 1:], 0.75 * G1[:, 1:] + 0.25 * G2[:, 1:], rtol=1e-12, atol=1e-15)
    assert not np.allclose(F1, F2)
    rebuilt = problem_from_config(problem.config)            # run.json round trip
    assert rebuilt.group_weights.tolist() == [0.75, 0.25]
    zero = make_problem("profile", profile=[problem.profile[0], dict(problem.profile[1], weight=0.0)],
                        objectives={"aggregation": "worst"}, **sea)
    Fz, _, _ = zero.score(zero.simulate(gains))
    assert np.array_equal(Fz, F1)


@pytest.mark.slow
def test_a_profile_study_runs_and_its_run_json_reproduces_it(tmp_path, capsys):
    study = tmp_path / "profile.toml"
    study.write_text(PROFILE)
    out = tmp_path / "run"
    assert main(["run", "--config", str(study), "--out", str(out), "--n-jobs", "1",
                 "--quiet"]) == 0
    again = tmp_path / "again"
    assert main(["run", "--config", str(out / "run.json"), "--out", str(again), "--n-jobs", "1",
                 "--quiet"]) == 0
    assert (again / "front.csv").read_bytes() == (out / "front.csv").read_bytes()
    capsys.readouterr()
