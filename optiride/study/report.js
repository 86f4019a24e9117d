// The optiride study report: reads the JSON written by optiride.study.report and draws
// the front, the parallel coordinates and table, the selected controller's histories
// and spectrum, the hypervolume history and the provenance. No network access.
(function () {
  "use strict";
  const DATA = JSON.parse(document.getElementById("report-data").textContent);
  const RUNS = DATA.runs;
  const OBJ = RUNS[0].objectives;          // every run has the same (checked when written)
  const GAINS = RUNS[0].gains;
  const COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#8c564b", "#17becf"];
  const BASE = {
    "uncontrolled": { color: "#444444", symbol: "x", dash: "dot" },
    "fixed actuators": { color: "#e69f00", symbol: "diamond", dash: "dash" },
  };
  const CONFIG = { displaylogo: false, responsive: true };
  const LABELS = RUNS[0].labels || {};     // axis labels with units (optiride.study.units)
  const label = c => LABELS[c] || c;
  // the parallel coordinates show the objectives and the gains the user ticks (none at first)
  const state = { useVal: false, selected: null, visible: [], pcGains: [] };

  // every solution of every run, in one list: {r: run index, k: row in its table}
  const ROWS = [];
  RUNS.forEach((run, r) => run.table.solution.forEach((_, k) => ROWS.push({ r, k })));

  const valAvailable = RUNS.every(run => OBJ.every(o => o in run.validation_of));

  function fmt(v) {
    if (v === null || v === undefined || Number.isNaN(v)) return "";
    if (typeof v === "boolean") return v ? "yes" : "no";
    if (typeof v !== "number") return String(v);
    if (v === 0) return "0";
    return Math.abs(v) >= 1e5 || Math.abs(v) < 1e-3 ? v.toExponential(3) : v.toPrecision(4);
  }

  function objValue(run, k, j) {
    const col = state.useVal ? run.validation_of[OBJ[j]] : OBJ[j];
    return run.table[col][k];
  }

  // the standard error of the value shown, when the validation wrote one (null: none)
  function objError(run, k, j) {
    const col = state.useVal ? run.validation_of[OBJ[j]] : OBJ[j];
    const se = (run.standard_error_of || {})[col];
    return se === undefined ? null : run.table[se][k];
  }

  function errorBars(run, ks, j) {
    const e = ks.map(k => objError(run, k, j));
    return e.some(v => v !== null && Number.isFinite(v))
      ? { type: "data", array: e, visible: true, thickness: 1, width: 2,
          color: COLORS[RUNS.indexOf(run) % COLORS.length] }
      : undefined;
  }

  function solutionId(r, k) { return RUNS[r].table.solution[k]; }

  // -- plotly.js, stored gzip-compressed in the page ---------------------------------
  async function loadPlotly() {
    if (typeof DecompressionStream === "undefined") {
      throw new Error("this browser cannot unpack the embedded plotly.js (no " +
                      "DecompressionStream): open the report in a current Chrome, Edge, " +
                      "Firefox or Safari");
    }
    const bin = atob(document.getElementById("plotly-gz").textContent.trim());
    const bytes = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
    const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("gzip"));
    const text = await new Response(stream).text();
    const script = document.createElement("script");
    script.textContent = text;
    document.head.appendChild(script);
    if (typeof window.Plotly === "undefined") throw new Error("plotly.js did not load");
  }

  // -- the front --------------------------------------------------------------------
  function frontTraces3d() {
    const traces = [];
    RUNS.forEach((run, r) => {
      const ks = run.table.solution.map((_, k) => k);
      traces.push({
        type: "scatter3d", mode: "markers", name: run.name, legendgroup: run.name,
        x: ks.map(k => objValue(run, k, 0)), y: ks.map(k => objValue(run, k, 1)),
        z: ks.map(k => objValue(run, k, 2)), customdata: ks.map(k => [r, k]),
        text: ks.map(k => `solution ${run.table.solution[k]}` +
                          (String(run.table.solution[k]) in run.histories ? " (histories)" : "")),
        marker: { size: 4, color: COLORS[r % COLORS.length], opacity: 0.85 },
        hovertemplate: "%{text}<extra>" + run.name + "</extra>",
      });
      if (!state.useVal) {
        run.baselines.forEach(b => traces.push({
          type: "scatter3d", mode: "markers", name: `${run.name}: ${b.label}`,
          legendgroup: "base " + b.label, x: [b.objectives[0]], y: [b.objectives[1]],
          z: [b.objectives[2]],
          marker: { size: 7, symbol: BASE[b.label].symbol === "x" ? "x" : "diamond",
                    color: BASE[b.label].color },
          hovertemplate: (b.description || b.label) + "<extra>" + run.name + "</extra>",
        }));
      }
    });
    const sel = selectedPoint();
    traces.push({
      type: "scatter3d", mode: "markers", name: "selected", showlegend: false,
      x: sel ? [sel[0]] : [], y: sel ? [sel[1]] : [], z: sel ? [sel[2]] : [],
      marker: { size: 9, color: "rgba(0,0,0,0)", line: { color: "#000", width: 3 } },
      hoverinfo: "skip",
    });
    return traces;
  }

  function selectedPoint() {
    if (!state.selected) return null;
    const { r, k } = state.selected;
    return OBJ.map((_, j) => objValue(RUNS[r], k, j));
  }

  function pairs() {
    // every pair of objectives; one objective: against itself (the values on a line)
    const out = [];
    for (let i = 0; i < OBJ.length; i++) for (let j = i + 1; j < OBJ.length; j++) out.push([i, j]);
    return out.length ? out : [[0, 0]];
  }

  function axisTitle(j) {
    return state.useVal ? label(RUNS[0].validation_of[OBJ[j]]) : label(OBJ[j]);
  }

  function drawFront() {
    const div = document.getElementById("front3d");
    if (OBJ.length >= 3) {
      Plotly.react(div, frontTraces3d(), {
        title: { text: "front, first three objectives", font: { size: 14 } },
        margin: { l: 0, r: 0, t: 40, b: 0 }, legend: { x: 0, y: 1, font: { size: 10 } },
        scene: { xaxis: { title: { text: axisTitle(0) } }, yaxis: { title: { text: axisTitle(1) } },
                 zaxis: { title: { text: axisTitle(2) } } },
      }, CONFIG);
    } else {
      div.textContent = `${OBJ.length} objective(s): see the projection${OBJ.length > 1 ? "" : " (the values on a line)"}.`;
    }
    const P = pairs();
    const ncol = Math.min(P.length, 3), nrow = Math.ceil(P.length / ncol);
    const layout = { margin: { l: 60, r: 10, t: 30, b: 50 }, showlegend: false,
                     title: { text: "pairwise projections", font: { size: 14 } } };
    const traces = [];
    const gap = 0.08;
    P.forEach(([i, j], p) => {
      const ax = p === 0 ? "" : String(p + 1);
      const c = p % ncol, rw = Math.floor(p / ncol);
      const w = (1 - gap * (ncol - 1)) / ncol, h = (1 - gap * 1.5 * (nrow - 1)) / nrow;
      layout["xaxis" + ax] = { domain: [c * (w + gap), c * (w + gap) + w], anchor: "y" + ax,
                               title: { text: axisTitle(i), font: { size: 11 } } };
      layout["yaxis" + ax] = { domain: [1 - rw * (h + gap * 1.5) - h, 1 - rw * (h + gap * 1.5)],
                               anchor: "x" + ax, title: { text: axisTitle(j), font: { size: 11 } } };
      RUNS.forEach((run, r) => {
        const ks = run.table.solution.map((_, k) => k);
        traces.push({
          type: "scatter", mode: "markers", name: run.name, xaxis: "x" + ax, yaxis: "y" + ax,
          x: ks.map(k => objValue(run, k, i)), y: ks.map(k => objValue(run, k, j)),
          error_x: errorBars(run, ks, i), error_y: errorBars(run, ks, j),
          customdata: ks.map(k => [r, k]), text: ks.map(k => `solution ${run.table.solution[k]}`),
          marker: { size: 7, color: COLORS[r % COLORS.length], opacity: 0.8 },
          hovertemplate: "%{text}<extra>" + run.name + "</extra>",
        });
        if (!state.useVal) {
          run.baselines.forEach(b => traces.push({
            type: "scatter", mode: "markers", name: `${run.name}: ${b.label}`,
            xaxis: "x" + ax, yaxis: "y" + ax, x: [b.objectives[i]], y: [b.objectives[j]],
            marker: { size: 12, symbol: BASE[b.label].symbol, color: BASE[b.label].color },
            hovertemplate: (b.description || b.label) + "<extra>" + run.name + "</extra>",
          }));
        }
      });
      const sel = selectedPoint();
      traces.push({
        type: "scatter", mode: "markers", name: "selected", xaxis: "x" + ax, yaxis: "y" + ax,
        x: sel ? [sel[i]] : [], y: sel ? [sel[j]] : [], hoverinfo: "skip",
        marker: { size: 16, color: "rgba(0,0,0,0)", line: { color: "#000", width: 2.5 } },
      });
    });
    Plotly.react(document.getElementById("pairs"), traces, layout, CONFIG);
  }

  function onPointClick(ev) {
    const pt = ev.points && ev.points[0];
    if (pt && Array.isArray(pt.customdata) && pt.customdata.length === 2) {
      select(pt.customdata[0], pt.customdata[1]);
    }
  }

  // -- parallel coordinates and the table --------------------------------------------
  function pcColumns() {
    const cols = GAINS.filter(g => state.pcGains.includes(g)).concat(OBJ);
    RUNS[0].validation.forEach(v => { if (RUNS.every(run => v in run.table)) cols.push(v); });
    return cols;
  }

  function drawParcoords() {
    const dims = [];
    if (RUNS.length > 1) {
      dims.push({ label: "run", values: ROWS.map(({ r }) => r),
                  tickvals: RUNS.map((_, r) => r), ticktext: RUNS.map(run => run.name) });
    }
    pcColumns().forEach(c => dims.push({ label: label(c), values: ROWS.map(({ r, k }) => RUNS[r].table[c][k]) }));
    const line = RUNS.length > 1
      ? { color: ROWS.map(({ r }) => r), cmin: 0, cmax: RUNS.length - 1,
          colorscale: RUNS.map((_, r) => [RUNS.length > 1 ? r / (RUNS.length - 1) : 0,
                                          COLORS[r % COLORS.length]]) }
      : { color: ROWS.map(({ r, k }) => RUNS[r].table[OBJ[0]][k]), colorscale: "Viridis",
          showscale: true, colorbar: { title: { text: label(OBJ[0]) } } };
    const div = document.getElementById("parcoords");
    Plotly.newPlot(div, [{ type: "parcoords", dimensions: dims, line,
                           labelangle: -20, labelfont: { size: 10 }, tickfont: { size: 9 } }],
                   { margin: { l: 70, r: 90, t: 80, b: 30 } }, CONFIG);
    div.on("plotly_restyle", applyBrush);
  }

  function drawGainPicker() {
    const box = document.getElementById("pc-gains");
    box.innerHTML = "Gains on the axes: " + GAINS.map(g =>
      `<label><input type="checkbox" value="${esc(g)}"> ${esc(label(g))}</label>`).join(" ");
    box.addEventListener("change", () => {
      state.pcGains = Array.from(box.querySelectorAll("input:checked")).map(i => i.value);
      drawParcoords();
      applyBrush();
    });
  }

  function drawMargins() {
    const div = document.getElementById("margins");
    const run = RUNS[0], m = run.margins;
    if (!m || !m.loops) { div.textContent = m && m.note ? m.note : "no loop margins for this run"; return; }
    const f = (v, unit) => (v === null ? "none" : `${fmt(v)} ${unit}`);
    const rows = Object.entries(m.loops).map(([name, v]) => `<tr><td class="text">${esc(name)}</td>` +
      `<td>${esc(f(v.gain_margin_db, "dB"))}</td><td>${esc(f(v.phase_margin_deg, "deg"))}</td>` +
      `<td>${esc(f(v.gain_crossover_rad_s, "rad/s"))}</td><td>${esc(f(v.delay_margin_s, "s"))}</td>` +
      `<td>${esc(fmt(v.ms))}</td></tr>`).join("");
    div.innerHTML = `<p>Knee (solution ${esc(String(run.knee))}) of ${esc(run.name)}: ${esc(m.note)}.</p>` +
      "<table><thead><tr><th class=\"text\">loop broken at</th><th>gain margin</th><th>phase margin</th>" +
      "<th>gain crossover</th><th>delay margin</th><th>Ms</th></tr></thead><tbody>" + rows + "</tbody></table>";
  }

  function brushRanges() {
    // [{values, ranges}] of the dimensions with a constraint range
    const dims = document.getElementById("parcoords").data[0].dimensions;
    const out = [];
    dims.forEach(d => {
      const cr = d.constraintrange;
      if (!cr || cr.length === 0) return;
      out.push({ values: d.values, ranges: Array.isArray(cr[0]) ? cr : [cr] });
    });
    return out;
  }

  function applyBrush() {
    const brushes = brushRanges();
    state.visible = ROWS.map((_, n) => n).filter(n => brushes.every(
      b => b.ranges.some(([lo, hi]) => b.values[n] >= lo && b.values[n] <= hi)));
    drawTable();
  }

  function tableColumns() {
    const cols = [];
    if (RUNS.length > 1) cols.push({ head: "run", get: (r) => RUNS[r].name, text: true });
    cols.push({ head: "solution", get: (r, k) => String(RUNS[r].table.solution[k]) });
    cols.push({ head: "feasible", get: (r, k) => RUNS[r].table.feasible[k], text: true });
    GAINS.concat(OBJ).forEach(c => cols.push({ head: c, get: (r, k) => RUNS[r].table[c][k] }));
    cols.push({ head: "tightest constraint (g <= 0 holds)", text: true,
                get: (r, k) => `${RUNS[r].table.tightest_constraint[k]} g=${fmt(RUNS[r].table.tightest_g[k])}` });
    const vals = [];
    RUNS.forEach(run => run.validation.forEach(v => { if (!vals.includes(v)) vals.push(v); }));
    vals.forEach(v => cols.push({ head: v, get: (r, k) => (v in RUNS[r].table ? RUNS[r].table[v][k] : null) }));
    cols.push({ head: "histories", text: true,
                get: (r, k) => (String(solutionId(r, k)) in RUNS[r].histories ? "stored" : "") });
    return cols;
  }

  function drawTable() {
    const table = document.getElementById("solutions");
    const cols = tableColumns();
    const head = "<thead><tr>" + cols.map(c => `<th class="${c.text ? "text" : ""}">${esc(c.head)}</th>`).join("") + "</tr></thead>";
    const body = state.visible.map(n => {
      const { r, k } = ROWS[n];
      const sel = state.selected && state.selected.r === r && state.selected.k === k;
      return `<tr data-run="${r}" data-row="${k}" data-solution="${solutionId(r, k)}"` +
        (sel ? ' class="selected"' : "") + ">" +
        cols.map(c => `<td class="${c.text ? "text" : ""}">${esc(fmt(c.get(r, k)))}</td>`).join("") + "</tr>";
    }).join("");
    table.innerHTML = head + "<tbody>" + body + "</tbody>";
    document.getElementById("table-count").textContent =
      `${state.visible.length} of ${ROWS.length} controllers inside the brushed ranges` +
      " (angles and rates in degrees; objectives and constraint margins as in front.csv)";
  }

  // -- the selected controller ---------------------------------------------------------
  function select(r, k) {
    state.selected = { r, k };
    const run = RUNS[r], sol = solutionId(r, k);
    const objs = OBJ.map(o => `${o} = ${fmt(run.table[o][k])}`).join(", ");
    const gains = GAINS.map(g => `${g} = ${fmt(run.table[g][k])}`).join(", ");
    document.getElementById("selected-info").textContent =
      `${run.name}, solution ${sol}${run.knee === sol ? " (the knee)" : ""}` +
      `${run.table.feasible[k] ? "" : " (infeasible)"}: ${objs}. Gains: ${gains}.` +
      ((run.idle || {})[String(sol)] || []).map(n => ` ${n}.`).join("");
    const button = document.getElementById("download");
    button.disabled = false;
    button.dataset.run = r;
    button.dataset.solution = sol;
    drawFront();
    drawTable();
    drawHistories();
    document.body.dataset.selected = `${r}:${sol}`;
  }

  function drawHistories() {
    const { r, k } = state.selected;
    const run = RUNS[r], sol = String(solutionId(r, k));
    const hdiv = document.getElementById("histories"), sdiv = document.getElementById("spectrum");
    const series = [["uncontrolled", run.histories["uncontrolled"], BASE["uncontrolled"].color, "dot"],
                    ["fixed actuators", run.histories["fixed actuators"], BASE["fixed actuators"].color, "dash"],
                    [`solution ${sol}`, run.histories[sol], "#c00000", "solid"]].filter(s => s[1]);
    const have = sol in run.histories;
    const why = run.simulation_note ? `no time histories: ${run.simulation_note}`
      : `solution ${sol}: no histories stored (report --histories all) - ${run.history_condition}`;
    const signals = [];
    series.forEach(([, h]) => Object.keys(h.signals).forEach(s => { if (!signals.includes(s)) signals.push(s); }));
    const n = signals.length, gap = 0.025, h = (1 - gap * (n - 1)) / n;
    const layout = {
      title: { x: 0, xanchor: "left", font: { size: 13 },
               text: have ? `time histories, solution ${sol} - ${run.history_condition}` : why },
      margin: { l: 70, r: 10, t: 60, b: 40 },
      legend: { orientation: "h", x: 1, xanchor: "right", y: 1.005, yanchor: "bottom" },
      hovermode: "x",
    };
    const traces = [];
    signals.forEach((s, p) => {
      const ax = p === 0 ? "" : String(p + 1);
      layout["yaxis" + ax] = { domain: [1 - p * (h + gap) - h, 1 - p * (h + gap)],
                               title: { text: s, font: { size: 10 } }, anchor: "x" };
      series.forEach(([label, hist, color, dash]) => {
        if (!(s in hist.signals)) return;
        traces.push({ type: "scatter", mode: "lines", name: label, legendgroup: label,
                      showlegend: p === 0, x: hist.t_s, y: hist.signals[s], yaxis: "y" + ax,
                      line: { color, dash, width: label.startsWith("solution") ? 1.6 : 1.1 } });
      });
    });
    layout.xaxis = { title: { text: "time from the start of the scored record [s]" },
                     anchor: "y" + (n > 1 ? String(n) : "") };
    Plotly.react(hdiv, traces, layout, CONFIG);
    const spec = run.spectrum || { label: "WVA", unit: "(m/s^2)^2 s/rad", key: "psd_ms2sq_s_per_rad" };
    Plotly.react(sdiv, series.map(([label, hist, color, dash]) => ({
      type: "scatter", mode: "lines", name: label, x: hist.spectrum.w_rad_s,
      y: hist.spectrum[spec.key], line: { color, dash } })), {
      title: { text: `${spec.label} spectrum - ${run.spectrum_condition}`, font: { size: 13 } },
      margin: { l: 70, r: 10, t: 40, b: 50 }, legend: { x: 0.55, y: 1 },
      xaxis: { title: { text: "encounter frequency [rad/s]" } },
      yaxis: { title: { text: `PSD of the ${spec.label} [${spec.unit}]` } },
    }, CONFIG);
    hdiv.dataset.solution = have ? sol : "";
  }

  function download() {
    const { r, k } = state.selected;
    const run = RUNS[r], sol = solutionId(r, k);
    const blob = new Blob([run.toml[String(sol)]], { type: "application/toml" });
    const a = document.createElement("a");
    a.href = URL.createObjectURL(blob);
    a.download = `${run.name.replace(/[^A-Za-z0-9._-]+/g, "_")}-solution-${sol}.toml`;
    document.body.appendChild(a);
    a.click();
    setTimeout(() => { URL.revokeObjectURL(a.href); a.remove(); }, 1000);
  }

  // -- hypervolume and provenance ------------------------------------------------------
  function drawHypervolume() {
    Plotly.newPlot(document.getElementById("hv"), RUNS.map((run, r) => ({
      type: "scatter", mode: "lines", name: run.name, x: run.hypervolume.generation,
      y: run.hypervolume.hypervolume, line: { color: COLORS[r % COLORS.length] } })), {
      margin: { l: 70, r: 10, t: 30, b: 50 }, showlegend: RUNS.length > 1,
      title: { text: "hypervolume of the feasible front (normalised by the run's reference point)", font: { size: 13 } },
      xaxis: { title: { text: "generation" } }, yaxis: { title: { text: "hypervolume [-]" } },
    }, CONFIG);
  }

  function esc(s) {
    return String(s).replace(/[&<>"]/g, c => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" })[c]);
  }

  function dl(obj) {
    return "<dl>" + Object.entries(obj).map(([k, v]) =>
      `<dt>${esc(k)}</dt><dd>${esc(typeof v === "object" && v !== null ? JSON.stringify(v) : v)}</dd>`).join("") + "</dl>";
  }

  // -- picks with an idle actuator (optiride.study.idle) ------------------------------
  function drawIdlePicks() {
    const items = [];
    RUNS.forEach(run => (run.idle_picks || []).forEach(p => p.notes.forEach(n =>
      items.push(`<li>${esc(run.name)}, ${esc(p.pick)} (solution ${esc(String(p.solution))}): ${esc(n)}</li>`))));
    const div = document.getElementById("idle-picks");
    div.innerHTML = items.length ? "<p>Picks with an idle actuator (its angle's motion about " +
      "the mean below a share of its stroke):</p><ul>" + items.join("") + "</ul>" : "";
  }

  function drawProvenance() {
    const parts = RUNS.map(run => {
      const p = Object.assign({}, run.provenance);
      const conditions = p.conditions || [];
      const sessions = p.sessions || [];
      delete p.conditions; delete p.sessions;
      const approx = run.model.approximations.length
        ? "<ul>" + run.model.approximations.map(a => `<li>${esc(a)}</li>`).join("") + "</ul>"
        : "<p>None recorded by the simulator for these conditions (run.json " +
          "\"approximations\" is empty).</p>";
      return `<details open><summary>${esc(run.name)} (problem ${esc(run.problem)})</summary>` +
        dl(p) +
        `<h3>Commands</h3><pre>${esc(sessions.map(s => `${s.started}  ${s.command}`).join("\n"))}</pre>` +
        `<h3>Sea conditions (${conditions.length})</h3><pre>${esc(conditions.map(c => JSON.stringify(c)).join("\n"))}</pre>` +
        `<h3>Approximations the model used</h3>${approx}` +
        `<h3>Calibration of ${esc(run.model.vessel || "the vessel")}</h3><pre>${esc(JSON.stringify(run.model.calibration, null, 1))}</pre>` +
        `<h3>Configuration (run.json "config")</h3><pre>${esc(JSON.stringify(run.config, null, 1))}</pre>` +
        "</details>";
    });
    const m = DATA.meta;
    parts.push(`<p class="note">Report written ${esc(m.written)} by optiride ${esc(m.optiride)}` +
      ` (git ${esc(m.git_revision)}); histories of ${esc(m.histories)} solution(s) nearest the knee, the best in each objective and` +
      ` the baselines, at ${m.history_rate_hz} Hz over the first ${m.history_window_s} s of the scored record.</p>`);
    document.getElementById("provenance").innerHTML = parts.join("");
  }

  // -- start ---------------------------------------------------------------------------
  async function main() {
    const status = document.getElementById("status");
    document.getElementById("subtitle").textContent = RUNS.map(run =>
      `${run.name}: problem ${run.problem}, ${run.table.solution.length} solutions`).join("; ");
    await loadPlotly();
    const toggle = document.getElementById("val-toggle");
    if (valAvailable) {
      document.getElementById("val-note").textContent = "(validation columns: " +
        OBJ.map(o => RUNS[0].validation_of[o]).join(", ") + "; the baselines have none)";
      toggle.addEventListener("change", () => { state.useVal = toggle.checked; drawFront(); });
    } else {
      toggle.disabled = true;
      document.getElementById("val-note").textContent =
        "(no validation-sea scores in front.csv for every objective of every run)";
    }
    state.visible = ROWS.map((_, n) => n);
    drawFront();
    ["front3d", "pairs"].forEach(id => {
      const div = document.getElementById(id);
      if (div.on) div.on("plotly_click", onPointClick);
    });
    drawGainPicker();
    drawParcoords();
    drawTable();
    drawMargins();
    document.getElementById("solutions").addEventListener("click", ev => {
      const tr = ev.target.closest("tr[data-run]");
      if (tr) select(Number(tr.dataset.run), Number(tr.dataset.row));
    });
    document.getElementById("download").addEventListener("click", download);
    drawHypervolume();
    drawProvenance();
    drawIdlePicks();
    const first = RUNS[0];
    const k0 = first.knee === null ? 0 : first.table.solution.indexOf(first.knee);
    select(0, k0);
    const notes = RUNS.filter(run => run.simulation_note).map(run => run.simulation_note);
    if (notes.length) {
      status.textContent = "Baselines and time histories not shown: " + notes.join("; ");
    } else {
      status.textContent = "";
      status.style.display = "none";
    }
    document.body.dataset.ready = "1";
  }

  window.optirideReport = { state, select, rows: ROWS, applyBrush };
  main().catch(err => {
    const status = document.getElementById("status");
    status.textContent = "The report could not be drawn: " + err.message;
    status.className = "status error";
    console.error(err);
  });
})();
