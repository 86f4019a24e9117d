"""optiride inspect: the Fig. 22 analogue per solution and condition, the trade-off
view, evaluated gains marked, and the per-solution table (in-process)."""

import json
import re

import pytest

from optiride.cli import main

FAST = ["--duration", "40", "--transient", "10", "--seeds", "2", "--n-jobs", "1",
        "--pop", "8", "--quiet"]


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("inspect") / "run"
    assert main(["run", "--out", str(folder), "--gens", "2", *FAST]) == 0
    return folder


@pytest.mark.slow
def test_inspect_names_files_after_solution_and_condition(run, capsys, tmp_path):
    knee = tmp_path / "knee.json"
    assert main(["export", str(run), "--pick", "knee", "-o", str(knee)]) == 0
    capsys.readouterr()
    assert main(["inspect", str(run), "--solution", "knee", "--condition", "1",
                 "--mark", str(knee)]) == 0
    out = capsys.readouterr().out
    plots = run / "plots"
    for name in ("front", "tradeoff", "hypervolume", "histories_knee_c1", "fig22_knee_c1",
                 "bode_knee", "nyquist_knee"):
        assert (plots / f"{name}.png").stat().st_size > 5000, name
    # the picked controller's loop margins, a row per actuator (named by the layout)
    assert "loop margins of the knee solution" in out
    assert re.search(r"\n  tfoil +(inf|[0-9.]+ dB) ", out) and re.search(r"\n  flaps ", out)
    # the marked gains are the knee itself: evaluated, they give its front objectives
    rec = json.loads(knee.read_text())
    m = re.search(r"evaluated knee: obj_msi_pct ([0-9.e+-]+),", out)
    # inspect prints 4 significant digits: equal within half a unit of the last one
    assert m and float(m.group(1)) == pytest.approx(rec["objectives"]["obj_msi_pct"],
                                                    abs=0.5 * 10.0 ** (len(m.group(1).split(".")[0]) - 4))
    assert "listed solutions" in out and "binding constraint:" in out
    assert re.search(r"T-foil RMS angle [0-9.]+ deg, RMS rate [0-9.]+ deg/s", out)
    before = (plots / "fig22_knee_c1.png").read_bytes()
    assert main(["inspect", str(run), "--solution", "min-msi", "--condition", "0"]) == 0
    assert (plots / "fig22_min-msi_c0.png").is_file()
    assert (plots / "fig22_knee_c1.png").read_bytes() == before
    capsys.readouterr()


def test_inspect_bad_condition_lists_the_conditions(run, capsys):
    assert main(["inspect", str(run), "--condition", "5"]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and "choose an index 0..1" in err
    assert "0: 40 kn SSN5 seed 0" in err and "1: 40 kn SSN5 seed 1" in err
