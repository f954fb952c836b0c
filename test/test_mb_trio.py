"""The wagon trio (issue 9 sec. 3): buffers and hooks between the wagons, in-train force,
longitudinal momentum balance under braking, DF_EN against a constant compressive force."""
from __future__ import annotations

import numpy as np
import pytest

from rail_core.catalogue import vehicle_data
from rail_core.scenario import Scenario
from rail_core.track import TrackLayout
from rail_core.units import G0
from rail_ltd.resistance import davis_specific, roeckl_specific
from rail_mb.contact import WheelsetContact, build_contact_model
from rail_mb.trio import Drive, Simulation, build_model, initial_state
from rail_mb.trio.kernel import BP_RS
from rail_mb.trio.ltd_drive import LTDInputs
from rail_mb.trio.track import build_track

from conftest import REPO

REFERENCE = REPO / "scenarios" / "reference.yaml"


@pytest.fixture(scope="module")
def scenario() -> Scenario:
    return Scenario.load(REFERENCE)


@pytest.fixture(scope="module")
def model(scenario):
    return build_model(scenario, 3, contact=WheelsetContact.create(build_contact_model()))


def straight() -> TrackLayout:
    return TrackLayout(radius_m=1e9, clothoid_length_m=10.0, curve_length_m=100.0, cant_m=0.0,
                       widening_m=0.0, grade=0.0, direction=1, gauge_m=1.435)


def run(model, layout, s0, speed, drive, t_run=2.0, resistances=False, settle_drive=None):
    tr = build_track(layout, s0 - 120.0, s0 + 200.0, defect=False)
    sim = Simulation(model, tr, initial_state(model, tr, s0, speed), settle_drive or drive,
                     resistances=resistances)
    sim.settle()
    sim.drive = drive
    return sim, sim.run(t_run)


def tail(x, frac=0.5):
    return x[int(len(x) * (1.0 - frac)):].mean(axis=0)


def test_inner_buffers_carry_the_end_compression(model):
    F = 200e3
    _, r = run(model, straight(), -100.0, 8.0, Drive.constant(model, f_front=-F, f_rear=-F))
    for c in range(2):
        cp = tail(r.coupling[:, c])
        assert cp[0] == pytest.approx(0.0, abs=1.0)             # hook slack in compression
        assert cp[2] + cp[6] == pytest.approx(F, rel=0.05)       # sum of the two buffers' longitudinal force
        assert cp[1] == pytest.approx(cp[5], rel=0.01)           # straight track: both sides alike
        assert abs(cp[3]) < 1e-3 * F and abs(cp[7]) < 1e-3 * F   # no lateral component
    # unequal buffer heights (loaded front wagon lower than the lighter middle one): the contact
    # normal tilts, pushing the lower buffer down by about F dh / (2 R_sphere)
    h = np.array([w.cog_height for w in model.wagons]) - model.wg[:, 1]   # buffer height above rail
    dh = h[1] - h[0]
    assert dh > 0.0
    cp = tail(r.coupling[:, 0])
    expect = cp[1] * dh / (2.0 * model.bufpar[BP_RS])
    assert cp[4] == pytest.approx(expect, rel=0.2)


@pytest.fixture(scope="module")
def curve_runs(model):
    lay = TrackLayout.from_radius(190.0)
    out = {}
    for F in (0.0, 150e3, 300e3):
        _, out[F] = run(model, lay, lay.clothoid_end_m + 60.0, 8.0,
                        Drive.constant(model, f_front=-F, f_rear=-F, v_target=0.0),
                        settle_drive=Drive.constant(model, f_front=-F, f_rear=-F, v_target=8.0))
    return out


def test_compression_in_a_curve_closes_the_inner_buffers_and_pushes_outwards(curve_runs):
    r = curve_runs[300e3]
    for c in range(2):
        cp = tail(r.coupling[:, c])
        # left curve: the inner (left) buffers carry the force, the outer (right) ones open
        assert cp[5] > 0.9 * 300e3 and cp[1] < 0.05 * 300e3
        # the angled buffer faces push the front wagon of the pair outwards (to the right)
        assert cp[7] > 0.0


def test_df_en_of_the_middle_wagon_rises_with_compressive_force(curve_runs):
    df = [curve_runs[F].en_indexes(1)[1].df_en for F in (0.0, 150e3, 300e3)]
    assert df[0] < df[1] < df[2], df


def test_braking_follows_the_momentum_balance(model):
    """Straight level track, no in-train force: the trio decelerates at (brake + running
    resistance) / (mass + spin inertia / r0^2), as the LTD's vehicles do."""
    B = 20e3
    _, r = run(model, straight(), -100.0, 6.0, Drive.constant(model, brake=B / 4.0), t_run=2.0,
               resistances=True, settle_drive=Drive.constant(model, brake=B / 4.0, v_target=6.0))
    t, v = r.t, r.wagon[:, 1, 1]
    k = len(t) // 3
    a = np.polyfit(t[k:], v[k:], 1)[0]
    vd = vehicle_data()
    m = sum(w.spec.mass_t * 1e3 for w in model.wagons)
    r0 = model.contact.model.R0
    m_rot = sum(4.0 * w.spin_inertia / r0 ** 2 for w in model.wagons)
    f = 3.0 * B + m * G0 * davis_specific(float(v.mean()), vd["wagon_davis_a"], vd["wagon_davis_c"])
    assert roeckl_specific(0.0) == 0.0
    assert a == pytest.approx(-f / (m + m_rot), rel=0.01)


def test_ltd_inputs_pick_the_trio_columns():
    n, nv = 5, 41
    t = np.linspace(0.0, 1.0, n)
    pos = np.tile(np.arange(nv, dtype=float), (n, 1))
    cf = np.tile(np.arange(nv - 1, dtype=float) * 10.0, (n, 1))
    li = LTDInputs.from_arrays(t, pos, pos, pos, cf, first_vehicle=20)
    assert li.position[0].tolist() == [19.0, 20.0, 21.0]   # vehicles 20, 21, 22
    assert li.f_front[0] == 180.0                           # coupling 19 joins vehicles 19 and 20
    assert li.f_rear[0] == 210.0                            # coupling 22 joins vehicles 22 and 23


def test_mb_plcf_refuses_two_axle_wagons():
    from rail_core.errors import InputError
    from rail_core.scenario import WagonSpec
    from rail_mb.trio.scurve import plcf_at_df_en_1

    with pytest.raises(InputError, match="wagon_type"):
        plcf_at_df_en_1(WagonSpec(9.0, 2.2, 22.0, 0.0), 190.0, "two_axle")


@pytest.mark.slow
def test_mb_plcf_of_a_loaded_wagon_exceeds_the_empty_one():
    """The mb PLCF option (S-curve force at DF_EN = 1): more payload, more permissible force."""
    from rail_core.scenario import WagonSpec
    from rail_mb.trio.scurve import plcf_at_df_en_1

    empty = plcf_at_df_en_1(WagonSpec(9.0, 2.2, 22.0, 0.0), 190.0, f_max_kN=700.0)
    half = plcf_at_df_en_1(WagonSpec(9.0, 2.2, 22.0, 20.0), 190.0, f_max_kN=700.0)
    assert 100e3 < empty < half
