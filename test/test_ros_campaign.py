"""A campaign through one running node graph (rail_ros.campaign_graph, campaign_node): the pool runner's rows,
resume, one bag with every run told apart by its run id, and the report on the result.

One small campaign (10-wagon trains, 4 samples, LCF sources on; LTD, and the twin with a small model
trained on synthetic data, so that twin_node follows each run too) in a ROS domain of its own with
localhost discovery: sample 0 is written first by the pool runner's own function (as if a pool run had
stopped after it), sample 2 has no existing wagon type that can carry it (a failing sample), so the graph
runs samples 1 and 3 and records sample 2's error. Every wait is bounded and waits on a condition.
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

rclpy = pytest.importorskip("rclpy")

from conftest import allocated_domain  # noqa: E402
from rail_campaign.dataset import META_DIR, finished_ids, part_path, prepare_dir, read_dataset, write_part  # noqa: E402
from rail_campaign.families import build_samples  # noqa: E402
from rail_campaign.pipeline import run_sample  # noqa: E402
from rail_campaign.runner import task_for  # noqa: E402
from rail_campaign.schema import VOLATILE  # noqa: E402
from rail_campaign.spec import parse_spec  # noqa: E402
from rail_ros.bag import is_complete, read_bag  # noqa: E402
from rail_ros.campaign_graph import GRAPH_DIR, run_campaign_graph  # noqa: E402
from rail_ros.convert import status_values  # noqa: E402
from rail_ros.graph import ros_env  # noqa: E402

from ros_helpers import STORE, wait_until  # noqa: E402

pytestmark = pytest.mark.ros
BASE = {"name": "rosc", "samples": 4, "seed": 51, "regime": "P", "stages": ["ltd", "twin"], "wagons": "existing",
        "lcf_sources": True, "space": {"tare_min": 10, "tare_max": 20, "middle_mass_max": 40},
        "train": {"n_wagons": 10, "trio_first_vehicle": 5}}
RATE = 10.0


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    from rail_twin.model_io import save_model
    from rail_twin.synthetic import synthetic_dataset
    from rail_twin.twin import Twin

    X, Y = synthetic_dataset(60, seed=31)
    twin = Twin.train(X, Y, seed=0, gp=True, gp_restarts=0, tuning={"n_global": 16, "nm_maxfev": 40},
                      provenance={"dataset": "synthetic"})
    model = save_model(twin, tmp_path_factory.mktemp("twin") / "model")
    spec = parse_spec({**BASE, "twin_model": str(model)})
    samples = build_samples(spec)
    assert [s.error is None for s in samples] == [True, True, False, True]          # the family this test relies on
    pool = {s.sample_id: run_sample(task_for(spec, s)) for s in samples}      # the pool runner's worker function
    out = tmp_path_factory.mktemp("camp") / "rosc"
    prepare_dir(out, spec)
    first = write_part(out, pool[samples[0].sample_id])
    before = first.read_bytes()
    lines: list[str] = []
    with allocated_domain():
        res = run_campaign_graph(spec, out, output_rate_hz=RATE, run_timeout_s=120.0, progress=False,
                                 on_line=lines.append)
        again = run_campaign_graph(spec, out, output_rate_hz=RATE, progress=False)
    assert res.status == "done", (res.detail, "\n".join(lines[-60:]))
    return {"res": res, "again": again, "out": out, "pool": pool, "samples": samples, "first": first, "spec": spec,
            "before": before, "lines": lines}


def test_graph_rows_equal_the_pool_runners(campaign) -> None:
    """Same physics: every column but the run metadata is equal, LCFs, DF_IRS, labels and LCF sources bit for bit."""
    rows = {r["sample_id"]: r for r in read_dataset(campaign["out"]).to_pylist()}
    assert sorted(rows) == sorted(campaign["pool"])
    for sid, want in campaign["pool"].items():
        got = rows[sid]
        if want["status"] == "error":                        # no type can carry it: recorded, the campaign went on
            assert got["status"] == "error" and "NoMatchingType" in got["error"] and got["lcf_front_kN"] is None
            assert want["error"].splitlines()[0] == got["error"].splitlines()[0]
            continue
        diff = {k: (want[k], got[k]) for k in want if k not in VOLATILE and want[k] != got[k]}
        assert diff == {}, sid
        assert got["lcf_front_kN"] > 0 and got["df_irs"] == want["df_irs"] and got["lcf_sources_status"].startswith("ok")
        assert got["twin_status"].startswith("ok") and got["twin_df_en"] > 0 and got["twin_p_derail"] is not None
    s1 = campaign["samples"][1].sample_id
    assert rows[s1]["worker"].startswith("graph:") and rows[s1]["mb_status"] == "skipped: not in the spec's stages"


def test_restart_skips_finished_samples(campaign) -> None:
    res, again, out = campaign["res"], campaign["again"], campaign["out"]
    assert (res.total, res.skipped, res.done, res.errors) == (4, 1, 3, 1)
    assert campaign["first"].read_bytes() == campaign["before"]              # sample 0 untouched
    assert (again.status, again.skipped, again.done, again.bag) == ("nothing_to_do", 4, 0, None)
    assert [p.name for p in (out / GRAPH_DIR).iterdir()] == ["001"]          # no nodes started the second time
    assert part_path(out, campaign["samples"][2].sample_id).is_file()
    assert "graph campaign rosc" in (out / META_DIR / "log.txt").read_text()


def test_one_bag_holds_each_run_under_its_own_run_id(campaign) -> None:
    res = campaign["res"]
    assert res.exit_codes == {"campaign_node": 0, "twin_node": 0, "ltd_node": 0, "assess_node": 0}
    assert is_complete(res.bag)
    summaries, twins, diags, streamed = {}, {}, {}, {}
    for m in read_bag(res.bag, ["/ltd/summary", "/twin/summary", "/diagnostics", "/ltd/couplings"]):
        msg = STORE.deserialize_cdr(m.data, m.type)
        run = msg.header.frame_id
        if m.topic == "/ltd/couplings":
            streamed[run] = streamed.get(run, 0) + 1
        elif m.topic == "/ltd/summary":
            summaries[run] = status_values(msg.status[0])
        elif m.topic == "/twin/summary":
            twins[run] = status_values(msg.status[0])
        else:
            for st in msg.status:
                diags.setdefault(run, []).append((st.name, status_values(st)))
    ran = [campaign["samples"][k].sample_id for k in (1, 3)]
    assert len(summaries) == 2 and sorted(r.rsplit("-", 1)[0] for r in summaries) == ran   # one run id per sample
    for run, kv in summaries.items():
        assert kv["run_id"] == run and streamed[run] == int(kv["count:/ltd/couplings"]) > 50
        irs = [v for name, v in diags[run] if name.endswith("IRS 40421 DF_IRS")]
        en = [v for name, v in diags[run] if "EN 14363" in name]
        assert len(irs) == 1 and irs[0]["run_id"] == run and len(en) == 3 and {v["run_id"] for v in en} == {run}
        assert float(irs[0]["c05.LCF_N"]) == float(kv["lcf_front_N"])        # the verdict of that run's own summary
        assert float(twins[run]["lcf_front_N"]) == float(kv["lcf_front_N"])   # the twin judged that run's peaks
    assert set(diags) == set(summaries) == set(streamed) == set(twins)
    log = (campaign["out"] / META_DIR / "log.txt").read_text()
    assert all(f"{run.rsplit('-', 1)[0]} ok " in log and f"run {run}" in log for run in summaries)   # row <-> run
    assert res.bag_counts["/scenario"] == 2 and res.bag_counts["/ltd/summary"] == 2


def test_campaign_report_works_on_the_graph_campaign(campaign) -> None:
    from rail_campaign.report import write_campaign_report

    path = Path(write_campaign_report(campaign["out"]))
    assert path.is_file() and path.read_text(encoding="utf-8").count("<img") >= 1


@pytest.mark.slow
def test_sigkill_of_the_runner_then_restart_gives_the_uninterrupted_rows(tmp_path: Path) -> None:
    """kill -9 of `campaign run --via-graph` once a row is written: the nodes die with it (PR_SET_PDEATHSIG), the
    written rows stay whole, and a restart runs only the rest, into a second bag; the rows equal the pool's."""
    spec = parse_spec({"name": "kill", "samples": 3, "seed": 5, "regime": "P", "stages": ["ltd"], "wagons": "existing",
                       "train": {"n_wagons": 10, "trio_first_vehicle": 5}})
    path = tmp_path / "spec.yaml"
    path.write_text(yaml.safe_dump(spec.to_dict()))
    out = tmp_path / "kill"
    with allocated_domain():
        p = subprocess.Popen([sys.executable, "-m", "rail_cli", "campaign", "run", str(path), "--out", str(out),
                              "--via-graph", "--no-progress", "--rate", "10"], env=ros_env(),
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
        try:
            assert wait_until(lambda: len(finished_ids(out)) >= 1 or p.poll() is not None, 240.0)
            p.send_signal(signal.SIGKILL)
            p.wait(10)
        finally:
            if p.poll() is None:
                p.kill()
        pids = json.loads((out / GRAPH_DIR / "001" / "pids.json").read_text()).values()
        assert wait_until(lambda: not any(_alive(pid) for pid in pids), 60.0)      # every node died with it
        assert p.returncode == -signal.SIGKILL          # killed mid-campaign, not ended on its own
        n_before = len(finished_ids(out))
        written = read_dataset(out).to_pylist()        # what the kill left is whole rows, each a finished sample
        assert len(written) == n_before and n_before < 3 and all(r["status"] == "ok" for r in written)
        res = run_campaign_graph(spec, out, output_rate_hz=RATE, progress=False)
    assert res.status == "done" and (res.skipped, res.done) == (n_before, 3 - n_before)
    assert sorted(x.name for x in (out / GRAPH_DIR).iterdir()) == ["001", "002"]
    rows = {r["sample_id"]: r for r in read_dataset(out).to_pylist()}
    assert len(rows) == 3
    for s in build_samples(spec):
        want = run_sample(task_for(spec, s))
        assert {k: v for k, v in want.items() if k not in VOLATILE} == \
            {k: v for k, v in rows[s.sample_id].items() if k not in VOLATILE}


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
        return True
    except ProcessLookupError:
        return False


@pytest.mark.parametrize("text, field", [("vehicles: {no_such_name: 1}", "params_yaml.vehicles"),
                                         ("{weather: {rain: 1}}", "params_yaml.weather"),
                                         ("[1, 2]", "params_yaml"), ("vehicles: [", "params_yaml")])
def test_ltd_node_params_yaml_is_checked_at_start_and_on_set(ros_node, text: str, field: str) -> None:
    """The LTD overrides a campaign sample carries (the sampled cut rate) are checked like `rail-safety ltd --params`."""
    from rclpy.parameter import Parameter

    from rail_core.errors import InputError
    from rail_ros.nodes.ltd_node import LTDNode, parse_overrides

    with pytest.raises(InputError) as e:
        LTDNode(parameter_overrides=[Parameter("params_yaml", value=text)])
    assert str(e.value.field).startswith(field)
    good = '{"vehicles": {"loco_traction_cut_rate": 412.5}}'
    node = LTDNode(parameter_overrides=[Parameter("params_yaml", value=good)])
    try:
        assert parse_overrides(good) == {"vehicles": {"loco_traction_cut_rate": 412.5}} and parse_overrides("") == {}
        res = node.set_parameters([Parameter("params_yaml", value=text)])
        assert not res[0].successful and field in res[0].reason
        assert node.get_parameter("params_yaml").value == good
    finally:
        node.destroy_node()


def test_assess_bag_judges_a_campaign_bag_run_by_run(campaign) -> None:
    """Offline, a bag of several runs gets one verdict per run, each on its own complete counts."""
    from rail_ros.bag_assess import assess_bag

    res = campaign["res"]
    rep = assess_bag(res.bag)
    runs = {r["run_id"]: r for r in rep["runs"]}
    assert len(runs) == 2 and rep["complete"] and rep["input_errors"] == []
    for run_id, v in runs.items():
        assert v["level"] is not None and v["counts"]
        for topic, c in v["counts"].items():            # no sample of one run counted for another
            assert c["received"] == c["announced"], (run_id, topic, c)
        assert v["counts"]["/ltd/couplings"]["received"] > 50 and v["counts"]["/clock"]["received"] > 50
    assert rep["verdict"]["run_id"] in runs
    one = assess_bag(res.bag, run_id=next(iter(runs)))  # --run-id: that run only
    assert one["runs"] == [] and one["verdict"]["run_id"] == next(iter(runs))
