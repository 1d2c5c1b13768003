"""Optional numba compilation: one source, compiled when numba is present, plain numpy otherwise.

The compiled code is cached on disk, keyed on the sources of *all* of turbenv's compiled modules. Numba keys a
cached function on its own file only, so a function that calls (or inlines) one from another file would keep
the old callee compiled into it after that other file changed -- a silently stale, wrong kernel. Every compile
site goes through :func:`njit_cached`, which points numba's cache at ``turbenv/__pycache__/numba-<digest>``
(the digest of every turbenv source file that compiles anything): any edit of such a file starts a fresh cache
and removes the old one. Where that directory cannot be written, or the user has set ``NUMBA_CACHE_DIR``,
numba's own cache location is used.
"""

from __future__ import annotations

import hashlib
import os
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

F = TypeVar("F", bound=Callable)

try:  # numba is a core dependency, but the pure-numpy path stays usable and testable
    import numba

    HAVE_NUMBA = os.environ.get("TURBENV_DISABLE_NUMBA", "0") != "1"
except ImportError:  # pragma: no cover
    numba = None
    HAVE_NUMBA = False


def source_digest(package: Path) -> str:
    """Digest of every ``*.py`` file below ``package`` that compiles anything (mentions ``njit``)."""
    digest = hashlib.sha1()
    for path in sorted(package.rglob("*.py")):
        text = path.read_bytes()
        if b"njit" in text:
            digest.update(path.relative_to(package).as_posix().encode() + b"\0" + text)
    return digest.hexdigest()[:16]


def cache_dir(package: Path) -> str | None:
    """``package/__pycache__/numba-<source digest>`` (created, older ones removed), or None if not writable."""
    root = package / "__pycache__"
    target = root / f"numba-{source_digest(package)}"
    try:
        fresh = not target.is_dir()
        target.mkdir(parents=True, exist_ok=True)
    except OSError:
        return None
    if not os.access(target, os.W_OK):
        return None
    if fresh:
        for old in root.glob("numba-*"):
            if old != target:
                shutil.rmtree(old, ignore_errors=True)
    return str(target)


CACHE_DIR: str | None = (
    cache_dir(Path(__file__).resolve().parents[1]) if numba is not None and not os.environ.get("NUMBA_CACHE_DIR")
    else None
)


def njit_cached(func: F | None = None, *, always: bool = False, **options: Any) -> Any:
    """``numba.njit(cache=True, **options)``, cached under :data:`CACHE_DIR` (see the module docstring).

    Usable as ``@njit_cached`` or ``@njit_cached(inline="always")``. Without numba (or with
    ``TURBENV_DISABLE_NUMBA=1``) the function itself is returned, unless ``always`` (code that exists only in
    compiled form: it is then compiled whenever numba is installed).
    """

    def compile_(f: F) -> F:
        if numba is None or not (HAVE_NUMBA or always):
            return f
        previous = numba.config.CACHE_DIR
        if CACHE_DIR is not None:
            numba.config.CACHE_DIR = CACHE_DIR  # read when the dispatcher sets up its cache, i.e. right here
        try:
            return numba.njit(cache=True, **options)(f)
        finally:
            numba.config.CACHE_DIR = previous

    return compile_(func) if func is not None else compile_


def maybe_njit(func: F) -> F:
    """``numba.njit(cache=True)(func)`` if numba is available (and not disabled), else ``func``."""
    return njit_cached(func, fastmath=False)
