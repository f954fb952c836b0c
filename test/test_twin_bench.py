"""``rail-safety bench twin`` on a small problem: the JSON keys, and the peers agree with the twin."""
from __future__ import annotations

import json

import rail_twin.bench as bench


def test_bench_twin_small(monkeypatch, capsys):
    from rail_cli import main

    monkeypatch.setattr(bench, "N_TRAIN", 60)
    monkeypatch.setattr(bench, "N_BATCH", 2000)
    monkeypatch.setattr(bench, "N_PEER_BATCH", 500)
    import rail_cli.bench as cli_bench                      # twin_node's part: test_ros_bench_twin.py (ROS domain)
    monkeypatch.setattr(cli_bench, "_twin_node", lambda repeat: {"twin_node": "skipped in this test"})
    assert main(["bench", "twin", "--repeat", "1"]) == 0
    res = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    for k in ("predict_us", "batch_per_s", "fit_s", "ratio_vs_kernelridge", "ratio_vs_gpr", "fit_gp_s", "train_s",
              "ratio_gp_nll_vs_gpr", "distribution_ms"):
        assert res[k] > 0.0, k
    assert res["n_train"] == 60 and res["n_inputs"] == 16 and res["n_outputs"] == 20
    # GPR with the matching kernel (large constant = bias) is the same model as the twin
    assert res["max_dev_vs_gpr"] < 1e-2
