"""Speed of the compiled model against scipy at equal accuracy (not a test).

    .venv/bin/python bench/bench_model.py [--quick]

Reports, for the `sec323` case: RK4 steps per second of the compiled kernel (per core, CPU
time), the time to simulate 60 s of physical time, scipy solve_ivp (DOP853, LSODA) tuned to the
accuracy RK4 reaches at the default step, shooting/Floquet at one frequency vs settling, and a
full recommendation (25 preloads, sec41). The amplitude-frequency curves: bench_sweep.py.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from bds_model import amplitude_frequency, presets, recommend_centre_distance, simulate
from bds_model import dynamics as dyn
from bds_model.integrate import operating_point, parameter_vector
from bds_model.sweep import floquet_at


def best_cpu_time(run, repeats=5):
    """Smallest CPU time of ``repeats`` calls [s] (robust against other load on the machine)."""
    best = math.inf
    for _ in range(repeats):
        start = time.process_time()
        run()
        best = min(best, time.process_time() - start)
    return best


def wall_time(run):
    start = time.perf_counter()
    out = run()
    return time.perf_counter() - start, out


def kernel_steps_per_second(fidelity, n=1_000_000):
    s = presets.load("sec323")
    p, load_table, j_table = parameter_vector(s, fidelity)
    y0 = operating_point(s, fidelity)
    stride = 1000
    out = np.empty((n // stride + 2, dyn.N_STATE))
    diag = np.empty((out.shape[0], dyn.N_DIAG))
    dyn.rk4_integrate(y0, 0.0, 1e-3, 10, 1, p, load_table, j_table, out, diag)  # compile/load
    cpu = best_cpu_time(lambda: dyn.rk4_integrate(y0, 0.0, 1e-4, n, stride, p, load_table, j_table,
                                                    out, diag))  # fmt: skip
    return n / cpu


def final_state(r):
    return np.array([r.delta[-1] / 1e-4, r.theta2[-1], r.omega1[-1], r.omega2[-1]])


def matched_tolerance(s, method, target_error, t_end):
    """Loosest rtol (decades and halves) whose error over t_end is at most target_error."""
    reference = final_state(simulate(s, t_end, method="dop853", rtol=1e-12, atol=1e-13, n_out=2))
    for rtol in (1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 3e-7, 1e-7, 3e-8, 1e-8, 3e-9, 1e-9, 3e-10, 1e-10):
        r = simulate(s, t_end, method=method, rtol=rtol, atol=rtol * 1e-3, n_out=2)
        error = np.max(np.abs(final_state(r) - reference))
        if error <= target_error:
            return rtol, error
    return 1e-10, error


def section_simulation(t_end):
    s = presets.load("sec323")
    print("\n## Single simulation, sec323 (paper fidelity)")
    for fidelity in ("paper", "extended"):
        print(f"compiled RK4 kernel, {fidelity}: {kernel_steps_per_second(fidelity) / 1e6:.2f} M "
              "steps/s per core (CPU time, best of 5)")  # fmt: skip
    simulate(s, 0.1)
    rk4_time, _ = wall_time(lambda: simulate(s, t_end, n_out=2001))
    check = 5.0
    reference = final_state(simulate(s, check, method="dop853", rtol=1e-12, atol=1e-13, n_out=2))
    rk4_error = np.max(np.abs(final_state(simulate(s, check, n_out=2)) - reference))
    print(f"RK4 (dt = 1 ms): {t_end:g} s simulated in {rk4_time:.3f} s wall; error after "
          f"{check:g} s vs DOP853 at rtol 1e-12: {rk4_error:.2e}")  # fmt: skip
    rows = [("rk4 (compiled)", "dt 1 ms", rk4_time, rk4_error)]
    for method in ("dop853", "lsoda"):
        rtol, error = matched_tolerance(s, method, rk4_error, check)
        elapsed, _ = wall_time(
            lambda m=method, r=rtol: simulate(s, t_end, method=m, rtol=r, atol=r * 1e-3, n_out=2001)
        )
        rows.append((f"scipy {method}", f"rtol {rtol:g}", elapsed, error))
    print(f"\n| method | setting | {t_end:g} s simulated [s] | error after {check:g} s | ratio |")
    print("|---|---|---|---|---|")
    for name, setting, elapsed, error in rows:
        print(f"| {name} | {setting} | {elapsed:.3f} | {error:.1e} | {elapsed / rk4_time:.0f}x |")


def section_periodic_orbit():
    """Shooting/Floquet at one frequency against settling by the sweep (J constant)."""
    print("\n## One frequency, sec323 with J constant: shooting vs settling")
    sj = presets.load("sec323", J_b1=0.0)
    s160 = sj.replace(omega_f=160.0)
    state = operating_point(s160)
    floquet_at(s160, state, "paper")
    shoot, orbit = wall_time(lambda: floquet_at(s160, state, "paper"))
    amplitude_frequency(s160, [160.0], directions=("up",))
    brute, _ = wall_time(lambda: amplitude_frequency(s160, [160.0], directions=("up",)))
    print(
        f"from the quasi-static state: shooting {shoot * 1e3:.1f} ms "
        f"({orbit.iterations} Newton steps, |μ|max {np.max(np.abs(orbit.multipliers)):.3f}) "
        f"vs settling by the sweep driver {brute * 1e3:.1f} ms (curves: bench_sweep.py)"
    )


def section_recommendation():
    print("\n## Recommendation, sec41, 25 preloads + refinement")
    s = presets.load("sec41")
    recommend_centre_distance(s, preloads=[500.0])
    elapsed, r = wall_time(lambda: recommend_centre_distance(s))
    print(
        f"{elapsed:.2f} s wall; F0* = {r.preload:.0f} N, a* = {r.centre_distance * 1e3:.1f} mm, "
        f"move {r.move * 1e3:.1f} mm, saving {r.yearly_energy_saving:.0f} kWh/year"
    )


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="smaller sizes")
    args = parser.parse_args()
    print("# bds_model benchmark")
    section_simulation(10.0 if args.quick else 60.0)
    section_periodic_orbit()
    section_recommendation()


if __name__ == "__main__":
    main()
