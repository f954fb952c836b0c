"""Quasi-static lateral balance of the middle wagon under in-train compression in a curve.

Checks the MB trio (rail_mb.trio) against a hand derivation, term by term (the derivation,
its sources and the measured table are in /work/coord/lateral_balance.md; docs/mb.md holds the
model). Set-up: the reference trio (scenarios/reference.yaml) in the full curve of its radius
(no twist defect), constant speed v, a constant compressive force F at both ends; after
settling, the means over the second half of the run are compared with:

(a) buffer lateral force. With the wagons on the chords of their pivots in a curve of radius R,
    d = p + o + c the distance from the coupling point to a wagon centre (p buffer projection,
    o overhang, c half bogie spacing), x1 x2 = (p + o)(p + o + 2c) the product of the pivot
    distances from the coupling point, and spherical heads of radius R_s whose force line joins
    the two sphere centres (R_s behind each face), the component normal to each carbody axis is
    (outwards under compression, first order in 1/R)

        H_front_wagon = F [ (d_A + d_B)/(2R) + (x1x2_A - x1x2_B) / (4 R R_s) ]
        H_rear_wagon  = F [ (d_A + d_B)/(2R) - (x1x2_A - x1x2_B) / (4 R R_s) ]

    (A the front, B the rear wagon of the coupling; the first term is half the relative yaw of
    the two carbodies, the classic string-lining term; the second the offset of the heads of two
    unequal wagons seen across 2 R_s). Buffer strokes s shorten p + o by s.
(b) cant deficiency: m (v^2/R cos(phi) - g sin(phi)) outwards in the track plane, sin(phi) = h/b.
(c) whole-wagon lateral balance: sum over the 4 wheelsets of SumY (force on the rails, outwards)
    = H_front + H_rear + (b); per bogie half of it (symmetric trio, equal end forces).
(d) roll: sum over wheelsets of (Q_out - Q_in)/2 = M / b_w, M the roll moment about the rail plane
    of (b) at each body's centre of gravity, of the buffer lateral forces at buffer height and of
    the vertical buffer components at the inner buffer's lateral offset; b_w = 1.5 m.
(e) leading outer wheel (Nadal): Y_out = SumY_lead - Y_in with the inner wheel's creep force
    saturated, Y_in = -mu Q_in (lateral creepage of the leading wheelset's angle of attack >> the
    saturation creepage), so Y/Q_out = (SumY_lead + mu Q_in) / Q_out; with SumY_lead = the free-
    curving (F = 0) value + the whole increment of its bogie's lateral force (flange-contact
    wheelset takes it), or with the MB's own SumY_lead.

Run: .venv/bin/python benchmarks/trio_lateral_balance.py [--force-kN 540] [--speed 6.8]
[--cant-mm H] [--override y25.primary_kx=1] (two trio runs of 4 s simulated, 0.5-3 min wall
depending on the load); the last output line is JSON.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

from rail_core.scenario import Scenario  # noqa: E402
from rail_core.track import TrackLayout  # noqa: E402
from rail_core.units import G0  # noqa: E402
from rail_mb.trio import Drive, Simulation, build_model, initial_state  # noqa: E402
from rail_mb.trio.kernel import BP_B, BP_P, BP_RS  # noqa: E402
from rail_mb.trio.track import build_track  # noqa: E402

REFERENCE = REPO / "scenarios" / "reference.yaml"


# ----------------------------------------------------------------------------- estimates
def coupling_terms(model, c: int, radius_m: float, strokes=(0.0, 0.0)) -> tuple[float, float]:
    """(k_A, k_B): lateral buffer force per unit compressive force on the front (A) and rear (B)
    wagon of inner coupling ``c`` (outwards > 0), term (a) of the module docstring."""
    p = float(model.bufpar[BP_P])
    Rs = float(model.bufpar[BP_RS])
    ga, gb = model.wagons[c].spec, model.wagons[c + 1].spec
    sa, sb = strokes
    x1a, x1b = p + ga.overhang_m - sa, p + gb.overhang_m - sb
    x2a, x2b = x1a + ga.bogie_spacing_m, x1b + gb.bogie_spacing_m
    da, db = 0.5 * (x1a + x2a), 0.5 * (x1b + x2b)
    half_yaw = (da + db) / (2.0 * radius_m)
    offset = (x1a * x2a - x1b * x2b) / (4.0 * radius_m * Rs)
    return half_yaw + offset, half_yaw - offset


def cant_deficiency_force(mass_kg: float, speed: float, radius_m: float, cant_m: float,
                          rail_spacing_m: float = 1.5) -> float:
    """Term (b): m (v^2/R cos phi - g sin phi) [N], outwards > 0 (negative: cant excess)."""
    s = cant_m / rail_spacing_m
    return mass_kg * (speed * speed / radius_m * math.sqrt(1.0 - s * s) - G0 * s)


def body_masses_heights(model, w: int) -> list[tuple[float, float]]:
    """(mass kg, centre-of-gravity height m) of the carbody (with payload), frames and wheelsets."""
    y = model.params["y25"]
    g = model.wagons[w]
    R0 = model.contact.model.R0
    return ([(2.0 * g.half_mass, g.cog_height), (2.0 * float(y["frame_mass"]), float(y["frame_cog_height"])),
             (4.0 * float(y["wheelset_mass"]), R0)])


def buffer_height(model, w: int) -> float:
    """Buffer centre height above rail [m] of wagon ``w`` (model.wg column WG_ZB is below the cog)."""
    return float(model.wagons[w].cog_height - model.wg[w, 1])


# ----------------------------------------------------------------------------- the MB run
@dataclasses.dataclass
class QuasiStaticRun:
    """Means over the second half of a constant-force run (SI): per wheelset of the trio Y, Q
    (n_ws, 2: R, L), y, aoa; per coupling the MB record columns (REC_CP); the final state."""

    model: object
    layout: TrackLayout
    force: float
    speed: float
    Y: np.ndarray
    Q: np.ndarray
    aoa: np.ndarray
    coupling: np.ndarray
    q: np.ndarray
    bq: np.ndarray
    wall_s: float
    simulated_s: float
    body_offset: np.ndarray     # (nb,) lateral offset of each body's cog from the track centreline [m], +right


def run_quasi_static(force_N: float, speed: float = 6.8, radius_m: float | None = None,
                     t_run: float = 2.0, settle_s: float | None = None, model=None,
                     scenario: Scenario | None = None, cant_m: float | None = None) -> QuasiStaticRun:
    """The trio of ``scenario`` (default the reference) in the full curve, ``force_N`` compression
    at both ends, held at ``speed`` while settling, then coasting ``t_run`` s (``cant_m``
    replaces the layout's cant)."""
    sc = scenario or Scenario.load(REFERENCE)
    model = model or build_model(sc, 3)
    lay = model.layout if radius_m is None else TrackLayout.from_radius(radius_m, 0.0, model.layout.direction)
    if cant_m is not None:
        lay = dataclasses.replace(lay, cant_m=float(cant_m))
    s0 = lay.clothoid_end_m + 60.0
    tr = build_track(lay, s0 - 120.0, s0 + 200.0, defect=False, params=model.params.get("track_mb"))
    drive = Drive.constant(model, f_front=-force_N, f_rear=-force_N, v_target=0.0)
    settle = Drive.constant(model, f_front=-force_N, f_rear=-force_N, v_target=speed)
    sim = Simulation(model, tr, initial_state(model, tr, s0, speed), settle)
    w0 = time.perf_counter()
    sim.settle(settle_s)
    sim.drive = drive
    r = sim.run(t_run)
    h = r.t.size // 2
    ws = r.ws[h:].mean(axis=0)
    q = sim.state.q
    off = np.zeros(q.shape[0])
    s_ref = float(np.mean(sim.state.s_ws))
    x_ref = float(np.mean(model.body_x[model.ws_body]))
    for i in range(q.shape[0]):
        si = s_ref + float(model.body_x[i]) - x_ref
        for _ in range(3):                                # project the cog on the centreline
            C, Rt = tr.frame(si)
            si += float((q[i, :3] - C) @ Rt[:, 0])
        C, Rt = tr.frame(si)
        off[i] = float((q[i, :3] - C) @ Rt[:, 1])
    return QuasiStaticRun(model, lay, force_N, float(r.wagon[h:, 1, 1].mean()),
                          ws[:, [0, 2]], ws[:, [1, 3]], ws[:, 5], r.coupling[h:].mean(axis=0),
                          q.copy(), sim.state.bq.copy(), time.perf_counter() - w0, float(r.t[-1]), off)


def mb_lateral_on_middle(run: QuasiStaticRun) -> tuple[float, float, float, float]:
    """MB buffer force components on the middle wagon, outwards (+) in its own axes:
    (lateral from coupling 20, lateral from coupling 21, vertical (down +) from 20, from 21)."""
    m, cp, q = run.model, run.coupling, run.q
    out = float(run.layout.direction)
    # coupling 0: components on wagon 0 (its rear half axes); the middle wagon gets the opposite
    ia, ib = m.cp_i[0]
    dpsi = q[ia, 5] - q[ib, 5]
    f_long = cp[0, 2] + cp[0, 6]
    f_lat = cp[0, 3] + cp[0, 7]
    lat20 = -(math.cos(dpsi) * f_lat + math.sin(dpsi) * f_long)
    vert20 = -(cp[0, 4] + cp[0, 8])
    # coupling 1: components on wagon 1 (the middle) directly
    lat21 = cp[1, 3] + cp[1, 7]
    vert21 = cp[1, 4] + cp[1, 8]
    return out * lat20, out * lat21, vert20, vert21


def balance_table(run: QuasiStaticRun, free: QuasiStaticRun | None = None, mu: float | None = None) -> dict:
    """Term table (N) of the middle wagon: estimate and MB for each term of the module docstring."""
    m, lay = run.model, run.layout
    out = float(lay.direction)
    o_side, i_side = (0, 1) if out > 0 else (1, 0)
    R, h_c = lay.radius_m, lay.cant_m
    b_w = float(m.params["track_mb"]["rail_lateral_spacing"])
    mu = float(m.contact.model.mu) if mu is None else float(mu)
    F = run.force
    strokes = [(float(run.bq[c, i_side, 0]), float(run.bq[c, i_side, 1])) for c in range(2)]
    kA0, kB0 = coupling_terms(m, 0, R)
    kA1, kB1 = coupling_terms(m, 1, R)
    kA0s, kB0s = coupling_terms(m, 0, R, strokes[0])
    kA1s, kB1s = coupling_terms(m, 1, R, strokes[1])
    fb = [float(run.coupling[c, 2] + run.coupling[c, 6]) for c in range(2)]   # MB longitudinal buffer force
    est = {"H20_on_middle": kB0s * fb[0], "H21_on_middle": kA1s * fb[1],
           "H20_on_middle_nominal": kB0 * F, "H21_on_middle_nominal": kA1 * F,
           "H20_on_front_wagon": kA0s * fb[0], "k_half_yaw": 0.5 * (kB0 + kA1)}
    lat20, lat21, v20, v21 = mb_lateral_on_middle(run)
    cp0 = run.coupling[0]
    mb = {"H20_on_middle": lat20, "H21_on_middle": lat21, "H20_on_front_wagon": out * (cp0[3] + cp0[7]),
          "F_buffers_20": fb[0], "F_buffers_21": fb[1]}
    mass = m.wagons[1].spec.mass_t * 1e3
    est["cant_deficiency"] = cant_deficiency_force(mass, run.speed, R, h_c, b_w)
    est["SumY_wagon"] = est["H20_on_middle"] + est["H21_on_middle"] + est["cant_deficiency"]
    ws = slice(4, 8)
    sumy = out * run.Y[ws].sum(axis=1)
    mb["SumY_wagon"] = float(sumy.sum())
    mb["SumY_ws"] = sumy.tolist()
    # balance with the MB's own buffer components (Newton for the whole wagon)
    est["SumY_wagon_from_MB_buffers"] = lat20 + lat21 + est["cant_deficiency"]
    # per bogie (symmetric: half of it each)
    est["SumY_bogie"] = 0.5 * est["SumY_wagon"]
    mb["SumY_bogie"] = [float(sumy[0] + sumy[1]), float(sumy[2] + sumy[3])]
    # roll moment about the rail plane -> sum of (Q_out - Q_in)/2 over the wagon
    s = h_c / b_w
    acc = run.speed ** 2 / R * math.sqrt(1.0 - s * s) - G0 * s
    M_inert = sum(mi * acc * hi for mi, hi in body_masses_heights(m, 1))
    hb = buffer_height(m, 1)
    b_buf = float(m.bufpar[BP_B])
    M_buf = (est["H20_on_middle"] + est["H21_on_middle"]) * hb
    # vertical buffer components (down +) at the inner buffer (offset b_buf towards the inner rail):
    # a downward force on the inner side loads the inner wheels
    M_vert = -(v20 + v21) * b_buf
    dq_est = (M_inert + M_buf + M_vert) / b_w
    # measured: the weight of the middle wagon's bodies at their lateral offsets (MB state); the
    # carbody is supported on the chord of its pivots, so its offset counts from that chord, which
    # lies (c^2 - x^2)/(2R) inside the centreline at x from the wagon centre
    nb_w = len(m.kind) // m.n_wagons
    c_half = 0.5 * m.wagons[1].spec.bogie_spacing_m
    halves = [int(i) for i in m.wagon_bodies[1]]
    x_c = 0.5 * sum(float(m.body_x[i]) for i in halves)
    M_off = 0.0
    for i in range(nb_w, 2 * nb_w):
        sag = (c_half ** 2 - (float(m.body_x[i]) - x_c) ** 2) / (2.0 * R) if i in halves else 0.0
        M_off += float(m.inertia[i, 0]) * G0 * math.sqrt(1.0 - s * s) * (out * float(run.body_offset[i]) + sag)
    est["roll_moment_offsets_MB"] = M_off
    est["dQ_wagon_with_MB_offsets"] = dq_est + M_off / b_w
    est["carbody_offset_MB"] = out * float(np.mean(run.body_offset[list(m.wagon_bodies[1])]))
    dq_mb = 0.5 * (run.Q[ws, o_side] - run.Q[ws, i_side])
    est.update({"roll_moment_cant": M_inert, "roll_moment_buffers": M_buf, "roll_moment_vertical": M_vert,
                "dQ_wagon": dq_est})
    mb["dQ_wagon"] = float(dq_mb.sum())
    mb["dQ_ws"] = dq_mb.tolist()
    mb["vertical_20_21"] = [v20, v21]
    # leading outer wheel of the front bogie (wheelset 5 of the trio = middle wagon ws1)
    j = 4
    Q0 = m.wagons[1].wheel_load * (math.sqrt(1.0 - s * s) + run.speed ** 2 / (G0 * R) * s)
    # vertical buffer components at the headstocks (L from the centre) shared by the pivots (+-c)
    c_half = 0.5 * m.wagons[1].spec.bogie_spacing_m
    L = 0.5 * m.wagons[1].body_length
    fv_front = (v20 * (L + c_half) - v21 * (L - c_half)) / (2.0 * c_half)
    # roll moment shared by the 4 wheelsets through the axlebox springs, except the part of each
    # wheelset's own SumY acting at axle height r0 (the wheelset's roll balance): dQ_ws =
    # (M / b_w - sum SumY r0 / b_w) / 4 + SumY_ws r0 / b_w, here with SumY from (c) and (e)
    r0 = float(m.contact.model.R0)
    sumy_lead_est = 0.5 * est["SumY_bogie"] if free is None else None
    if free is not None:
        sumy_free = out * free.Y[ws].sum(axis=1)
        inc = est["SumY_bogie"] - 0.5 * float(sumy_free.sum())
        sumy_lead_est = float(sumy_free[0]) + 0.5 * inc
    dq_lead = (dq_est - est["SumY_wagon"] * r0 / b_w) / 4.0 + sumy_lead_est * r0 / b_w
    est["dQ_lead"] = dq_lead
    Qo_est = Q0 + dq_lead + 0.25 * fv_front
    Qi_est = Q0 - dq_lead + 0.25 * fv_front
    Yo, Yi = out * run.Y[j, o_side], out * run.Y[j, i_side]
    Qo, Qi = run.Q[j, o_side], run.Q[j, i_side]
    mb.update({"Y_out_lead": float(Yo), "Y_in_lead": float(Yi), "Q_out_lead": float(Qo), "Q_in_lead": float(Qi),
               "YQ_out_lead": float(Yo / Qo), "mu_in_lead": float(-Yi / Qi), "aoa_lead": float(run.aoa[j])})
    est.update({"Q_out_lead": Qo_est, "Q_in_lead": Qi_est, "Y_in_lead": -mu * Qi_est})
    # Nadal estimate with the MB's SumY of the leading wheelset (checks the contact decomposition)
    est["Y_out_lead_given_MB_SumY"] = float(sumy[0]) + mu * Qi_est
    est["YQ_out_lead_given_MB_SumY"] = est["Y_out_lead_given_MB_SumY"] / Qo_est
    if free is not None:
        # independent of the loaded run's wheel forces: the free-curving SumY of the leading wheelset
        # plus its share of the bogie's increment; rigid bogie: moment balance about the leading axle, the yaw moments (longitudinal creep,
        # bowl and side-bearer friction) unchanged: half the pivot-force increment on each wheelset
        inc = est["SumY_bogie"] - 0.5 * float(sumy_free.sum())
        est["SumY_lead"] = float(sumy_free[0]) + 0.5 * inc
        est["SumY_lead_all"] = float(sumy_free[0]) + inc
        est["YQ_out_lead_all"] = (est["SumY_lead_all"] + mu * Qi_est) / Qo_est
        est["Y_out_lead"] = est["SumY_lead"] + mu * Qi_est
        est["YQ_out_lead"] = est["Y_out_lead"] / Qo_est
        mb["SumY_ws_free"] = sumy_free.tolist()
        mb["YQ_out_lead_free"] = float(out * free.Y[j, o_side] / free.Q[j, o_side])
    return {"force_kN": F / 1e3, "speed_mps": run.speed, "radius_m": R, "cant_m": h_c, "mu": mu,
            "estimate": est, "mb": mb}


def print_table(tab: dict) -> None:
    e, b = tab["estimate"], tab["mb"]
    kN = 1e-3
    rows = [
        ("(a) buffer lateral, coupling 20 on middle", e["H20_on_middle"], b["H20_on_middle"]),
        ("(a) buffer lateral, coupling 21 on middle", e["H21_on_middle"], b["H21_on_middle"]),
        ("(a) buffer lateral, coupling 20 on wagon 20", e["H20_on_front_wagon"], b["H20_on_front_wagon"]),
        ("(b) cant deficiency m(v^2/R - g h/b)", e["cant_deficiency"], None),
        ("(c) sum SumY middle wagon", e["SumY_wagon"], b["SumY_wagon"]),
        ("(c) same with the MB's buffer components", e["SumY_wagon_from_MB_buffers"], b["SumY_wagon"]),
        ("(c) SumY front bogie", e["SumY_bogie"], b["SumY_bogie"][0]),
        ("(c) SumY rear bogie", e["SumY_bogie"], b["SumY_bogie"][1]),
        ("(d) sum (Q_out - Q_in)/2 middle wagon", e["dQ_wagon"], b["dQ_wagon"]),
        ("(d) same + weight at the MB's body offsets", e["dQ_wagon_with_MB_offsets"], b["dQ_wagon"]),
        ("(d) (Q_out - Q_in)/2 leading ws", e["dQ_lead"], b["dQ_ws"][0]),
        ("(e) Q outer, leading ws", e["Q_out_lead"], b["Q_out_lead"]),
        ("(e) Q inner, leading ws", e["Q_in_lead"], b["Q_in_lead"]),
        ("(e) Y inner (creep, -mu Q_in), leading ws", e["Y_in_lead"], b["Y_in_lead"]),
        ("(e) Y outer given the MB's SumY_lead", e["Y_out_lead_given_MB_SumY"], b["Y_out_lead"]),
    ]
    if "SumY_lead" in e:
        rows += [("(e) SumY leading ws, free curving (MB input)", b["SumY_ws_free"][0], b["SumY_ws_free"][0]),
                 ("(e) SumY trailing ws, free curving (MB input)", b["SumY_ws_free"][1], b["SumY_ws_free"][1]),
                 ("(e) SumY leading ws (free + half bogie incr.)", e["SumY_lead"], b["SumY_ws"][0]),
                 ("(e) SumY trailing ws (free + half bogie incr.)",
                  b["SumY_ws_free"][1] + e["SumY_lead"] - b["SumY_ws_free"][0], b["SumY_ws"][1]),
                 ("(e) Y outer, leading ws", e["Y_out_lead"], b["Y_out_lead"])]
    print(f"F = {tab['force_kN']:.0f} kN, v = {tab['speed_mps']:.2f} m/s, R = {tab['radius_m']:.0f} m, "
          f"cant {tab['cant_m'] * 1e3:.0f} mm, mu {tab['mu']:.2f}  (kN, outwards +)")
    print(f"{'term':48s} {'estimate':>9s} {'MB':>9s}")
    print(f"{'carbody cog offset from centreline (mm, MB)':48s} {'':9s} {e['carbody_offset_MB'] * 1e3:9.1f}")
    for name, ev, mv in rows:
        ms = "" if mv is None else f"{mv * kN:9.2f}"
        print(f"{name:48s} {ev * kN:9.2f} {ms}")
    yq = [("(e) Y/Q outer, leading ws, given MB SumY", e["YQ_out_lead_given_MB_SumY"], b["YQ_out_lead"])]
    if "YQ_out_lead" in e:
        yq.append(("(e) Y/Q outer, leading ws", e["YQ_out_lead"], b["YQ_out_lead"]))
        yq.append(("(e) same if the leading ws took all", e["YQ_out_lead_all"], b["YQ_out_lead"]))
        yq.append(("(e) Y/Q outer leading ws, free curving", math.nan, b["YQ_out_lead_free"]))
    for name, ev, mv in yq:
        es = "" if math.isnan(ev) else f"{ev:9.3f}"
        print(f"{name:48s} {es:>9s} {mv:9.3f}")


def run_benchmark(repeat: int = 1, force_kN: float = 540.0, speed: float = 6.8, cant_mm: float | None = None,
                  overrides: dict | None = None) -> dict:
    """Two runs (F = 0 and F) of the reference trio; returns the table."""
    sc = Scenario.load(REFERENCE)
    model = build_model(sc, 3, overrides=overrides)
    cant = None if cant_mm is None else cant_mm * 1e-3
    free = run_quasi_static(0.0, speed, model=model, scenario=sc, cant_m=cant)
    loaded = run_quasi_static(force_kN * 1e3, speed, model=model, scenario=sc, cant_m=cant)
    tab = balance_table(loaded, free)
    tab["wall_s"] = free.wall_s + loaded.wall_s
    tab["simulated_s"] = free.simulated_s + loaded.simulated_s
    return tab


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--force-kN", type=float, default=540.0)
    ap.add_argument("--speed", type=float, default=6.8, help="m/s")
    ap.add_argument("--cant-mm", type=float, default=None, help="replace the layout's cant (mm)")
    ap.add_argument("--override", action="append", default=[], metavar="FILE.NAME=VALUE",
                    help="MB data-file override, e.g. y25.primary_kx=1 (the file's unit)")
    a = ap.parse_args(argv)
    ov: dict = {}
    for item in a.override:
        key, _, val = item.partition("=")
        f, _, name = key.partition(".")
        ov.setdefault(f, {})[name] = float(val)
    tab = run_benchmark(force_kN=a.force_kN, speed=a.speed, cant_mm=a.cant_mm, overrides=ov or None)
    print_table(tab)
    e, b = tab["estimate"], tab["mb"]
    print(json.dumps({"force_kN": tab["force_kN"], "speed_mps": tab["speed_mps"], "cant_m": tab["cant_m"],
                      "H_on_middle_est_kN": (e["H20_on_middle"] + e["H21_on_middle"]) / 1e3,
                      "H_on_middle_mb_kN": (b["H20_on_middle"] + b["H21_on_middle"]) / 1e3,
                      "SumY_wagon_est_kN": e["SumY_wagon"] / 1e3, "SumY_wagon_mb_kN": b["SumY_wagon"] / 1e3,
                      "YQ_out_lead_est": e.get("YQ_out_lead"), "YQ_out_lead_mb": b["YQ_out_lead"],
                      "SumY_ws_mb_kN": [x / 1e3 for x in b["SumY_ws"]],
                      "SumY_ws_free_mb_kN": [x / 1e3 for x in b.get("SumY_ws_free", [])],
                      "dQ_ws_mb_kN": [x / 1e3 for x in b["dQ_ws"]],
                      "wall_s": tab["wall_s"], "simulated_s": tab["simulated_s"]}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
