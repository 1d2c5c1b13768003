"""Checkpoints of a training run: which of them are complete, and the newest (``agents.train --resume``)."""

from __future__ import annotations

import pickle
import re
import zipfile
from pathlib import Path

CHECKPOINT_PREFIX = "rl_model"
"""File-name prefix of the checkpoints (``CheckpointCallback``'s ``name_prefix``)."""


def latest_checkpoint(out: Path) -> tuple[Path, int] | None:
    """The newest complete checkpoint under ``out``: ``checkpoints/rl_model_<N>_steps.zip`` and N, or None.

    Complete: the model file is a readable zip and its VecNormalize statistics exist (a run killed while
    writing a checkpoint leaves an incomplete one, which is skipped).
    """
    found = []
    for p in (out / "checkpoints").glob(f"{CHECKPOINT_PREFIX}_*_steps.zip"):
        m = re.fullmatch(rf"{CHECKPOINT_PREFIX}_(\d+)_steps\.zip", p.name)
        stats = p.with_name(f"{CHECKPOINT_PREFIX}_vecnormalize_{m.group(1)}_steps.pkl") if m else None
        if m and _complete(p, stats):
            found.append((int(m.group(1)), p))
    if not found:
        return None
    steps, path = max(found)
    return path, steps


def _complete(model: Path, stats: Path) -> bool:
    """Whether a checkpoint's model zip and VecNormalize pickle both read back."""
    try:
        with zipfile.ZipFile(model) as z:
            if z.testzip() is not None:
                return False
        with open(stats, "rb") as fh:
            pickle.load(fh)
    except (zipfile.BadZipFile, OSError, EOFError, pickle.UnpicklingError):
        return False
    return True
