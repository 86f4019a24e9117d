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
# Encounter transform (eqs 3-7), following and quartering seas included
#
# omega_e = omega - a omega^2, a = U cos(beta) / g. For a <= 0 (headings 90-270 deg: beam,
# bow and head seas) the map is one-to-one and increasing. For a > 0 (following and
# quartering seas) omega_e rises from 0 to its largest value 1/(4a) at omega = 1/(2a)
# (where d omega_e / d omega = 0: S / |d omega_e / d omega| has an integrable singularity),
# falls back to 0 at omega = 1/a and goes negative beyond: those waves overtake the ship
# and are met from the other side, at |omega_e| with their phase's sign reversed
# (Re A e^{i omega_e t} = Re conj(A) e^{i |omega_e| t}). Up to three wave frequencies
# ("branches") are met at one |omega_e| <= 1/(4a), one above it; the encountered spectrum
# folds their energies together, each branch keeping S d omega = S_e d omega_e
# (MODEL_REFERENCE s2; Price & Bishop, *Probabilistic Theory of Ship Dynamics*, 1974, on
# the encountered spectrum in following seas).

#: |U cos(beta) / g| [s] below which the transform is taken as the identity (beam seas:
#: cos 90 deg is 6e-17 in floating point).
BEAM_TOLERANCE = 1e-12


def _doppler(speed, heading):
    """a = U cos(beta) / g [s]: omega_e = omega - a omega^2 (0 within BEAM_TOLERANCE)."""
    a = speed * np.cos(heading) / G
    return np.where(np.abs(a) < BEAM_TOLERANCE, 0.0, a)


def encounter_frequency(omega, speed, heading=np.pi):
    """omega_e = omega - omega^2 U cos(beta) / g [rad/s]; speed U [m/s], heading beta [rad]
    (pi = head seas, 0 following; beam seas within ``BEAM_TOLERANCE`` give omega_e = omega).
    Negative where a following wave overtakes the ship. Seed 000 eqs 3-6."""
    omega = np.asarray(omega, dtype=float)
    c = np.cos(heading)
    if np.all(np.abs(speed * c / G) < BEAM_TOLERANCE):
        return omega - omega**2 * 0.0
    return omega - omega**2 * speed * c / G


def is_one_to_one(speed, heading):
    """True where omega -> omega_e is one-to-one (U cos(beta) <= 0: headings 90-270 deg,
    or zero speed); False in following and quartering seas at speed."""
    return bool(_doppler(speed, heading) <= 0.0)


def wave_frequency(omega_e, speed, heading=np.pi):
    """Inverse of :func:`encounter_frequency` where it is one-to-one (headings 90-270 deg):
    omega = g (sqrt(1 + 4 a omega_e) - 1) / (2 a), a = -U cos(beta). In following and
    quartering seas one omega_e is met by up to three wave frequencies: use
    :func:`encounter_branches`."""
    omega_e = np.asarray(omega_e, dtype=float)
    a = -speed * np.cos(heading) / G
    if abs(a) < BEAM_TOLERANCE:
        return omega_e.copy()
    if a < 0:
        raise ValueError("wave_frequency: in following and quartering seas (headings below 90 "
                         "or above 270 deg) omega_e is met by up to three wave frequencies; "
                         "use waves.encounter_branches")
    return (np.sqrt(1.0 + 4.0 * a * omega_e) - 1.0) / (2.0 * a)


def encounter_jacobian(omega, speed, heading=np.pi):
    """|d omega_e / d omega| = |1 - 2 omega U cos(beta) / g| (1 in beam seas, within
    ``BEAM_TOLERANCE``)."""
    c = np.cos(heading)
    c = np.where(np.abs(speed * c / G) < BEAM_TOLERANCE, 0.0, c)
    return np.abs(1.0 - 2.0 * np.asarray(omega) * speed * c / G)


#: Gauss-Legendre points per wave-frequency interval of an encounter cell.
_GAUSS_POINTS = 8


def _branch_intervals(lo, hi, a):
    """Wave-frequency intervals [3, n] (start, end) [rad/s] met at |omega_e| in [lo, hi]
    (lo >= 0), a = U cos(beta) / g > 0, on the three branches (rising to omega = 1/(2a);
    falling to 1/a; overtaking, omega_e < 0); empty intervals have start == end."""
    top = 1.0 / (4.0 * a)                     # the largest positive omega_e
    # sqrt(1 - 4 a w), exactly 0 from the turning point on (1 - 4 a top rounds to +-1e-16,
    # whose root would open a gap of 1e-8 / a rad/s between the two branches)
    r_lo = np.where(lo >= top, 0.0, np.sqrt(np.maximum(0.0, 1.0 - 4.0 * a * lo)))
    r_hi = np.where(hi >= top, 0.0, np.sqrt(np.maximum(0.0, 1.0 - 4.0 * a * hi)))
    start = np.stack([(1.0 - r_lo) / (2 * a), (1.0 + r_hi) / (2 * a),
                      (1.0 + np.sqrt(1.0 + 4.0 * a * lo)) / (2 * a)])
    end = np.stack([(1.0 - r_hi) / (2 * a), (1.0 + r_lo) / (2 * a),
                    (1.0 + np.sqrt(1.0 + 4.0 * a * hi)) / (2 * a)])
    return start, end


def _interval_energy(spectrum, start, end):
    """int S(omega) d omega [m^2] over each interval (Gauss-Legendre, ``_GAUSS_POINTS``)."""
    x, wq = np.polynomial.legendre.leggauss(_GAUSS_POINTS)
    half, mid = 0.5 * (end - start), 0.5 * (end + start)
    pts = mid[..., None] + half[..., None] * x
    vals = np.asarray(spectrum(pts.ravel()), dtype=float).reshape(pts.shape)
    return half * (vals @ wq)


@dataclass(frozen=True)
class EncounterBranches:
    """The sea on the encounter axis, per branch of the transform, over encounter cells.

    ``omega_e`` [n] (rad/s, >= 0): the cell centres; ``omega`` [n_branch, n] (rad/s): the
    wave frequency of each branch met there (0 where the branch does not reach the cell);
    ``sign`` [n_branch]: +1 where the wave is met from ahead (omega_e > 0), -1 where it
    overtakes the ship (met at |omega_e| with its phase reversed); ``density`` [n_branch, n]
    (m^2 s/rad): each branch's share of the encountered spectrum, its cell's energy over
    the cell's width (finite everywhere, and summing to the energy exactly).
    """

    omega_e: np.ndarray
    omega: np.ndarray
    sign: np.ndarray
    density: np.ndarray

    @property
    def spectrum(self):
        """S_e [n] (m^2 s/rad): the branches folded together."""
        return self.density.sum(axis=0)


def _cell_edges(omega_e):
    omega_e = np.asarray(omega_e, dtype=float)
    if omega_e.ndim != 1 or omega_e.size < 2 or np.any(np.diff(omega_e) <= 0) \
            or omega_e[0] < 0 or not np.all(np.isfinite(omega_e)):
        raise ValueError("omega_e: in following seas the encountered spectrum is a cell "
                         "average; give an increasing grid of >= 2 finite |omega_e| >= 0 rad/s")
    mid = 0.5 * (omega_e[1:] + omega_e[:-1])
    lo = np.concatenate([[max(0.0, omega_e[0] - (mid[0] - omega_e[0]))], mid])
    hi = np.concatenate([mid, [omega_e[-1] + (omega_e[-1] - mid[-1])]])
    return lo, hi


def encounter_branches(omega_e, spectrum, speed, heading=np.pi, edges=None):
    """The sea ``spectrum`` (a function of wave frequency [rad/s] -> m^2 s/rad) met at the
    encounter-frequency grid ``omega_e`` [rad/s, increasing, >= 0] at ``speed`` [m/s] and
    ``heading`` [rad], as :class:`EncounterBranches`.

    One-to-one headings (:func:`is_one_to_one`) give one branch with the point values
    S(omega) / |d omega_e / d omega| (eqs 3-7). Following and quartering seas give three,
    each cell's density its exact energy (the wave frequencies that map into the cell,
    integrated by Gauss-Legendre) over its width: cells end halfway to the neighbours
    (``edges``: their (lo, hi) [n] arrays instead), so the densities stay finite where
    d omega_e / d omega = 0 and sum to the energy mapped into the grid's span. Each
    branch's ``omega`` is its wave frequency at the cell centre (at the turning point
    omega = g / (2 U cos beta) for the cell that holds it)."""
    omega_e = np.asarray(omega_e, dtype=float)
    if is_one_to_one(speed, heading):
        omega = wave_frequency(omega_e, speed, heading)
        dens = spectrum(omega) / encounter_jacobian(omega, speed, heading)
        return EncounterBranches(omega_e, omega[None, :], np.array([1.0]),
                                 np.asarray(dens, dtype=float)[None, :])
    a = float(_doppler(speed, heading))
    lo, hi = _cell_edges(omega_e) if edges is None else (np.asarray(edges[0], float),
                                                          np.asarray(edges[1], float))
    start, end = _branch_intervals(lo, hi, a)
    energy = _interval_energy(spectrum, start, end)
    reach = end > start
    top = 1.0 / (4.0 * a)
    wc = np.minimum(omega_e, top)
    r = np.where(wc >= top, 0.0, np.sqrt(np.maximum(0.0, 1.0 - 4.0 * a * wc)))
    omega = np.stack([(1.0 - r) / (2 * a), (1.0 + r) / (2 * a),
                      (1.0 + np.sqrt(1.0 + 4.0 * a * omega_e)) / (2 * a)])
    omega = np.where(reach, omega, 0.0)
    dens = np.where(reach, energy, 0.0) / (hi - lo)
    return EncounterBranches(omega_e, omega, np.array([1.0, 1.0, -1.0]), dens)


def encountered_spectrum(omega_e, spectrum, speed, heading=np.pi):
    """S_e(omega_e) [m^2 s/rad], energy kept: S(omega) / |1 - 2 omega U cos(beta)/g| where
    the transform is one-to-one (headings 90-270 deg; any omega_e array); in following and
    quartering seas the up to three branches folded together, as cell averages over the
    increasing grid ``omega_e`` [rad/s, >= 0] (finite where d omega_e / d omega = 0;
    :func:`encounter_branches`).

    ``spectrum``: a function of wave frequency omega [rad/s]."""
    if is_one_to_one(speed, heading):
        omega = wave_frequency(omega_e, speed, heading)
        return spectrum(omega) / encounter_jacobian(omega, speed, heading)
    return encounter_branches(omega_e, spectrum, speed, heading).spectrum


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


#: Why eq. 13 cannot make a following or quartering sea.
SHAPING_FILTER_FOLLOWING = (
    "method 'shaping_filter' (eq. 13) is a head-seas encounter spectrum with one wave per "
    "encounter frequency; headings below 90 or above 270 deg at speed (following and "
    "quartering seas) need method 'spectrum'")


def shaping_filter_gain(omega_e):
    """|H_w(j omega_e)| of eq. 13 [m sqrt(s/rad), shape only]."""
    s = 1j * np.asarray(omega_e, dtype=float)
    return np.abs(np.polyval(SHAPING_FILTER_NUM, s) / np.polyval(SHAPING_FILTER_DEN, s))


# ---------------------------------------------------------------------------------------
# Realisations


@dataclass(frozen=True)
class WaveComponents:
    """One realisation of a sea as sinusoids on a uniform encounter-frequency grid.

    The grid is n * d_omega_e, n = 0 .. n_samples // 2 [rad/s]. Per component:
    omega_e [rad/s], its signed encounter frequency; omega [rad/s], its wave frequency;
    k [rad/m], its wavenumber; amplitude [m], its complex amplitude at the c.o.g., so that
    eta(x, t) = Re sum amplitude e^{i (omega_e t - k x cos(beta))} (head seas: a crest
    reaches the bow, x > 0, first). n_samples and dt [s] fix the time grid.

    ``n_lead`` steps come before t = 0: the series start at t = -n_lead dt and are
    n_lead + n_samples long, the first n_lead the periodic continuation of the grid's
    period (a simulation whose scored record is that period: its transient is the end
    of the record's sea, so the record holds every component over whole periods).

    ``bin`` None: the components are the grid itself (component n at n d_omega_e, as
    where the encounter transform is one-to-one). Otherwise (following and quartering
    seas) ``bin`` [n_components] is each component's grid index: up to three wave
    frequencies share one |omega_e|, and a component with omega_e < 0 (a wave that
    overtakes the ship) is evaluated at |omega_e| as the conjugate of its term.
    """

    omega_e: np.ndarray
    omega: np.ndarray
    k: np.ndarray
    amplitude: np.ndarray
    n_samples: int
    dt: float
    heading: float
    bin: np.ndarray | None = None
    n_lead: int = 0

    def series(self, gain=None, x=0.0, t_offset=0.0):
        """Time series Re sum gain amplitude e^{i(omega_e (t + t_offset) - k x cos(beta))}
        at t = -n_lead dt, ..., (n_samples - 1) dt (n_lead + n_samples values).

        gain: complex array over the components (a transfer function's response at each
        component's signed encounter frequency and wave frequency, so that
        gain(-omega_e) = conj(gain(omega_e)) for a real system) or None; x [m]: position
        ahead of the c.o.g.; t_offset [s]: time shift.
        """
        c = self.amplitude.copy()
        if gain is not None:
            c = c * gain
        # Spatial phase: the wave travels along -x (head seas) with projection -cos(beta).
        kx = self.k * x * (-np.cos(self.heading))
        c = c * np.exp(1j * (kx + self.omega_e * t_offset))
        if self.bin is not None:
            # Re c e^{i omega_e t} = Re conj(c) e^{i |omega_e| t}; the branches met at one
            # |omega_e| add in its bin.
            c = np.where(self.omega_e < 0, np.conj(c), c)
            folded = np.zeros(self.n_samples // 2 + 1, dtype=complex)
            np.add.at(folded, self.bin, c)
            c = folded
        # Re sum c_n e^{i w_n t} on the FFT grid == irfft of (N/2) c (conjugate symmetric).
        spec = c * (self.n_samples / 2.0)
        one_period = np.fft.irfft(spec, n=self.n_samples)
        if not self.n_lead:
            return one_period
        return one_period[(np.arange(self.n_lead + self.n_samples) - self.n_lead) % self.n_samples]

    def significant_height(self):
        """Hs = 4 sqrt(m0) of the spectrum the components stand for [m] (their expected
        variance, sum |amplitude|^2 / 2; a record's own variance where branches share
        a bin differs from it by its sampling error)."""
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


#: Encounter frequencies |omega_e| a synthesised sea keeps by default [rad/s]: the range
#: in which the seed's waves-to-forces fits are used.
SYNTHESIS_BAND = (0.2, 12.0)


def spectrum_variance(spectrum, omega_max=100.0):
    """m0 = int_0^omega_max S(omega) d omega [m^2] of a spectrum function [rad/s ->
    m^2 s/rad] (Gauss-Legendre on 2000 log-spaced intervals from 1e-3 rad/s)."""
    edges = np.geomspace(1e-3, omega_max, 2001)
    return float(np.sum(_interval_energy(spectrum, edges[:-1], edges[1:])))


def random_phase_components(spectrum, speed, n_samples, dt, rng, heading=np.pi,
                            band=SYNTHESIS_BAND):
    """Random-phase synthesis of the encountered sea.

    spectrum: function S(omega) [m^2 s/rad] of the wave frequency; speed [m/s];
    n_samples, dt [s]: the time grid (the record is one period of the grid, so no
    component repeats within it); rng: ``numpy.random.Generator``; band [rad/s]:
    encounter frequencies |omega_e| kept (outside it the seed's force fits are not
    defined). Amplitudes are deterministic, sqrt(2 S_e d omega_e), phases uniform.

    In following and quartering seas (:func:`is_one_to_one` False) every grid cell of
    |omega_e| gets one component per branch of the transform that reaches it, amplitude
    sqrt(2 E) with E the branch's energy in the cell (:func:`encounter_branches`), each
    with its own phase; the zero-frequency cell (a wave riding with the ship) is left out.
    """
    omega_e, d_omega = _grid(n_samples, dt)
    if not is_one_to_one(speed, heading):
        return _branched_components(spectrum, speed, n_samples, dt, rng, heading, band,
                                    omega_e, d_omega)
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


def _branched_components(spectrum, speed, n_samples, dt, rng, heading, band, grid, d_omega):
    """:func:`random_phase_components` where up to three wave frequencies share a bin."""
    idx = np.flatnonzero((grid >= band[0]) & (grid <= band[1]) & (grid > 0))
    if idx.size == 0:
        raise ValueError(f"band: no encounter frequency of the grid within {band} rad/s")
    w = grid[idx]
    br = encounter_branches(w, spectrum, speed, heading,
                            edges=(w - 0.5 * d_omega, w + 0.5 * d_omega))
    energy = br.density * d_omega                              # [3, n] m^2
    j, n = np.nonzero(energy > 0)
    order = np.lexsort((j, n))                                 # by bin, then branch
    j, n = j[order], n[order]
    omega = br.omega[j, n]
    phases = rng.uniform(0.0, 2 * np.pi, size=omega.shape)
    amp = np.sqrt(2.0 * energy[j, n]) * np.exp(1j * phases)
    return WaveComponents(br.sign[j] * w[n], omega, wavenumber(omega), amp, int(n_samples),
                          float(dt), float(heading), bin=idx[n])


def shaping_filter_components(hs, speed, n_samples, dt, rng, heading=np.pi,
                              peak_omega_e=SHAPING_FILTER_PEAK, band=(0.2, 12.0)):
    """The paper's method (eq. 13): white noise through the shaping filter, scaled to Hs.

    The filter is printed for SSN5 at 40 kn only; ``peak_omega_e`` [rad/s] other than
    1.56 stretches its frequency axis so that its peak falls there (an approximation the
    caller must flag). The output is scaled so that 4 * std = hs [m].
    """
    from scipy import signal      # here, not at import: scipy.signal takes 0.4-0.8 s to load

    if not is_one_to_one(speed, heading):
        raise ValueError(SHAPING_FILTER_FOLLOWING)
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
