"""Frozen against fitted radiation terms of a strip-theory vessel in the time domain
(optiride.hydro.timedomain, optiride.hydro.radiation): how close each model comes to
strip theory's frequency-dependent RAO, and what it costs to build.

The KCS (``kcs``) at 18 kn in JONSWAP Hs 7 m, Tp 11.4 s (300 wave frequencies, 0.2-1.6
rad/s), heave-pitch at 150 and 180 deg and sway-roll at 120 deg. For each model,
``frozen`` (the radiation terms at the peak encounter frequency) and ``fitted`` (the
state-space radiation model over the encounter frequencies of the wave frequencies),
the RMS of each DOF, as a relative difference from strip theory's frequency-dependent
spectral RMS (``strip.raos``: the coupled equations solved at every frequency):

  model   the model's own spectral RMS (its transfer function, int |H|^2 S);
  lsim    the model simulated in a random-phase sea (scipy ``lsim``, 4000 s at 0.25 s,
          the first 400 s dropped, seed 3);
  kernel  the batch simulator's compiled kernel on the model as a layout
          (``optiride.hydro.loop``, 4000 s at 0.1 s, 400 s dropped, seed 3; heave-pitch).

Sway has no restoring and drifts in the time domain: its lsim figure is not a
stationary check. Also the build time of each model (best of ``--repeat``) and the fit's
element orders and errors.

``coverage``: where the fit works. For each hull, speed and heading of ``COVERAGE``
(JONSWAP of the given Hs and Tp, 200 wave frequencies from 0.25 rad/s to 1.6 rad/s for
Tp >= 10 s, else to 2.2 rad/s), heave-pitch and sway-roll: the model's spectral RMS
over strip theory's, frozen and fitted, or the reason a model was refused (an
unstable fit, an element's fit more than ``timedomain.FIT_REFUSE`` off).

    python bench/bench_radiation.py [--repeat N] [--json] [--save FILE]
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np

KN = 0.514444
CASES = ((("heave", "pitch"), 150.0), (("heave", "pitch"), 180.0), (("sway", "roll"), 120.0))


def case(hull, dofs, heading_deg, repeat):
    from optiride.hydro import strip
    from optiride.hydro import timedomain as td
    from optiride.hydro.loop import strip_layout, strip_loop
    from optiride.simulate import evaluate_chunk
    from optiride.waves import jonswap

    om = np.linspace(0.2, 1.6, 300)
    S = jonswap(om, 7.0, 11.4)
    beta = np.deg2rad(heading_deg)
    r = strip.raos(hull, 18 * KN, [beta], om)
    full = td.spectral_rms(td.time_domain_model(hull, 18 * KN, beta, om, dofs=dofs, tp=11.4),
                           S, rao=r.rao[0][:, [strip.DOFS.index(d) for d in dofs]])
    out = {"dofs": list(dofs), "heading_deg": heading_deg,
           "full_rms": dict(zip(dofs, map(float, full)))}
    for kind in ("frozen", "fitted"):
        best = float("inf")
        for _ in range(repeat):
            t0 = time.perf_counter()
            m = td.time_domain_model(hull, 18 * KN, beta, om, dofs=dofs, tp=11.4,
                                     radiation=kind)
            best = min(best, time.perf_counter() - t0)
        t, y, _ = td.simulate(m, S, 4000.0, 0.25, seed=3)
        keep = t >= 400.0
        rows = {"build_s": best, "states": int(m.state_space()[0].shape[0]),
                "model": (td.spectral_rms(m, S) / full - 1.0).tolist(),
                "lsim": (np.sqrt(np.mean(y[keep] ** 2, axis=0)) / full - 1.0).tolist()}
        if tuple(dofs) == ("heave", "pitch"):
            layout = strip_layout(m)
            loop = strip_loop(layout, m, S, dt=0.1, duration_s=4000.0, transient_s=400.0,
                              seed=3)
            met, _ = evaluate_chunk([loop], np.zeros((1, 0)))
            k = np.array([met["heave_rms_m"][0, 0], met["pitch_rms_rad"][0, 0]])
            rows["kernel"] = (k / full - 1.0).tolist()
        if m.radiation is not None:
            rows["orders"] = m.radiation.orders.tolist()
            rows["element_errors"] = m.radiation.errors.tolist()
        out[kind] = rows
    return out


COVERAGE = (("kcs", 15, 180, 11.4, 7), ("kcs", 22, 120, 11.4, 7), ("kcs", 18, 90, 11.4, 7),
            ("kcs", 18, 60, 11.4, 7), ("kcs", 18, 30, 11.4, 7), ("kcs-lines", 18, 150, 11.4, 7),
            ("kcs-offsets", 18, 150, 11.4, 7), ("ferry110", 40, 180, 8.0, 3),
            ("ferry110", 30, 135, 8.0, 3), ("ferry110", 20, 150, 8.0, 3),
            ("series60-50m", 15, 180, 6.0, 2), ("series60-50m", 10, 90, 6.0, 2))


def coverage():
    """The frozen and fitted models' RMS over strip theory's (- 1) for ``COVERAGE``."""
    from optiride.hydro import timedomain as td
    from optiride.hydro.hull import load_hull
    from optiride.waves import jonswap

    rows = []
    for name, kn, hd, tp, hs in COVERAGE:
        hull = load_hull(name)
        om = np.linspace(0.25, 1.6 if tp >= 10 else 2.2, 200)
        S = jonswap(om, hs, tp)
        for dofs in (td.HEAVE_PITCH, td.SWAY_ROLL):
            row = {"hull": name, "speed_kn": kn, "heading_deg": hd, "hs_m": hs, "tp_s": tp,
                   "dofs": list(dofs)}
            for kind in ("frozen", "fitted"):
                try:
                    m = td.time_domain_model(hull, kn * KN, np.deg2rad(hd), om, dofs=dofs,
                                             tp=tp, radiation=kind)
                    row[kind] = td.freezing_error(hull, m, S).tolist()
                except ValueError as exc:
                    row[kind] = f"refused: {exc}"
            rows.append(row)
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--save", metavar="FILE")
    a = ap.parse_args(argv)
    from optiride.hydro.hull import load_hull
    from optiride.provenance import git_revision, now_iso, versions

    hull = load_hull("kcs")
    res = {"date_utc": now_iso(), "git_revision": git_revision(), "versions": versions(),
           "load_average_1min_start": os.getloadavg()[0],
           "cases": [case(hull, d, h, a.repeat) for d, h in CASES],
           "coverage": coverage(),
           "load_average_1min_end": os.getloadavg()[0]}
    text = json.dumps(res, indent=2)
    if a.save:
        with open(a.save, "w") as f:
            f.write(text + "\n")
    if a.json:
        print(text)
        return
    for c in res["cases"]:
        print(f"{'-'.join(c['dofs'])} {c['heading_deg']:g} deg")
        for kind in ("frozen", "fitted"):
            r = c[kind]
            line = (f"  {kind:6s} build {r['build_s']:.2f} s, {r['states']} states; RMS - "
                    f"strip theory's: model {_pct(r['model'])}, lsim {_pct(r['lsim'])}")
            if "kernel" in r:
                line += f", kernel {_pct(r['kernel'])}"
            print(line)
    print("coverage: model RMS over strip theory's - 1, frozen | fitted")
    for r in res["coverage"]:
        print(f"  {r['hull']:13s} {r['speed_kn']:3d} kn {r['heading_deg']:4g} deg "
              f"{'-'.join(r['dofs']):11s} " + " | ".join(
                  _pct(r[k]) if isinstance(r[k], list) else r[k][:70] for k in ("frozen", "fitted")))


def _pct(values):
    return " / ".join(f"{100 * v:+.2f} %" for v in values)


if __name__ == "__main__":
    main()
