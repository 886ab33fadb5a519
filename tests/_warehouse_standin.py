"""THROWAWAY step-1 speed profile (speed + acceleration only), for developing
the warehouse study before mintraj.min_time_profile lands.  Never shipped;
deleted once the real profile is merged."""
import numpy as np
from types import SimpleNamespace


def standin_profile(path, limits, v_start=0.0, a_start=0.0, v_end=0.0, a_end=0.0, ds=0.02):
    sp = path.sample(ds)
    s, k, dk = sp.s, np.abs(sp.curvature), np.abs(sp.dcurvature)
    with np.errstate(divide="ignore"):
        vlim = np.minimum(limits.v_max, np.sqrt(limits.a_r_max / np.maximum(k, 1e-300)))
        vj = ((dk / limits.j_r_max) ** 2 + (k**2 / limits.j_t_max) ** 2) ** (-1 / 6)
    vlim = np.minimum(vlim, vj)
    w = vlim**2
    n = len(s)
    f = np.empty(n); f[0] = 0.0
    for i in range(n - 1):
        h = s[i + 1] - s[i]
        r = min(1.0, f[i] * k[i] / limits.a_r_max)
        at = limits.a_t_max * np.sqrt(max(0.0, 1 - r * r))
        f[i + 1] = min(w[i + 1], f[i] + 2 * at * h)
    b = np.empty(n); b[-1] = 0.0
    for i in range(n - 1, 0, -1):
        h = s[i] - s[i - 1]
        r = min(1.0, b[i] * k[i] / limits.a_r_max)
        at = limits.a_t_max * np.sqrt(max(0.0, 1 - r * r))
        b[i - 1] = min(w[i - 1], b[i] + 2 * at * h)
    v = np.sqrt(np.minimum(f, b))
    dt = 2 * np.diff(s) / np.maximum(v[1:] + v[:-1], 1e-12)
    t = np.concatenate([[0.0], np.cumsum(dt)])
    return SimpleNamespace(duration=float(t[-1]), t=t, s=s, v=v, a_t=np.gradient(v**2 / 2, s), path=path)
