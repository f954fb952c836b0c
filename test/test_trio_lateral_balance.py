"""Quasi-static lateral balance of the middle wagon under in-train compression in a curve
(issue 9; the derivation is in benchmarks/trio_lateral_balance.py's docstring).

Fast: the first-order buffer-angle formula against the exact head geometry of the MB's own
settled-start placement (wagons on the chords of their pivots, heads just touching); a short
MB run of the trio in the full curve under 540 kN: the buffer lateral components follow the
formula, the wagon's wheel-rail forces balance the buffers and the cant (Newton for the whole
wagon), the leading inner wheel's creep force is saturated.
Slow: free curving and 540 kN, 2 s + 2 s each: the Nadal chain of the leading outer wheel
(rigid-bogie load sharing, roll transfer, saturated inner creep) against the MB."""
from __future__ import annotations

import importlib.util
import math
import sys

import numpy as np
import pytest

from rail_core.scenario import Scenario
from rail_core.track import TrackLayout
from rail_mb.contact import WheelsetContact, build_contact_model
from rail_mb.trio import build_model, initial_state
from rail_mb.trio.kernel import BP_B, BP_P, BP_RS
from rail_mb.trio.track import build_track

from conftest import REPO

_spec = importlib.util.spec_from_file_location("trio_lateral_balance", REPO / "benchmarks" / "trio_lateral_balance.py")
if _spec.name in sys.modules:
    tlb = sys.modules[_spec.name]
else:
    tlb = importlib.util.module_from_spec(_spec)
    sys.modules[_spec.name] = tlb                # dataclasses look their module up there
    _spec.loader.exec_module(tlb)


@pytest.fixture(scope="module")
def scenario() -> Scenario:
    return Scenario.load(tlb.REFERENCE)


@pytest.fixture(scope="module")
def model(scenario):
    return build_model(scenario, 3, contact=WheelsetContact.create(build_contact_model()))


def _rz_rx(psi: float, phi: float) -> np.ndarray:
    c, s = math.cos(psi), math.sin(psi)
    cp, sp = math.cos(phi), math.sin(phi)
    return np.array([[c, -s * cp, s * sp], [s, c * cp, -c * sp], [0.0, sp, cp]])


def exact_head_directions(model, q, side: int) -> list[tuple[float, float]]:
    """Lateral direction cosines of the head force line (sphere centre to sphere centre, as the
    kernel's Hertz contact) in the front and rear wagon's axes, +y (right), per inner coupling."""
    bp = model.bufpar
    out = []
    for c, (ia, ib) in enumerate(model.cp_i):
        xa, za, xb, zb = model.cp[c]
        Ra, Rb = _rz_rx(q[ia, 5], q[ia, 3]), _rz_rx(q[ib, 5], q[ib, 3])
        sgn = 1.0 if side == 0 else -1.0
        Pa = q[ia, :3] + Ra @ np.array([xa, sgn * bp[BP_B], za])
        Pb = q[ib, :3] + Rb @ np.array([xb, sgn * bp[BP_B], zb])
        ca = Pa - Ra[:, 0] * (bp[BP_P] - bp[BP_RS])
        cb = Pb + Rb[:, 0] * (bp[BP_P] - bp[BP_RS])
        n = (ca - cb) / np.linalg.norm(ca - cb)          # compression pushes the front wagon along n
        out.append((float(n @ Ra[:, 1]), float(-n @ Rb[:, 1])))
    return out


@pytest.mark.parametrize("radius, direction", [(150.0, 1), (190.0, 1), (300.0, 1), (190.0, -1)])
def test_buffer_angle_formula_matches_the_head_geometry(model, radius, direction):
    # the inner heads (left in a left curve) are the loaded ones; the formula is first order in
    # 1/R (second-order terms ~ (d/R)^2 ~ 0.3 % at R = 150 m), hence 1 %
    lay = TrackLayout.from_radius(radius, 0.0, direction)
    s0 = lay.clothoid_end_m + 60.0
    tr = build_track(lay, s0 - 120.0, s0 + 200.0, defect=False)
    st = initial_state(model, tr, s0, 5.0)
    inner = 1 if direction == 1 else 0
    out = float(direction)                               # outwards = +y in a left curve
    for c, (ka_exact, kb_exact) in enumerate(exact_head_directions(model, st.q, inner)):
        ka, kb = tlb.coupling_terms(model, c, radius)
        assert out * ka_exact == pytest.approx(ka, rel=0.01)
        assert out * kb_exact == pytest.approx(kb, rel=0.01)
        assert ka > 0.0 and kb > 0.0                     # compression pushes both wagons outwards
    # the short middle wagon between long ones: its own component is the smaller one
    ka0, kb0 = tlb.coupling_terms(model, 0, radius)
    assert kb0 < ka0


def test_cant_deficiency_force_signs():
    m, R, h = 40e3, 190.0, 0.142
    v_eq = math.sqrt(9.80665 * R * math.tan(math.asin(h / 1.5)))
    assert tlb.cant_deficiency_force(m, v_eq, R, h) == pytest.approx(0.0, abs=1e-6 * m)
    assert tlb.cant_deficiency_force(m, 0.0, R, h) == pytest.approx(-m * 9.80665 * h / 1.5)
    assert tlb.cant_deficiency_force(m, 1.2 * v_eq, R, h) > 0.0


@pytest.fixture(scope="module")
def compressed(model, scenario):
    # 1 s settling (heavily damped) + 1 s run, means over its second half: the balance below
    # closes to 0.3 kN (0.5 s of settling leaves 4 kN of transient, measured)
    return tlb.run_quasi_static(540e3, 6.8, model=model, scenario=scenario, t_run=1.0, settle_s=1.0)


def test_buffer_lateral_components_follow_the_curve_geometry(compressed):
    tab = tlb.balance_table(compressed)
    e, b = tab["estimate"], tab["mb"]
    # the carbodies sit 5-15 mm off the pivot chords on their suspensions, which turns the head
    # force line by up to dy / (2 R_s) ~ 3 mrad of its ~40 mrad: 10 % (6 % measured at 540 kN)
    for k in ("H20_on_middle", "H21_on_middle", "H20_on_front_wagon"):
        assert b[k] > 0.0, k                             # outwards
        assert b[k] == pytest.approx(e[k], rel=0.10), k


def test_wheel_rail_forces_balance_the_buffers_and_the_cant(compressed):
    tab = tlb.balance_table(compressed)
    e, b = tab["estimate"], tab["mb"]
    # Newton for the whole middle wagon, quasi-static: the residual lateral inertia of the
    # settled, coasting trio is below 1 kN (0.3 kN measured)
    assert b["SumY_wagon"] == pytest.approx(e["SumY_wagon_from_MB_buffers"], abs=1.0e3)
    # and with the formula's buffer components (their 10 % of ~45 kN)
    assert b["SumY_wagon"] == pytest.approx(e["SumY_wagon"], abs=5.0e3)
    # the compression wins over the cant excess: the wagon is pushed outwards
    assert e["cant_deficiency"] < 0.0 < b["SumY_wagon"]
    # leading wheelset of the front bogie: flange on the outer wheel, the inner wheel's lateral
    # creep saturated at about mu Q_in (plus the small normal-force part of the tread contact angle)
    assert b["mu_in_lead"] == pytest.approx(tab["mu"], rel=0.15)
    assert b["Y_out_lead"] > 0.0
    # its angle of attack lies between a rigid bogie's with centred axles (wheelbase / 2R) and
    # with the trailing axle radial (wheelbase / R)
    wb = float(compressed.model.params["y25"]["wheelbase"])
    R = tab["radius_m"]
    assert 0.9 * wb / (2.0 * R) < abs(b["aoa_lead"]) < 1.1 * wb / R


@pytest.fixture(scope="module")
def free_and_compressed(model, scenario):
    free = tlb.run_quasi_static(0.0, 6.8, model=model, scenario=scenario)
    return free, tlb.run_quasi_static(540e3, 6.8, model=model, scenario=scenario)


@pytest.mark.slow
def test_nadal_chain_of_the_leading_outer_wheel(free_and_compressed):
    free, loaded = free_and_compressed
    tab = tlb.balance_table(loaded, free)
    e, b = tab["estimate"], tab["mb"]
    # free curving: the wheelsets carry the cant excess alone
    sumy_free = sum(b["SumY_ws_free"])
    mass = free.model.wagons[1].spec.mass_t * 1e3
    cant = tlb.cant_deficiency_force(mass, free.speed, free.layout.radius_m, free.layout.cant_m)
    assert cant < 0.0                                   # cant excess at 6.8 m/s
    assert sumy_free == pytest.approx(cant, abs=1.5e3)
    # rigid bogie: the pivot-force increment splits about evenly between its wheelsets
    # (measured 11.6 / 10.0 kN of 21.6 kN at 540 kN); 3 kN on ~10 kN
    assert b["SumY_ws"][0] == pytest.approx(e["SumY_lead"], abs=3.0e3)
    # the estimated Y/Q of the leading outer wheel, (SumY_lead + mu Q_in) / Q_out, within 15 %:
    # the roll distribution puts Q_out 4 kN (7 %) low, SumY_lead 1.3 kN (12 %) low, measured
    assert b["YQ_out_lead"] == pytest.approx(e["YQ_out_lead"], rel=0.15)
