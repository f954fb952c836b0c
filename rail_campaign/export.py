"""One Parquet file from a campaign directory: the committable form of a dataset (docs/twin.md 5).

A campaign directory holds one Parquet part per sample (docs/campaign.md 5; ~60 KB each,
mostly per-file overhead). :func:`export_dataset` writes all its rows, sorted by sample
index, with the campaign's fixed schema (rail_campaign.schema.SCHEMA) into one
zstd-compressed Parquet file, and stores the campaign's ``_campaign/meta.json`` (spec,
fingerprint, git commit, versions) and ``spec.yaml`` as Parquet key-value metadata, so the
file alone says what produced it. :func:`read_export` gives back the table and the meta;
``rail-safety twin train|evaluate`` read either form (rail_twin.dataset).

Written atomically (hidden temporary sibling, fsync, rename): an interrupted export leaves
the previous file or none.
"""
from __future__ import annotations

import json
import os
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from rail_core.errors import InputError

from .dataset import META_DIR, PART_SUFFIX, package_version, read_dataset, read_meta

META_KEY = b"rail_campaign.meta"          # JSON of _campaign/meta.json
SPEC_KEY = b"rail_campaign.spec_yaml"     # text of _campaign/spec.yaml
EXPORT_KEY = b"rail_campaign.export"      # JSON: format, version, source, rows, exported_utc
EXPORT_FORMAT, EXPORT_VERSION = "rail_campaign.export", 1


def export_dataset(campaign_dir: str | Path, out_file: str | Path) -> Path:
    """Compact the Parquet parts of ``campaign_dir`` into the single file ``out_file``; returns it.

    ``out_file`` must end in ``.parquet`` and must not be a sample part of the campaign
    directory itself (readers of the directory would take it for a sample).
    """
    d = Path(campaign_dir)
    meta = read_meta(d)
    out = Path(out_file)
    if out.suffix != PART_SUFFIX:
        raise InputError("--out", str(out), f"a file name ending in {PART_SUFFIX}")
    if out.exists() and not out.is_file():
        raise InputError("--out", str(out), "a file path (new, or an earlier export to replace)")
    if out.resolve().parent == d.resolve() and not out.name.startswith(("_", ".")):
        raise InputError("--out", str(out), "a path outside the campaign directory (a .parquet file there "
                         "would be read as a sample part)")
    table = read_dataset(d)
    spec_yaml = (d / META_DIR / "spec.yaml")
    info = {"format": EXPORT_FORMAT, "version": EXPORT_VERSION, "source": str(d.resolve()),
            "rows": table.num_rows, "exported_utc": datetime.now(timezone.utc).isoformat(timespec="seconds"),
            "exported_by": f"rail_safety {package_version()}"}
    kv = dict(table.schema.metadata or {})
    kv.update({META_KEY: json.dumps(meta, sort_keys=True).encode(), EXPORT_KEY: json.dumps(info).encode()})
    if spec_yaml.is_file():
        kv[SPEC_KEY] = spec_yaml.read_bytes()
    table = table.replace_schema_metadata(kv)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.{os.getpid()}.tmp")
    try:
        pq.write_table(table, tmp, compression="zstd")
        with open(tmp, "rb") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, out)
    finally:
        tmp.unlink(missing_ok=True)
    return out


def is_export(path: str | Path) -> bool:
    """True for a Parquet file written by :func:`export_dataset`."""
    p = Path(path)
    if not p.is_file():
        return False
    try:
        md = pq.read_schema(p).metadata or {}
    except (pa.ArrowInvalid, OSError):
        return False
    return META_KEY in md


def read_export(path: str | Path) -> tuple[pa.Table, dict[str, Any]]:
    """(table, campaign meta) of an exported file; the meta holds the export record under ``export``."""
    p = Path(path)
    if not p.is_file():
        raise InputError("DATASET", str(p), "an exported campaign file (rail_campaign.export)")
    try:
        table = pq.read_table(p)
    except (pa.ArrowInvalid, OSError) as exc:
        raise InputError("DATASET", str(p), f"a readable Parquet file ({exc})") from None
    md = table.schema.metadata or {}
    if META_KEY not in md:
        raise InputError("DATASET", str(p), "a campaign export (Parquet metadata key rail_campaign.meta missing)")
    meta = json.loads(md[META_KEY])
    info = json.loads(md.get(EXPORT_KEY, b"{}"))
    if info.get("format") != EXPORT_FORMAT or info.get("version") != EXPORT_VERSION:
        raise InputError("DATASET export", f"{info.get('format')} v{info.get('version')}",
                         f"{EXPORT_FORMAT} v{EXPORT_VERSION}")
    meta["export"] = info
    if SPEC_KEY in md:
        meta["spec_yaml"] = md[SPEC_KEY].decode()
    return table.replace_schema_metadata(None), meta


def read_campaign_any(path: str | Path) -> tuple[pa.Table, dict[str, Any]]:
    """(table sorted by index, meta) of a campaign directory or an exported file."""
    p = Path(path)
    if p.is_dir():
        return read_dataset(p), read_meta(p)
    return read_export(p)
