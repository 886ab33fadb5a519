"""The refined racetrack mode: the paper's result, cut finer and optimised as a whole.

:func:`refine_racetrack` takes a :class:`RacetrackResult` of the paper's
receding horizon and

1. cuts every segment into `split` curves at equal parameter steps (the
   same path, C2; the new joints get gates at the nearest centerline point,
   so the corridor slacks look at the right stretch of the track), so that
   long segments get joints of their own where the corridor needs them;
2. optimises all segments' parameters together for the lap time with
   :func:`mintraj.optimize.refine.refine_chain`: each segment a general
   quintic (the construction's P2 and P3 freed along their lines), the
   objective one verified speed profile over the whole lap (the two-step
   profile at the search step), the corridor and curvature slacks of every
   segment as constraints;
3. times the result like the paper mode (the final step, the optimisation
   stage, the same start) and checks it against the limits and the corridor.

On a flying lap the objective times the lap as
:mod:`mintraj.scenarios.racetrack.lap` does (lead-in, lap and lead-out from
rest, all three built from the candidate lap), so the line state is part of
the problem, and the line joint is shared by the lap's two ends and
optimised too.
"""

from __future__ import annotations

import time
from typing import Callable

import numpy as np

from ...optimize.gates import Gate
from ...optimize.refine import FreeChain, refine_chain, split_segments
from .lap import lead_in, lead_out, time_lap
from .sampling import motion_steps
from .segmentation import Segmentation

__all__ = ["refine_racetrack"]


def _gates_for(seg: Segmentation, joints: np.ndarray, old_index: dict[int, int]) -> tuple:
    """Gates at the joints: the segmentation's own where a joint came from one,
    else at the nearest sample of the smooth centerline between its neighbours."""
    cl = seg.centerline
    gates = []
    for j in range(len(joints)):
        if j in old_index:
            gates.append(seg.gates[old_index[j]])
            continue
        prev = max(k for k in old_index if k < j)
        nxt = min(k for k in old_index if k > j)
        s0, s1 = seg.gates[old_index[prev]].s, seg.gates[old_index[nxt]].s
        sel = np.flatnonzero((cl.s > s0) & (cl.s < s1))
        d = np.hypot(*(cl.points[sel] - joints[j, :2]).T)
        i = int(sel[np.argmin(d)])
        gates.append(Gate(point=cl.points[i], heading=float(cl.heading[i]),
                          w_right=float(cl.w_right[i]), w_left=float(cl.w_left[i]),
                          s=float(cl.s[i]), curvature=float(cl.curvature[i])))
    return tuple(gates)


def refine_racetrack(result, *, split: int = 2, max_iter: int = 40, ftol: float = 1e-5,
                     group_spacing: int = 6,
                     progress: Callable[[str], None] | None = None):
    """Refine a paper-mode result (see the module notes).

    Parameters
    ----------
    result : RacetrackResult
        A result of :func:`mintraj.scenarios.racetrack.study.run_racetrack`.
    split : int
        Curves per paper segment (>= 1).
    max_iter, ftol, group_spacing
        Settings of :func:`mintraj.optimize.refine.refine_chain` (SLSQP
        iterations per round, tolerance in s, grouping of the gradients).
    progress : callable, optional
        ``progress(text)`` after each SLSQP iteration.

    Returns
    -------
    RacetrackResult
        The refined lap; ``extra["refine"]`` holds the paper mode's lap time
        and what the refinement did.
    """
    from ...validation import as_count
    from ...geometry import Path
    from ...profile import min_time_profile
    from ...verify import check_trajectory
    from .study import (RacetrackResult, corridor_slacks, default_bounds, dense_clearance,
                        segment_end_times)

    as_count(split, "split")
    t_begin = time.perf_counter()
    track, limits = result.track, result.limits
    start = result.extra["final_profile"]["start"]
    flying = start == "flying"
    v_end = result.extra["final_profile"]["v_end"]
    seg0 = result.segmentation
    bounds = default_bounds(seg0, result.margin)
    steps = motion_steps(limits, bounds.kappa_max)
    segments = split_segments(result.path.segments, [split] * len(result.path.segments))
    chain = FreeChain.from_segments(segments)
    gates = _gates_for(seg0, chain.joints, {split * k: k for k in range(len(seg0.gates))})
    seg = Segmentation(track=track, centerline=seg0.centerline, gates=gates,
                       closed=seg0.closed)
    slacks = corridor_slacks(seg, result.margin, bounds, steps)

    def slack(i, sg):
        return slacks(i, [sg])

    width = float(np.mean(track.w_right + track.w_left))
    if flying:
        kw = dict(v_start=0.0, a_start=0.0, v_end=None, a_end=None)
    else:
        kw = dict(v_start=0.0, a_start=0.0, v_end=v_end, a_end=None if v_end is None else 0.0)

    def timer(segs):
        # a flying lap: from rest on the lead-in, the lap, the lead-out (see lap.py)
        before = lead_in(segs, limits) if flying else []
        after = lead_out(segs, limits) if flying else []
        path = Path(before + list(segs) + after, check=False)
        traj = min_time_profile(path, limits, ds=steps.search, polish=False, **kw)
        ends = segment_end_times(path, traj)
        ends = np.concatenate([[0.0], ends])[len(before):len(before) + len(segs) + 1]
        return np.diff(ends)

    def report(k, best):
        if progress is not None:
            progress(f"refine: iteration {k}, lap {best:.3f} s")

    res = refine_chain(chain, timer, slack, closed=flying,
                       end_line=None if flying else gates[-1].right,
                       length_scale=width, kappa_max=bounds.kappa_max,
                       max_iter=max_iter, ftol=ftol, group_spacing=group_spacing,
                       progress=report,
                       verify=lambda segs: dense_clearance(slacks, segs, steps.check)
                       >= result.margin)
    rounds = [{"time_start_s": res.time_start, "time_s": res.time, "evaluations": res.n_eval,
               "iterations": res.n_iter, "message": res.message, "failures": res.failures}]
    chain = res.chain

    final_segments = chain.segments()
    path = Path(final_segments, check=True)
    traj, timing = time_lap(final_segments, limits, start=start, ds=steps.final, v_end=v_end,
                            closed=track.closed)
    min_clear = dense_clearance(slacks, final_segments, steps.check)
    report_chk = check_trajectory(traj, limits)
    runtime = time.perf_counter() - t_begin
    extra = {
        "final_profile": {"ds_m": steps.final, "v_end": timing.v_end, "a_end": timing.a_end,
                          **timing.as_dict()},
        "refine": {"paper_total_time_s": round(result.total_time_s, 6),
                   "paper_runtime_s": round(result.runtime_s, 3),
                   "split": split, "segments": len(final_segments),
                   "refine_runtime_s": round(runtime, 3), "rounds": rounds},
    }
    return RacetrackResult(
        track=track, segmentation=seg, chain=result.chain, path=path, trajectory=traj,
        segment_times_s=segment_end_times(path, traj), n_seg=result.n_seg,
        n_free=result.n_free, margin=result.margin, min_clearance=min_clear,
        check=report_chk, runtime_s=result.runtime_s + runtime, limits=limits, extra=extra)
