"""A free-form reference lap by direct collocation: one NLP over the whole lap (CasADi + IPOPT).

No Bezier, no segments, no speed-profile algorithm: the path and its motion
are one optimal-control problem along a reference line (the "curvilinear"
racing-line formulation of lap-time optimisation, here with the paper's
point-mass kinematics and its elliptic acceleration and jerk limits).

Reference line
    the track's centerline smoothed by a Gaussian filter a fraction of the
    track's width wide (offset coordinates need normals that do not cross
    inside the corridor, so the line must turn no tighter than the track is
    wide), as a quintic spline so that its heading and curvature kappa_c are
    those of its own points.  The widths along its normals are measured
    against the corridor's own resolved edges (:meth:`Track.clearance`), at
    the grid's nodes and at the intervals' midpoints.
States at the nodes of a grid of step h along it
    n (lateral offset, m, positive to the left), chi (heading relative to
    the reference line, rad), v (speed, m/s), a (tangential acceleration,
    m/s^2), kappa (path curvature, 1/m);
inputs, constant on each interval
    u = dv^2/dt^2 (m/s^3) and sigma = dkappa/ds along the path (1/m^2);
dynamics (trapezoidal, with sf = g (1 - n kappa_c) / cos chi the path's
    length per unit of the grid's parameter, g the reference line's)
    dn/du = sf sin chi, dchi/du = kappa sf - kappa_c g, v^2 gains (a_k +
    a_k+1) ds_path over an interval, a gains u dt, kappa gains sigma
    ds_path, dt = 2 ds_path / (v_k + v_k+1);
limits at every node (the jerk ellipse with the input of both intervals
    that meet there), with j_T = u - v^3 kappa^2 and j_R = 3 v a kappa +
    v^3 sigma (the notes' kinematics): v <= v_max, (a/a_T)^2 + (v^2 kappa /
    a_R)^2 <= 1, (j_T/j_T,max)^2 + (j_R/j_R,max)^2 <= 1, and the offset
    (and the two nodes' mean at each midpoint) inside the widths less
    `margin` and `buffer`;
ends
    a closed track: every state periodic (a flying lap); an open one: rest,
    kappa = 0, on the centre of the start line along the track, and rest
    anywhere on the end line (mintraj's standing lap).

The objective is the sum of the intervals' dt.  The NLP's own lap time
enforces the limits at the nodes only, with inputs that switch only at
nodes, so it is not a bound either way; the line it finds (the points c +
n * normal at the nodes) is therefore interpolated by a quintic spline and
timed, checked and corridor-checked with mintraj's verified profile under
the same limits: that is the reference the benchmark compares with (a C2
path like any other, timed the same way as mintraj's laps).
:func:`nlp_reference_lap` keeps the fastest valid one of a few reference
line smoothings and interpolation spacings.
"""

from __future__ import annotations

import math
import time

import numpy as np
from scipy.interpolate import make_interp_spline

from mintraj.geometry import Path
from mintraj.scenarios.racetrack.segmentation import smooth_centerline

from .freeform_lap import interpolate_line


def solve_lap_nlp(track, limits, *, margin: float = 0.0, step: float = 0.1,
                  buffer: float = 0.002, smoothing: float | None = None, max_iter: int = 3000,
                  print_level: int = 0) -> dict:
    """Solve the collocation NLP (module notes) on `track` under `limits`.

    Parameters
    ----------
    track : Track
    limits : Limits
    margin : float
        Clearance kept from both edges, m.
    step : float
        Grid step along the centerline, m.
    buffer : float
        Extra clearance, m, for the line between the nodes and midpoints
        where the corridor is checked (and the spline through them).
    smoothing : float, optional
        Standard deviation, m, of the Gaussian filter that smooths the
        centerline into the reference line the offsets are measured from
        (default: a quarter of the mean track width).  The offset
        coordinates need normals that do not cross inside the corridor, so
        the reference line must turn no tighter than the track is wide; a
        ValueError where it leaves the corridor.
    max_iter : int
        IPOPT iteration limit.

    Returns
    -------
    dict
        ``time_s`` (the NLP's lap time), ``points`` ((N, 2) line points, m),
        ``status`` (IPOPT's return status), ``success``, ``runtime_s``,
        ``n_nodes``, and the node states ``v``, ``a``, ``kappa``, ``offset``.
    """
    import casadi as ca

    if smoothing is None:
        smoothing = 0.25 * float(np.mean(track.w_left + track.w_right))
    cl = smooth_centerline(track, position_window=smoothing)
    # the reference line: a quintic spline through the smoothed centerline,
    # so that its heading and curvature are those of its own points (the
    # smoothed centerline's curvature is filtered once more, and the line
    # would not bend as the dynamics say)
    pts = cl.points
    chord = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))])
    ref = make_interp_spline(chord, pts, k=5, bc_type="periodic" if track.closed else None)
    length = float(chord[-1])
    n_int = max(16, int(math.ceil(length / step)))
    s = np.linspace(0.0, length, n_int + 1)
    h = s[1] - s[0]
    cxy = ref(s)
    d1, d2 = ref(s, 1), ref(s, 2)
    g = np.hypot(d1[:, 0], d1[:, 1])  # m of centerline per m of the parameter
    theta = np.unwrap(np.arctan2(d1[:, 1], d1[:, 0]))
    kc = (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / g ** 3
    w_left = np.interp(s, cl.s * (length / cl.s[-1]), cl.w_left)
    w_right = np.interp(s, cl.s * (length / cl.s[-1]), cl.w_right)
    normal_left = np.column_stack([-np.sin(theta), np.cos(theta)])
    if not track.closed:
        # the ends on the track's own start and end lines (the corridor's)
        for k, j in ((0, 0), (-1, -1)):
            t = track.tangents[j]
            cxy[k] = track.centerline[j]
            normal_left[k] = [-t[1], t[0]]
    # the widths along these normals to the corridor's own (resolved) edges
    inner = slice(None) if track.closed else slice(1, -1)
    need = margin + buffer
    full = w_left + w_right
    w_left[inner], w_right[inner] = _widths(track, cxy[inner], normal_left[inner],
                                            full[inner] + need, need)
    if not track.closed:
        for k in (0, -1):
            w_left[k] -= need
            w_right[k] -= need
    if np.any(w_left + w_right <= 0.0):
        raise ValueError("the corridor is narrower than 2 * (margin + buffer) somewhere")
    # and at the intervals' midpoints, for the mean of the two nodes' offsets
    # (an edge's vertex can poke in between two nodes)
    sm = 0.5 * (s[:-1] + s[1:])
    dm = ref(sm, 1)
    normal_mid = np.column_stack([-dm[:, 1], dm[:, 0]]) / np.hypot(dm[:, 0], dm[:, 1])[:, None]
    w_left_mid, w_right_mid = _widths(track, ref(sm), normal_mid,
                                      0.5 * (full[:-1] + full[1:]) + need, need)

    vmax, AR, AT, JR, JT = (limits.v_max, limits.a_r_max, limits.a_t_max, limits.j_r_max,
                            limits.j_t_max)
    N = n_int + 1
    opti = ca.Opti()
    n = opti.variable(N)
    chi = opti.variable(N)
    v = opti.variable(N)
    a = opti.variable(N)
    kap = opti.variable(N)
    u = opti.variable(n_int)
    sig = opti.variable(n_int)
    KC = ca.DM(kc)
    G = ca.DM(g)

    sf = G * (1 - n * KC) / ca.cos(chi)
    dn = sf * ca.sin(chi)
    dchi = kap * sf - KC * G
    dsp = 0.5 * h * (sf[:-1] + sf[1:])
    dt = 2 * dsp / (v[:-1] + v[1:])
    opti.subject_to(n[1:] - n[:-1] == 0.5 * h * (dn[:-1] + dn[1:]))
    opti.subject_to(chi[1:] - chi[:-1] == 0.5 * h * (dchi[:-1] + dchi[1:]))
    opti.subject_to(v[1:] ** 2 - v[:-1] ** 2 == (a[:-1] + a[1:]) * dsp)
    opti.subject_to(a[1:] - a[:-1] == u * dt)
    opti.subject_to(kap[1:] - kap[:-1] == sig * dsp)

    opti.subject_to(opti.bounded(-ca.DM(w_right), n, ca.DM(w_left)))
    opti.subject_to(opti.bounded(-ca.DM(w_right_mid), 0.5 * (n[:-1] + n[1:]), ca.DM(w_left_mid)))
    opti.subject_to(1 - n * KC >= 0.1)
    opti.subject_to(opti.bounded(-1.2, chi, 1.2))
    opti.subject_to(opti.bounded(0.0, v, vmax))
    opti.subject_to(v[:-1] + v[1:] >= 1e-4)
    opti.subject_to((a / AT) ** 2 + (v ** 2 * kap / AR) ** 2 <= 1)
    for lo, hi in ((0, n_int), (1, N)):  # each interval's input at both of its nodes
        vk, ak, kk = v[lo:hi], a[lo:hi], kap[lo:hi]
        jt = u - vk ** 3 * kk ** 2
        jr = 3 * vk * ak * kk + vk ** 3 * sig
        opti.subject_to((jt / JT) ** 2 + (jr / JR) ** 2 <= 1)

    if track.closed:
        for x in (n, chi, v, a, kap):
            opti.subject_to(x[0] == x[-1])
    else:
        t0 = track.tangents[0]
        chi0 = math.atan2(t0[1], t0[0]) - theta[0]
        chi0 = (chi0 + math.pi) % (2 * math.pi) - math.pi
        opti.subject_to(n[0] == 0)
        opti.subject_to(chi[0] == chi0)
        for x in (v, a, kap):
            opti.subject_to(x[0] == 0)
        opti.subject_to(v[-1] == 0)
        opti.subject_to(a[-1] == 0)

    opti.minimize(ca.sum1(dt))

    # start: the centerline at a speed every limit allows
    v0 = np.minimum(vmax, np.sqrt(AR / np.maximum(np.abs(kc), 1e-9)))
    v0 = 0.6 * np.minimum(v0, (JT / np.maximum(kc ** 2, 1e-12)) ** (1 / 3))
    if not track.closed:
        v0 = np.minimum(v0, np.sqrt(0.5 * AT * np.minimum(s, length - s) + 1e-6))
    opti.set_initial(n, 0.0)
    opti.set_initial(chi, 0.0)
    opti.set_initial(v, v0)
    opti.set_initial(a, 0.0)
    opti.set_initial(kap, kc)
    opti.set_initial(u, 0.0)
    opti.set_initial(sig, np.diff(kc) / h)
    opti.solver("ipopt", {"print_time": False},
                {"max_iter": max_iter, "print_level": print_level, "sb": "yes", "tol": 1e-8,
                 "acceptable_tol": 1e-6, "mu_strategy": "adaptive"})
    t_begin = time.perf_counter()
    try:
        sol = opti.solve()
        get, success = sol.value, True
    except RuntimeError:
        get, success = opti.debug.value, False
    status = opti.stats()["return_status"]
    off = np.asarray(get(n)).ravel()
    return {
        "time_s": float(get(ca.sum1(dt))),
        "points": cxy + off[:, None] * normal_left,
        "status": status,
        "success": success,
        "runtime_s": time.perf_counter() - t_begin,
        "n_nodes": N,
        "v": np.asarray(get(v)).ravel(),
        "a": np.asarray(get(a)).ravel(),
        "kappa": np.asarray(get(kap)).ravel(),
        "offset": off,
    }


def _widths(track, base: np.ndarray, normal_left: np.ndarray, far: np.ndarray,
            need: float) -> tuple[np.ndarray, np.ndarray]:
    """Left and right widths (m, >= 0) at the base points along their unit
    left normals: how far each side keeps a clearance >= `need` (:func:`_reach`)."""
    return (np.maximum(_reach(track, base, normal_left, far, need), 0.0),
            np.maximum(_reach(track, base, -normal_left, far, need), 0.0))


def _reach(track, base: np.ndarray, direction: np.ndarray, far: np.ndarray,
           need: float) -> np.ndarray:
    """How far (m) from each base point along its unit direction the
    corridor's clearance first falls below `need` (at most `far`; -1 where
    the base point itself is closer than `need` to an edge): a march of 32
    steps to the first crossing, then bisection inside that step."""
    marks = np.linspace(0.0, 1.0, 33)[:, None] * far[None, :]  # (33, N)
    ok = np.stack([track.clearance(base + m[:, None] * direction) >= need for m in marks])
    first_bad = np.where(ok.all(axis=0), len(marks), np.argmin(ok, axis=0))
    cols = np.arange(len(base))
    lo = marks[np.maximum(first_bad - 1, 0), cols]
    hi = np.where(first_bad < len(marks), marks[np.minimum(first_bad, len(marks) - 1), cols], lo)
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        good = track.clearance(base + mid[:, None] * direction) >= need
        lo = np.where(good, mid, lo)
        hi = np.where(good, hi, mid)
    return np.where(first_bad == 0, -1.0, lo)


def nlp_line_path(track, points: np.ndarray, spacing: float) -> Path:
    """The NLP's line as a mintraj Path: a quintic spline through its points,
    about `spacing` metres apart (m; the nodes' own spacing would carry the
    discretisation's small errors into the curvature's derivative),
    periodic on a closed track; on an open one leaving the start along the
    track with kappa = 0, as mintraj's laps do, and ending straight."""
    d = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(points, axis=0).T))])
    m = max(8, int(round(d[-1] / spacing)))
    keep = np.unique(np.searchsorted(d, np.linspace(0.0, d[-1], m + 1)).clip(0, len(d) - 1))
    keep[-1] = len(d) - 1
    points = points[keep]
    if track.closed:
        return interpolate_line(points[:-1], True)
    return interpolate_line(points, False, start_tangent=track.tangents[0])


def nlp_reference_lap(track, limits, timer, *, margin: float = 0.0, step: float = 0.02,
                      smoothings=(0.25, 0.5, 0.75), spacings=(0.05, 0.1, 0.2, 0.4)) -> dict:
    """The fastest valid lap among the NLP's lines: one NLP per reference-line
    smoothing (times the mean track width; a smoothing whose reference line
    leaves the corridor is skipped), each line interpolated at each spacing
    (m) and timed by ``timer(path) -> (lap time s, limits kept, clearance m)``.

    Returns a dict: ``time_s`` (the fastest lap whose limits are kept and
    whose clearance is >= `margin`; inf if none), ``path``, ``nlp_time_s``
    (that NLP's own lap time), ``smoothing``, ``spacing``, ``runtime_s``
    (all the solves and timings) and ``tried`` (one line per variant).
    """
    t_begin = time.perf_counter()
    width = float(np.mean(track.w_left + track.w_right))
    best = {"time_s": math.inf, "path": None, "nlp_time_s": math.nan, "smoothing": None,
            "spacing": None}
    tried = []
    for share in smoothings:
        try:
            sol = solve_lap_nlp(track, limits, margin=margin, step=step,
                                smoothing=share * width)
        except ValueError as exc:
            tried.append(f"smoothing {share}: {exc}")
            continue
        tried.append(f"smoothing {share}: NLP {sol['time_s']:.3f} s ({sol['status']}, "
                     f"{sol['runtime_s']:.0f} s)")
        for spacing in spacings:
            path = nlp_line_path(track, sol["points"], spacing)
            try:
                t, ok, clear = timer(path)
            except Exception as exc:  # a variant the lap timing refuses is reported
                tried.append(f"  spacing {spacing}: {type(exc).__name__}: {exc}")
                continue
            tried.append(f"  spacing {spacing}: {t:.3f} s, limits {'kept' if ok else 'BROKEN'}, "
                         f"clearance {clear:.4f} m")
            if ok and clear >= margin and t < best["time_s"]:
                best = {"time_s": t, "path": path, "nlp_time_s": sol["time_s"],
                        "smoothing": share, "spacing": spacing}
    best["runtime_s"] = time.perf_counter() - t_begin
    best["tried"] = tried
    return best
