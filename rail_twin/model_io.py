"""Twin model files: a directory with ``model.json`` (metadata) and ``arrays.npz`` (docs/twin.md).

No pickle anywhere: the arrays are read with ``np.load(allow_pickle=False)``, the JSON holds
the format name and version, the input and output names with units, the kernel
convention, the hyperparameters, the training ranges, the provenance (dataset, its
SHA-256, seed, tuning settings, software versions) and the SHA-256 of ``arrays.npz``.
A file of another version, with other names, arrays of the wrong shape or a checksum
mismatch raises :class:`rail_core.errors.InputError`. Writing is atomic (temporary
sibling directory, then rename).

Versions: 2 (this code) adds the Student-t GP calibration ("cv-t": arrays ``gp_t_scale``,
``gp_t_dof``, ``gp_error_correlation``). Version 1 files (calibrations "none" and "cv": normal
predictive, std scaled by ``gp_std_scale``) still load, as they were written (normal
marginals), with a :class:`ModelVersionWarning` saying that their intervals and P(derailment)
are the format-1 calibration and how to retrain; ``Twin.load_warnings`` keeps the message.
Any other version is an input error.
"""
from __future__ import annotations

import datetime as _dt
import hashlib
import json
import math
import os
import shutil
import tempfile
import warnings
import zipfile
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

from rail_core.errors import InputError, check_int

from .features import INPUTS, N_INPUTS, N_OUTPUTS, OUTPUTS
from .gp import CALIBRATIONS
from .kernels import CONVENTIONS
from .lssvm import LSSVMRegressor
from .standardise import Standardiser
from .twin import Twin

FORMAT = "rail_twin.model"
FORMAT_VERSION = 2
READABLE_VERSIONS = (1, 2)
CALIBRATION_METHODS = {
    "none": "GP predictive as fitted by maximum likelihood: normal marginals, error correlation of the "
            "standardised leave-one-out residuals",
    "cv": "format 1: normal marginals, GP std scaled by c_j = max(1, q_0.9(|z_j|) / 1.645) of 5-fold "
          "cross-validated standardised residuals z; correlation of z / c",
    "cv-t": "scaled Student-t marginals (s_j, nu_j by maximum likelihood on the cross-validated standardised "
            "residuals of the training set: closed-form leave-one-out, or K-fold with refits for few samples per "
            "hyperparameter; provenance.gp_calibration says which; Kuleshov, Fenner and Ermon 2018 recalibration, "
            "Lange, Little and Taylor 1989 t family), Gaussian copula with the correlation of their normal scores",
}

JSON_NAME, NPZ_NAME = "model.json", "arrays.npz"
MAX_DRAWS = 2**20                 # largest gp.n_draws a model file may hold (gp.yaml hard limit)
SHIPPED_MODEL = Path(__file__).resolve().parent / "data" / "models" / "default"


class ModelVersionWarning(UserWarning):
    """A model file of an older, still readable format version (docs/twin.md 4)."""


def sha256_file(path: str | Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _software() -> dict[str, str]:
    out = {}
    for pkg in ("rail_safety", "numpy", "scipy", "scikit-learn"):
        try:
            out[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            out[pkg] = "unknown"
    return out


def save_model(twin: Twin, path: str | Path) -> Path:
    """Write ``twin`` to the directory ``path`` (replaced atomically if it exists)."""
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise InputError("--out", str(out), "a directory path for the model (new or an existing model directory)")
    if out.is_dir() and any(out.iterdir()) and not (out / JSON_NAME).is_file():
        raise InputError("--out", str(out), "a new directory or an existing model directory (this one holds other files)")
    e = twin.lssvm
    arrays = {"X_train": twin.X_train, "Y_train": twin.Y_train, "alpha": e.alpha_, "b": e.b_,
              "x_mean": e.x_std_.mean, "x_scale": e.x_std_.scale, "x_categorical": e.x_std_.categorical,
              "y_mean": e.y_std_.mean, "y_scale": e.y_std_.scale, "y_categorical": e.y_std_.categorical,
              "gamma": e.gamma_, "sig2": e.sig2_}
    if twin.has_gp:
        arrays.update(twin.gp.to_arrays() if twin._gp is not None else twin._gp_arrays)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    try:
        np.savez(tmp / NPZ_NAME, **{k: np.asarray(v) for k, v in arrays.items()})
        meta = {
            "format": FORMAT, "version": FORMAT_VERSION,
            "created_utc": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
            "inputs": [{"name": f.name, "unit": f.unit} for f in INPUTS],
            "outputs": [{"name": f.name, "unit": f.unit} for f in OUTPUTS],
            "n_train": int(len(twin.X_train)),
            "kernel": {"type": "rbf", "convention": e.kernel_convention},
            "lssvm": {"gamma": e.gamma_.tolist(), "sig2": e.sig2_.tolist(),
                      "loo_mse_standardised": e.loo_mse_.tolist() if hasattr(e, "loo_mse_") else None},
            "gp": {"present": twin.has_gp, "n_draws": twin.n_draws, "draw_seed": twin.draw_seed,
                   "variance_calibration": twin.gp_calibration,
                   "calibration_method": CALIBRATION_METHODS.get(twin.gp_calibration)},
            "training_ranges": {f.name: [float(lo), float(hi)]
                                for f, lo, hi in zip(INPUTS, twin.train_min, twin.train_max)},
            "provenance": {**twin.provenance, "software": _software()},
            "arrays": {"file": NPZ_NAME, "sha256": sha256_file(tmp / NPZ_NAME)},
        }
        (tmp / JSON_NAME).write_text(json.dumps(meta, indent=1, default=_json_default) + "\n")
        if out.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old.", dir=out.parent))
            os.replace(out, old / "m")
            os.replace(tmp, out)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(tmp, out)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return out


def _json_default(o: Any) -> Any:
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def load_model(path: str | Path | None = None) -> Twin:
    """Read a model directory (default: the shipped model) without pickle; every field checked.

    Every object, scalar and array read is type-checked (integers as integers, bool refused):
    a malformed, truncated or foreign file raises :class:`InputError` naming the field.
    """
    if path is None:
        if not (SHIPPED_MODEL / JSON_NAME).is_file():
            raise InputError("--model", None, "a model directory: no shipped model is available yet; train one with "
                             "'rail-safety twin train DATASET --out MODEL' and pass '--model MODEL'")
        path = SHIPPED_MODEL
    p = Path(path)
    where = str(p)
    if not (p / JSON_NAME).is_file():
        raise InputError("model", where, f"a model directory holding {JSON_NAME} and {NPZ_NAME} "
                         "(written by 'rail-safety twin train')")
    try:
        meta = json.loads((p / JSON_NAME).read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise InputError(f"{JSON_NAME}", where, f"valid JSON ({exc})") from None
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        raise InputError(f"{JSON_NAME}.format", _short(meta.get("format") if isinstance(meta, dict) else meta),
                         f"{FORMAT!r} (not a twin model file)")
    version = meta.get("version")
    if not _is_int(version) or version not in READABLE_VERSIONS:
        raise InputError(f"{JSON_NAME}.version", _short(version),
                         f"an integer, one of {list(READABLE_VERSIONS)} (this rail_safety reads model format versions "
                         f"{', '.join(map(str, READABLE_VERSIONS))}; retrain with 'rail-safety twin train')")
    load_warnings = []
    if version < FORMAT_VERSION:
        load_warnings.append(
            f"model {where} has format version {version}: its GP intervals and P(derailment) use the format-1 "
            "normal calibration (on held-out MB data its 50 % intervals covered 59.5 %: docs/twin.md 3); "
            f"retrain with 'rail-safety twin train' for the version-{FORMAT_VERSION} Student-t calibration")
    for key, feats in (("inputs", INPUTS), ("outputs", OUTPUTS)):
        want = [{"name": f.name, "unit": f.unit} for f in feats]
        if meta.get(key) != want:
            raise InputError(f"{JSON_NAME}.{key}", _short(meta.get(key)), f"the names and units {[f.name for f in feats]}")
    kernel = _field(meta, "kernel", dict)
    if _field(kernel, "type", str, "kernel.") != "rbf":
        raise InputError(f"{JSON_NAME}.kernel.type", _short(kernel["type"]), "'rbf'")
    conv = _field(kernel, "convention", str, "kernel.")
    if conv not in CONVENTIONS:
        raise InputError(f"{JSON_NAME}.kernel.convention", _short(conv), f"one of {list(CONVENTIONS)}")
    n = _field(meta, "n_train", int)
    if n < 1:
        raise InputError(f"{JSON_NAME}.n_train", n, "an integer >= 1 (the number of training samples)")
    lssvm_meta = _field(meta, "lssvm", dict)
    loo = _field(lssvm_meta, "loo_mse_standardised", list, "lssvm.", required=False)
    if loo is not None and (len(loo) != N_OUTPUTS or not all(_is_number(v) and math.isfinite(v) for v in loo)):
        raise InputError(f"{JSON_NAME}.lssvm.loo_mse_standardised", _short(loo),
                         f"null or a list of {N_OUTPUTS} finite numbers")
    gp_meta = _field(meta, "gp", dict)
    gp_present = _field(gp_meta, "present", bool, "gp.")
    nd = _field(gp_meta, "n_draws", int, "gp.", required=False)
    if nd is not None and not 64 <= nd <= MAX_DRAWS:       # gp.yaml n_draws' hard limits
        raise InputError(f"{JSON_NAME}.gp.n_draws", nd, f"an integer in [64, {MAX_DRAWS}]")
    draw_seed = _field(gp_meta, "draw_seed", int, "gp.", required=False, default=0)
    check_int(f"{JSON_NAME}.gp.draw_seed", draw_seed, 0, 2**32 - 1)
    # models written before the CV calibration: "none"
    cal = _field(gp_meta, "variance_calibration", str, "gp.", required=False, default="none")
    provenance = _field(meta, "provenance", dict, required=False, default={})
    ids = _field(provenance, "training_sample_ids", list, "provenance.", required=False)
    if ids is not None and not all(isinstance(s, str) for s in ids):
        raise InputError(f"{JSON_NAME}.provenance.training_sample_ids", _short(ids), "null or a list of strings")
    for key in ("spec_fingerprint", "git_commit"):     # read by 'twin evaluate'
        _field(provenance, key, str, "provenance.", required=False)
    arrays_meta = _field(meta, "arrays", dict)
    recorded = _field(arrays_meta, "sha256", str, "arrays.")
    npz = p / NPZ_NAME
    if not npz.is_file():
        raise InputError("model", where, f"a model directory holding {NPZ_NAME}")
    if sha256_file(npz) != recorded:
        raise InputError(f"{NPZ_NAME}", "checksum mismatch",
                         f"the SHA-256 recorded in {JSON_NAME} (the arrays were changed or belong to another model)")
    a = _read_npz(npz)
    shapes = {"X_train": (n, N_INPUTS), "Y_train": (n, N_OUTPUTS), "alpha": (n, N_OUTPUTS), "b": (N_OUTPUTS,),
              "x_mean": (N_INPUTS,), "x_scale": (N_INPUTS,), "x_categorical": (N_INPUTS,),
              "y_mean": (N_OUTPUTS,), "y_scale": (N_OUTPUTS,), "y_categorical": (N_OUTPUTS,),
              "gamma": (N_OUTPUTS,), "sig2": (N_OUTPUTS,)}
    for k, shape in shapes.items():
        _check_array(a, k, shape, f"n_train = {n}", flags=k.endswith("_categorical"))
    if np.any(a["x_scale"] <= 0) or np.any(a["y_scale"] <= 0) or np.any(a["gamma"] <= 0) or np.any(a["sig2"] <= 0):
        raise InputError(f"{NPZ_NAME}", "non-positive scale, gamma or sig2", "positive values")
    est = LSSVMRegressor(kernel_convention=conv)
    est.x_std_ = Standardiser(a["x_mean"], a["x_scale"], a["x_categorical"])
    est.y_std_ = Standardiser(a["y_mean"], a["y_scale"], a["y_categorical"])
    est.gamma_, est.sig2_, est.alpha_, est.b_ = a["gamma"], a["sig2"], a["alpha"], a["b"]
    est.X_fit_ = est.x_std_.transform(a["X_train"])
    est.n_outputs_, est.n_features_in_, est._y_1d = N_OUTPUTS, N_INPUTS, False
    if loo is not None:
        est.loo_mse_ = np.asarray(loo, dtype=float)
    gp_arrays = None
    if gp_present:
        shapes = {"gp_signal_var": (N_OUTPUTS,), "gp_length_scales": (N_OUTPUTS, N_INPUTS),
                  "gp_noise_var": (N_OUTPUTS,)}
        missing = [k for k in shapes if k not in a]
        if missing:
            raise InputError(f"{NPZ_NAME}:{missing[0]}", None, "present (the model says it has a GP)")
        allowed = CALIBRATIONS if version >= 2 else ("none", "cv")
        if cal not in allowed:
            raise InputError(f"{JSON_NAME}.gp.variance_calibration", cal,
                             f"one of {list(allowed)} (model format version {version})")
        needed = {"none": (), "cv": ("gp_std_scale", "gp_error_correlation"),
                  "cv-t": ("gp_t_scale", "gp_t_dof", "gp_error_correlation")}[cal]
        for k in needed:
            if k not in a:
                raise InputError(f"{NPZ_NAME}:{k}", None, f"present (the model says its GP calibration is {cal!r})")
            shapes[k] = (N_OUTPUTS, N_OUTPUTS) if k == "gp_error_correlation" else (N_OUTPUTS,)
        for k, shape in shapes.items():      # values (positive, a correlation ...) are checked by GPTwin.from_arrays
            _check_array(a, k, shape, "")
        gp_arrays = {k: a[k] for k in shapes}
    twin = Twin(est, a["X_train"], a["Y_train"], gp_arrays, provenance, n_draws=nd, draw_seed=draw_seed)
    twin.metadata = meta
    twin.load_warnings = load_warnings
    for w in load_warnings:
        warnings.warn(w, ModelVersionWarning, stacklevel=2)
    return twin


_KINDS = {dict: "an object", list: "a list", str: "a string", bool: "true or false", int: "an integer"}


def _is_int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _field(obj: dict, key: str, kind: type, prefix: str = "", required: bool = True, default: Any = None) -> Any:
    """``obj[key]`` of JSON type ``kind`` (int: an integer, bool refused), else InputError naming
    ``model.json.<prefix><key>``. An optional field may be missing or null (then ``default``)."""
    name = f"{JSON_NAME}.{prefix}{key}"
    v = obj.get(key)
    if v is None:
        if required:
            raise InputError(name, None, f"{_KINDS[kind]} (a required field{' is missing' if key not in obj else ''})")
        return default
    if not (_is_int(v) if kind is int else isinstance(v, kind)):
        raise InputError(name, _short(v), _KINDS[kind] + ("" if required else " or null"))
    return v


def _read_npz(npz: Path) -> dict[str, np.ndarray]:
    """All arrays of ``arrays.npz`` (no pickle); anything but a readable NPZ archive is an InputError."""
    try:
        z = np.load(npz, allow_pickle=False)
        if not isinstance(z, np.lib.npyio.NpzFile):
            raise InputError(f"{NPZ_NAME}", str(npz), "an NPZ archive of named arrays (np.savez), not a single array")
        with z:
            return {k: z[k] for k in z.files}
    except (ValueError, OSError, EOFError, zipfile.BadZipFile) as exc:
        if isinstance(exc, InputError):
            raise
        raise InputError(f"{NPZ_NAME}", str(npz), f"plain numeric arrays without pickled objects ({exc})") from None


def _check_array(a: dict[str, np.ndarray], k: str, shape: tuple[int, ...], note: str, flags: bool = False) -> None:
    """Array ``k`` present, of ``shape``, floating point and finite (``flags``: boolean)."""
    if k not in a:
        raise InputError(f"{NPZ_NAME}:{k}", None, "present (required array missing)")
    if a[k].shape != shape:
        raise InputError(f"{NPZ_NAME}:{k}", f"shape {a[k].shape}", f"shape {shape}" + (f" ({note})" if note else ""))
    if flags:
        if a[k].dtype != np.bool_:
            raise InputError(f"{NPZ_NAME}:{k}", f"dtype {a[k].dtype}", "dtype bool")
    elif a[k].dtype.kind != "f":
        raise InputError(f"{NPZ_NAME}:{k}", f"dtype {a[k].dtype}", "a floating-point dtype (float64)")
    elif not np.all(np.isfinite(a[k])):
        raise InputError(f"{NPZ_NAME}:{k}", "non-finite values", "finite numbers")


def _short(v: Any) -> Any:
    """``v`` itself if its repr is short, else the first 117 characters of its repr (for error messages)."""
    s = repr(v)
    return v if len(s) < 120 else s[:117] + "..."
