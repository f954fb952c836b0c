"""Evaluation of a twin against MB results (Paper 3.2, Fig. 8; docs/twin.md 5).

Point twin (LS-SVM): R^2 per output and of DF_N, DF_Ph, DF_EN on the samples MB finished
(``ok``); the EN 14363 labels (DF_EN > 1) of the twin against those of MB with
rail_assess.compare (agreement, false-negative rate FN/(FN+TP), false-positive rate
FP/(FP+TN), Clopper-Pearson intervals) on the ok samples *and* the censored ones (MB
flange climb, rail_twin.dataset: MB label "derailed", DF_EN unknown, so no R^2
contribution). Probabilistic twin (GP): interval coverage and standardised residuals (ok
samples), Brier score and reliability of P(derailment) (ok + censored; rail_twin.calibration).
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from .calibration import brier_score, interval_coverage, plot_reliability, reliability_curve, standardised_residuals
from .features import N_INPUTS, OUTPUT_NAMES, RATIO_NAMES, ratios
from .twin import Twin


def _r2(y: np.ndarray, p: np.ndarray) -> float:
    ss = float(np.sum((y - y.mean()) ** 2)) if len(y) else 0.0
    return math.nan if len(y) < 2 or ss == 0.0 else 1.0 - float(np.sum((y - p) ** 2)) / ss


def evaluate(twin: Twin, X: np.ndarray, Y: np.ndarray, figures_dir: str | Path | None = None,
             X_censored: np.ndarray | None = None) -> dict[str, Any]:
    """Metrics of ``twin`` on inputs X (n, 16), MB targets Y (n, 20) and censored inputs; figures optional.

    ``n`` counts the classified samples (ok + censored); ``n_ok`` the regression samples.
    """
    from rail_assess.compare import compare_labels

    Xc = np.empty((0, N_INPUTS)) if X_censored is None else np.asarray(X_censored, float).reshape(-1, N_INPUTS)
    n_ok, n_c = len(X), len(Xc)
    if n_ok + n_c == 0:
        raise ValueError("evaluate needs at least one sample")
    pred = twin.predict(X) if n_ok else None
    pred_c = twin.predict(Xc) if n_c else None
    true_r = ratios(Y, X) if n_ok else np.empty((0, 3))
    twin_en = np.concatenate([pred.ratios[:, 2] if n_ok else [], pred_c.ratios[:, 2] if n_c else []])
    ref = np.concatenate([true_r[:, 2] > 1.0, np.ones(n_c, bool)])
    tested = twin_en > 1.0
    cmp = compare_labels(ref, tested, reference_name="EN 14363 on MB", tested_name="EN 14363 on the twin")
    out: dict[str, Any] = {
        "n": int(n_ok + n_c), "n_ok": int(n_ok), "n_censored": int(n_c),
        "agreement": cmp.agreement, "false_negative_rate": cmp.fnr, "false_positive_rate": cmp.fpr,
        "r2_DF_EN": _r2(true_r[:, 2], pred.ratios[:, 2]) if n_ok else math.nan,
        "coverage_90": None,
        "censored_called_derailed": int(np.sum(tested[n_ok:])),
        "comparison": cmp.to_dict(),
        "r2": {name: (_r2(Y[:, j], pred.indexes[:, j]) if n_ok else math.nan) for j, name in enumerate(OUTPUT_NAMES)},
        "r2_ratios": {name: (_r2(true_r[:, k], pred.ratios[:, k]) if n_ok else math.nan)
                      for k, name in enumerate(RATIO_NAMES)},
        "n_extrapolated": int((pred.extrapolated.sum() if n_ok else 0) + (pred_c.extrapolated.sum() if n_c else 0)),
    }
    dist = None
    if twin.has_gp:
        p_all = []
        if n_ok:
            dist = twin.predict_distribution(X)
            cov = interval_coverage(Y, dist.mean, dist.std)
            out["coverage_90"] = cov["overall"][0.9]
            out["coverage"] = {f"{int(100 * k)}": v for k, v in cov["overall"].items()}
            out["coverage_per_output_90"] = dict(zip(OUTPUT_NAMES, cov["per_output"][0.9]))
            out["standardised_residuals"] = standardised_residuals(Y, dist.mean, dist.std)
            p_all.append((dist.derail.p, dist.derail.p_independent))
        if n_c:
            dc = twin.predict_distribution(Xc)
            p_all.append((dc.derail.p, dc.derail.p_independent))
            out["p_derail_censored"] = dc.derail.p.tolist()
        p = np.concatenate([a for a, _ in p_all])
        p_ind = np.concatenate([b for _, b in p_all])
        out["brier"] = brier_score(p, ref)
        out["brier_independent"] = brier_score(p_ind, ref)
        out["reliability"] = reliability_curve(p, ref)
    if figures_dir is not None:
        out["figures"] = _figures(Path(figures_dir), cmp, true_r, pred, Y, dist, out,
                                  pred_c.ratios[:, 2] if n_c else np.empty(0))
    return out


def plot_df_en_scatter(mb_df_en: np.ndarray, twin_df_en: np.ndarray, path: str | Path,
                       twin_df_en_censored: np.ndarray | None = None, limit: float = 1.0) -> Path:
    """DF_EN of the twin against MB (Paper Fig. 8b) with the quadrants; censored samples on the right edge."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    x, y = np.asarray(mb_df_en, float), np.asarray(twin_df_en, float)
    yc = np.empty(0) if twin_df_en_censored is None else np.asarray(twin_df_en_censored, float)
    vals = np.concatenate([x, y, yc, [1.2 * limit]])
    top = 1.08 * float(vals.max())
    lo = min(0.0, float(vals.min()))
    fig = Figure(figsize=(5.2, 5.0), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    fn, fp = (x > limit) & (y <= limit), (x <= limit) & (y > limit)
    ok = ~(fn | fp)
    ax.scatter(x[ok], y[ok], s=12, c="tab:blue", label=f"agree ({int(ok.sum())})")
    ax.scatter(x[fn], y[fn], s=16, c="tab:red", marker="v", label=f"false negative ({int(fn.sum())})")
    ax.scatter(x[fp], y[fp], s=16, c="tab:orange", marker="^", label=f"false positive ({int(fp.sum())})")
    if yc.size:
        xc = np.full(yc.size, top - 0.02 * (top - lo))
        miss = yc <= limit
        ax.scatter(xc[~miss], yc[~miss], s=22, c="tab:purple", marker=">",
                   label=f"MB flange climb, twin derailed ({int((~miss).sum())})")
        ax.scatter(xc[miss], yc[miss], s=22, c="tab:red", marker=">",
                   label=f"MB flange climb, twin not derailed ({int(miss.sum())})")
    ax.plot([lo, top], [lo, top], "k-", lw=0.8)
    ax.axvline(limit, color="k", ls="--", lw=0.8)
    ax.axhline(limit, color="k", ls="--", lw=0.8)
    ax.set_xlim(lo, top)
    ax.set_ylim(lo, top)
    ax.set_aspect("equal")
    ax.set_xlabel("DF_EN from MB (flange climb: censored, at the right edge)")
    ax.set_ylabel("DF_EN from the twin (LS-SVM)")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", fontsize=7)
    p = Path(path)
    fig.savefig(p, dpi=110)
    return p


def _figures(d: Path, cmp, true_r, pred, Y, dist, metrics, twin_en_censored) -> list[str]:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from rail_assess.figures import plot_confusion

    d.mkdir(parents=True, exist_ok=True)
    names = [plot_confusion(cmp, d / "twin_confusion.png"),
             plot_df_en_scatter(true_r[:, 2], pred.ratios[:, 2] if pred is not None else np.empty(0),
                                d / "twin_df_en_scatter.png", twin_en_censored)]
    if pred is not None:
        fig = Figure(figsize=(14, 11))
        FigureCanvasAgg(fig)
        for j, name in enumerate(OUTPUT_NAMES):
            ax = fig.add_subplot(4, 5, j + 1)
            y, p = Y[:, j], pred.indexes[:, j]
            if dist is not None:
                ax.errorbar(y, dist.mean[:, j], yerr=1.645 * dist.std[:, j], fmt="none", ecolor="0.8", lw=0.6,
                            zorder=1)
            ax.scatter(y, p, s=5, zorder=2)
            lo, hi = float(min(y.min(), p.min())), float(max(y.max(), p.max()))
            ax.plot([lo, hi], [lo, hi], "k-", lw=0.6)
            r2 = metrics["r2"][name]
            ax.set_title(f"{name}  R2 {r2:.2f}" if math.isfinite(r2) else name, fontsize=8)
            ax.tick_params(labelsize=6)
        fig.supxlabel("MB")
        fig.supylabel("twin (dots LS-SVM, bars GP 90 %)")
        fig.tight_layout()
        fig.savefig(d / "twin_outputs_scatter.png", dpi=90)
        names.append(d / "twin_outputs_scatter.png")
    if "reliability" in metrics:
        names.append(plot_reliability(metrics["reliability"], d / "twin_reliability.png",
                                      title=f"Brier {metrics['brier']:.3f}, n = {metrics['n']}"))
    return [str(Path(n).name) for n in names]
