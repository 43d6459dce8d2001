"""Pseudo-rigid-body (PRB) dynamics of planar flexure mechanisms.

Rigid links joined by hinge elements, linearised about the drawn configuration, give a linear model
``M z'' + C z' + K z = f`` (:func:`build`). On it: natural frequencies and modes (:func:`modal`), static
stiffness and amplification (:func:`static`), the equivalent stiffness and inertia of a 1-DOF mechanism with
their breakdown (:func:`equivalent`), the exact time response (:func:`response`), the frequency response
(:func:`frf`), and a large-rotation simulation of the PRB (:func:`simulate_nonlinear`).

Examples
--------
>>> from flexdyn import prb
>>> from flexdyn.prb.generators import parallelogram
>>> model = prb.build(parallelogram())
>>> model.dof
1
>>> round(float(prb.equivalent(model).K_eq), 3)      # four hinges, each turning by the post rotation
75.844
"""

from .analysis import PRBAnalysis, analyze
from .assembly import HINGE_MODELS, LinearModel, LockedJoints, build
from .equivalent import Equivalent, equivalent
from .frf import frf
from .modal import modal
from .nonlinear import simulate_nonlinear
from .response import Excitation, response
from .simulation import PortSimulation, check_samples, default_duration, simulate_ports
from .static import static

__all__ = [
    "HINGE_MODELS",
    "Equivalent",
    "Excitation",
    "LinearModel",
    "LockedJoints",
    "PRBAnalysis",
    "PortSimulation",
    "analyze",
    "build",
    "check_samples",
    "default_duration",
    "equivalent",
    "frf",
    "modal",
    "response",
    "simulate_nonlinear",
    "simulate_ports",
    "static",
]
