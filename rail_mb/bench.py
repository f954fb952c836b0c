"""``rail-safety bench mb``: wall time of the MB trio and the peer a user would pick.

Measures (after JIT warm-up) (1) the trio stepping on the reference scenario's track: us per
step, simulated and wall seconds of a window, and the share of the step spent in the
wheel-rail contact, the other force elements and the integration; (2) the same single-wagon
model integrated by scipy's ``solve_ivp`` (LSODA, stiff-capable, the generic choice) with the
same compiled force function over a short window, and the ratio of wall per simulated second.
The last output line is JSON.
"""
from __future__ import annotations

import time

import numpy as np


def _peer_rhs(sim):
    """y' = f(t, y) of a Simulation's model for scipy (explicit in every force, no implicit creep)."""
    from rail_mb.trio import kernel as K

    m, st = sim.model, sim.state
    nb, nws = m.n_bodies, m.n_wheelsets
    nfr = st.fr.size
    sizes = [nb * 6, nb * 6, nfr, nws * 3, nws * 3]
    cuts = np.cumsum(sizes)[:-1]
    rec = np.zeros((1, 1))
    base = list(sim.kernel_args(1, rec))
    inv = np.concatenate([np.repeat(m.inertia[:, :1], 3, axis=1), m.inertia[:, 1:]], axis=1)
    scratch = dict(Qf=np.zeros((nb, 6)), fdot=np.zeros(nfr), pacc=np.zeros((nws, 3)), Dws=np.zeros((nws, K.N_DWS)),
                   Rm=np.zeros((nb, 3, 3)), ax=np.zeros((nb, 2, 3)), om=np.zeros((nb, 3)),
                   trk=np.zeros((nws, 4, 3)), patches=np.zeros((2, K.MAX_PATCHES, K.N_PATCH_FIELDS)),
                   total=np.zeros(6), wsout=np.zeros((nws, K.REC_WS)), bacc=np.zeros((0, 2, 2)),
                   bstiff=np.zeros((0, 2, 2)), bdamp=np.zeros((0, 2, 2)), cpout=np.zeros((1, K.REC_CP)))
    s_ws = st.s_ws.copy()

    calls = {"n": 0, "t": 0.0}

    def f(t, y):
        calls["n"] += 1
        calls["t"] = max(calls["t"], t)
        if calls["n"] > PEER_MAX_CALLS:
            raise _Budget()
        q, v, fr, pq, pv = np.split(y, cuts)
        q = q.reshape(nb, 6)
        v = v.reshape(nb, 6)
        pq = pq.reshape(nws, 3)
        pv = pv.reshape(nws, 3)
        a = base
        K.forces(q, v, fr, pq, pv, s_ws, *a[8:24], *a[24:38], a[38], a[39], a[40], a[41], a[42], a[43],
                 a[44], 1.0, a[50], a[51], a[52], a[53], *a[54:60], a[60], a[61], a[62], *scratch.values())
        return np.concatenate([v.ravel(), (scratch["Qf"] / inv).ravel(), scratch["fdot"], pv.ravel(),
                               scratch["pacc"].ravel()])

    y0 = np.concatenate([st.q.ravel(), st.v.ravel(), st.fr, st.pq.ravel(), st.pv.ravel()])
    return f, y0, calls


PEER_MAX_CALLS = 20000     # the peer's budget of force evaluations (it is stopped there)


class _Budget(Exception):
    pass


def run_benchmark(repeat: int = 3) -> dict:
    from scipy.integrate import solve_ivp

    from rail_core.scenario import Scenario
    from rail_mb.trio import Drive, Simulation, build_model, initial_state
    from rail_mb.trio import kernel as K
    from rail_mb.trio.track import build_track

    import rail_core
    from pathlib import Path

    sc = Scenario.load(Path(rail_core.__file__).resolve().parents[1] / "scenarios" / "reference.yaml")
    model = build_model(sc, 3)
    lay = model.layout
    s0 = lay.clothoid_end_m - 30.0
    track = build_track(lay, s0 - 100.0, s0 + 200.0)

    def fresh(m, speed=6.0):
        sim = Simulation(m, track, initial_state(m, track, s0, speed), Drive.constant(m, v_target=speed))
        sim.settle(0.2)
        return sim

    sim = fresh(model)
    sim.advance(0.05)                                   # warm-up (JIT)
    best = None
    for _ in range(max(1, repeat)):
        sim = fresh(model)
        c0 = time.process_time()
        sim.advance(1.0)
        cpu = time.process_time() - c0
        if best is None or sim.wall_s < best[0]:
            best = (sim.wall_s, sim.steps, cpu)
    wall, steps, cpu_step = best
    us_step = wall / steps * 1e6
    cpu_us_step = cpu_step / steps * 1e6
    # shares of the step's CPU time (robust when other jobs share the cores): forces alone,
    # contact alone (same pose), the rest is the integration update; best of 3 each
    n = 2000
    rec = np.zeros((1, 1 + model.n_wheelsets * K.REC_WS + model.n_wagons * K.REC_WG + model.n_couplings * K.REC_CP))
    args = sim.kernel_args(n, rec)
    K.forces_loop(1, *args[1:], False)
    K.forces_loop(1, *args[1:], True)
    t_forces = t_contact = float("inf")
    for _ in range(3):
        c0 = time.process_time()
        K.forces_loop(n, *args[1:], False)
        t_forces = min(t_forces, (time.process_time() - c0) / n * 1e6)
        c0 = time.process_time()
        K.forces_loop(n, *args[1:], True)
        t_contact = min(t_contact, (time.process_time() - c0) / n * 1e6)
    share_contact = min(t_contact / cpu_us_step, 1.0)
    share_elements = max(t_forces - t_contact, 0.0) / cpu_us_step
    share_integration = max(1.0 - share_contact - share_elements, 0.0)
    # peer: scipy LSODA on the middle wagon alone, 0.05 s
    single = build_model([sc.trio[1]], contact=model.contact)
    ps = fresh(single)
    f, y0, calls = _peer_rhs(ps)
    T = 0.05
    t1 = time.perf_counter()
    try:
        sol = solve_ivp(f, (0.0, T), y0, method="LSODA", rtol=1e-5, atol=1e-9)
        peer_done, peer_t = bool(sol.success), T
    except _Budget:
        peer_done, peer_t = False, calls["t"]
    peer_wall = time.perf_counter() - t1
    ours = fresh(single)
    ours.advance(0.25)
    ours_rate = ours.wall_s / 0.25                      # wall s per simulated s
    peer_rate = peer_wall / max(peer_t, 1e-9)
    ref_window_s = 25.0
    return {"bench": "mb", "simulated_s": 1.0, "wall_s": round(wall, 4), "steps": int(steps),
            "us_per_step": round(us_step, 2), "cpu_us_per_step": round(cpu_us_step, 2),
            "real_time_factor": round(1.0 / wall, 3), "real_time_factor_cpu": round(1.0 / cpu_step, 3),
            "reference_window_estimate_wall_s": round(ref_window_s * wall, 1),
            "share_contact": round(share_contact, 3), "share_suspension_buffers": round(share_elements, 3),
            "share_integration": round(share_integration, 3),
            "peer": "scipy.integrate.solve_ivp LSODA (rtol 1e-5), single wagon, same compiled forces",
            "peer_simulated_s": peer_t, "peer_wall_s": round(peer_wall, 3), "peer_finished": peer_done,
            "peer_nfev": int(calls["n"]), "peer_wall_per_simulated_s": round(peer_rate, 2),
            "ours_single_wall_per_simulated_s": round(ours_rate, 4),
            "speedup_vs_peer": round(peer_rate / max(ours_rate, 1e-9), 1)}
