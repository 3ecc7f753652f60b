"""Amplitude-frequency curves by stepped sweeps with continuation (MODEL.md §9).

The excitation frequency (the load's ω_f or the inertia's ω_J) is stepped up, then down. Each step
starts from the previous step's full state and load phase, settles, then measures over whole
periods until the once-per-window amplitudes stop changing.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from . import dynamics as dyn
from .integrate import SimulationResult, parameter_vector, simulate
from .jumps import HysteresisBand, Jump, detect_jumps, hysteresis_bands, validate_frequencies
from .periodic import Bifurcation, detect_bifurcations, shoot_periodic_orbit
from .progress import Progress
from .scenario import Scenario

VARIABLES = ("omega_f", "omega_J")
# A jump is at least this fraction of the curve's peak [-]: the detector's own criterion is
# relative to the curve's range, which flags 3 % steps on nearly flat A_θ curves.
JUMP_MIN_FRACTION = 0.1
DIRECTIONS = ("up", "down")
MEASURES = ("A_theta1", "A_theta2", "A_delta", "A_K1")
HARMONICS = ("H1_theta1", "H2_theta1", "H1_theta2", "H2_theta2", "H1_delta", "H2_delta")
UNITS = {
    "A_theta1": "rad",
    "A_theta2": "rad",
    "A_delta": "m",
    "A_K1": "N/m",
    "H1_theta1": "rad",
    "H2_theta1": "rad",
    "H1_theta2": "rad",
    "H2_theta2": "rad",
    "H1_delta": "m",
    "H2_delta": "m",
    "mean_omega1": "rad/s",
    "mean_omega2": "rad/s",
}


@dataclass(frozen=True)
class WindowAmplitudes:
    """Amplitudes measured over one window of whole periods (SI)."""

    values: dict

    def change_from(self, other: WindowAmplitudes | None) -> float:
        """Largest relative change of the half peak-to-peak measures [-]."""
        if other is None:
            return math.inf
        return max(
            abs(self.values[k] - other.values[k]) / max(abs(self.values[k]), 1e-300)
            for k in MEASURES
        )


def _detrended(t, x):
    """x minus its mean-rate line (the chord over the window).

    Over whole periods the chord removes the mean rotation exactly and the half peak-to-peak of
    what is left does not depend on where the window starts. MODEL.md §9 names the least-squares
    line; its slope picks up part of the oscillation and so depends on the window's start phase,
    which would show up and down sweeps (starting at different phases) as false hysteresis.
    """
    slope = (x[-1] - x[0]) / (t[-1] - t[0])
    return x - slope * (t - t[0])


def _harmonic_amplitudes(phase, x):
    """Amplitudes of x at the load phase φ and 2φ by least squares [unit of x]."""
    design = np.column_stack(
        [np.ones_like(phase), np.cos(phase), np.sin(phase), np.cos(2 * phase), np.sin(2 * phase)]
    )
    coef, *_ = np.linalg.lstsq(design, x, rcond=None)
    return math.hypot(coef[1], coef[2]), math.hypot(coef[3], coef[4])


def window_amplitudes(
    result: SimulationResult, load_phase0: float, end: int | None = None
) -> WindowAmplitudes:
    """Amplitude measures of one measurement window (MODEL.md §9).

    A_θi: half peak-to-peak of θi after removing the least-squares line [rad]; A_δ half
    peak-to-peak belt stretch [m]; A_K1 half peak-to-peak tight-side stiffness [N/m] (the paper's
    equivalent stiffness amplitude); H1/H2: harmonic amplitudes at ω_f and 2ω_f. Samples up to
    index ``end`` (inclusive; default all).
    """
    keep = slice(0, None if end is None else end + 1)
    t = result.t[keep]
    th1 = _detrended(t, result.theta1[keep])
    th2 = _detrended(t, result.theta2[keep])
    delta = result.delta[keep]
    phase = load_phase0 + result.scenario.omega_f * (t - t[0])
    h1_1, h2_1 = _harmonic_amplitudes(phase, th1)
    h1_2, h2_2 = _harmonic_amplitudes(phase, th2)
    h1_d, h2_d = _harmonic_amplitudes(phase, delta)
    return WindowAmplitudes(
        {
            "A_theta1": 0.5 * float(np.ptp(th1)),
            "A_theta2": 0.5 * float(np.ptp(th2)),
            "A_delta": 0.5 * float(np.ptp(delta)),
            "A_K1": 0.5 * float(np.ptp(result.K1[keep])),
            "H1_theta1": h1_1,
            "H2_theta1": h2_1,
            "H1_theta2": h1_2,
            "H2_theta2": h2_2,
            "H1_delta": h1_d,
            "H2_delta": h2_d,
            "mean_omega1": float(np.mean(result.omega1[keep])),
            "mean_omega2": float(np.mean(result.omega2[keep])),
        }
    )


@dataclass(frozen=True)
class DirectionCurve:
    """One sweep direction, values on the ascending frequency grid.

    Attributes
    ----------
    direction : {"up", "down"}
    values : dict of ndarray
        ``A_theta1, A_theta2`` [rad], ``A_delta`` [m], ``A_K1`` [N/m], harmonic amplitudes
        ``H1_*, H2_*`` at ω_f and 2ω_f, mean pulley speeds [rad/s].
    converged : ndarray of bool
        The once-per-window amplitudes settled to ``rtol`` before the window cap.
    windows : ndarray of int
        Measurement windows used at each frequency [-].
    jumps : dict of tuple of Jump
        Jumps detected in each measure.
    failed_at : float or None
        Frequency where the run failed (sliding failure or blow-up) [rad/s]; later points NaN.
    stable : ndarray of bool or None
        Floquet stability of the periodic orbit at each point (when computed).
    max_multiplier : ndarray or None
        Largest Floquet multiplier modulus at each point [-].
    bifurcations : tuple of Bifurcation
        Folds / period doublings between neighbouring points (when computed).
    """

    direction: str
    values: dict
    converged: np.ndarray
    windows: np.ndarray
    jumps: dict
    failed_at: float | None = None
    stable: np.ndarray | None = None
    max_multiplier: np.ndarray | None = None
    bifurcations: tuple[Bifurcation, ...] = ()


@dataclass(frozen=True)
class AmplitudeFrequencyCurve:
    """Result of :func:`amplitude_frequency` (SI units; see ``units``)."""

    variable: str
    frequencies: np.ndarray
    fidelity: str
    scenario: Scenario
    curves: dict
    hysteresis: dict = field(default_factory=dict)
    warnings: tuple[str, ...] = ()
    units: dict = field(default_factory=lambda: dict(UNITS))

    @property
    def ok(self) -> bool:
        return all(c.failed_at is None for c in self.curves.values())

    def to_dict(self) -> dict:
        """Plain JSON-able data (lists and floats; NaN kept as None)."""

        def clean(values):
            return [None if not np.isfinite(v) else float(v) for v in values]

        return {
            "variable": self.variable,
            "frequencies": [float(f) for f in self.frequencies],
            "fidelity": self.fidelity,
            "scenario": self.scenario.to_params(),
            "units": self.units,
            "warnings": list(self.warnings),
            "ok": self.ok,
            "curves": {
                d: {
                    "values": {k: clean(v) for k, v in c.values.items()},
                    "converged": [bool(x) for x in c.converged],
                    "windows": [int(x) for x in c.windows],
                    "jumps": {k: [asdict(j) for j in js] for k, js in c.jumps.items()},
                    "failed_at": c.failed_at,
                    "stable": None if c.stable is None else [bool(x) for x in c.stable],
                    "max_multiplier": None if c.max_multiplier is None else clean(c.max_multiplier),
                    "bifurcations": [asdict(b) for b in c.bifurcations],
                }
                for d, c in self.curves.items()
            },
            "hysteresis": {k: [asdict(b) for b in bands] for k, bands in self.hysteresis.items()},
        }


def _inertia_varies(s: Scenario) -> bool:
    return s.crank_inertia is None and s.J_b1 > 0 and s.omega_J > 0


# Where J varies the window spans this many inertia periods estimated from the driven speed at
# its start: enough for the ±2 % speed wobble that J itself causes.
INERTIA_WINDOW_MARGIN = 1.06


def measurement_window(s: Scenario, min_time: float = 0.0, omega2: float | None = None) -> float:
    """Simulated time per measurement window [s].

    Whole load periods, at least ``min_time``; where J varies, a little more than one inertia
    period at the driven speed ``omega2`` [rad/s] (default Ω_ref); the window is then cut to
    exactly one period of J in θ2 (:func:`_inertia_period_end`).
    """
    load_period = 2 * math.pi / s.omega_f
    if _inertia_varies(s):
        speed = s.omega_ref if omega2 is None or omega2 <= 0 else omega2
        inertia_period = 2 * math.pi / (s.k_J * speed)
        return math.ceil(INERTIA_WINDOW_MARGIN * inertia_period / load_period) * load_period
    return math.ceil(min_time / load_period - 1e-9) * load_period


def _inertia_period_end(s: Scenario, r: SimulationResult) -> int | None:
    """Index of the last sample of exactly one period of J_bs(θ2) from the window's start.

    None when the window fell short of a whole period (the driven pulley ran slower than
    estimated): the next window, sized from this one's mean speed, covers it.
    """
    x = s.k_J * r.theta2
    end = int(np.searchsorted(x, x[0] + 2 * math.pi))
    return end if end < x.size else None


def _rebase(s: Scenario, state: np.ndarray) -> tuple[Scenario, np.ndarray]:
    """Move θ2 back to 0, shifting the inertia phase so J_bs(θ2) is unchanged."""
    state = state.copy()
    theta2 = state[dyn.I_THETA2]
    state[dyn.I_THETA2] = 0.0
    phi = math.remainder(s.k_J * theta2 + s.phi_J, 2 * math.pi)
    return s.replace(phi_J=phi), state


@dataclass
class _Stepper:
    """Carries state and load phase from one frequency to the next."""

    fidelity: str
    dt: float | None
    state: np.ndarray | None = None
    phase: float = 0.0
    method: str = "rk4"
    ivp_rtol: float = 1e-8

    def run(
        self, s: Scenario, duration: float, record: bool, align: bool = False
    ) -> SimulationResult:
        """Simulate ``duration`` [s] on from the carried state.

        With ``align`` the run is stretched to end at load phase 0 (mod 2π), so measurement
        windows that follow sample the same load phases in up and down sweeps: a cusp (K1 at
        Fe = 0) sampled at other phases would otherwise read as a false hysteresis.
        """
        load_period = 2 * math.pi / s.omega_f
        dt_max = self.dt if self.dt is not None else min(1e-3, load_period / 80)
        if align:
            end_phase = self.phase + s.omega_f * duration
            duration += ((-end_phase) % (2 * math.pi)) / s.omega_f
            steps = max(1, math.ceil(duration / dt_max))
            dt = duration / steps
        else:
            # a whole number of steps per load period, so windows of whole periods sample alike
            dt = load_period / math.ceil(load_period / dt_max - 1e-9)
            steps = max(1, round(duration / dt))
        r = simulate(
            s,
            steps * dt,
            dt=dt,
            fidelity=self.fidelity,
            state0=self.state,
            load_phase0=self.phase,
            n_out=steps + 1 if record else 2,
            method=self.method,
            rtol=self.ivp_rtol,
            atol=self.ivp_rtol * 1e-3,
        )
        self.state = r.final_state
        self.phase = math.remainder(r.final_load_phase, 2 * math.pi)
        return r


def _at_frequency(base: Scenario, variable: str, value: float, state):
    s = base.replace(**{variable: float(value)})
    if state is not None:
        s, state = _rebase(s, state)
    return s, state


def floquet_at(s: Scenario, state: np.ndarray, fidelity: str):
    """Shoot the periodic orbit through a settled state at load phase 0 (J constant).

    Returns the :class:`bds_model.periodic.PeriodicOrbit`; its multipliers say whether the orbit
    the sweep settled on is stable, and track folds and period doublings along the curve.
    """
    p, *_ = parameter_vector(s, fidelity, 0.0)
    mask = np.array([True, False, True, True])  # θ2 is a phase variable
    return shoot_periodic_orbit(
        dyn.periodic_rhs,
        state[: dyn.I_U],
        2 * math.pi / s.omega_f,
        params=p,
        periodic_mask=mask,
        method="rk4",
        steps_per_period=max(80, math.ceil(2 * math.pi / s.omega_f / 1e-3)),
        tol=1e-9,
    )


def curve_jumps(grid: np.ndarray, y: np.ndarray, sweep: str, min_fraction=JUMP_MIN_FRACTION):
    """Jumps of a swept curve (NaNs skipped) that are also >= min_fraction of its peak."""
    finite = np.isfinite(y)
    if finite.sum() < 3:
        return ()
    floor = min_fraction * float(np.max(np.abs(y[finite])))
    return detect_jumps(grid[finite], y[finite], sweep=sweep, abs_threshold=floor)


def _sweep_direction(
    base,
    variable,
    grid,
    direction,
    stepper,
    settle_time,
    rtol,
    max_windows,
    min_window,
    progress,
    floquet=False,
):
    n = grid.size
    multipliers = []
    order = range(n) if direction == "up" else range(n - 1, -1, -1)
    values = {k: np.full(n, np.nan) for k in UNITS}
    converged = np.zeros(n, bool)
    windows = np.zeros(n, int)
    failed_at = None
    for done, i in enumerate(order):
        progress.step(done, n, f"{direction} sweep: {variable} = {grid[i]:.4g} rad/s")
        s, stepper.state = _at_frequency(base, variable, grid[i], stepper.state)
        first = stepper.state is None
        r = stepper.run(s, settle_time * (4 if first else 1), record=False, align=True)
        window = measurement_window(s, min_window, float(r.omega2[-1]))
        previous = None
        for w in range(1, max_windows + 1):
            if not r.ok:
                break
            phase0 = stepper.phase
            r = stepper.run(s, window, record=True)
            if not r.ok:
                break
            if _inertia_varies(s):
                end = _inertia_period_end(s, r)
                window = measurement_window(s, min_window, float(np.mean(r.omega2)))
                if end is None and w < max_windows:
                    continue  # short of a whole J period: measure the next, resized window
            else:
                end = None
            current = window_amplitudes(r, phase0, end)
            windows[i] = w
            if current.change_from(previous) < rtol:
                converged[i] = True
                break
            previous = current
        if not r.ok:
            failed_at = float(grid[i])
            break
        for k, v in current.values.items():
            values[k][i] = v
        if floquet:
            multipliers.append((i, floquet_at(s, stepper.state, stepper.fidelity).multipliers))
    progress.report(1.0, f"{direction} sweep done")
    jumps = {k: curve_jumps(grid, values[k], direction) for k in MEASURES}
    stable = max_mult = None
    bifurcations = ()
    if floquet and multipliers:
        max_mult = np.full(n, np.nan)
        stable = np.zeros(n, bool)
        for i, mu in multipliers:
            max_mult[i] = np.max(np.abs(mu))
            stable[i] = max_mult[i] < 1.0
        ordered = sorted(multipliers)
        bifurcations = detect_bifurcations(
            [grid[i] for i, _ in ordered], np.array([mu for _, mu in ordered])
        )
    return DirectionCurve(
        direction, values, converged, windows, jumps, failed_at, stable, max_mult, bifurcations
    )


def amplitude_frequency(
    scenario: Scenario,
    frequencies,
    *,
    variable: str = "omega_f",
    directions=DIRECTIONS,
    fidelity: str = "paper",
    dt: float | None = None,
    settle_time: float = 0.5,
    min_window: float = 0.2,
    rtol: float = 1e-6,
    max_windows: int = 8,
    hysteresis_rtol: float = 1e-3,
    floquet: bool = False,
    method: str = "rk4",
    ivp_rtol: float = 1e-8,
    progress=None,
    cancel=None,
) -> AmplitudeFrequencyCurve:
    """Stepped-sine amplitude-frequency curve, swept up and/or down with continuation.

    Parameters
    ----------
    scenario : Scenario
        Drive with a synthetic (Eq. 22) load.
    frequencies : array_like
        Strictly increasing positive excitation frequencies [rad/s].
    variable : {"omega_f", "omega_J"}
        Load frequency (Figs. 9–11) or inertia frequency (Figs. 12–14).
    directions : sequence of {"up", "down"}
        Sweeps to run, in order; each continues from the previous one's end state.
    fidelity : {"paper", "extended"}
    dt : float, optional
        RK4 step [s]; default min(1 ms, T_f/80) at each frequency.
    settle_time : float
        Time simulated after each frequency step before measuring [s] (4x at the first one).
    min_window : float
        Shortest measurement window, rounded up to whole load periods [s].
    rtol : float
        Relative change of the window amplitudes that counts as steady state [-].
    max_windows : int
        Measurement windows per frequency before giving up (flagged as not converged).
    hysteresis_rtol : float
        Relative up/down difference that counts as hysteresis [-].
    floquet : bool
        Also shoot the periodic orbit at every point and report its Floquet stability
        (synthetic load with constant J, no gross slip).
    method : {"rk4", "dop853"}
        Integrator (DOP853 is the accuracy reference and the benchmark's comparison).
    ivp_rtol : float
        DOP853 relative tolerance [-].
    progress : callable(fraction, message), optional
    cancel : callable() -> bool, optional
        Polled between frequency steps; True raises :class:`bds_model.progress.Cancelled`.

    Notes
    -----
    MODEL.md §9. Where J varies (paper form, ω_J > 0) the window is whole load periods spanning
    one inertia period, so the response is only nearly periodic per window; the amplitudes
    then settle to the drift between J and load phases, and ``rtol`` should be looser (1e-3).
    """
    if variable not in VARIABLES:
        raise ValueError(f"variable = {variable!r} is not one of {list(VARIABLES)}")
    if scenario.crank_load is not None:
        raise ValueError(
            "amplitude-frequency sweeps need the synthetic Eq. 22 load; this scenario has a "
            "crank-angle load"
        )
    if variable == "omega_J" and scenario.crank_inertia is not None:
        raise ValueError("an omega_J sweep needs the paper-form inertia, not crank_inertia")
    directions = tuple(directions)
    if not directions or any(d not in DIRECTIONS for d in directions):
        raise ValueError(f"directions = {directions!r} must be a non-empty list of 'up'/'down'")
    grid = validate_frequencies(frequencies, name="frequencies")
    if grid.size > 1000:
        raise ValueError(f"{grid.size} frequencies requested; at most 1000 per curve")
    if floquet and (_inertia_varies(scenario) or variable == "omega_J"):
        raise ValueError(
            "floquet=True needs a time-periodic system: constant J (J_b1 = 0) and an omega_f sweep"
        )
    stepper = _Stepper(fidelity, dt, method=method, ivp_rtol=ivp_rtol)
    tracker = Progress(progress, cancel)
    curves = {}
    for k, direction in enumerate(directions):
        part = tracker.part(k / len(directions), 1 / len(directions))
        curves[direction] = _sweep_direction(
            scenario,
            variable,
            grid,
            direction,
            stepper,
            settle_time,
            rtol,
            max_windows,
            min_window,
            part,
            floquet,
        )
    return _finish(scenario, variable, grid, fidelity, curves, hysteresis_rtol)


def _finish(scenario, variable, grid, fidelity, curves, hysteresis_rtol):
    warnings = []
    for c in curves.values():
        if c.failed_at is not None:
            warnings.append(
                f"{c.direction} sweep stopped at {variable} = {c.failed_at:g} rad/s: sliding "
                "failure or numerical blow-up; later points are missing"
            )
        unconverged = grid[~c.converged & np.isfinite(c.values["A_theta2"])]
        if unconverged.size:
            warnings.append(
                f"{c.direction} sweep: steady state not reached within the window cap at "
                f"{unconverged.size} frequencies (first {unconverged[0]:g} rad/s)"
            )
    bands: dict[str, tuple[HysteresisBand, ...]] = {}
    if "up" in curves and "down" in curves:
        for k in MEASURES:
            up, down = curves["up"].values[k], curves["down"].values[k]
            both = np.isfinite(up) & np.isfinite(down)
            bands[k] = (
                hysteresis_bands(grid[both], up[both], down[both], rtol=hysteresis_rtol)
                if both.any()
                else ()
            )
    return AmplitudeFrequencyCurve(
        variable, grid, fidelity, scenario, curves, bands, tuple(warnings)
    )


def jumps_summary(curve: AmplitudeFrequencyCurve) -> list[Jump]:
    """All jumps of all measures and directions, flattened."""
    return [j for c in curve.curves.values() for js in c.jumps.values() for j in js]
