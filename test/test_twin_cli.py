"""``rail-safety twin train|evaluate`` on small campaign datasets in rail_campaign's schema."""
from __future__ import annotations

import json

import numpy as np
import pytest

from rail_cli import main
from rail_twin.synthetic import write_campaign_dataset

# the JSON line of 'twin evaluate', exactly these keys in this order (issue: models as files)
SUMMARY = ("n", "agreement", "false_negative_rate", "false_positive_rate", "r2_DF_EN", "coverage_90")


@pytest.fixture(scope="module")
def datasets(tmp_path_factory):
    base = tmp_path_factory.mktemp("twin_cli")
    write_campaign_dataset(base / "train", 60, seed=31)
    write_campaign_dataset(base / "test", 40, seed=32)
    return base


@pytest.fixture(scope="module")
def model(datasets, monkeypatch_module):
    # the CLI's tuning defaults are the paper-size ones; a small fast search keeps the test short
    import rail_twin.twin as tw

    real = tw.Twin.train.__func__

    def fast_train(cls, X, Y, **kw):
        kw.setdefault("tuning", {"n_global": 16, "nm_maxfev": 40})
        return real(cls, X, Y, **kw)

    monkeypatch_module.setattr(tw.Twin, "train", classmethod(fast_train))
    out = datasets / "model"
    assert main(["twin", "train", str(datasets / "train"), "--out", str(out), "--gp-restarts", "0"]) == 0
    return out


@pytest.fixture(scope="module")
def monkeypatch_module():
    mp = pytest.MonkeyPatch()
    yield mp
    mp.undo()


def test_train_then_evaluate_json(model, datasets, capsys):
    capsys.readouterr()
    assert main(["twin", "evaluate", str(datasets / "test"), "--model", str(model), "--json"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    res = json.loads(lines[-1])
    assert set(res) == set(SUMMARY) and tuple(res) == SUMMARY and len(lines) == 1
    assert res["n"] == 40
    assert 0.0 <= res["agreement"] <= 1.0 and 0.0 <= res["coverage_90"] <= 1.0
    assert res["r2_DF_EN"] > 0.5     # the synthetic world is smooth; 60 training samples suffice
    report = datasets / "test" / "_report" / "twin"
    assert {"metrics.json", "twin_confusion.png", "twin_df_en_scatter.png", "twin_outputs_scatter.png",
            "twin_reliability.png"} <= {p.name for p in report.iterdir()}
    saved = json.loads((report / "metrics.json").read_text())
    assert saved["n"] == 40 and set(saved["r2"]) >= {"YQ_w1R", "SumY_ws4"}
    assert {k: saved[k] for k in SUMMARY} == res          # the full metrics are in metrics.json
    assert {"n_ok", "coverage", "events", "warnings"} <= set(saved)


def test_the_model_names_its_dataset_relative_to_itself(model, datasets):
    """A model beside its data (the shipped one in the repository) records no machine's directories."""
    prov = json.loads((model / "model.json").read_text())["provenance"]
    assert prov["dataset"] == "../train" and (model / prov["dataset"]).resolve() == (datasets / "train").resolve()


def test_evaluate_human_output_ends_with_summary_line(model, datasets, capsys, tmp_path):
    capsys.readouterr()
    assert main(["twin", "evaluate", str(datasets / "test"), "--model", str(model), "--no-report"]) == 0
    out = capsys.readouterr().out.strip().splitlines()
    assert out[0].startswith("40 samples") and "agreement" in out[1] and "coverage" in out[3]
    assert tuple(json.loads(out[-1])) == SUMMARY
    assert not any("figures" in line for line in out)


def test_evaluate_without_shipped_model(datasets, capsys, monkeypatch, tmp_path):
    import rail_twin.model_io as mio

    monkeypatch.setattr(mio, "SHIPPED_MODEL", tmp_path / "absent")
    assert main(["twin", "evaluate", str(datasets / "test"), "--no-report"]) == 2
    err = capsys.readouterr().err
    assert "no shipped model is available yet" in err and "twin train" in err


def test_bad_inputs_exit_2_and_write_nothing(datasets, tmp_path, capsys):
    assert main(["twin", "train", str(tmp_path / "missing"), "--out", str(tmp_path / "m")]) == 2
    assert "DATASET" in capsys.readouterr().err
    write_campaign_dataset(tmp_path / "tiny", 5, seed=1)
    assert main(["twin", "train", str(tmp_path / "tiny"), "--out", str(tmp_path / "m")]) == 2
    assert ">= 10 rows" in capsys.readouterr().err
    assert not (tmp_path / "m").exists()
    (tmp_path / "file").write_text("x")
    assert main(["twin", "train", str(datasets / "train"), "--out", str(tmp_path / "file")]) == 2
    assert main(["twin", "evaluate", str(datasets / "test"), "--model", str(tmp_path)]) == 2
    assert "model.json" in capsys.readouterr().err


@pytest.mark.parametrize("seed", ["-1", str(2**32)])
def test_seed_outside_numpys_range_exits_2_before_reading(seed, tmp_path, capsys):
    # the dataset does not exist: the seed is checked first, so the error names it
    assert main(["twin", "train", str(tmp_path / "missing"), "--out", str(tmp_path / "m"), "--seed", seed]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--seed" in err[0] and seed in err[0] and "[0, 4294967295]" in err[0]
    assert not (tmp_path / "m").exists()


def test_rows_without_mb_results_are_skipped(tmp_path):
    import pyarrow as pa
    import pyarrow.parquet as pq

    from rail_twin.dataset import read_campaign

    write_campaign_dataset(tmp_path / "d", 12, seed=2)
    part = tmp_path / "d" / "synthetic-P-0003.parquet"
    t = pq.read_table(part)
    t = t.set_column(t.schema.get_field_index("mb_status"), "mb_status", pa.array(["skipped: no MB"]))
    pq.write_table(t, part)
    part = tmp_path / "d" / "synthetic-P-0005.parquet"
    t = pq.read_table(part)
    t = t.set_column(t.schema.get_field_index("mb_yq_2L"), "mb_yq_2L", pa.array([None], pa.float64()))
    pq.write_table(t, part)
    data = read_campaign(tmp_path / "d")
    assert len(data.X) == 10 and data.skipped == {"MB not run": 1, "missing MB target": 1}
    assert "synthetic-P-0003" not in data.sample_ids and np.all(np.isfinite(data.Y))
