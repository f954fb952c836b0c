"""Twin object and model files: fast path, ratios, range flags, bad files, bad inputs."""
from __future__ import annotations

import json

import numpy as np
import pytest

from rail_core.errors import InputError
from rail_twin.features import INPUT_NAMES, N_INPUTS, OUTPUT_NAMES, middle_axle_load_N, ratios
from rail_twin.model_io import FORMAT_VERSION, JSON_NAME, NPZ_NAME, load_model, save_model, sha256_file
from rail_twin.synthetic import synthetic_dataset
from rail_twin.twin import Twin

FAST_TUNING = {"n_global": 16, "nm_maxfev": 40}


@pytest.fixture(scope="module")
def twin():
    X, Y = synthetic_dataset(80, seed=21)
    return Twin.train(X, Y, seed=0, gp=True, gp_restarts=0, tuning=FAST_TUNING, provenance={"dataset": "synthetic"})


@pytest.fixture(scope="module")
def held_out():
    return synthetic_dataset(50, seed=22)


def test_ratios_follow_en14363(held_out):
    from rail_assess.en14363 import assess_en

    X, Y = held_out
    r = ratios(Y, X)
    for i in (0, 7):
        yq = {w[3:]: Y[i, j] for j, w in enumerate(OUTPUT_NAMES[:8])}
        sumy = {f"ws{k + 1}": 1e3 * Y[i, 16 + k] for k in range(4)}
        v = assess_en(yq, sumy, float(middle_axle_load_N(X[i])[0]))
        assert r[i].tolist() == pytest.approx([v.df_n, v.df_ph, v.df_en], rel=1e-12)


def test_fast_path_equals_batch_and_estimator(twin, held_out):
    X, _ = held_out
    batch = twin.predict(X)
    np.testing.assert_allclose(batch.indexes, twin.lssvm.predict(X), rtol=1e-10, atol=1e-12)
    for i in range(5):
        one = twin.predict_one(X[i])
        np.testing.assert_allclose(one.indexes, batch.indexes[i], rtol=1e-10, atol=1e-12)
        assert one.df_en == pytest.approx(batch.ratios[i, 2], rel=1e-12)
        assert one.df_en == max(one.df_n, one.df_ph)


def test_out_of_range_inputs_are_flagged(twin, held_out):
    x = twin.X_train[0].copy()
    assert twin.predict_one(x).n_out_of_range == 0
    x[INPUT_NAMES.index("lcf_front_kN")] = twin.train_max[INPUT_NAMES.index("lcf_front_kN")] + 50.0
    x[INPUT_NAMES.index("curve_radius_m")] = 100.0
    assert twin.predict_one(x).n_out_of_range == 2
    p = twin.predict(np.stack([twin.X_train[1], x]))
    assert p.extrapolated.tolist() == [False, True]
    assert np.flatnonzero(p.out_of_range[1]).tolist() == sorted(
        [INPUT_NAMES.index("lcf_front_kN"), INPUT_NAMES.index("curve_radius_m")])
    assert twin.predict_distribution(x[None, :]).out_of_range[0].sum() == 2


def test_nan_and_wrong_shape_inputs_give_clear_errors(twin):
    x = twin.X_train[0].copy()
    x[INPUT_NAMES.index("payload_t_v21")] = np.nan
    with pytest.raises(InputError, match="payload_t_v21"):
        twin.predict_one(x)
    with pytest.raises(InputError, match=r"X\[1\]\.payload_t_v21"):
        twin.predict(np.stack([twin.X_train[0], x]))
    with pytest.raises(InputError, match="shape"):
        twin.predict_one(x[:5])
    with pytest.raises(InputError, match="shape"):
        twin.predict(np.zeros((3, 15)))
    with pytest.raises(InputError, match="inputs.lcf_rear_kN"):
        Twin.input_vector({k: 1.0 for k in INPUT_NAMES if k != "lcf_rear_kN"})
    named = {k: float(v) for k, v in zip(INPUT_NAMES, twin.X_train[3])}
    np.testing.assert_array_equal(Twin.input_vector(named), twin.X_train[3])


def test_distribution_and_derail_probability(twin, held_out):
    X, Y = held_out
    d = twin.predict_distribution(X)
    assert d.mean.shape == d.std.shape == (len(X), 20) and np.all(d.std > 0)
    p = d.derail
    assert np.all((p.p >= 0) & (p.p <= 1))
    assert np.all(p.p >= p.lower_bound - 0.02) and np.all(p.p <= p.upper_bound + 0.02)
    # scenarios with a DF_EN far above 1 are near-certain derailments, far below near-certain safe
    assert np.all(p.p[p.ratio_mean > 1.5] > 0.9) and np.all(p.p[p.ratio_mean < 0.6] < 0.1)


def test_save_load_round_trip(tmp_path, twin, held_out):
    X, _ = held_out
    path = save_model(twin, tmp_path / "m")
    meta = json.loads((path / JSON_NAME).read_text())
    assert meta["version"] == FORMAT_VERSION and meta["n_train"] == 80
    assert meta["training_ranges"]["curve_radius_m"] == [twin.train_min[12], twin.train_max[12]]
    assert meta["provenance"]["dataset"] == "synthetic" and "numpy" in meta["provenance"]["software"]
    back = load_model(path)
    np.testing.assert_allclose(back.predict(X).indexes, twin.predict(X).indexes, rtol=0, atol=0)
    a, b = back.predict_distribution(X[:10]), twin.predict_distribution(X[:10])
    np.testing.assert_allclose(a.mean, b.mean, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(a.derail.p, b.derail.p, atol=0)
    # the cross-validated Student-t calibration travels with the model
    assert twin.gp_calibration == back.gp_calibration == meta["gp"]["variance_calibration"] == "cv-t"
    assert "Student-t" in meta["gp"]["calibration_method"] and back.load_warnings == []
    np.testing.assert_array_equal(back.gp.marginals.scale, twin.gp.marginals.scale)
    np.testing.assert_array_equal(back.gp.marginals.dof, twin.gp.marginals.dof)
    assert np.all(np.isfinite(back.gp.marginals.dof)) and np.all(back.gp.marginals.dof >= 2.5)
    np.testing.assert_array_equal(back.gp.error_correlation, twin.gp.error_correlation)
    np.testing.assert_allclose(a.std, b.std, rtol=1e-10)
    np.testing.assert_allclose(a.interval(0.9)[1], b.interval(0.9)[1], rtol=1e-10)
    # overwriting an existing model directory is allowed and atomic
    save_model(back, path)
    assert sorted(p.name for p in path.iterdir()) == sorted([JSON_NAME, NPZ_NAME])


def _edit_json(path, **changes):
    meta = json.loads((path / JSON_NAME).read_text())
    meta.update(changes)
    (path / JSON_NAME).write_text(json.dumps(meta))


def test_bad_model_files(tmp_path, twin):
    path = save_model(twin, tmp_path / "m")
    _edit_json(path, version=FORMAT_VERSION + 1)
    with pytest.raises(InputError, match="version"):
        load_model(path)
    _edit_json(path, version=FORMAT_VERSION, format="something else")
    with pytest.raises(InputError, match="format"):
        load_model(path)
    # arrays of the wrong shape (checksum updated, so the shape check is what fails)
    path = save_model(twin, tmp_path / "m2")
    with np.load(path / NPZ_NAME) as z:
        a = {k: z[k] for k in z.files}
    a["alpha"] = a["alpha"][:, :19]
    np.savez(path / NPZ_NAME, **a)
    meta = json.loads((path / JSON_NAME).read_text())
    meta["arrays"]["sha256"] = sha256_file(path / NPZ_NAME)
    (path / JSON_NAME).write_text(json.dumps(meta))
    with pytest.raises(InputError, match="alpha.*shape"):
        load_model(path)
    # changed arrays without the matching checksum
    a["alpha"] = np.zeros((80, 20))
    np.savez(path / NPZ_NAME, **a)
    with pytest.raises(InputError, match="checksum"):
        load_model(path)
    # a pickled object array is refused (np.load without pickle)
    a["alpha"] = np.array([{"x": 1}], dtype=object)
    np.savez(path / NPZ_NAME, **a)
    meta["arrays"]["sha256"] = sha256_file(path / NPZ_NAME)
    (path / JSON_NAME).write_text(json.dumps(meta))
    with pytest.raises(InputError, match="pickle"):
        load_model(path)
    with pytest.raises(InputError, match="model.json"):
        load_model(tmp_path / "nothing")
    # other input names
    path = save_model(twin, tmp_path / "m3")
    meta = json.loads((path / JSON_NAME).read_text())
    meta["inputs"][0]["name"] = "tare_kg_v20"
    (path / JSON_NAME).write_text(json.dumps(meta))
    with pytest.raises(InputError, match="inputs"):
        load_model(path)
    # a non-positive t scale, degrees of freedom without a finite variance, a non-correlation matrix,
    # or a calibrated model without its arrays
    for key, value in (("gp_t_scale", -0.5), ("gp_t_dof", 1.5), ("gp_error_correlation", 2.0)):
        path = save_model(twin, tmp_path / f"m_{key}")
        with np.load(path / NPZ_NAME) as z:
            a = {k: z[k] for k in z.files}
        a[key] = np.full_like(a[key], value)
        np.savez(path / NPZ_NAME, **a)
        meta = json.loads((path / JSON_NAME).read_text())
        meta["arrays"]["sha256"] = sha256_file(path / NPZ_NAME)
        (path / JSON_NAME).write_text(json.dumps(meta))
        with pytest.raises(InputError, match=key):
            load_model(path).gp
    path = save_model(twin, tmp_path / "m_nocal")
    with np.load(path / NPZ_NAME) as z:
        a = {k: z[k] for k in z.files if k != "gp_t_dof"}
    np.savez(path / NPZ_NAME, **a)
    meta = json.loads((path / JSON_NAME).read_text())
    meta["arrays"]["sha256"] = sha256_file(path / NPZ_NAME)
    (path / JSON_NAME).write_text(json.dumps(meta))
    with pytest.raises(InputError, match="gp_t_dof"):
        load_model(path)


def _format1_model(twin, path):
    """A model file as format version 1 wrote it: normal marginals with the CV std scale c_j >= 1."""
    from rail_twin.model_io import ModelVersionWarning  # noqa: F401 - the warning class is public

    g = twin.gp
    arrays = {k: v for k, v in g.to_arrays().items() if not k.startswith("gp_t_")}
    arrays.update(gp_std_scale=np.maximum(1.0, g.marginals.std_factor()), gp_error_correlation=g.error_correlation)
    old = Twin(twin.lssvm, twin.X_train, twin.Y_train, arrays, twin.provenance)
    save_model(old, path)
    meta = json.loads((path / JSON_NAME).read_text())
    assert meta["gp"]["variance_calibration"] == "cv"
    del meta["gp"]["calibration_method"]
    meta["version"] = 1
    (path / JSON_NAME).write_text(json.dumps(meta))
    return arrays


def test_format_1_model_loads_with_a_warning_and_its_normal_calibration(tmp_path, twin, held_out):
    """Documented fallback (docs/twin.md 4): a version-1 file loads as written (normal marginals,
    std scaled by c_j), warns that it predates the Student-t calibration and says how to retrain."""
    from scipy import stats

    from rail_twin.model_io import ModelVersionWarning

    X, _ = held_out
    arrays = _format1_model(twin, tmp_path / "v1")
    with pytest.warns(ModelVersionWarning, match="format version 1.*retrain with 'rail-safety twin train'"):
        old = load_model(tmp_path / "v1")
    assert old.gp_calibration == "cv" and len(old.load_warnings) == 1
    d = old.predict_distribution(X[:8])
    assert np.all(np.isinf(d.dof))
    mz, sz = old.gp.predict_gp(old.lssvm.x_std_.transform(X[:8]))
    np.testing.assert_allclose(d.std, old.lssvm.y_std_.inverse_scale(sz * arrays["gp_std_scale"]), rtol=1e-12)
    lo, hi = d.interval(0.9)
    np.testing.assert_allclose(hi - d.mean, stats.norm.ppf(0.95) * d.std, rtol=1e-12)
    np.testing.assert_allclose(d.mean, twin.predict_distribution(X[:8]).mean, rtol=1e-12)
    # a format-1 file cannot claim the format-2 calibration, and unknown versions are refused
    _edit_json(tmp_path / "v1", gp={**old.metadata["gp"], "variance_calibration": "cv-t"})
    with pytest.raises(InputError, match="variance_calibration"):
        load_model(tmp_path / "v1")
    _edit_json(tmp_path / "v1", version=3)
    with pytest.raises(InputError, match="version.*1, 2"):
        load_model(tmp_path / "v1")


def test_no_shipped_model_yet_says_how_to_train(monkeypatch, tmp_path):
    import rail_twin.model_io as mio

    monkeypatch.setattr(mio, "SHIPPED_MODEL", tmp_path / "absent")
    with pytest.raises(InputError, match="no shipped model is available yet.*twin train"):
        load_model(None)


def test_feature_names_are_the_papers_inputs():
    assert N_INPUTS == 16 and len(OUTPUT_NAMES) == 20
    assert INPUT_NAMES[-2:] == ("lcf_front_kN", "lcf_rear_kN")
    assert OUTPUT_NAMES[0] == "YQ_w1R" and OUTPUT_NAMES[8] == "dQQ_w1R" and OUTPUT_NAMES[-1] == "SumY_ws4"


def test_campaign_adapter_returns_the_schema_columns(tmp_path, twin):
    from types import SimpleNamespace

    from rail_twin.campaign import predict_indexes
    from rail_twin.dataset import input_columns, target_columns

    path = save_model(twin, tmp_path / "m")
    row = {c: float(v) for c, v in zip(input_columns(), twin.X_train[4])}
    out = predict_indexes(SimpleNamespace(row=row), model_path=str(path))
    want = {c[len("twin_"):] for c in target_columns("twin")} | {"df_n", "df_ph", "df_en", "df_en_std", "p_derail",
                                                                 "wall_s", "out_of_range"}
    assert set(out) == want
    one = twin.predict_one(twin.X_train[4])
    assert out["yq_1R"] == pytest.approx(one.indexes[0]) and out["sumy_4_kN"] == pytest.approx(one.indexes[19])
    assert out["df_en"] == pytest.approx(one.df_en) and 0.0 <= out["p_derail"] <= 1.0 and out["out_of_range"] == ""
    row["curve_radius_m"] = 1000.0
    assert predict_indexes(SimpleNamespace(row=row), model_path=str(path))["out_of_range"] == "curve_radius_m"
    row["lcf_rear_kN"] = None
    with pytest.raises(InputError, match="lcf_rear_kN"):
        predict_indexes(SimpleNamespace(row=row), model_path=str(path))


def test_prediction_path_imports_nothing_lazily():
    """Loading and predicting (what twin_node does in its callbacks) imports no module on first use.

    A lazy import of rail_assess.en14363 (scipy.signal) in a callback blocked the executor for
    seconds (issue 7); every import of the prediction-path modules is at module level.
    """
    import ast
    from pathlib import Path

    import rail_twin

    root = Path(rail_twin.__file__).parent
    for name in ("twin", "features", "fastpath", "derail", "kernels", "standardise", "model_io"):
        tree = ast.parse((root / f"{name}.py").read_text())
        nested = [(name, node.lineno) for fn in ast.walk(tree)
                  if isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef))
                  for node in ast.walk(fn) if isinstance(node, (ast.Import, ast.ImportFrom))]
        assert not nested, f"imports inside functions: {nested}"


def test_shipped_model_is_the_committed_training_set_and_fits_it():
    """The shipped twin loads without pickle, records the dataset it was fitted on (committed beside
    it) and reproduces that dataset's MB indexes (a training fit, not a generalisation claim)."""
    from rail_twin.dataset import read_campaign
    from rail_twin.model_io import SHIPPED_MODEL

    data_file = SHIPPED_MODEL.parent / "twin-train.parquet"
    twin = load_model(None)
    prov = json.loads((SHIPPED_MODEL / "model.json").read_text())["provenance"]
    data = read_campaign(data_file)
    assert prov["spec_fingerprint"] == data.meta["fingerprint"] and prov["git_commit"] == data.meta["git_commit"]
    assert prov["n_train"] == len(data.X) >= 300
    pred = twin.predict(data.X)
    assert pred.indexes.shape == (len(data.X), 20) and np.all(np.isfinite(pred.indexes))
    resid = pred.indexes - data.Y
    r2 = 1.0 - (resid ** 2).sum(axis=0) / ((data.Y - data.Y.mean(axis=0)) ** 2).sum(axis=0)
    assert np.all(r2 > 0.5), r2                              # a fit of its own training data
    assert not pred.out_of_range.any()                       # its training points are inside its ranges


def test_shipped_model_on_the_committed_existing_wagon_hold_out():
    """Generalisation, issue 11 sec. 5: the shipped twin (trained on random wagons) on 100 samples of
    existing wagon types from our own MB (campaigns/twin-holdout.yaml, committed beside the model; no
    sample seen in training), both of one MB physics commit. Bounds below what was measured
    (docs/twin.md: R2 DF_EN 0.959, DF_N 0.964, coverage 50/90/95 % 52.9/92.8/97.0 %, agreement 100 %),
    so they catch a broken model or calibration, or data of other physics, not noise."""
    from rail_twin.dataset import read_campaign
    from rail_twin.evaluate import evaluate
    from rail_twin.model_io import SHIPPED_MODEL

    data = read_campaign(SHIPPED_MODEL.parent / "twin-holdout.parquet")
    prov = json.loads((SHIPPED_MODEL / "model.json").read_text())["provenance"]
    assert data.meta["fingerprint"] != prov["spec_fingerprint"]       # another family than the training one
    assert data.meta["git_commit"] == prov["git_commit"]              # the same MB physics: retrain when it moves
    m = evaluate(load_model(None), data.X, data.Y)
    assert m["n"] == len(data.X) >= 100
    assert m["r2_ratios"]["DF_EN"] > 0.9 and m["r2_ratios"]["DF_N"] > 0.9
    for level, tol in (("50", 0.05), ("90", 0.05), ("95", 0.04)):           # "within a few points of nominal"
        assert abs(m["coverage"][level] - int(level) / 100) < tol, (level, m["coverage"])
    c = m["comparison"]                                    # EN 14363 labels, twin against MB
    assert m["agreement"] >= 0.95 and c["tn"] + c["fp"] + c["fn"] + c["tp"] == m["n"]
    # a false-negative rate needs MB derailments: undefined (NaN here, null in the JSON line; never 0) without
    fnr = m["false_negative_rate"]
    assert (fnr is None or fnr != fnr) == (c["fn"] + c["tp"] == 0)
    assert m["events"]["DF_EN>1"]["n_outside_bounds"] == 0


def test_shipped_model_on_the_committed_limit_family():
    """The twin where DF_EN is highest in our MB: campaigns/twin-limit.yaml, 37 valid existing-wagon samples in a
    150-160 m curve at 32-40 km/h (inside the training ranges, MB DF_EN 0.5-0.78), of the model's physics commit.
    Bounds below what was measured (docs/twin.md: R2 DF_EN 0.828, coverage 50/90/95 % 48.6/87.2/94.3 %)."""
    from rail_twin.dataset import read_campaign
    from rail_twin.evaluate import evaluate
    from rail_twin.model_io import SHIPPED_MODEL

    data = read_campaign(SHIPPED_MODEL.parent / "twin-limit.parquet")
    prov = json.loads((SHIPPED_MODEL / "model.json").read_text())["provenance"]
    assert data.meta["git_commit"] == prov["git_commit"] and len(data.X) >= 35
    m = evaluate(load_model(None), data.X, data.Y)
    assert m["r2_ratios"]["DF_EN"] > 0.7
    for level, tol in (("50", 0.1), ("90", 0.08), ("95", 0.06)):          # 37 samples: a wider band
        assert abs(m["coverage"][level] - int(level) / 100) < tol, (level, m["coverage"])
    assert m["agreement"] >= 0.9
