"""The numba cache key: a kernel never runs compiled code of an older version of a kernel it calls."""
from __future__ import annotations

import numba

from rail_core import jit


def test_cache_dir_changes_with_any_kernel_package(monkeypatch, tmp_path):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    old_dir = numba.config.CACHE_DIR
    try:
        base = jit.use_cache_for("rail_mb")
        assert base.parent == tmp_path and base.name.startswith("rail_mb-")
        orig = jit.source_hash
        for changed in jit.KERNEL_PACKAGES:      # the trio kernel calls rail_ltd's coupler law, rail_mb.contact, rail_core
            monkeypatch.setattr(jit, "source_hash", lambda p, c=changed: orig(p) + ("x" if p == c else ""))
            assert jit.use_cache_for("rail_mb") != base, f"a change in {changed} must recompile rail_mb kernels"
        monkeypatch.setattr(jit, "source_hash", orig)
        assert jit.use_cache_for("rail_mb") == base      # same sources, same cache
    finally:
        numba.config.CACHE_DIR = old_dir
