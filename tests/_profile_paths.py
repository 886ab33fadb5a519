"""Curved test paths shared by the profile tests (lines + construction Béziers)."""

from __future__ import annotations

import math

import numpy as np

from mintraj.geometry import Line, Path, QuinticBezier, SampledPath, demo_path


def quarter_turn(d: float = 0.8, radius: float = 2.0) -> Path:
    """Line, a left quarter turn (kappa 0 at both ends), line."""
    turn = QuinticBezier.from_construction(
        p0=(2.0, 0.0), phi1=0.0, d1=d, kappa0=0.0,
        p5=(2.0 + radius, radius), phi5=math.pi / 2, d5=d, kappa5=0.0,
    )
    return Path([Line((0.0, 0.0), (2.0, 0.0)), turn,
                 Line((2.0 + radius, radius), (2.0 + radius, radius + 2.0))])


def tight_s_curve() -> Path:
    """A short, tight S-bend: large curvature and large dkappa/ds."""
    left = QuinticBezier.from_construction(
        p0=(1.0, 0.0), phi1=0.0, d1=0.25, kappa0=0.0,
        p5=(1.8, 0.8), phi5=math.pi / 2, d5=0.25, kappa5=0.0,
    )
    right = QuinticBezier.from_construction(
        p0=(1.8, 0.8), phi1=math.pi / 2, d1=0.25, kappa0=0.0,
        p5=(2.6, 1.6), phi5=0.0, d5=0.25, kappa5=0.0,
    )
    return Path([Line((0.0, 0.0), (1.0, 0.0)), left, right, Line((2.6, 1.6), (4.0, 1.6))])


def starts_in_curve() -> Path:
    """A Bézier that starts with curvature 1/m."""
    return Path([QuinticBezier.from_construction(
        p0=(0.0, 0.0), phi1=0.0, d1=0.5, kappa0=1.0,
        p5=(2.0, 2.0), phi5=math.pi / 2, d5=0.5, kappa5=0.0,
    )])


CURVED = {
    "demo": demo_path,
    "quarter_turn": quarter_turn,
    "tight_s": tight_s_curve,
}


# The paths of the fast-against-NLP comparisons (tests/test_profile_nlp.py and
# benchmarks/bench_nlp_gap.py).

def chain_path():
    """Line, two construction Béziers meeting at curvature 0.6 1/m, line (paper-like)."""
    b1 = QuinticBezier.from_construction(
        p0=(2.0, 0.0), phi1=0.0, d1=0.6, kappa0=0.0, p5=(3.5, 0.8), phi5=math.pi / 4, d5=0.4, kappa5=0.6
    )
    b2 = QuinticBezier.from_construction(
        p0=(3.5, 0.8), phi1=math.pi / 4, d1=0.4, kappa0=0.6, p5=(4.5, 2.5), phi5=math.pi / 2, d5=0.6, kappa5=0.0
    )
    return Path([Line((0.0, 0.0), (2.0, 0.0)), b1, b2, Line((4.5, 2.5), (4.5, 4.0))])


def sharp_path():
    """A 90 degree turn in one short Bézier: |dkappa/ds| up to ~39 1/m^2."""
    b = QuinticBezier.from_construction(
        p0=(1.0, 0.0), phi1=0.0, d1=0.15, kappa0=0.0, p5=(1.5, 0.5), phi5=math.pi / 2, d5=0.15, kappa5=0.0
    )
    return Path([Line((0.0, 0.0), (1.0, 0.0)), b, Line((1.5, 0.5), (1.5, 1.5))])


def hairpin_path():
    """A 180 degree turn of two Béziers joined at curvature 1 1/m; kappa peaks near 12 1/m."""
    b1 = QuinticBezier.from_construction(
        p0=(3.0, 0.0), phi1=0.0, d1=0.8, kappa0=0.0, p5=(4.0, 1.0), phi5=math.pi / 2, d5=0.5, kappa5=1.0
    )
    b2 = QuinticBezier.from_construction(
        p0=(4.0, 1.0), phi1=math.pi / 2, d1=0.5, kappa0=1.0, p5=(3.0, 2.0), phi5=math.pi, d5=0.8, kappa5=0.0
    )
    return Path([Line((0.0, 0.0), (3.0, 0.0)), b1, b2, Line((3.0, 2.0), (0.0, 2.0))])


NLP_PATHS = {"demo": demo_path, "chain": chain_path, "sharp": sharp_path, "hairpin": hairpin_path}


# Random tight chains: the building block of the property test in
# tests/test_profile_limits.py and of benchmarks/bench_random_chains.py.

def bezier_turn(p0, heading, radius, angle, sign, d_frac):
    """A construction Bézier turning by `angle` (kappa 0 at both ends)."""
    c, s = math.cos(heading), math.sin(heading)
    lx, ly = radius * math.sin(angle), sign * radius * (1.0 - math.cos(angle))
    p5 = (p0[0] + c * lx - s * ly, p0[1] + s * lx + c * ly)
    d = d_frac * radius * angle
    seg = QuinticBezier.from_construction(
        p0=p0, phi1=heading, d1=d, kappa0=0.0,
        p5=p5, phi5=heading + sign * angle, d5=d, kappa5=0.0,
    )
    return seg, p5, heading + sign * angle


class RandomSource:
    """The draws random_chain makes, from a random.Random."""

    def __init__(self, rng):
        self._rng = rng

    def uniform(self, lo, hi):
        return self._rng.uniform(lo, hi)

    def randint(self, lo, hi):
        return self._rng.randint(lo, hi)

    def coin(self):
        return self._rng.random() < 0.5

    def choice(self, options):
        return self._rng.choice(options)


def random_chain(src) -> Path:
    """A C2 chain of lines and curvature-0-ended Bézier turns (S-bends too).

    `src` supplies the draws: a RandomSource, or anything with the same four
    methods (the property test draws them from hypothesis strategies)."""
    segs = []
    p = (0.0, 0.0)
    h = src.uniform(-math.pi, math.pi)
    for _ in range(src.randint(1, 3)):
        if src.coin():
            L = src.uniform(0.2, 2.0)
            q = (p[0] + L * math.cos(h), p[1] + L * math.sin(h))
            segs.append(Line(p, q))
            p = q
        for _b in range(src.randint(1, 2)):
            seg, p, h = bezier_turn(p, h, src.uniform(0.35, 1.2), src.uniform(0.5, 2.2),
                                    src.choice([-1.0, 1.0]), src.uniform(0.2, 0.45))
            segs.append(seg)
    L = src.uniform(0.2, 1.5)
    segs.append(Line(p, (p[0] + L * math.cos(h), p[1] + L * math.sin(h))))
    return Path(segs)


# Analytic paths given by kappa(s) and dkappa/ds in closed form (no Path
# behind them: one dkappa/ds per sample, as a user's own sampler gives it,
# in a SampledPath with path=None).
# Shared by tests/test_profile_nlp.py and benchmarks/bench_nlp_gap.py.

class AnalyticPath:
    """A path given by kappa(s), kappa'(s) on [0, L], sampled like a SampledPath."""

    def __init__(self, length, kappa, dkappa, ds=0.01):
        self.length = float(length)
        self.kappa = kappa
        self.dkappa = dkappa
        self.ds = ds

    def sample(self) -> SampledPath:
        n = int(np.ceil(self.length / self.ds))
        s = np.linspace(0.0, self.length, n + 1)
        kappa = self.kappa(s)
        heading = _cumulative_trapezoid(kappa, s)
        x = _cumulative_trapezoid(np.cos(heading), s)
        y = _cumulative_trapezoid(np.sin(heading), s)
        return SampledPath(s=s, x=x, y=y, heading=heading, curvature=kappa,
                           dcurvature=self.dkappa(s), joint_indices=np.array([0, n]), path=None)


def _cumulative_trapezoid(f, s):
    return np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(s))])


def line(length):
    zero = np.zeros_like
    return AnalyticPath(length, zero, zero)


def clothoid_arc(l_ramp, l_arc, k):
    """Curvature ramps 0 -> k over l_ramp, stays k over l_arc, ramps back to 0."""
    total = 2 * l_ramp + l_arc

    def kap(s):
        return np.where(s < l_ramp, k * s / l_ramp, np.where(s < l_ramp + l_arc, k, k * (total - s) / l_ramp))

    def dkap(s):
        return np.where(s < l_ramp, k / l_ramp, np.where(s < l_ramp + l_arc, 0.0, -k / l_ramp))

    return AnalyticPath(total, kap, dkap)


def s_curve(length, k):
    """One full sine of curvature: left turn then right turn, C-infinity."""
    w = 2 * np.pi / length
    return AnalyticPath(length, lambda s: k * np.sin(w * s), lambda s: k * w * np.cos(w * s))


ANALYTIC_CURVES = {
    "clothoid-arc": clothoid_arc(1.0, 3.0, 1.0),
    "sharp-clothoid": clothoid_arc(0.2, 1.0, 2.0),
    "s-curve": s_curve(8.0, 1.5),
}


# The cases against the NLP optimum (benchmarks/bench_nlp_gap.py, whose NLP
# durations tests/data/nlp_references.json keeps): the curved paths above and
# single construction turns from rest to rest (kappa 0 at both ends), as a
# warehouse AGV drives them: (radius m, turn angle rad, d as a share of the
# arc length).  The last one's short d gives a curvature peak of ~17 1/m.
NLP_GAP_SAMPLE_DS = 0.01
TURNS = [(1.0, math.pi / 2, 0.4), (0.5, math.pi / 2, 0.3), (0.6, 2.5, 0.3),
         (1.5, math.pi / 3, 0.5)]


def nlp_gap_cases():
    """(name, sampled path) of every case compared with the NLP."""
    for name, make in NLP_PATHS.items():
        yield name, make().sample(NLP_GAP_SAMPLE_DS)
    for name, curve in ANALYTIC_CURVES.items():
        yield name, curve.sample()
    for radius, angle, d_frac in TURNS:
        seg, _, _ = bezier_turn((0.0, 0.0), 0.0, radius, angle, 1, d_frac)
        yield (f"turn r={radius:g} m, {math.degrees(angle):.0f}°",
               Path([seg]).sample(NLP_GAP_SAMPLE_DS))
