"""Compiled inner loops of the GP log marginal likelihood and its gradient (docs/twin.md 3).

Both loops run over the lower triangle only (the matrices are symmetric):

- :func:`ard_kernel_lower`: K_ij = s^2 exp(-1/2 sum_d (x_id - x_jd)^2 / l_d^2) for i >= j;
- :func:`ard_gradient`: with W = a a^T - K^-1 (lower triangle of K^-1 from LAPACK dpotri)
  and M = W o K_f, the gradient of -log p (R&W eq. 5.9) in log parameters::

      d/d log s^2 = -1/2 sum_ij M_ij
      d/d log l_d = -1/2 sum_ij M_ij (x_id - x_jd)^2 / l_d^2
      d/d log sn^2 = -1/2 sn^2 trace(W)

  in one pass, O(n^2 d / 2), without any (n, n, d) tensor.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from rail_core.jit import use_cache_for

use_cache_for("rail_twin")


@njit(cache=True, nogil=True, fastmath=False)
def ard_kernel_lower(Xl, s2, K):   # pragma: no cover - compiled
    """Fill the lower triangle (with the diagonal) of K with s2 exp(-|xl_i - xl_j|^2 / 2); Xl = X / l."""
    n, d = Xl.shape
    for i in range(n):
        for j in range(i + 1):
            s = 0.0
            for k in range(d):
                t = Xl[i, k] - Xl[j, k]
                s += t * t
            K[i, j] = s2 * np.exp(-0.5 * s)


@njit(cache=True, nogil=True, fastmath=True)
def ard_gradient(Xs, inv_l2, a, Kinv_lower, Kf_lower, sn2, g):   # pragma: no cover - compiled
    """g = (d/dlog s^2, d/dlog l_1..l_d, d/dlog sn^2) of -log p from the lower triangles."""
    n, d = Xs.shape
    for k in range(g.shape[0]):
        g[k] = 0.0
    msum = 0.0
    trace_w = 0.0
    gd = np.zeros(d)
    for i in range(n):
        w_ii = a[i] * a[i] - Kinv_lower[i, i]
        trace_w += w_ii
        msum += w_ii * Kf_lower[i, i]
        for j in range(i):
            m = (a[i] * a[j] - Kinv_lower[i, j]) * Kf_lower[i, j]
            msum += 2.0 * m
            for k in range(d):
                t = Xs[i, k] - Xs[j, k]
                gd[k] += m * t * t
    g[0] = -0.5 * msum
    for k in range(d):
        g[1 + k] = -gd[k] * inv_l2[k]     # -1/2 * 2 (both triangles) * sum_{i>j}
    g[d + 1] = -0.5 * sn2 * trace_w
