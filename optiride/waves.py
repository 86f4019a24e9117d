"""Seas: spectra, sea states, the encounter transform and irregular wave synthesis.

Frequencies in rad/s, elevations in m, spectra in m^2 s/rad (one-sided). Head seas are
heading 180 deg (pi rad). Sources: seed 000 eqs 3-7 and 13; MODEL_REFERENCE section 5;
ITTC (1978) two-parameter spectrum; JONSWAP (Hasselmann et al. 1973) as used by seed 002.

A realisation of a sea is a set of sinusoidal components on a uniform grid of
*encounter* frequency (``WaveComponents``); every time series the simulator needs (the
elevation at any point along the hull, the wave forces) is the same components through
a different complex gain, evaluated exactly with an inverse real FFT. This keeps the
energy of the spectrum, the phases of the forces and the spatial phase at the foils
mutually consistent.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .constants import G

# ---------------------------------------------------------------------------------------
# Sea states (Bales 1983, North Atlantic; MODEL_REFERENCE section 5)


@dataclass(frozen=True)
class SeaState:
    """A sea state number with its significant wave height [m] and modal period [s]."""

    ssn: int
    hs: float
    tp: float
    hs_range: tuple
    source: str


SEA_STATES = {
    4: SeaState(4, 1.88, 8.8, (1.25, 2.5), "Bales (1983), North Atlantic; MODEL_REFERENCE s5"),
    # Tp = 10.0 s is the paper's omega_0 = 0.628 rad/s (seed 000, section 2.5), not Bales' 9.7 s.
    5: SeaState(5, 3.25, 2 * np.pi / 0.628, (2.5, 4.0),
                "Hs: Bales (1983) mid-range; Tp: seed 000 omega_0 = 0.628 rad/s"),
    6: SeaState(6, 5.0, 12.4, (4.0, 6.0), "Bales (1983), North Atlantic; MODEL_REFERENCE s5"),
}


def sea_state(ssn):
    """The :class:`SeaState` for a sea state number (4, 5 or 6)."""
    if isinstance(ssn, bool) or not isinstance(ssn, (int, np.integer)) or int(ssn) not in SEA_STATES:
        raise ValueError(f"unknown sea state ssn={ssn!r}; known: {sorted(SEA_STATES)}")
    return SEA_STATES[int(ssn)]


# ---------------------------------------------------------------------------------------
# Spectra


def bretschneider(omega, hs, tp):
    """Bretschneider / two-parameter ITTC spectrum S(omega) [m^2 s/rad].

    S = 5/16 Hs^2 wp^4 w^-5 exp(-5/4 (wp/w)^4), wp = 2 pi / Tp (MODEL_REFERENCE s5).
    """
    omega = np.asarray(omega, dtype=float)
    wp = 2 * np.pi / tp
    out = np.zeros_like(omega)
    pos = omega > 0
    w = omega[pos]
    out[pos] = 5.0 / 16.0 * hs**2 * wp**4 / w**5 * np.exp(-1.25 * (wp / w) ** 4)
    return out


def jonswap(omega, hs, tp, gamma=3.3):
    """JONSWAP spectrum [m^2 s/rad], gamma peak enhancement, sigma 0.07 / 0.09,
    normalised by (1 - 0.287 ln gamma) so that Hs is kept (MODEL_REFERENCE s5)."""
    omega = np.asarray(omega, dtype=float)
    wp = 2 * np.pi / tp
    sigma = np.where(omega <= wp, 0.07, 0.09)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.exp(-((omega - wp) ** 2) / (2 * sigma**2 * wp**2))
    return (1 - 0.287 * np.log(gamma)) * bretschneider(omega, hs, tp) * gamma**r


SPECTRA = {"bretschneider": bretschneider, "jonswap": jonswap}


def spectrum_function(name):
    try:
        return SPECTRA[name]
    except KeyError:
        raise ValueError(f"unknown spectrum {name!r}; known: {sorted(SPECTRA)}") from None


# ---------------------------------------------------------------------------------------
# Encounter transform (eqs 3-7)


def encounter_frequency(omega, speed, heading=np.pi):
    """omega_e = omega - omega^2 U cos(beta) / g [rad/s]; speed U [m/s], heading beta [rad]
    (pi = head seas). Seed 000 eqs 3-6."""
    omega = np.asarray(omega, dtype=float)
    return omega - omega**2 * speed * np.cos(heading) / G


def wave_frequency(omega_e, speed, heading=np.pi):
    """Inverse of :func:`encounter_frequency` for headings 90-180 deg (where it is
    one-to-one): omega = g (sqrt(1 + 4 a omega_e) - 1) / (2 a), a = -U cos(beta)."""
    omega_e = np.asarray(omega_e, dtype=float)
    a = -speed * np.cos(heading) / G
    if abs(a) < 1e-12:
        return omega_e.copy()
    if a < 0:
        raise ValueError("wave_frequency: headings below 90 deg (following seas) are not "
                         "one-to-one; only 90-180 deg are supported")
    return (np.sqrt(1.0 + 4.0 * a * omega_e) - 1.0) / (2.0 * a)


def encounter_jacobian(omega, speed, heading=np.pi):
    """|d omega_e / d omega| = |1 - 2 omega U cos(beta) / g|."""
    return np.abs(1.0 - 2.0 * np.asarray(omega) * speed * np.cos(heading) / G)


def encountered_spectrum(omega_e, spectrum, speed, heading=np.pi):
    """S_e(omega_e) = S(omega) / |1 - 2 omega U cos(beta)/g| [m^2 s/rad], energy kept.

    ``spectrum``: a function of wave frequency omega [rad/s]."""
    omega = wave_frequency(omega_e, speed, heading)
    return spectrum(omega) / encounter_jacobian(omega, speed, heading)


def wavenumber(omega):
    """Deep-water wavenumber k = omega^2 / g [rad/m] (eq. 4: lambda = 2 pi g / omega^2)."""
    return np.asarray(omega, dtype=float) ** 2 / G


# ---------------------------------------------------------------------------------------
# Eq. 13: the paper's shaping filter (SSN5, 40 kn)

#: Eq. 13, H_w(s), the square root of the encountered SSN5 spectrum at 40 kn (shape only:
#: MODEL_REFERENCE s5 -- its literal area is not SSN5, so its output is scaled to Hs).
SHAPING_FILTER_NUM = (1.782, 0.0, 0.0, 0.0, 0.0)
SHAPING_FILTER_DEN = (1.0, 3.64, 7.774, 9.667, 7.426, 2.97)
#: Peak of eq. 13 on the encounter-frequency axis [rad/s] (MODEL_REFERENCE s5: 1.21 at 1.56).
SHAPING_FILTER_PEAK = 1.56


def shaping_filter_gain(omega_e):
    """|H_w(j omega_e)| of eq. 13 [m sqrt(s/rad), shape only]."""
    s = 1j * np.asarray(omega_e, dtype=float)
    return np.abs(np.polyval(SHAPING_FILTER_NUM, s) / np.polyval(SHAPING_FILTER_DEN, s))


# ---------------------------------------------------------------------------------------
# Realisations


@dataclass(frozen=True)
class WaveComponents:
    """One realisation of a sea as sinusoids on a uniform encounter-frequency grid.

    omega_e [rad/s]: n * d_omega_e, n = 0 .. n_samples // 2; omega [rad/s]: the wave
    frequency of each; k [rad/m]: its wavenumber; amplitude [m]: complex amplitude at
    the c.o.g., so that eta(x, t) = Re sum amplitude e^{i (omega_e t + k x)} (head seas:
    a crest reaches the bow, x > 0, first). n_samples and dt [s] fix the time grid.
    """

    omega_e: np.ndarray
    omega: np.ndarray
    k: np.ndarray
    amplitude: np.ndarray
    n_samples: int
    dt: float
    heading: float

    def series(self, gain=None, x=0.0, t_offset=0.0):
        """Time series Re sum gain(omega_e) amplitude e^{i(omega_e (t + t_offset) + k x cos...)}
        at t = 0, dt, ..., (n_samples - 1) dt.

        gain: complex array over ``omega_e`` (a transfer function's frequency response) or
        None; x [m]: position ahead of the c.o.g.; t_offset [s]: time shift.
        """
        c = self.amplitude.copy()
        if gain is not None:
            c = c * gain
        # Spatial phase: the wave travels along -x (head seas) with projection -cos(beta).
        kx = self.k * x * (-np.cos(self.heading))
        c = c * np.exp(1j * (kx + self.omega_e * t_offset))
        # Re sum c_n e^{i w_n t} on the FFT grid == irfft of (N/2) c (conjugate symmetric).
        spec = c * (self.n_samples / 2.0)
        return np.fft.irfft(spec, n=self.n_samples)

    def significant_height(self):
        """Hs = 4 sqrt(m0) of this realisation [m]."""
        return 4.0 * np.sqrt(0.5 * np.sum(np.abs(self.amplitude) ** 2))


def _grid(n_samples, dt):
    n_samples = int(n_samples)
    if n_samples < 8:
        raise ValueError(f"n_samples must be >= 8, got {n_samples}")
    if not dt > 0:
        raise ValueError(f"dt must be > 0 s, got {dt!r}")
    d_omega = 2 * np.pi / (n_samples * dt)
    omega_e = d_omega * np.arange(n_samples // 2 + 1)
    return omega_e, d_omega


def random_phase_components(spectrum, speed, n_samples, dt, rng, heading=np.pi,
                            band=(0.2, 12.0)):
    """Random-phase synthesis of the encountered sea.

    spectrum: function S(omega) [m^2 s/rad] of the wave frequency; speed [m/s];
    n_samples, dt [s]: the time grid (the record is one period of the grid, so no
    component repeats within it); rng: ``numpy.random.Generator``; band [rad/s]:
    encounter frequencies kept (outside it the seed's force fits are not defined).
    Amplitudes are deterministic, sqrt(2 S_e d_omega_e), phases uniform.
    """
    omega_e, d_omega = _grid(n_samples, dt)
    keep = (omega_e >= band[0]) & (omega_e <= band[1])
    omega = np.zeros_like(omega_e)
    omega[keep] = wave_frequency(omega_e[keep], speed, heading)
    s_e = np.zeros_like(omega_e)
    s_e[keep] = spectrum(omega[keep]) / encounter_jacobian(omega[keep], speed, heading)
    phases = rng.uniform(0.0, 2 * np.pi, size=omega_e.shape)
    amp = np.sqrt(2.0 * s_e * d_omega) * np.exp(1j * phases)
    amp[~keep] = 0.0
    return WaveComponents(omega_e, omega, wavenumber(omega), amp, int(n_samples), float(dt),
                          float(heading))


def shaping_filter_components(hs, speed, n_samples, dt, rng, heading=np.pi,
                              peak_omega_e=SHAPING_FILTER_PEAK, band=(0.2, 12.0)):
    """The paper's method (eq. 13): white noise through the shaping filter, scaled to Hs.

    The filter is printed for SSN5 at 40 kn only; ``peak_omega_e`` [rad/s] other than
    1.56 stretches its frequency axis so that its peak falls there (an approximation the
    caller must flag). The output is scaled so that 4 * std = hs [m].
    """
    from scipy import signal      # here, not at import: scipy.signal takes 0.4-0.8 s to load

    n_samples = int(n_samples)
    scale = peak_omega_e / SHAPING_FILTER_PEAK
    num = np.array(SHAPING_FILTER_NUM) / scale ** np.arange(len(SHAPING_FILTER_NUM) - 1, -1, -1)
    den = np.array(SHAPING_FILTER_DEN) / scale ** np.arange(len(SHAPING_FILTER_DEN) - 1, -1, -1)
    sys = signal.dlti(*signal.cont2discrete((num, den), dt, method="bilinear")[:2], dt=dt)
    warm = int(np.ceil(200.0 / dt))
    noise = rng.standard_normal(n_samples + warm) / np.sqrt(dt)
    _, y = signal.dlsim(sys, noise)
    eta = y[warm:, 0]
    omega_e, _ = _grid(n_samples, dt)
    spec = np.fft.rfft(eta) / (n_samples / 2.0)
    keep = (omega_e >= band[0]) & (omega_e <= band[1])
    spec[~keep] = 0.0
    omega = np.zeros_like(omega_e)
    omega[keep] = wave_frequency(omega_e[keep], speed, heading)
    comps = WaveComponents(omega_e, omega, wavenumber(omega), spec, n_samples, float(dt),
                           float(heading))
    m0 = (comps.significant_height() / 4.0) ** 2
    spec = spec * (hs / 4.0) / np.sqrt(m0)
    return WaveComponents(omega_e, omega, wavenumber(omega), spec, n_samples, float(dt),
                          float(heading))
