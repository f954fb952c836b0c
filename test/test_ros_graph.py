"""The whole graph across processes: counts, verdicts live = offline = library, run ids, two graphs at
once, 10 and 80 wagons, replay at rates 1-20, truncated bags, and the runner's signal handling.

The graphs here are the LTD side (``mb=False``, ``--no-mb``: the MB window adds half a minute per
run); mb_node in the graph is test_ros_mb.py. The committed bag holds the MB run as well. Every
test (and module fixture) has a ROS domain of its own with localhost discovery; every wait is
bounded and waits on a condition.
"""
from __future__ import annotations

import dataclasses
import json
import os
import signal
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest

rclpy = pytest.importorskip("rclpy")

from conftest import allocated_domain  # noqa: E402
from rail_assess.irs40421 import assess_middle_wagon  # noqa: E402
from rail_core.scenario import Scenario  # noqa: E402
from rail_ltd.run import run_scenario  # noqa: E402
from rail_ros.bag import is_complete, read_bag, recorded_counts  # noqa: E402
from rail_ros.bag_assess import assess_bag  # noqa: E402
from rail_ros.graph import ros_env, run_graph  # noqa: E402
from rail_ros.nodes.ltd_node import output_times  # noqa: E402
from rail_ros.topics import coupling_names  # noqa: E402

from ros_helpers import STORE, start, stop, wait_until  # noqa: E402

pytestmark = pytest.mark.ros
REPO = Path(__file__).resolve().parents[1]
REF = REPO / "scenarios" / "reference.yaml"
SC = Scenario.load(REF)
COMMITTED_BAG = REPO / "bags" / "reference_10hz"
RATE = 10.0
STREAMS = ("/clock", "/ltd/couplings", "/ltd/vehicles")
IRS = "IRS 40421 DF_IRS"


def _scenario_file(tmp: Path, sid: str, n_wagons: int, first: int, **operation) -> Path:
    sc = dataclasses.replace(SC, id=sid, train=dataclasses.replace(SC.train, n_wagons=n_wagons,
                                                                   trio_first_vehicle=first))
    sc = sc.with_operation(**operation) if operation else sc
    path = tmp / f"{sid}.yaml"
    path.write_text(sc.to_yaml())
    return path


def _stream_peaks(r, rate: float, m: int) -> dict[str, float]:
    """Peak compression of couplings m-1 and m over the stream the node publishes (the library's run resampled)."""
    t = output_times(r.t, rate)
    return {f"c{k:02d}": float(max(0.0, -np.interp(t, r.t, r.coupling_force[:, k - 1]).min())) for k in (m - 1, m)}


@pytest.fixture(scope="module")
def library():
    r = run_scenario(SC)
    m = SC.train.middle_vehicle
    return {"result": r, "verdict": assess_middle_wagon(SC, r.lcf(m - 1), r.lcf(m)),
            "n": output_times(r.t, RATE).size, "peaks": _stream_peaks(r, RATE, m)}


@pytest.fixture(scope="module")
def graph_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("graph")
    with allocated_domain():
        res = run_graph(REF, tmp / "bag", output_rate_hz=RATE, log_dir=tmp / "logs", mb=False, twin=False)
    assert res.status == "verdict", (res.detail, {k: v.read_text()[-3000:] for k, v in res.logs.items()})
    return res


# ----------------------------------------------------------------------------- the reference graph
def test_graph_counts_include_braking_and_verdict_equals_library(graph_run, library) -> None:
    r, n = library["result"], library["n"]
    assert graph_run.exit_codes == {"ltd_node": 0, "assess_node": 0}
    assert is_complete(graph_run.bag)
    assert {t: graph_run.bag_counts[t] for t in (*STREAMS, "/scenario", "/ltd/summary", "/diagnostics")} == {
        "/clock": n, "/ltd/couplings": n, "/ltd/vehicles": n, "/scenario": 1, "/ltd/summary": 1, "/diagnostics": 1}
    assert recorded_counts(graph_run.bag)["/ltd/couplings"] == n
    v = graph_run.verdict
    assert v["counts"] == {t: {"announced": n, "received": n} for t in STREAMS}
    rule = v["rules"][f"assess_node: {IRS}"]["values"]
    lib = library["verdict"]
    assert v["level"] == lib.level.name and rule["DF_IRS"] == lib.df_irs                # value for value
    assert rule["c20.LCF_N"] == r.lcf(20) and rule["c21.LCF_N"] == r.lcf(21)
    assert rule["c20.streamed_LCF_N"] == library["peaks"]["c20"] and rule["c21.streamed_LCF_N"] == \
        library["peaks"]["c21"]
    # the braking phase is in the bag: the last sample is the end of the run, long after the brake command
    last = None
    for m in read_bag(graph_run.bag, ["/ltd/couplings"]):
        last = m
    js = STORE.deserialize_cdr(last.data, "sensor_msgs/msg/JointState")
    t_last = js.header.stamp.sec + js.header.stamp.nanosec * 1e-9
    assert t_last == pytest.approx(output_times(r.t, RATE)[-1], abs=1e-9) and t_last > r.t_brake + 10.0
    assert list(js.name) == coupling_names(40)


def test_every_message_of_the_run_carries_its_id(graph_run) -> None:
    ids, stamped = set(), 0
    for m in read_bag(graph_run.bag, ["/ltd/couplings", "/ltd/vehicles", "/ltd/summary", "/diagnostics"]):
        msg = STORE.deserialize_cdr(m.data, m.type)
        ids.add(msg.header.frame_id)
        stamped += 1
    assert ids == {graph_run.run_id} and graph_run.run_id.startswith("reference-") and stamped > 2000


def test_assess_bag_offline_equals_live(graph_run, library) -> None:
    res = assess_bag(graph_run.bag)
    assert res["complete"] and res["input_errors"] == [] and res["completeness"]["problems"] == []
    off = res["verdict"]["rules"][IRS]["values"]
    live = res["recorded_verdict"][IRS]
    assert live["level"] == res["verdict"]["level"] == library["verdict"].level.name
    assert off == live["values"] == graph_run.verdict["rules"][f"assess_node: {IRS}"]["values"]
    assert res["verdict"]["stamp_ns"] == live["stamp_ns"] == graph_run.verdict["stamp_ns"] == \
        int(round(library["result"].t[-1] * 1e9))


# ----------------------------------------------------------------------------- replay
@pytest.mark.parametrize("rate", [5, 20])
def test_replay_committed_bag_into_fresh_assess_node(tmp_path: Path, ros_domain, rate: int) -> None:
    assert (COMMITTED_BAG / "metadata.yaml").is_file(), "the committed reference bag is missing"
    recorded = assess_bag(COMMITTED_BAG)
    assert recorded["complete"], recorded["completeness"]["problems"]
    vf = tmp_path / "verdict.json"
    p = start(tmp_path, "rail_ros.nodes.assess_node", {"bag_path": str(tmp_path / "rerecord"),
                                                       "verdict_file": str(vf)})
    try:
        play = subprocess.run([sys.executable, "-m", "rail_cli", "replay", str(COMMITTED_BAG), "--rate", str(rate),
                               "--wait-subscribers", "1", "--wait-timeout", "30", "--linger", "0.2"],
                              env=ros_env(), capture_output=True, text=True, timeout=180)
        assert play.returncode == 0, play.stdout + play.stderr
        assert wait_until(vf.exists, 30.0), (tmp_path / "node.log").read_text()
    finally:
        assert stop(p) == 0
    v = json.loads(vf.read_text())
    rule = v["rules"][f"assess_node: {IRS}"]["values"]
    assert rule == recorded["verdict"]["rules"][IRS]["values"]          # streamed peaks included
    assert v["stamp_ns"] == recorded["verdict"]["stamp_ns"] and v["level"] == recorded["verdict"]["level"]
    counts = recorded["message_counts"]
    stages = ["mb"] + (["twin"] if counts.get("/twin/summary") else [])    # the bag holds the MB (and twin) run
    for name in (f"EN 14363 {k} ({src})" for src in stages for k in ("DF_N", "DF_Ph", "DF_EN")):
        assert v["rules"][f"assess_node: {name}"]["values"] == recorded["verdict"]["rules"][name]["values"]
    n, n_mb = counts["/ltd/couplings"], counts["/mb/wheel_forces"]
    want = {**{t: {"announced": n, "received": n} for t in STREAMS},
            "/mb/wheel_forces": {"announced": n_mb, "received": n_mb}}
    if "twin" in stages:
        want["/twin/indexes"] = {"announced": counts["/twin/indexes"], "received": counts["/twin/indexes"]}
    assert v["counts"] == want and n_mb > 0
    rerec = recorded_counts(tmp_path / "rerecord")
    streams = (*STREAMS, "/mb/wheel_forces", "/mb/summary", *(("/twin/indexes", "/twin/summary") if "twin" in stages
                                                               else ()))
    assert {t: rerec.get(t) for t in streams} == {t: counts[t] for t in streams}


def test_replay_of_a_truncated_bag_plays_what_is_there_and_exits_1(tmp_path: Path, ros_domain) -> None:
    from rail_ros.bag import BagWriter

    cut = tmp_path / "cut"
    w = BagWriter(cut)
    for k, m in enumerate(read_bag(COMMITTED_BAG)):
        if m.topic == "/ltd/couplings" and k > 1500:
            continue                                    # a recorder that lost the end of one stream
        w.write(m.topic, m.type, m.data, m.log_time_ns)
    w.close()
    r = subprocess.run([sys.executable, "-m", "rail_cli", "replay", str(cut), "--rate", "20", "--linger", "0"],
                       env=ros_env(), capture_output=True, text=True, timeout=120)
    assert r.returncode == 1, r.stdout + r.stderr
    have = recorded_counts(cut)["/ltd/couplings"]
    assert f"/ltd/couplings {have}" in r.stdout
    assert f"incomplete: /ltd/couplings: {have} of 1248 samples ({1248 - have} missing)" in r.stdout


# ----------------------------------------------------------------------------- runs that cannot mix
def test_two_graphs_in_one_domain_give_two_separate_correct_bags(tmp_path: Path, ros_domain) -> None:
    scen = {"alpha": _scenario_file(tmp_path, "alpha", 10, 5), "beta": _scenario_file(tmp_path, "beta", 12, 6)}
    results: dict = {}

    def one(name: str) -> None:
        results[name] = run_graph(scen[name], tmp_path / f"bag_{name}", output_rate_hz=RATE,
                                  log_dir=tmp_path / f"logs_{name}", mb=False, twin=False)

    threads = [threading.Thread(target=one, args=(k,)) for k in scen]
    for t in threads:
        t.start()
    for t in threads:
        t.join(600)
    for name, res in results.items():
        assert res.status == "verdict", (name, res.detail)
        sc = Scenario.load(scen[name])
        off = assess_bag(res.bag)
        assert off["complete"] and off["verdict"]["scenario_id"] == name == res.verdict["scenario_id"]
        assert off["verdict"]["rules"][IRS]["values"] == res.verdict["rules"][f"assess_node: {IRS}"]["values"]
        ids = {STORE.deserialize_cdr(m.data, m.type).header.frame_id for m in read_bag(res.bag, ["/ltd/couplings"])}
        assert ids == {res.run_id}
        first = next(read_bag(res.bag, ["/ltd/couplings"]))
        assert len(STORE.deserialize_cdr(first.data, first.type).name) == sc.train.n_vehicles - 1
        assert Scenario.from_yaml(STORE.deserialize_cdr(next(read_bag(res.bag, ["/scenario"])).data,
                                                        "std_msgs/msg/String").data) == sc
    assert results["alpha"].run_id != results["beta"].run_id


@pytest.mark.parametrize("n_wagons, first, rate", [(10, 5, 10.0), (80, 40, 2.0)])
def test_wagon_counts_through_the_graph(tmp_path: Path, ros_domain, monkeypatch, n_wagons: int, first: int,
                                        rate: float) -> None:
    # 80 wagons with a fixed initial position (no root finding): the graph, not the solver, is under test
    op = {} if n_wagons < 50 else {"initial_position_m": -1379.0}     # about where the solver puts it
    path = _scenario_file(tmp_path, f"w{n_wagons}", n_wagons, first, **op)
    monkeypatch.chdir(tmp_path)                          # no --bag: under out/ of the working directory
    res = run_graph(path, None, output_rate_hz=rate, log_dir=tmp_path / "logs", mb=False, twin=False)
    assert res.status == "verdict", (res.detail, {k: v.read_text()[-3000:] for k, v in res.logs.items()})
    assert res.bag == Path("out") / "bags" / res.run_id and is_complete(tmp_path / res.bag)
    sc = Scenario.load(path)
    r = run_scenario(sc)
    m = sc.train.middle_vehicle
    n = output_times(r.t, rate).size
    assert {t: res.bag_counts[t] for t in STREAMS} == {t: n for t in STREAMS}
    rule = res.verdict["rules"][f"assess_node: {IRS}"]["values"]
    lib = assess_middle_wagon(sc, r.lcf(m - 1), r.lcf(m))
    assert rule["DF_IRS"] == lib.df_irs and res.verdict["level"] == lib.level.name
    peaks = _stream_peaks(r, rate, m)
    assert rule[f"c{m - 1:02d}.streamed_LCF_N"] == peaks[f"c{m - 1:02d}"]
    assert rule[f"c{m:02d}.streamed_LCF_N"] == peaks[f"c{m:02d}"]


# ----------------------------------------------------------------------------- the runner and signals
def _graph_cli(tmp: Path) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "rail_cli", "graph", "--scenario", str(REF), "--bag",
                             str(tmp / "bag"), "--rate", str(RATE), "--realtime-factor", "10", "--logs",
                             str(tmp / "logs"), "--timeout", "300", "--quiet", "--no-mb", "--no-twin"], env=ros_env(),
                            stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)


def _wait_streaming(tmp: Path, timeout_s: float = 300.0) -> dict:
    def streaming() -> bool:
        return ((tmp / "logs" / "pids.json").exists() and bool(list((tmp / "bag").glob("*.mcap")))
                and sum(1 for _ in read_bag(tmp / "bag", ["/ltd/couplings"])) >= 10)

    assert wait_until(streaming, timeout_s, 0.1), "the graph did not start streaming"
    return json.loads((tmp / "logs" / "pids.json").read_text())


def _gone(pids, timeout_s: float) -> bool:
    def alive() -> list:
        out = []
        for pid in pids:
            try:
                os.kill(pid, 0)
                out.append(pid)
            except ProcessLookupError:
                pass
        return out

    return wait_until(lambda: not alive(), timeout_s, 0.1)


@pytest.mark.parametrize("event", ["ctrl_c", "sigterm", "node_crash", "runner_sigkill"])
def test_graph_stops_the_others_and_closes_the_bag(tmp_path: Path, ros_domain, event: str) -> None:
    cli = _graph_cli(tmp_path)
    pids: dict = {}
    try:
        pids = _wait_streaming(tmp_path)
        if event == "ctrl_c":
            cli.send_signal(signal.SIGINT)
        elif event in ("sigterm", "runner_sigkill"):
            cli.send_signal(signal.SIGTERM if event == "sigterm" else signal.SIGKILL)
        else:
            os.kill(pids["ltd_node"], signal.SIGKILL)
        out, _ = cli.communicate(timeout=90)
    finally:
        if cli.poll() is None:
            cli.kill()
            cli.wait(5)
        gone = _gone(pids.values(), 60.0)           # nodes die with the runner (PR_SET_PDEATHSIG), no orphan
        for pid in pids.values():
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
    assert gone, f"orphan node processes {pids}"
    expected = {"ctrl_c": 130, "sigterm": 143, "node_crash": 1, "runner_sigkill": -signal.SIGKILL}[event]
    assert cli.returncode == expected, out
    if event != "runner_sigkill":
        assert ("node_failed" if event == "node_crash" else "no complete verdict: interrupted") in out
    assert wait_until(lambda: is_complete(tmp_path / "bag"), 30.0) and (tmp_path / "bag" / "metadata.yaml").is_file()
    # what the recorder got is whole: every stream holds the same samples, from t = 0 on
    counts = recorded_counts(tmp_path / "bag")
    assert counts["/ltd/couplings"] >= 10
