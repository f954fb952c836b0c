"""``rail-safety bench twin``'s twin_node part on a short 1 kHz stream: every new peak reaches /twin/indexes."""
from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("rclpy")

from rail_ros.bench_twin import measure_twin_node, staircase  # noqa: E402

pytestmark = [pytest.mark.ros]


def test_staircase_sets_a_new_peak_at_each_step_only() -> None:
    F, steps = staircase(200, 40, 19, 20, 25)
    running = np.maximum.accumulate(-F[:, 19])          # the running peak LCF of the front coupling
    rises = [int(i) for i in np.flatnonzero(np.diff(running) > 0) + 1]
    assert rises == steps[1:] and (-F[:, 20] <= -F[:, 19]).all()


def test_twin_node_follows_a_short_1khz_stream(ros_domain) -> None:
    r = measure_twin_node(n=300, domain=ros_domain)
    assert r["samples"] == 300 and r["new_peaks"] == 12
    assert r["peaks_reflected"] == 12 >= r["peaks_published_exactly"] > 0   # every new peak reached /twin/indexes
    assert 0.0 < r["latency_ms"]["p50"] <= r["latency_ms"]["p99"] <= r["latency_ms"]["max"]
    assert r["last_step_latency_ms"] is not None and r["node_cpu_us_per_sample"] > 0.0
