"""The numba cache keyed on all compiled sources (turbenv.dynamics._jit)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

import turbenv
from turbenv.dynamics import _jit


def _package(tmp_path: Path) -> Path:
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "kernel.py").write_text("@njit_cached\ndef f(x):\n    return x\n")
    (pkg / "sub" / "caller.py").write_text("@maybe_njit\ndef g(x):\n    return f(x)\n")
    (pkg / "plain.py").write_text("def h():\n    return 1\n")
    return pkg


def test_digest_follows_every_compiled_source_and_nothing_else(tmp_path: Path) -> None:
    pkg = _package(tmp_path)
    first = _jit.source_digest(pkg)
    (pkg / "plain.py").write_text("def h():\n    return 2\n")  # compiles nothing: same cache
    assert _jit.source_digest(pkg) == first
    (pkg / "kernel.py").write_text("@njit_cached\ndef f(x):\n    return 2 * x\n")  # a callee of caller.py changed
    assert _jit.source_digest(pkg) != first


def test_a_new_digest_starts_a_fresh_cache_and_removes_the_old_one(tmp_path: Path) -> None:
    pkg = _package(tmp_path)
    old = Path(_jit.cache_dir(pkg))
    (old / "f-1.py311.nbi").write_bytes(b"stale")
    assert Path(_jit.cache_dir(pkg)) == old and (old / "f-1.py311.nbi").exists()  # same sources: kept
    (pkg / "kernel.py").write_text("@njit_cached\ndef f(x):\n    return 3 * x\n")
    new = Path(_jit.cache_dir(pkg))
    assert new != old and new.is_dir() and not old.exists()
    assert new.parent == pkg / "__pycache__" and new.name == f"numba-{_jit.source_digest(pkg)}"


@pytest.mark.skipif(not _jit.HAVE_NUMBA or _jit.CACHE_DIR is None, reason="numba disabled or no writable cache")
def test_turbenv_kernels_are_cached_under_the_digest() -> None:
    from turbenv.dynamics.eom import _rhs_compiled  # compiled and cached at first use

    package = Path(turbenv.__file__).resolve().parent
    assert Path(_jit.CACHE_DIR) == package / "__pycache__" / f"numba-{_jit.source_digest(package)}"
    assert _rhs_compiled.stats.cache_path.startswith(_jit.CACHE_DIR)
    assert os.environ.get("NUMBA_CACHE_DIR") is None
