"""MB wagon model core (issue 9 sec. 3): static equilibrium, quasi-static curving, time-step
convergence, mirror symmetry, bad input. One wagon on two Y25 bogies (rail_mb.trio)."""
from __future__ import annotations

import numpy as np
import pytest

from rail_core.errors import InputError
from rail_core.scenario import WagonSpec
from rail_core.track import TrackLayout
from rail_core.units import G0
from rail_mb.contact import WheelsetContact, build_contact_model
from rail_mb.trio import Drive, MBDivergence, Simulation, build_model, initial_state
from rail_mb.trio.track import build_track

LOADED = WagonSpec(12.8, 1.98, 24.0, 66.0)
EMPTY = WagonSpec(12.8, 1.98, 22.0, 0.0)


@pytest.fixture(scope="module")
def contact() -> WheelsetContact:
    return WheelsetContact.create(build_contact_model())


def straight() -> TrackLayout:
    return TrackLayout(radius_m=1e9, clothoid_length_m=10.0, curve_length_m=100.0, cant_m=0.0,
                       widening_m=0.0, grade=0.0, direction=1, gauge_m=1.435)


def run_curve(contact, spec, radius, speed, t_run, dt=None, direction=1):
    m = build_model([spec], contact=contact, dt=dt)
    lay = TrackLayout.from_radius(radius, direction=direction)
    tr = build_track(lay, -50.0, lay.clothoid_end_m + 200.0, defect=False)
    st = initial_state(m, tr, lay.clothoid_end_m + 40.0, speed)
    sim = Simulation(m, tr, st, Drive.constant(m, v_target=speed))
    sim.settle()
    return m, sim.run(t_run)


def tail_mean(x: np.ndarray, frac: float = 0.5) -> float:
    return float(np.mean(x[int(len(x) * (1.0 - frac)):]))


@pytest.mark.parametrize("spec", [LOADED, EMPTY], ids=["loaded", "empty"])
def test_static_wheel_loads_equal_the_analytic_share(contact, spec):
    m = build_model([spec], contact=contact)
    tr = build_track(straight(), -200.0, 100.0, defect=False)
    st = initial_state(m, tr, -120.0, 5.0)
    sim = Simulation(m, tr, st, Drive.constant(m, v_target=5.0))
    sim.settle(1.0)
    r = sim.run(1.0)
    Y, Q = r.wheel_forces(0)
    share = spec.mass_t * 1e3 * G0 / 8.0
    for w, q in Q.items():
        assert abs(tail_mean(q) / share - 1.0) < 5e-3, w
    total = sum(tail_mean(q) for q in Q.values())
    assert abs(total / (spec.mass_t * 1e3 * G0) - 1.0) < 1e-3
    # straight track, centred: the lateral forces of a wheelset cancel
    for i in range(1, 5):
        assert abs(tail_mean(Y[f"w{i}R"] + Y[f"w{i}L"])) < 0.01 * share


def test_curving_flange_contact_on_the_leading_outer_wheels(contact):
    m, r = run_curve(contact, LOADED, 190.0, 8.0, 1.5)
    Y, Q = r.wheel_forces(0)
    from rail_mb.trio.kernel import MAX_PATCHES
    for ws in (0, 2):                               # leading wheelset of each bogie
        n = r.ws[-1, ws, 6:6 + 2 * MAX_PATCHES:2]    # right (outer) wheel patch loads
        d = r.ws[-1, ws, 7:7 + 2 * MAX_PATCHES:2]
        flange = (n > 0.0) & (np.abs(d) > 0.3)       # contact angle above 17 deg: flange
        assert flange.any(), (n, d)
        assert tail_mean(r.ws[:, ws, 4]) > 5e-3     # displaced outwards (to the right)
        aoa_lead = tail_mean(r.ws[:, ws, 5])
        aoa_trail = tail_mean(r.ws[:, ws + 1, 5])
        assert aoa_lead > aoa_trail > -1e-3         # leading axle steers worse than the trailing one
        i = ws + 1
        yq = {k: tail_mean(Y[k] / Q[k]) for k in (f"w{i}R", f"w{i}L", f"w{i + 1}R", f"w{i + 1}L")}
        assert max(yq, key=yq.get) == f"w{i}R"      # the largest Y/Q: the leading outer wheel
        assert 0.1 < yq[f"w{i}R"] < 1.2
        # inner leading wheel: lateral creep force towards the curve centre, saturated at
        # most: |Y/Q| <= (mu + tan d)/(1 - mu tan d) with the tread contact angle d < 0.06 rad
        mu, td = contact.model.mu, np.tan(0.06)
        assert -(mu + td) / (1.0 - mu * td) < yq[f"w{i}L"] < 0.0


def test_curving_mirrors_left_and_right(contact):
    _, rl = run_curve(contact, LOADED, 190.0, 8.0, 1.0, direction=1)
    _, rr = run_curve(contact, LOADED, 190.0, 8.0, 1.0, direction=-1)
    Yl, Ql = rl.wheel_forces(0)
    Yr, Qr = rr.wheel_forces(0)
    scale = 110e3
    for i in range(1, 5):
        for a, b in (("R", "L"), ("L", "R")):
            assert abs(tail_mean(Yl[f"w{i}{a}"]) + tail_mean(Yr[f"w{i}{b}"])) < 0.01 * scale
            assert abs(tail_mean(Ql[f"w{i}{a}"]) - tail_mean(Qr[f"w{i}{b}"])) < 0.01 * scale


def _halving(contact, radius):
    _, r1 = run_curve(contact, LOADED, radius, 8.0, 1.0, dt=1e-4)
    _, r2 = run_curve(contact, LOADED, radius, 8.0, 1.0, dt=5e-5)
    Y1, Q1 = r1.wheel_forces(0)
    Y2, Q2 = r2.wheel_forces(0)
    ymax = max(abs(tail_mean(y)) for y in Y1.values())
    for w in Y1:
        dy = abs(tail_mean(Y1[w]) - tail_mean(Y2[w]))
        assert dy < 0.02 * max(abs(tail_mean(Y1[w])), 0.1 * ymax), (w, tail_mean(Y1[w]), tail_mean(Y2[w]))
        dyq = abs(tail_mean(Y1[w] / Q1[w]) - tail_mean(Y2[w] / Q2[w]))
        assert dyq < 0.02 * max(abs(tail_mean(Y1[w] / Q1[w])), 0.1), w


def test_time_step_halving_changes_curving_forces_by_less_than_2_percent(contact):
    _halving(contact, 190.0)


@pytest.mark.slow
@pytest.mark.parametrize("radius", [150.0, 250.0, 300.0])
def test_curving_radius_sweep(contact, radius):
    m, r = run_curve(contact, LOADED, radius, 8.0, 1.5)
    Y, Q = r.wheel_forces(0)
    for i in (1, 3):                                # per bogie: the leading outer wheel has the largest Y/Q
        yq = {k: tail_mean(Y[k] / Q[k]) for k in (f"w{i}R", f"w{i}L", f"w{i + 1}R", f"w{i + 1}L")}
        assert max(yq, key=yq.get) == f"w{i}R", yq
    _halving(contact, radius)


def test_too_light_tare_is_refused(contact):
    with pytest.raises(InputError, match="tare_t"):
        build_model([WagonSpec(12.8, 1.98, 9.0, 0.0)], contact=contact)


def test_bogies_must_fit_under_the_carbody(contact):
    with pytest.raises(InputError, match="bogie_spacing_m"):
        build_model([WagonSpec(15.0, 0.5, 24.0, 0.0)], contact=contact)


def test_divergence_is_reported_with_the_state(contact):
    # a step far above the stability limit of the wheel on the track panel
    m = build_model([LOADED], contact=contact, dt=1e-3)
    tr = build_track(straight(), -200.0, 100.0, defect=False)
    sim = Simulation(m, tr, initial_state(m, tr, -120.0, 5.0), Drive.constant(m, v_target=5.0))
    with pytest.raises(MBDivergence) as exc:
        sim.run(2.0)
    assert exc.value.state.q.shape == (m.n_bodies, 6)
    assert exc.value.t > 0.0
    assert sim.status == "failed"


def test_running_off_the_track_table_stops(contact):
    m = build_model([LOADED], contact=contact)
    tr = build_track(straight(), -200.0, -105.0, defect=False)
    sim = Simulation(m, tr, initial_state(m, tr, -120.0, 10.0), Drive.constant(m, v_target=10.0))
    with pytest.raises(MBDivergence, match="tabulated track"):
        sim.run(2.0)


def test_chunked_stepping_equals_one_call(contact):
    """The kernel keeps no state outside TrioState (its scratch arrays are rebuilt per call): a
    run in 0.02 s chunks gives bit-identical records, and so the same DF_EN, as one call."""
    m = build_model([EMPTY], contact=contact)
    lay = TrackLayout.from_radius(190.0)
    tr = build_track(lay, -50.0, lay.clothoid_end_m + 200.0, defect=False)
    out = []
    for chunk in (0.4, 0.02):
        sim = Simulation(m, tr, initial_state(m, tr, lay.clothoid_end_m + 40.0, 6.0), Drive.constant(m, v_target=6.0))
        sim.settle(0.2)
        out.append(sim.run(0.4, chunk=chunk))
    a, b = out
    assert a.ws.shape == b.ws.shape
    assert np.array_equal(a.ws, b.ws) and np.array_equal(a.wagon, b.wagon)
    assert a.en_indexes(0)[1].df_en == b.en_indexes(0)[1].df_en
