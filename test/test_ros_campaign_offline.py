"""The graph campaign without ROS: the assessor following each run, summaries -> dataset rows, bad input.

The rows of the graph are compared with the pool runner's in test_ros_campaign.py (real nodes);
here: consecutive runs never mix in the assessor (follow = 'each'), what a failed, diverged or
missing stage becomes in a row, and the checks that stop a bad campaign before any node starts.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from rail_assess.verdict import Level
from rail_campaign.families import build_samples
from rail_campaign.runner import task_for
from rail_campaign.spec import parse_spec
from rail_core.errors import InputError
from rail_core.scenario import Scenario
from rail_ros.assessor import ConcurrentAssessor, GraphAssessor, make_assessor
from rail_ros.campaign_graph import ltd_columns, mb_columns, sample_row, twin_columns
from rail_ros.summary import RunSummary
from rail_ros.topics import EN_INDEX_NAMES

from ros_helpers import clock, joint_state, ltd_stream, summary_msg

REPO = Path(__file__).resolve().parents[1]
REF = REPO / "scenarios" / "reference.yaml"
SC = Scenario.load(REF)
STREAMS = ("/ltd/couplings", "/ltd/vehicles", "/clock")


def _ltd_summary(run_id: str, counts: dict, front_N: float = 4e5, rear_N: float = 3e5,
                 scenario_id: str = "reference") -> RunSummary:
    return RunSummary("/ltd/summary", run_id, scenario_id, True, "", counts,
                      {"lcf_front_N": front_N, "lcf_rear_N": rear_N, "n_couplings": 40.0},
                      {"status": "standstill", "rootfind_converged": "true"}, 5)


def _feed(a: GraphAssessor | ConcurrentAssessor, messages) -> list:
    out = []
    for topic, msg in messages:
        out += a.on_clock(msg) if topic == "/clock" else a.on_joint_state(topic, msg)
    return out


def _irs(statuses) -> list:
    return [s for s in statuses if s.name.endswith("IRS 40421 DF_IRS")]


# ----------------------------------------------------------------------------- the assessor follows each run
@pytest.mark.parametrize("follow, mixed", [("each", False), ("all", False), ("next", True)])
def test_each_scenario_starts_a_run_and_header_less_clock_samples_follow_it(follow: str, mixed: bool) -> None:
    """rclpy may hand over run B's first /clock samples before B's first stamped message: with follow = 'each'
    (or 'all') they count for B (started by its /scenario); the default counts them for A (B then lacks them)."""
    a = make_assessor(follow, count_wait_s=5.0)
    counts = {t: 3 for t in STREAMS}
    a.on_scenario(REF.read_text())
    _feed(a, ltd_stream(41, np.full((3, 40), -1e3), "run-A"))
    out = a.on_summary("/ltd/summary", summary_msg(_ltd_summary("run-A", counts)))
    assert _irs(out)[0].value("run_id") == "run-A" and a.verdict()["counts"]["/clock"]["received"] == 3
    a.on_scenario(REF.read_text())                     # run B starts: ltd_node publishes the scenario first
    b = ltd_stream(41, np.full((3, 40), -2e3), "run-B")
    clocks = [m for m in b if m[0] == "/clock"]
    rest = [m for m in b if m[0] != "/clock"]
    _feed(a, clocks[:2] + rest + clocks[2:])           # two clock samples overtake B's first JointState
    out = a.on_summary("/ltd/summary", summary_msg(_ltd_summary("run-B", counts)))
    if mixed:
        assert out == [] and any("/clock 1 of 3" in s.message for s in a.finish())
    else:
        assert a.run_id == "run-B" and [s.value("run_id") for s in _irs(out)] == ["run-B"]
        assert a.verdict()["counts"] == {t: {"announced": 3, "received": 3} for t in STREAMS}
        assert _irs(out)[0].value("c20.streamed_LCF_N") == 2e3        # B's peaks only, not A's


def test_a_new_scenario_judges_what_still_waits_and_late_messages_of_ended_runs_are_ignored() -> None:
    a = GraphAssessor(follow="each")
    a.on_scenario(REF.read_text())
    _feed(a, ltd_stream(41, np.full((2, 40), -1e3), "run-A"))
    assert a.on_summary("/ltd/summary", summary_msg(_ltd_summary("run-A", {t: 5 for t in STREAMS}))) == []
    out = a.on_scenario(REF.read_text())               # the campaign moved on (a timeout): A is judged now
    assert [s.value("run_id") for s in _irs(out)] == ["run-A"]
    missing = [s for s in out if s.name == "assess_node: run /ltd/summary"]
    assert missing[0].level == Level.ERROR and "/ltd/couplings 2 of 5" in missing[0].message
    assert a.run_id is None and a.pending == {}
    late = ltd_stream(41, np.full((1, 40), -9e5), "run-A")
    assert _feed(a, late[:1]) == [] and a.run_id is None            # A is not reopened
    _feed(a, ltd_stream(41, np.full((1, 40), -3e3), "run-C"))
    assert a.run_id == "run-C" and a.state.peak_compression_N.max() == 3e3


def _wheel_forces(run_id: str, n: int, t0_ns: int = 0) -> list[tuple[str, object]]:
    names = [f"w{k}{side}.{q}" for k in range(1, 5) for side in "RL" for q in "YQ"]
    return [("/mb/wheel_forces", joint_state(names, [], [], np.ones(16), t0_ns + i * 20_000_000, run_id))
            for i in range(n)]


def _mb_summary(run_id: str, n_wheel_samples: int, df: float) -> RunSummary:
    return RunSummary("/mb/summary", run_id, "reference", True, "", {"/mb/wheel_forces": n_wheel_samples},
                      {"DF_N": df, "DF_Ph": df / 2}, {"status": "stopped"}, 7)


def test_overlapping_runs_keep_their_own_counts_peaks_and_verdicts_with_follow_all() -> None:
    """The pipelined campaign: run B's LTD streams while run A's MB window still runs; A's /mb/summary comes
    after B's /ltd/summary. Every summary is judged with its own run's samples, none is cut short."""
    a = make_assessor("all", count_wait_s=5.0)
    assert isinstance(a, ConcurrentAssessor)
    counts = {t: 3 for t in STREAMS}
    a.on_scenario(REF.read_text())
    _feed(a, ltd_stream(41, np.full((3, 40), -1e3), "run-A"))
    out = a.on_summary("/ltd/summary", summary_msg(_ltd_summary("run-A", counts)))
    assert [s.value("run_id") for s in _irs(out)] == ["run-A"]
    wheels_a = _wheel_forces("run-A", 4)
    out = _feed_all(a, wheels_a[:2])                               # A's MB window starts
    a.on_scenario(REF.read_text())                                 # ... and B's LTD run starts meanwhile
    b = ltd_stream(41, np.full((3, 40), -2e3), "run-B")
    mixed = [m for pair in zip(b, wheels_a[2:] + [None] * len(b)) for m in pair if m is not None]
    out = _feed_all(a, mixed)                                      # B's samples and A's wheel forces interleaved
    out += a.on_summary("/ltd/summary", summary_msg(_ltd_summary("run-B", counts)))
    irs_b = _irs(out)
    assert [s.value("run_id") for s in irs_b] == ["run-B"] and irs_b[0].value("c20.streamed_LCF_N") == 2e3
    assert not [s for s in out if ": run " in s.name]              # nothing missing for B
    out = a.on_summary("/mb/summary", summary_msg(_mb_summary("run-A", 4, 0.6), node="mb_node_2"))
    en = [s for s in out if "EN 14363" in s.name]
    assert {s.value("run_id") for s in en} == {"run-A"} and len(en) == 3
    assert not [s for s in out if ": run " in s.name]              # all 4 wheel-force samples of A were counted
    assert a.runs["run-A"].state.received == {"/ltd/couplings": 3, "/ltd/vehicles": 3, "/clock": 3,
                                              "/mb/wheel_forces": 4}
    assert a.runs["run-B"].state.received == {t: 3 for t in STREAMS}
    assert a.input_errors == 0 and a.finish() == []


def test_follow_all_counts_queued_clock_samples_of_a_run_for_it_after_the_next_scenario() -> None:
    """rclpy may hand over run B's /scenario before run A's last queued /clock samples (the pipelined campaign
    starts B as soon as A's summary is in): they still count for A; B's clock starts where the stamps go back
    to B's start. A run whose summary announces no /clock sample (an LTD that failed before streaming) does not
    take B's clock."""
    a = make_assessor("all", count_wait_s=5.0)
    counts = {t: 3 for t in STREAMS}
    a.on_scenario(REF.read_text())
    stream_a = ltd_stream(41, np.full((3, 40), -1e3), "run-A")
    late_clocks = [m for m in stream_a if m[0] == "/clock"][1:]
    _feed_all(a, [m for m in stream_a if not any(m is c for c in late_clocks)])
    a.on_summary("/ltd/summary", summary_msg(_ltd_summary("run-A", counts)))     # waits for 2 /clock samples
    a.on_scenario(REF.read_text())                                              # run F: fails before streaming
    failed = RunSummary("/ltd/summary", "run-F", "reference", False, "run failed", {t: 0 for t in STREAMS}, {},
                        {"status": "failed", "error": "RuntimeError: x"}, 0)
    a.on_summary("/ltd/summary", summary_msg(failed))
    a.on_scenario(REF.read_text())                                              # run B starts
    out = _feed_all(a, late_clocks)                                             # A's queued clock samples
    assert [s.value("run_id") for s in _irs(out)] == ["run-A"] and not [s for s in out if ": run " in s.name]
    out = _feed_all(a, ltd_stream(41, np.full((3, 40), -2e3), "run-B"))
    out += a.on_summary("/ltd/summary", summary_msg(_ltd_summary("run-B", counts)))
    assert [s.value("run_id") for s in _irs(out)] == ["run-B"] and not [s for s in out if ": run " in s.name]
    assert {r: a.runs[r].state.received.get("/clock", 0) for r in a.runs} == {"run-A": 3, "run-F": 0, "run-B": 3}


def _scenario_text(scenario_id: str) -> str:
    return REF.read_text().replace("id: reference", f"id: {scenario_id}", 1)


@pytest.mark.parametrize("overtaken", [1, 2, 3, 5, 9])
def test_follow_all_does_not_depend_on_the_order_across_topics(overtaken: int) -> None:
    """DDS keeps the order per writer and topic only: run B's first ``overtaken`` stream samples (couplings,
    vehicles and header-less clock) reach the assessor before B's /scenario. B still gets all its own samples
    and its own scenario, and run C after it is not shifted by one (its scenario and clock are its own)."""
    a = make_assessor("all", count_wait_s=5.0)
    counts = {t: 3 for t in STREAMS}
    judged = {}

    def run(rid: str, sc_id: str, force: float, k: int) -> None:
        stream = ltd_stream(41, np.full((3, 40), -force), rid)
        out = _feed_all(a, stream[:k])
        out += a.on_scenario(_scenario_text(sc_id))
        out += _feed_all(a, stream[k:])
        out += a.on_summary("/ltd/summary", summary_msg(_ltd_summary(rid, counts, scenario_id=sc_id)))
        for s in _irs(out):
            judged[s.value("run_id")] = (s.value("scenario_id"), s.value("c20.streamed_LCF_N"))
        assert not [s for s in out if ": run " in s.name or ": input " in s.name], rid

    run("run-A", "sc-A", 1e3, 0)
    run("run-B", "sc-B", 2e3, overtaken)
    run("run-C", "sc-C", 3e3, 0)
    assert judged == {"run-A": ("sc-A", 1e3), "run-B": ("sc-B", 2e3), "run-C": ("sc-C", 3e3)}
    assert {r: x.state.received for r, x in a.runs.items()} == {r: {t: 3 for t in STREAMS} for r in judged}
    assert a.finish() == []


def test_follow_all_judges_a_summary_with_the_scenario_it_names_when_that_comes_late() -> None:
    """Run B's /ltd/summary names scenario sc-B, which has not arrived: the verdict waits for it, and is given
    with sc-B (not with the latest scenario, sc-A) when it comes."""
    a = make_assessor("all", count_wait_s=5.0)
    counts = {t: 3 for t in STREAMS}
    a.on_scenario(_scenario_text("sc-A"))
    _feed_all(a, ltd_stream(41, np.full((3, 40), -1e3), "run-A"))
    a.on_summary("/ltd/summary", summary_msg(_ltd_summary("run-A", counts, scenario_id="sc-A")))
    _feed_all(a, ltd_stream(41, np.full((3, 40), -2e3), "run-B"))
    assert a.on_summary("/ltd/summary", summary_msg(_ltd_summary("run-B", counts, scenario_id="sc-B"))) == []
    out = a.on_scenario(_scenario_text("sc-B"))
    assert [(s.value("run_id"), s.value("scenario_id")) for s in _irs(out)] == [("run-B", "sc-B")]


def test_follow_all_a_late_message_of_an_unknown_run_does_not_take_the_next_runs_scenario() -> None:
    """A late MB sample of a run the assessor never saw and a latched summary of another scenario come after run
    B's /scenario: neither takes it, so B (an 11-vehicle train, A's and C's have 41) gets its own scenario and
    keeps it when run C's /scenario overtakes B's last samples: its streams checked against its own train, no
    input error, judged with sc-B."""
    import dataclasses

    a = make_assessor("all", count_wait_s=5.0)
    a.on_scenario(_scenario_text("sc-A"))
    _feed_all(a, ltd_stream(41, np.full((3, 40), -1e3), "run-A"))
    a.on_summary("/ltd/summary", summary_msg(_ltd_summary("run-A", {t: 3 for t in STREAMS}, scenario_id="sc-A")))
    small = dataclasses.replace(SC, id="sc-B", train=dataclasses.replace(SC.train, n_wagons=10, trio_first_vehicle=5))
    a.on_scenario(small.to_yaml())
    out = _feed_all(a, _wheel_forces("run-gone", 2))                 # an MB sample of a run never seen
    out += a.on_summary("/ltd/summary", summary_msg(_ltd_summary("run-old", {t: 0 for t in STREAMS},
                                                                 scenario_id="sc-old")))
    stream_b = ltd_stream(11, np.full((3, 10), -2e3), "run-B")
    out += _feed_all(a, stream_b[:3])
    a.on_scenario(_scenario_text("sc-C"))                           # run C's (41 vehicles) overtakes B's last samples
    out += _feed_all(a, stream_b[3:])
    summary_b = _ltd_summary("run-B", {t: 3 for t in STREAMS}, scenario_id="sc-B")
    summary_b.values["n_couplings"] = 10.0
    out += a.on_summary("/ltd/summary", summary_msg(summary_b))
    assert not [st for st in out if ": input " in st.name], [st.message for st in out if ": input " in st.name]
    irs = [st for st in _irs(out) if st.value("run_id") == "run-B"]
    assert [st.value("scenario_id") for st in irs] == ["sc-B"] and a.runs["run-B"].scenario.id == "sc-B"
    assert a.runs["run-B"].state.received == {t: 3 for t in STREAMS}


def test_follow_all_clock_segments_skip_a_run_that_streamed_no_clock_from_its_start() -> None:
    """A recorder that matched run A's /ltd streams mid-run but none of A's /clock: B's clock (stamps from 0)
    is B's, not A's, and every later run's clock stays its own."""
    a = make_assessor("all", count_wait_s=5.0)
    a.on_scenario(_scenario_text("sc-A"))
    late_a = [m for m in ltd_stream(41, np.full((6, 40), -1e3), "run-A") if m[0] != "/clock"][6:]   # from t = 0.3 s
    _feed_all(a, late_a)
    for rid, sid in (("run-B", "sc-B"), ("run-C", "sc-C")):
        a.on_scenario(_scenario_text(sid))
        _feed_all(a, ltd_stream(41, np.full((3, 40), -2e3), rid))
    assert {r: x.state.received.get("/clock", 0) for r, x in a.runs.items()} == {"run-A": 0, "run-B": 3, "run-C": 3}


def test_follow_all_closes_the_oldest_run_beyond_its_bound_and_ignores_its_late_messages() -> None:
    a = ConcurrentAssessor(count_wait_s=5.0, max_open_runs=1)
    a.on_scenario(REF.read_text())
    _feed_all(a, ltd_stream(41, np.full((2, 40), -1e3), "run-A"))
    assert a.on_summary("/ltd/summary", summary_msg(_ltd_summary("run-A", {t: 5 for t in STREAMS}))) == []
    a.on_scenario(REF.read_text())
    out = _feed_all(a, ltd_stream(41, np.full((1, 40), -3e3), "run-C"))   # A is closed: judged with what it has
    assert [s.value("run_id") for s in _irs(out)] == ["run-A"]
    assert any("/ltd/couplings 2 of 5" in s.message for s in out if s.name == "assess_node: run /ltd/summary")
    assert list(a.runs) == ["run-C"] and _feed_all(a, _wheel_forces("run-A", 1)) == [] and a.ignored == {"run-A": 1}


def _feed_all(a: ConcurrentAssessor, messages) -> list:
    out = []
    for topic, msg in messages:
        if topic == "/clock":
            out += a.on_clock(msg)
        elif topic == "/mb/wheel_forces":
            out += a.on_stream(topic, msg)
        else:
            out += a.on_joint_state(topic, msg)
    return out


def test_the_wait_for_announced_samples_runs_out_only_when_none_come() -> None:
    """A loaded node takes its queued samples slowly: count_wait_s after the summary, samples still coming keep
    the wait open; it ends (missing samples named) count_wait_s after the last one."""
    t = [0.0]
    a = GraphAssessor(count_wait_s=5.0, clock=lambda: t[0])
    a.on_scenario(REF.read_text())
    stream = ltd_stream(41, np.full((4, 40), -1e3), "run-A")
    _feed(a, stream[:3])
    assert a.on_summary("/ltd/summary", summary_msg(_ltd_summary("run-A", {t_: 4 for t_ in STREAMS}))) == []
    for k in range(3, 9):                       # one sample a second, the wait (5 s) long over since the summary
        t[0] = k - 2.0
        _feed(a, stream[k:k + 1])
        assert a.poll() == []
    t[0] = 6.0 + 4.9
    assert a.poll() == []
    t[0] = 6.0 + 5.0
    out = a.poll()
    assert any("/ltd/couplings 3 of 4" in s.message for s in out if s.name == "assess_node: run /ltd/summary")


def test_follow_mode_is_checked() -> None:
    with pytest.raises(InputError, match="follow"):
        GraphAssessor(follow="all")
    with pytest.raises(InputError, match="run_id"):
        GraphAssessor(follow="each", run_id="run-A")
    with pytest.raises(InputError, match="run_id"):
        make_assessor("all", run_id="run-A")


# ----------------------------------------------------------------------------- summaries -> rows
SPEC = parse_spec({"name": "offl", "samples": 2, "seed": 3, "regime": "P", "stages": ["ltd", "mb", "twin"],
                   "wagons": "existing", "train": {"n_wagons": 10, "trio_first_vehicle": 5}})


def _task(k: int = 0) -> dict:
    return task_for(SPEC, build_samples(SPEC)[k])


def _index_summary(topic: str, ok: bool = True, **labels: str) -> RunSummary:
    values = {n: 0.1 * (k + 1) for k, n in enumerate(EN_INDEX_NAMES)}
    values.update({"SumY_ws1": 12_345.0, "DF_N": 0.5, "DF_Ph": 0.4, "DF_EN": 0.5, "mb_wall_s": 3.0})
    return RunSummary(topic, "r", "offl-P-0000", ok, "MB run diverged: flange climb at t = 3.000 s" if not ok else "",
                      {}, values if ok else {}, labels)


def test_a_failed_ltd_run_is_a_failed_sample_with_its_error() -> None:
    failed = RunSummary("/ltd/summary", "r", "offl-P-0000", False, "run failed", {}, {},
                        {"status": "failed", "error": "RuntimeError: solver exploded"})
    row = sample_row(_task(), failed, None, None, {})
    assert row["status"] == "error" and row["valid"] is False and "solver exploded" in row["error"]
    assert row["sample_id"] == "offl-P-0000" and row["curve_radius_m"] is not None     # inputs kept
    row = sample_row(_task(), None, None, None, {}, error="timeout: no /ltd/summary of run r within 5 s")
    assert row["status"] == "error" and "timeout" in row["error"] and row["lcf_front_kN"] is None


def test_stage_summaries_become_the_pool_runners_columns() -> None:
    mb = mb_columns(_index_summary("/mb/summary", status="stopped"))
    assert mb["mb_status"] == "ok (stopped)" and mb["mb_sumy_1_kN"] == pytest.approx(12.345, rel=1e-15)
    assert mb["mb_yq_1R"] == 0.1 and mb["mb_df_en"] == 0.5 and mb["mb_en_derailed"] is False
    assert mb["mb_wall_s"] == 3.0
    div = mb_columns(_index_summary("/mb/summary", ok=False, status="failed", error_kind="MBDivergence",
                                    error="MB run diverged: flange climb at t = 3.000 s"))
    assert div == {"mb_status": "diverged: flange climb at t = 3.000 s"}          # a result, no indexes
    div = mb_columns(_index_summary("/mb/summary", ok=False, status="diverged: a wheel left the contact tables at "
                                    "t = 3.000 s", error_kind="MBDivergence", error="MB run diverged: ..."))
    assert div == {"mb_status": "diverged: a wheel left the contact tables at t = 3.000 s"}
    err = mb_columns(_index_summary("/mb/summary", ok=False, status="failed", error="the LTD run failed"))
    assert err["mb_status"].startswith("error: the LTD run failed")
    tw = twin_columns(RunSummary("/twin/summary", "r", "x", True, "", {}, {"DF_N": 0.2, "DF_Ph": 0.3, "DF_EN": 0.3,
                                                                          "P_derail": 0.01, "DF_EN_std": 0.05},
                                 {"out_of_range": "curve_radius_m,tare_t_v21"}))
    assert tw["twin_status"] == "ok (extrapolated: 2 inputs outside the training range)"
    assert tw["twin_p_derail"] == 0.01 and tw["twin_df_en_std"] == 0.05 and tw["twin_yq_1R"] is None


def test_a_stage_missing_from_the_graph_is_skipped_with_its_reason_and_a_missing_summary_is_an_error() -> None:
    ltd = RunSummary("/ltd/summary", "r", "offl-P-0000", True, "", {},
                     {"c05.max_compression_N": 3e5, "c06.max_compression_N": 2e5, "lcf_front_N": 3e5,
                      "lcf_rear_N": 2e5, "initial_position_m": -10.0, "rootfind_iterations": 4.0},
                     {"status": "standstill", "rootfind_converged": "true", "lcf_peak_side": "front"})
    row = sample_row(_task(), ltd, None, None, {"twin": "skipped: no model"}, error="timeout: no /mb/summary")
    assert row["status"] == "ok" and row["valid"] is True
    assert row["lcf_front_kN"] == 300.0 and row["rootfind_iterations"] == 4 and row["rootfind_converged"] is True
    assert row["twin_status"] == "skipped: no model" and row["mb_status"] == "error: timeout: no /mb/summary"
    assert row["df_irs_paper"] > 0 and row["plcf_option"] == "paper"
    assert ltd_columns(ltd)["lcf_peak_side"] == "front"


# ----------------------------------------------------------------------------- bad input: nothing starts
@pytest.fixture()
def no_nodes(monkeypatch):
    import rail_ros.campaign_graph as cg

    def refuse(*a, **k):
        raise AssertionError("a node was started")

    monkeypatch.setattr(cg, "start_node", refuse)


@pytest.mark.parametrize("text, extra, field", [
    ("name: x\nsamples: 2\nseed: 1\nregime: P\nwagons: existing\ncolour: red\n", [], "colour"),
    ("name: x\nsamples: 2\nseed: 1\nregime: P\nspace: {middle_mass_max: 30, tare_max: 36}\n", [], "space"),
    ("name: x\nsamples: 2\nseed: 1\nregime: P\nsolve_position: false\n", [], "solve_position"),
    ("name: x\nsamples: 2\nseed: 1\nregime: P\n", ["--workers", "2"], "--workers"),
    ("name: x\nsamples: 2\nseed: 1\nregime: P\n", ["--rate", "0"], "--rate"),
    ("name: x\nsamples: 2\nseed: 1\nregime: P\n", ["--in-flight", "0"], "--in-flight"),
    ("name: x\nsamples: 2\nseed: 1\nregime: P\n", ["--mb-workers", "-1"], "--mb-workers"),
])
def test_bad_spec_or_option_gives_one_line_exit_2_and_nothing_starts(tmp_path: Path, capsys, no_nodes, text: str,
                                                                      extra: list, field: str) -> None:
    from rail_cli import main

    spec = tmp_path / "spec.yaml"
    spec.write_text(text)
    out = tmp_path / "camp"
    rc = main(["campaign", "run", str(spec), "--out", str(out), "--via-graph", "--no-progress", *extra])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and field in err[0] and "is invalid; allowed:" in err[0]
    assert not out.exists()
