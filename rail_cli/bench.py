"""``rail-safety bench STAGE``: benchmarks; progress on stderr, the last output line is JSON."""
from __future__ import annotations

import argparse
import importlib
import sys
import time

from rail_core.jsonio import dumps_strict

BENCHES = {
    "ltd": "rail_ltd.bench",
    "contact": "rail_mb.contact.bench",
    "mb": "rail_mb.bench",
    "ros": "rail_ros.bench",
    "campaign": "rail_campaign.bench",
    "twin": "rail_twin.bench",
}


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("stage", choices=sorted(BENCHES), help="which stage to time")
    p.add_argument("--repeat", type=int, default=3, help="timed repetitions (best is reported)")


def _twin_node(repeat: int) -> dict:
    """twin_node end to end on the 1 kHz stream (rail_ros.bench_twin), when rclpy can be imported."""
    try:
        from rail_ros import bench_twin
    except ImportError as exc:           # outside the ROS venv: the library figures stand alone
        return {"twin_node": f"skipped: rclpy not importable ({exc})"}
    print("bench twin: twin_node on a 1 kHz coupling stream", file=sys.stderr, flush=True)
    try:
        r = bench_twin.run_benchmark(repeat=repeat)
    except Exception as exc:             # the node failed or timed out: the library figures above still stand
        print(f"bench twin: twin_node trial failed: {exc}", file=sys.stderr, flush=True)
        return {"twin_node": f"failed: {type(exc).__name__}: {str(exc)[:300]}", "twin_node_keeps_up": False}
    return {"twin_node": r, "twin_node_latency_p50_ms": r["latency_p50_ms"],
            "twin_node_latency_p99_ms": r["latency_p99_ms"],
            "twin_node_cpu_us_per_sample": r["node_cpu_us_per_sample"], "twin_node_keeps_up": r["keeps_up"]}


def run(args: argparse.Namespace) -> int:
    from rail_core.errors import check_int
    from rail_core.jit import cache_base

    check_int("--repeat", args.repeat, 1, 1000)
    print(f"bench {args.stage}: loading; numba compiles the kernels on the first run on a machine "
          f"(up to ~2 min) and caches them in {cache_base()}", file=sys.stderr, flush=True)
    t0 = time.monotonic()
    mod = importlib.import_module(BENCHES[args.stage])
    result = mod.run_benchmark(repeat=args.repeat)
    if args.stage == "twin":
        result.update(_twin_node(args.repeat))
    print(f"bench {args.stage}: done in {time.monotonic() - t0:.1f} s", file=sys.stderr, flush=True)
    print(dumps_strict(result))
    return 0
