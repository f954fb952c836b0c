"""Twin training/evaluation data from a campaign dataset (rail_campaign's Parquet schema; docs/twin.md 5).

A dataset is a campaign directory (one Parquet part per sample, docs/campaign.md) or one
file written by ``rail_campaign.export.export_dataset``. The twin's 16 inputs and 20 MB
targets are read by column name::

    inputs   w20/w21/w22_{tare_t, payload_t, length_over_buffers_m, bogie_spacing_m},
             curve_radius_m, target_speed_kmh, lcf_front_kN, lcf_rear_kN
    targets  mb_yq_1R..mb_yq_4L, mb_dqq_1R..mb_dqq_4L, mb_sumy_1_kN..mb_sumy_4_kN

Each sample with ``valid`` LTD and all 16 inputs falls in one MB outcome
(:func:`mb_outcome` of ``mb_status``):

- ``ok``: ``mb_status`` "ok" or "ok (<end state>)" (stopped, end of window) with all
  20 targets finite: a regression sample (X, Y);
- ``censored``: the MB run stopped because a wheel left the contact tables (flange climb,
  "diverged: a wheel left the contact tables ..."): MB derailed, the indexes are not
  defined. DF_EN is right-censored at the derailment limit: its label is "derailed"
  (DF_EN > 1), its value is unknown. These samples cannot train the regression (no targets)
  but they are the most dangerous ones, so they are kept (X_censored) and counted: training
  reports their share, evaluation classifies them as MB-derailed (a twin that calls them
  safe scores a false negative);
- ``failed``: any other MB failure (an error, a non-finite value, the end of the track
  table): no physical result, excluded and counted;
- ``not run``: MB skipped or missing.
"""
from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np

from rail_core.errors import InputError

from .features import INPUT_NAMES, OUTPUT_NAMES, TRIO, WHEELS

_INPUT_FIELDS = ("tare_t", "payload_t", "length_over_buffers_m", "bogie_spacing_m")
OK, CENSORED, FAILED, NOT_RUN = "ok", "censored", "failed", "not run"
FLANGE_CLIMB_MARK = "contact tables"   # rail_mb.trio.simulate: "a wheel left the contact tables (flange climb ...)"


def input_columns() -> tuple[str, ...]:
    """Campaign column of every twin input, in features.INPUT_NAMES order."""
    cols = [f"w{v}_{f}" for v in TRIO for f in _INPUT_FIELDS]
    cols += ["curve_radius_m", "target_speed_kmh", "lcf_front_kN", "lcf_rear_kN"]
    assert len(cols) == len(INPUT_NAMES)
    return tuple(cols)


def target_columns(prefix: str = "mb") -> tuple[str, ...]:
    """Campaign column of every twin output (``mb_`` targets or ``twin_`` predictions)."""
    cols = [f"{prefix}_yq_{w[1:]}" for w in WHEELS] + [f"{prefix}_dqq_{w[1:]}" for w in WHEELS]
    cols += [f"{prefix}_sumy_{i}_kN" for i in range(1, 5)]
    assert len(cols) == len(OUTPUT_NAMES)
    return tuple(cols)


def mb_outcome(status: str | None) -> str:
    """``ok``, ``censored`` (flange climb: MB derailed), ``failed`` or ``not run`` from ``mb_status``."""
    if status is None:
        return NOT_RUN
    s = str(status).strip()
    if s == "ok" or s.startswith("ok ("):
        return OK
    if s.startswith("diverged") and FLANGE_CLIMB_MARK in s:
        return CENSORED
    if s.startswith("skipped") or s == "":
        return NOT_RUN
    return FAILED


@dataclasses.dataclass(frozen=True)
class TwinData:
    """Regression samples X (n, 16), Y (n, 20); censored samples (MB derailed, no targets); counts.

    ``index`` / ``censored_index`` are the campaign sample indexes; ``meta`` the campaign's
    meta.json (spec, fingerprint, git commit) when the dataset has one, else {}.
    """

    X: np.ndarray
    Y: np.ndarray
    sample_ids: tuple[str, ...]
    index: np.ndarray
    X_censored: np.ndarray
    censored_ids: tuple[str, ...]
    censored_index: np.ndarray
    skipped: dict[str, int]
    source: str
    n_rows: int
    meta: dict[str, Any] = dataclasses.field(default_factory=dict)

    @property
    def n_censored(self) -> int:
        return len(self.censored_ids)

    def select(self, keep_ok: np.ndarray, keep_censored: np.ndarray) -> "TwinData":
        """The subset given by boolean masks over the ok and the censored samples."""
        ko, kc = np.asarray(keep_ok, bool), np.asarray(keep_censored, bool)
        return dataclasses.replace(
            self, X=self.X[ko], Y=self.Y[ko], index=self.index[ko],
            sample_ids=tuple(s for s, k in zip(self.sample_ids, ko) if k),
            X_censored=self.X_censored[kc], censored_index=self.censored_index[kc],
            censored_ids=tuple(s for s, k in zip(self.censored_ids, kc) if k))

    def first_fraction(self, fraction: float) -> tuple["TwinData", int]:
        """Samples whose campaign index is below the cut of the first ``fraction`` of the rows, and the cut."""
        if not (0.0 < fraction <= 1.0):
            raise InputError("--train-fraction", fraction, "a number in (0, 1]")
        every = np.sort(np.concatenate([self.index, self.censored_index]))
        if every.size == 0:
            return self, 0
        k = max(1, int(round(fraction * every.size)))
        cut = int(every[k - 1]) + 1
        return self.select(self.index < cut, self.censored_index < cut), cut

    def without(self, ids: set[str]) -> "TwinData":
        """The samples whose id is not in ``ids`` (e.g. a model's training samples)."""
        return self.select(np.array([s not in ids for s in self.sample_ids], bool),
                           np.array([s not in ids for s in self.censored_ids], bool))

    def summary(self) -> dict[str, Any]:
        """Counts for the record: rows, regression samples, censored, skipped by reason."""
        n_cls = len(self.X) + self.n_censored
        return {"rows": self.n_rows, "ok": len(self.X), "censored_flange_climb": self.n_censored,
                "censored_share": (self.n_censored / n_cls) if n_cls else None, "skipped": dict(self.skipped)}


def _read_table(p: Path):
    """(table, meta) of a campaign directory or an exported file; a plain Parquet file has meta {}."""
    import pyarrow.dataset as ds

    if not p.exists():
        raise InputError("DATASET", str(p), "an existing campaign directory or exported campaign file (.parquet)")
    if p.is_dir():
        try:
            table = ds.dataset(str(p), format="parquet").to_table()
        except Exception as exc:  # pyarrow raises several types for unreadable files
            raise InputError("DATASET", str(p), f"a readable Parquet campaign dataset ({type(exc).__name__}: {exc})") \
                from None
        meta_path = p / "_campaign" / "meta.json"
        meta: dict[str, Any] = {}
        if meta_path.is_file():
            import json

            meta = json.loads(meta_path.read_text(encoding="utf-8"))
        return table, meta
    from rail_campaign.export import is_export, read_export

    if is_export(p):
        return read_export(p)
    import pyarrow.parquet as pq

    try:
        return pq.read_table(p), {}
    except Exception as exc:  # noqa: BLE001
        raise InputError("DATASET", str(p), f"a readable Parquet campaign dataset ({type(exc).__name__}: {exc})") \
            from None


def read_campaign(path: str | Path) -> TwinData:
    """Read the twin's samples of a campaign directory or exported file (see module docstring)."""
    p = Path(path)
    table, meta = _read_table(p)
    if table.num_rows == 0:
        raise InputError("DATASET", str(p), "a campaign dataset with at least one sample")
    names = set(table.column_names)
    need = list(input_columns()) + list(target_columns()) + ["sample_id"]
    missing = [c for c in need if c not in names]
    if missing:
        raise InputError(f"DATASET column {missing[0]}", None,
                         f"the campaign schema's columns (twin inputs and MB targets; {len(missing)} missing)")
    if "index" in names:
        table = table.sort_by("index")

    def col(name: str) -> np.ndarray:
        return np.asarray(table[name].to_numpy(zero_copy_only=False), dtype=float)

    n = table.num_rows
    index = col("index").astype(np.int64) if "index" in names else np.arange(n)
    keep = np.ones(n, dtype=bool)
    skipped: dict[str, int] = {}

    def drop(mask: np.ndarray, why: str) -> None:
        k = int(np.sum(keep & mask))
        if k:
            skipped[why] = skipped.get(why, 0) + k
        keep[mask] = False

    if "valid" in names:
        valid = np.array([bool(v) for v in table["valid"].to_pylist()])
        drop(~valid, "not valid (LTD or positioning)")
    X = np.stack([col(c) for c in input_columns()], axis=1)
    drop(~np.all(np.isfinite(X), axis=1), "missing input")
    status = table["mb_status"].to_pylist() if "mb_status" in names else ["ok"] * n
    outcome = np.array([mb_outcome(s) for s in status])
    drop(outcome == NOT_RUN, "MB not run")
    drop(outcome == FAILED, "MB failed (error, non-finite value or end of track table)")
    censored = keep & (outcome == CENSORED)
    keep &= outcome == OK
    Y = np.stack([col(c) for c in target_columns()], axis=1)
    drop(~np.all(np.isfinite(Y), axis=1), "missing MB target")
    ids = table["sample_id"].to_pylist()
    return TwinData(X=X[keep], Y=Y[keep], sample_ids=tuple(str(s) for s, k in zip(ids, keep) if k),
                    index=index[keep], X_censored=X[censored],
                    censored_ids=tuple(str(s) for s, k in zip(ids, censored) if k), censored_index=index[censored],
                    skipped=skipped, source=str(p), n_rows=n, meta=dict(meta))
