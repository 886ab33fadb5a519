"""The curvature between samples that every stage of the profile plans with.

Between two samples the curvature is the cubic Hermite interpolant of the
samples' kappa and dkappa/ds, and dkappa/ds a quadratic that matches both end
slopes and the curvature change over the interval (see
:func:`mintraj.profile._kernels._curvature_at`, compiled, which the greedy
pass, the proof and the optimisation stage call).  This module evaluates the
same interpolant from Python, for plots and checks.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..errors import ArgumentError
from . import _kernels as kernels

__all__ = ["planned_curvature"]


def planned_curvature(s: ArrayLike, kappa: ArrayLike, dkappa: ArrayLike,
                      at: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """The interpolated curvature and its slope at arc lengths `at`.

    Parameters
    ----------
    s : array_like, shape (n,)
        Sample arc lengths, m, non-decreasing (a repeated value is a joint
        with one-sided values, as :func:`mintraj.profile.core.sampled_arrays`
        returns them).
    kappa, dkappa : array_like, shape (n,)
        Curvature (1/m) and its derivative (1/m^2) at the samples.
    at : array_like, shape (m,)
        Where to evaluate, m; outside ``[s[0], s[-1]]`` the end values.

    Returns
    -------
    kappa_at, dkappa_at : ndarray, shape (m,)
        Curvature (1/m) and dkappa/ds (1/m^2); on a sample, the values of the
        interval that starts there.
    """
    s = np.ascontiguousarray(s, dtype=float)
    kappa = np.ascontiguousarray(kappa, dtype=float)
    dkappa = np.ascontiguousarray(dkappa, dtype=float)
    at = np.atleast_1d(np.asarray(at, dtype=float))
    if s.ndim != 1 or s.shape != kappa.shape or s.shape != dkappa.shape or s.shape[0] < 2:
        raise ArgumentError(f"s, kappa and dkappa must be 1-D of the same length >= 2, got "
                            f"shapes {s.shape}, {kappa.shape}, {dkappa.shape}")
    interval = np.clip(np.searchsorted(s, at, side="right") - 1, 0, s.shape[0] - 2)
    k_at = np.empty(at.shape[0])
    dk_at = np.empty(at.shape[0])
    for q, (i, x) in enumerate(zip(interval, at)):
        k_at[q], dk_at[q] = kernels._curvature_at(s, kappa, dkappa, int(i), float(x))
    return k_at, dk_at
