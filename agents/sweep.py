"""PPO and SAC over training seeds (Ray Tune), compared with the classical baselines on the large held-out set.

``python -m agents.sweep`` regenerates the headline table of docs/agents.md in three stages, each skipping what
is already there, so a stopped sweep resumes where it stopped:

1. ``winds``: the held-out set of :mod:`agents.heldout_set` (44 JSBSim flights and their wind estimates);
2. ``train``: a Ray Tune grid over algorithm x seed; each trial runs ``python -m agents.train`` with the
   algorithm's :data:`RECIPES` into ``RUNS/<algo>_s<seed>`` (one CPU per trial; ``--address`` runs the trials on
   a Ray cluster whose nodes share the repository folder);
3. ``evaluate``: every baseline and every trained seed's ``best.zip`` flown on every held-out wind
   (:func:`agents.evaluate.evaluate`), then the table of mean peak |Δn_z| and reductions with 95 % intervals
   of a paired bootstrap over winds and seeds (:mod:`agents.stats`), written to ``OUT``.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # python agents/sweep.py: the clone's root

import click
import pandas as pd

from agents.evaluate import CLASSICAL, evaluate
from agents.heldout_set import HELDOUT_SET, class_of
from agents.heldout_set import main as make_winds
from agents.stats import bootstrap_means, mean_ci
from turbenv.outputs import atomic_write, write_csv
from turbenv.validation import markdown_table

ROOT = Path(__file__).resolve().parents[1]

_AGENT = ("--train-winds", "recorded", "--reward-weight", "nz=0", "--reward-weight", "altitude=0",
          "--reward-weight", "pitch=0", "--reward-weight", "roll=0", "--reward-weight", "control=0",
          "--reward-weight", "control_rate=0", "--residual", "lqr-preview", "--residual-scale", "0.2",
          "--preview-s", "2", "--preview-points", "8", "--peak-weight", "60", "--band-weight", "0.3",
          "--controls", "elevator,throttle", "--residual-channels", "elevator", "--base-difference")
"""The agent both algorithms train: a bounded correction of the preview LQR's elevator with autothrottle, a
2-s wind preview, rewarded on the peak load and the altitude band (the shipped policy's, docs/agents.md)."""

RECIPES: dict[str, tuple[int, tuple[str, ...]]] = {
    "ppo": (2_304_000, ("--n-envs", "64", "--vec", "native", "--n-steps", "1200", "--batch-size", "3840",
                        "--eval-every", "230400", "--checkpoint-every", "230400", *_AGENT,
                        "--hp", "use_sde=true", "--hp", "sde_sample_freq=-1",
                        "--hp", 'policy_kwargs={"net_arch":{"pi":[],"vf":[64,64]},"log_std_init":-3.5}',
                        "--hp", "gamma=1.0", "--hp", "gae_lambda=1.0")),
    "sac": (400_000, ("--n-envs", "16", "--vec", "native", "--eval-every", "100000", "--checkpoint-every", "100000",
                      *_AGENT, "--hp", "gradient_steps=4", "--hp", "learning_starts=10000")),
}
"""Per algorithm: (training steps, the other ``agents.train`` options). PPO's are the shipped policy's; SAC
trains the same agent with its defaults (``agents/hyperparameters.py``), one gradient step per 4 env steps."""

BASELINES = ("stick", *CLASSICAL)
CI_LEVEL = 0.95


def run_dir(runs: Path, algo: str, seed: int) -> Path:
    return runs / f"{algo}_s{seed}"


def train_command(algo: str, seed: int, out: Path, steps: int | None = None) -> list[str]:
    """The ``python -m agents.train`` command of one trial (``--resume`` when it has checkpoints)."""
    default_steps, options = RECIPES[algo]
    total = steps or default_steps
    every = ("--eval-every", "--checkpoint-every")  # a short run still validates and checkpoints at its end
    options = tuple(str(min(int(v), total)) if i and options[i - 1] in every else v for i, v in enumerate(options))
    command = [sys.executable, "-m", "agents.train", "--algo", algo, "--steps", str(total),
               "--seed", str(seed), "--out", str(out), *options]
    if any((out / "checkpoints").glob("*.zip")):
        command.append("--resume")
    return command


def train_trial(config: dict[str, Any]) -> dict[str, Any]:
    """A Ray Tune trial: train ``config["algo"]`` with ``config["seed"]`` into ``config["runs"]`` unless its final
    model exists (``config["steps"]``: training steps by algorithm, where not the recipe's)."""
    algo, seed = config["algo"], int(config["seed"])
    out = run_dir(Path(config["runs"]), algo, seed)
    if not (out / "final.zip").exists():
        env = {**os.environ, "NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "PYTHONPATH": str(ROOT)}
        command = train_command(algo, seed, out, config.get("steps", {}).get(algo))
        done = subprocess.run(command, cwd=ROOT, env=env, capture_output=True, text=True)
        if done.returncode != 0:
            raise RuntimeError(f"{out.name}: agents.train failed: {done.stderr.strip()[-600:]}")
    run = json.loads((out / "run.json").read_text())
    best = json.loads((out / "best.json").read_text()) if (out / "best.json").exists() else {}
    return {"wall_s": run.get("wall_s_total"), "steps": run.get("steps"), "best_step": best.get("steps"),
            "validation_return": best.get("validation_return")}


def train_all(algos: Sequence[str], seeds: Sequence[int], runs: Path, models: Path, address: str | None,
              concurrent: int, steps: dict[str, int]) -> pd.DataFrame:
    """Every (algo, seed) trial on Ray Tune, each run's best model published to ``models``; the trials' results."""
    import ray  # deferred: Ray is the optional `ray` extra, needed for this stage only
    from ray import tune  # deferred: as above

    ray.init(address=address, include_dashboard=False, ignore_reinit_error=True,
             runtime_env={"env_vars": {"PYTHONPATH": str(ROOT), "RAY_CHDIR_TO_TRIAL_DIR": "0"}})
    space = {"algo": tune.grid_search(list(algos)), "seed": tune.grid_search(list(seeds)),
             "runs": str(runs.resolve()), "steps": dict(steps)}
    tuner = tune.Tuner(tune.with_resources(train_trial, {"cpu": 1}), param_space=space,
                       tune_config=tune.TuneConfig(max_concurrent_trials=concurrent),
                       run_config=tune.RunConfig(name="sweep", storage_path=str((runs / "tune").resolve()),
                                                 verbose=1))
    results = tuner.fit()
    errors = [str(r.error).splitlines()[-1] for r in results if r.error]
    if errors:
        raise click.ClickException(f"{len(errors)} trial(s) failed; first: {errors[0]}")
    for algo in algos:
        for seed in seeds:
            publish(run_dir(runs, algo, seed), run_dir(models, algo, seed))
    keep = ("steps", "wall_s", "best_step", "validation_return")
    return pd.DataFrame([{"algo": r.config["algo"], "seed": r.config["seed"],
                          **{k: r.metrics.get(k) for k in keep}} for r in results])


PUBLISHED = ("best.zip", "best_vecnormalize.pkl", "best.json", "run.json")
"""The files of a run folder that make a shipped model (agents.evaluate loads them)."""


def publish(run: Path, model: Path) -> None:
    """Copy a trained run's best model, its statistics and settings to ``model`` (the folder evaluated)."""
    model.mkdir(parents=True, exist_ok=True)
    for name in PUBLISHED:
        data = (run / name).read_bytes()
        atomic_write(model / name, lambda p, data=data: p.write_bytes(data))


def headline(table: pd.DataFrame, learned: dict[str, list[str]], n_boot: int = 10_000) -> pd.DataFrame:
    """The sweep's table: per policy (a baseline, or an algorithm over its seeds), mean peak |Δn_z| and the
    per-wind reductions against stick-fixed and the best classical baseline, each with its 95 % interval."""
    peak = table.pivot(index="wind", columns="policy", values="peak_dnz_g")
    band = table.pivot(index="wind", columns="policy", values="peak_alt_dev_ft") <= 150.0
    baselines = [b for b in BASELINES if b in peak]
    best = min((b for b in CLASSICAL if b in peak), key=lambda b: peak[b].mean())
    groups = {b: [b] for b in baselines} | learned
    rows = []
    for reference in ("stick", best):
        reduction = {g: (1.0 - peak[labels].to_numpy() / peak[[reference]].to_numpy()).T
                     for g, labels in groups.items()}
        reps = bootstrap_means(reduction, n_boot, seed=1)
        for g in groups:
            rows.append((g, f"vs {reference}", *mean_ci(reduction[g], reps[g], CI_LEVEL)))
    values = {g: peak[labels].to_numpy().T for g, labels in groups.items()}
    reps = bootstrap_means(values, n_boot, seed=2)
    for g in groups:
        rows.append((g, "peak", *mean_ci(values[g], reps[g], CI_LEVEL)))
    long = pd.DataFrame(rows, columns=["policy", "measure", "mean", "low", "high"])
    out = long.pivot(index="policy", columns="measure", values=["mean", "low", "high"]).reindex(list(groups))
    summary = pd.DataFrame({"policy": list(groups), "seeds": [len(groups[g]) for g in groups]})
    for measure, name in (("peak", "peak_dnz_g"), ("vs stick", "reduction_vs_stick"),
                          (f"vs {best}", "reduction_vs_best_classical")):
        for stat in ("mean", "low", "high"):
            summary[f"{name}_{stat}"] = out[(stat, measure)].to_numpy()
    summary["within_150ft"] = [float(band[groups[g]].sum(axis=0).mean()) for g in groups]
    summary["winds"] = len(peak)
    summary["best_classical"] = best
    return summary


def by_class(table: pd.DataFrame, learned: dict[str, list[str]], best: str) -> pd.DataFrame:
    """Mean per-wind reduction against the best classical baseline, per scenario class of the held-out set."""
    peak = table.pivot(index="wind", columns="policy", values="peak_dnz_g")
    classes = peak.index.map(class_of)
    out = {g: (1.0 - peak[labels].div(peak[best], axis=0)).mean(axis=1) for g, labels in learned.items()}
    frame = pd.DataFrame(out).groupby(classes).mean()
    frame.insert(0, "winds", pd.Series(classes).value_counts().reindex(frame.index).to_numpy())
    return frame.reset_index(names="class")


def _fmt(summary: pd.DataFrame) -> pd.DataFrame:
    def ci(name: str, scale: float, digits: int) -> list[str]:
        return [f"{m * scale:.{digits}f} [{lo * scale:.{digits}f}, {hi * scale:.{digits}f}]"
                for m, lo, hi in summary[[f"{name}_mean", f"{name}_low", f"{name}_high"]].to_numpy()]

    return pd.DataFrame({"policy": summary.policy, "seeds": summary.seeds,
                         "peak |Δn_z|, g": ci("peak_dnz_g", 1.0, 3),
                         "vs stick, %": ci("reduction_vs_stick", 100.0, 1),
                         f"vs {summary.best_classical.iloc[0]}, %": ci("reduction_vs_best_classical", 100.0, 1),
                         "winds within ±150 ft": [f"{v:.1f} of {n}" for v, n in zip(summary.within_150ft,
                                                                                    summary.winds, strict=True)]})


def _percent(frame: pd.DataFrame, columns: Sequence[str]) -> pd.DataFrame:
    out = frame.copy()
    for c in columns:
        out[c] = [f"{100.0 * v:+.1f}" for v in out[c]]
    return out


def evaluate_all(algos: Sequence[str], seeds: Sequence[int], models_dir: Path, winds: Path, out: Path) -> pd.DataFrame:
    """Fly the baselines and every trained seed on the held-out winds; write the tables; the headline."""
    models = {a: [run_dir(models_dir, a, s) / "best.zip" for s in seeds] for a in algos}
    missing = [str(m) for ms in models.values() for m in ms if not m.exists()]
    if missing:
        raise click.ClickException(f"not trained yet: {', '.join(missing)} (run the train stage)")
    table, _ = evaluate([*BASELINES, *(str(m) for ms in models.values() for m in ms)], winds, progress=True)
    learned = {a.upper(): [f"{m.parent.name}/best" for m in ms] for a, ms in models.items()}
    summary = headline(table, learned)
    best = summary.best_classical.iloc[0]
    classes = by_class(table, learned, best)
    peak = table.pivot(index="wind", columns="policy", values="peak_dnz_g")
    per_seed = pd.DataFrame({"model": [m for ms in learned.values() for m in ms]})
    per_seed["reduction_vs_best_classical"] = [(1.0 - peak[m] / peak[best]).mean() for m in per_seed.model]
    per_seed["peak_dnz_g"] = [peak[m].mean() for m in per_seed.model]
    write_csv(table, out / "results.csv")
    write_csv(summary, out / "summary.csv")
    text = (f"## Held-out set: {summary.winds.iloc[0]} winds, {len(seeds)} seeds per algorithm\n\n"
            + markdown_table(_fmt(summary)) + "\n\nMean and 95 % interval (paired bootstrap over winds and seeds)."
            + f"\n\n## Reduction vs {best} by scenario class, % (mean over seeds)\n\n"
            + markdown_table(_percent(classes, list(learned)))
            + "\n\n## Per trained seed (means over the winds)\n\n"
            + markdown_table(_percent(per_seed, ["reduction_vs_best_classical"])) + "\n")
    atomic_write(out / "results.md", lambda p: p.write_text(text))
    return summary


def _ints(text: str) -> list[int]:
    return [int(v) for v in text.split(",") if v.strip()]


@click.command()
@click.option("--stage", type=click.Choice(["all", "winds", "train", "evaluate"]), default="all", show_default=True)
@click.option("--algos", default="ppo,sac", show_default=True, help=f"Comma-separated among {', '.join(RECIPES)}.")
@click.option("--seeds", default="0,1,2", show_default=True, help="Comma-separated training seeds.")
@click.option("--winds", type=click.Path(file_okay=False, path_type=Path), default=ROOT / "agents/winds/sweep",
              show_default="agents/winds/sweep")
@click.option("--runs", type=click.Path(file_okay=False, path_type=Path), default=ROOT / "runs/sweep",
              show_default="runs/sweep", help="Run folders (agents.train --out) of the trials.")
@click.option("--models", type=click.Path(file_okay=False, path_type=Path), default=ROOT / "agents/models/sweep",
              show_default="agents/models/sweep", help="Where each trial's best model is published and evaluated from.")
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), default=ROOT / "agents/results/sweep",
              show_default="agents/results/sweep")
@click.option("--address", default=None, help="Ray cluster address (default: a local Ray).")
@click.option("--concurrent", type=click.IntRange(min=1), default=2, show_default=True, help="Trials at a time.")
@click.option("--steps", "steps_items", multiple=True, metavar="ALGO=N", help="Training steps of ALGO (a short run).")
def main(stage: str, algos: str, seeds: str, winds: Path, runs: Path, models: Path, out: Path, address: str | None,
         concurrent: int, steps_items: tuple[str, ...]) -> None:
    """Train PPO and SAC over seeds and compare them with the baselines on the held-out set (module docstring)."""
    names = [a.strip() for a in algos.split(",") if a.strip()]
    if not names or any(a not in RECIPES for a in names):
        raise click.BadParameter(f"choose among {', '.join(RECIPES)}", param_hint="--algos")
    steps = {}
    for item in steps_items:
        algo, _, n = item.partition("=")
        if algo not in RECIPES or not n.isdigit():
            raise click.BadParameter(f"{item!r} is not ALGO=N", param_hint="--steps")
        steps[algo] = int(n)
    if stage in ("all", "winds") and len(list(winds.glob("*.csv"))) < len(HELDOUT_SET):
        make_winds.main(["--out", str(winds)], standalone_mode=False)
    if stage in ("all", "train"):
        click.echo(train_all(names, _ints(seeds), runs, models, address, concurrent, steps).to_string(index=False))
    if stage in ("all", "evaluate"):
        summary = evaluate_all(names, _ints(seeds), models, winds, out)
        click.echo(_fmt(summary).to_string(index=False))
        click.echo(f"wrote {out / 'results.md'}")


if __name__ == "__main__":
    main()
