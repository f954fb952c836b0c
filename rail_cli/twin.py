"""``rail-safety twin train|evaluate``: train a twin on a campaign dataset, or evaluate one against MB.

    rail-safety twin train DATASET --out MODEL [--seed N] [--no-gp] [--gp-restarts N] [--train-fraction F]
                           [--gp-marginal student-t|normal-q90] [--gp-residuals auto|loo|kfold]
    rail-safety twin evaluate DATASET [--model MODEL] [--report DIR | --no-report] [--json]

DATASET: a campaign directory or a file of ``rail_campaign.export.export_dataset``. Both end
with one JSON line; that of ``evaluate`` holds exactly n, agreement, false_negative_rate,
false_positive_rate, r2_DF_EN and coverage_90 (every metric is in the report's metrics.json).
``evaluate`` without ``--model`` uses the shipped model, leaves out the model's own training
samples when the dataset is its training campaign (same spec fingerprint: the held-out rest of
a ``--train-fraction`` split) and warns when the dataset's git commit differs from that of the
model's training data (docs/twin.md 5).
"""
from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

from rail_core.errors import InputError, check_int

MIN_TRAIN = 10
SUMMARY_KEYS = ("n", "agreement", "false_negative_rate", "false_positive_rate", "r2_DF_EN", "coverage_90")


def add_arguments(p: argparse.ArgumentParser) -> None:
    sub = p.add_subparsers(dest="action", metavar="ACTION", required=True)
    t = sub.add_parser("train", help="train the LS-SVM (tuned per output) and the GP twin on a campaign dataset")
    t.add_argument("dataset", help="campaign directory (Parquet parts) or an exported campaign file (.parquet)")
    t.add_argument("--out", required=True, help="model directory to write (model.json + arrays.npz)")
    t.add_argument("--seed", type=int, default=0, help="seed of the tuning and GP restarts (default 0)")
    t.add_argument("--no-gp", action="store_true", help="train the LS-SVM only (no probabilistic twin)")
    t.add_argument("--gp-restarts", type=int, default=1,
                   help="seeded random L-BFGS-B starts per GP output beyond the two fixed ones (default 1)")
    t.add_argument("--gp-marginal", choices=("student-t", "normal-q90"), default=None,
                   help="predictive marginals fitted on the cross-validated residuals (default: gp.yaml cv_marginal, "
                        "student-t; normal-q90 is the model-format-1 calibration, for comparison)")
    t.add_argument("--gp-residuals", choices=("auto", "loo", "kfold"), default=None,
                   help="residuals the calibration is fitted on (default: gp.yaml cv_residuals, auto: closed-form "
                        "leave-one-out with enough samples per hyperparameter, else 5-fold refits)")
    t.add_argument("--train-fraction", type=float, default=1.0,
                   help="train on the first FRACTION of the samples by campaign index (default 1); "
                        "'twin evaluate' on the same dataset then uses the rest")
    e = sub.add_parser("evaluate", help="compare a twin with the MB results of a campaign dataset")
    e.add_argument("dataset", help="campaign directory (Parquet parts) or an exported campaign file (.parquet)")
    e.add_argument("--model", help="model directory (default: the shipped model)")
    e.add_argument("--report", help="directory for the figures and metrics.json (default DATASET/_report/twin)")
    e.add_argument("--no-report", action="store_true", help="write no figures")
    e.add_argument("--json", action="store_true",
                   help="print only the JSON line (the summary keys; every metric is in the report's metrics.json)")


def run(args: argparse.Namespace) -> int:
    return _train(args) if args.action == "train" else _evaluate(args)


def _data_digest(data) -> str:
    h = hashlib.sha256()
    h.update("\n".join(data.sample_ids).encode())
    h.update(data.X.tobytes())
    h.update(data.Y.tobytes())
    h.update("\n".join(data.censored_ids).encode())
    return h.hexdigest()[:16]


def _dataset_provenance(data, path: str, model_dir: str) -> dict:
    """What the model records about its training set: campaign spec, physics commit, counts. The dataset's
    path is relative to the model directory when they share a parent (a model and its data in one
    repository), so that a shipped model names no machine's directories; else absolute."""
    meta = data.meta or {}
    p, m = Path(path).resolve(), Path(model_dir).resolve()
    shared = os.path.commonpath([p, m])
    where = os.path.relpath(p, m) if Path(shared) != Path(p.anchor) else str(p)
    return {"dataset": where, "dataset_form": "directory" if p.is_dir() else "file",
            "dataset_digest": _data_digest(data), "campaign": meta.get("name"),
            "spec_fingerprint": meta.get("fingerprint"), "spec": meta.get("spec"),
            "git_commit": meta.get("git_commit"), "dataset_rail_safety_version": meta.get("rail_safety_version"),
            "dataset_created_utc": meta.get("created_utc")}


def _train(args: argparse.Namespace) -> int:
    from rail_twin.dataset import read_campaign
    from rail_twin.model_io import JSON_NAME, save_model
    from rail_twin.twin import Twin

    seed = check_int("--seed", args.seed, 0, 2**32 - 1)      # numpy's seed range, checked before any read
    out = Path(args.out)
    if out.exists() and not (out.is_dir() and (not any(out.iterdir()) or (out / JSON_NAME).is_file())):
        raise InputError("--out", str(out), "a new directory or an existing model directory")
    if args.gp_restarts < 0:
        raise InputError("--gp-restarts", args.gp_restarts, "an integer >= 0")
    if not (0.0 < args.train_fraction <= 1.0):
        raise InputError("--train-fraction", args.train_fraction, "a number in (0, 1]")
    full = read_campaign(args.dataset)
    data, cut = full.first_fraction(args.train_fraction) if args.train_fraction < 1.0 else (full, None)
    if len(data.X) < MIN_TRAIN:
        raise InputError("DATASET", f"{len(data.X)} usable rows", f">= {MIN_TRAIN} rows with valid LTD and MB results "
                         f"(skipped: {data.skipped or 'none'}; MB flange climb: {data.n_censored})")
    counts = data.summary()
    prov = _dataset_provenance(full, args.dataset, args.out)
    prov.update({"n_rows": full.n_rows, "train_fraction": args.train_fraction, "train_index_below": cut,
                 "n_train": len(data.X), "n_censored_excluded": data.n_censored,
                 "censored_share": counts["censored_share"], "n_skipped": full.skipped,
                 "censored_rule": "MB flange climb (mb_status 'diverged: ... contact tables ...'): MB derailed, "
                                  "no indexes; excluded from the regression, counted here",
                 "training_sample_ids": list(data.sample_ids) + list(data.censored_ids),
                 "trained_git_commit": _git_commit(), "command": "rail-safety twin train"})
    t0 = time.perf_counter()
    twin = Twin.train(data.X, data.Y, seed=seed, gp=not args.no_gp, gp_restarts=args.gp_restarts,
                      provenance=prov, gp_marginal=args.gp_marginal, gp_residuals=args.gp_residuals)
    fit_s = time.perf_counter() - t0
    save_model(twin, out)
    e = twin.lssvm
    loo_r2 = 1.0 - e.loo_mse_   # standardised outputs have unit variance
    share = counts["censored_share"]
    print(f"trained on {len(data.X)} samples in {fit_s:.1f} s{'' if args.no_gp else ' with the GP twin'}; model {out}")
    print(f"dataset {args.dataset}: {full.n_rows} rows; "
          + (f"first {args.train_fraction:g} (index < {cut}); " if cut is not None else "")
          + f"MB flange climb (censored, not in the regression): {data.n_censored}"
          + (f" ({100 * share:.1f} % of the classified samples)" if share is not None else "")
          + f"; skipped {full.skipped or 'none'}")
    if data.n_censored:
        print(f"warning: {data.n_censored} MB flange-climb samples have no indexes and are left out of the regression; "
              "the twin has not seen the most dangerous part of the input space there", file=sys.stderr)
    constant = [n for n, lo, hi in zip(_input_names(), twin.train_min, twin.train_max) if not hi > lo]
    if constant:
        print(f"warning: inputs constant over the training set (no information, flagged out of range elsewhere): "
              f"{', '.join(constant)}", file=sys.stderr)
    print("leave-one-out R2 per output: " + ", ".join(f"{n} {r:.2f}" for n, r in zip(_names(), loo_r2)))
    print(json.dumps({"n": len(data.X), "n_censored_excluded": data.n_censored, "model": str(out),
                      "fit_s": round(fit_s, 3), "gp": not args.no_gp,
                      "loo_r2_min": float(loo_r2.min()), "loo_r2_mean": float(loo_r2.mean()),
                      "spec_fingerprint": prov["spec_fingerprint"], "git_commit": prov["git_commit"]}))
    return 0


def _git_commit() -> str | None:
    import subprocess

    try:
        r = subprocess.run(["git", "rev-parse", "HEAD"], cwd=Path(__file__).resolve().parents[1],
                           capture_output=True, text=True, timeout=5)
        return r.stdout.strip() or None
    except Exception:  # noqa: BLE001 - not a git checkout
        return None


def _input_names():
    from rail_twin.features import INPUT_NAMES

    return INPUT_NAMES


def _names():
    from rail_twin.features import OUTPUT_NAMES

    return OUTPUT_NAMES


def provenance_warnings(model_prov: dict, data_meta: dict) -> list[str]:
    """Warnings when the dataset's physics (git commit) differs from the model's training data."""
    out = []
    m_commit, d_commit = model_prov.get("git_commit"), (data_meta or {}).get("git_commit")
    if m_commit and d_commit and m_commit != d_commit:
        out.append(f"the dataset was computed by git commit {d_commit[:12]}, the model was trained on data of "
                   f"commit {m_commit[:12]}: the MB/LTD physics may differ")
    elif not d_commit or not m_commit:
        out.append("the git commit of the dataset or of the model's training data is unknown: "
                   "cannot check that the physics match")
    return out


def _evaluate(args: argparse.Namespace) -> int:
    from rail_twin.dataset import read_campaign
    from rail_twin.evaluate import evaluate
    from rail_twin.model_io import load_model

    import warnings as _warnings

    from rail_twin.model_io import ModelVersionWarning

    with _warnings.catch_warnings():
        _warnings.simplefilter("ignore", ModelVersionWarning)    # reported below with the others
        twin = load_model(args.model)
    full = read_campaign(args.dataset)
    prov = twin.provenance
    data, n_train_excluded = full, 0
    train_ids = set(prov.get("training_sample_ids") or ())
    fp = prov.get("spec_fingerprint")
    same_campaign = fp is not None and fp == full.meta.get("fingerprint")
    if train_ids and same_campaign:
        data = full.without(train_ids)
        n_train_excluded = (len(full.X) + full.n_censored) - (len(data.X) + data.n_censored)
    if len(data.X) + data.n_censored == 0:
        why = (f"all {n_train_excluded} usable samples are the model's training samples" if n_train_excluded
               else f"skipped: {full.skipped}")
        raise InputError("DATASET", "0 samples to evaluate", f">= 1 row with valid LTD and MB results ({why})")
    warnings = list(twin.load_warnings) + provenance_warnings(prov, full.meta)
    for w in warnings:
        print(f"warning: {w}", file=sys.stderr)
    report = None
    if not args.no_report:
        ds = Path(args.dataset)
        report = Path(args.report) if args.report else (ds if ds.is_dir() else ds.parent) / "_report" / "twin"
        if report.exists() and not report.is_dir():
            raise InputError("--report", str(report), "a directory")
    tmp = None
    try:
        if report is not None:
            report.parent.mkdir(parents=True, exist_ok=True)
            tmp = Path(tempfile.mkdtemp(prefix=f".{report.name}.", dir=report.parent))
        m = evaluate(twin, data.X, data.Y, figures_dir=tmp, X_censored=data.X_censored)
        m["model"] = str(args.model) if args.model else "shipped"
        m["dataset"] = str(args.dataset)
        m["skipped"] = full.skipped
        m["n_training_samples_excluded"] = n_train_excluded
        m["dataset_git_commit"] = full.meta.get("git_commit")
        m["model_git_commit"] = prov.get("git_commit")
        m["dataset_fingerprint"] = full.meta.get("fingerprint")
        m["model_spec_fingerprint"] = prov.get("spec_fingerprint")
        m["warnings"] = warnings
        if tmp is not None:
            (tmp / "metrics.json").write_text(json.dumps(_finite(m), indent=1) + "\n")
            if report.exists():
                shutil.rmtree(report)
            tmp.replace(report)
            tmp = None
            m["report"] = str(report)
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
    if not args.json:
        c = m["comparison"]
        print(f"{m['n']} samples ({m['n_ok']} MB ok, {m['n_censored']} MB flange climb), "
              f"{n_train_excluded} training samples left out, skipped {sum(full.skipped.values())}, "
              f"{m['n_extrapolated']} outside the training ranges")
        print(f"EN 14363 labels, twin vs MB: agreement {100 * m['agreement']:.1f} %, "
              f"false negatives {c['fn']} (rate {_pct(m['false_negative_rate'])}), "
              f"false positives {c['fp']} (rate {_pct(m['false_positive_rate'])}), kappa {_num(c['kappa'])}; "
              f"flange climbs called derailed {m['censored_called_derailed']} of {m['n_censored']}")
        print("R2: DF_EN {}, DF_N {}, DF_Ph {}".format(
            _num(m["r2_DF_EN"]), _num(m["r2_ratios"]["DF_N"]), _num(m["r2_ratios"]["DF_Ph"])))
        if m["coverage_90"] is not None:
            cv = m["coverage"]
            print(f"GP interval coverage: 50 % -> {100 * cv['50']:.1f} %, 90 % -> {100 * cv['90']:.1f} %, "
                  f"95 % -> {100 * cv['95']:.1f} % (calibration {m['gp_calibration']})")
        for key, ev in (m.get("events") or {}).items():
            print(f"P({key}): {ev['n_events']} of {ev['n']} MB samples, mean prediction {ev['mean_p']:.4f}, "
                  f"Brier {ev['brier']:.4f} (independent outputs {ev['brier_independent']:.4f}; the training "
                  f"frequency {ev['training_frequency']:.3f} as forecast: {ev['brier_training_frequency']:.4f})")
        if report is not None:
            print(f"figures and metrics.json in {report}")
    print(json.dumps(_finite({k: m[k] for k in SUMMARY_KEYS})))     # the six keys; the rest: metrics.json
    return 0


def _num(x) -> str:
    return "n/a" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.3f}"


def _pct(x: float) -> str:
    return "n/a" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{100 * x:.1f} %"


def _finite(o):
    """JSON-safe: NaN -> null, recursively (strict JSON)."""
    if isinstance(o, float):
        return None if not math.isfinite(o) else o
    if isinstance(o, dict):
        return {str(k): _finite(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_finite(v) for v in o]
    return o
