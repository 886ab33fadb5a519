"""Reference solver: the minimum-time speed profile as a direct-collocation NLP.

The same problem as the fast solver, posed in the time domain and handed to
IPOPT through CasADi (optional extra ``mintraj[nlp]``).  It is slow (seconds)
but makes no structural assumption about the optimal profile, so it serves as
the oracle for the fast solver on curved paths and for users who want the last
fraction of a percent.

Formulation
-----------
State ``(s, v, a_T)``, input ``u = da_T/dt``, free final time ``T = sum h_k``
over ``N`` intervals whose lengths ``h_k`` are decision variables too (within
bounds around a reference grid).  The input is constant on each interval, so
the chain ``s, v, a_T`` is integrated exactly (``s`` is a cubic in time on each
interval) and the continuity conditions are exact polynomial identities.

Constraints (paper eq. 2), with ``a_R = v**2 kappa(s)``,
``j_T = u - v**3 kappa**2`` and ``j_R = 3 v a_T kappa + v**3 kappa'(s)``::

    0 <= v <= v_max
    (a_R/a_Rmax)**2 + (a_T/a_Tmax)**2 <= 1
    (j_R/j_Rmax)**2 + (j_T/j_Tmax)**2 <= 1

are imposed at every node and at the quarter points of every interval; the
jerk ellipse, whose ``j_T`` jumps with ``u`` at the nodes, is imposed at both
ends of every interval with that interval's input.  Between these points the
limits are exceeded by at most a few tenths of a percent (checked in the
tests by exact integration with the analytic curvature).

Free step lengths matter: with all steps tied to ``T/N`` the discrete problem
has spurious local minima (a stretch of the profile left slack because
shortening it alone is impossible), several percent apart on sharp turns.
Each interior joint of the path (where ``kappa'`` may jump) is pinned to a
node.  After the first solve, up to three more run on grids refined where
``u`` and the curvature terms of the limits vary (mesh refinement), each
warm-started from the previous one, until the duration changes by < 0.01 %.
On straight lines the result matches Ruckig's exact optimum to ~1e-6.

Curvature between the samples is the C1 piecewise-cubic Hermite interpolant
of the sampled ``kappa`` and ``dkappa/ds`` (exact values and slopes at every
sample), written as a cubic B-spline with double interior knots so CasADi
evaluates it and its derivatives natively; ``kappa'`` is the derivative of that
spline (continuous, equal to the sampled ``dkappa/ds`` at the samples).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.interpolate import CubicHermiteSpline

from ..errors import ArgumentError, InfeasibleProfileError, MintrajError, NlpUnavailableError
from ..limits import Limits
from .boundary import END_DEFAULT, BoundaryConditions

__all__ = ["NlpSolution", "hermite_bspline", "solution_trajectory", "solve_nlp_profile",
           "solve_nlp_knots"]

_INSTALL_HINT = "pip install 'mintraj[nlp]'"


def _import_casadi() -> Any:
    try:
        import casadi  # noqa: PLC0415  (optional dependency, imported lazily)
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise NlpUnavailableError(
            f"method='nlp' needs CasADi with IPOPT, which is not installed ({exc}); "
            f"install it with: {_INSTALL_HINT}"
        ) from None
    return casadi


@dataclass(frozen=True)
class NlpSolution:
    """Knots of an NLP speed profile (SI units).

    Attributes
    ----------
    t : ndarray, shape (2N+1,)
        Times of the nodes and interval midpoints, s, strictly increasing from 0.
    s : ndarray, shape (2N+1,)
        Arc length, m, non-decreasing.
    v : ndarray, shape (2N+1,)
        Speed, m/s.
    a_t : ndarray, shape (2N+1,)
        Tangential acceleration, m/s^2.
    u : ndarray, shape (N,)
        Input ``da_T/dt`` on each interval, m/s^3 (constant on the interval).
    duration : float
        Final time ``T``, s.
    status : str
        IPOPT's return status.
    iterations : int
        IPOPT iterations.
    solve_time : float
        Wall time of the whole solve (building the problem included), s.
    pass_durations : tuple of float
        Final time of each pass (uniform grid first, then each refinement), s.
    """

    t: np.ndarray
    s: np.ndarray
    v: np.ndarray
    a_t: np.ndarray
    u: np.ndarray
    duration: float
    status: str
    iterations: int
    solve_time: float
    pass_durations: tuple[float, ...] = ()


# --------------------------------------------------------------------------
# input checking


def _path_arrays(sampled: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    try:
        s = np.asarray(sampled.s, dtype=float)
        kappa = np.asarray(sampled.curvature, dtype=float)
        dkappa = np.asarray(sampled.dcurvature, dtype=float)
    except AttributeError:
        raise ArgumentError(
            f"solve_nlp_profile needs a SampledPath (arrays s, curvature, dcurvature), "
            f"got {type(sampled).__name__}"
        ) from None
    if s.ndim != 1 or s.shape != kappa.shape or s.shape != dkappa.shape:
        raise MintrajError(
            f"sampled path arrays must be 1-D of equal length, got shapes "
            f"{s.shape}, {kappa.shape}, {dkappa.shape}"
        )
    if s.size < 2:
        raise MintrajError(f"sampled path needs at least 2 samples, got {s.size}")
    if not (np.all(np.isfinite(s)) and np.all(np.isfinite(kappa)) and np.all(np.isfinite(dkappa))):
        raise MintrajError("sampled path holds non-finite values")
    if abs(s[0]) > 1e-12:
        raise MintrajError(f"sampled path must start at s = 0, got s[0] = {s[0]!r}")
    ds = np.diff(s)
    if np.any(ds < 0.0):
        i = int(np.argmax(ds < 0.0))
        raise MintrajError(f"sampled arc length decreases at s = {s[i]!r} m")
    keep = np.concatenate([[True], ds > 1e-12 * max(1.0, s[-1])])
    s, kappa, dkappa = s[keep], kappa[keep], dkappa[keep]
    if s.size < 2 or s[-1] <= 0.0:
        raise MintrajError(f"sampled path has zero length (s[-1] = {s[-1]!r} m)")
    return s, kappa, dkappa


def _check_end_state(
    where: str, s: float, v: float, a: float | None, kappa: float, dkappa: float, limits: Limits
) -> None:
    """Reject an end state that violates a limit no input can repair.

    The acceleration ellipse and the radial jerk ``3 v a kappa + v**3 kappa'``
    depend on the state only; the tangential jerk can always be zeroed by u.
    A free end acceleration (``a is None``) is taken as the most lenient, zero.
    """
    a_val = 0.0 if a is None else a
    acc = math.hypot(v * v * kappa / limits.a_r_max, a_val / limits.a_t_max)
    if acc > 1.0 + 1e-9:
        raise InfeasibleProfileError(
            f"the {where} state v = {v!r} m/s, a_t = {a_val!r} m/s^2 lies outside the "
            f"acceleration ellipse at s = {s:.6g} m (curvature {kappa:.6g} 1/m): "
            f"ellipse value {acc:.6g} > 1"
        )
    if a is None:  # a free end acceleration could cancel the radial jerk
        return
    j_r = 3.0 * v * a_val * kappa + v**3 * dkappa
    if abs(j_r) > limits.j_r_max * (1.0 + 1e-9):
        raise InfeasibleProfileError(
            f"the {where} state v = {v!r} m/s, a_t = {a_val!r} m/s^2 needs a radial jerk "
            f"of {j_r:.6g} m/s^3 at s = {s:.6g} m (dkappa/ds = {dkappa:.6g} 1/m^2), "
            f"above j_r_max = {limits.j_r_max!r} m/s^3"
        )


# --------------------------------------------------------------------------
# curvature interpolant


def hermite_bspline(x: np.ndarray, y: np.ndarray, dy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Knots and coefficients of the cubic B-spline equal to the C1 Hermite cubic.

    On ``[x_i, x_i+1]`` the Bernstein coefficients of the Hermite cubic are
    ``y_i, y_i + h dy_i/3, y_i+1 - h dy_i+1/3, y_i+1``; with every interior knot
    doubled these are (minus the shared end values) the B-spline coefficients.
    """
    h = np.diff(x)
    coef = np.empty(2 * h.size + 2)
    coef[0] = y[0]
    coef[-1] = y[-1]
    coef[1:-1:2] = y[:-1] + h / 3.0 * dy[:-1]
    coef[2:-1:2] = y[1:] - h / 3.0 * dy[1:]
    knots = np.concatenate([np.full(4, x[0]), np.repeat(x[1:-1], 2), np.full(4, x[-1])])
    return knots, coef


def _curvature_functions(ca: Any, s: np.ndarray, kappa: np.ndarray, dkappa: np.ndarray):
    """kappa(s), kappa'(s) as CasADi functions (and the same spline for numpy), slightly beyond [0, L].

    The extension only matters for intermediate IPOPT iterates whose midpoints
    overshoot the path ends; the B-spline would be zero outside its knots.
    """
    length = s[-1]
    pad = max(0.05 * length, 10.0 * float(np.max(np.diff(s))))
    x = np.concatenate([[-pad], s, [length + pad]])
    y = np.concatenate([[kappa[0] - pad * dkappa[0]], kappa, [kappa[-1] + pad * dkappa[-1]]])
    dy = np.concatenate([[dkappa[0]], dkappa, [dkappa[-1]]])
    knots, coef = hermite_bspline(x, y, dy)
    f = ca.Function.bspline("kappa", [knots.tolist()], coef.tolist(), [3], 1, {})
    sym = ca.MX.sym("s")
    df = ca.Function("dkappa", [sym], [ca.jacobian(f(sym), sym)])
    return f, df, (-0.5 * pad, length + 0.5 * pad), CubicHermiteSpline(x, y, dy, extrapolate=True)


# --------------------------------------------------------------------------
# initial guess


def _speed_limit_curve(kappa: np.ndarray, dkappa: np.ndarray, limits: Limits) -> np.ndarray:
    """Largest steady speed at each sample: v_max, a_R limit, steady-jerk limit."""
    with np.errstate(divide="ignore"):
        v_acc = np.sqrt(limits.a_r_max / np.abs(kappa))
        q = (dkappa / limits.j_r_max) ** 2 + (kappa**2 / limits.j_t_max) ** 2
        v_jerk = q ** (-1.0 / 6.0)
    return np.minimum(limits.v_max, np.minimum(v_acc, v_jerk))


def _initial_guess(
    s: np.ndarray,
    kappa: np.ndarray,
    dkappa: np.ndarray,
    limits: Limits,
    v_start: float,
    a_start: float,
    v_end: float | None,
    a_end: float | None,
    n: int,
) -> tuple[float, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A plausible (not necessarily feasible) time-gridded profile.

    Forward/backward passes in ``w = v**2`` under a margin below the steady
    speed limit with half the tangential acceleration, timed by the trapezoid
    rule and resampled on the uniform time grid.  Independent of the fast
    solver on purpose: the NLP is its oracle.
    """
    v_lim = 0.9 * _speed_limit_curve(kappa, dkappa, limits)
    v_lim = np.maximum(v_lim, 1e-3 * limits.v_max)
    w_lim = v_lim**2
    acc = 0.5 * limits.a_t_max
    ds = np.diff(s)
    m = s.size
    w = w_lim.copy()
    w[0] = min(w[0], max(v_start, 0.0) ** 2)
    for i in range(m - 1):
        w[i + 1] = min(w[i + 1], w[i] + 2.0 * acc * ds[i])
    if v_end is not None:
        w[-1] = min(w[-1], v_end**2)
    for i in range(m - 2, -1, -1):
        w[i] = min(w[i], w[i + 1] + 2.0 * acc * ds[i])
    v = np.sqrt(w)
    vv = np.maximum(v[:-1] + v[1:], 1e-9 * limits.v_max)
    t = np.concatenate([[0.0], np.cumsum(2.0 * ds / vv)])
    total = float(t[-1])
    a = np.gradient(v, t)
    tk = np.linspace(0.0, total, n + 1)
    sk = np.interp(tk, t, s)
    vk = np.interp(tk, t, v)
    ak = np.clip(np.interp(tk, t, a), -limits.a_t_max, limits.a_t_max)
    ak[0] = a_start
    if a_end is not None:
        ak[-1] = a_end
    uk = np.diff(ak) / (total / n)
    return total, sk, vk, ak, uk


# --------------------------------------------------------------------------
# the NLP

# Fractions of each interval (besides its ends) where the limits are imposed.
# Between these points the constraint functions are smooth polynomials in
# time composed with the curvature spline, so the violation in between falls
# with the square of their spacing: quarter points keep it well below 0.5 %.
_SUBPOINTS = (0.25, 0.5, 0.75)

# Mesh refinement: share of intervals spread uniformly in time, smallest
# interval as a fraction of T/N, and the relative change of the duration
# between passes below which refinement stops.
_UNIFORM_SHARE = 0.4
_MIN_FRACTION = 0.002
_REFINE_RTOL = 1e-4

# Each step length is a variable, bounded by these factors times the step of
# the reference grid (uniform on the first pass, whose duration is a rough
# guess; the refined grid afterwards).  Free steps let the optimiser shorten
# one stretch of the profile without stretching the others: with all steps
# tied to T/N the discrete problem has spurious local minima (a stretch left
# slack because shortening it would need shifting every other interval).
_FIRST_RATIO = (0.1, 4.0)
_REFINE_RATIO = (0.5, 2.0)
_H_SMOOTHING = 1e-4


def _default_intervals(t_guess: float, limits: Limits) -> int:
    """Enough intervals to resolve jerk transitions: ~2 per a_Tmax/j_Tmax of the guess.

    Clipped to [80, 200]; the guess is slower than the optimum, so this errs
    on the fine side.
    """
    t_jerk = limits.a_t_max / limits.j_t_max
    return int(np.clip(np.ceil(2.0 * t_guess / t_jerk), 80, 200))


def solve_nlp_knots(
    sampled: Any,
    limits: Limits,
    *,
    v_start: float = 0.0,
    a_start: float = 0.0,
    v_end: float | None = 0.0,
    a_end: float | None = END_DEFAULT,
    n_intervals: int | None = None,
    max_iter: int = 1500,
    tol: float = 1e-9,
    refine: int = 3,
) -> NlpSolution:
    """Solve the minimum-time NLP and return its knots (see :func:`solve_nlp_profile`).

    Parameters
    ----------
    max_iter : int
        IPOPT iteration limit per pass.
    tol : float
        IPOPT's convergence tolerance (on the scaled problem).
    refine : int
        Largest number of mesh-refinement passes after the first, uniform
        one (0: none).  Refinement stops earlier once the duration changes
        by less than 0.01 % between passes.

    Returns
    -------
    NlpSolution
    """
    t_wall = time.perf_counter()
    if not isinstance(limits, Limits):
        raise ArgumentError(f"limits must be a mintraj.Limits, got {type(limits).__name__}")
    v_start, a_start, v_end, a_end = BoundaryConditions(
        v_start=v_start, a_start=a_start, v_end=v_end, a_end=a_end).as_tuple()
    s_smp, kap_smp, dkap_smp = _path_arrays(sampled)
    length = float(s_smp[-1])
    # The limits on the end states are checked here on their own (not by
    # BoundaryConditions.check_against): the NLP is the independent reference.
    for name, val in (("v_start", v_start), ("v_end", v_end)):
        if val is not None and not 0.0 <= val <= limits.v_max:
            raise InfeasibleProfileError(
                f"{name} = {val!r} m/s is outside [0, v_max = {limits.v_max!r}] m/s"
            )
    for name, val in (("a_start", a_start), ("a_end", a_end)):
        if val is not None and abs(val) > limits.a_t_max:
            raise InfeasibleProfileError(
                f"{name} = {val!r} m/s^2 exceeds a_t_max = {limits.a_t_max!r} m/s^2"
            )
    _check_end_state("start", 0.0, v_start, a_start, kap_smp[0], dkap_smp[0], limits)
    if v_end is not None:
        _check_end_state("end", length, v_end, a_end, kap_smp[-1], dkap_smp[-1], limits)
    if n_intervals is None:
        probe = _initial_guess(s_smp, kap_smp, dkap_smp, limits, v_start, a_start, v_end, a_end, 4)
        n = _default_intervals(probe[0], limits)
    else:
        if isinstance(n_intervals, bool) or int(n_intervals) != n_intervals or n_intervals < 4:
            raise ArgumentError(f"n_intervals must be an integer >= 4, got {n_intervals!r}")
        n = int(n_intervals)

    ca = _import_casadi()
    problem = _Problem(
        ca, s_smp, kap_smp, dkap_smp, limits, v_start, a_start, v_end, a_end, n, _interior_joints(sampled, length)
    )
    guess = _initial_guess(s_smp, kap_smp, dkap_smp, limits, v_start, a_start, v_end, a_end, n)
    theta = np.full(n, 1.0 / n)
    result = problem.solve(theta, guess, max_iter, tol, _FIRST_RATIO)
    iterations = result.iterations
    durations = [result.duration]
    for _ in range(int(refine)):
        # Mesh refinement: with equal steps a switch of u, or a stretch where
        # the curvature terms of the limits change fast (large kappa', a kink
        # of kappa' at a joint), falls inside one interval and the limits are
        # only met at its few constraint points.  The new grid equidistributes
        # time plus the variation of u and of those terms along the last
        # solution, which is then interpolated onto it as the warm start.
        theta = _refined_fractions(result, problem.spline, limits)
        t_new = result.duration * np.concatenate([[0.0], np.cumsum(theta)])
        guess = (result.duration, *_eval_piecewise_cubic(result, t_new))
        try:
            new = problem.solve(theta, guess, max_iter, tol, _REFINE_RATIO)
        except InfeasibleProfileError:
            # The previous pass is a solution already; a refinement that does
            # not converge only means it stays the answer.
            break
        iterations += new.iterations
        change = abs(new.duration - result.duration) / result.duration
        result = new
        durations.append(result.duration)
        if change < _REFINE_RTOL:
            break
    return _knots(result, length, iterations, time.perf_counter() - t_wall, durations)


def _interior_joints(sampled: Any, length: float) -> np.ndarray:
    """Arc lengths of the segment joints strictly inside the path (none if unknown)."""
    idx = getattr(sampled, "joint_indices", None)
    if idx is None:
        return np.empty(0)
    s_j = np.asarray(sampled.s, dtype=float)[np.asarray(idx, dtype=int)]
    tol = 1e-9 * length
    return np.unique(s_j[(s_j > tol) & (s_j < length - tol)])


def _pin_nodes(s_nodes: np.ndarray, joints: np.ndarray) -> list[tuple[int, float]]:
    """Distinct interior node indices, increasing with s, nearest to each joint."""
    n = s_nodes.size - 1
    pins: list[tuple[int, float]] = []
    last = 0
    for s_j in joints:
        k = int(np.argmin(np.abs(s_nodes - s_j)))
        k = max(k, last + 1)
        if k >= n:  # more joints than nodes near the end: leave the rest unpinned
            break
        pins.append((k, float(s_j)))
        last = k
    return pins


@dataclass
class _Pass:
    t_nodes: np.ndarray
    s: np.ndarray
    v: np.ndarray
    a: np.ndarray
    u: np.ndarray
    duration: float
    status: str
    iterations: int


def _eval_piecewise_cubic(p: _Pass, tq: np.ndarray):
    """State (s, v, a) at times tq and the input on the intervals [tq_i, tq_i+1]."""
    n = p.u.size
    idx = np.clip(np.searchsorted(p.t_nodes, tq, side="right") - 1, 0, n - 1)
    tau = tq - p.t_nodes[idx]
    u = p.u[idx]
    s = p.s[idx] + p.v[idx] * tau + p.a[idx] * tau**2 / 2 + u * tau**3 / 6
    v = p.v[idx] + p.a[idx] * tau + u * tau**2 / 2
    a = p.a[idx] + u * tau
    tm = 0.5 * (tq[:-1] + tq[1:])
    im = np.clip(np.searchsorted(p.t_nodes, tm, side="right") - 1, 0, n - 1)
    return s, v, a, p.u[im]


def _refined_fractions(p: _Pass, spline: Any, limits: Limits) -> np.ndarray:
    """Interval fractions of T for the next pass.

    A share of the intervals is spread uniformly in time, the rest by the
    variation, along the solution ``p``, of the input ``u / j_Tmax`` and of the
    state-dependent limit terms ``a_R / a_Rmax``, ``v**3 kappa**2 / j_Tmax``
    and ``(3 v a_T kappa + v**3 kappa') / j_Rmax`` (evaluated with the solver's
    own curvature spline on a fine sub-grid).  Each jump of ``u`` is smeared
    over the four intervals around it, and the density is smoothed, so the
    grid is graded rather than collapsed onto a switch.
    """
    n = p.u.size
    h = np.diff(p.t_nodes)
    total = p.t_nodes[-1]
    per = 8
    tau = np.linspace(0.0, 1.0, per + 1)[None, :] * h[:, None]
    u = p.u[:, None]
    s = p.s[:-1, None] + p.v[:-1, None] * tau + p.a[:-1, None] * tau**2 / 2 + u * tau**3 / 6
    v = p.v[:-1, None] + p.a[:-1, None] * tau + u * tau**2 / 2
    a = p.a[:-1, None] + u * tau
    k, dk = spline(s), spline(s, 1)
    terms = (
        v**2 * k / limits.a_r_max,
        v**3 * k**2 / limits.j_t_max,
        (3.0 * v * a * k + v**3 * dk) / limits.j_r_max,
    )
    dens = sum(np.abs(np.diff(q, axis=1)).sum(axis=1) for q in terms)
    jumps = np.abs(np.diff(p.u)) / limits.j_t_max  # at interior nodes 1..n-1
    for off in (-2, -1, 0, 1):  # intervals i-2, i-1, i, i+1 around node i
        idx = np.arange(1, n) + off
        ok = (idx >= 0) & (idx < n)
        np.add.at(dens, idx[ok], 0.25 * jumps[ok])
    dens = np.convolve(np.pad(dens, 1, mode="edge"), [0.25, 0.5, 0.25], mode="valid")
    var_total = dens.sum()
    if not np.isfinite(var_total) or var_total <= 1e-12:
        return np.full(n, 1.0 / n)
    w = _UNIFORM_SHARE * h / total + (1.0 - _UNIFORM_SHARE) * dens / var_total
    cum = np.concatenate([[0.0], np.cumsum(w)])
    cum /= cum[-1]
    t_new = np.interp(np.linspace(0.0, 1.0, n + 1), cum, p.t_nodes)
    theta = np.diff(t_new) / total
    # Keep the grid from degenerating (tiny steps would only add round-off).
    theta = np.maximum(theta, _MIN_FRACTION / n)
    return theta / theta.sum()


def _knots(p: _Pass, length: float, iterations: int, wall: float, durations: list[float]) -> NlpSolution:
    n = p.u.size
    tm = 0.5 * (p.t_nodes[:-1] + p.t_nodes[1:])
    s_m, v_m, a_m, _ = _eval_piecewise_cubic(p, tm)
    m = 2 * n + 1
    t_all, s_all, v_all, a_all = np.empty(m), np.empty(m), np.empty(m), np.empty(m)
    t_all[0::2], t_all[1::2] = p.t_nodes, tm
    s_all[0::2], s_all[1::2] = p.s, s_m
    v_all[0::2], v_all[1::2] = p.v, v_m
    a_all[0::2], a_all[1::2] = p.a, a_m
    # IPOPT satisfies bounds only to ~1e-9 relative; remove that round-off so
    # the knots obey the Trajectory contract (s non-decreasing, inside [0, L]).
    v_all = np.maximum(v_all, 0.0)
    s_all = np.clip(np.maximum.accumulate(s_all), 0.0, length)
    s_all[-1] = length
    return NlpSolution(
        t=t_all,
        s=s_all,
        v=v_all,
        a_t=a_all,
        u=p.u.copy(),
        duration=p.duration,
        status=p.status,
        iterations=iterations,
        solve_time=wall,
        pass_durations=tuple(durations),
    )


class _Problem:
    """The NLP for one path, limits and boundary values; the grid is a parameter."""

    def __init__(self, ca, s_smp, kap_smp, dkap_smp, lim, v_start, a_start, v_end, a_end, n, joints=()):
        self.ca = ca
        self.joints = np.asarray(joints, dtype=float)
        self.n = n
        self.v_start, self.a_start, self.v_end, self.a_end = v_start, a_start, v_end, a_end
        length = float(s_smp[-1])
        self.length = length
        f_kap, f_dkap, (s_lo, s_hi), self.spline = _curvature_functions(ca, s_smp, kap_smp, dkap_smp)
        # Scales: every decision variable is O(1) in the solver's coordinates.
        sc_s, sc_v, sc_a, sc_u = length, lim.v_max, lim.a_t_max, lim.j_t_max
        self.sc = (sc_s, sc_v, sc_a, sc_u)
        k_max = float(np.max(np.abs(kap_smp)))
        self.u_bound = lim.j_t_max + lim.v_max**3 * k_max**2
        self.t_low = length / lim.v_max
        # Time is scaled by the lower bound L/v_max, so T~ is O(1)-O(10).
        sc_t = self.t_low
        self.sc_t = sc_t

        # The polynomial algebra lives in SX functions (cheap derivatives); only
        # the curvature lookups are MX B-spline nodes, called once per point.
        xs = ca.SX.sym("x", 3)  # scaled s, v, a at the interval start
        us = ca.SX.sym("u")  # scaled input
        hs = ca.SX.sym("h")  # interval length, s (physical)
        sk, vk, ak, uk = xs[0] * sc_s, xs[1] * sc_v, xs[2] * sc_a, us * sc_u
        fracs = (0.0, *_SUBPOINTS, 1.0)
        n_pt = len(fracs)
        pts = []
        for frac in fracs:
            tau = frac * hs
            pts.append(
                (
                    sk + vk * tau + ak * tau**2 / 2 + uk * tau**3 / 6,
                    vk + ak * tau + uk * tau**2 / 2,
                    ak + uk * tau,
                )
            )
        s_e, v_e, a_e = pts[-1]
        step = ca.vertcat(s_e / sc_s, v_e / sc_v, a_e / sc_a)
        q_pts = ca.vertcat(*[ca.fmin(ca.fmax(p[0], s_lo), s_hi) for p in pts])
        positions = ca.Function("positions", [xs, us, hs], [step, q_pts])

        ks = ca.SX.sym("k", n_pt)
        dks = ca.SX.sym("dk", n_pt)
        acc_g, jerk_g, speed_g = [], [], []
        for i, (_, v, a) in enumerate(pts):
            k, dk = ks[i], dks[i]
            j_t = uk - v**3 * k**2
            j_r = 3 * v * a * k + v**3 * dk
            jerk_g.append((j_r / lim.j_r_max) ** 2 + (j_t / lim.j_t_max) ** 2)
            # The end of this interval is the start of the next one: its
            # acceleration and speed are imposed there (u jumps at the nodes,
            # so the jerk is not, and is imposed at both ends).
            if i < n_pt - 1:
                acc_g.append((v**2 * k / lim.a_r_max) ** 2 + (a / lim.a_t_max) ** 2)
            if 0 < i < n_pt - 1:
                speed_g.append(v / sc_v)
        n_ell = len(acc_g) + len(jerk_g)
        n_spd = len(speed_g)
        limits_fn = ca.Function("limits", [xs, us, hs, ks, dks], [ca.vertcat(*acc_g, *jerk_g, *speed_g)])

        X = ca.MX.sym("X", 3, n + 1)
        U = ca.MX.sym("U", 1, n)
        Hs = ca.MX.sym("H", 1, n)  # interval lengths in units of t_low / n
        self.h_sc = self.t_low / n
        H = Hs * self.h_sc
        nxt, Q = positions.map(n)(X[:, :n], U, H)
        q_flat = ca.reshape(Q, 1, n_pt * n)
        K = ca.reshape(f_kap.map(n_pt * n)(q_flat), n_pt, n)
        DK = ca.reshape(f_dkap.map(n_pt * n)(q_flat), n_pt, n)
        pg = limits_fn.map(n)(X[:, :n], U, H, K, DK)
        defect = ca.vec(X[:, 1:] - nxt)
        k_end = f_kap(X[0, n] * sc_s)
        acc_end = (X[1, n] ** 2 * sc_v**2 * k_end / lim.a_r_max) ** 2 + X[2, n] ** 2
        g = ca.vertcat(defect, ca.vec(pg), acc_end)
        z = ca.vertcat(ca.vec(X), ca.vec(U), ca.vec(Hs))
        # Objective: T / t_low, plus a tiny smoothing of the step lengths that
        # only removes the flat directions where a step can grow at the cost
        # of its neighbour (constant-input arcs) and biases T by ~1e-5 relative.
        dH = Hs[0, 1:] - Hs[0, :-1]
        f_obj = ca.sum2(Hs) / n + _H_SMOOTHING * ca.sumsqr(dH) / n
        per = [-np.inf] * n_ell + [0.0] * n_spd
        self.lbg = np.concatenate([np.zeros(3 * n), np.tile(per, n), [-np.inf]])
        self.ubg = np.concatenate([np.zeros(3 * n), np.ones((n_ell + n_spd) * n), [1.0]])

        lbX = np.tile([[0.0], [0.0], [-1.0]], (1, n + 1))
        ubX = np.tile([[1.0], [1.0], [1.0]], (1, n + 1))
        lbX[:, 0] = ubX[:, 0] = [0.0, v_start / sc_v, a_start / sc_a]
        lbX[0, n] = ubX[0, n] = 1.0
        if v_end is not None:
            lbX[1, n] = ubX[1, n] = v_end / sc_v
        if a_end is not None:
            lbX[2, n] = ubX[2, n] = a_end / sc_a
        ub_u = self.u_bound / sc_u
        self.lbz = np.concatenate([lbX.ravel(order="F"), np.full(n, -ub_u), np.zeros(n)])
        self.ubz = np.concatenate([ubX.ravel(order="F"), np.full(n, ub_u), np.zeros(n)])
        opts = {
            "ipopt.print_level": 0,
            "print_time": False,
            "ipopt.sb": "yes",
            "ipopt.mu_strategy": "adaptive",
            "ipopt.constr_viol_tol": 1e-9,
        }
        self._nlp = {"x": z, "f": f_obj, "g": g}
        self._opts = opts
        self._solver = None
        self._solver_key = None

    def solve(self, theta, guess, max_iter, tol, ratio) -> _Pass:
        """Solve with step lengths free within ``ratio`` (lo, hi) times ``theta * T_guess``.

        Each interior joint of the path is pinned to the node nearest to it
        in the guess, so the limits are imposed exactly where dkappa/ds jumps
        (between nodes the kink of the constraint would go unseen).
        """
        ca, n = self.ca, self.n
        key = (int(max_iter), float(tol))
        if self._solver_key != key:
            opts = dict(self._opts)
            opts["ipopt.max_iter"] = key[0]
            opts["ipopt.tol"] = key[1]
            self._solver = ca.nlpsol("mintraj_profile", "ipopt", self._nlp, opts)
            self._solver_key = key
        sc_s, sc_v, sc_a, sc_u = self.sc
        t_guess, s0, v0, a0, u0 = guess
        h_ref = np.asarray(theta) * t_guess / self.h_sc
        lbz, ubz = self.lbz.copy(), self.ubz.copy()
        lbz[-n:] = ratio[0] * h_ref
        ubz[-n:] = ratio[1] * h_ref
        for k, s_pin in _pin_nodes(s0, self.joints):
            lbz[3 * k] = ubz[3 * k] = s_pin / sc_s
        X0 = np.vstack([s0 / sc_s, v0 / sc_v, a0 / sc_a])
        z0 = np.concatenate([X0.ravel(order="F"), u0 / sc_u, h_ref])
        z0 = np.clip(z0, lbz, ubz)
        res = self._solver(x0=z0, lbx=lbz, ubx=ubz, lbg=self.lbg, ubg=self.ubg)
        stats = self._solver.stats()
        status = str(stats.get("return_status", "unknown"))
        if not stats.get("success", False):
            raise InfeasibleProfileError(
                f"IPOPT found no minimum-time profile on this {self.length:.6g} m path "
                f"(status {status!r} after {stats.get('iter_count', '?')} iterations); "
                f"the boundary conditions v_start={self.v_start!r}, a_start={self.a_start!r}, "
                f"v_end={self.v_end!r}, a_end={self.a_end!r} may be unreachable under the limits"
            )
        zs = np.asarray(res["x"]).ravel()
        Xs = zs[: 3 * (n + 1)].reshape((3, n + 1), order="F")
        h = zs[-n:] * self.h_sc
        t_nodes = np.concatenate([[0.0], np.cumsum(h)])
        return _Pass(
            t_nodes=t_nodes,
            s=Xs[0] * sc_s,
            v=Xs[1] * sc_v,
            a=Xs[2] * sc_a,
            u=zs[3 * (n + 1) : 3 * (n + 1) + n] * sc_u,
            duration=float(t_nodes[-1]),
            status=status,
            iterations=int(stats.get("iter_count", -1)),
        )


def solve_nlp_profile(
    sampled: Any,
    limits: Limits,
    *,
    v_start: float = 0.0,
    a_start: float = 0.0,
    v_end: float | None = 0.0,
    a_end: float | None = END_DEFAULT,
    n_intervals: int | None = None,
) -> Any:
    """Minimum-time speed profile along a sampled path, by direct collocation + IPOPT.

    Parameters
    ----------
    sampled : SampledPath
        The path samples: arc length ``s`` (m, from 0), ``curvature`` (1/m,
        signed) and ``dcurvature`` (dkappa/ds, 1/m^2), plus ``.path``.
    limits : Limits
        Speed (m/s), acceleration (m/s^2) and jerk (m/s^3) limits.
    v_start, a_start : float
        Speed (m/s) and tangential acceleration (m/s^2) at ``s = 0``.
    v_end, a_end : float or None
        Speed (m/s) and tangential acceleration (m/s^2) at the path end, as
        :class:`~mintraj.profile.boundary.BoundaryConditions` reads them:
        ``v_end=None`` frees both, ``a_end=None`` the acceleration alone;
        `a_end` defaults to 0 with a given `v_end`.
    n_intervals : int, optional
        Number ``N`` of time intervals.  Default: two per ``a_Tmax/j_Tmax``
        of a rough duration estimate, clipped to [80, 200].  Step lengths
        are free (within bounds); a first pass starts from equal steps, up to
        three more run on grids refined where the input and the curvature
        terms change.  On straight lines N = 60 matches Ruckig's exact
        optimum to ~1e-6; on curved test paths N = 80 and N = 250 agree
        within 0.05 %.

    Returns
    -------
    Trajectory
        Knots at the ``N + 1`` nodes and ``N`` interval midpoints.

    Raises
    ------
    ArgumentError
        An argument of the wrong type.
    NlpUnavailableError
        If CasADi is not installed (``pip install 'mintraj[nlp]'``).
    InfeasibleProfileError
        If a boundary value is out of range or IPOPT fails (its status is in
        the message).
    MintrajError
        If the samples are malformed.
    """
    sol = solve_nlp_knots(
        sampled,
        limits,
        v_start=v_start,
        a_start=a_start,
        v_end=v_end,
        a_end=a_end,
        n_intervals=n_intervals,
    )
    return solution_trajectory(sampled, sol, limits)


def solution_trajectory(sampled: Any, sol: NlpSolution, limits: Limits) -> Any:
    """The :class:`mintraj.Trajectory` of an NLP solution `sol` on `sampled`
    (a SampledPath, or a Path whose samples it was solved on) under `limits`."""
    from ..trajectory import Trajectory  # noqa: PLC0415  (profile -> trajectory, lazy)

    from ..geometry import SampledPath  # noqa: PLC0415

    path = sampled if isinstance(sampled, SampledPath) else sampled.path
    return Trajectory(path, sol.t, sol.s, sol.v, sol.a_t, limits)
