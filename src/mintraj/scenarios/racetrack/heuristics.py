"""The paper's heuristic initial guess for a racetrack segment (figure 5).

For segment i (from gate m_i to gate m_{i+1}): a line l is drawn from the
segment's first control point P0 through the inner edge of the corridor at
the end of the following segment (gate m_{i+2}; the last segment uses its own
end gate, and leaves it along the centerline tangent).  Where l meets m_{i+1} is the first guess of the end point P5
(clamped into the corridor), the direction of l relative to the centerline
tangent at C_{i+1} is phi5, the centerline curvature at C_{i+1} is kappa5,
and d1, d5 are a fixed fraction of |P0 P5|.

The construction does not guarantee that this guess is a usable curve: on
real tracks (e.g. the aut lap) the line l can point far off the corridor
and the resulting Bezier loops (tens of metres long, curvature ~1e3 1/m).
The speed profile rightly rejects such a path and the search, started
from a point it cannot time, keeps it.  So each guess is checked: it is
rejected when its length exceeds ``length_ratio`` times |P0 P5| or its
largest |curvature| exceeds ``curve_kappa_max`` (the corridor's curvature
bound), and the guess then falls back to a safe start that follows the
centerline: p5 = 0 (C_{i+1}), phi5 = 0 (along the centerline tangent),
kappa5 = the centerline curvature at C_{i+1} (clipped to ``kappa_max``),
and d1 = d5 = a fraction of the chord (the first of ``fallback_fractions``
that gives a usable curve).
"""

from __future__ import annotations

import math

import numpy as np

from ...geometry.angle import wrap_angle
from ...optimize.gates import Joint
from .segmentation import Segmentation

#: Curve parameters at which a guess's curvature is checked.
_LAM = np.linspace(0.0, 1.0, 201)

__all__ = ["Heuristic"]


class Heuristic:
    """Callable ``guess(i, joint_i) -> (joint_{i+1}, d1_i, d5_i)`` for a segmentation.

    Parameters
    ----------
    segmentation : Segmentation
    p_limit : callable
        ``p_limit(gate) -> (low, high)``: the allowed positions on a gate
        (the corridor less the margin).
    d_fraction : float
        d1 and d5 as a fraction of |P0 P5|.
    phi_max : float
        Largest |phi5| the guess may take, rad.
    kappa_max : float
        Largest |kappa5| the guess may take, 1/m.
    edge_fraction : float
        How far towards a clamped edge the guess goes (1 = onto the allowed
        limit); a little less leaves the curve room to bulge.
    """

    def __init__(self, segmentation: Segmentation, p_limit, d_fraction: float = 0.3,
                 phi_max: float = math.radians(60.0), kappa_max: float = 3.0,
                 edge_fraction: float = 0.8, length_ratio: float = 2.5,
                 curve_kappa_max: float | None = None,
                 fallback_fractions=(0.3, 0.2, 0.4, 0.1)):
        self.seg = segmentation
        self.p_limit = p_limit
        self.d_fraction = d_fraction
        self.phi_max = phi_max
        self.kappa_max = kappa_max
        self.edge_fraction = edge_fraction
        self.length_ratio = float(length_ratio)
        self.curve_kappa_max = 2.0 * kappa_max if curve_kappa_max is None else float(curve_kappa_max)
        self.fallback_fractions = tuple(float(f) for f in fallback_fractions)
        self.fallbacks: list[int] = []

    def usable(self, i: int, joint: Joint, nxt: Joint, d1: float, d5: float) -> bool:
        """Whether the guess (`nxt`, `d1`, `d5`) from `joint` gives a usable segment i.

        Usable: it can be constructed, is no longer than ``length_ratio``
        times its chord, and its |curvature| stays within ``curve_kappa_max``
        (at 201 parameters and at every local minimum of the parametric speed).
        """
        from ...geometry import QuinticBezier
        from ...errors import MintrajError

        ga, gb = self.seg.gates[i], self.seg.gates[i + 1]
        p0, p5 = joint.point(ga), nxt.point(gb)
        chord = float(np.hypot(*(p5 - p0)))
        if not (d1 > 0.0 and d5 > 0.0 and chord > 0.0):
            return False
        try:
            bz = QuinticBezier.from_construction(p0, joint.heading(ga), d1, joint.kappa,
                                                 p5, nxt.heading(gb), d5, nxt.kappa)
            length = float(bz.length)
            # the curvature at the local minima of the parametric speed too,
            # where a near-cusp's spike sits between any fixed samples
            kap = np.asarray(bz.curvature(np.concatenate([_LAM, bz.speed_critical_parameters()])),
                             dtype=float)
        except (MintrajError, FloatingPointError, ZeroDivisionError):
            return False
        if not (math.isfinite(length) and np.all(np.isfinite(kap))):
            return False
        return length <= self.length_ratio * chord and float(np.max(np.abs(kap))) <= self.curve_kappa_max

    def __call__(self, i: int, joint: Joint) -> tuple[Joint, float, float]:
        nxt, d1, d5 = self.paper_guess(i, joint)
        if self.usable(i, joint, nxt, d1, d5):
            return nxt, d1, d5
        self.fallbacks.append(i)
        gates = self.seg.gates
        gb = gates[i + 1]
        safe = Joint(0.0, 0.0, float(np.clip(gb.curvature, -self.kappa_max, self.kappa_max)))
        chord = float(np.hypot(*(safe.point(gb) - joint.point(gates[i]))))
        for f in self.fallback_fractions:
            if self.usable(i, joint, safe, f * chord, f * chord):
                return safe, f * chord, f * chord
        # No fraction gives a usable curve (the incoming joint itself is bad):
        # still the centerline start, which the search can move from.
        f = self.fallback_fractions[0]
        return safe, f * chord, f * chord

    def target(self, i: int) -> np.ndarray:
        """The inner edge point that line l of segment i passes through, m."""
        gates = self.seg.gates
        j = min(i + 2, len(gates) - 1)
        g = gates[j]
        lo, hi = self.p_limit(g)
        side = self.seg.inner_side(j)
        p = hi if side > 0 else lo
        return g.position(self.edge_fraction * p)

    def paper_guess(self, i: int, joint: Joint) -> tuple[Joint, float, float]:
        """The paper's figure-5 guess, unchecked (see the module docstring)."""
        gates = self.seg.gates
        ga, gb = gates[i], gates[i + 1]
        p0 = joint.point(ga)
        lo, hi = self.p_limit(gb)
        lo, hi = self.edge_fraction * lo, self.edge_fraction * hi
        direction = self.target(i) - p0
        if float(np.hypot(*direction)) < 1e-9:
            direction = gb.point - p0
        off = gb.intersect(p0, direction)
        p5 = 0.0 if off is None else float(np.clip(gb.offset_to_p(off), lo, hi))
        q5 = gb.position(p5)
        chord = q5 - p0
        if off is None or float(chord @ gb.tangent) <= 0.0:
            chord = gb.point - p0
        if i + 1 == len(gates) - 1:
            # The last segment has no following one: l then only picks the end
            # point, and the path leaves along the corridor.
            phi5 = 0.0
        else:
            phi5 = wrap_angle(math.atan2(direction[1], direction[0]) - gb.heading)
        phi5 = float(np.clip(phi5, -self.phi_max, self.phi_max))
        kappa5 = float(np.clip(gb.curvature, -self.kappa_max, self.kappa_max))
        d = self.d_fraction * float(np.hypot(*(q5 - p0)))
        return Joint(p5, phi5, kappa5), d, d
