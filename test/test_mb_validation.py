"""MB wagon model against quasi-static physics (issue 9 sec. 3): Nadal's limit at flange climb,
continuous two-patch contact across the flange root, wheel unloading on the twist defect
against the roll-stiffness estimate (rail_mb.trio.quasistatic)."""
from __future__ import annotations

import numpy as np
import pytest

from rail_assess.en14363 import lowpass
from rail_core.scenario import WagonSpec
from rail_core.track import TrackLayout
from rail_mb.contact import WheelsetContact, build_contact_model
from rail_mb.trio import Drive, MBDivergence, Simulation, build_model, initial_state
from rail_mb.trio.kernel import MAX_PATCHES
from rail_mb.trio.quasistatic import twist_wheel_load_change
from rail_mb.trio.track import build_track

EMPTY = WagonSpec(12.8, 1.98, 22.0, 0.0)
LOADED = WagonSpec(12.8, 1.98, 24.0, 66.0)
SPEED = 3.0            # m/s
F_START, RATE = -30e3, 25e3   # N, N/s: lateral push on the leading wheelset, from inwards to outwards


@pytest.fixture(scope="module")
def contact() -> WheelsetContact:
    return WheelsetContact.create(build_contact_model())


def push_drive(model, base: Drive, force) -> Drive:
    """``base`` plus the lateral force ``force(t)`` [N, + outwards = right in a left curve] on wheelset 1."""
    def ws_force(t):
        f = np.zeros((model.n_wheelsets, 3))
        f[0, 1] = force(t)
        return f
    return Drive(base.f_end, base.brake, base.v_target, ws_force)


@pytest.fixture(scope="module")
def pushed(contact):
    """Empty wagon at 3 m/s in R = 300 m (left): the leading wheelset, yawed by curving, is pushed
    from 30 kN inwards to outwards at 25 kN/s until its outer (right) wheel climbs the flange."""
    m = build_model([EMPTY], contact=contact)
    lay = TrackLayout.from_radius(300.0)
    tr = build_track(lay, lay.clothoid_end_m - 50.0, lay.clothoid_end_m + 300.0, defect=False)
    base = Drive.constant(m, v_target=SPEED)
    sim = Simulation(m, tr, initial_state(m, tr, lay.clothoid_end_m + 30.0, SPEED),
                     push_drive(m, base, lambda t: F_START))
    sim.settle()
    sim.drive = push_drive(m, base, lambda t: F_START + RATE * t)
    climbed = False
    try:
        sim.run(6.0)
    except MBDivergence as exc:
        climbed = "contact tables" in exc.reason
    return m, sim.result(), climbed


def patches(r, ws=0, side=0):
    """(N, delta) (n, MAX_PATCHES) of one wheel's patch slots."""
    o = 6 + 2 * MAX_PATCHES * side
    return r.ws[:, ws, o:o + 2 * MAX_PATCHES:2], np.abs(r.ws[:, ws, o + 1:o + 2 * MAX_PATCHES:2])


def nadal(delta, mu):
    t = np.tan(delta)
    return (t - mu) / (1.0 + mu * t)


def test_flange_climb_starts_at_nadal_limit(pushed, contact):
    m, r, climbed = pushed
    assert climbed, "the pushed wheel must climb the flange (leave the contact tables)"
    Y, Q = r.wheel_forces(0)
    N, d = patches(r)
    k = np.argmax(N, axis=1)
    delta = d[np.arange(len(k)), k]                     # contact angle of the main patch
    # climb onset: the contact point passes the steepest flange point (its angle falls again)
    i_max = int(np.argmax(delta))
    after = np.nonzero((np.arange(len(delta)) > i_max) & (delta < delta[i_max] - np.radians(1.0)))[0]
    assert after.size, "the contact angle must fall after its maximum (climb onset)"
    on = after[0]
    w = slice(max(on - 25, 0), on)                       # the 50 ms before the onset
    flange = (N[w].sum(axis=1) > 0.2 * m.wagons[0].wheel_load) & (delta[w] > np.radians(60.0))
    assert flange.sum() > 10
    yq = (Y["w1R"][w] / Q["w1R"][w])[flange]
    limit = nadal(delta[w][flange], contact.model.mu)
    assert np.degrees(delta[i_max]) > 65.0                # S1002 flange, about 70 deg
    assert np.median(yq / limit) == pytest.approx(1.0, abs=0.05)
    # and the climb follows: the wheel rides up the flange (lateral displacement grows)
    assert r.ws[-1, 0, 4] > r.ws[on, 0, 4] + 2e-3


def test_two_patches_across_the_flange_root_give_continuous_forces(pushed):
    m, r, _ = pushed
    Y, Q = r.wheel_forces(0)
    N, d = patches(r)
    Q0 = m.wagons[0].wheel_load
    # the crossing: from tread contact until the flange patch carries half the wheel's load
    # (beyond, with the root patch nearly unloaded, the wheel starts a dt-independent ~250 Hz
    # oscillation on the flange up to the climb: docs/mb.md, open issues)
    root = np.nonzero(d.max(axis=1) > np.radians(60.0))[0]
    assert root.size
    high = np.where(d > np.radians(45.0), N, 0.0).sum(axis=1)     # flange patch
    crossed = np.nonzero((np.arange(len(d)) > root[0]) & (high > 0.5 * N.sum(axis=1)))[0]
    assert crossed.size
    sl = slice(0, crossed[0])
    # the wheel went from tread contact (< 10 deg) over the root to the flange (> 60 deg)
    assert np.degrees(d[0].max()) < 10.0
    # both patches reported: samples with two patches of >= 10 % of the wheel's load each
    big = N[sl] > 0.1 * N[sl].sum(axis=1, keepdims=True)
    two = big.sum(axis=1) >= 2
    assert two.sum() >= 25
    dd = np.where(big[two], d[sl][two], np.nan)
    spread = np.nanmax(dd, axis=1) - np.nanmin(dd, axis=1)
    assert np.degrees(spread.max()) > 30.0          # tread/root and flange at once
    # a one-patch contact would jump by Q (tan d2 - tan d1) where the point jumps (2.1 Q here);
    # the multi-patch forces change by a few per cent of the wheel load per 2 ms sample at most
    # (measured: Y 2.2 %, Q and the wheel's total normal force 5.8 %, a small vertical vibration
    # where the tread point passes a two-point zone)
    i = np.argmax(spread)
    j = np.nonzero(two)[0][i]
    jump_one_patch = Q["w1R"][j] * (np.tan(np.nanmax(dd[i])) - np.tan(np.nanmin(dd[i])))
    assert jump_one_patch > Q0
    assert np.abs(np.diff(Y["w1R"][sl])).max() < 0.05 * Q0
    assert np.abs(np.diff(Q["w1R"][sl])).max() < 0.1 * Q0
    assert np.abs(np.diff(N[sl].sum(axis=1))).max() < 0.1 * Q0


def test_twist_unloading_matches_the_roll_stiffness_estimate(contact):
    """Loaded wagon at 3 m/s over the paper's twist defect (6.5 per mille over 3 m ending at the
    clothoid end of R = 190 m): the wheel-load change (run with minus run without the defect)
    against the quasi-static roll-stiffness chain; Lenoir friction off (the estimate is elastic)."""
    m = build_model([LOADED], contact=contact, overrides={"y25": {"lenoir_ratio": 0.0}})
    lay = TrackLayout.from_radius(190.0)
    lc = lay.clothoid_end_m
    runs = {}
    for defect in (True, False):
        tr = build_track(lay, lc - 120.0, lc + 80.0, defect=defect, params=m.params["track_mb"])
        sim = Simulation(m, tr, initial_state(m, tr, lc - 16.0 - 2.0 * SPEED, SPEED), Drive.constant(m, v_target=SPEED))
        sim.settle()
        runs[defect] = (sim.run(27.0 / SPEED), tr)
    (r1, tr), (r0, _) = runs[True], runs[False]
    assert tr.twist_defect == pytest.approx(6.5e-3) and tr.twist_base == pytest.approx(3.0)
    _, Q1 = r1.wheel_forces(0)
    _, Q0 = r0.wheel_forces(0)
    x = m.body_x[m.ws_body]
    s_ws = r1.wagon[:, 0, 0][:, None] + (x - x.mean())[None, :]
    h = tr.defect_peak * np.interp(s_ws, [lc - tr.twist_base, lc, lc + tr.twist_base], [0.0, 1.0, 0.0])
    est = twist_wheel_load_change(m, h)                  # (n, 4) right wheels; left = -right
    P = m.wagons[0].wheel_load
    fs = 1.0 / (r1.t[1] - r1.t[0])
    sim_u, est_u = {}, {}
    for i in range(4):
        for side, sg in (("R", 1.0), ("L", -1.0)):
            w = f"w{i + 1}{side}"
            dq = lowpass(Q1[w] - Q0[w], fs, 20.0, 4) / P
            sim_u[w], est_u[w] = (-dq.min(), r1.t[dq.argmin()]), (-(sg * est[:, i]).min() / P,
                                                                     r1.t[(sg * est[:, i]).argmin()])
    worst = max(sim_u, key=lambda w: sim_u[w][0])
    est_max = max(v[0] for v in est_u.values())
    assert est_max > 0.05                                # a real unloading (about 9 % of 110 kN)
    assert sim_u[worst][0] == pytest.approx(est_max, rel=0.15)
    # the most unloaded wheel is one the estimate unloads most, at the same place
    assert est_u[worst][0] > 0.95 * est_max
    assert abs(sim_u[worst][1] - est_u[worst][1]) * SPEED < 2.0
