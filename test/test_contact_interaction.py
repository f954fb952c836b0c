"""Elastic interaction of the patches of one wheel (interaction.py): Boussinesq far field, the fade
between CONTACT-like combination distances, load transfer at the tread/root transition, and
continuity of the two-patch split under a lateral sweep."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from rail_mb.contact.interaction import approach_reduction_kernel, interaction_weight
from rail_mb.contact.wheelset import WheelsetState, build_contact_model, solve_vertical


@pytest.fixture(scope="module")
def model():
    return build_contact_model()


def _reduction(N, p, dl, a, b, Estar=1.1e11, d_comb=4e-3, d_sep=8e-3):
    out = np.zeros(len(N))
    approach_reduction_kernel(np.array(N, float), np.array(p, float), np.array(dl, float), np.array(a, float),
                              np.array(b, float), len(N), Estar, d_comb, d_sep, out)
    return out


def test_boussinesq_far_field_and_fade():
    """Coplanar patches closer than d_comb: the approach of each drops by the other's load over
    pi E* r (two half-spaces, Johnson 1985 eq. 3.21a); reciprocal in N; zero for perpendicular
    normals and beyond d_sep; the fade is continuous and monotonic in the patch distance."""
    Estar = 1.1e11
    r = 6e-3
    red = _reduction([1e4, 3e3], [[0, 0, 0], [0, r, 0]], [0.1, 0.1], [2e-3, 2e-3], [1e-3, 1e-3], Estar)
    assert red[0] == pytest.approx(3e3 / (math.pi * Estar * r), rel=1e-12)
    assert red[1] == pytest.approx(1e4 / (math.pi * Estar * r), rel=1e-12)
    # normals 90 deg apart: no normal displacement component; 60 deg: half
    assert abs(_reduction([1e4, 1e4], [[0, 0, 0], [0, r, 0]], [0.0, math.pi / 2], [2e-3] * 2, [1e-3] * 2)[0]) < 1e-20
    half = _reduction([1e4, 1e4], [[0, 0, 0], [0, r, 0]], [0.0, math.pi / 3], [2e-3] * 2, [1e-3] * 2, Estar)[0]
    assert half == pytest.approx(0.5 * 1e4 / (math.pi * Estar * r), rel=1e-12)
    # bounding-box gap 10 mm - 2 x 1 mm = 8 mm = d_sep: independent patches
    assert _reduction([1e4, 1e4], [[0, 0, 0], [0, 0.010, 0]], [0, 0], [2e-3] * 2, [1e-3] * 2)[0] == 0.0
    w = [interaction_weight(d, 4e-3, 8e-3) for d in np.linspace(0, 0.01, 1001)]
    assert w[0] == 1.0 and w[-1] == 0.0
    assert np.all(np.diff(w) <= 0.0) and np.abs(np.diff(w)).max() < 0.0026     # 1e-5 m steps, slope 250/m
    # patches overlapping in x far apart along the track: x gap counts
    assert _reduction([1e4, 1e4], [[0, 0, 0], [0.020, 0, 0]], [0, 0], [2e-3] * 2, [1e-3] * 2)[0] == 0.0


def test_tread_root_transition_load_transfer(model):
    """y = 5 mm, yaw -5 mrad (oracle_v1 case 1 pose), FZ 15 kN on the KP path: the tread and flange
    root minima are separate interpenetration regions 5 mm apart; the root's load lowers the tread's
    approach, so the tread carries less (measured 21.0 % of the load without interaction, 19.3 %
    with it at the fade weight of this distance; CONTACT's combined patch about 13 % judged by its
    reference point) while the wheel's vertical force stays FZ; without interaction (d_sep = 0) the
    patches are the independent ones."""
    st = WheelsetState(y=0.005, roll=-3.554e-4, yaw=-0.005, vx=2.0, vpitch=-2.0 / model.R0)
    kw = {"normal": "kp", "reference": "centroid"}
    _, on = solve_vertical(model, st, "right", 1.5e4, **kw)
    off_model = dataclasses.replace(model, inter_d_comb=0.0, inter_d_sep=1e-12)
    _, off = solve_vertical(off_model, st, "right", 1.5e4, **kw)
    assert len(on) == len(off) == 2
    for pats in (on, off):
        assert sum(p["f_rail"][2] for p in pats) == pytest.approx(1.5e4, rel=1e-8)
    share = [min(p["FN"] for p in pats) / sum(p["FN"] for p in pats) for pats in (on, off)]
    assert share[0] < share[1] - 0.01, share
    assert all(p["interaction"] == 0.0 for p in off)
    tread = min(on, key=lambda p: abs(p["delta"]))
    root = max(on, key=lambda p: abs(p["delta"]))
    assert tread["interaction"] > 4 * root["interaction"] > 0.0   # the heavier root pushes the tread away


def _fz_solve(wc, y, yaw, q=1e5):
    def st(z):
        return np.array([y, z, 0.0, yaw, 10.0, 0, 0, 0, 0, -10.0 / 0.46])
    z = brentq(lambda z: -wc.evaluate(st(z))[1][2] - q, -5e-3, 2e-3, xtol=1e-11)
    return wc.evaluate(st(z))


@pytest.mark.parametrize("yaw, y0, y1", [(0.016, 0.0055, 0.0072), (0.0, 0.0045, 0.0060)])
def test_two_patch_split_continuity_sweep(tmp_path, monkeypatch, yaw, y0, y1):
    """Tables path (the MB kernel), 100 kN wheelset load, lateral sweep in 5 um steps through the
    root + flank (yaw 16 mrad) and tread + root (yaw 0) two-patch regions: the right wheel's Y and Q
    change without jumps (no step more than 300 N above the mean of its two neighbours: a patch
    appearing, vanishing or starting to interact would show as an isolated step) and Y grows with
    y into the flange."""
    from rail_mb.contact.tables import PF_FN, PF_FY, PF_FZ, WheelsetContact, build_tables
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    m = build_contact_model()
    wc = WheelsetContact.create(m, build_tables(m, grid={"u": (-0.0182, -0.0024, 1e-4)}, use_cache=False))
    Y, Q, two = [], [], 0
    for y in np.arange(y0, y1, 5e-6):
        p, _ = _fz_solve(wc, y, yaw)
        Y.append(p[0, :, PF_FY].sum())
        Q.append(p[0, :, PF_FZ].sum())
        two += (p[0, :, PF_FN] > 0).sum() > 1
    assert two >= 50
    for f in (np.array(Y), np.array(Q)):
        d = np.abs(np.diff(f))
        jump = d[1:-1] - 0.5 * (d[:-2] + d[2:])
        assert jump.max() < 300.0, (jump.max(), int(np.argmax(jump)))
    assert np.all(np.diff(Y) > -50.0)
