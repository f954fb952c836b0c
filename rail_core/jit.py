"""Where numba caches compiled kernels: one directory per package and per source version.

numba (``cache=True``) invalidates a cached function only when its own source file
changes, not when a jitted function it calls from another file does; a stale cache then
runs old code. ``use_cache_for(package)`` points ``numba.config.CACHE_DIR`` at
``$NUMBA_CACHE_DIR`` (default ``~/.cache/rail_safety/numba``) / ``<package>-<hash of the
.py sources of every package with kernels>``. Call it at the top of every kernel module, before ``@njit``.
The key spans all of ``KERNEL_PACKAGES`` because kernels call across them (the MB trio's
step calls ``rail_ltd``'s coupler law and ``rail_mb.contact``'s tables): a change in any of
them recompiles every kernel once, never runs a stale one.
"""
from __future__ import annotations

import hashlib
import os
from functools import lru_cache
from importlib import util
from pathlib import Path

import numba


@lru_cache(maxsize=None)
def source_hash(package: str) -> str:
    """SHA-256 (16 hex digits) of every .py file of an installed package, in sorted order."""
    spec = util.find_spec(package)
    if spec is None or spec.submodule_search_locations is None:
        raise ValueError(f"{package!r} is not a package")
    h = hashlib.sha256()
    for root in spec.submodule_search_locations:
        for f in sorted(Path(root).rglob("*.py")):
            h.update(str(f.relative_to(root)).encode())
            h.update(f.read_bytes())
    return h.hexdigest()[:16]


def cache_base() -> Path:
    env = os.environ.get("NUMBA_CACHE_DIR")
    return Path(env) if env else Path.home() / ".cache" / "rail_safety" / "numba"


KEEP_VERSIONS = 3   # cache directories kept per package (newest first)
KERNEL_PACKAGES = ("rail_core", "rail_ltd", "rail_mb")   # packages whose kernels call each other


def use_cache_for(package: str) -> Path:
    """Set numba's cache directory for the kernels of ``package`` defined after this call.

    The key covers the package and every package of ``KERNEL_PACKAGES`` (kernels call and
    inline across them); older directories of the package beyond ``KEEP_VERSIONS`` are removed.
    """
    parts = dict.fromkeys((package, *KERNEL_PACKAGES))
    key = hashlib.sha256("".join(source_hash(p) for p in parts).encode()).hexdigest()[:16]
    path = cache_base() / f"{package}-{key}"
    numba.config.CACHE_DIR = str(path)
    _prune(package, path)
    return path


@lru_cache(maxsize=None)
def _prune(package: str, keep: Path) -> None:
    import shutil

    base = keep.parent
    if not base.is_dir():
        return
    old = sorted((d for d in base.glob(f"{package}-*") if d.is_dir() and d != keep),
                 key=lambda d: d.stat().st_mtime, reverse=True)
    for d in old[KEEP_VERSIONS - 1:]:
        shutil.rmtree(d, ignore_errors=True)
