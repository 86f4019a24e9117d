"""optiride report: the page's data (units, validation columns, spectra, the export
record) and the page itself, opened from file:// in headless Chromium (Debian's
/usr/bin/chromium driven by playwright; .ci/run installs it)."""

import json
import math
import re
import shutil
import tomllib
from pathlib import Path

import numpy as np
import pytest

from optiride import study
from optiride.cli import main
from optiride.problems import make_problem, problem_from_config
from optiride.study import report
from optiride.study.results import csv_text, read_csv, read_front, read_run_json

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = ROOT / "results" / "paper-reference"
CHROMIUM = "/usr/bin/chromium"
BROWSER_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                "--disable-component-update", "--no-first-run"]
WINDOW_S = 30.0
RATE_HZ = 10.0


def page_data(path):
    """The JSON the report embeds (what the page draws)."""
    text = Path(path).read_text()
    m = re.search(r'<script id="report-data" type="application/json">(.*?)</script>', text, re.S)
    return json.loads(m.group(1))


def add_columns(folder, new):
    """Rewrite front.csv of ``folder`` with extra columns {name: values}."""
    cols, rows = read_csv(folder / "front.csv")
    names = list(new)
    rows = [[float(v) for v in r] + [new[n][i] for n in names] for i, r in enumerate(rows)]
    (folder / "front.csv").write_text(csv_text(cols + names, rows))


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """A short real run, and copies of it with validation columns in both namings."""
    base = tmp_path_factory.mktemp("report")
    plain = base / "plain"
    problem = make_problem("paper", n_seeds=1, duration_s=60.0, transient_s=20.0, n_jobs=1)
    study.start(plain, problem, pop_size=12, n_gen=3, seed=5, stream=False,
                validation={"n_seeds": 0})       # the copies below add their own
    cols, A = read_front(plain)
    objs = [c for c in cols if c.startswith("obj_")]
    prefixed, suffixed = base / "val-prefix", base / "val-suffix"
    shutil.copytree(plain, prefixed)
    shutil.copytree(plain, suffixed)
    # validation-sea scores: distinct numbers (1.1 x and + 0.01) so a swap would show
    add_columns(prefixed, {"val_" + o[4:]: list(A[:, cols.index(o)] * 1.1) for o in objs})
    # ... and their standard errors (as the validation writes them): error bars
    add_columns(prefixed, {"val_se_" + o[4:]: list(A[:, cols.index(o)] * 0.02) for o in objs})
    add_columns(prefixed, {"se_" + o: list(A[:, cols.index(o)] * 0.03) for o in objs})
    add_columns(suffixed, {o + "_val": list(A[:, cols.index(o)] + 0.01) for o in objs})
    # ... and, for the suffixed copy, a run whose vessel no longer matches the model
    rec = json.loads((suffixed / "run.json").read_text())
    rec["config"]["vessel_sha256"] = "0" * 64
    (suffixed / "run.json").write_text(json.dumps(rec))
    return {"plain": plain, "prefix": prefixed, "suffix": suffixed, "objectives": objs}


@pytest.fixture(scope="module")
def page_file(runs, tmp_path_factory):
    out = tmp_path_factory.mktemp("page") / "report.html"
    code = main(["report", str(runs["prefix"]), "-o", str(out), "--histories", "3",
                 "--history-window-s", str(WINDOW_S), "--history-rate-hz", str(RATE_HZ),
                 "--n-jobs", "1"])
    assert code == 0
    return out


@pytest.fixture(scope="module")
def two_run_file(runs, tmp_path_factory):
    out = tmp_path_factory.mktemp("page2") / "two.html"
    assert main(["report", str(runs["plain"]), str(runs["suffix"]), "-o", str(out),
                 "--histories", "1", "--history-window-s", "10", "--n-jobs", "1"]) == 0
    return out


# -- the data, without a browser ------------------------------------------------------------
def test_angles_and_rates_shown_in_degrees_frequencies_kept():
    name, f = report.display_column("tf_kp_rad_per_ms2")
    assert name == "tf_kp_deg_per_ms2" and f == pytest.approx(180.0 / math.pi)
    assert report.display_column("fl_mean_rad") == ("fl_mean_deg", 180.0 / math.pi)
    assert report.display_column("tf_rate_rms_rad_s")[0] == "tf_rate_rms_deg_s"
    assert report.display_column("wva_freq_rad_s") == ("wva_freq_rad_s", 1.0)
    assert report.display_column("obj_msi_pct") == ("obj_msi_pct", 1.0)


def test_validation_columns_in_both_namings_and_none():
    objs = ["obj_msi_pct", "obj_cavitation_frac", "obj_effort_frac"]
    m, cols = report.validation_columns(objs + ["val_msi_pct", "obj_effort_frac_val"], objs)
    assert m == {"obj_msi_pct": "val_msi_pct", "obj_effort_frac": "obj_effort_frac_val"}
    assert cols == ["val_msi_pct", "obj_effort_frac_val"]
    m, cols = report.validation_columns(objs + ["val_obj_cavitation_frac"], objs)
    assert m == {"obj_cavitation_frac": "val_obj_cavitation_frac"}
    assert report.validation_columns(objs + ["msi_pct"], objs) == ({}, [])


def test_spectrum_integrates_to_the_variance_and_peaks_at_the_tone():
    # Parseval: the one-sided PSD integrates to the variance; a tone a sin(w0 t) has
    # variance a^2 / 2 and its peak at w0 (to the 0.061 rad/s resolution).
    dt, a, w0 = 0.025, 1.3, 1.46
    t = np.arange(0.0, 600.0, dt)
    rng = np.random.default_rng(3)
    x = a * np.sin(w0 * t) + 0.2 * rng.standard_normal(len(t))
    w, S = report.wva_spectrum(t, [x])
    var = np.trapezoid(S, w) if hasattr(np, "trapezoid") else np.trapz(S, w)
    assert var == pytest.approx(np.var(x), rel=0.02)
    assert abs(w[np.argmax(S)] - w0) < 2 * math.pi / report.SPECTRUM_SEGMENT_S


def test_nearest_knee_puts_the_knee_first_and_counts():
    F = np.array([[0.0, 1.0], [0.1, 0.3], [0.5, 0.1], [1.0, 0.0], [0.4, 0.6]])
    rows = report.nearest_knee(F, np.ones(5, bool), 3)
    assert rows[0] == 1 and len(rows) == 3 and len(set(rows)) == 3
    assert sorted(report.nearest_knee(F, np.ones(5, bool), None)) == list(range(5))
    assert report.nearest_knee(F, np.ones(5, bool), 0) == []


def test_page_data_matches_the_run(page_file, runs):
    data = page_data(page_file)
    run = data["runs"][0]
    cols, A = read_front(runs["prefix"])
    assert run["table"]["solution"] == [int(v) for v in A[:, cols.index("solution")]]
    assert np.allclose(run["table"]["tf_kp_deg_per_ms2"],
                       np.degrees(A[:, cols.index("tf_kp_rad_per_ms2")]), rtol=1e-12)
    assert set(run["validation_of"].values()) == {"val_" + o[4:] for o in runs["objectives"]}
    gain_names = problem_from_config(read_run_json(runs["prefix"])["config"]).gain_names
    ids = [int(v) for v in A[:, cols.index("solution")]]
    for sol, text in run["toml"].items():               # every download: the export record
        rec = tomllib.loads(text)
        row = A[ids.index(int(sol))]
        assert rec["front_solution"] == int(sol)
        for g in gain_names:
            assert rec["gains"][g] == row[cols.index(g)]
    g = run["table"]["tightest_g"]
    assert all(v == max(A[i, cols.index(c)] for c in cols if c.startswith("g_"))
               for i, v in enumerate(g))
    assert data["meta"]["histories"] == 3 and "uncontrolled" in run["histories"]
    assert not any(s.endswith("_angle_deg") for s in run["histories"]["uncontrolled"]["signals"])
    # axis labels with units (degrees for the angle gains), and the knee's loop margins
    assert run["labels"]["obj_msi_pct"] == "MSI [%]"
    assert run["labels"]["tf_kp_deg_per_ms2"] == "tfoil Kp [deg/(m/s^2)]"
    assert set(run["margins"]["loops"]) == {"tfoil", "flaps"}
    assert all(v["ms"] >= 1.0 for v in run["margins"]["loops"].values())


def test_stored_histories_equal_a_fresh_simulation(page_file, runs):
    # the page's history of one solution is the simulator's, subsampled to RATE_HZ
    data = page_data(page_file)
    run = data["runs"][0]
    sol = next(k for k in run["histories"] if k.isdigit())
    cols, A = read_front(runs["prefix"])
    row = A[[int(v) for v in A[:, cols.index("solution")]].index(int(sol))]
    problem = problem_from_config(read_run_json(runs["prefix"])["config"])
    gains = row[[cols.index(g) for g in problem.gain_names]]
    h = problem.simulate(gains[None, :], histories=[0]).histories[0][0]
    t = np.asarray(h["t_s"])
    step = int(round(1.0 / (RATE_HZ * problem.dt_s)))
    keep = np.flatnonzero((t >= 0) & (t <= WINDOW_S))[::step]
    page = run["histories"][sol]
    assert np.allclose(page["t_s"], t[keep], atol=1e-9)
    assert np.allclose(page["signals"]["wva_ms2"], h["wva_ms2"][keep], rtol=1e-3, atol=1e-6)
    assert np.allclose(page["signals"]["tf_angle_deg"], np.degrees(h["tf_angle_rad"][keep]),
                       rtol=1e-3, atol=1e-6)


def test_reference_report_is_committed_small_and_complete():
    page = REFERENCE / "report.html"
    assert page.is_file()
    # < 6.5 MB: 500 solutions, each with its 7 validation columns, the 6 standard
    # errors of its objectives and the 4 stall and ventilation metrics, and 10
    # histories (6.04 MB; 5.91 MB before the standard errors, a budget of 6 MB)
    assert page.stat().st_size < 6_500_000
    run = page_data(page)["runs"][0]
    cols, A = read_front(REFERENCE)
    # the reference's front is its archive, capped at 5 x its population of 100
    from optiride.study.archive import ARCHIVE_CAP_PER_POP

    assert 100 < len(A) <= ARCHIVE_CAP_PER_POP * 100
    assert len(run["table"]["solution"]) == len(A)
    assert sum(k.isdigit() for k in run["histories"]) >= 10
    assert len(run["toml"]) == len(A)


def test_two_runs_overlaid_and_incompatible_runs_refused(two_run_file, runs, tmp_path, capsys):
    data = page_data(two_run_file)
    assert [r["name"] for r in data["runs"]] == ["plain", "val-suffix"]
    assert data["runs"][0]["validation"] == [] and data["runs"][0]["simulation_note"] == ""
    assert data["runs"][1]["validation_of"]["obj_msi_pct"] == "obj_msi_pct_val"
    # a run whose problem cannot be rebuilt: no baselines or histories, and the page says why
    stale = data["runs"][1]
    assert stale["histories"] == {} and stale["baselines"] == []
    assert "vessel_sha256" in stale["simulation_note"]
    assert len(stale["toml"]) == len(stale["table"]["solution"])
    other = tmp_path / "msdv"
    shutil.copytree(runs["plain"], other)
    text = (other / "front.csv").read_text().replace("obj_msi_pct", "obj_msdv_ms15", 1)
    (other / "front.csv").write_text(text)
    assert main(["report", str(runs["plain"]), str(other), "-o", str(tmp_path / "x.html"),
                 "--histories", "0", "--n-jobs", "1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("optiride: error:") and "objectives" in err[0]


@pytest.mark.parametrize("argv, words", [
    (["report", "/nonexistent/run"], "no such folder"),
    (["report", "RUN", "--histories", "-1"], "below the minimum"),
    (["report", "RUN", "--histories", "some"], "not an integer"),
    (["report", "RUN", "--history-rate-hz", "0"], "must be positive"),
    (["report", "RUN", "-o", "RUN/front.csv"], "refusing to overwrite"),
    (["report", "RUN", "-o", "/nonexistent/dir/r.html"], "no such folder"),
])
def test_bad_input_is_one_line(argv, words, runs, capsys):
    argv = [a.replace("RUN", str(runs["plain"])) for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("optiride: error:") and words in err[0], err


# -- the page in a real browser -----------------------------------------------------------
@pytest.fixture(scope="module")
def browser():
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=BROWSER_ARGS)
        yield b
        b.close()


def open_page(browser, path):
    """(page, problems): the page loaded and drawn; problems collects page errors and
    console errors from then on."""
    page = browser.new_page(viewport={"width": 1400, "height": 1000}, accept_downloads=True)
    problems = []
    page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
    page.on("console", lambda m: problems.append(f"console {m.type}: {m.text}")
            if m.type == "error" else None)
    page.goto(Path(path).resolve().as_uri())
    page.wait_for_selector("body[data-ready='1']", timeout=90_000)
    return page, problems


@pytest.fixture(scope="module")
def loaded(browser, page_file):
    page, problems = open_page(browser, page_file)
    yield page, problems
    page.close()


def table_solutions(page):
    return page.eval_on_selector_all("#solutions tbody tr", "rs => rs.map(r => Number(r.dataset.solution))")


@pytest.mark.browser
def test_plots_render_without_errors(loaded, runs, page_file):
    page, problems = loaded
    run = page_data(page_file)["runs"][0]
    kinds = page.evaluate("""() => Object.fromEntries(
        ['front3d', 'pairs', 'parcoords', 'histories', 'spectrum', 'hv'].map(id => {
          const gd = document.getElementById(id);
          return [id, (gd.data || []).map(t => t.type)]; }))""")
    assert "scatter3d" in kinds["front3d"] and kinds["parcoords"] == ["parcoords"]
    assert kinds["pairs"].count("scatter") >= 3 * 4       # 3 projections x (front, 2 baselines, selection)
    assert kinds["histories"] and kinds["spectrum"] and kinds["hv"] == ["scatter"]
    assert page.locator("#pairs .cartesianlayer > g.subplot").count() == 3 and page.locator("#front3d canvas").count() >= 1
    # the objectives (and their validation scores) on the axes, a gain once ticked
    n_axes = len(run["objectives"]) + len(run["validation"])
    assert page.locator("#parcoords .axis-brush").count() == n_axes
    labels = page.evaluate("() => document.getElementById('parcoords').data[0].dimensions"
                           ".map(d => d.label)")
    assert "MSI [%]" in labels and all("[" in lab for lab in labels)     # units on axes
    page.locator("#pc-gains input").first.check()
    page.wait_for_function(f"() => document.getElementById('parcoords').data[0]"
                           f".dimensions.length === {n_axes + 1}")
    assert page.locator("#parcoords .axis-brush").count() == n_axes + 1
    page.locator("#pc-gains input").first.uncheck()
    margins = page.inner_text("#margins-section")
    assert "loop broken at" in margins and "tfoil" in margins and "Ms" in margins
    n = len(read_front(runs["prefix"])[1])
    assert len(table_solutions(page)) == n
    prov = page.inner_text("#prov-section")
    assert "Commands" in prov and "Approximations the model used" in prov
    assert not problems, problems


@pytest.mark.browser
def test_brushing_an_axis_leaves_exactly_the_rows_inside(loaded, runs):
    page, problems = loaded
    cols, A = read_front(runs["prefix"])
    axis = page.evaluate("() => document.getElementById('parcoords').data[0].dimensions"
                         ".findIndex(d => d.label === 'MSI [%]')")
    msi = A[:, cols.index("obj_msi_pct")]
    v = np.sort(msi)
    # drag from the middle of the widest gap between the upper half's values to the
    # middle of the lower half's widest (the axis runs from its largest value at the top
    # to its smallest at the bottom): the brush's ends fall clear of every value and of
    # the axis' ends, wherever the front's values crowd
    box = page.locator("#parcoords .axis-brush").nth(axis).bounding_box()
    x = box["x"] + box["width"] / 2
    gaps, half = np.diff(v), len(v) // 2
    top = half + int(np.argmax(gaps[half:]))
    bottom = int(np.argmax(gaps[:half]))

    def y_of(value):
        return box["y"] + (v[-1] - value) / (v[-1] - v[0]) * box["height"]

    page.mouse.move(x, y_of(0.5 * (v[top] + v[top + 1])))
    page.mouse.down()
    page.mouse.move(x, y_of(0.5 * (v[-1] + v[0])), steps=6)
    page.mouse.move(x, y_of(0.5 * (v[bottom] + v[bottom + 1])), steps=6)
    page.mouse.up()
    dim = f"document.getElementById('parcoords').data[0].dimensions[{axis}]"
    page.wait_for_function(f"() => {dim}.constraintrange")
    lo, hi = page.evaluate(f"() => {dim}.constraintrange")
    assert lo < hi
    inside = sorted(int(s) for s, v in zip(A[:, cols.index("solution")], msi) if lo <= v <= hi)
    shown = sorted(table_solutions(page))
    assert shown == inside and 0 < len(shown) < len(A)
    page.evaluate(f"() => Plotly.restyle('parcoords', {{'dimensions[{axis}].constraintrange': null}})")
    assert len(table_solutions(page)) == len(A)
    assert not problems, problems


def _point_position(page, run, k):
    """Page coordinates of front row k of ``run`` in the first pairwise projection."""
    return page.evaluate("""([run, k]) => {
        const gd = document.getElementById('pairs'), L = gd._fullLayout;
        const t = gd.data.find(t => t.customdata && t.xaxis === 'x' &&
                               t.customdata.some(c => c[0] === run && c[1] === k));
        const i = t.customdata.findIndex(c => c[0] === run && c[1] === k);
        const box = gd.getBoundingClientRect();
        return [box.left + L.xaxis._offset + L.xaxis.l2p(t.x[i]),
                box.top + L.yaxis._offset + L.yaxis.l2p(t.y[i])]; }""", [run, k])


@pytest.mark.browser
def test_clicking_a_point_shows_its_histories(loaded, page_file):
    page, problems = loaded
    run = page_data(page_file)["runs"][0]
    current = page.evaluate("() => document.body.dataset.selected")
    stored = [int(s) for s in run["histories"] if s.isdigit() and f"0:{s}" != current]
    sol = stored[-1]
    k = run["table"]["solution"].index(sol)
    page.locator("#pairs").scroll_into_view_if_needed()
    x, y = _point_position(page, 0, k)
    page.mouse.click(x, y)
    page.wait_for_function(f"() => document.body.dataset.selected === '0:{sol}'")
    assert page.evaluate("() => document.getElementById('histories').dataset.solution") == str(sol)
    wva = page.evaluate(f"""() => document.getElementById('histories').data
        .find(t => t.name === 'solution {sol}' && t.yaxis === 'y').y""")
    assert wva == run["histories"][str(sol)]["signals"]["wva_ms2"]
    names = page.evaluate("() => document.getElementById('spectrum').data.map(t => t.name)")
    assert names == ["uncontrolled", "fixed actuators", f"solution {sol}"]
    assert f"solution {sol}" in page.inner_text("#selected-info")
    assert not problems, problems


@pytest.mark.browser
def test_download_holds_the_selected_gains(loaded, runs):
    page, problems = loaded
    cols, A = read_front(runs["prefix"])
    k = len(A) - 1
    page.locator(f"#solutions tbody tr[data-row='{k}']").click()
    sol = int(A[k, cols.index("solution")])
    with page.expect_download() as info:
        page.click("#download")
    text = Path(info.value.path()).read_text()
    rec = tomllib.loads(text)
    assert rec["front_solution"] == sol
    gain_names = problem_from_config(read_run_json(runs["prefix"])["config"]).gain_names
    for g in gain_names:
        assert rec["gains"][g] == A[k, cols.index(g)]
    assert rec["controller"]["tfoil"]["kp_rad_per_ms2"] == A[k, cols.index("tf_kp_rad_per_ms2")]
    assert not problems, problems


@pytest.mark.browser
def test_validation_toggle_switches_the_front(loaded, runs):
    page, problems = loaded
    cols, A = read_front(runs["prefix"])
    assert page.is_enabled("#val-toggle")
    page.check("#val-toggle")
    x = page.evaluate("() => document.getElementById('pairs').data[0].x")
    assert np.allclose(x, A[:, cols.index("val_msi_pct")])
    # the standard errors as error bars, those of the scores shown (written to 3
    # significant digits: 5e-3 relative)
    ex = page.evaluate("() => document.getElementById('pairs').data[0].error_x.array")
    assert np.allclose(ex, A[:, cols.index("val_se_msi_pct")], rtol=5e-3)
    page.uncheck("#val-toggle")
    x = page.evaluate("() => document.getElementById('pairs').data[0].x")
    assert np.allclose(x, A[:, cols.index("obj_msi_pct")])
    ey = page.evaluate("() => document.getElementById('pairs').data[0].error_y.array")
    assert np.allclose(ey, A[:, cols.index("se_obj_cavitation_frac")], rtol=5e-3)
    assert not problems, problems


@pytest.mark.browser
def test_two_runs_have_a_legend_and_no_validation_toggle(browser, two_run_file):
    page, problems = open_page(browser, two_run_file)
    names = page.evaluate("() => document.getElementById('front3d').data.map(t => t.name)")
    assert "plain" in names and "val-suffix" in names
    assert page.locator("#front3d .legend").count() == 1
    assert not page.is_enabled("#val-toggle")          # the first run has no validation scores
    assert page.evaluate("() => document.getElementById('parcoords').data[0].dimensions[0].label") == "run"
    assert "vessel_sha256" in page.inner_text("#status")
    page.locator("#solutions tbody tr[data-run='1'][data-row='0']").click()
    title = page.evaluate("() => document.getElementById('histories').layout.title.text")
    assert title.startswith("no time histories")
    assert not problems, problems
    page.close()


@pytest.mark.browser
def test_a_two_objective_run_has_one_projection_and_no_3d(browser, tmp_path):
    # the objectives are the run's own (here sickness and effort), never assumed three
    folder = tmp_path / "two-objectives"
    problem = make_problem("paper", n_seeds=1, duration_s=40.0, transient_s=10.0, n_jobs=1,
                           objectives={"objectives": ["sickness", "effort"]})
    study.start(folder, problem, pop_size=8, n_gen=2, seed=2, stream=False,
                validation={"n_seeds": 0})    # parcoords: gains and objectives only
    out = tmp_path / "r.html"
    assert main(["report", str(folder), "-o", str(out), "--histories", "1",
                 "--history-window-s", "10", "--n-jobs", "1"]) == 0
    run = page_data(out)["runs"][0]
    assert run["objectives"] == ["obj_msi_pct", "obj_effort_frac"]
    assert all(len(b["objectives"]) == 2 for b in run["baselines"])
    page, problems = open_page(browser, out)
    assert page.locator("#pairs .cartesianlayer > g.subplot").count() == 1
    assert "2 objective(s)" in page.inner_text("#front3d")
    dims = page.evaluate("() => document.getElementById('parcoords').data[0].dimensions.map(d => d.label)")
    assert dims == [run["labels"][c] for c in run["objectives"]] == ["MSI [%]", "effort [-]"]
    assert not problems, problems
    page.close()
