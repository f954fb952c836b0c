"""Elastic interaction of the contact patches of one wheel (numba kernel).

Each patch's normal problem (Hertz or Kik-Piotrowski) fixes the amplitude of its pressure by
the contact condition at its reference point: the surface displacement there equals the
normal approach (kp.py). Over several patches of one wheel on the same two elastic bodies the
displacement at patch i also contains the far field of the other patches' loads. In the half-
space approximation (Boussinesq; Johnson, Contact Mechanics 1985, eq. 3.21a, two bodies with
E* = G/(1-nu)) a load N_j at distance r_ij displaces the surface by N_j / (pi E* r_ij) along
its normal, of which the component along patch i's normal is taken (factor cos(delta_i -
delta_j), floored at 0). The approach left for patch i's own pressure is therefore

    delta_n,i = delta_n,i^rigid - sum_{j != i} w_ij N_j cos(delta_i - delta_j) / (pi E* r_ij),

with r_ij >= b_i + b_j and a weight w_ij that fades the coupling out between the distances
``d_comb`` and ``d_sep`` of the patches' rigid interpenetration regions (their bounding boxes
x +- a, s +- b in the contact plane, with the rigid semi-axes a = sqrt(delta_n/A), b =
sqrt(delta_n/B) of the gap curvatures A, B; two separate regions are at least b_i + b_j apart),
as CONTACT combines interpenetration regions closer than its D_COMB/D_SEP into one elastic
problem and treats farther ones as independent (docs/contact.md, "Patches"). Solved by fixed-point
iteration: the loop gain is 1/(pi E* r) x dN/d(delta) ~ 3e-10 m/N x 5e8 N/m ~ 0.14 at r = 10 mm.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from rail_core.jit import use_cache_for

use_cache_for("rail_mb")


@njit(cache=True)
def interaction_weight(dist: float, d_comb: float, d_sep: float) -> float:
    """1 below ``d_comb``, 0 above ``d_sep`` [m], linear in between (continuous in the pose)."""
    if dist <= d_comb:
        return 1.0
    if dist >= d_sep:
        return 0.0
    return (d_sep - dist) / (d_sep - d_comb)


@njit(cache=True)
def coupling_kernel(p: np.ndarray, dl: np.ndarray, a: np.ndarray, b: np.ndarray, m: int, Estar: float,
                    d_comb: float, d_sep: float, cm: np.ndarray) -> int:
    """Coupling matrix ``cm[i, j]`` = w_ij cos(dl_i - dl_j)_+ / (pi E* r_ij) [m/N] of the first ``m``
    patches (zero diagonal); returns the number of coupled pairs (0: independent patches).

    ``p`` (m x 3) reference points [m] (track frame), ``dl`` contact angles [rad] (one wheel, one
    sign convention), ``a``, ``b`` [m] semi-axes of the rigid interpenetration regions along the
    rolling direction and across. The bounding-box distance of patches i and j is the distance
    between the rectangles x_i +- a_i and s_i +- b_i (s along the rail profile, approximated by the
    chord |p_i - p_j| projected off the rolling direction).
    """
    npair = 0
    for i in range(m):
        for j in range(m):
            cm[i, j] = 0.0
            if j == i:
                continue
            c = math.cos(dl[i] - dl[j])
            if c <= 0.0:
                continue
            dx = p[i, 0] - p[j, 0]
            dy = p[i, 1] - p[j, 1]
            dz = p[i, 2] - p[j, 2]
            ds = math.sqrt(dy * dy + dz * dz)
            gx = max(abs(dx) - a[i] - a[j], 0.0)
            gs = max(ds - b[i] - b[j], 0.0)
            w = interaction_weight(math.sqrt(gx * gx + gs * gs), d_comb, d_sep)
            if w <= 0.0:
                continue
            r = max(math.sqrt(dx * dx + ds * ds), b[i] + b[j])
            cm[i, j] = w * c / (math.pi * Estar * r)
            npair += 1
    return npair


@njit(cache=True)
def approach_reduction_kernel(N: np.ndarray, p: np.ndarray, dl: np.ndarray, a: np.ndarray, b: np.ndarray,
                              m: int, Estar: float, d_comb: float, d_sep: float, out: np.ndarray) -> None:
    """Normal-approach reduction [m] of each of the first ``m`` patches by the others' loads ``N``
    [N]: ``out[i]`` = sum_j cm[i, j] N_j with the coupling of :func:`coupling_kernel`."""
    cm = np.zeros((m, m))
    coupling_kernel(p, dl, a, b, m, Estar, d_comb, d_sep, cm)
    for i in range(m):
        out[i] = 0.0
        for j in range(m):
            if N[j] > 0.0:
                out[i] += cm[i, j] * N[j]
