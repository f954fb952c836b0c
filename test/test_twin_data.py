"""Twin datasets as the campaign writes them: export round trip, MB outcomes (flange climb =
censored), train/held-out split, provenance in the model and the commit-mismatch warning.

The campaign directories are written by rail_campaign's own writer (prepare_dir + write_part,
through rail_twin.synthetic.write_campaign_dataset): the synthetic world, not physics.
"""
from __future__ import annotations

import json
import os

import numpy as np
import pyarrow.parquet as pq
import pytest

from rail_campaign.dataset import read_dataset, read_meta
from rail_campaign.export import export_dataset, is_export, read_campaign_any, read_export
from rail_cli import main
from rail_core.errors import InputError
from rail_twin.dataset import CENSORED, FAILED, NOT_RUN, OK, mb_outcome, read_campaign
from rail_twin.synthetic import write_campaign_dataset

# the status texts rail_campaign writes (stages.mb_stage, mb_stage.run_trio) from rail_mb's reasons
CLIMB = "diverged: a wheel left the contact tables (flange climb, derailment or divergence) at t = 4.210 s"
NOT_FINITE = "diverged: a state value is not finite at t = 2.000 s"
TRACK_END = "diverged: a wheelset left the tabulated track at t = 9.000 s"


@pytest.mark.parametrize("status, outcome", [
    ("ok", OK), ("ok (stopped)", OK), ("ok (end)", OK), (CLIMB, CENSORED), (NOT_FINITE, FAILED),
    (TRACK_END, FAILED), ("error: ValueError: bad wagon", FAILED), ("skipped: stage not in spec", NOT_RUN),
    (None, NOT_RUN)])
def test_mb_outcome_of_every_status_the_campaign_writes(status, outcome):
    assert mb_outcome(status) == outcome


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    d = tmp_path_factory.mktemp("twin_data") / "camp"
    write_campaign_dataset(d, 40, seed=41, name="tdata",
                           mb_status={5: CLIMB, 17: CLIMB, 33: CLIMB, 8: NOT_FINITE, 21: "error: boom"})
    return d


def test_export_round_trip_equals_the_directory(campaign, tmp_path):
    out = export_dataset(campaign, tmp_path / "tdata.parquet")
    assert is_export(out) and not is_export(next(campaign.glob("*.parquet")))
    table, meta = read_export(out)
    direct = read_dataset(campaign)
    assert table.num_rows == 40 and table.equals(direct)
    assert table.column("sample_id").to_pylist() == sorted(table.column("sample_id").to_pylist())
    own = read_meta(campaign)
    assert {k: meta[k] for k in own} == own
    assert meta["export"]["rows"] == 40 and meta["spec_yaml"] == (campaign / "_campaign" / "spec.yaml").read_text()
    parts = sum(p.stat().st_size for p in campaign.glob("*.parquet"))
    assert out.stat().st_size < parts / 5        # one file: far smaller than 40 parts
    (ta, ma), (tb, mb) = read_campaign_any(campaign), read_campaign_any(out)
    assert ta.equals(tb) and ma == {k: mb[k] for k in ma}
    a, b = read_campaign(campaign), read_campaign(out)
    np.testing.assert_array_equal(a.X, b.X)
    np.testing.assert_array_equal(a.Y, b.Y)
    np.testing.assert_array_equal(a.X_censored, b.X_censored)
    assert a.sample_ids == b.sample_ids and a.skipped == b.skipped and a.meta == {k: b.meta[k] for k in a.meta}


def test_export_refuses_targets_that_would_break_the_dataset(campaign, tmp_path):
    with pytest.raises(InputError) as e:
        export_dataset(campaign, campaign / "all.parquet")      # would be read as a sample part
    assert e.value.field == "--out" and "outside the campaign directory" in e.value.allowed
    with pytest.raises(InputError) as e:
        export_dataset(campaign, tmp_path / "all.csv")
    assert e.value.field == "--out"
    (tmp_path / "empty").mkdir()
    with pytest.raises(InputError) as e:
        export_dataset(tmp_path / "empty", tmp_path / "x.parquet")
    assert e.value.field == "DIR"
    assert not list(tmp_path.glob("*.parquet")) and not list(campaign.glob("all*"))
    assert not list(tmp_path.glob(".*tmp"))
    # an ordinary Parquet file is not taken for an export
    plain = tmp_path / "plain.parquet"
    pq.write_table(read_dataset(campaign), plain)
    with pytest.raises(InputError) as e:
        read_export(plain)
    assert "rail_campaign.meta" in e.value.allowed


def test_flange_climbs_are_kept_as_censored_and_failures_counted(campaign):
    data = read_campaign(campaign)
    assert len(data.X) == 35 and data.n_censored == 3
    assert data.censored_ids == ("tdata-P-0005", "tdata-P-0017", "tdata-P-0033")
    assert data.skipped == {"MB failed (error, non-finite value or end of track table)": 2}
    assert not set(data.censored_ids) & set(data.sample_ids)
    assert np.all(np.isfinite(data.X_censored)) and data.X_censored.shape == (3, 16)
    s = data.summary()
    assert s["censored_flange_climb"] == 3 and s["censored_share"] == pytest.approx(3 / 38)
    head, cut = data.first_fraction(0.5)       # 19 of the 38 classified samples: index < 20
    assert cut == 20 and len(head.X) + head.n_censored == 19 and head.censored_ids == ("tdata-P-0005", "tdata-P-0017")
    rest = data.without(set(head.sample_ids) | set(head.censored_ids))
    assert np.all(rest.index >= 20) and rest.censored_ids == ("tdata-P-0033",)


@pytest.fixture(scope="module")
def fast_training():
    """The CLI's tuning defaults are the paper-size ones; a small fast search keeps the tests short."""
    import rail_twin.twin as tw

    real = tw.Twin.train.__func__

    def fast_train(cls, X, Y, **kw):
        kw.setdefault("tuning", {"n_global": 16, "nm_maxfev": 40})
        return real(cls, X, Y, **kw)

    mp = pytest.MonkeyPatch()
    mp.setattr(tw.Twin, "train", classmethod(fast_train))
    yield
    mp.undo()


@pytest.fixture(scope="module")
def split_model(campaign, fast_training, tmp_path_factory):
    out = tmp_path_factory.mktemp("twin_split") / "model"
    assert main(["twin", "train", str(campaign), "--out", str(out), "--train-fraction", "0.75",
                 "--gp-restarts", "0"]) == 0
    return out


def test_model_records_the_dataset_provenance(split_model, campaign):
    meta = json.loads((split_model / "model.json").read_text())
    prov, own = meta["provenance"], read_meta(campaign)
    assert prov["spec_fingerprint"] == own["fingerprint"] and prov["git_commit"] == own["git_commit"]
    assert prov["campaign"] == "tdata" and prov["spec"] == own["spec"] and prov["n_rows"] == 40
    # first 75 % of the 38 classified samples: 28 or 29, cut at campaign index 30
    assert prov["train_index_below"] == 30 and meta["n_train"] == prov["n_train"] == 26
    assert prov["n_censored_excluded"] == 2 and len(prov["training_sample_ids"]) == 28
    assert prov["software"]["rail_safety"] and prov["software"]["numpy"]
    data = read_campaign(campaign)
    head = data.select(data.index < 30, data.censored_index < 30)
    lo = np.array([meta["training_ranges"][k][0] for k in meta["training_ranges"]])
    np.testing.assert_array_equal(lo, head.X.min(axis=0))


def test_evaluate_uses_the_held_out_rest_and_counts_flange_climbs(split_model, campaign, capsys, tmp_path):
    from rail_twin.model_io import load_model

    capsys.readouterr()
    report = tmp_path / "report"
    assert main(["twin", "evaluate", str(campaign), "--model", str(split_model), "--json",
                 "--report", str(report)]) == 0
    cap = capsys.readouterr()
    line = json.loads(cap.out.strip().splitlines()[-1])
    assert tuple(line) == ("n", "agreement", "false_negative_rate", "false_positive_rate", "r2_DF_EN", "coverage_90")
    res = json.loads((report / "metrics.json").read_text())     # every metric
    assert {k: res[k] for k in line} == line
    data = read_campaign(campaign)
    rest = data.select(data.index >= 30, data.censored_index >= 30)
    assert res["n_training_samples_excluded"] == 28
    assert res["n"] == len(rest.X) + 1 == 10 and res["n_ok"] == 9 and res["n_censored"] == 1
    # the flange climb is an MB-derailed sample: it lands in FN or TP by the twin's own label
    twin = load_model(split_model)
    from rail_twin.features import ratios

    mb_pos = int(np.sum(ratios(rest.Y, rest.X)[:, 2] > 1.0)) + 1
    tw_c = twin.predict(rest.X_censored).ratios[:, 2] > 1.0
    assert res["censored_called_derailed"] == int(tw_c.sum())
    assert res["false_negative_rate"] * mb_pos == pytest.approx(
        np.sum((ratios(rest.Y, rest.X)[:, 2] > 1.0) & (twin.predict(rest.X).ratios[:, 2] <= 1.0)) + (~tw_c).sum())
    if read_meta(campaign)["git_commit"]:              # same physics commit: nothing to warn about
        assert res["warnings"] == [] and "warning" not in cap.err


def test_evaluate_warns_when_the_physics_commit_differs(split_model, campaign, tmp_path, capsys):
    other = tmp_path / "other_commit.parquet"
    export_dataset(campaign, other)
    table, meta = read_export(other)
    meta.pop("export"), meta.pop("spec_yaml")
    meta["git_commit"] = "0" * 40
    import pyarrow as pa

    from rail_campaign.export import EXPORT_KEY, META_KEY

    kv = dict(pq.read_schema(other).metadata)
    kv[META_KEY] = json.dumps(meta).encode()
    pq.write_table(pa.Table.from_batches(table.to_batches(), table.schema.with_metadata(kv)), other)
    assert EXPORT_KEY in pq.read_schema(other).metadata
    capsys.readouterr()
    assert main(["twin", "evaluate", str(other), "--model", str(split_model), "--json"]) == 0
    cap = capsys.readouterr()
    assert "warning: the dataset was computed by git commit 000000000000" in cap.err
    res = json.loads((tmp_path / "_report" / "twin" / "metrics.json").read_text())
    assert len(res["warnings"]) == 1 and res["dataset_git_commit"] == "0" * 40
    assert res["n_training_samples_excluded"] == 28          # same spec fingerprint: still the held-out rest


def test_evaluate_refuses_when_only_training_samples_remain(campaign, fast_training, tmp_path, capsys):
    out = tmp_path / "all"
    assert main(["twin", "train", str(campaign), "--out", str(out), "--no-gp"]) == 0
    capsys.readouterr()
    assert main(["twin", "evaluate", str(campaign), "--model", str(out), "--no-report"]) == 2
    assert "are the model's training samples" in capsys.readouterr().err
    assert main(["twin", "train", str(campaign), "--out", str(tmp_path / "m2"), "--train-fraction", "1.5"]) == 2
    assert not (tmp_path / "m2").exists()
    assert not os.path.exists(campaign / "_report")


def test_campaign_report_keeps_and_shows_the_twin_evaluation(split_model, campaign, tmp_path, capsys):
    import shutil

    from rail_campaign.report import write_campaign_report

    d = tmp_path / "camp"
    shutil.copytree(campaign, d)
    assert main(["twin", "evaluate", str(d), "--model", str(split_model), "--json"]) == 0
    res = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    html = write_campaign_report(d).read_text()
    twin_dir = d / "_report" / "twin"
    assert {"metrics.json", "twin_confusion.png", "twin_df_en_scatter.png"} <= {p.name for p in twin_dir.iterdir()}
    summary = json.loads((d / "_report" / "summary.json").read_text())
    ev = summary["twin_evaluation"]
    assert ev["n"] == res["n"] == 10 and ev["n_censored"] == 1 and ev["agreement"] == res["agreement"]
    assert "Twin evaluation against MB" in html and html.count("data:image/png;base64") >= len(summary["figures"]) + 4
    write_campaign_report(d)                                # a second report keeps it too
    assert (d / "_report" / "twin" / "metrics.json").is_file()


def test_provenance_warnings_name_both_commits_or_say_they_cannot_check():
    from rail_cli.twin import provenance_warnings

    a, b = "a" * 40, "b" * 40
    assert provenance_warnings({"git_commit": a}, {"git_commit": a}) == []
    (w,) = provenance_warnings({"git_commit": a}, {"git_commit": b})
    assert "bbbbbbbbbbbb" in w and "aaaaaaaaaaaa" in w and "physics may differ" in w
    (w,) = provenance_warnings({}, {"git_commit": b})
    assert "unknown" in w


def test_campaign_export_cli_writes_one_file_and_refuses_bad_targets(campaign, tmp_path, capsys):
    from rail_cli import main as cli_main

    out = tmp_path / "rows.parquet"
    assert cli_main(["campaign", "export", str(campaign), "--out", str(out)]) == 0
    assert capsys.readouterr().out.strip() == str(out)
    table, meta = read_export(out)
    assert table.num_rows == meta["export"]["rows"] == 40
    bad = tmp_path / "rows.csv"
    assert cli_main(["campaign", "export", str(campaign), "--out", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "--out" in err and not bad.exists()
