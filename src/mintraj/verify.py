"""Independent check of a trajectory by finite differences of its positions.

The check uses only the trajectory's arc length s(t) (via ``at_time``) and the
path geometry x(s), y(s), heading(s): it differentiates the positions
x(t), y(t) numerically on a fixed time grid and projects velocity,
acceleration and jerk on the path's tangent and normal.  It does not use the
profile's own v, a or jerk arrays, so it catches limits broken between knots.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import ArgumentError
from .limits import Limits
from .trajectory import Trajectory
from .validation import as_positive

__all__ = ["ELLIPSE_TOL", "SPEED_TOL", "TrajectoryCheck", "check_trajectory"]

#: How far above 1 the check may find v/v_max (the speed is differentiated
#: once, so it is nearly exact) ...
SPEED_TOL = 1e-6
#: ... and the ellipse values (second and third differences of positions:
#: their truncation error at 1 ms steps reaches a few 1e-4 on tight curves).
ELLIPSE_TOL = 0.0025


@dataclass(frozen=True)
class TrajectoryCheck:
    """Largest normalised values along a trajectory (1.0 = at the limit).

    The ellipse values are those of the limits themselves (paper eq. 2), not
    their squares: ``sqrt((a_R/a_r_max)^2 + (a_T/a_t_max)^2)``, so that 1.01
    means 1 % over the limit, as for the speed.

    Attributes
    ----------
    speed : float
        max v / v_max.
    accel : float
        max of sqrt((a_R/a_r_max)^2 + (a_T/a_t_max)^2).
    jerk : float
        max of sqrt((j_R/j_r_max)^2 + (j_T/j_t_max)^2).
    t_speed, t_accel, t_jerk : float
        Times (s) where these maxima occur.
    dt : float
        The time step of the finite differences, s.
    samples : int
        Number of time samples.
    """

    speed: float
    accel: float
    jerk: float
    t_speed: float
    t_accel: float
    t_jerk: float
    dt: float
    samples: int

    def ok(self, speed_tol: float = SPEED_TOL, ellipse_tol: float = ELLIPSE_TOL) -> bool:
        """True if all three are within the limits up to the tolerances
        (``speed <= 1 + speed_tol``, each ellipse value ``<= 1 + ellipse_tol``)."""
        return (
            self.speed <= 1.0 + speed_tol
            and self.accel <= 1.0 + ellipse_tol
            and self.jerk <= 1.0 + ellipse_tol
        )

    def as_dict(self) -> dict:
        """Plain dict (for JSON output)."""
        return {
            "max_speed_ratio": self.speed,
            "max_accel_ellipse": self.accel,
            "max_jerk_ellipse": self.jerk,
            "t_max_speed_s": self.t_speed,
            "t_max_accel_s": self.t_accel,
            "t_max_jerk_s": self.t_jerk,
            "check_dt_s": self.dt,
        }


def check_trajectory(traj: Trajectory, limits: Limits | None = None,
                     dt: float = 1e-3) -> TrajectoryCheck:
    """Check speed, acceleration and jerk limits by finite differences.

    Parameters
    ----------
    traj : Trajectory
        The motion to check.
    limits : Limits, optional
        Default: the trajectory's own limits.
    dt : float, optional
        Time step of the finite differences, s (default 1 ms).

    Returns
    -------
    TrajectoryCheck

    Raises
    ------
    ArgumentError
        If `traj` is not a Trajectory, no Limits are given or known, or
        `dt` is not a finite number > 0 (or gives more than 20 million
        samples).

    Notes
    -----
    Positions are sampled at t_k = k dt on [0, duration] and, to give the
    stencils values beyond the ends, continued with the end states (speed,
    acceleration and jerk held).  Velocity and acceleration use central
    differences, jerk the 4-point central third difference; each is
    projected on the path tangent and normal at the sample.  A finite
    difference averages its derivative over the stencil (at most 4 dt), which
    is why a limit that holds everywhere also holds for the differences.
    """
    if not isinstance(traj, Trajectory):
        raise ArgumentError(f"check_trajectory checks a mintraj.Trajectory, got "
                            f"{type(traj).__name__}")
    lim = limits if limits is not None else traj.limits
    if not isinstance(lim, Limits):
        raise ArgumentError(f"check_trajectory needs limits (a mintraj.Limits), got "
                            f"{type(lim).__name__}")
    dt = as_positive(dt, "check time step dt")
    T = traj.duration
    n = int(math.floor(T / dt)) + 1
    if n > 20_000_000:
        raise ArgumentError(f"check time step dt = {dt!r} s gives too many samples")
    tg = np.arange(n) * dt
    st = traj.at_time(tg)
    path = traj.path
    s = np.asarray(st.s)
    x, y, hd, _, _ = path.evaluate(np.clip(s, 0.0, float(path.length)))
    # Continue beyond both ends with the end states, so that stencils exist.
    pad = 2
    end0 = traj.at_time(0.0)
    end1 = traj.at_time(float(tg[-1]))
    tau = np.arange(1, pad + 1) * dt

    def extend(state, sign):
        # position along the tangent line from the end state (3rd order)
        ds = sign * (state.v * tau) + 0.5 * state.a_t * tau**2
        c, sn = math.cos(state.heading), math.sin(state.heading)
        return state.x + ds * c, state.y + ds * sn

    xb, yb = extend(end0, -1.0)
    xe, ye = extend(end1, 1.0)
    X = np.concatenate([xb[::-1], x, xe])
    Y = np.concatenate([yb[::-1], y, ye])
    # Interior stencils only: the padded points are an approximation.
    i = np.arange(pad, pad + n)
    vx = (X[i + 1] - X[i - 1]) / (2 * dt)
    vy = (Y[i + 1] - Y[i - 1]) / (2 * dt)
    ax = (X[i + 1] - 2 * X[i] + X[i - 1]) / dt**2
    ay = (Y[i + 1] - 2 * Y[i] + Y[i - 1]) / dt**2
    jx = (X[i + 2] - 2 * X[i + 1] + 2 * X[i - 1] - X[i - 2]) / (2 * dt**3)
    jy = (Y[i + 2] - 2 * Y[i + 1] + 2 * Y[i - 1] - Y[i - 2]) / (2 * dt**3)
    c, sn = np.cos(hd), np.sin(hd)
    speed = np.hypot(vx, vy)
    a_t = ax * c + ay * sn
    a_r = -ax * sn + ay * c
    j_t = jx * c + jy * sn
    j_r = -jx * sn + jy * c
    sp = speed / lim.v_max
    ae = np.hypot(a_t / lim.a_t_max, a_r / lim.a_r_max)
    je = np.hypot(j_t / lim.j_t_max, j_r / lim.j_r_max)
    # The stencils reaching past the ends use the continuation; judge the
    # jerk only where its stencil lies inside [0, T].
    jin = slice(2, n - 2) if n > 4 else slice(0, 0)
    ain = slice(1, n - 1) if n > 2 else slice(0, 0)
    ks, ka = int(np.argmax(sp)), int(np.argmax(ae[ain])) + 1 if n > 2 else 0
    kj = int(np.argmax(je[jin])) + 2 if n > 4 else 0
    return TrajectoryCheck(
        speed=float(sp[ks]),
        accel=float(ae[ka]) if n > 2 else 0.0,
        jerk=float(je[kj]) if n > 4 else 0.0,
        t_speed=float(tg[ks]),
        t_accel=float(tg[ka]),
        t_jerk=float(tg[kj]),
        dt=dt,
        samples=n,
    )
