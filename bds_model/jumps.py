"""Jumps and hysteresis bands of amplitude-frequency curves, and frequency-list validation.

A sweep steps the excitation frequency up, then down, carrying the state (MODEL.md §9). A
*jump* is a step between neighbouring samples that the curve cannot explain by its own slope;
a *hysteresis band* is a frequency range where the up and down sweeps settle on different orbits.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .validation import check_range

SWEEPS = ("up", "down")


def validate_frequencies(freqs, name: str = "frequencies", unit: str = "rad/s") -> np.ndarray:
    """Return ``freqs`` as a float array, or raise ``ValueError`` naming the problem.

    Parameters
    ----------
    freqs : array_like
        Excitation frequencies: non-empty, finite, > 0, strictly increasing [rad/s].
    name : str
        Field name used in error messages.
    unit : str
        Unit used in error messages.

    Returns
    -------
    numpy.ndarray
        One-dimensional float copy of ``freqs`` [rad/s].
    """
    try:
        values = np.array(freqs, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a list of numbers [{unit}], got {freqs!r}") from None
    if values.ndim != 1:
        raise ValueError(f"{name} must be a flat list of numbers, got shape {values.shape}")
    if values.size == 0:
        raise ValueError(f"{name} is empty: give at least one frequency [{unit}]")
    for i, value in enumerate(values):
        if not np.isfinite(value):
            raise ValueError(f"{name}[{i}] = {value} is not a finite number [{unit}]")
        if value <= 0.0:
            raise ValueError(f"{name}[{i}] = {value:g} {unit} must be > 0")
    steps = np.diff(values)
    if np.any(steps <= 0.0):
        i = int(np.flatnonzero(steps <= 0.0)[0]) + 1
        raise ValueError(
            f"{name} must be strictly increasing: {name}[{i}] = {values[i]:g} {unit} is not above "
            f"{name}[{i - 1}] = {values[i - 1]:g} {unit}"
        )
    return values


def _curve(freqs, values, name: str) -> tuple[np.ndarray, np.ndarray]:
    f = validate_frequencies(freqs)
    a = np.asarray(values, dtype=float)
    if a.shape != f.shape:
        raise ValueError(f"{name} must have one value per frequency ({f.size}), got {a.shape}")
    if not np.all(np.isfinite(a)):
        i = int(np.flatnonzero(~np.isfinite(a))[0])
        raise ValueError(f"{name}[{i}] = {a[i]} is not a finite number")
    return f, a


@dataclass(frozen=True)
class Jump:
    """A discontinuity of a swept amplitude curve, oriented in sweep order.

    Attributes
    ----------
    frequency_from, frequency_to : float
        Frequencies of the two samples bracketing the jump, in sweep order [rad/s].
    amplitude_from, amplitude_to : float
        Amplitudes at those samples [amplitude unit].
    direction : str
        ``"up"`` when the amplitude rises across the jump (in sweep order), else ``"down"``.
    """

    frequency_from: float
    frequency_to: float
    amplitude_from: float
    amplitude_to: float
    direction: str

    @property
    def frequency_low(self) -> float:
        """Lower end of the bracketing interval [rad/s]."""
        return min(self.frequency_from, self.frequency_to)

    @property
    def frequency_high(self) -> float:
        """Upper end of the bracketing interval [rad/s]."""
        return max(self.frequency_from, self.frequency_to)


def _neighbour_steps(steps: np.ndarray) -> np.ndarray:
    """Largest |step| adjacent to each step (0 where there is none)."""
    size = np.abs(steps)
    left = np.concatenate([[0.0], size[:-1]])
    right = np.concatenate([size[1:], [0.0]])
    return np.maximum(left, right)


def detect_jumps(
    freqs,
    amplitude,
    *,
    rel_threshold: float = 0.1,
    abs_threshold: float = 0.0,
    neighbour_ratio: float = 3.0,
    sweep: str = "up",
) -> tuple[Jump, ...]:
    """Steps of an amplitude curve that are jumps, not steep continuous flanks.

    Parameters
    ----------
    freqs : array_like, shape (N,)
        Strictly increasing frequencies [rad/s] (a down sweep is given on the same ascending
        grid).
    amplitude : array_like, shape (N,)
        Amplitude at each frequency [amplitude unit].
    rel_threshold : float
        A jump is at least this fraction of the curve's range max − min [-].
    abs_threshold : float
        A jump is larger than this [amplitude unit] (guards a flat curve whose range is noise).
    neighbour_ratio : float
        A jump is at least this many times larger than each adjacent step [-].
    sweep : {"up", "down"}
        Sweep direction: orients ``frequency_from``/``frequency_to`` and ``direction``.

    Returns
    -------
    tuple of Jump
        In sweep order.

    Notes
    -----
    Rule: step d_i = a_{i+1} − a_i is a jump when |d_i| >= rel_threshold·(max a − min a),
    |d_i| > abs_threshold and |d_i| >= neighbour_ratio·max(|d_{i−1}|, |d_{i+1}|).
    Why the neighbours and not a global typical step: on a sharp linear resonance sampled with a
    few points per half-power width, the flank steps are far above the median step of the curve,
    yet each is comparable to the steps next to it (a continuous curve changes slope gradually,
    and a coarsely sampled peak top has a large rise followed by a large fall). A jump to another
    orbit is one isolated step that both neighbours miss by far. The range criterion ignores
    ripples of a nearly flat curve. Assumes a roughly uniform frequency grid; a single-sample
    spike (two opposite adjacent jumps) is treated as a peak, not as jumps.
    """
    if sweep not in SWEEPS:
        raise ValueError(f"sweep = {sweep!r} is not one of {SWEEPS}")
    check_range("rel_threshold", rel_threshold, 0.0, 1.0, low_inclusive=True)
    check_range("abs_threshold", abs_threshold, 0.0, None, low_inclusive=True)
    check_range("neighbour_ratio", neighbour_ratio, 1.0, None, low_inclusive=True)
    f, a = _curve(freqs, amplitude, "amplitude")
    if f.size < 2:
        return ()
    steps = np.diff(a)
    size = np.abs(steps)
    is_jump = (
        (size >= rel_threshold * (a.max() - a.min()))
        & (size > abs_threshold)
        & (size >= neighbour_ratio * _neighbour_steps(steps))
        & (size > 0.0)
    )
    jumps = []
    for i in np.flatnonzero(is_jump):
        lo, hi = (i, i + 1) if sweep == "up" else (i + 1, i)
        rises = a[hi] > a[lo]
        jumps.append(
            Jump(float(f[lo]), float(f[hi]), float(a[lo]), float(a[hi]), "up" if rises else "down")
        )
    return tuple(jumps) if sweep == "up" else tuple(reversed(jumps))


@dataclass(frozen=True)
class HysteresisBand:
    """A run of frequencies where the up and down sweeps disagree.

    Attributes
    ----------
    frequency_low, frequency_high : float
        First and last disagreeing sample [rad/s]; the band edges lie within one grid step
        outside them.
    max_difference : float
        Largest |up − down| in the band [amplitude unit].
    n_points : int
        Disagreeing samples in the band [-].
    """

    frequency_low: float
    frequency_high: float
    max_difference: float
    n_points: int


def hysteresis_bands(
    freqs, up, down, *, rtol: float = 1e-3, atol: float = 0.0
) -> tuple[HysteresisBand, ...]:
    """Frequency bands where up- and down-sweep amplitudes differ.

    Parameters
    ----------
    freqs : array_like, shape (N,)
        Strictly increasing frequencies [rad/s].
    up, down : array_like, shape (N,)
        Amplitudes of the up and down sweep on that grid [amplitude unit].
    rtol : float
        Relative tolerance on max(|up|, |down|) at each frequency [-].
    atol : float
        Absolute tolerance [amplitude unit].

    Returns
    -------
    tuple of HysteresisBand
        Ascending in frequency; empty when the sweeps agree everywhere.

    Notes
    -----
    Sample i disagrees when |up_i − down_i| > atol + rtol·max(|up_i|, |down_i|); contiguous
    disagreeing samples form one band.
    """
    check_range("rtol", rtol, 0.0, None, low_inclusive=True)
    check_range("atol", atol, 0.0, None, low_inclusive=True)
    f, a_up = _curve(freqs, up, "up")
    _, a_down = _curve(f, down, "down")
    difference = np.abs(a_up - a_down)
    disagree = difference > atol + rtol * np.maximum(np.abs(a_up), np.abs(a_down))
    edges = np.diff(np.concatenate([[0], disagree.astype(int), [0]]))
    starts, stops = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    return tuple(
        HysteresisBand(float(f[s]), float(f[e - 1]), float(difference[s:e].max()), int(e - s))
        for s, e in zip(starts, stops, strict=True)
    )
