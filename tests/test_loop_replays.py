"""Cavitation at the section incidence and the bow phase reference, replayed on the
simulator's fixed-actuator histories (public API: BatchSimulator.run with histories).

Independent numbers: the kernel's own fractions with the old readings, which each replay
must first reproduce, and the independent replay of the closed loop quoted for the fixes
(fixed-foil cavitating fraction about 0.47 with NACA 0012 read at alpha_2D = C_L / a0,
instead of 0.78-0.80; flaps out of the water 0.7-2.2 % of the time with the foils'
elevation in the bow frame, instead of 4.7 %).
"""

import math

import numpy as np
import pytest

from optiride import BatchSimulator, SeaCondition, waves
from optiride.vessel import seed_vessel
from optiride.actuators import minus_cp_min
from optiride.cavitation import cavitation_number_from_head
from optiride.simulate import GAIN_COLUMNS
from optiride.phase_reference import BOW_DISTANCE_M, foil_elevation_bow_frame
from optiride.sections import section


def test_fixed_t_foil_cavitates_about_half_the_time_at_section_incidence():
    v = seed_vessel()       # the replays of docs/physics_fixes.md s1, s7 are of it
    conds = [SeaCondition(speed_kn=40, ssn=5, seed=1000 + s, period="simulation")
             for s in range(2)]
    gains = np.zeros((1, len(GAIN_COLUMNS)))
    flap_mean = [i for i, n in enumerate(GAIN_COLUMNS) if n.startswith("fl_") and "mean" in n]
    gains[0, flap_mean] = math.radians(7.5)          # the calibration's fixed actuators
    res = BatchSimulator(v, conds).run(gains, histories=[0])
    tf = v.actuator("tfoil")
    cla = tf.cl_alpha                 # the foil's own 3-D slope (foil_physics.kernel_parameters)
    s = section("naca0012")
    u = conds[0].speed
    old, new = [], []
    for c, h in enumerate(res.histories[0]):
        n_record = int(round(conds[c].duration_s / 0.025))
        a = np.asarray(h["tf_aoa_rad"])[-n_record:]
        sub = np.asarray(h["tf_submergence_m"])[-n_record:]
        sigma = np.array([cavitation_number_from_head(x, u) for x in sub])
        wet = sub > 0.0
        old.append(np.mean((np.array([minus_cp_min(x, tf.cpmin0, tf.cpmin1, tf.cpmin2)
                                      for x in a]) > sigma) & wet))
        new.append(np.mean((s.minus_cp_min_at(cla * a / s.a0) > sigma) & wet))
    kernel = res.metrics["tf_frac_cavitating"][0]
    assert np.allclose(old, kernel, atol=0.005)      # the replay is the kernel's reading
    assert np.all((kernel > 0.75) & (kernel < 0.83))  # 0.78-0.80 as quoted
    assert np.mean(new) == pytest.approx(0.47, abs=0.04)


def test_flaps_leave_the_water_less_in_the_bow_frame():
    """Fixed actuators, 40 kn SSN5, seeds 1000-1003: the kernel's flaps are out of the
    water about 4.7 % of the time with the elevation in the c.o.g. frame; with each
    foil's elevation in the bow-referenced frame (d = 55 m, assumed) the replay gives
    0.7-2.2 % as quoted. The motions are those of the kernel (a fixed flap's lift does
    not depend on the elevation while it is wetted)."""
    v = seed_vessel()       # the replays of docs/physics_fixes.md s1, s7 are of it
    dt = 0.025
    # the seas of the replays as made: periodic on the whole simulated time
    conds = [SeaCondition(speed_kn=40, ssn=5, seed=1000 + s, period="simulation")
             for s in range(4)]
    gains = np.zeros((1, len(GAIN_COLUMNS)))
    flap_mean = [i for i, n in enumerate(GAIN_COLUMNS) if n.startswith("fl_") and "mean" in n]
    gains[0, flap_mean] = math.radians(7.5)
    res = BatchSimulator(v, conds, dt=dt).run(gains, histories=[0])
    fl = v.actuator("flaps")
    old, new = [], []
    for c, h in zip(conds, res.histories[0]):
        nt, nr = int(round(c.transient_s / dt)), int(round(c.duration_s / dt))
        sub = np.asarray(h["fl_submergence_m"])[nt:]
        rise = (np.asarray(h["heave_m"]) - fl.x * np.asarray(h["pitch_rad"]))[nt:]
        eta_kernel = sub - fl.depth + rise
        st = waves.sea_state(5)
        comps = waves.random_phase_components(
            lambda w, st=st: waves.bretschneider(w, st.hs, st.tp), c.speed, nt + nr, dt,
            np.random.default_rng(c.seed), c.heading)
        # the regenerated sea is the kernel's (c.o.g. frame) in the scored record
        assert np.allclose(comps.series(None, x=fl.x)[nt:], eta_kernel, atol=1e-9)
        eta_bow = foil_elevation_bow_frame(comps, fl.x, BOW_DISTANCE_M)[nt:]
        old.append(np.mean(sub <= 0.0))
        new.append(np.mean(fl.depth + eta_bow - rise <= 0.0))
    assert np.allclose(old, res.metrics["fl_frac_emerged"][0], atol=2e-3)
    assert 0.035 < np.mean(old) < 0.06
    assert 0.007 <= np.mean(new) <= 0.022
