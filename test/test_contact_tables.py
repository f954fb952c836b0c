"""Tables against the direct geometry, wheelset kernel invariants, cache round trip."""
from __future__ import annotations

import numpy as np
import pytest

from rail_core.errors import InputError

from rail_mb.contact import geometry as geo
from rail_mb.contact.tables import MAX_PATCHES, N_PATCH_FIELDS, WheelsetContact, build_tables, table_lookup
from rail_mb.contact.wheelset import build_contact_model


@pytest.fixture(scope="session")
def cache_home(tmp_path_factory):
    return tmp_path_factory.mktemp("cache")


@pytest.fixture(autouse=True)
def _cache_env(cache_home, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(cache_home))


@pytest.fixture(scope="session")
def wc(cache_home):
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("XDG_CACHE_HOME", str(cache_home))
        m = build_contact_model()
        return WheelsetContact.create(m, build_tables(m, grid=TEST_GRID))


# default roll / yaw grids, u restricted to the poses of these tests (build time; the default u grid
# [-50, 20] mm takes ~28 s on one core)
TEST_GRID = {"u": (-0.025, 0.0, 1e-4)}


def test_lookup_matches_direct_kernel(wc):
    T = wc.tables
    pm = wc.model.pairs["right"]
    out = np.zeros((geo.N_PATCHES, geo.N_FIELDS))
    for u, phi, psi in ((-0.0105, 0.0, 0.0), (-0.0152, 0.004, 0.01), (-0.0043, -0.01, -0.02)):
        table_lookup(T.right, T.u0, T.du, T.phi0, T.dphi, T.psi0, T.dpsi, u, phi, psi, out)
        ref = geo.pair_geometry(pm, u, phi, psi)
        k, j = int(np.argmin(ref[:, 0])), int(np.argmin(out[:, 0]))
        assert out[j, 0] == pytest.approx(ref[k, 0], abs=5e-6)       # gap within 5 um
        assert out[j, geo.G_DELTA] == pytest.approx(ref[k, geo.G_DELTA], abs=5e-3)
        assert out[j, geo.G_S] == pytest.approx(ref[k, geo.G_S], abs=2e-4)


def test_cache_round_trip(wc, monkeypatch):
    """The second build reads the cache file (the fill kernel is not called) and gives equal arrays."""
    from rail_mb.contact import tables as tb
    calls = []
    real = tb._fill
    monkeypatch.setattr(tb, "_fill", lambda *a: (calls.append(1), real(*a)))
    t2 = build_tables(wc.model, grid=TEST_GRID)
    assert not calls
    assert t2.key == wc.tables.key and np.array_equal(t2.right, wc.tables.right)
    assert np.array_equal(t2.left, wc.tables.left)


def test_wheelset_symmetry_and_flange_contact(wc):
    st = np.array([0.0, 2.2e-4, 0.0, 0.0, 10.0, 0, 0, 0, 0, -10.0 / 0.46])
    p0, t0 = wc.evaluate(st)
    assert abs(t0[1]) < 1e-6 * abs(t0[2])                            # centred: no net lateral force
    st[0] = 4e-3
    pa, ta = wc.evaluate(st.copy())
    sm = st.copy()
    sm[0] = -4e-3
    pb, tb = wc.evaluate(sm)
    assert ta[1] == pytest.approx(-tb[1], rel=1e-6) and ta[2] == pytest.approx(tb[2], rel=1e-6)
    # large lateral shift towards the right: right flange in contact at a steep angle
    st[0] = 9e-3
    st[1] = -2e-3
    p, t = wc.evaluate(st)
    assert np.any((p[0, :, 0] > 0) & (np.abs(np.degrees(p[0, :, 3])) > 50.0))
    assert t[1] < 0                                                  # flange pushes the wheelset back


SMALL = {"phi": (-0.004, 0.004, 0.002), "psi": (0.0, 0.005, 0.005)}   # fast tables, default u grid


def test_gauge_widening_20mm_in_table_range():
    """20 mm widening, y = 17 mm: the left wheel sits at u = -37.5 mm, which the old table
    (u >= -30 mm) clamped silently (table FN 112-665 kN vs 36 kN direct)."""
    from rail_mb.contact.wheelset import WheelsetState, solve_vertical, wheel_pose
    m = build_contact_model(gauge_widening=0.02)
    st0 = WheelsetState(y=0.017, vx=10.0, vpitch=-10.0 / 0.46)
    assert wheel_pose(m, st0, "left")["u"] == pytest.approx(-0.0375, abs=2e-4)
    st, pats = solve_vertical(m, st0, "left", 5e4)
    fn_direct = sum(p["FN"] for p in pats)
    wc = WheelsetContact.create(m, build_tables(m, grid=SMALL, use_cache=False))
    state = np.array([st.y, st.z, 0.0, 0.0, 10.0, 0.0, 0.0, 0.0, 0.0, -10.0 / 0.46])
    p, _ = wc.evaluate(state)
    assert p[1, :, 0].sum() == pytest.approx(fn_direct, rel=0.02)
    # a table that does not reach the pose raises instead of clamping
    narrow = dict(SMALL, u=(-0.030, 0.020, 1e-4))
    wn = WheelsetContact.create(m, build_tables(m, grid=narrow, use_cache=False))
    with pytest.raises(InputError, match="u"):
        wn.evaluate(state)


def test_default_u_grid_covers_widening_and_clearance():
    from rail_mb.contact.tables import default_grid
    from rail_mb.contact.wheelset import WheelsetState, wheel_pose
    lo, hi, _ = default_grid()["u"]
    m = build_contact_model(gauge_widening=0.025)
    for y in (-0.02, 0.02):
        for side in ("left", "right"):
            assert lo < wheel_pose(m, WheelsetState(y=y), side)["u"] < hi


@pytest.mark.parametrize("bad, field", [
    (np.zeros(9), "state"), (np.full(10, np.nan), "state"), (np.array(["a"] * 10), "state"),
    (np.zeros((2, 5)), "state")])
def test_evaluate_rejects_bad_state(wc, bad, field):
    with pytest.raises(InputError, match=field):
        wc.evaluate(bad)


def test_evaluate_rejects_bad_outputs_and_bound(wc):
    st = np.array([0.0, 2.2e-4, 0.0, 0.0, 10.0, 0, 0, 0, 0, -10.0 / 0.46])
    with pytest.raises(InputError, match="patches"):
        wc.evaluate(st, patches=np.zeros((2, 2, 12)))
    with pytest.raises(InputError, match="patches"):
        wc.evaluate(st, patches=np.zeros((2, MAX_PATCHES, N_PATCH_FIELDS), dtype=np.float32))
    with pytest.raises(InputError, match="patches"):
        wc.evaluate(st, patches=np.zeros((2, MAX_PATCHES, 2 * N_PATCH_FIELDS))[:, :, ::2])
    with pytest.raises(InputError, match="total"):
        wc.evaluate(st, total=np.zeros(5))
    with pytest.raises(InputError, match="bound"):
        WheelsetContact.create(wc.model, wc.tables, bound=7)
    with pytest.raises(InputError, match="nx"):
        WheelsetContact.create(wc.model, wc.tables, nx=0)
    import dataclasses
    with pytest.raises(InputError, match="bound"):
        dataclasses.replace(wc, bound=3).evaluate(st)


def _fz_solve(wc, y, roll, yaw, q=1e5):
    from scipy.optimize import brentq

    def f(z):
        return -wc.evaluate(np.array([y, z, roll, yaw, 10.0, 0, 0, 0, 0, -10.0 / 0.46]))[1][2] - q
    z = brentq(f, -5e-3, 2e-3, xtol=1e-11)
    return wc.evaluate(np.array([y, z, roll, yaw, 10.0, 0, 0, 0, 0, -10.0 / 0.46]))


@pytest.mark.parametrize("roll, yaw", [(0.0, 0.0), (1e-3, 3e-3)])
def test_force_continuity_sweep_in_y(wc, roll, yaw):
    """Wheelset load 100 kN, y = 0 .. 6.4 mm (tread to flange) in 5 um steps: no zone force jumps.
    Before, a zone missing at one of the 8 cell corners was dropped (tread 59.5 kN -> 0 in one
    step). The residual steepest step is where the rigid contact point jumps between two tread
    minima on S1002/UIC60 (the direct model jumps there; the table ramps it over one u cell)."""
    from rail_mb.contact.tables import PF_FN, PF_FY
    fn = []
    fy = []
    for y in np.arange(0.0, 0.0064, 5e-6):
        p, t = _fz_solve(wc, y, roll, yaw)
        # per wheel (patch rows are ordered by S and may shift when a patch appears)
        fn.append(np.concatenate([p[:, :, PF_FN].sum(axis=1), p[:, :, PF_FY].sum(axis=1)]))
        fy.append(t[1])
    dfn = np.abs(np.diff(np.array(fn), axis=0)).max()
    dfy = np.abs(np.diff(np.array(fy))).max()
    assert dfn < 5e3, dfn            # wheel Q and Y: < 5 % of the wheel load per 5 um step
    assert dfy < 5e3, dfy


def test_random_pose_agreement_with_direct_geometry(wc):
    """Random poses in the table range: gap (lowest zone) within a few um of the direct geometry."""
    rng = np.random.default_rng(7)
    T = wc.tables
    pm = wc.model.pairs["right"]
    out = np.zeros((geo.N_PATCHES, geo.N_FIELDS))
    err = []
    yaw = []
    for _ in range(300):
        u = rng.uniform(-0.020, -0.004)
        phi = rng.uniform(-0.02, 0.02)
        psi = rng.uniform(-0.03, 0.03)
        assert table_lookup(T.right, T.u0, T.du, T.phi0, T.dphi, T.psi0, T.dpsi, u, phi, psi, out) == 0
        ref = geo.pair_geometry(pm, u, phi, psi)
        err.append(abs(out[:, 0].min() - ref[:, 0].min()))
        yaw.append(abs(psi))
    err, yaw = np.array(err), np.array(yaw)
    assert np.percentile(err, 95) < 2e-6, np.percentile(err, 95)
    # up to 24 mrad (A-2.2's range); beyond, the flank gap at 15-20 mrad roll changes by ~1 mm between
    # the top yaw nodes (1 pose of 300 off by 0.4 mm, docs/contact.md "Not done")
    assert err[yaw < 0.024].max() < 1e-4, err[yaw < 0.024].max()


def test_lookup_continuous_at_zero_yaw(wc):
    """Even fields are interpolated in yaw^2 and the lead as x/yaw: no kink at yaw = 0."""
    T = wc.tables
    out = np.zeros((geo.N_PATCHES, geo.N_FIELDS))
    g = []
    for psi in (-2e-4, -1e-4, 0.0, 1e-4, 2e-4):
        table_lookup(T.right, T.u0, T.du, T.phi0, T.dphi, T.psi0, T.dpsi, -0.0105, 0.0, psi, out)
        g.append((out[0, 0], out[0, geo.G_X]))
    g = np.array(g)
    assert abs(g[1, 0] - g[2, 0]) < 1e-10 and abs(g[3, 0] - g[2, 0]) < 1e-10    # gap even, flat at 0
    assert g[3, 1] == pytest.approx(-g[1, 1], rel=1e-9) and g[2, 1] == 0.0        # lead odd, linear
    assert g[4, 1] == pytest.approx(2 * g[3, 1], rel=1e-3)


def test_corrupt_or_mismatched_cache_is_rebuilt(wc, cache_home):
    from rail_mb.contact import tables as tb
    grid = dict(SMALL, u=(-0.012, -0.010, 1e-4))
    t1 = build_tables(wc.model, grid=grid)
    path = tb.cache_dir() / f"tables-{t1.key}.npz"
    assert path.is_file()
    path.write_bytes(b"not a zip")
    t2 = build_tables(wc.model, grid=grid)
    assert np.array_equal(t2.right, t1.right)
    np.savez(path, right=np.zeros((2, 2, 2, 2, geo.N_FIELDS)), left=np.zeros((2, 2, 2, 2, geo.N_FIELDS)), format=np.int64(tb.FORMAT_VERSION))
    t3 = build_tables(wc.model, grid=grid)
    assert np.array_equal(t3.right, t1.right)
    assert not list(path.parent.glob("*.tmp"))


def test_cache_key_covers_sources_format_and_rail_depth(wc, monkeypatch):
    from rail_core import jit
    from rail_mb.contact import geometry as g
    from rail_mb.contact import tables as tb
    from rail_mb.profiles import s1002, uic60
    grid = dict(SMALL, u=(-0.012, -0.010, 1e-4))
    k0 = build_tables(wc.model, grid=grid, use_cache=False).key
    monkeypatch.setattr(tb, "FORMAT_VERSION", tb.FORMAT_VERSION + 1)
    assert build_tables(wc.model, grid=grid, use_cache=False).key != k0
    monkeypatch.undo()
    orig = jit.source_hash
    monkeypatch.setattr(jit, "source_hash", lambda p: "x" + orig(p))
    assert build_tables(wc.model, grid=grid, use_cache=False).key != k0
    assert g.make_pair_model(s1002(), uic60(), 0.46, rail_depth=0.02).key != \
        g.make_pair_model(s1002(), uic60(), 0.46).key


@pytest.mark.parametrize("grid", [{"u": (-0.01, 0.01, 0.0)}, {"u": (0.01, -0.01, 1e-4)},
                                  {"phi": (0.0, 0.01, -1e-3)}, {"psi": (0.001, 0.01, 0.005)},
                                  {"u": "abc"}])
def test_build_tables_bad_grid(wc, grid):
    with pytest.raises(InputError, match="table grid"):
        build_tables(wc.model, grid=grid, use_cache=False)


def test_gap_gradient_carries_minima_near_folds(wc):
    """Flange root and flank at 10-24 mrad yaw (the two-patch region of oracle_v5): every tabulated
    minimum within 5 um of the direct geometry, also where the flank minimum exists at only some of
    the 8 cell corners. Each corner's gap is carried to the pose with its envelope-theorem gradient
    (tables._gap_at); before, the linear blend over the corners that have the minimum was off by
    tan(70 deg) x du: 205 um max on these poses (3.1 um now, measured)."""
    from rail_mb.contact.tables import table_lookup_w
    rng = np.random.default_rng(11)
    T = wc.tables
    pm = wc.model.pairs["right"]
    out = np.zeros((geo.N_PATCHES, geo.N_FIELDS))
    wz = np.zeros(geo.N_PATCHES)
    err, partial = [], 0
    for _ in range(200):
        u, phi, psi = rng.uniform(-0.006, -0.002), rng.uniform(-0.004, 0.004), rng.uniform(0.010, 0.024)
        table_lookup_w(T.right, T.u0, T.du, T.phi0, T.dphi, T.psi0, T.dpsi, u, phi, psi, out, wz, 2e-3)
        for z in geo.pair_geometry(pm, u, phi, psi):
            if z[0] >= 1.0:
                continue
            k = int(np.argmin(np.abs(out[:, geo.G_S] - z[geo.G_S])))
            assert abs(out[k, geo.G_S] - z[geo.G_S]) < 1e-3 and out[k, 0] < 1.0
            err.append(abs(out[k, 0] - z[0]))
            partial += wz[k] < 0.999
    assert partial >= 10                     # the fold cases are in the sample
    assert max(err) < 5e-6, max(err)


def test_gap_gradient_matches_finite_differences(wc):
    """dg/du, dg/dphi, dg/d(yaw^2) of _gap_at (envelope theorem) against central differences of the
    direct geometry at a tread, a root and a flank minimum."""
    from rail_mb.contact.tables import _gap_at
    pm = wc.model.pairs["right"]
    for u, phi, psi in ((-0.0100, 0.002, 0.005), (-0.0042, -2e-4, 0.016), (-0.0042, -2e-4, 0.022)):
        ref = geo.pair_geometry(pm, u, phi, psi)
        for z in ref:
            if z[0] >= 1.0:
                continue
            row = z[:10].copy()
            row[geo.G_X] /= psi                       # the table stores x/yaw
            q = psi * psi
            for dp in ((1e-6, 0.0, 0.0), (0.0, 1e-5, 0.0), (0.0, 0.0, 2e-6 * psi)):
                pp = geo.pair_geometry(pm, u + dp[0], phi + dp[1], np.sqrt(q + dp[2]))
                pm_ = geo.pair_geometry(pm, u - dp[0], phi - dp[1], np.sqrt(q - dp[2]))
                kp = int(np.argmin(np.abs(pp[:, geo.G_S] - z[geo.G_S])))
                km = int(np.argmin(np.abs(pm_[:, geo.G_S] - z[geo.G_S])))
                fd = pp[kp, 0] - pm_[km, 0]
                cs = (np.cos(psi), np.sin(psi))
                lin = _gap_at(row, u, phi, q, u + dp[0], phi + dp[1], q + dp[2], *cs) - \
                    _gap_at(row, u, phi, q, u - dp[0], phi - dp[1], q - dp[2], *cs)
                assert lin == pytest.approx(fd, rel=2e-3, abs=1e-12), (u, phi, psi, z[geo.G_S], dp)
