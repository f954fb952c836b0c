"""twin_node end to end on a paced 1 kHz ``/ltd/couplings`` stream (part of ``rail-safety bench twin``).

twin_node runs as a process (the shipped model unless ``model`` is given; isolated
``ROS_DOMAIN_ID``, localhost discovery). This process publishes ``/scenario`` (the
reference scenario) and then ``n`` coupling samples at ``stream_hz`` whose LCF in the
middle wagon's couplings rises in a staircase (a new peak every ``step_every`` samples,
smaller values between), and takes ``/twin/indexes``. Measured:

- latency: wall time from publishing the sample that sets a new peak to receiving the
  first ``/twin/indexes`` whose ``lcf_front_N`` reflects it, i.e. is at or above it (p50, p99,
  max over the steps; ``peaks_reflected`` counts the steps that got one, which all do once the
  last peak has come; ``peaks_published_exactly`` the steps with a message at exactly their
  peak: the timer merges steps that fall in one period); the node predicts on a timer
  (``publish_rate_hz``), so about half its period is waiting;
- ``last_step_latency_ms``: that latency for the last new peak of the stream (a node that
  falls behind the stream shows it growing along the stream, largest at the end);
- the node's CPU time (user + system, every thread, ``/proc``) per stream sample.

Both sides use Fast DDS through rclpy's ``SingleThreadedExecutor``, as in the graph.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np
import rclpy
from rclpy.duration import Duration
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from rail_core.scenario import Scenario

from . import msgs
from .graph import node_command, ros_env
from .qos import qos_profile
from .topics import coupling_names

REFERENCE = Path(__file__).resolve().parents[1] / "scenarios" / "reference.yaml"


def cpu_s(pid: int) -> float:
    """User + system CPU time (s) of a process (Linux /proc/PID/stat fields 14 and 15)."""
    f = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(f[11]) + int(f[12])) / os.sysconf("SC_CLK_TCK")


def staircase(n: int, nc: int, front: int, rear: int, step_every: int, seed: int = 5) -> tuple[np.ndarray, list[int]]:
    """Coupling forces (n, nc) in N: compression in couplings ``front`` and ``rear`` (0-based) rising from
    100 to 400 kN in steps every ``step_every`` samples (smaller values between), random elsewhere; step rows."""
    rng = np.random.default_rng(seed)
    F = rng.uniform(-1e5, 2e5, (n, nc))
    level = 1e5 + 3e5 * np.floor(np.arange(n) / step_every) / max(1, (n - 1) // step_every)
    below = level - rng.uniform(1e3, 5e4, n)
    F[:, front], F[:, rear] = -below, -0.95 * below
    steps = list(range(0, n, step_every))
    F[steps, front], F[steps, rear] = -level[steps], -0.95 * level[steps]
    return F, steps


def _trial(proc: subprocess.Popen, log_path: Path, sc: Scenario, F: np.ndarray, stream_hz: float, timeout_s: float,
           received: list[tuple[int, float]], sent: dict[int, int]) -> tuple[float, float, float]:
    """Probe side of one trial (rclpy initialised): CPU time of the node (s), stream time (s), the last peak (N)."""
    nc, m = sc.train.n_wagons, sc.train.middle_vehicle
    names = coupling_names(nc)
    node = rclpy.create_node("bench_twin_probe")
    try:
        col: dict[str, int] = {}

        def on_indexes(msg: JointState) -> None:
            if not col:
                col["front"] = list(msg.name).index("lcf_front_N")
            received.append((time.monotonic_ns(), float(msg.position[col["front"]])))

        sub = node.create_subscription(JointState, "/twin/indexes", on_indexes, qos_profile("/twin/indexes"))
        pub_sc = node.create_publisher(String, "/scenario", qos_profile("/scenario"))
        pub = node.create_publisher(JointState, "/ltd/couplings", qos_profile("/ltd/couplings"))
        ex = SingleThreadedExecutor()
        ex.add_node(node)

        def spin_until(cond: Any, limit_s: float) -> bool:
            end = time.monotonic() + limit_s
            while time.monotonic() < end and not cond():
                if proc.poll() is not None:
                    raise RuntimeError(f"twin_node exited ({proc.returncode}): {log_path.read_text()[-2000:]}")
                ex.spin_once(timeout_sec=0.02)
            return bool(cond())

        if not spin_until(lambda: pub.get_subscription_count() > 0 and pub_sc.get_subscription_count() > 0
                          and sub.get_publisher_count() > 0, timeout_s):
            raise RuntimeError(f"twin_node did not match within {timeout_s:g} s: {log_path.read_text()[-2000:]}")
        pub_sc.publish(String(data=sc.to_yaml()))
        if not spin_until(lambda: "LCF of couplings" in log_path.read_text(), timeout_s):
            raise RuntimeError(f"twin_node did not take the scenario: {log_path.read_text()[-2000:]}")
        n = len(F)

        def publish() -> None:
            t0 = time.monotonic()
            for i in range(n):
                delay = t0 + i / stream_hz - time.monotonic()
                if delay > 0:
                    time.sleep(delay)
                sent[i] = time.monotonic_ns()
                pub.publish(msgs.joint_state(names, np.zeros(nc), np.zeros(nc), F[i], int(i * 1e9 / stream_hz),
                                             "bench-twin"))

        cpu0 = cpu_s(proc.pid)
        t_start = time.monotonic()
        th = threading.Thread(target=publish, daemon=True)
        th.start()
        spin_until(lambda: not th.is_alive(), n / stream_hz + timeout_s)
        stream_s = time.monotonic() - t_start
        pub.wait_for_all_acked(Duration(seconds=30.0))
        last_peak = float(-F[:, m - 2].min())
        spin_until(lambda: bool(received) and received[-1][1] >= last_peak, timeout_s)
        return cpu_s(proc.pid) - cpu0, stream_s, last_peak
    finally:
        node.destroy_node()


def measure_twin_node(model: str = "", n: int = 3000, stream_hz: float = 1000.0, publish_rate_hz: float = 50.0,
                      step_every: int = 25, domain: int | None = None, timeout_s: float = 120.0) -> dict[str, Any]:
    """One trial (see the module docstring); returns latencies (ms) and the node's CPU time per sample (us)."""
    domain = 150 + os.getpid() % 80 if domain is None else domain
    ros = {"ROS_DOMAIN_ID": str(domain), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    sc = Scenario.load(REFERENCE)
    nc, m = sc.train.n_wagons, sc.train.middle_vehicle
    F, steps = staircase(n, nc, m - 2, m - 1, step_every)
    received: list[tuple[int, float]] = []           # (receive monotonic ns, lcf_front_N)
    sent: dict[int, int] = {}
    params: dict[str, Any] = {"publish_rate_hz": publish_rate_hz, "derail_rate_hz": 5.0, "run_id": "bench-twin"}
    if model:
        params["model"] = model
    tmp = Path(tempfile.mkdtemp(prefix="rail_bench_twin_"))
    log_path = tmp / "twin_node.log"
    old = {k: os.environ.get(k) for k in ros}
    proc: subprocess.Popen | None = None
    try:
        with open(log_path, "w") as log:
            proc = subprocess.Popen(node_command("rail_ros.nodes.twin_node", params), env=ros_env(ros), stdout=log,
                                    stderr=subprocess.STDOUT, start_new_session=True)
        os.environ.update(ros)
        rclpy.init()
        try:
            cpu, stream_s, last_peak = _trial(proc, log_path, sc, F, stream_hz, timeout_s, received, sent)
        finally:
            rclpy.try_shutdown()
    finally:
        for k, v in old.items():
            os.environ.pop(k, None) if v is None else os.environ.__setitem__(k, v)
        if proc is not None and proc.poll() is None:
            proc.send_signal(2)
            try:
                proc.wait(30)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait(5)
        shutil.rmtree(tmp, ignore_errors=True)
    recv_ns = np.array([t for t, _ in received], dtype=np.int64)
    front = np.array([v for _, v in received])
    lat = []
    for i in steps:
        j = int(np.searchsorted(front, -F[i, m - 2] - 1e-6))      # first message at or above that peak
        if j < len(front):
            lat.append((recv_ns[j] - sent[i]) / 1e6)
    lat_ms = np.array(lat)
    done = bool(front.size) and front[-1] >= last_peak
    exact = len({float(-F[i, m - 2]) for i in steps} & set(front.tolist()))   # a message at exactly that peak
    return {"stream_hz": stream_hz, "samples": n, "publish_rate_hz": publish_rate_hz, "new_peaks": len(steps),
            "peaks_reflected": int(lat_ms.size), "peaks_published_exactly": exact, "latency_ms": {
                "p50": float(np.percentile(lat_ms, 50)) if lat_ms.size else None,
                "p99": float(np.percentile(lat_ms, 99)) if lat_ms.size else None,
                "max": float(lat_ms.max()) if lat_ms.size else None},
            "last_step_latency_ms": float(lat_ms[-1]) if done and lat_ms.size == len(steps) else None,
            "node_cpu_us_per_sample": cpu / n * 1e6, "achieved_stream_hz": n / stream_s,
            "indexes_received": len(received), "loadavg_1min": os.getloadavg()[0]}


def run_benchmark(repeat: int = 1) -> dict[str, Any]:
    """``repeat`` trials at the node's default timer (50 Hz) and one at 200 Hz; the median p50/p99."""
    trials = [measure_twin_node(domain=150 + (os.getpid() + 3 * i) % 80) for i in range(max(1, repeat))]
    fast = measure_twin_node(publish_rate_hz=200.0, domain=150 + (os.getpid() + 41) % 80)

    def med(key: str) -> float | None:
        v = [t["latency_ms"][key] for t in trials if t["latency_ms"][key] is not None]
        return float(np.median(v)) if v else None

    return {"trials_50hz": trials, "trial_200hz": fast, "latency_p50_ms": med("p50"), "latency_p99_ms": med("p99"),
            "node_cpu_us_per_sample": float(np.median([t["node_cpu_us_per_sample"] for t in trials])),
            "keeps_up": all(t["peaks_reflected"] == t["new_peaks"] and t["last_step_latency_ms"] is not None
                            and t["node_cpu_us_per_sample"] < 1e6 / t["stream_hz"] for t in trials)}
