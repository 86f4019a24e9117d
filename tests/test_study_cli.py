"""run_pareto.py end to end (subprocess): outputs, signals, and clean errors."""

import json
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np
import pytest

from optiride import study
from optiride.study.results import read_front
from optiride.problems import make_problem

pytestmark = pytest.mark.subprocess

SCRIPT = Path(__file__).resolve().parents[1] / "run_pareto.py"
FAST = ["--duration", "60", "--transient", "20", "--seeds", "1", "--pop", "12", "--n-jobs", "1"]


def cli(*args, cwd=None, timeout=300):
    return subprocess.run([sys.executable, str(SCRIPT), *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, timeout=timeout)


def assert_clean_error(proc):
    assert proc.returncode != 0
    assert "Traceback" not in proc.stderr and "Traceback" not in proc.stdout
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith("optiride: error:")


@pytest.fixture(scope="module")
def finished_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("cli") / "run"
    proc = cli("--out", folder, "--gens", 3, "--seed", 5, *FAST)
    assert proc.returncode == 0, proc.stderr
    assert str(folder) in proc.stdout.splitlines()[-1]
    return folder


def test_end_to_end_run_writes_every_file_without_nan(finished_run):
    names = {"run.json", "front.csv", "history.csv", "checkpoint.pkl", "run.log"}
    assert names <= {p.name for p in finished_run.iterdir()}
    cols, front = read_front(finished_run)
    assert len(front) >= 1 and np.all(np.isfinite(front))
    assert "nan" not in (finished_run / "front.csv").read_text().lower()
    assert {"obj_msi_pct", "obj_cavitation_frac", "obj_effort_frac", "tf_kp_rad_per_ms2",
            "fl_mean_rad", "wva_mean_abs_ms2", "msi_pct"} <= set(cols)
    rec = json.loads((finished_run / "run.json").read_text())
    assert rec["status"] == "finished" and rec["n_gen"] == 3 and rec["algorithm"]["seed"] == 5
    assert {"numpy", "pymoo", "numba", "optiride"} <= set(rec["versions"])
    assert rec["git_revision"] and rec["vessel"]["actuators"][0]["feedback_sign"] == -1.0
    assert "approximations" in rec and rec["created"] and rec["finished"]
    hist = (finished_run / "history.csv").read_text().lower()
    assert "nan" not in hist and len(hist.splitlines()) == 4
    assert "gen" in (finished_run / "run.log").read_text()


def test_inspect_and_export_from_the_command_line(finished_run, tmp_path, capsys):
    """inspect and export of the shim's run, through ``optiride.cli.main(argv)``
    in-process (the shim itself is the run's own process above)."""
    from optiride.cli import main

    assert main(["inspect", str(finished_run)]) == 0
    out_text = capsys.readouterr().out
    assert "knee" in out_text and "uncontrolled" in out_text and "hypervolume" in out_text
    for name in ("front", "tradeoff", "hypervolume", "histories_knee", "fig22_knee"):
        assert (finished_run / "plots" / f"{name}.png").stat().st_size > 1000
    out = tmp_path / "ctl.toml"
    assert main(["export", str(finished_run), "--pick", "asf", "--weights", "1,2,3",
                 "--format", "toml", "--sample-rate-hz", "100", "-o", str(out)]) == 0
    rec = tomllib.loads(out.read_text())
    assert rec["controller"]["sample_rate_hz"] == 100.0
    assert len(rec["controller"]["tfoil"]["discrete_tf_z"]["den"]) >= 1
    capsys.readouterr()
    assert main(["export", str(finished_run), "--pick", "knee"]) == 0
    assert json.loads(capsys.readouterr().out)["pick"] == "knee"


def test_error_cases_exit_cleanly(tmp_path, finished_run, capsys, monkeypatch):
    """Each bad command line through ``optiride.cli.main(argv)`` in-process, from
    tmp_path: a non-zero status and one line on stderr (the same in a real process:
    tests/test_cli_bad_input.py, test_a_real_process_gives_the_same_status_and_line)."""
    from optiride.cli import main

    monkeypatch.chdir(tmp_path)
    (tmp_path / "empty").mkdir()
    before = (finished_run / "run.json").read_bytes()
    cases = [
        ("--problem", "nope", "--out", tmp_path / "a"),
        ("--algorithm", "simplex", "--out", tmp_path / "b"),
        ("--bound", "tf_kp_rad_per_ms2=1,0.1", "--out", tmp_path / "c"),
        ("--bound", "fl_mean_rad=0,1", "--out", tmp_path / "c"),
        ("--bound", "tf_kp", "--out", tmp_path / "c"),
        ("--time", "1:xx", "--out", tmp_path / "c"),
        ("--gens", "0", "--out", tmp_path / "c", *FAST),
        ("--out", finished_run, "--gens", 1, *FAST),            # an existing run
        ("--resume", tmp_path / "empty"),                         # not a run
        ("--resume", tmp_path / "missing"),
        ("--resume", finished_run),                               # budget spent
        ("--resume", finished_run, "--gens", 9, "--pop", 50),     # cannot change the run
        ("inspect", tmp_path / "empty"),
        ("export", tmp_path / "empty", "--pick", "knee"),
        ("export", finished_run),                                 # --pick missing
        ("export", finished_run, "--pick", "best"),
        ("export", finished_run, "--pick", "knee", "--format", "xml"),
        ("--no-such-option",),
    ]
    for args in cases:
        capsys.readouterr()
        code = main([str(a) for a in args])
        out, err = capsys.readouterr()
        assert_clean_error(subprocess.CompletedProcess(args, code, out, err))
    assert (finished_run / "run.json").read_bytes() == before     # never overwritten
    assert not (tmp_path / "a").exists() and not (tmp_path / "c").exists()


def test_checkpoint_of_another_problem_is_refused(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    study.start(a, make_problem("paper", duration_s=60.0, transient_s=20.0), pop_size=8,
                n_gen=1, stream=False)
    study.start(b, make_problem("paper", duration_s=40.0, transient_s=20.0), pop_size=8,
                n_gen=1, stream=False)
    (b / "checkpoint.pkl").write_bytes((a / "checkpoint.pkl").read_bytes())
    assert_clean_error(cli("--resume", b, "--gens", 3))
    (b / "checkpoint.pkl").write_bytes(b"not a pickle")
    assert_clean_error(cli("--resume", b, "--gens", 3))


def _wait_for_generation(folder, n, proc, timeout=120):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        log = folder / "run.log"
        if log.is_file() and log.read_text().count(" gen ") >= n:
            return
        assert proc.poll() is None, proc.stderr.read()
        time.sleep(0.05)
    raise AssertionError("the run did not progress")


def _default_stop_signals():
    """The child starts with SIGINT and SIGHUP at their defaults even when the test runner
    inherited them ignored (a suite started in the background or under nohup: the run
    keeps an inherited ignore, so SIGINT would not reach it)."""
    for s in (signal.SIGINT, signal.SIGHUP):
        signal.signal(s, signal.SIG_DFL)


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGKILL])
def test_signal_then_resume_equals_uninterrupted(tmp_path, sig):
    """Interrupt a real CLI run by a signal, resume it to 12 generations, compare with an
    uninterrupted 12-generation run: bit-identical fronts. SIGKILL loses at most
    --checkpoint-every generations."""
    args = ["--duration", "600", "--transient", "20", "--seeds", "1", "--pop", "12",
            "--n-jobs", "1", "--seed", "3", "--checkpoint-every", "3"]
    folder = tmp_path / "killed"
    proc = subprocess.Popen([sys.executable, str(SCRIPT), "--out", str(folder), "--gens", "100000",
                             *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=_default_stop_signals)
    _wait_for_generation(folder, 4, proc)
    proc.send_signal(sig)
    proc.wait(timeout=60)
    rec = json.loads((folder / "run.json").read_text())
    done = rec["n_gen"]
    if sig == signal.SIGKILL:
        # a kill between the checkpoint's write and run.json's leaves run.json one
        # checkpoint behind; resume continues from the checkpoint, which is the truth
        from optiride.study.checkpoint import read_checkpoint

        done = read_checkpoint(folder)["n_gen"]
        assert rec["status"] == "running" and done % 3 == 0 and done >= 3
        assert rec["n_gen"] in (done, done - 3)
    else:
        assert proc.returncode == 1 and rec["status"] == "interrupted" and done >= 4
        assert "Traceback" not in proc.stderr.read()
    total = max(12, done + 2)
    assert cli("--resume", folder, "--gens", total).returncode == 0
    ref = tmp_path / "ref"
    assert cli("--out", ref, "--gens", total, *args).returncode == 0
    assert np.array_equal(read_front(folder)[1], read_front(ref)[1])
    assert json.loads((folder / "run.json").read_text())["status"] == "finished"


def test_grid_run_records_its_approximations(tmp_path):
    folder = tmp_path / "grid"
    proc = cli("--problem", "grid", "--aggregation", "worst", "--algorithm", "nsga3",
               "--out", folder, "--gens", 2, "--duration", 30, "--transient", 10,
               "--seeds", 1, "--pop", 10)
    assert proc.returncode == 0, proc.stderr
    rec = json.loads((folder / "run.json").read_text())
    assert rec["config"]["objectives"]["aggregation"] == "worst"
    assert len(rec["conditions"]) == 9
    assert any("20 kn" in a for a in rec["approximations"])
    assert np.all(np.isfinite(read_front(folder)[1]))


def test_process_backend_gives_the_same_front(tmp_path, finished_run):
    folder = tmp_path / "proc"
    proc = cli("--out", folder, "--gens", 3, "--seed", 5, *FAST[:-2], "--n-jobs", 2,
               "--backend", "processes")
    assert proc.returncode == 0, proc.stderr
    assert np.array_equal(read_front(folder)[1], read_front(finished_run)[1])


@pytest.mark.dask
def test_dask_backend_gives_the_same_front(tmp_path, finished_run):
    """--backend dask without --scheduler starts a LocalCluster on 127.0.0.1; the front
    is bit-identical to the threads back-end's (same seed, same budget)."""
    folder = tmp_path / "dask"
    proc = cli("--out", folder, "--gens", 3, "--seed", 5, *FAST[:-2], "--n-jobs", 2,
               "--backend", "dask")
    assert proc.returncode == 0, proc.stderr
    assert np.array_equal(read_front(folder)[1], read_front(finished_run)[1])

