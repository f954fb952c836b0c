"""twin_node across processes: the summary equals the library twin at the run's peaks, /twin/indexes counts,
out-of-range flags, other runs ignored, a missing or invalid model (exit 2), and the latency on a 1 kHz stream.

A small twin (synthetic world, rail_twin.synthetic, fast tuning) is trained once per module. Each test has a
ROS domain of its own (conftest ``ros_domain``) with localhost discovery; every wait is bounded and waits on a
condition. The 1 kHz stream is paced by the wall clock (the pacing is the stream's rate, not a wait).
"""
from __future__ import annotations

import dataclasses
import json
import subprocess
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from rail_twin.model_io import SHIPPED_MODEL  # noqa: E402

rclpy = pytest.importorskip("rclpy")

from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from rclpy.duration import Duration  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from std_msgs.msg import String  # noqa: E402

from rail_core.errors import InputError  # noqa: E402
from rail_core.scenario import Scenario, WagonSpec  # noqa: E402
from rail_ros import msgs  # noqa: E402
from rail_ros.graph import node_command, ros_env  # noqa: E402
from rail_ros.qos import qos_profile  # noqa: E402
from rail_ros.summary import RunSummary, decode, encode  # noqa: E402
from rail_ros.topics import EN_INDEX_NAMES, coupling_names  # noqa: E402
from rail_ros.bench_twin import cpu_s, staircase  # noqa: E402
from rail_twin.model_io import JSON_NAME, load_model, save_model  # noqa: E402
from rail_twin.synthetic import synthetic_dataset  # noqa: E402
from rail_twin.twin import Twin  # noqa: E402

from ros_helpers import spin_until, start, stop  # noqa: E402

pytestmark = [pytest.mark.ros, pytest.mark.usefixtures("ros_domain")]
REPO = Path(__file__).resolve().parents[1]
SC = Scenario.load(REPO / "scenarios" / "reference.yaml")
TWIN = "rail_ros.nodes.twin_node"
RUN, OTHER = "twin-test0001", "twin-other0002"
FAST_TUNING = {"n_global": 16, "nm_maxfev": 40}
LATENCY_RATE_HZ = 50.0          # the node's /twin/indexes timer in the 1 kHz test


@pytest.fixture(scope="module")
def model_dir(tmp_path_factory) -> Path:
    X, Y = synthetic_dataset(60, seed=31)
    twin = Twin.train(X, Y, seed=0, gp=True, gp_restarts=0, tuning=FAST_TUNING, provenance={"dataset": "synthetic"})
    return save_model(twin, tmp_path_factory.mktemp("twin") / "model")


def _scenario(twin: Twin, n_wagons: int = 40, first: int = 20) -> Scenario:
    """The reference scenario with its trio, radius and speed moved to the middle of the training ranges."""
    mid = dict(zip(("t", "p", "lob", "bs"), range(4)))
    c = 0.5 * (twin.train_min + twin.train_max)
    trio = []
    for v in range(3):
        base = 4 * v
        bs = float(c[base + mid["bs"]])
        lob = float(c[base + mid["lob"]])
        bp = (SC.trio[0].length_over_buffers_m - SC.trio[0].bogie_spacing_m - 2 * SC.trio[0].overhang_m) / 2
        trio.append(WagonSpec(bogie_spacing_m=bs, overhang_m=(lob - bs - 2 * bp) / 2, tare_t=float(c[base]),
                              payload_t=float(c[base + mid["p"]])))
    sc = dataclasses.replace(SC, trio=tuple(trio), train=dataclasses.replace(SC.train, n_wagons=n_wagons,
                                                                             trio_first_vehicle=first))
    sc = sc.with_track(curve_radius_m=float(c[12])).with_operation(target_speed_kmh=float(c[13]))
    return Scenario.from_yaml(sc.to_yaml())


def _library(twin: Twin, sc: Scenario, front_N: float, rear_N: float):
    """The library twin at these peaks, inputs built here by name (not by the node's helper)."""
    w = {v: s for v, s in zip((20, 21, 22), sc.trio)}
    x = Twin.input_vector({**{k: v for v_, s in w.items() for k, v in (
        (f"tare_t_v{v_}", s.tare_t), (f"payload_t_v{v_}", s.payload_t),
        (f"length_over_buffers_m_v{v_}", s.length_over_buffers_m), (f"bogie_spacing_m_v{v_}", s.bogie_spacing_m))},
        "curve_radius_m": sc.track.curve_radius_m, "target_speed_kmh": sc.operation.target_speed_kmh,
        "lcf_front_kN": front_N / 1e3, "lcf_rear_kN": rear_N / 1e3})
    return x, twin.predict_one(x), twin.predict_distribution(x[None, :])


class Probe:
    """Publishers of /scenario, /ltd/couplings, /ltd/summary; subscribers of /twin/indexes and /twin/summary."""

    def __init__(self, node, ex) -> None:
        self.node, self.ex = node, ex
        self.indexes: list[tuple[int, JointState]] = []        # (receive time ns, message)
        self.summaries: list[DiagnosticArray] = []
        self.subs = [node.create_subscription(JointState, "/twin/indexes",
                                              lambda m: self.indexes.append((time.monotonic_ns(), m)),
                                              qos_profile("/twin/indexes")),
                     node.create_subscription(DiagnosticArray, "/twin/summary", self.summaries.append,
                                              qos_profile("/twin/summary"))]
        self.scenario = node.create_publisher(String, "/scenario", qos_profile("/scenario"))
        self.couplings = node.create_publisher(JointState, "/ltd/couplings", qos_profile("/ltd/couplings"))
        self.ltd = node.create_publisher(DiagnosticArray, "/ltd/summary", qos_profile("/ltd/summary"))

    def connected(self, timeout_s: float = 60.0) -> bool:
        return spin_until(self.ex, lambda: all(p.get_subscription_count() > 0
                                               for p in (self.scenario, self.couplings, self.ltd))
                          and all(sub.get_publisher_count() > 0 for sub in self.subs), timeout_s)

    def ltd_summary(self, run_id: str, sc: Scenario, n: int, values: dict, stamp_ns: int) -> None:
        s = RunSummary("/ltd/summary", run_id, sc.id, True, "", {"/ltd/couplings": n}, values,
                       {"status": "standstill"}, stamp_ns)
        self.ltd.publish(msgs.diagnostic_array([encode(s, "ltd_node")], stamp_ns, run_id))

    def twin_summary(self, timeout_s: float = 30.0) -> RunSummary:
        assert spin_until(self.ex, lambda: bool(self.summaries), timeout_s)
        return decode("/twin/summary", self.summaries[-1])

    def peak_sample(self, sc: Scenario, run_id: str, peak_N: float, i: int) -> None:
        """One /ltd/couplings sample: ``peak_N`` compression in coupling m-1, 0.9 of it in m, 10 kN elsewhere."""
        nc, m = sc.train.n_wagons, sc.train.middle_vehicle
        f = np.full(nc, -1e4)
        f[m - 2], f[m - 1] = -peak_N, -0.9 * peak_N
        self.couplings.publish(msgs.joint_state(coupling_names(nc), np.zeros(nc), np.zeros(nc), f, i * 10**6, run_id))

    def indexes_at(self, front_N: float, run_id: str | None = None) -> JointState | None:
        """The latest /twin/indexes (of ``run_id``, else of any run) for a front LCF of ``front_N``."""
        got = [mm for _, mm in self.indexes if (run_id is None or mm.header.frame_id == run_id)
               and mm.position[list(mm.name).index("lcf_front_N")] == front_N]
        return got[-1] if got else None


def test_summary_equals_library_twin_counts_match_and_other_runs_are_ignored(tmp_path, ros_node, model_dir):
    """1 kHz stream with a staircase of peaks, another run's larger forces interleaved: the node follows RUN."""
    twin = load_model(model_dir)
    sc = _scenario(twin)
    probe = Probe(*ros_node)
    p = start(tmp_path, TWIN, {"model": str(model_dir), "run_id": RUN, "publish_rate_hz": LATENCY_RATE_HZ,
                               "derail_rate_hz": 5.0})
    n, nc, m = 3000, sc.train.n_wagons, sc.train.middle_vehicle
    F, steps = staircase(n, nc, m - 2, m - 1, 25, seed=5)
    names = coupling_names(nc)
    sent: dict[int, int] = {}
    try:
        assert probe.connected(), (tmp_path / "node.log").read_text()
        probe.scenario.publish(String(data=sc.to_yaml()))
        assert spin_until(probe.ex, lambda: "LCF of couplings" in (tmp_path / "node.log").read_text(), 30.0)

        def publish() -> None:           # the stream, paced at 1 kHz; a foreign run every 10th sample
            t0 = time.monotonic()
            for i in range(n):
                delay = t0 + i * 1e-3 - time.monotonic()
                if delay > 0:
                    time.sleep(delay)
                if i % 10 == 5:
                    probe.couplings.publish(msgs.joint_state(names, np.zeros(nc), np.zeros(nc), np.full(nc, -9e5),
                                                             i * 10**6, OTHER))
                sent[i] = time.monotonic_ns()
                probe.couplings.publish(msgs.joint_state(names, np.zeros(nc), np.zeros(nc), F[i], i * 10**6, RUN))

        cpu0 = cpu_s(p.pid)
        th = threading.Thread(target=publish)
        th.start()
        spin_until(probe.ex, lambda: not th.is_alive(), 60.0)
        th.join(5.0)
        assert probe.couplings.wait_for_all_acked(Duration(seconds=30.0))
        assert spin_until(probe.ex, lambda: bool(probe.indexes) and probe.indexes[-1][1].header.stamp.sec * 10**9
                          + probe.indexes[-1][1].header.stamp.nanosec >= steps[-1] * 10**6, 30.0)
        cpu_per_sample = (cpu_s(p.pid) - cpu0) / (n + n // 10)
        peak = (-F[:, m - 2].min(), -F[:, m - 1].min())
        refined = (peak[0] + 310.0, peak[1] + 420.0)             # the LTD finds the peak between its samples
        probe.ltd_summary(OTHER, sc, 1, {"lcf_front_N": 9e5, "lcf_rear_N": 9e5}, 2)   # ignored
        probe.ltd_summary(RUN, sc, n, {"lcf_front_N": refined[0], "lcf_rear_N": refined[1]}, n * 10**6)
        s = probe.twin_summary()
        spin_until(probe.ex, lambda: len(probe.indexes) >= s.counts["/twin/indexes"], 20.0)
    finally:
        assert stop(p) == 0, (tmp_path / "node.log").read_text()
    log = (tmp_path / "node.log").read_text()
    assert len(probe.summaries) == 1 and s.run_id == RUN and probe.summaries[0].header.frame_id == RUN
    assert s.ok and s.labels["lcf_source"] == "/ltd/summary" and s.labels["stream_complete"] == "true"
    assert s.values["n_coupling_samples"] == n
    assert (s.values["streamed_lcf_front_N"], s.values["streamed_lcf_rear_N"]) == peak
    # value for value: the library twin at the refined peaks
    _, one, d = _library(twin, sc, *refined)
    assert (s.values["lcf_front_N"], s.values["lcf_rear_N"]) == refined
    assert (s.values["DF_N"], s.values["DF_Ph"], s.values["DF_EN"]) == (one.df_n, one.df_ph, one.df_en)
    assert s.values["P_derail"] == d.derail.p[0] and s.values["DF_EN_std"] == d.derail.ratio_std[0]
    for k, name in enumerate(EN_INDEX_NAMES):
        assert s.values[name] == (one.indexes[k] * 1e3 if name.startswith("SumY") else one.indexes[k]), name
    assert s.values["n_out_of_range"] == 0 == one.n_out_of_range and s.labels["out_of_range"] == ""
    # the stream: every message of RUN, counted, at most the true peaks (the other run's 900 kN never enters)
    got = [mm for _, mm in probe.indexes]
    assert len(got) == s.counts["/twin/indexes"] > 10
    assert {mm.header.frame_id for mm in got} == {RUN} and f"ignoring run {OTHER!r}" in log
    names_ix = list(got[0].name)
    col = {k: names_ix.index(k) for k in ("lcf_front_N", "lcf_rear_N", "DF_EN", "P_derail")}
    front = np.array([mm.position[col["lcf_front_N"]] for mm in got])
    assert np.all(np.diff(front) >= 0) and front[-1] == peak[0] and front.max() <= peak[0]
    stamps = [mm.header.stamp.sec * 10**9 + mm.header.stamp.nanosec for mm in got]
    # simulation time of the latest sample taken: at or after the row of the last new peak
    assert stamps == sorted(stamps) and steps[-1] * 10**6 <= stamps[-1] <= (n - 1) * 10**6
    _, last, _ = _library(twin, sc, *peak)
    assert got[-1].position[col["DF_EN"]] == last.df_en
    assert 0.0 <= got[-1].position[col["P_derail"]] <= 1.0
    # the assessor (what assess_node runs) classifies this summary by EN 14363 once it holds the counted stream
    from rail_assess.verdict import verdict_level
    from rail_ros.assessor import GraphAssessor

    a = GraphAssessor(run_id=RUN)
    a.on_scenario(sc.to_yaml())
    for mm in got[:-1]:
        a.on_stream("/twin/indexes", mm)
    assert not a.on_summary("/twin/summary", probe.summaries[0])          # waits for the last sample
    en = {st.name: st for st in a.on_stream("/twin/indexes", got[-1])}
    st = en["assess_node: EN 14363 DF_EN (twin)"]
    assert abs(dict(st.values)["DF_EN"] - s.values["DF_EN"]) < 1e-12     # from YQ_* and SumY_* (N) again
    assert st.level == verdict_level(s.values["DF_EN"]) and dict(st.values)["P_derail"] == s.values["P_derail"]
    # latency: publish time of the sample setting a new peak -> first /twin/indexes reflecting it
    lat = []
    recv = np.array([t for t, _ in probe.indexes])
    for i in steps:
        j = int(np.searchsorted(front, -F[i, m - 2] - 1e-6))
        if j < len(front):
            lat.append((recv[j] - sent[i]) / 1e6)
    lat_ms = np.array(lat)
    print(json.dumps({"twin_node_latency_ms": {"p50": round(float(np.percentile(lat_ms, 50)), 2),
                                               "p99": round(float(np.percentile(lat_ms, 99)), 2),
                                               "max": round(float(lat_ms.max()), 2), "n": int(lat_ms.size)},
                      "node_cpu_us_per_sample": round(cpu_per_sample * 1e6, 1),
                      "stream_hz": 1000, "publish_rate_hz": LATENCY_RATE_HZ}))
    assert lat_ms.size == len(steps) and np.all(lat_ms > 0)
    # keeps up with 1 kHz: no sample was lost (asserted above through the counts). The node's CPU time per
    # sample (all its threads, the timer's predictions included) measured 0.34-0.79 ms on the development
    # machine (docs/twin.md); the bound leaves room for a CI machine up to 3x slower, and still catches a
    # per-sample prediction in the callback (several ms each).
    assert cpu_per_sample < 3e-3, cpu_per_sample


def test_out_of_range_flagged_stream_peaks_used_and_exit_after_run(tmp_path, ros_node, model_dir):
    """Another train layout (middle vehicle 6: couplings 5 and 6), peaks above the training range, a summary
    without LCF values: the streamed peaks are used, the LCF inputs are flagged, the node exits 0 after it."""
    twin = load_model(model_dir)
    sc = _scenario(twin, n_wagons=10, first=5)
    probe = Probe(*ros_node)
    p = start(tmp_path, TWIN, {"model": str(model_dir), "exit_after_run": True, "derail_rate_hz": 0.0})
    nc = 10
    F = np.zeros((5, nc))
    F[:, 4] = [-1e5, -7e5, -3e5, -8.5e5, 2e5]           # coupling 5: peak 850 kN (training max ~600 kN)
    F[:, 5] = [-2e5, -6.5e5, -9e5, -1e5, 0.0]           # coupling 6: peak 900 kN
    F[:, 0] = -2e6                                       # far from the middle vehicle: never an input
    try:
        assert probe.connected(), (tmp_path / "node.log").read_text()
        probe.scenario.publish(String(data=sc.to_yaml()))
        assert spin_until(probe.ex, lambda: "LCF of couplings" in (tmp_path / "node.log").read_text(), 30.0)
        for i, f in enumerate(F):
            probe.couplings.publish(msgs.joint_state(coupling_names(nc), np.zeros(nc), np.zeros(nc), f, i * 10**8,
                                                     RUN))
        probe.ltd_summary(RUN, sc, len(F), {"stopping_distance_m": 100.0}, 5 * 10**8)
        s = probe.twin_summary()
        assert spin_until(probe.ex, lambda: p.poll() is not None, 30.0)
    finally:
        rc = stop(p)
    assert rc == 0, (tmp_path / "node.log").read_text()
    assert s.ok and s.labels["lcf_source"] == "/ltd/couplings" and s.run_id == RUN
    assert (s.values["lcf_front_N"], s.values["lcf_rear_N"]) == (8.5e5, 9e5)
    _, one, d = _library(twin, sc, 8.5e5, 9e5)
    assert s.values["DF_EN"] == one.df_en and s.values["P_derail"] == d.derail.p[0]
    assert s.labels["out_of_range"] == "lcf_front_kN,lcf_rear_kN" and s.values["n_out_of_range"] == 2.0
    assert "extrapolating in lcf_front_kN, lcf_rear_kN" in s.message
    assert spin_until(probe.ex, lambda: len(probe.indexes) >= s.counts["/twin/indexes"], 30.0)
    assert len(probe.indexes) == s.counts["/twin/indexes"] >= 1
    assert "P_derail" in probe.indexes[0][1].name


@pytest.mark.parametrize("shipped", ["absent", "other_version"])
def test_the_default_model_error_names_the_parameter_or_the_shipped_models_fault(tmp_path, model_dir, monkeypatch,
                                                                                 shipped):
    """model = '' (the shipped model): in a tree without one the error names the parameter and how to get a
    model; a shipped model that is there but unreadable gives its own error, not "no shipped model"."""
    import shutil

    import rail_twin.model_io as model_io
    from rail_ros.nodes.twin_node import TwinNode

    where = tmp_path / "default"
    if shipped == "other_version":
        shutil.copytree(model_dir, where)
        meta = json.loads((where / JSON_NAME).read_text())
        meta["version"] = 99
        (where / JSON_NAME).write_text(json.dumps(meta))
    monkeypatch.setattr(model_io, "SHIPPED_MODEL", where)
    with pytest.raises(InputError) as err:
        TwinNode._load("")
    if shipped == "absent":
        assert err.value.field == "model" and "no shipped model is available yet" in str(err.value)
    else:
        assert str(err.value).startswith("model.json.version = 99 is invalid")


@pytest.mark.parametrize("case", ["missing", "default", "bad_json", "other_version", "bad_rate"])
def test_missing_or_invalid_model_gives_one_line_and_exit_2(tmp_path, model_dir, case):
    import shutil

    bad = tmp_path / "m"
    if case != "missing":
        shutil.copytree(model_dir, bad)
    if case == "bad_json":
        (bad / JSON_NAME).write_text("{not json")
    elif case == "other_version":
        meta = json.loads((bad / JSON_NAME).read_text())
        meta["version"] = 99
        (bad / JSON_NAME).write_text(json.dumps(meta))
    if case == "default" and (SHIPPED_MODEL / JSON_NAME).is_file():
        pytest.skip("a model is shipped: test_twin_model.py checks that it loads and predicts")
    params = {} if case == "default" else {"model": str(model_dir if case == "bad_rate" else bad)}
    if case == "bad_rate":
        params["publish_rate_hz"] = 0
    r = subprocess.run(node_command(TWIN, params), env=ros_env(), capture_output=True, text=True, timeout=120)
    out = r.stdout + r.stderr
    assert r.returncode == 2 and "Traceback" not in out, out
    line = [ln for ln in r.stderr.splitlines() if "twin_node: error:" in ln]
    assert len(line) == 1, out
    want = {"missing": f"model = '{bad}' is invalid", "default": "no shipped model is available yet",
            "bad_json": "model.json = ", "other_version": "model.json.version = 99",
            "bad_rate": "publish_rate_hz = 0.0 is invalid; allowed: (0, 1000]"}[case]
    assert want in line[0], line


def test_incomplete_stream_failed_ltd_run_and_bad_scenario(ros_node, model_dir) -> None:
    """In-process: a summary announcing samples that never come is answered after count_wait_s (flagged);
    a failed LTD run and an invalid scenario give an ERROR /twin/summary without a prediction."""
    from rclpy.parameter import Parameter

    from rail_ros.nodes.twin_node import TwinNode

    node, ex = ros_node
    twin = load_model(model_dir)
    sc = _scenario(twin)
    probe = Probe(node, ex)
    tn = TwinNode(parameter_overrides=[Parameter("model", value=str(model_dir)), Parameter("count_wait_s", value=1)])
    ex.add_node(tn)
    nc = sc.train.n_wagons
    try:
        assert spin_until(ex, lambda: probe.couplings.get_subscription_count() > 0
                          and probe.scenario.get_subscription_count() > 0 and probe.ltd.get_subscription_count() > 0,
                          30.0)
        probe.scenario.publish(String(data=sc.to_yaml()))
        assert spin_until(ex, lambda: tn.scenario is not None, 10.0)
        for i in range(3):
            probe.couplings.publish(msgs.joint_state(coupling_names(nc), np.zeros(nc), np.zeros(nc),
                                                     np.full(nc, -2e5 - i), i, "run-a"))
        t0 = time.monotonic()
        probe.ltd_summary("run-a", sc, 5, {}, 10)
        assert spin_until(ex, lambda: len(tn.summaries) == 1, 20.0)
        waited = time.monotonic() - t0
        a = tn.summaries[0]
        assert a.ok and a.labels["stream_complete"] == "false" and "/ltd/couplings 3 of 5 samples" in a.message
        assert waited >= 1.0 and a.values["lcf_front_N"] == 2e5 + 2 and a.labels["lcf_source"] == "/ltd/couplings"
        bad = RunSummary("/ltd/summary", "run-b", sc.id, False, "solver exploded", {}, {}, {"status": "failed"}, 11)
        probe.ltd.publish(msgs.diagnostic_array([encode(bad, "ltd_node")], 11, "run-b"))
        assert spin_until(ex, lambda: len(tn.summaries) == 2, 20.0)
        b = tn.summaries[1]
        assert not b.ok and b.run_id == "run-b" and "LTD run failed (solver exploded)" in b.message
        assert "DF_EN" not in b.values and b.counts == {"/twin/indexes": 0}
        probe.scenario.publish(String(data=sc.to_yaml().replace(f"curve_radius_m: {sc.track.curve_radius_m}",
                                                                "curve_radius_m: -1.0")))
        assert spin_until(ex, lambda: tn.scenario is None, 10.0)
        probe.ltd_summary("run-c", sc, 0, {"lcf_front_N": 1e5, "lcf_rear_N": 1e5}, 12)
        assert spin_until(ex, lambda: len(tn.summaries) == 3, 20.0)
        c = tn.summaries[2]
        assert not c.ok and f"no valid /scenario with id {sc.id!r}" in c.message
        assert set(c.values) == {"n_coupling_samples"}          # no scenario: no middle vehicle, no peaks
        # published (keep-last 1: the probe may see only the latest)
        assert spin_until(ex, lambda: bool(probe.summaries) and probe.summaries[-1].header.frame_id == "run-c", 10.0)
        assert decode("/twin/summary", probe.summaries[-1]) == dataclasses.replace(c, source="/twin/summary")
    finally:
        ex.remove_node(tn)
        tn.destroy_node()


# ----------------------------------------------------------------------------- scenarios bound by id (pipelined runs)
def _other_scenario(twin: Twin, sc: Scenario, sid: str) -> Scenario:
    """``sc`` under another id with other wagons and speed (inside the training ranges): another run's scenario."""
    lo, hi = twin.train_min, twin.train_max
    trio = tuple(dataclasses.replace(w, payload_t=float(lo[4 * v + 1] + 0.8 * (hi[4 * v + 1] - lo[4 * v + 1])),
                                     tare_t=float(lo[4 * v] + 0.3 * (hi[4 * v] - lo[4 * v])))
                 for v, w in enumerate(sc.trio))
    other = dataclasses.replace(sc, id=sid, trio=trio).with_operation(
        target_speed_kmh=float(lo[13] + 0.8 * (hi[13] - lo[13])))
    return Scenario.from_yaml(other.to_yaml())


def _in_process_twin(ex, model_dir: Path, **params):
    """A TwinNode spun by the test's executor (the caller ends it with :func:`_close`)."""
    from rclpy.parameter import Parameter

    from rail_ros.nodes.twin_node import TwinNode

    tn = TwinNode(parameter_overrides=[Parameter("model", value=str(model_dir)),
                                       *(Parameter(k, value=v) for k, v in params.items())])
    ex.add_node(tn)
    return tn


def _close(ex, tn) -> None:
    ex.remove_node(tn)
    tn.destroy_node()


def test_a_later_runs_scenario_changes_neither_the_stream_nor_the_summary_of_the_run(ros_node, model_dir) -> None:
    """The pipelined campaign graph: run A's /scenario and stream, then run B's /scenario (other id, wagons and
    speed) taken before A's /ltd/summary (DDS orders samples per writer and topic only). A's /twin/indexes after
    B's scenario and A's /twin/summary are the library twin with A's inputs; run B then gets B's. With one
    scenario slot A's indexes took B's inputs and A's summary was an ERROR (the held id was B's)."""
    node, ex = ros_node
    twin = load_model(model_dir)
    a_sc = dataclasses.replace(_scenario(twin), id="pipelined-a")
    b_sc = _other_scenario(twin, a_sc, "pipelined-b")
    probe = Probe(node, ex)
    tn = _in_process_twin(ex, model_dir, count_wait_s=5.0)
    try:
        assert probe.connected(), "probe and twin_node did not match"
        probe.scenario.publish(String(data=a_sc.to_yaml()))
        assert spin_until(ex, lambda: tn.scenario is not None and tn.scenario.id == a_sc.id, 10.0)
        for i in range(3):
            probe.peak_sample(a_sc, "run-a", 2e5, i)
        assert spin_until(ex, lambda: probe.indexes_at(2e5) is not None, 20.0)
        probe.scenario.publish(String(data=b_sc.to_yaml()))           # run B's, before run A's summary
        assert spin_until(ex, lambda: tn.scenario.id == b_sc.id, 10.0)
        probe.peak_sample(a_sc, "run-a", 3e5, 3)                      # a new peak of A after B's scenario
        assert spin_until(ex, lambda: probe.indexes_at(3e5) is not None, 20.0)
        probe.ltd_summary("run-a", a_sc, 4, {"lcf_front_N": 3.1e5, "lcf_rear_N": 2.8e5}, 4 * 10**6)
        assert spin_until(ex, lambda: len(tn.summaries) == 1, 20.0)
        for i in range(2):                                            # run B, adopted after A's summary
            probe.peak_sample(a_sc, "run-b", 2.5e5, i)
        probe.ltd_summary("run-b", b_sc, 2, {"lcf_front_N": 2.6e5, "lcf_rear_N": 2.4e5}, 2 * 10**6)
        assert spin_until(ex, lambda: len(tn.summaries) == 2, 20.0)
    finally:
        _close(ex, tn)
    col = list(probe.indexes_at(3e5).name).index("DF_EN")
    _, a_stream, _ = _library(twin, a_sc, 3e5, 0.9 * 3e5)
    _, b_stream, _ = _library(twin, b_sc, 3e5, 0.9 * 3e5)
    assert a_stream.df_en != b_stream.df_en                           # the two scenarios' inputs differ
    assert probe.indexes_at(3e5).position[col] == a_stream.df_en
    a, b = tn.summaries
    assert a.ok and a.run_id == "run-a" and a.scenario_id == a_sc.id, a.message
    _, one, d = _library(twin, a_sc, 3.1e5, 2.8e5)
    assert (a.values["DF_N"], a.values["DF_Ph"], a.values["DF_EN"]) == (one.df_n, one.df_ph, one.df_en)
    assert a.values["P_derail"] == d.derail.p[0]
    for k, name in enumerate(EN_INDEX_NAMES):
        assert a.values[name] == (one.indexes[k] * 1e3 if name.startswith("SumY") else one.indexes[k]), name
    assert (a.values["streamed_lcf_front_N"], a.values["streamed_lcf_rear_N"]) == (3e5, 0.9 * 3e5)
    assert b.ok and b.run_id == "run-b" and b.scenario_id == b_sc.id, b.message
    _, one_b, _ = _library(twin, b_sc, 2.6e5, 2.4e5)
    assert b.values["DF_EN"] == one_b.df_en != one.df_en


def test_a_runs_streams_that_overtake_its_scenario_are_rebound_when_it_comes(ros_node, model_dir) -> None:
    """Run B's first couplings reach the node before B's /scenario (DDS keeps no order across topics): B is adopted
    provisionally with A's scenario (already taken by run A) and takes its own when it comes, so B's later
    /twin/indexes and its summary are the library twin with B's inputs."""
    node, ex = ros_node
    twin = load_model(model_dir)
    a_sc = dataclasses.replace(_scenario(twin), id="overtaken-a")
    b_sc = _other_scenario(twin, a_sc, "overtaken-b")
    probe = Probe(node, ex)
    tn = _in_process_twin(ex, model_dir, count_wait_s=5.0)
    try:
        assert probe.connected(), "probe and twin_node did not match"
        probe.scenario.publish(String(data=a_sc.to_yaml()))
        assert spin_until(ex, lambda: tn.scenario is not None and tn.scenario.id == a_sc.id, 10.0)
        probe.peak_sample(a_sc, "run-a", 2e5, 0)
        probe.ltd_summary("run-a", a_sc, 1, {"lcf_front_N": 2e5, "lcf_rear_N": 1.8e5}, 10**6)
        assert spin_until(ex, lambda: len(tn.summaries) == 1, 20.0)
        probe.peak_sample(a_sc, "run-b", 2.2e5, 0)                    # B's stream before B's /scenario
        assert spin_until(ex, lambda: tn.run is not None and tn.run.run_id == "run-b", 10.0)
        assert tn.run.provisional and tn.run.inputs.scenario.id == a_sc.id
        probe.scenario.publish(String(data=b_sc.to_yaml()))
        assert spin_until(ex, lambda: tn.run.inputs.scenario.id == b_sc.id, 10.0)
        assert not tn.run.provisional
        probe.peak_sample(a_sc, "run-b", 3e5, 1)                      # a new peak of B after its scenario
        assert spin_until(ex, lambda: probe.indexes_at(3e5, "run-b") is not None, 20.0)
        probe.ltd_summary("run-b", b_sc, 2, {"lcf_front_N": 3.1e5, "lcf_rear_N": 2.8e5}, 2 * 10**6)
        assert spin_until(ex, lambda: len(tn.summaries) == 2, 20.0)
    finally:
        _close(ex, tn)
    msg = probe.indexes_at(3e5, "run-b")
    _, b_stream, _ = _library(twin, b_sc, 3e5, 0.9 * 3e5)
    _, a_stream, _ = _library(twin, a_sc, 3e5, 0.9 * 3e5)
    assert a_stream.df_en != b_stream.df_en and msg.position[list(msg.name).index("DF_EN")] == b_stream.df_en
    b = tn.summaries[1]
    _, one_b, _ = _library(twin, b_sc, 3.1e5, 2.8e5)
    assert b.ok and b.scenario_id == b_sc.id and b.values["DF_EN"] == one_b.df_en, b.message


def test_a_summary_waits_for_the_scenario_it_names(ros_node, model_dir) -> None:
    """An /ltd/summary naming a scenario that has not come (its /scenario overtaken) waits for it and is answered
    with it when it comes, not with the scenario held; one naming a scenario that never comes is an ERROR naming
    the id once none came for count_wait_s. With one scenario slot both were answered at once, with an ERROR."""
    from rail_ros.nodes.twin_node import MAX_SCENARIOS

    node, ex = ros_node
    twin = load_model(model_dir)
    held = dataclasses.replace(_scenario(twin), id="held")
    late = _other_scenario(twin, held, "late")
    wait_s = 3.0
    probe = Probe(node, ex)
    tn = _in_process_twin(ex, model_dir, count_wait_s=wait_s)
    try:
        assert probe.connected(), "probe and twin_node did not match"
        probe.scenario.publish(String(data=held.to_yaml()))
        assert spin_until(ex, lambda: tn.scenario is not None and tn.scenario.id == held.id, 10.0)
        probe.ltd_summary("run-late", late, 0, {"lcf_front_N": 2e5, "lcf_rear_N": 1.5e5}, 10)
        assert spin_until(ex, lambda: bool(tn.summaries) or (tn.run is not None and tn.run.ltd is not None), 10.0)
        assert not tn.summaries, tn.summaries[0].message                # waits for 'late'
        t0 = time.monotonic()
        probe.scenario.publish(String(data=late.to_yaml()))
        assert spin_until(ex, lambda: len(tn.summaries) == 1, 20.0)
        answered_s = time.monotonic() - t0
        t1 = time.monotonic()
        probe.ltd_summary("run-never", dataclasses.replace(held, id="never-sent"), 0,
                          {"lcf_front_N": 2e5, "lcf_rear_N": 1.5e5}, 11)
        assert spin_until(ex, lambda: len(tn.summaries) == 2, 20.0)
        waited_s = time.monotonic() - t1
        assert spin_until(ex, lambda: bool(probe.summaries) and probe.summaries[-1].header.frame_id == "run-never",
                          10.0)
        for k in range(MAX_SCENARIOS):                                # the recent ones are kept, a bounded number
            probe.scenario.publish(String(data=dataclasses.replace(held, id=f"filler-{k}").to_yaml()))
            assert spin_until(ex, lambda: tn.scenario.id == f"filler-{k}", 10.0)
    finally:
        _close(ex, tn)
    assert list(tn.scenarios) == [f"filler-{k}" for k in range(MAX_SCENARIOS)]      # 'held', 'late' dropped
    s, never = tn.summaries
    assert s.ok and s.run_id == "run-late" and s.scenario_id == late.id, s.message
    assert answered_s < wait_s                                        # by the scenario, not by the wait running out
    _, one, d = _library(twin, late, 2e5, 1.5e5)
    assert s.values["DF_EN"] == one.df_en and s.values["P_derail"] == d.derail.p[0]
    _, with_held, _ = _library(twin, held, 2e5, 1.5e5)
    assert with_held.df_en != one.df_en
    assert not never.ok and never.run_id == "run-never" and never.scenario_id == "never-sent"
    assert "no valid /scenario with id 'never-sent' (none came for 3 s" in never.message and "DF_EN" not in never.values
    assert waited_s >= wait_s
    assert decode("/twin/summary", probe.summaries[-1]) == dataclasses.replace(never, source="/twin/summary")


def test_replaying_the_committed_bag_reassesses_the_run_with_another_model(tmp_path, ros_node, model_dir) -> None:
    """bags/reference_10hz played into twin_node: the recorded run judged by this model at the recorded peaks."""
    from rail_ros.bag import read_bag
    from rail_ros.replay import BagPlayer

    from ros_helpers import STORE

    bag = REPO / "bags" / "reference_10hz"
    ltd = next(decode("/ltd/summary", STORE.deserialize_cdr(m.data, m.type)) for m in read_bag(bag, ["/ltd/summary"]))
    sc = Scenario.from_yaml(next(STORE.deserialize_cdr(m.data, m.type).data for m in read_bag(bag, ["/scenario"])))
    node, ex = ros_node
    probe = Probe(node, ex)
    p = start(tmp_path, TWIN, {"model": str(model_dir), "exit_after_run": True})
    player = BagPlayer(bag, ["/scenario", "/ltd/couplings", "/ltd/summary"], rate=100.0)
    try:
        assert probe.connected() and player.wait_for_subscribers(1, 30.0), (tmp_path / "node.log").read_text()
        played = player.play()
        s = probe.twin_summary()
        assert spin_until(ex, lambda: p.poll() is not None, 30.0)
    finally:
        player.destroy_node()
        rc = stop(p)
    assert rc == 0 and played["/ltd/couplings"] == ltd.counts["/ltd/couplings"] == s.values["n_coupling_samples"]
    assert s.run_id == ltd.run_id and s.stamp_ns == ltd.stamp_ns and s.labels["stream_complete"] == "true"
    assert (s.values["lcf_front_N"], s.values["lcf_rear_N"]) == (ltd.values["lcf_front_N"], ltd.values["lcf_rear_N"])
    assert s.values["streamed_lcf_front_N"] <= ltd.values["lcf_front_N"]        # 10 Hz samples: below the peak
    _, one, d = _library(load_model(model_dir), sc, ltd.values["lcf_front_N"], ltd.values["lcf_rear_N"])
    assert s.values["DF_EN"] == one.df_en and s.values["P_derail"] == d.derail.p[0]


# ----------------------------------------------------------------------------- matching and latched inputs
def test_ltd_subscriber_counts_are_the_subscriptions_the_graph_nodes_make(tmp_path, ros_node, model_dir) -> None:
    """ltd_node streams once its own writers have matched rail_ros.topics.ltd_subscriber_counts: every count must
    be the subscriptions the graph's nodes make on what ltd_node publishes (a topic left out, /scenario once, is
    one that a node matched late misses: a volatile stream from its start, a latched topic all but its last
    message). Built in-process: assess_node recording (the recorder takes every topic), mb_node, twin_node,
    campaign_node; the counts of any graph (0-2 workers, with or without twin and campaign node) are their sums."""
    from collections import Counter

    from rclpy.parameter import Parameter

    from rail_ros.nodes.assess_node import AssessNode
    from rail_ros.nodes.campaign_node import CampaignNode
    from rail_ros.nodes.mb_node import MBNode
    from rail_ros.nodes.twin_node import TwinNode
    from rail_ros.topics import LTD_TOPICS, ltd_subscriber_counts

    (tmp_path / "out" / "_campaign").mkdir(parents=True)
    (tmp_path / "tasks.json").write_text(json.dumps({"tasks": []}))
    built = {"assess": AssessNode(parameter_overrides=[Parameter("bag_path", value=str(tmp_path / "bag"))])}
    try:
        built["mb"] = MBNode()
        built["twin"] = TwinNode(parameter_overrides=[Parameter("model", value=str(model_dir))])
        built["campaign"] = CampaignNode(parameter_overrides=[
            Parameter("tasks_file", value=str(tmp_path / "tasks.json")), Parameter("out", value=str(tmp_path / "out"))])
        subs = {k: Counter(s.topic_name for s in n.subscriptions) for k, n in built.items()}
    finally:
        for k, n in built.items():
            if k == "assess":
                n.close()
            else:
                n.stop(None)
            n.destroy_node()
    assert subs["mb"]["/scenario"] == subs["twin"]["/scenario"] == 1          # the nodes take the scenario
    for n_mb in range(3):
        for twin in (False, True):
            for campaign in (False, True):
                want = {t: subs["assess"][t] + n_mb * subs["mb"][t] + twin * subs["twin"][t]
                        + campaign * subs["campaign"][t] for t in LTD_TOPICS}
                got = ltd_subscriber_counts(n_mb, twin, campaign)
                assert {t: got.get(t, 0) for t in LTD_TOPICS} == want, (n_mb, twin, campaign)


def test_two_runs_latched_summaries_arriving_before_a_spin_are_both_taken(ros_node, model_dir) -> None:
    """Two runs' /ltd/summary reach twin_node before its executor takes the first (a loaded machine, a busy
    executor): its readers of latched topics keep 32 (rail_ros.qos.reader_profile), so both runs get their twin
    summary; with keep-last 1 the first summary was overwritten unread (acknowledged is not taken) and its run
    never ended."""
    from rclpy.parameter import Parameter

    from rail_ros.nodes.twin_node import TwinNode

    node, ex = ros_node
    twin = load_model(model_dir)
    sc = _scenario(twin)
    pub_sc = node.create_publisher(String, "/scenario", qos_profile("/scenario"))
    pub = node.create_publisher(DiagnosticArray, "/ltd/summary", qos_profile("/ltd/summary"))
    tn = TwinNode(parameter_overrides=[Parameter("model", value=str(model_dir))])     # not spun yet
    try:
        assert spin_until(ex, lambda: pub.get_subscription_count() >= 1 and pub_sc.get_subscription_count() >= 1,
                          30.0)
        pub_sc.publish(String(data=sc.to_yaml()))
        assert pub_sc.wait_for_all_acked(Duration(seconds=20.0))
        for k, run in enumerate(("run-a", "run-b")):
            s = RunSummary("/ltd/summary", run, sc.id, True, "", {"/ltd/couplings": 0},
                           {"lcf_front_N": 1e5 * (k + 1), "lcf_rear_N": 1e5}, {"status": "standstill"}, 10 + k)
            pub.publish(msgs.diagnostic_array([encode(s, "ltd_node")], s.stamp_ns, run))
            assert pub.wait_for_all_acked(Duration(seconds=20.0))      # in twin_node's reader, not yet taken
        ex.add_node(tn)
        assert spin_until(ex, lambda: len(tn.summaries) >= 2, 20.0), [s.run_id for s in tn.summaries]
    finally:
        ex.remove_node(tn)
        tn.destroy_node()
    assert [s.run_id for s in tn.summaries] == ["run-a", "run-b"] and all(s.ok for s in tn.summaries)
    assert [s.values["lcf_front_N"] for s in tn.summaries] == [1e5, 2e5]
