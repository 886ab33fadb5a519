"""Receding-horizon optimisation of a chain of construction Beziers through gates.

Segment i of the chain is one quintic Bezier built by the paper's
construction (eqs. 9-17) from the joint on gate i to the joint on gate i+1;
consecutive segments share the joint's position, heading and curvature, so
the path is C2 (curvature-continuous) by construction.

Per segment the free parameters are ``d1, d5`` (``n_free=2``; the end joint
comes from a heuristic) or ``d1, d5, p5, phi5, kappa5`` (``n_free=5``).  A
window of ``n_seg`` segments is optimised together for the travel time; the
first segment of the window is kept and the window moves on by one segment,
warm-started from the previous window (paper section 6.1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Callable, Sequence

import numpy as np

from ..errors import ArgumentError, GeometryError, MintrajError
from ..geometry import Path, QuinticBezier
from ..validation import as_count
from ..limits import Limits
from .gates import Gate, Joint
from .refine import split_segments
from .travel_time import OutsideBuildableRegion, TravelTimeProblem, minimize_travel_time

__all__ = ["ChainBounds", "ChainResult", "SegmentMemo", "build_chain", "optimize_chain", "WindowReport"]

#: guess(i, joint_i) -> (joint_{i+1}, d1_i, d5_i): a heuristic for segment i.
Guess = Callable[[int, Joint], tuple[Joint, float, float]]
#: slacks(i0, segments, extra=0.0) -> array: constraint slacks (>= 0 ok) of segments i0, i0+1, ...
Slacks = Callable[[int, Sequence], np.ndarray]


def build_chain(gates: Sequence[Gate], joints: Sequence[Joint], d1: Sequence[float],
                d5: Sequence[float]) -> list:
    """Build the construction Beziers of consecutive gates.

    Parameters
    ----------
    gates : sequence of Gate, length n+1
    joints : sequence of Joint, length n+1 (one on each gate)
    d1, d5 : sequences of float, length n
        Distances |P0 P1| and |P4 P5| of each segment, m (> 0).

    Returns
    -------
    list of QuinticBezier

    Raises
    ------
    GeometryError
        When a segment cannot be constructed (e.g. the two lines that locate
        P3 are parallel) or a distance is not positive.
    """
    from ..geometry import QuinticBezier

    segs = []
    for i in range(len(gates) - 1):
        a, b = joints[i], joints[i + 1]
        ga, gb = gates[i], gates[i + 1]
        if not (d1[i] > 0.0 and d5[i] > 0.0):
            raise GeometryError(f"segment {i}: d1={d1[i]!r} and d5={d5[i]!r} must be > 0")
        segs.append(
            QuinticBezier.from_construction(
                a.point(ga), a.heading(ga), float(d1[i]), a.kappa,
                b.point(gb), b.heading(gb), float(d5[i]), b.kappa,
            )
        )
    return segs


@dataclass(frozen=True)
class ChainBounds:
    """Box of the free parameters.

    Parameters
    ----------
    p : callable
        ``p(gate) -> (low, high)``: allowed joint positions on a gate.
    phi_max : float
        Largest |heading relative to the gate tangent|, rad.
    kappa_max : float
        Largest |joint curvature|, 1/m.
    d_min, d_max : float
        Range of d1 and d5 as fractions of the distance between the two gates' points.
    """

    p: Callable[[Gate], tuple[float, float]]
    phi_max: float = math.radians(60.0)
    kappa_max: float = 3.0
    d_min: float = 0.05
    d_max: float = 0.9


@dataclass
class WindowReport:
    """What one window of the receding horizon did."""

    first_segment: int
    n_segments: int
    time_start: float
    time: float
    feasible: bool
    n_eval: int
    runtime_s: float


@dataclass
class ChainResult:
    """Outcome of :func:`optimize_chain`.

    Attributes
    ----------
    joints : list of Joint (n+1)
    d1, d5 : (n,) arrays, m
    segments : list of QuinticBezier (n)
    windows : list of WindowReport
    feasible : bool
        Every kept segment met its slacks.
    """

    joints: list
    d1: np.ndarray
    d5: np.ndarray
    segments: list
    windows: list = field(default_factory=list)
    feasible: bool = True


def _lookahead_segment(gates: Sequence[Gate], guess: Guess, i: int, joint: Joint):
    """The heuristic's segment i from `joint` (a fixed look-ahead for timing only)."""
    nxt, g1, g5 = guess(i, joint)
    return build_chain(gates[i:i + 2], [joint, nxt], [g1], [g5])[0]


class SegmentMemo:
    """The segments a window's search has built, by their parameters.

    A finite-difference gradient perturbs one parameter at a time, which
    changes one or two of a window's segments (and its look-ahead only when
    the window's last joint moves); the others are the same curves as at
    the base point.  Building each curve once per window also lets the
    curves' own caches (their uniform samples, their corridor slacks) be
    shared by every evaluation that contains them.

    A curve that the search's profile step `ds` cannot follow (somewhere
    its radius of curvature is shorter than the step, see
    :func:`_follow_slack`) is refused like one the construction refuses:
    its search time would mean nothing, and the speed profile's passes
    along such near-cusps are the slowest calls of a search by far.  The
    search sees why: each window segment's follow slack is one of the
    window's constraints, so a search started on such a curve (a heuristic
    guess can be one) has a gradient to leave it by.
    """

    def __init__(self, gates: Sequence[Gate], guess: Guess, ds: float):
        self.gates = gates
        self.guess = guess
        self.ds = float(ds)
        self.built: dict[tuple, object] = {}
        self.follow: dict[int, float] = {}

    def checked(self, key: tuple, make: Callable[[], object], check: bool = True):
        """The curve remembered under `key` (built by `make` the first
        time); `check`: raise OutsideBuildableRegion if the search step
        cannot follow it."""
        got = self.built.get(key)
        if got is None:
            seg = make()
            slack, h, k = _follow_slack(seg, self.ds)
            self.follow[id(seg)] = slack
            refused = None if slack >= 0.0 else OutsideBuildableRegion(
                f"the search step {h:.3g} m cannot follow this curve: its curvature reaches "
                f"{k:.4g} 1/m (radius {1.0 / k:.3g} m)", shortfall=-slack)
            got = self.built[key] = (seg, refused)
        if check and got[1] is not None:
            raise got[1]
        return got[0]

    def follow_slacks(self, segments: Sequence) -> np.ndarray:
        """The follow slacks (m, :func:`_follow_slack`) of `segments`, built by this memo."""
        return np.array([self.follow[id(seg)] for seg in segments], dtype=np.float64)

    def refuse(self, segments: Sequence, path) -> None:
        """Raise OutsideBuildableRegion, carrying `path` (whose slacks
        include the follow slacks), if the search step cannot follow one
        of `segments` (built by this memo unchecked)."""
        if not len(segments):
            return
        follow = self.follow_slacks(segments)
        bad = int(np.argmin(follow))
        if follow[bad] < 0.0:
            raise OutsideBuildableRegion(
                f"the search step cannot follow curve {bad} of the window "
                f"(follow slack {follow[bad]:.3g} m)", shortfall=-float(follow[bad]), path=path)

    def segment(self, i: int, a: Joint, b: Joint, d1: float, d5: float, check: bool = True):
        """Segment i from joint `a` to `b`; `check`: refuse it where the
        search step cannot follow it (the kept segment of a window is
        taken as the search left it, checked densely later)."""
        return self.checked((i, a, b, float(d1), float(d5)),
                             lambda: build_chain(self.gates[i:i + 2], [a, b], [d1], [d5])[0],
                             check)

    def chain(self, i0: int, joints: Sequence[Joint], d1: Sequence[float],
              d5: Sequence[float], check: bool = True) -> list:
        return [self.segment(i0 + w, joints[w], joints[w + 1], d1[w], d5[w], check)
                for w in range(len(joints) - 1)]

    def lookahead(self, i: int, joint: Joint, check: bool = True):
        return self.checked(("lookahead", i, joint),
                             lambda: _lookahead_segment(self.gates, self.guess, i, joint), check)


def _follow_slack(segment, ds: float) -> tuple[float, float, float]:
    """How well the search's samples of `segment` follow it: ``h (1 - k h)``
    (m, >= 0 where they do), the step h and the largest |curvature| k.

    h is the step of the search's profile (m; it samples a curve in
    ``max(8, ceil(L / ds))`` equal steps), k (1/m) the largest |curvature|
    at those samples and where the parametric speed has its minima (a
    near-cusp's spike lies there, narrower than any step, and the final
    profile's sampling finds it).  Where k h > 1 the radius of curvature is
    shorter than the step: the curve turns through more than a radian
    between two samples, and a sampled speed profile there describes no
    motion of the curve."""
    n = max(8, math.ceil(segment.length / ds - 1e-9))
    local, values = segment.uniform_samples(n)
    h = float(local[-1]) / n
    k = float(np.max(np.abs(values[3])))
    if isinstance(segment, QuinticBezier):
        k = max(k, float(np.max(np.abs(segment.curvature(segment.speed_critical_parameters())))))
    if not math.isfinite(k):
        return -math.inf, h, k
    return h * (1.0 - k * h), h, k


def _chord(gates: Sequence[Gate], i: int) -> float:
    return float(np.hypot(*(gates[i + 1].point - gates[i].point)))


@dataclass
class _Window:
    """One receding-horizon window: segments `idx` (k .. k + h - 1), their
    chords (m), the heuristic's (end joint, d1, d5) of each, the search's
    start x0 (scaled parameters) and bounds, and the curves built for it."""

    k: int
    idx: list
    chords: np.ndarray
    heur: list
    x0: np.ndarray
    lo: list
    hi: list
    memo: SegmentMemo

    @property
    def h(self) -> int:
        return len(self.idx)


@dataclass
class _RecedingHorizon:
    """What every window of :func:`optimize_chain` shares: its settings, and
    the chain kept so far (joints, and the kept segments)."""

    gates: Sequence[Gate]
    limits: Limits
    n_free: int
    guess: Guess
    slacks: Slacks | None
    n_slacks_per_segment: int
    bounds: ChainBounds
    ds: float
    max_iter: int
    eps: float
    ftol: float
    initial: tuple | None
    lookahead: bool
    search_repairs: int | None
    end: Joint | None
    joints: list = field(default_factory=list)
    kept: list = field(default_factory=list)

    @property
    def n(self) -> int:
        return len(self.gates) - 1

    @property
    def per(self) -> int:
        return 2 if self.n_free == 2 else 5

    @property
    def ksc(self) -> float:
        return max(self.bounds.kappa_max, 1e-9)

    def open(self, k: int, h: int, warm: dict) -> _Window:
        """Window k of h segments and the search's start: the previous
        window's result where it has one (`warm`), else `initial`'s
        segment, else the heuristic's."""
        n, per, ksc, bounds, end, initial = (self.n, self.per, self.ksc, self.bounds, self.end,
                                             self.initial)
        idx = list(range(k, k + h))
        chords = np.array([_chord(self.gates, i) for i in idx])
        # The heuristic's segments (their end joints are the chain's when n_free == 2),
        # each guessed from where the start point's previous segment ends: a new
        # segment from the heuristic after warm-started ones then continues their
        # last joint, as the previous window's look-ahead did, instead of a
        # heuristic joint elsewhere.  (Under `initial`, or on the gate of a fixed
        # `end`, the new segment is not the look-ahead; making the look-ahead
        # follow those too moved laps both ways: benchmarks/RESULTS_racetrack.md.)
        heur: list[tuple[Joint, float, float]] = []
        j = self.joints[k]
        x0, lo, hi = [], [], []
        memo = SegmentMemo(self.gates, self.guess, self.ds)
        for w, i in enumerate(idx):
            nxt, g1, g5 = self.guess(i, j)
            if end is not None and i == n - 1:
                nxt = end
            heur.append((nxt, g1, g5))
            heuristic = np.array([g1 / chords[w], g5 / chords[w]] +
                                 ([nxt.p, nxt.phi, nxt.kappa / ksc] if per == 5 else []))
            if i in warm:
                xi = warm[i].copy()
            elif initial is not None:
                ij, i1, i5 = initial
                nj = ij[i + 1] if per == 5 else nxt
                xi = np.array([i1[i] / chords[w], i5[i] / chords[w]] +
                              ([nj.p, nj.phi, nj.kappa / ksc] if per == 5 else []))
                # The initial chain's segment keeps its own d1, d5 and end
                # joint, but starts where the window's previous segment now
                # ends; re-anchored there it can fold into a curve the search
                # step cannot follow, and a start no evaluation can time
                # leaves the window's search nothing to work from.  Then
                # the heuristic's segment from that joint is the start: the
                # curve the previous window was timed with as its look-ahead.
                try:
                    memo.segment(i, j, nj, i1[i], i5[i])  # refuses what the step cannot follow
                except (MintrajError, FloatingPointError, ZeroDivisionError):
                    xi = heuristic
            else:
                xi = heuristic
            if per == 5 and end is not None and i == n - 1:
                xi[2:] = [end.p, end.phi, end.kappa / ksc]
            j = Joint(float(xi[2]), float(xi[3]), float(xi[4]) * ksc) if per == 5 else nxt
            x0.extend(xi)
            lo += [bounds.d_min, bounds.d_min]
            hi += [bounds.d_max, bounds.d_max]
            if per == 5 and end is not None and i == n - 1:
                lo += list(xi[2:])
                hi += list(xi[2:])
            elif per == 5:
                pl, ph = bounds.p(self.gates[i + 1])
                lo += [pl, -bounds.phi_max, -1.0]
                hi += [ph, bounds.phi_max, 1.0]
        return _Window(k, idx, chords, heur, np.array(x0), lo, hi, memo)

    def unpack(self, window: _Window, x: np.ndarray) -> tuple[list, list, list]:
        """The window's joints (from the kept chain's last), d1 and d5 (m)
        at the scaled parameters x."""
        per, ksc = self.per, self.ksc
        js = [self.joints[window.k]]
        a1, a5 = [], []
        for w, i in enumerate(window.idx):
            xi = x[w * per:(w + 1) * per]
            a1.append(xi[0] * window.chords[w])
            a5.append(xi[1] * window.chords[w])
            if per == 5:
                js.append(Joint(float(xi[2]), float(xi[3]), float(xi[4]) * ksc))
            else:
                js.append(window.heur[w][0])
        return js, a1, a5

    def search(self, window: _Window, extra: float, pre_from: int, v0: float, a0: float):
        """The window's search with its slacks tightened by `extra` (m),
        timed from (v0 m/s, a0 m/s^2) at the start of kept segment
        `pre_from`.  Returns (result, problem, build)."""
        k, h, memo, n, slacks = window.k, window.h, window.memo, self.n, self.slacks
        prefix = self.kept[pre_from:k]
        look = self.lookahead and k + h < n

        def build(x, check=True):
            js, a1, a5 = self.unpack(window, x)
            segs = list(prefix) + memo.chain(k, js, a1, a5, check=False)
            if look:
                segs.append(memo.lookahead(k + h, js[-1], check=False))
            path = Path(segs, check=False)
            if check:
                memo.refuse(segs[len(prefix):], path)
            return path

        def slack_fn(path, x, npre=len(prefix), h=h):
            out = slacks(k, path.segments[npre:npre + h], extra=extra)
            if look:
                # The window's end state must let the next segment leave the joint
                # inside: the look-ahead's first slack (its start) counts too.
                out = np.concatenate([out, slacks(k + h, path.segments[npre + h:], extra=extra)[:1]])
            return np.concatenate([out, memo.follow_slacks(path.segments[npre:])])

        prob = TravelTimeProblem(
            build=build,
            limits=self.limits,
            slacks=slack_fn if slacks is not None else None,
            n_slacks=((self.n_slacks_per_segment + 1) * h + 2 * int(look)) if slacks is not None
            else 0,
            v_start=v0,
            a_start=a0,
            v_end=None,
            a_end=None,
            ds=self.ds,
            search_repairs=self.search_repairs,
            # a window's profile is not the final one (the study times
            # the whole path once more)
            polish=False,
        )
        res = minimize_travel_time(prob, window.x0, list(zip(window.lo, window.hi)),
                                   max_iter=self.max_iter, eps=self.eps, ftol=self.ftol)
        return res, prob, build

    def worst_clearance(self, window: _Window, x: np.ndarray, verify) -> float:
        """The dense check of what the window keeps at x (m, < 0: outside):
        its first segment and, where the window holds more, the first
        quarter (in the curve parameter) of the next one, whose start the
        kept end joint fixes."""
        k, memo = window.k, window.memo
        js, a1, a5 = self.unpack(window, x)
        worst = float(verify(k, memo.segment(k, js[0], js[1], a1[0], a5[0], check=False)))
        if window.h > 1:
            nxt = memo.segment(k + 1, js[1], js[2], a1[1], a5[1], check=False)
            head = split_segments([nxt], [4])[0]
            worst = min(worst, float(verify(k + 1, head)))
        return worst

    def entry_profile(self, best_path, prob, prefix_from: int):
        """The two-step profile of the window's best path, from which the
        next window's entry state is read, and the kept segment it starts
        at; (None, 0) where neither it nor the kept chain from rest can be
        timed."""
        from ..profile import min_time_profile

        try:
            # the two-step profile, as the windows' objective: the optimisation
            # stage belongs to the final profile only
            traj = min_time_profile(best_path, self.limits, v_start=prob.v_start,
                                    a_start=prob.a_start, v_end=None, a_end=None, ds=self.ds,
                                    polish=False)
            return traj, prefix_from
        except MintrajError:
            # A state inside one verified profile is not always a start the
            # verified profile accepts (its repairs may lower the speed limit
            # closer ahead than the state can brake for).  Kept as it is, the
            # entry state would stay where it is for every later window (whose
            # paths all hold the same stretch), with ever longer prefixes and
            # no window result verified; so the state at the next cut comes
            # from the kept path timed from rest instead.
            try:
                return min_time_profile(Path(self.kept[:prefix_from] + list(best_path.segments),
                                             check=False), self.limits, v_start=0.0,
                                        a_start=0.0, v_end=None, a_end=None, ds=self.ds,
                                        polish=False), 0
            except MintrajError:
                return None, 0


def optimize_chain(
    gates: Sequence[Gate],
    start: Joint,
    limits: Limits,
    *,
    n_seg: int,
    n_free: int,
    guess: Guess,
    slacks: Slacks | None = None,
    n_slacks_per_segment: int = 0,
    bounds: ChainBounds,
    ds: float = 0.03,
    prefix_segments: int = 2,
    max_iter: int = 40,
    eps: float = 2e-3,
    ftol: float = 1e-4,
    progress: Callable[[int, int, float], None] | None = None,
    initial: tuple[Sequence[Joint], Sequence[float], Sequence[float]] | None = None,
    verify: Callable[[int, object], float] | None = None,
    lookahead: bool = False,
    search_repairs: int | None = 0,
    end: Joint | None = None,
) -> ChainResult:
    """Optimise a chain of construction Beziers through `gates` in a receding horizon.

    Parameters
    ----------
    gates : sequence of Gate
        n+1 gates bounding n segments.
    start : Joint
        Fixed joint on the first gate.
    limits : Limits
    n_seg : int
        Segments optimised together in each window (>= 1).
    n_free : {2, 5}
        Free parameters per segment: (d1, d5) or (d1, d5, p5, phi5, kappa5).
    guess : callable
        Heuristic ``guess(i, joint_i) -> (joint_{i+1}, d1_i, d5_i)``; gives the
        end joints when ``n_free == 2`` and the start point of new segments.
    slacks : callable, optional
        ``slacks(i0, segments, extra=0.0) -> array`` of constraint slacks (>= 0
        feasible) of the window's segments, `n_slacks_per_segment` values per
        segment; `extra` (m) tightens them.
    verify : callable, optional
        ``verify(i, segment) -> worst slack`` (m), a dense check of each kept
        segment; when negative the window is searched again with `extra`
        increased by the violation (up to three times).
    bounds : ChainBounds
    ds : float
        Profile step during the search, m.
    prefix_segments : int
        Kept segments before a window that its speed profile includes (so
        that the window sees how fast it is entered); the profile starts at
        rest at the path start when there are no more kept segments than
        this, otherwise from the speed and acceleration of the previous
        window's profile at the prefix start.
    max_iter, eps, ftol
        SLSQP settings (iterations, finite-difference step on scaled
        parameters, objective tolerance in s).
    progress : callable, optional
        ``progress(segments_done, n_segments, best_time_s)`` after each window.
    lookahead : bool
        Time each window with the heuristic's next segment appended (built
        from the window's end joint by `guess`, fixed, not optimised), so that
        a window's free end does not buy exit speed that the following turn
        cannot use.  Of its slacks only the first counts (for
        CorridorSlacks: the clearance of its first chunk), so that the
        window's end joint leaves the next segment room to start inside.
        Windows that end at the last gate have nothing to append.
    search_repairs : int or None
        Objective of the window searches (see
        :class:`mintraj.optimize.travel_time.TravelTimeProblem`): the
        unverified first pass of the profile (0, default), after at most k
        repairs (k), or the verified profile (None).  Each window's result
        is timed with the verified profile either way.
    initial : (joints, d1, d5), optional
        Start the search from this chain instead of the heuristic (the joints
        are used when ``n_free == 5``; the first joint must equal `start`).
    end : Joint, optional
        Fix the joint on the last gate (e.g. to `start` on a lap that must be
        C2 across its start line); default free (``n_free == 5``) or the
        heuristic's (``n_free == 2``).

    Returns
    -------
    ChainResult
    """
    if n_free not in (2, 5):
        raise ArgumentError(f"n_free must be 2 or 5, got {n_free!r}")
    as_count(n_seg, "n_seg")
    n = len(gates) - 1
    if n < 1:
        raise ArgumentError(f"need at least two gates, got {len(gates)}")
    horizon = _RecedingHorizon(gates, limits, n_free, guess, slacks, n_slacks_per_segment,
                               bounds, ds, max_iter, eps, ftol, initial, lookahead,
                               search_repairs, end, joints=[start])
    per = horizon.per
    joints, kept = horizon.joints, horizon.kept
    d1 = np.zeros(n)
    d5 = np.zeros(n)
    windows: list[WindowReport] = []
    all_ok = True
    # Warm start: x per segment index (scaled), from the previous window.
    warm: dict[int, np.ndarray] = {}
    state_v, state_a = 0.0, 0.0  # entering the prefix
    prefix_from = 0
    best_total = math.nan

    for k in range(n):
        h = min(n_seg, n - k)
        window = horizon.open(k, h, warm)
        res, prob, build = horizon.search(window, 0.0, prefix_from, state_v, state_a)
        if not math.isfinite(res.time_start) and prefix_from > 0:
            # The entry state does not suit this window: time it from rest at the start.
            prefix_from, state_v, state_a = 0, 0.0, 0.0
            res, prob, build = horizon.search(window, 0.0, prefix_from, state_v, state_a)
        if verify is not None and slacks is not None:
            # The search samples the curves; check the kept segment densely and, if it
            # still leaves the corridor between samples, search again with more margin.
            extra = 0.0
            for _attempt in range(3):
                worst = horizon.worst_clearance(window, res.x, verify)
                if worst >= 0.0:
                    break
                extra += -worst + 2e-3
                res, prob, build = horizon.search(window, extra, prefix_from, state_v, state_a)
            else:
                res = replace(res, feasible=False)
        all_ok &= res.feasible
        js, a1, a5 = horizon.unpack(window, res.x)
        joints.append(js[1])
        d1[k], d5[k] = a1[0], a5[0]
        kept.append(window.memo.segment(k, js[0], js[1], a1[0], a5[0], check=False))
        for w, i in enumerate(window.idx[1:], start=1):
            warm[i] = res.x[w * per:(w + 1) * per].copy()
        windows.append(WindowReport(k, h, res.time_start, res.time, res.feasible, res.n_eval,
                                    res.runtime_s))
        # Entry state of the next window's prefix, from this window's best profile.
        traj, from_segment = horizon.entry_profile(build(res.x, check=False), prob, prefix_from)
        if traj is not None:
            best_total = float(traj.duration)
            new_from = max(0, k + 1 - prefix_segments)
            if new_from > prefix_from or from_segment < prefix_from:
                s_cut = float(np.sum([sg.length for sg in kept[from_segment:new_from]]))
                v_cut = float(np.interp(s_cut, traj.s, traj.v))
                a_cut = float(np.interp(s_cut, traj.s, traj.a_t))
                state_v, state_a, prefix_from = v_cut, a_cut, new_from
        else:
            # keep the previous entry state (the next window falls back if
            # needed); the progress report must not repeat an old window's time
            best_total = math.nan
        if progress is not None:
            progress(k + 1, n, best_total)
    return ChainResult(joints=joints, d1=d1, d5=d5, segments=kept, windows=windows,
                       feasible=all_ok)
