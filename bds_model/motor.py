"""Induction motor torque by the Kloss formula (Eq. 14)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .validation import check_positive, check_range


@dataclass(frozen=True)
class KlossConstants:
    """Constants of the Kloss curve.

    Attributes
    ----------
    omega0 : float
        Synchronous speed [rad/s].
    slip_rated : float
        Rated slip S_H [-].
    slip_max : float
        Critical (pull-out) slip S_m [-].
    torque_rated : float
        Rated torque M_H [N·m].
    lambda_k : float
        Pull-out to rated torque ratio [-].
    """

    omega0: float
    slip_rated: float
    slip_max: float
    torque_rated: float
    lambda_k: float

    @property
    def torque_max(self) -> float:
        """Pull-out torque λk M_H [N·m]."""
        return self.lambda_k * self.torque_rated


def kloss_constants(P_H: float, n0: float, nH: float, lambda_k: float) -> KlossConstants:
    """Derived motor constants.

    Parameters
    ----------
    P_H : float
        Rated power [W].
    n0 : float
        Synchronous speed [rpm].
    nH : float
        Rated speed [rpm], 0 < nH < n0.
    lambda_k : float
        Overload ratio λk = M_max/M_H [-], > 1.

    Notes
    -----
    Eq. 14: ω0 = 2π n0/60, S_H = (n0 − nH)/n0, S_m = S_H(λk + √(λk² − 1)),
    M_H = 9550 P_H[kW]/nH, the paper's constant (60000/2π = 9549.3 would differ by 0.007 %;
    9550 keeps Table 1's M_H = 143.18 N·m).
    """
    P_H = check_positive("P_H", P_H, "W")
    n0 = check_positive("n0", n0, "rpm")
    nH = check_range("nH", nH, 0.0, n0, high_inclusive=False, unit="rpm")
    lambda_k = check_range("lambda_k", lambda_k, 1.0, 20.0)
    slip_rated = (n0 - nH) / n0
    slip_max = slip_rated * (lambda_k + math.sqrt(lambda_k**2 - 1))
    if slip_max >= 1:
        raise ValueError(
            f"critical slip S_m = {slip_max:.3f} >= 1 from nH = {nH:g} rpm and "
            f"lambda_k = {lambda_k:g}: raise nH or lower lambda_k"
        )
    torque_rated = 9550.0 * (P_H / 1000.0) / nH
    return KlossConstants(2 * math.pi * n0 / 60, slip_rated, slip_max, torque_rated, lambda_k)


def kloss_torque(omega1, P_H: float, n0: float, nH: float, lambda_k: float):
    """Motor shaft torque M_ed(ω1) [N·m] (Eq. 14).

    Parameters
    ----------
    omega1 : float or array_like
        Motor shaft speed [rad/s].
    P_H, n0, nH, lambda_k
        Nameplate: rated power [W], synchronous and rated speed [rpm], overload ratio [-].

    Notes
    -----
    M_ed = 2 λk M_H S_m ω0 (ω0 − ω1) / (S_m² ω0² + (ω0 − ω1)²); negative above synchronous
    speed (the motor generates).
    """
    c = kloss_constants(P_H, n0, nH, lambda_k)
    return kloss_torque_from_constants(omega1, c)


def kloss_torque_from_constants(omega1, c: KlossConstants):
    """M_ed(ω1) [N·m] from precomputed :class:`KlossConstants`."""
    d = c.omega0 - np.asarray(omega1, dtype=float)
    w = c.slip_max * c.omega0
    out = 2 * c.torque_max * w * d / (w * w + d * d)
    return float(out) if out.ndim == 0 else out
