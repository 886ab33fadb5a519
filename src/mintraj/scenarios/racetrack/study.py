"""The racetrack study of the paper's section 6.1 (Table 1, figures 6-11).

:func:`run_racetrack` optimises one path through a track for a given
``n_seg`` (segments per receding-horizon window) and ``n_free`` (free
construction parameters per segment), then times the whole final path with
one minimum-time, jerk-limited profile (start and end at rest) and reads the
segment times from it.  :func:`run_table` runs the six combinations of
Table 1.  :mod:`.report` writes the results.

Notes on the method and on Table 1
----------------------------------
Two additions to the paper's receding horizon (both on by default):

* Look-ahead.  A window's profile ends free (no end speed), so a window
  alone prefers end states that leave the window fast, even when the next
  turn must brake that speed away again; with one segment per window this
  made N_free = 5 slower than N_free = 2 (12.1 s against 11.3 s on the
  default track).  Each window is therefore timed with the heuristic's next
  segment appended (fixed, built from the window's end joint; its start must
  be inside the corridor), a cheap estimate of what the end state costs
  afterwards.  Windows that reach the last gate need none.
* Curvature slacks.  The search times paths at ``ds_opt`` (3 cm); a curve
  with a near-cusp (a curvature spike narrower than that) looks fast there
  and is very slow when the final path is timed at 5 mm.  |curvature| <=
  2 x the joints' curvature bound is therefore a constraint of the search
  at the corridor check's sample points.

Search objective.  The windows are searched with the unverified first pass
of the speed profile (:mod:`mintraj.profile.search`): on the candidate paths
it is 0.1-0.3 % optimistic on average, and, unlike the verified profile (whose
repairs switch on and off from one candidate to the next), smooth in the
parameters, which suits SLSQP's finite-difference gradients.  Each window's
chosen point and the final path are timed with the verified profile.

Table 1 on the default track (paper limits; :func:`run_table` searches each
window to convergence: 30 SLSQP iterations, ftol 1e-6 s; main's profile at
5d9c0eb), total times in s::

    N_seg   N_free=2  N_free=5
    1        11.27     10.51
    2        11.26     10.36
    3        11.26     10.31

N_free = 5 is faster than N_free = 2 for every N_seg, and along N_seg the
N_free = 5 column falls, (3, 5) fastest, as in the paper; so it is with a
single run's settings (15 iterations, ftol 1e-4 s: (2, 5) 10.42 s, (3, 5)
10.32 s) and at 30 iterations with ftol 1e-4 s (10.39 / 10.37 s).  The
margin of (3, 5) over (2, 5) is not robust, though: with the profile
kernels of main 6c22ed9 the same search gave (2, 5) 10.36 s and (3, 5)
10.54 s at ftol 1e-4 s, 10.47 / 10.41 s at 1e-6 s.  Each window is a local
search from a warm start, a 15-parameter window ends in a different local
optimum when the objective or the tolerance changes slightly, and the
receding horizon carries that choice on.  With N_free = 2 the end joints
are fixed by the heuristic and only d1, d5 are free, so a longer window has
little to trade: the column is level within 0.03 s.  The paper's N_free = 2
rows fall more, which we cannot check (its heuristic and track are not
given exactly).

Earlier states, for the record: with the kernels of main 4588dfa (30
iterations, ftol 1e-4 s), 11.29 / 10.59, 11.27 / 10.37, 11.28 / 10.31; with the verified profile as the
search objective and 15 iterations, 11.30 / 10.91, 11.38 / 10.69, 11.32 /
10.83 (and 10.90 s for (3, 5) with 30 iterations); without the look-ahead
and the curvature slacks, 11.32 / 11.93, 11.29 / 11.74, 11.26 / 10.80.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Callable

import numpy as np

from ...errors import ArgumentError, TrackError
from ...limits import PAPER_RACETRACK_LIMITS, Limits
from ...optimize.gates import Gate, Joint
from ...optimize.receding import ChainBounds, ChainResult, optimize_chain
from .corridor import CorridorSlacks
from .heuristics import Heuristic
from .lap import START_MODES, time_lap
from .sampling import Steps, motion_steps
from .segmentation import Segmentation, segment_track
from ...validation import as_count, as_finite, require_instance
from .track import Track

if TYPE_CHECKING:
    from ...verify import TrajectoryCheck

__all__ = [
    "PAPER_LIMITS",
    "RacetrackResult",
    "run_racetrack",
    "run_table",
    "run_continued",
]

#: The limits of the paper's section 6.1.
PAPER_LIMITS = PAPER_RACETRACK_LIMITS

#: The six (n_seg, n_free) combinations of Table 1, in the paper's order.
TABLE_RUNS = ((1, 2), (1, 5), (2, 2), (2, 5), (3, 2), (3, 5))


@dataclass
class RacetrackResult:
    """One optimised run on a track.

    Attributes
    ----------
    track : Track
    segmentation : Segmentation
    chain : ChainResult
        The optimised joints and distances.
    path : Path
        The final path (one quintic Bezier per segment).
    trajectory : Trajectory
        One profile over the whole path, from rest to rest (unless `v_end` says otherwise).
    segment_times_s : (n,) array
        Cumulative time at the end of each segment, s.
    n_seg, n_free : int
    margin : float
        Required clearance from the edges, m.
    min_clearance : float
        Smallest clearance of the final path from the edges (dense check), m.
    check : TrajectoryCheck
        The report of :func:`mintraj.verify.check_trajectory`.
    runtime_s : float
        Wall time of the optimisation and final profile, s.
    """

    track: Track
    segmentation: Segmentation
    chain: ChainResult
    path: object
    trajectory: object
    segment_times_s: np.ndarray
    n_seg: int
    n_free: int
    margin: float
    min_clearance: float
    check: TrajectoryCheck
    runtime_s: float
    limits: Limits = PAPER_LIMITS
    extra: dict = field(default_factory=dict)

    @property
    def total_time_s(self) -> float:
        """Travel time over the whole path, s."""
        return float(self.trajectory.duration)

    @property
    def inside(self) -> bool:
        """Whether the final path keeps the margin from both edges."""
        return self.min_clearance >= self.margin - 1e-9

    def summary(self) -> dict:
        """The facts of ``summary.json`` as a plain dict."""
        chk = self.check
        return {
            "track": self.track.name,
            "closed": self.track.closed,
            "n_segments": len(self.segment_times_s),
            "n_seg": self.n_seg,
            "n_free": self.n_free,
            "margin_m": self.margin,
            "limits": self.limits.as_dict(),
            "segment_times_s": [round(float(t), 6) for t in self.segment_times_s],
            "total_time_s": round(self.total_time_s, 6),
            "path_length_m": round(float(self.path.length), 6),
            "runtime_s": round(self.runtime_s, 3),
            "min_clearance_m": round(self.min_clearance, 6),
            "inside_corridor": self.inside,
            "all_windows_feasible": bool(self.chain.feasible),
            "max_speed_ratio": round(chk.speed, 6),
            "max_accel_ellipse": round(chk.accel, 6),
            "max_jerk_ellipse": round(chk.jerk, 6),
            "limits_ok": chk.ok(),
            "evaluations": int(sum(w.n_eval for w in self.chain.windows)),
            "final_profile": self.extra.get("final_profile"),
            "start": (self.extra.get("final_profile") or {}).get("start"),
            "line_speed_m_s": (self.extra.get("final_profile") or {}).get("line_speed_m_s"),
            "mode": "refined" if "refine" in self.extra else "paper",
            **({"refine": self.extra["refine"]} if "refine" in self.extra else {}),
        }


def default_bounds(seg: Segmentation, margin: float, safety: float = 0.005) -> ChainBounds:
    """Parameter box for a segmentation: positions keep `margin` from the edges."""

    def p_range(g: Gate) -> tuple[float, float]:
        need = margin + safety
        if g.w_right <= need or g.w_left <= need:
            if g.w_right + g.w_left <= 2 * need:
                raise TrackError(
                    f"track too narrow for margin {margin!r} m at s={g.s:.3g} m "
                    f"(widths {g.w_right:.3g} / {g.w_left:.3g} m)"
                )
        hi = 1.0 - need / g.w_right if g.w_right > 0 else 0.0
        lo = -(1.0 - need / g.w_left) if g.w_left > 0 else 0.0
        return (lo, hi)

    kmax = float(np.max(np.abs(seg.centerline.curvature)))
    # twice the centerline's sharpest turn, and at least one over the mean
    # width (a turn as tight as the corridor is wide), for gentle tracks
    width = float(np.mean(seg.track.w_right + seg.track.w_left))
    return ChainBounds(p=p_range, phi_max=math.radians(60.0),
                       kappa_max=max(2.0 * kmax, 1.0 / width))


def run_racetrack(
    track: Track,
    limits: Limits = PAPER_LIMITS,
    *,
    n_seg: int = 3,
    n_free: int = 5,
    margin: float = 0.0,
    segmentation: Segmentation | None = None,
    ds_opt: float | None = None,
    ds_final: float | None = None,
    max_iter: int = 15,
    ftol: float = 1e-4,
    prefix_segments: int = 2,
    lookahead: bool = True,
    v_end: float | None = 0.0,
    progress: Callable[[int, int, float], None] | None = None,
    search_repairs: int | None = 0,
    initial: "ChainResult | None" = None,
    start: str | None = None,
) -> RacetrackResult:
    """Optimise a minimum-time path through a track (paper section 6.1).

    Parameters
    ----------
    track : Track
    limits : Limits
        Kinematic limits (default: the paper's).
    n_seg : int
        Segments optimised together in each receding-horizon window (1, 2, 3 ...).
    n_free : {2, 5}
        Free parameters per segment: (d1, d5), or (d1, d5, p5, phi5, kappa5).
    margin : float
        Clearance kept from both edges, m (e.g. the robot's half-width).
    segmentation : Segmentation, optional
        Use these gates instead of :func:`segment_track` of the track.
    ds_opt, ds_final : float, optional
        Arc-length step of the profile during the search and of the final
        profile, m.  Default: from the motion's length scales
        (:func:`mintraj.scenarios.racetrack.sampling.motion_steps`; 3 cm and
        5 mm at the paper's limits).
    max_iter : int
        SLSQP iterations per window.  15 let the windows of up to 10
        parameters converge; those of (n_seg, n_free) = (3, 5) need 25-30
        on the default track (Table 1 uses 30), while on the aut lap 30
        change the lap time by +0.03 s at twice the cost.
    ftol : float
        SLSQP's tolerance on each window's travel time, s.
    prefix_segments : int
        Kept segments before each window that its profile includes (so the
        window sees how fast it is entered).
    lookahead : bool
        Time each window with the heuristic's next segment appended (fixed;
        see :func:`mintraj.optimize.receding.optimize_chain`).
    v_end : float or None
        Speed at the end of a standing start's final profile, m/s (0: stop;
        None: free).
    start : {"flying", "standing"}, optional
        "standing": from rest at the start gate to `v_end`; "flying" (closed
        tracks only): the path is C2 across the start line (its last joint
        is the first one, centred and along the centerline, kappa = 0), and
        the lap is timed with the same free state at both ends
        (:mod:`mintraj.scenarios.racetrack.lap`).  Default: flying on a
        closed track, standing on an open one.  The windows' searches time
        the first segments from rest either way.
    progress : callable, optional
        ``progress(segments_done, n_segments, window_time_s)``.
    search_repairs : int or None
        Objective of the window searches: the unverified first pass of the
        speed profile (0, default: cheap), after at most k repairs, or the
        verified profile (None).  Only the search uses it; the windows'
        results and the final path are timed with the verified profile.
    initial : ChainResult, optional
        Start each segment's search from this chain (e.g. the result of a
        run with a smaller window on the same segmentation) instead of the
        heuristic guess.

    Returns
    -------
    RacetrackResult

    Raises
    ------
    TrackError
        If the track is too narrow for the margin.
    ArgumentError
        If `track` is not a Track, `limits` not a Limits, or n_seg, n_free,
        margin or start is invalid.
    InfeasibleProfileError
        If the final path cannot be timed from rest to `v_end` (no fallback:
        the result is always the profile that was asked for).
    """
    from ...geometry import Path
    from ...verify import check_trajectory

    t0 = time.perf_counter()
    require_instance(track, "track", Track, "a racetrack Track")
    require_instance(limits, "limits", Limits, "a mintraj.Limits")
    start = _start_mode(track, start)
    seg, steps, slacks, chain = _search_chain(
        track, limits, n_seg=n_seg, n_free=n_free, margin=margin, segmentation=segmentation,
        ds_opt=ds_opt, max_iter=max_iter, ftol=ftol, prefix_segments=prefix_segments,
        lookahead=lookahead, progress=progress, search_repairs=search_repairs,
        initial=initial, start=start)
    ds_final = steps.final if ds_final is None else ds_final
    path = Path(chain.segments, check=True)
    traj, final_settings = _final_profile(path, limits, start, v_end, ds_final, track.closed)
    times = segment_end_times(path, traj)
    min_clear = dense_clearance(slacks, path.segments, steps.check)
    report = check_trajectory(traj, limits)
    return RacetrackResult(
        track=track,
        segmentation=seg,
        chain=chain,
        path=path,
        trajectory=traj,
        segment_times_s=times,
        n_seg=n_seg,
        n_free=n_free,
        margin=margin,
        min_clearance=min_clear,
        check=report,
        runtime_s=time.perf_counter() - t0,
        limits=limits,
        extra={"final_profile": final_settings},
    )


def _search_chain(track: Track, limits: Limits, *, n_seg: int, n_free: int, margin: float,
                  segmentation: Segmentation | None, ds_opt: float | None, max_iter: int,
                  ftol: float, prefix_segments: int, lookahead: bool,
                  progress: Callable[[int, int, float], None] | None,
                  search_repairs: int | None, initial: "ChainResult | None", start: str):
    """The receding-horizon search of :func:`run_racetrack` (arguments as
    there; `start` already resolved): (segmentation, steps, slacks, chain)."""
    if n_free not in (2, 5):
        raise ArgumentError(f"n_free must be 2 or 5, got {n_free!r}")
    as_count(n_seg, "n_seg")
    if as_finite(margin, "margin") < 0.0:
        raise ArgumentError(f"margin must be >= 0, got {margin!r} m")
    seg = segmentation if segmentation is not None else segment_track(track)
    bounds = default_bounds(seg, margin)
    steps = motion_steps(limits, bounds.kappa_max)
    ds_opt = steps.search if ds_opt is None else ds_opt
    heur = Heuristic(seg, bounds.p, phi_max=bounds.phi_max, kappa_max=bounds.kappa_max)
    slacks = corridor_slacks(seg, margin, bounds, steps)
    chain = optimize_chain(
        seg.gates,
        Joint(0.0, 0.0, 0.0),
        limits,
        n_seg=n_seg,
        n_free=n_free,
        guess=heur,
        slacks=slacks,
        n_slacks_per_segment=slacks.per_segment,
        bounds=bounds,
        ds=ds_opt,
        max_iter=max_iter,
        ftol=ftol,
        prefix_segments=prefix_segments,
        lookahead=lookahead,
        progress=progress,
        verify=slacks.verify,
        search_repairs=search_repairs,
        initial=None if initial is None else (initial.joints, initial.d1, initial.d5),
        end=Joint(0.0, 0.0, 0.0) if start == "flying" else None,
    )
    return seg, steps, slacks, chain


def corridor_slacks(seg: Segmentation, margin: float, bounds: ChainBounds,
                    steps: Steps) -> CorridorSlacks:
    """The corridor and curvature slacks of a run: points every
    ``steps.slack_spacing`` along the chords, windows padded by three of the
    widest half-widths (at least 1.5 m), curvature below twice the joints'
    bound, and a safety of the sag of such a curve between two points (5 mm
    at least, as at the paper's scale)."""
    tr = seg.track
    pad = max(1.5, 3.0 * float(max(tr.w_right.max(), tr.w_left.max())))
    kappa = 2.0 * bounds.kappa_max
    # the sag of the sharpest allowed curve between two slack points, at least 5 mm
    safety = max(0.005, kappa * steps.slack_spacing ** 2 / 8.0)
    return CorridorSlacks(seg, margin, spacing=steps.slack_spacing, pad=pad,
                          safety=safety, kappa_max=kappa)


def dense_clearance(slacks: CorridorSlacks, segments, spacing: float) -> float:
    """Smallest clearance of the segments from the resolved edges, m, each
    sampled every `spacing` metres or closer (segment i against its own
    stretch of the corridor, see :meth:`CorridorSlacks.verify`)."""
    return min(slacks.verify(i, sg, spacing=spacing) for i, sg in enumerate(segments)) + \
        slacks.user_margin


def _start_mode(track: Track, start: str | None) -> str:
    if start is None:
        return "flying" if track.closed else "standing"
    if start not in START_MODES:
        raise ArgumentError(f"start must be 'flying' or 'standing', got {start!r}")
    if start == "flying" and not track.closed:
        raise TrackError(f"track {track.name!r} is open: a flying lap needs a closed track")
    return start


def segment_end_times(path, traj) -> np.ndarray:
    """Time at the end of each segment of `path` along `traj`, s (the last is the duration)."""
    times = np.interp(np.asarray(path.joint_s[1:], dtype=float), np.asarray(traj.s),
                      np.asarray(traj.t))
    times[-1] = float(traj.duration)
    return times


def _final_profile(path, limits, start, v_end, ds, closed):
    """The verified profile of a result at step `ds` (m), as `start` says
    (see :func:`mintraj.scenarios.racetrack.lap.time_lap`); its settings are returned."""
    traj, timing = time_lap(path.segments, limits, start=start, ds=ds, v_end=v_end,
                            closed=closed)
    return traj, {"ds_m": ds, "v_end": timing.v_end, "a_end": timing.a_end, **timing.as_dict()}


#: SLSQP iterations per window and tolerance (s) in :func:`run_table`: enough
#: for every window size to converge, so that the table compares the window
#: sizes, not how far a fixed budget gets in 5 or 15 dimensions.
TABLE_MAX_ITER = 30
TABLE_FTOL = 1e-6


def _window_progress(progress: Callable[[str], None] | None, n_seg: int, n_free: int):
    """The receding horizon's per-window callback that reports through `progress`."""
    if progress is None:
        return None

    def report(finished: int, total: int, best: float) -> None:
        timed = (f"window time {best:.3f} s" if math.isfinite(best)
                 else "the window's profile failed")
        progress(f"N_seg={n_seg} N_free={n_free}: segment {finished}/{total}, {timed}")

    return report


def run_table(
    track: Track,
    limits: Limits = PAPER_LIMITS,
    *,
    margin: float = 0.0,
    runs=TABLE_RUNS,
    progress: Callable[[str], None] | None = None,
    max_iter: int = TABLE_MAX_ITER,
    ftol: float = TABLE_FTOL,
    continuation: bool = True,
    segmentation: Segmentation | None = None,
    **kwargs,
) -> list[RacetrackResult]:
    """Run the six combinations of Table 1 (or `runs`, a sequence of (n_seg, n_free)).

    Each run searches its windows with `max_iter` SLSQP iterations and
    tolerance `ftol` (s; defaults 30 and 1e-6, see TABLE_MAX_ITER, against 15
    and 1e-4 for a single run); other keyword arguments go to
    :func:`run_racetrack`.  With `continuation`, a run with N_seg > 1 starts
    its segments from the result of the run with N_seg - 1 and the same
    N_free (when that run came before it), instead of from the heuristic: a
    larger window then refines what the smaller one found rather than
    searching a larger space from scratch, where a local method can land in
    a worse optimum.  `segmentation` (default: :func:`segment_track` of the
    track) is shared by all runs.
    """
    seg = segment_track(track) if segmentation is None else segmentation
    out = []
    done: dict[tuple[int, int], RacetrackResult] = {}
    for n_seg, n_free in runs:
        cb = _window_progress(progress, n_seg, n_free)
        previous = done.get((n_seg - 1, n_free)) if continuation else None
        res = run_racetrack(track, limits, n_seg=n_seg, n_free=n_free, margin=margin,
                            segmentation=seg, progress=cb, max_iter=max_iter, ftol=ftol,
                            initial=None if previous is None else previous.chain, **kwargs)
        done[(n_seg, n_free)] = res
        out.append(res)
    return out


def run_continued(
    track: Track,
    limits: Limits = PAPER_LIMITS,
    *,
    n_seg: int = 3,
    n_free: int = 5,
    progress: Callable[[str], None] | None = None,
    **kwargs,
) -> RacetrackResult:
    """:func:`run_racetrack` with continuation: the runs with N_seg = 1, 2,
    ..., `n_seg` (same `n_free`) in turn, each started from the previous
    one's chain (see :func:`run_table`); returns the last, whose run time
    includes the searches before it.  Only the last chain is timed and
    checked as a result: the others are starting points (the same chains
    as :func:`run_table`'s rows).  Keyword arguments go to
    :func:`run_racetrack` (15 SLSQP iterations and ftol 1e-4 s a window
    unless given)."""
    as_count(n_seg, "n_seg")
    kwargs.setdefault("max_iter", 15)
    kwargs.setdefault("ftol", 1e-4)
    t0 = time.perf_counter()
    seg = kwargs.pop("segmentation", None)
    kwargs["segmentation"] = segment_track(track) if seg is None else seg
    kwargs["start"] = _start_mode(track, kwargs.get("start"))
    # the search's own arguments, with run_racetrack's defaults
    search = dict(margin=0.0, ds_opt=None, prefix_segments=2, lookahead=True,
                  search_repairs=0, initial=None)
    search.update((k, kwargs[k]) for k in list(search) + ["max_iter", "ftol", "segmentation",
                                                          "start"] if k in kwargs)
    for k in range(1, n_seg + 1):
        cb = _window_progress(progress, k, n_free)
        if k < n_seg:
            search["initial"] = _search_chain(track, limits, n_seg=k, n_free=n_free,
                                              progress=cb, **search)[3]
        else:
            kwargs["initial"] = search["initial"]
            res = run_racetrack(track, limits, n_seg=k, n_free=n_free, progress=cb, **kwargs)
    res.runtime_s = time.perf_counter() - t0
    return res
