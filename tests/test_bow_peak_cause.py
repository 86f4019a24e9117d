"""The bow end's largest mean |a| comes from eq. 10's sign in the bow-down convention, not
from the forward-speed couplings (examples/bow_peak_cause.py, frequency domain). The
numbers checked are those of an independent check of the model: with the strip-theory
couplings and eq. 10 as printed, recalibrated, the stern end leads 2.45 against 2.20 m/s^2;
a Froude-Krylov estimate on a box hull is 19-33 deg from eq. 10 negated and about 150 deg
from eq. 10 as printed."""

from pathlib import Path

import numpy as np
import pytest

SCRIPT = Path(__file__).resolve().parents[1] / "examples" / "bow_peak_cause.py"


@pytest.fixture(scope="module")
def script(load_script):
    return load_script(SCRIPT)


@pytest.fixture(scope="module")
def profiles(script):
    from optiride.hull_speed import along_hull_profile, calibrate_frequency_domain

    out = {}
    for label, v in script.variants().items():
        d, _ = calibrate_frequency_domain(v)
        out[label] = (d, along_hull_profile(v.with_hull(damping_scale=d), script.STATIONS_M))
    return out


def test_the_sign_decides_the_end_with_either_couplings(profiles):
    for label, (_, prof) in profiles.items():
        at = (prof[0], prof[-1])                    # stern end, bow end
        if "as printed" in label:
            assert at[0] > at[1], label
        else:
            assert at[1] > at[0] and np.argmax(prof) == len(prof) - 1, label


def test_speed_terms_with_eq10_as_printed_lead_at_the_stern(profiles):
    d, prof = profiles["strip-theory speed terms, eq. 10 as printed"]
    assert d == pytest.approx(0.585, abs=0.001)
    assert prof[0] == pytest.approx(2.45, abs=0.006) and prof[-1] == pytest.approx(2.20, abs=0.006)
    _, ferry = profiles["strip-theory speed terms, eq. 10 negated (bow down)"]
    # the default ferry's validation rows: 1.22 at the stern end, 1.99 at the bow end
    assert ferry[0] == pytest.approx(1.22, abs=0.01) and ferry[-1] == pytest.approx(1.985, abs=0.01)


def test_froude_krylov_on_a_box_agrees_with_eq10_negated(script):
    from optiride.vessel import default_vessel

    fk = script.froude_krylov_gaps(default_vessel(calibrated=False).force_model(40.0)[0])
    box = fk["waterplanes"]["box, 12 m beam"]
    # a box's long-wave moment is a quarter period behind its heave force (pitch bow down)
    assert np.allclose(box["fk_deg"], -90.0, atol=0.5)
    assert np.all((np.array(box["negated_gap_deg"]) > 18) & (np.array(box["negated_gap_deg"]) < 34))
    assert np.all(np.abs(np.array(box["printed_gap_deg"]) - 150) < 12)
