"""run_pareto.py fed malformed values and faults (issue: "A full disk or an unwritable
output folder: a clear error before hours are spent").

Every case goes through the public command line, ``optiride.cli.main(argv)`` (what
the shim and the ``optiride`` command call) in this process from the workspace folder,
and must end with exit status != 0, exactly one line on stderr (``optiride: error:
...``) that names what was wrong, no traceback (an exception that escapes ``main``
fails the test), no hang (past TIMEOUT_S the process ends with a traceback of where it
hung), no new folder for a refused new run, and not one byte changed in an existing
run folder. ``test_a_real_process_gives_the_same_status_and_line`` runs one case of
each kind through the shim in a real process as well: the same exit status and the
same one line on stderr as in-process. Budgets are tiny: almost every error is raised
before anything is simulated.
"""

import faulthandler
import hashlib
import os
import resource
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from optiride.cli import main
from optiride.study.checkpoint import read_checkpoint
from optiride.study.results import read_front
from optiride.vessel import DEFAULT_VESSEL_FILE

SCRIPT = Path(__file__).resolve().parents[1] / "run_pareto.py"
TINY = ["--duration", "30", "--transient", "10", "--seeds", "1", "--pop", "8",
        "--n-jobs", "1"]
TIMEOUT_S = 120


def process(args, cwd, timeout=TIMEOUT_S, preexec_fn=None):
    """The shim run_pareto.py with ``args`` in a real process started in ``cwd``."""
    return subprocess.run([sys.executable, str(SCRIPT), *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, timeout=timeout,
                          preexec_fn=preexec_fn)


@pytest.fixture
def cli(capsys, monkeypatch):
    """``cli(args, cwd)``: ``optiride.cli.main(args)`` in this process, from the folder
    ``cwd``, as a CompletedProcess of its exit status and of what it wrote to stdout and
    stderr. A call that has not returned after TIMEOUT_S ends this (test) process with a
    traceback of every thread, as a subprocess timeout would fail the test."""
    def run(args, cwd):
        monkeypatch.chdir(cwd)
        capsys.readouterr()
        faulthandler.dump_traceback_later(TIMEOUT_S, exit=True, file=sys.__stderr__)
        try:
            code = main([str(a) for a in args])
        finally:
            faulthandler.cancel_dump_traceback_later()
        out, err = capsys.readouterr()
        return subprocess.CompletedProcess(args, code, out, err)
    return run


def assert_one_line_error(proc, *needles):
    assert proc.returncode != 0, proc.stdout
    assert "Traceback" not in proc.stderr and "Traceback" not in proc.stdout, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith("optiride: error: "), lines[0]
    for needle in needles:
        assert needle in lines[0], f"{needle!r} not in {lines[0]!r}"
    return lines[0]


def digest(folder):
    """sha256 over every file of a folder (names and bytes, hidden files included)."""
    h = hashlib.sha256()
    for p in sorted(Path(folder).rglob("*")):
        h.update(str(p.relative_to(folder)).encode())
        if p.is_file():
            h.update(p.read_bytes())
    return h.hexdigest()


@pytest.fixture(scope="module")
def ws(tmp_path_factory):
    """A workspace: two finished tiny runs of the same problem (different seeds, so
    different run identities), vessel files with one fault each, a regular file."""
    root = tmp_path_factory.mktemp("bad_input")
    procs = [subprocess.Popen([sys.executable, str(SCRIPT), "--out", str(root / name),
                               "--gens", "2", "--seed", str(seed), "--quiet", *TINY],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for name, seed in (("good", 3), ("other", 4))]
    for p in procs:
        out, err = p.communicate(timeout=TIMEOUT_S)
        assert p.returncode == 0, err
    text = DEFAULT_VESSEL_FILE.read_text()
    assert "\nb33 = 4150.0" in text
    (root / "v_missing.toml").write_text(text.replace("\nb33 = 4150.0", "\n# b33 removed"))
    (root / "v_text.toml").write_text(text.replace("\nb33 = 4150.0", '\nb33 = "large"'))
    (root / "v_garbled.toml").write_text(text + "\n[[[ not toml\n")
    (root / "v_empty.json").write_text("")
    (root / "afile").write_text("a regular file, not a folder\n")
    (root / "empty").mkdir()
    return root


@pytest.mark.subprocess
def test_a_short_successful_run_writes_only_finite_numbers(ws):
    cols, front = read_front(ws / "good")
    assert len(front) >= 1 and np.all(np.isfinite(front))
    text = (ws / "good" / "front.csv").read_text().lower()
    assert "nan" not in text and "inf" not in text
    assert "obj_msi_pct" in cols


# (id, arguments, words the one-line error must contain). Each is a new run into
# ws/new, which must not exist afterwards.
NEW_RUN_CASES = [
    ("bound-nan", ["--bound", "tf_kp_rad_per_ms2=nan,1"], ["--bound", "finite"]),
    ("bound-inf", ["--bound", "tf_kd_rad_per_ms3=1e-4,inf"], ["--bound", "finite"]),
    ("bound-minus-inf", ["--bound", "fl_ki_rad_per_ms=-inf,1"], ["--bound", "finite"]),
    ("bound-above-stroke", ["--bound", "fl_mean_rad=0,0.5"], ["fl_mean_rad", "stroke"]),
    ("bound-below-stroke", ["--bound", "fl_mean_rad=-0.1,0.2"], ["fl_mean_rad", "stroke"]),
    ("bound-negative-gain", ["--bound", "tf_kp_rad_per_ms2=-1,1"], ["tf_kp_rad_per_ms2",
                                                                     "non-negative"]),
    ("bound-zero-lower", ["--bound", "fl_kp_rad_per_ms2=0,1"], ["fl_kp_rad_per_ms2"]),
    ("bound-inverted", ["--bound", "tf_kp_rad_per_ms2=1,0.1"], ["tf_kp_rad_per_ms2", ">"]),
    ("bound-unknown", ["--bound", "tf_kq=0.1,1"], ["tf_kq", "unknown"]),
    ("bound-malformed", ["--bound", "tf_kp_rad_per_ms2=1"], ["NAME=LO,HI"]),
    ("problem", ["--problem", "atlantic"], ["unknown problem", "atlantic"]),
    ("algorithm", ["--algorithm", "simplex"], ["unknown algorithm", "simplex"]),
    ("backend", ["--backend", "mpi"], ["unknown backend", "mpi"]),
    ("pop-0", ["--pop", "0"], ["--pop"]),
    ("pop-negative", ["--pop", "-3"], ["--pop"]),
    ("pop-text", ["--pop", "abc"], ["--pop", "abc"]),
    ("gens-0", ["--gens", "0"], ["--gens"]),
    ("gens-negative", ["--gens", "-1"], ["--gens"]),
    ("time-zero", ["--time", "00:00:00"], ["--time", "positive"]),
    ("time-garbage", ["--time", "garbage"], ["--time", "HH:MM:SS"]),
    ("time-nan", ["--time", "nan"], ["--time"]),
    ("duration-0", ["--duration", "0"], ["--duration"]),
    ("duration-negative", ["--duration", "-5"], ["--duration"]),
    ("duration-nan", ["--duration", "nan"], ["--duration", "finite"]),
    ("transient-negative", ["--transient", "-1"], ["--transient"]),
    ("seeds-0", ["--seeds", "0"], ["--seeds"]),
    ("dt-0", ["--dt", "0"], ["--dt"]),
    ("dt-negative", ["--dt", "-0.1"], ["--dt"]),
    ("dt-nan", ["--dt", "nan"], ["--dt", "finite"]),
    ("dt-too-coarse", ["--dt", "5"], ["dt_s", "coarse"]),
    ("n-jobs-0", ["--n-jobs", "0"], ["--n-jobs"]),
    ("limit-fraction", ["--max-amp-limit", "1.5"], ["--max-amp-limit"]),
    ("limit-nan", ["--max-rate-limit", "nan"], ["--max-rate-limit"]),
    ("sickness", ["--sickness", "vomit"], ["sickness", "vomit"]),
    ("checkpoint-every-0", ["--checkpoint-every", "0"], ["--checkpoint-every"]),
    ("vessel-missing-field", ["--vessel", "v_missing.toml"], ["v_missing.toml", "hull",
                                                                "b33"]),
    ("vessel-text-field", ["--vessel", "v_text.toml"], ["v_text.toml", "hull.b33"]),
    ("vessel-unparseable", ["--vessel", "v_garbled.toml"], ["v_garbled.toml", "parse"]),
    ("vessel-empty-json", ["--vessel", "v_empty.json"], ["v_empty.json", "parse"]),
    ("vessel-no-file", ["--vessel", "no_such.toml"], ["no_such.toml", "no such file"]),
    ("unknown-option", ["--colour", "blue"], ["--colour"]),
]


@pytest.mark.parametrize("args, needles", [c[1:] for c in NEW_RUN_CASES],
                         ids=[c[0] for c in NEW_RUN_CASES])
@pytest.mark.subprocess
def test_malformed_run_settings(ws, cli, args, needles):
    out = ws / "new"
    budget = [] if {"--gens", "--time"} & set(args) else ["--gens", "1"]
    settings = [v for i, v in enumerate(TINY)
                if TINY[i - i % 2] not in args]            # the case's own value wins
    assert_one_line_error(cli([*args, *budget, *settings, "--out", out], cwd=ws), *needles)
    assert not out.exists()


@pytest.mark.parametrize("target, needles", [
    ("afile/run", ["afile", "is a file"]),         # mkdir cannot succeed (even as root)
    ("afile/deeper/run", ["afile", "is a file"]),
    ("afile", ["afile", "exists"]),
    ("good", ["good", "refusing to overwrite"]),   # an existing run
])
@pytest.mark.subprocess
def test_unusable_output_folder(ws, cli, target, needles):
    before = {p.name: digest(ws / p.name) if p.is_dir() else p.read_bytes()
              for p in ws.iterdir()}
    assert_one_line_error(cli(["--out", target, "--gens", "1", *TINY], cwd=ws), *needles)
    after = {p.name: digest(ws / p.name) if p.is_dir() else p.read_bytes()
             for p in ws.iterdir()}
    assert after == before


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into a chmod 555 folder")
@pytest.mark.subprocess
def test_read_only_parent_folder(tmp_path):
    parent = tmp_path / "ro"
    parent.mkdir()
    parent.chmod(0o555)
    try:
        assert_one_line_error(process(["--out", parent / "run", "--gens", "1", *TINY],
                                      cwd=tmp_path), "cannot write")
        assert not (parent / "run").exists()
    finally:
        parent.chmod(0o755)


def _copy_run(ws, name, damage):
    folder = ws / name
    if folder.exists():
        shutil.rmtree(folder)
    shutil.copytree(ws / "good", folder)
    damage(folder)
    return folder


def _truncate(path):
    """Cut a file to half its bytes (for a CSV: just after a comma, so that the last
    row is always incomplete)."""
    data = path.read_bytes()
    cut = len(data) // 2
    if path.suffix == ".csv":
        cut = data.rindex(b",", 0, cut) + 1
    path.write_bytes(data[:cut])


RESUME_CASES = [
    ("truncated-checkpoint", lambda f: _truncate(f / "checkpoint.pkl"), ["--gens", "4"],
     ["checkpoint.pkl", "unreadable"]),
    ("foreign-checkpoint", None, ["--gens", "4"], ["another run"]),
    ("missing-checkpoint", lambda f: (f / "checkpoint.pkl").unlink(), ["--gens", "4"],
     ["checkpoint.pkl"]),
    ("truncated-run-json", lambda f: _truncate(f / "run.json"), ["--gens", "4"],
     ["run.json", "unreadable"]),
    ("run-json-not-a-record", lambda f: (f / "run.json").write_text("[1, 2]"),
     ["--gens", "4"], ["run.json", "not an optiride run"]),
    ("budget-spent", lambda f: None, [], ["already at 2 generations"]),
    ("gens-not-larger", lambda f: None, ["--gens", "2"], ["already at 2"]),
    ("gens-0", lambda f: None, ["--gens", "0"], ["--gens"]),
    ("options-of-a-new-run", lambda f: None, ["--gens", "4", "--pop", "50"],
     ["--resume continues", "--pop"]),
]


@pytest.mark.parametrize("damage, extra, needles", [c[1:] for c in RESUME_CASES],
                         ids=[c[0] for c in RESUME_CASES])
@pytest.mark.subprocess
def test_resume_of_a_damaged_or_foreign_run_changes_nothing(ws, cli, damage, extra, needles):
    if damage is None:   # the checkpoint of another run of the same problem
        def damage(f):
            shutil.copy(ws / "other" / "checkpoint.pkl", f / "checkpoint.pkl")
    folder = _copy_run(ws, "copy", damage)
    before = digest(folder)
    assert_one_line_error(cli(["--resume", folder, *extra], cwd=ws), *needles)
    assert digest(folder) == before


@pytest.mark.parametrize("target, needles", [
    ("empty", ["empty", "not a run folder"]),
    ("afile", ["afile", "no such folder"]),
    ("nowhere", ["nowhere", "no such folder"]),
])
@pytest.mark.subprocess
def test_resume_of_something_that_is_not_a_run(ws, cli, target, needles):
    assert_one_line_error(cli(["--resume", target, "--gens", "3"], cwd=ws), *needles)
    assert list((ws / "empty").iterdir()) == []


EXPORT_CASES = [
    ("weights-nan", ["--pick", "asf", "--weights", "nan,1,1"], ["--weights"]),
    ("weights-negative", ["--pick", "asf", "--weights", "-1,1,1"], ["--weights"]),
    ("weights-zero", ["--pick", "asf", "--weights", "0,1,1"], ["--weights"]),
    ("weights-two", ["--pick", "asf", "--weights", "1,2"], ["--weights"]),
    ("weights-four", ["--pick", "asf", "--weights", "1,2,3,4"], ["--weights"]),
    ("weights-text", ["--pick", "asf", "--weights", "a,b,c"], ["--weights"]),
    ("max-effort-below-all", ["--pick", "knee", "--max-effort", "-1"],
     ["no feasible solution", "effort <= -1"]),
    ("max-effort-nan", ["--pick", "knee", "--max-effort", "nan"], ["--max-effort"]),
    ("sample-rate-0", ["--pick", "knee", "--sample-rate-hz", "0"], ["--sample-rate-hz"]),
    ("sample-rate-nan", ["--pick", "knee", "--sample-rate-hz", "nan"], ["--sample-rate-hz"]),
    ("pick-unknown", ["--pick", "best"], ["unknown pick", "best"]),
    ("pick-missing", [], ["--pick"]),
    ("format-unknown", ["--pick", "knee", "--format", "xml"], ["unknown format", "xml"]),
    ("output-a-run-file", ["--pick", "knee", "-o", "good/run.json"], ["run.json",
                                                                      "refusing"]),
    ("output-no-folder", ["--pick", "knee", "-o", "nowhere/ctl.json"], ["nowhere"]),
]


@pytest.mark.parametrize("args, needles", [c[1:] for c in EXPORT_CASES],
                         ids=[c[0] for c in EXPORT_CASES])
@pytest.mark.subprocess
def test_export_refuses_bad_choices(ws, cli, args, needles):
    before = digest(ws / "good")
    assert_one_line_error(cli(["export", "good", *args], cwd=ws), *needles)
    assert digest(ws / "good") == before


@pytest.mark.parametrize("args, needles", [
    (["inspect", "good", "--solution", "prettiest"], ["unknown pick", "prettiest"]),
    (["inspect", "empty"], ["not a run folder"]),
    (["export", "empty", "--pick", "knee"], ["not a run folder"]),
])
@pytest.mark.subprocess
def test_inspect_and_export_of_bad_targets(ws, cli, args, needles):
    before = digest(ws / "good")
    assert_one_line_error(cli(args, cwd=ws), *needles)
    assert digest(ws / "good") == before


@pytest.mark.subprocess
def test_damaged_front_is_refused_by_export_and_inspect(ws, cli):
    folder = _copy_run(ws, "damaged-front", lambda f: _truncate(f / "front.csv"))
    before = digest(folder)
    for args in (["export", folder, "--pick", "knee"], ["inspect", folder]):
        assert_one_line_error(cli(args, cwd=ws), "front.csv", "damaged")
    assert digest(folder) == before


# One case of each kind (an option's value, an unknown option, the output folder, a
# resume target, export, inspect), run in a real process through the shim.
PROCESS_CASES = {
    "pop-text": ["--pop", "abc", "--gens", "1", "--duration", "30", "--out", "new"],
    "unknown-option": ["--colour", "blue", "--gens", "1", *TINY, "--out", "new"],
    "existing-run": ["--out", "good", "--gens", "1", *TINY],
    "resume-empty": ["--resume", "empty", "--gens", "3"],
    "export-pick": ["export", "good", "--pick", "best"],
    "inspect-empty": ["inspect", "empty"],
}


@pytest.mark.subprocess
def test_a_real_process_gives_the_same_status_and_line(ws, cli):
    """The shim ``python run_pareto.py ...`` in real processes (started together): each
    ends with the status and the one line on stderr that ``main`` gives in-process, and
    nothing on stdout."""
    procs = {name: subprocess.Popen([sys.executable, str(SCRIPT), *args], cwd=ws,
                                    stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                    text=True)
             for name, args in PROCESS_CASES.items()}
    for name, p in procs.items():
        out, err = p.communicate(timeout=TIMEOUT_S)
        real = subprocess.CompletedProcess(p.args, p.returncode, out, err)
        line = assert_one_line_error(real)
        here = cli(PROCESS_CASES[name], cwd=ws)
        assert (real.returncode, line, out) == (here.returncode, here.stderr.strip(), ""), name
    assert not (ws / "new").exists()


def test_a_full_disk_is_refused_before_anything_runs(tmp_path, monkeypatch, capsys,
                                                     load_script):
    """The free-space check at start (in-process: the disk is reported nearly full)."""
    import optiride.study.run as run_module
    from optiride.study.results import estimate_run_bytes

    usage = shutil.disk_usage(tmp_path)
    monkeypatch.setattr(run_module.shutil, "disk_usage",
                        lambda path: usage._replace(free=500_000))
    main = load_script(SCRIPT, "run_pareto_cli").main
    assert main(["--out", str(tmp_path / "run"), "--gens", "1", *TINY]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "0.5 MB free" in err[0] and "needs about" in err[0]
    assert not (tmp_path / "run").exists()
    # the estimate is "a few MB" for the default budget and grows with it
    assert 2e6 < estimate_run_bytes(64, 400) < 5e6
    assert estimate_run_bytes(100, 10_000) > estimate_run_bytes(100, 1000)
    assert estimate_run_bytes(100, None, 3600.0) > estimate_run_bytes(100, 1000)


@pytest.mark.subprocess
def test_disk_full_during_a_run_keeps_a_resumable_checkpoint(ws, tmp_path, cli):
    """The disk fills up mid-run (simulated with a file-size limit, RLIMIT_FSIZE: writes
    past it fail with EFBIG, as a full disk fails with ENOSPC). The run stops with one
    line naming the generation its checkpoint holds; no file is half written; resumed
    without the limit, it ends bit-identical to a run that never failed."""
    limit = (ws / "good" / "checkpoint.pkl").stat().st_size + 2000   # ~20 gens more

    def small_disk():
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    args = ["--gens", "400", "--seed", "3", "--checkpoint-every", "1", "--quiet", *TINY]
    folder = tmp_path / "run"
    line = assert_one_line_error(process(["--out", folder, *args], cwd=tmp_path,
                                         preexec_fn=small_disk), "cannot write", "--resume")
    state = read_checkpoint(folder)                       # intact, and says where it is
    assert f"generation {state['n_gen']}" in line and 2 <= state["n_gen"] < 400
    assert not [p for p in folder.iterdir() if p.name.endswith(".tmp")]
    total = state["n_gen"] + 3
    assert cli(["--resume", folder, "--gens", total], cwd=tmp_path).returncode == 0
    ref = tmp_path / "ref"
    ref_args = [a if a != "400" else str(total) for a in args]
    assert cli(["--out", ref, *ref_args], cwd=tmp_path).returncode == 0
    assert np.array_equal(read_front(folder)[1], read_front(ref)[1])
