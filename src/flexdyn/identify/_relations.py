"""Small single-degree-of-freedom relations the estimators share (private).

Written here rather than imported from :mod:`flexdyn.vibration` so that ``identify`` stands on its own; the
relations are textbook (viscous damping, one mode): pole ``s = -sigma + i omega_d``, ``sigma = zeta omega_n``,
``omega_d = omega_n sqrt(1 - zeta^2)``, log decrement ``delta = 2 pi zeta / sqrt(1 - zeta^2)``.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "QUANTITY_ORDER",
    "convert_amplitude",
    "logdec_from_zeta",
    "modal_from_pole",
    "pole_from_modal",
    "zeta_from_logdec",
]

#: time-derivative order of each measured quantity relative to displacement
QUANTITY_ORDER = {"displacement": 0, "velocity": 1, "acceleration": 2}


def zeta_from_logdec(delta):
    """Damping ratio from the logarithmic decrement per period (the paper's Eq. 13).

    >>> round(float(zeta_from_logdec(2 * np.pi * 0.01 / np.sqrt(1 - 0.01**2))), 12)
    0.01
    """
    delta = np.asarray(delta, dtype=float)
    return delta / np.sqrt(4.0 * np.pi**2 + delta**2)


def logdec_from_zeta(zeta):
    """Logarithmic decrement per damped period for damping ratio ``zeta``."""
    zeta = np.asarray(zeta, dtype=float)
    return 2.0 * np.pi * zeta / np.sqrt(1.0 - zeta**2)


def modal_from_pole(sigma, omega_d):
    """(damped frequency in Hz, damping ratio) from decay rate ``sigma`` and damped angular frequency."""
    sigma = np.asarray(sigma, dtype=float)
    omega_d = np.asarray(omega_d, dtype=float)
    omega_n = np.hypot(sigma, omega_d)
    return omega_d / (2.0 * np.pi), sigma / omega_n


def pole_from_modal(frequency, zeta):
    """(sigma, omega_d) from the damped frequency in Hz and the damping ratio."""
    omega_d = 2.0 * np.pi * np.asarray(frequency, dtype=float)
    zeta = np.asarray(zeta, dtype=float)
    omega_n = omega_d / np.sqrt(1.0 - zeta**2)
    return zeta * omega_n, omega_d


def convert_amplitude(complex_amplitude, sigma, omega_d, source: str, target: str):
    """Convert the complex amplitude of one mode between displacement, velocity and acceleration.

    A mode ``Re(C exp(s t))`` differentiates to ``Re(s C exp(s t))``, so the conversion is exact per mode:
    multiply by ``s**k`` with ``k`` the difference in derivative order. Frequency and damping do not change.
    """
    k = QUANTITY_ORDER[target] - QUANTITY_ORDER[source]
    s = -np.asarray(sigma) + 1j * np.asarray(omega_d)
    return np.asarray(complex_amplitude) * s**k
