"""Joint refinement of a whole chain of quintic Beziers for the lap time.

The receding horizon (:mod:`mintraj.optimize.receding`) fixes each segment
once its window has moved on, and times each window with a guess of what
follows.  The refinement here starts from its chain and optimises all
segments' parameters together, with the travel time of one verified speed
profile over the whole path as the objective.

Parameters.  Any quintic Bezier is fixed by the states of its two ends
(position, heading, curvature: 8 numbers) and four more: ``d1 = |P0 P1|``,
``d5 = |P4 P5|`` and the tangential offsets ``a1 = (P2 - P1) . t0`` and
``a5 = (P4 - P3) . t5`` (the normal offsets of P2 and P3 are set by the end
curvatures, ``5/4 d^2 kappa``).  The paper's construction is the special
case ``a1 = d1 / 2`` with P3 on the intersection of two lines; freeing a1
and a5 lets a segment start and end with the same heading, so that long
straights can be cut into several segments.  Consecutive segments share a
joint state, so the chain stays curvature-continuous (C2 in arc length) for
every parameter vector.

Gradients by grouped finite differences.  A parameter of segment i changes
the speed profile mostly near segment i: before it the braking into it,
after it the acceleration out of it, and both end at the next point where a
limit binds.  Parameters of segments at least ``group_spacing`` segments
apart are therefore perturbed in one evaluation, and the change of each
segment's time is credited to the nearest perturbed segment (two before to
three after it by default).  One gradient then costs
``8 x group_spacing`` profiles instead of ``8 n``, and the credited changes
add up exactly to the change of the total.  The corridor slacks of a
segment depend only on its own parameters and its two joints, so their
Jacobian is exact with the same grouping.

The optimiser is SLSQP; the best feasible point it evaluates is returned
(never worse than the start).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np
from scipy.optimize import minimize

from ..errors import GeometryError, InfeasibleProfileError, MintrajError

__all__ = ["FreeChain", "RefineResult", "gradient_groups", "refine_chain", "split_segments"]

#: How far inside its slack bound SLSQP is asked to stay (slack units: m).
CONSTRAINT_BUFFER = 1e-3

#: How far below its slack bound a point still counts as feasible (slack
#: units: m; well inside the corridor slacks' 5 mm safety, and the result is
#: checked densely against the corridor anyway).
ACCEPT_TOLERANCE = 5e-4

#: Parameter slots of one owner: end joint (x, y, heading, kappa) then d1, d5, a1, a5.
N_SLOTS = 8


def _unit(a: float) -> np.ndarray:
    return np.array([math.cos(a), math.sin(a)])


def quintic_points(j0: np.ndarray, j1: np.ndarray, d1: float, d5: float, a1: float,
                   a5: float) -> np.ndarray:
    """Control points (6, 2) of the quintic from state `j0` to state `j1`.

    Parameters
    ----------
    j0, j1 : (4,) arrays
        End states (x m, y m, heading rad, curvature 1/m).
    d1, d5 : float
        |P0 P1| and |P4 P5|, m (> 0).
    a1, a5 : float
        Tangential offsets of P2 from P1 (along the start tangent) and of P4
        from P3 (along the end tangent), m.
    """
    t0, t5 = _unit(j0[2]), _unit(j1[2])
    n0, n5 = np.array([-t0[1], t0[0]]), np.array([-t5[1], t5[0]])
    p0 = j0[:2]
    p5 = j1[:2]
    p1 = p0 + d1 * t0
    p2 = p1 + a1 * t0 + 1.25 * d1 * d1 * j0[3] * n0
    p4 = p5 - d5 * t5
    p3 = p4 - a5 * t5 + 1.25 * d5 * d5 * j1[3] * n5
    return np.array([p0, p1, p2, p3, p4, p5])


@dataclass
class FreeChain:
    """A G2 chain of general quintics: joint states and four numbers per segment.

    Attributes
    ----------
    joints : (n+1, 4) array
        x (m), y (m), heading (rad), curvature (1/m) of each joint.
    shape : (n, 4) array
        d1, d5, a1, a5 of each segment, m.
    """

    joints: np.ndarray
    shape: np.ndarray

    @property
    def n_segments(self) -> int:
        return int(self.shape.shape[0])

    @classmethod
    def from_segments(cls, segments: Sequence) -> "FreeChain":
        """Read the chain of quintic Beziers `segments` (joined G2)."""
        joints, shape = [], []
        for k, sg in enumerate(segments):
            cp = np.asarray(sg.control_points, dtype=float)
            t0 = cp[1] - cp[0]
            t5 = cp[5] - cp[4]
            d1, d5 = float(np.hypot(*t0)), float(np.hypot(*t5))
            u0, u5 = t0 / d1, t5 / d5
            shape.append([d1, d5, float((cp[2] - cp[1]) @ u0), float((cp[4] - cp[3]) @ u5)])
            if k == 0:
                joints.append([cp[0, 0], cp[0, 1], math.atan2(u0[1], u0[0]),
                               float(sg.start_curvature)])
            joints.append([cp[5, 0], cp[5, 1], math.atan2(u5[1], u5[0]), float(sg.end_curvature)])
        j = np.array(joints)
        j[:, 2] = np.unwrap(j[:, 2])
        return cls(j, np.array(shape))

    def segments(self) -> list:
        """The quintic Beziers of the chain."""
        from ..geometry import QuinticBezier

        return [QuinticBezier(quintic_points(self.joints[i], self.joints[i + 1], *self.shape[i]))
                for i in range(self.n_segments)]


def split_segments(segments: Sequence, pieces: Sequence[int]) -> list:
    """Cut segment i into ``pieces[i]`` curves at equal parameter steps (de
    Casteljau: the same curve, so the chain stays C2)."""
    from ..geometry import QuinticBezier

    out = []
    for sg, m in zip(segments, pieces):
        cp = np.asarray(sg.control_points, dtype=float)
        rest = cp
        for k in range(int(m), 1, -1):
            left, rest = _de_casteljau(rest, 1.0 / k)
            out.append(QuinticBezier(left))
        out.append(QuinticBezier(rest))
    return out


def _de_casteljau(cp: np.ndarray, lam: float) -> tuple[np.ndarray, np.ndarray]:
    rows = [cp]
    while len(rows[-1]) > 1:
        r = rows[-1]
        rows.append((1.0 - lam) * r[:-1] + lam * r[1:])
    left = np.array([r[0] for r in rows])
    right = np.array([r[-1] for r in rows[::-1]])
    return left, right


@dataclass
class RefineResult:
    """Outcome of :func:`refine_chain`.

    Attributes
    ----------
    chain : FreeChain
        The best feasible chain evaluated (the start when nothing better was found).
    time : float
        Its objective, s.
    time_start : float
        The start's objective, s.
    n_eval : int
        Profiles evaluated.
    n_iter : int
        SLSQP iterations.
    message : str
    runtime_s : float
    failures : dict
        Exception name -> number of evaluations that raised it.
    """

    chain: FreeChain
    time: float
    time_start: float
    n_eval: int
    n_iter: int
    message: str
    runtime_s: float
    failures: dict = field(default_factory=dict)


def gradient_groups(n: int, closed: bool, spacing: int) -> list[list[int]]:
    """Segments that share a finite-difference evaluation of the gradient.

    Parameters
    ----------
    n : int
        Number of segments (owners of parameters), 0 .. n-1.
    closed : bool
        Whether the chain is a closed lap (distance counted around it).
    spacing : int
        Least distance, in segments, between two members of one group.

    Returns
    -------
    list of list of int
        Every segment in exactly one group; greedy colouring, in order.
    """
    colour: list[list[int]] = []
    for o in range(n):
        for members in colour:
            gap = min(abs(o - m) for m in members)
            if closed:
                gap = min(gap, min(n - abs(o - m) for m in members))
            if gap >= spacing:
                members.append(o)
                break
        else:
            colour.append([o])
    return colour


class _JointProblem:
    """The refinement's problem: the chain's parameters as one vector
    (:data:`N_SLOTS` per owner, scaled; owner o holds the shape of segment
    o and the state of joint o + 1), their bounds, and the evaluations of
    the lap time and the slacks, remembered by parameter vector, with their
    grouped finite-difference gradients.

    Every evaluation that can be timed and keeps each slack above its floor
    (0, or the start's value where that is below 0: a start that keeps its
    corridor only by the dense check; one floor for all would let a
    clearance sink to the worst curvature slack) is recorded in `feasible`,
    and the fastest in `best_t`, `best_x`.
    """

    def __init__(self, chain: FreeChain, timer, slacks, *, closed: bool,
                 end_line: np.ndarray | None, length_scale: float, kappa_max: float,
                 eps: float, group_spacing: int):
        n = self.n = chain.n_segments
        self.timer, self.slacks_of, self.closed, self.eps = timer, slacks, closed, eps
        self.kappa_max, self.w = kappa_max, length_scale
        j_ref = self.j_ref = chain.joints.copy()
        self.chords = np.maximum(np.hypot(*np.diff(j_ref[:, :2], axis=0).T), 1e-9)
        # joint o+1 free (all: the start is not an owner's)
        self.free_joint = np.ones(n, dtype=bool)
        # x layout: per owner, 8 slots; slots of fixed things are pinned by bounds.
        lo = self.lo = np.zeros((n, N_SLOTS))
        hi = self.hi = np.zeros((n, N_SLOTS))
        x0 = self.x0 = np.zeros((n, N_SLOTS))
        for o in range(n):
            j = j_ref[o + 1]
            if self.free_joint[o]:
                lo[o, :4] = [-2.0, -2.0, -0.6, -1.0]
                hi[o, :4] = [2.0, 2.0, 0.6, 1.0]
                x0[o, 3] = float(np.clip(j[3] / kappa_max, -1.0, 1.0))
                lo[o, 3] = min(-1.0, x0[o, 3])
                hi[o, 3] = max(1.0, x0[o, 3])
            else:
                x0[o, 3] = j[3] / kappa_max
                lo[o, 3] = hi[o, 3] = x0[o, 3]
            if o == n - 1 and not closed and end_line is not None:
                lo[o, 1] = hi[o, 1] = 0.0  # along the line only (slot 0), see unpack
            sh = chain.shape[o] / self.chords[o]
            x0[o, 4:] = sh
            lo[o, 4:] = [min(0.02, sh[0]), min(0.02, sh[1]), min(-0.5, sh[2]), min(-0.5, sh[3])]
            hi[o, 4:] = [max(1.0, sh[0]), max(1.0, sh[1]), max(1.0, sh[2]), max(1.0, sh[3])]
        self.line = None if end_line is None else np.asarray(end_line, dtype=float)
        self.cache: dict[bytes, tuple[float, np.ndarray | None, np.ndarray]] = {}
        self.failures: dict[str, int] = {}
        self.best_t, self.best_x = math.inf, None
        self.feasible: list[tuple[float, np.ndarray]] = []
        self.floor = 0.0  # set by evaluate_start
        self.n_eval = 0
        self.n_sl = None
        self.groups = gradient_groups(n, closed, group_spacing)
        # credit[g][j]: the member of group g nearest to segment j
        self.credit = []
        for members in self.groups:
            d = np.abs(np.arange(n)[:, None] + 0.5 - (np.array(members)[None, :] + 1.0))
            if closed:
                d = np.minimum(d, n - d)
            self.credit.append(np.array(members)[np.argmin(d, axis=1)])

    def unpack(self, xv: np.ndarray) -> FreeChain:
        """The chain at the parameter vector xv."""
        n, j_ref, line, w, kappa_max = self.n, self.j_ref, self.line, self.w, self.kappa_max
        xv = xv.reshape(n, N_SLOTS)
        joints = j_ref.copy()
        for o in range(n):
            if not self.free_joint[o]:
                continue
            j = joints[o + 1]
            if o == n - 1 and not self.closed and line is not None:
                j[:2] = j_ref[o + 1, :2] + w * xv[o, 0] * line
            else:
                j[:2] = j_ref[o + 1, :2] + w * xv[o, :2]
            j[2] = j_ref[o + 1, 2] + xv[o, 2]
            j[3] = xv[o, 3] * kappa_max
        if self.closed:
            joints[0, :2] = joints[n, :2]
            joints[0, 2] = joints[n, 2] - (j_ref[n, 2] - j_ref[0, 2])
            joints[0, 3] = joints[n, 3]
        shape = xv[:, 4:] * self.chords[:, None]
        return FreeChain(joints, shape)

    def evaluate(self, xv: np.ndarray):
        """(lap time s, time per segment s or None where it cannot be
        timed, slacks) at xv."""
        n = self.n
        key = xv.tobytes()
        if key in self.cache:
            return self.cache[key]
        self.n_eval += 1
        try:
            segs = self.unpack(xv).segments()
            sl = [np.asarray(self.slacks_of(i, sg), dtype=float) for i, sg in enumerate(segs)]
            sl = np.concatenate(sl)
            per = np.asarray(self.timer(segs), dtype=float)
            if per.shape != (n,) or not np.all(np.isfinite(per)):
                raise InfeasibleProfileError("the path could not be timed")
        except (GeometryError, InfeasibleProfileError, MintrajError, FloatingPointError,
                ZeroDivisionError, np.linalg.LinAlgError) as exc:
            self.failures[type(exc).__name__] = self.failures.get(type(exc).__name__, 0) + 1
            per = None
            sl = np.full(self.n_sl if self.n_sl is not None else n, -1.0)
        if self.n_sl is None:
            self.n_sl = sl.size
        total = float(per.sum()) if per is not None else math.inf
        if per is not None and bool(np.all(sl >= self.floor - ACCEPT_TOLERANCE)):
            self.feasible.append((total, xv.copy()))
            if total < self.best_t:
                self.best_t, self.best_x = self.feasible[-1]
        self.cache[key] = (total, per, sl)
        return self.cache[key]

    def evaluate_start(self) -> float:
        """Evaluate the start x0: its lap time (s), which is returned; the
        slacks' floors (the start's values where they are below 0); and the
        start as the best point where no evaluation was feasible.  Raises
        InfeasibleProfileError where the start cannot be timed."""
        x_start = self.x0.reshape(-1)
        t_start, per0, sl0 = self.evaluate(x_start)
        if per0 is None:
            raise InfeasibleProfileError("the refinement's start cannot be timed")
        self.floor = np.minimum(0.0, sl0)
        if self.best_x is None:
            self.best_t, self.best_x = t_start, x_start.copy()
        return t_start

    def gradients(self, xv: np.ndarray, penalty: float):
        """The lap time's gradient (an untimed point costs `penalty` s) and
        the slacks' Jacobian at xv, by grouped finite differences."""
        n, lo, hi, eps, closed = self.n, self.lo, self.hi, self.eps, self.closed
        t0, p0, s0 = self.evaluate(xv)
        per_seg = s0.size // n
        g = np.zeros((n, N_SLOTS))
        jac = np.zeros((s0.size, n, N_SLOTS))
        for slot in range(N_SLOTS):
            for gi, members in enumerate(self.groups):
                movable = [o for o in members if lo[o, slot] < hi[o, slot]]
                if not movable:
                    continue
                xp = xv.reshape(n, N_SLOTS).copy()
                steps = {}
                for o in movable:
                    h = eps if xp[o, slot] + eps <= hi[o, slot] else -eps
                    xp[o, slot] += h
                    steps[o] = h
                t1, p1, s1 = self.evaluate(xp.reshape(-1))
                for o, h in steps.items():
                    if p1 is None or p0 is None:
                        g[o, slot] = (penalty - (t0 if p0 is not None else penalty)) / h
                    else:
                        g[o, slot] = float((p1 - p0)[self.credit[gi] == o].sum()) / h
                    rows = [o, (o + 1) % n] if closed else [o] + ([o + 1] if o + 1 < n else [])
                    for r in rows:
                        sl = slice(r * per_seg, (r + 1) * per_seg)
                        jac[sl, o, slot] = (s1[sl] - s0[sl]) / h
        return g.reshape(-1), jac.reshape(s0.size, -1)


def refine_chain(
    chain: FreeChain,
    timer: Callable[[list], np.ndarray],
    slacks: Callable[[int, object], np.ndarray],
    *,
    closed: bool,
    end_line: np.ndarray | None = None,
    length_scale: float,
    kappa_max: float,
    max_iter: int = 40,
    ftol: float = 1e-5,
    eps: float = 1e-3,
    group_spacing: int = 6,
    progress: Callable[[int, float], None] | None = None,
    verify: Callable[[list], bool] | None = None,
    n_verify: int = 10,
) -> RefineResult:
    """Optimise all parameters of `chain` together (see the module notes).

    Parameters
    ----------
    chain : FreeChain
        The start (n segments).
    timer : callable
        ``timer(segments) -> (n,) array``: the time spent on each segment, s,
        of one speed profile over the whole path; raises a MintrajError
        when the path cannot be timed.
    slacks : callable
        ``slacks(i, segment) -> array`` (>= 0 when acceptable) of segment i,
        of a length that does not depend on the segment.  Where a slack of
        the start is below 0 (a start that keeps its corridor by a dense
        check, not by the slacks' safety), that value is the slack's bound
        instead, so that the start counts as feasible.
    closed : bool
        The chain is a lap: its last joint is its first, one shared state
        that is optimised too (a flying lap).  Otherwise the first joint
        stays where it is (a standing start).
    end_line : (2,) array, optional
        Unit direction of the line the last joint of an open chain must stay
        on (an open track's end line, or the start line of a standing lap);
        its heading and curvature are free.  None: the last joint is free.
    length_scale : float
        Scale of the joint positions' parameters, m (e.g. the track width).
    kappa_max : float
        Bound and scale of the joints' |curvature|, 1/m.
    max_iter, ftol, eps
        SLSQP iterations, tolerance on the objective (s) and finite-difference
        step on the scaled parameters.
    group_spacing : int
        Owners perturbed together are at least `group_spacing` segments
        apart; each segment's change is credited to the nearest perturbed
        owner (owner o sits at joint o + 1, between segments o and o + 1).
    progress : callable, optional
        ``progress(iteration, best_time_s)``.
    verify : callable, optional
        ``verify(segments) -> bool``, a dense check of a chain (the slacks
        sample it).  The result is then the fastest of the `n_verify`
        fastest feasible chains evaluated that it accepts, or the start.
    n_verify : int
        How many of the fastest feasible chains `verify` sees at most.

    Returns
    -------
    RefineResult
    """
    t_begin = time.perf_counter()
    if closed and not np.allclose(chain.joints[0, [0, 1, 3]], chain.joints[-1, [0, 1, 3]],
                                  atol=1e-9):
        raise GeometryError("a closed chain must end in the state it starts from")
    problem = _JointProblem(chain, timer, slacks, closed=closed, end_line=end_line,
                            length_scale=length_scale, kappa_max=kappa_max, eps=eps,
                            group_spacing=group_spacing)
    lo, hi, evaluate = problem.lo, problem.hi, problem.evaluate
    x_start = problem.x0.reshape(-1)
    t_start = problem.evaluate_start()
    penalty = 2.0 * t_start
    scale = t_start
    jac_cache: dict[bytes, tuple] = {}

    def grads(xv):
        key = xv.tobytes()
        if key not in jac_cache:
            jac_cache.clear()
            jac_cache[key] = problem.gradients(np.array(xv, dtype=float), penalty)
        return jac_cache[key]

    def fun(xv):
        t, per, _ = evaluate(np.array(xv, dtype=float))
        return (t if per is not None else penalty) / scale

    def fun_jac(xv):
        return grads(xv)[0] / scale

    def cons(xv):
        # SLSQP's steps end on their linearised constraints, a hair outside
        # the true ones: aim a millimetre inside the bound
        return evaluate(np.array(xv, dtype=float))[2] - problem.floor - CONSTRAINT_BUFFER

    def cons_jac(xv):
        return grads(xv)[1]

    iters = {"k": 0}

    def callback(xk):
        iters["k"] += 1
        if progress is not None:
            progress(iters["k"], problem.best_t)

    bounds = list(zip(lo.reshape(-1), hi.reshape(-1)))
    message = ""
    try:
        res = minimize(fun, x_start, jac=fun_jac, method="SLSQP", bounds=bounds,
                       constraints=[{"type": "ineq", "fun": cons, "jac": cons_jac}],
                       options={"maxiter": max_iter, "ftol": ftol / scale},
                       callback=callback)
        message = str(res.message)
        evaluate(np.clip(res.x, lo.reshape(-1), hi.reshape(-1)))
    except (ValueError, FloatingPointError) as exc:  # pragma: no cover - scipy internals
        message = f"optimiser stopped: {exc}"
    best_t, x_best = problem.best_t, problem.best_x
    if verify is not None:
        # The slacks sample the curves, and where the start met its corridor
        # only by the dense check they may sink to the start's values: the
        # fastest chain is kept only if the dense check accepts it.
        best_t, x_best = t_start, x_start
        for total, xv in sorted(problem.feasible, key=lambda e: e[0])[:n_verify]:
            if total >= t_start:
                break
            if verify(problem.unpack(xv).segments()):
                best_t, x_best = total, xv
                break
    return RefineResult(chain=problem.unpack(x_best), time=min(best_t, t_start),
                        time_start=t_start, n_eval=problem.n_eval, n_iter=iters["k"],
                        message=message, runtime_s=time.perf_counter() - t_begin,
                        failures=problem.failures)
