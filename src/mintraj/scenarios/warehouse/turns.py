"""The turn between two aisles: two quintic Béziers round the end of a rack row.

A leg of the warehouse route (:meth:`Layout.leg`) is a straight line along the
start aisle, a turn, and a straight line along the end aisle.  The turn joins
the end of the first line (a filled dot of the paper's figure 13) to the start
of the second with two quintic Béziers of the paper's construction (eqs. 9-17):

* curve 1 starts on the first line with its heading, curvature 0 and
  ``dkappa/dlam = 0``, and ends at the *joint* with heading turned by 90 deg
  and curvature ``kappa_j``;
* curve 2 is built the same way from the start of the second line backwards
  (so it also meets its line with curvature 0 and ``dkappa = 0``) and then
  reversed, so that it starts at the joint with the same heading and the same
  curvature ``kappa_j``.

Position, heading and curvature are therefore continuous (G2, what the paper
calls C2) at all three joints; ``dkappa/ds`` changes sign at the joint, which
the speed profile handles (a jump of ``kappa'`` is harmless, a jump of
``kappa`` is not).

The shape has the paper's three free parameters, shared by both curves by the
symmetry of the turn: ``d1`` (|P0P1| at the aisle line), ``d5`` (|P4P5| at the
joint) and ``joint_offset``, the position of the joint along the aisle
direction, measured beyond the line ends.  The joint lies halfway between the
two aisle lines.  The joint's curvature is either given
(``joint_curvature``) or, by default, fixed by the *arc rule*: the curvature
of the circle through both line ends and the joint, ``2 e / (e^2 + h^2)`` with
``e = joint_offset`` and ``h`` half the distance between the aisle lines.  The
arc rule makes a semicircle when ``e = h`` and keeps the optimisation at the
paper's three parameters; freeing ``kappa_j`` as a fourth one is an option of
:func:`mintraj.scenarios.warehouse.study.optimize_turn`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...errors import GeometryError, LayoutError
from ...geometry import Line, Path, QuinticBezier
from ...validation import as_positive
from .layout import CLEARANCE_TOL, Layout, LegPlan

__all__ = ["TurnShape", "arc_rule_curvature", "turn_curves", "leg_path", "leg_clearance", "check_leg_clear"]


@dataclass(frozen=True)
class TurnShape:
    """The free parameters of a turn (shared by its two mirror-image curves).

    Attributes
    ----------
    d1 : float
        |P0 P1| of each curve at its aisle line, m (> 0).
    d5 : float
        |P4 P5| of each curve at the joint, m (> 0).
    joint_offset : float
        Distance of the joint beyond the line ends along the aisle, m (> 0).
    joint_curvature : float or None
        Magnitude of the curvature at the joint, 1/m (> 0); the sign follows
        the turn's direction.  None: the arc rule (:func:`arc_rule_curvature`).
    """

    d1: float
    d5: float
    joint_offset: float
    joint_curvature: float | None = None

    def __post_init__(self) -> None:
        for name in ("d1", "d5", "joint_offset"):
            as_positive(getattr(self, name), f"turn {name}", range_error=GeometryError)
        if self.joint_curvature is not None:
            as_positive(self.joint_curvature, "turn joint_curvature", range_error=GeometryError)

    def as_dict(self) -> dict[str, float | None]:
        return {
            "d1": self.d1,
            "d5": self.d5,
            "joint_offset": self.joint_offset,
            "joint_curvature": self.joint_curvature,
        }


def arc_rule_curvature(joint_offset: float, half_gap: float) -> float:
    """Curvature of the circle through both line ends and the joint, 1/m.

    Parameters
    ----------
    joint_offset : float
        Joint distance beyond the line ends, m.
    half_gap : float
        Half the distance between the two aisle lines, m.
    """
    return 2.0 * joint_offset / (joint_offset**2 + half_gap**2)


def _frame(plan: LegPlan) -> tuple[np.ndarray, np.ndarray]:
    u = np.array([math.cos(plan.heading_in), math.sin(plan.heading_in)])
    right = np.array([u[1], -u[0]])
    return u, right


def turn_curves(plan: LegPlan, shape: TurnShape) -> tuple[QuinticBezier, QuinticBezier, float]:
    """The two Béziers of the turn of leg `plan`, and the signed joint curvature.

    Returns
    -------
    curve1, curve2 : QuinticBezier
        In driving order; curve1 starts at ``plan.line_in_end``, curve2 ends
        at ``plan.line_out_start``.
    kappa_joint : float
        Signed curvature at the joint, 1/m (negative for a right turn).

    Raises
    ------
    GeometryError
        If the construction fails for these parameters.
    """
    u, right = _frame(plan)
    p_in, p_out = plan.line_in_end, plan.line_out_start
    sign = -1.0 if plan.turn_right else 1.0
    side = right if plan.turn_right else -right
    gap = float((p_out - p_in) @ side)
    if gap <= 0:
        raise GeometryError(
            f"the end aisle line lies on the wrong side of the start aisle line (offset {gap} m)"
        )
    along = max(float(p_in @ u), float(p_out @ u)) + shape.joint_offset
    mid_perp = 0.5 * (float(p_in @ right) + float(p_out @ right))
    joint = along * u + mid_perp * right
    k_mag = (
        shape.joint_curvature
        if shape.joint_curvature is not None
        else arc_rule_curvature(shape.joint_offset, 0.5 * gap)
    )
    kappa_j = sign * k_mag
    h_in = plan.heading_in
    h_joint = h_in + sign * 0.5 * math.pi
    c1 = QuinticBezier.from_construction(
        p_in, h_in, shape.d1, 0.0, joint, h_joint, shape.d5, kappa_j, dkappa0=0.0
    )
    # Curve 2 built from its aisle line backwards (heading reversed, so the
    # curvature changes sign) and then reversed: it meets the line exactly as
    # curve 1 meets its own, with kappa = 0 and dkappa = 0.
    back = QuinticBezier.from_construction(
        p_out, plan.heading_out + math.pi, shape.d1, 0.0, joint, h_joint + math.pi, shape.d5,
        -kappa_j, dkappa0=0.0,
    )
    c2 = QuinticBezier(back.control_points[::-1])
    return c1, c2, kappa_j


def leg_path(layout: Layout, plan: LegPlan, shape: TurnShape) -> Path:
    """The G2 path of one leg: line, two Béziers, line.

    A line of zero length (a station exactly at a line end) is left out.

    Raises
    ------
    GeometryError, ContinuityError
        If the turn cannot be built for `shape`.
    """
    c1, c2, _ = turn_curves(plan, shape)
    segs = []
    if np.hypot(*(plan.line_in_end - plan.start.point)) > 1e-12:
        segs.append(Line(plan.start.point, plan.line_in_end))
    segs += [c1, c2]
    if np.hypot(*(plan.end.point - plan.line_out_start)) > 1e-12:
        segs.append(Line(plan.line_out_start, plan.end.point))
    return Path(segs)


def leg_clearance(layout: Layout, path: Path, ds: float = 0.01) -> tuple[float, np.ndarray]:
    """Smallest distance of the path to a rack or wall, m, and where (x, y).

    The path is sampled every `ds` metres (at most; joints included).
    """
    sp = path.sample(ds)
    pts = sp.points
    c = layout.clearance(pts)
    k = int(np.argmin(c))
    return float(c[k]), pts[k]


def check_leg_clear(layout: Layout, path: Path, what: str, ds: float = 0.01) -> float:
    """Raise LayoutError if `path` comes closer than the margin to a rack or wall.

    Returns the smallest clearance, m.
    """
    c, where = leg_clearance(layout, path, ds)
    if c < layout.margin - CLEARANCE_TOL:
        raise LayoutError(
            f"{what} comes {c:.3f} m close to a rack or wall at ({where[0]:.3f}, {where[1]:.3f}), "
            f"less than the margin {layout.margin} m: the turn does not fit"
        )
    return c
