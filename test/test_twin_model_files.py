"""Malformed or truncated model files give one InputError naming the field (docs/twin.md 4).

One small model is trained and saved once; each case copies it, corrupts one field of
``model.json`` or one array of ``arrays.npz`` (with the checksum recorded anew, so that the
corruption itself is what the loader meets) and asserts the error names that field.
"""
from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

from rail_cli import main
from rail_core.errors import InputError
from rail_twin.model_io import JSON_NAME, NPZ_NAME, load_model, save_model, sha256_file
from rail_twin.synthetic import synthetic_dataset, write_campaign_dataset
from rail_twin.twin import Twin


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    """A small model with a Student-t GP calibration, written by save_model."""
    twin = Twin.train(*synthetic_dataset(40, seed=3), seed=0, gp=True, gp_restarts=0,
                      tuning={"n_global": 8, "nm_maxfev": 20}, provenance={"dataset": "synthetic"})
    return save_model(twin, tmp_path_factory.mktemp("model_files") / "m")


def _sub(key, sub, value):
    def edit(meta):
        meta[key][sub] = value
    return edit


def _set(key, value):
    def edit(meta):
        meta[key] = value
    return edit


def _drop_field(key, sub=None):
    def edit(meta):
        if sub is None:
            del meta[key]
        else:
            del meta[key][sub]
    return edit


JSON_CASES = [   # (corruption of model.json, the field the error must name)
    (_set("n_train", "abc"), "model.json.n_train"),
    (_set("n_train", 40.0), "model.json.n_train"),
    (_set("n_train", True), "model.json.n_train"),
    (_drop_field("n_train"), "model.json.n_train"),
    (_set("version", 2.0), "model.json.version"),
    (_set("version", True), "model.json.version"),
    (_set("kernel", "rbf"), "model.json.kernel"),
    (_sub("kernel", "type", "linear"), "model.json.kernel.type"),
    (_sub("kernel", "convention", 3), "model.json.kernel.convention"),
    (_set("lssvm", [1]), "model.json.lssvm"),
    (_sub("lssvm", "loo_mse_standardised", ["a"] * 20), "model.json.lssvm.loo_mse_standardised"),
    (_sub("lssvm", "loo_mse_standardised", [0.1] * 19), "model.json.lssvm.loo_mse_standardised"),
    (_set("gp", [1]), "model.json.gp"),
    (_drop_field("gp"), "model.json.gp"),
    (_sub("gp", "present", "yes"), "model.json.gp.present"),
    (_sub("gp", "n_draws", 4096.0), "model.json.gp.n_draws"),
    (_sub("gp", "n_draws", 2**21), "model.json.gp.n_draws"),          # beyond gp.yaml's hard limit (memory)
    (_sub("gp", "draw_seed", "0"), "model.json.gp.draw_seed"),
    (_sub("gp", "draw_seed", -1), "model.json.gp.draw_seed"),
    (_sub("gp", "variance_calibration", ["cv-t"]), "model.json.gp.variance_calibration"),
    (_set("arrays", "arrays.npz"), "model.json.arrays"),
    (_drop_field("arrays", "sha256"), "model.json.arrays.sha256"),
    (_set("provenance", "synthetic"), "model.json.provenance"),
    (_sub("provenance", "training_sample_ids", [1, 2]), "model.json.provenance.training_sample_ids"),
    (_sub("provenance", "git_commit", 5), "model.json.provenance.git_commit"),
]


@pytest.mark.parametrize("edit, field", JSON_CASES, ids=[f"{f}-{i}" for i, (_, f) in enumerate(JSON_CASES)])
def test_malformed_model_json_names_the_field(saved, tmp_path, edit, field):
    path = shutil.copytree(saved, tmp_path / "m")
    meta = json.loads((path / JSON_NAME).read_text())
    edit(meta)
    (path / JSON_NAME).write_text(json.dumps(meta))
    with pytest.raises(InputError) as err:
        load_model(path)
    assert err.value.field == field, str(err.value)


def test_truncated_or_foreign_model_json(saved, tmp_path):
    path = shutil.copytree(saved, tmp_path / "m")
    text = (path / JSON_NAME).read_text()
    (path / JSON_NAME).write_text(text[: len(text) // 2])
    with pytest.raises(InputError, match="valid JSON") as err:
        load_model(path)
    assert err.value.field == JSON_NAME
    (path / JSON_NAME).write_text("[1, 2]")
    with pytest.raises(InputError) as err:
        load_model(path)
    assert err.value.field == "model.json.format"


def _arrays(path):
    with np.load(path / NPZ_NAME) as z:
        return {k: z[k] for k in z.files}


def _rewrite(path, arrays=None, raw=None):
    """New arrays.npz (``arrays`` saved, or ``raw`` bytes) with its checksum recorded in model.json."""
    if raw is None:
        np.savez(path / NPZ_NAME, **arrays)
    else:
        (path / NPZ_NAME).write_bytes(raw)
    meta = json.loads((path / JSON_NAME).read_text())
    meta["arrays"]["sha256"] = sha256_file(path / NPZ_NAME)
    (path / JSON_NAME).write_text(json.dumps(meta))


ARRAY_CASES = [   # (array, replacement from the saved one, the words the error must hold)
    ("x_scale", lambda v: np.array(["a"] * v.size), "dtype"),
    ("X_train", lambda v: v.astype(np.int64), "dtype"),
    ("x_categorical", lambda v: v.astype(float), "dtype bool"),
    ("Y_train", lambda v: v[:-1], "shape"),
    ("b", None, "missing"),
    ("alpha", lambda v: np.where(v == v[0, 0], np.nan, v), "finite"),
    ("gp_noise_var", lambda v: np.array(["x"] * v.size), "dtype"),
    ("gp_length_scales", lambda v: v[:, :-1], "shape"),
    ("gp_error_correlation", lambda v: np.diag(v), "shape"),
    ("gp_signal_var", None, "present"),
]


@pytest.mark.parametrize("key, change, words", ARRAY_CASES, ids=[c[0] + "-" + c[2] for c in ARRAY_CASES])
def test_wrong_arrays_name_the_array(saved, tmp_path, key, change, words):
    path = shutil.copytree(saved, tmp_path / "m")
    a = _arrays(path)
    if change is None:
        del a[key]
    else:
        a[key] = change(a[key])
    _rewrite(path, a)
    with pytest.raises(InputError, match=words) as err:
        load_model(path)
    assert err.value.field == f"{NPZ_NAME}:{key}", str(err.value)


def test_arrays_file_that_is_not_an_npz_archive(saved, tmp_path):
    path = shutil.copytree(saved, tmp_path / "m")
    raw = (path / NPZ_NAME).read_bytes()
    _rewrite(path, raw=raw[: len(raw) // 2])           # truncated archive, checksum matching
    with pytest.raises(InputError) as err:
        load_model(path)
    assert err.value.field == NPZ_NAME
    np.save(path / "one.npy", np.zeros(3))
    _rewrite(path, raw=(path / "one.npy").read_bytes())   # a single .npy array under the NPZ name
    with pytest.raises(InputError, match="NPZ archive") as err:
        load_model(path)
    assert err.value.field == NPZ_NAME


def test_cli_reports_a_malformed_model_in_one_line_with_exit_2(saved, tmp_path, capsys):
    write_campaign_dataset(tmp_path / "data", 12, seed=5)
    path = shutil.copytree(saved, tmp_path / "m")
    meta = json.loads((path / JSON_NAME).read_text())
    meta["kernel"] = "rbf"
    (path / JSON_NAME).write_text(json.dumps(meta))
    capsys.readouterr()
    assert main(["twin", "evaluate", str(tmp_path / "data"), "--model", str(path), "--no-report"]) == 2
    cap = capsys.readouterr()
    lines = cap.err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in cap.err, cap.err
    assert "model.json.kernel" in lines[0] and "'rbf'" in lines[0] and "an object" in lines[0]
    assert cap.out == ""
