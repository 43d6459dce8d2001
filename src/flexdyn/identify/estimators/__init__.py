"""Estimators of frequency and damping from a free decay, each a pure function on samples.

``pencil`` (matrix pencil), ``varpro`` (variable-projection nonlinear least squares, the default), ``logdec``
(the paper's single-period log decrement, n-period and peak-regression), ``hilbert`` (envelope and phase),
``halfpower`` (bandwidth of the spectrum), ``spectral`` (peaks of the spectrum, used to start the fits).
"""

from .halfpower import half_power
from .hilbert import hilbert_envelope
from .logdec import logdec_n_periods, logdec_paper, logdec_regression
from .pencil import PencilResult, matrix_pencil
from .spectral import SpectralPeaks, spectral_peaks
from .varpro import VarProResult, varpro_fit

__all__ = [
    "PencilResult",
    "SpectralPeaks",
    "VarProResult",
    "half_power",
    "hilbert_envelope",
    "logdec_n_periods",
    "logdec_paper",
    "logdec_regression",
    "matrix_pencil",
    "spectral_peaks",
    "varpro_fit",
]
