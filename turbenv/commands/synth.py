"""``turbenv synth``: fly a seeded scenario in JSBSim and write fdr.csv, truth.csv, aircraft.json, meta.json."""

from __future__ import annotations

import click


@click.command("synth")
@click.option("--scenario", required=True, help="cat-severe, dryden, von-karman, one-minus-cosine, cat-onset, "
              "mountain-wave or multi-level.")
@click.option("--seed", type=click.IntRange(min=0), required=True,
              help="Seed of the wind, the pilot inputs and the sensor noise.")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), required=True, help="Output directory.")
@click.option("--duration", type=click.FloatRange(min=0.0, min_open=True), default=None,
              help="Record length, s (default: the scenario's).")
@click.option("--aoa-rate", type=click.Choice(["4", "1"]), default="4", show_default=True, help="Vane rate, Hz.")
@click.option("--stick-fixed", is_flag=True, help="Hold the trim surfaces and throttle (no autopilot, no doublets).")
@click.option("--vane-bias", type=float, default=0.0, show_default=True, help="Angle-of-attack vane bias, deg.")
@click.option("--accel-bias", type=float, nargs=3, default=(0.0, 0.0, 0.0), help="Accelerometer biases x y z, g.")
@click.option("--no-noise", is_flag=True, help="No sensor noise.")
@click.option("--no-quantize", is_flag=True, help="No quantisation of the recorded values.")
@click.option("--rates", is_flag=True, help="Record body rates p, q, r (8 Hz).")
@click.option("--severity", type=click.Choice(["light", "moderate", "severe"]), default="moderate", show_default=True)
@click.option("--altitude", "altitude_ft", type=click.FloatRange(min=0.0, max=60000.0), default=33000.0,
              show_default=True, help="Trim altitude, ft.")
@click.option("--mach", type=click.FloatRange(min=0.1, max=0.99), default=0.78, show_default=True,
              help="Trim Mach number.")
@click.option("--heading", "heading_deg", type=float, default=90.0, show_default=True, help="Heading, deg true.")
@click.option("--model", default="737", show_default=True, help="JSBSim aircraft: 737, A320, B747, 787-8 or MD11.")
@click.option("--anti-alias", is_flag=True, help="Low-pass each channel before sampling it (ideal, zero phase).")
@click.option("--truth-rate", type=click.Choice(["40", "20"]), default="40", show_default=True, help="truth.csv, Hz.")
def synth(
    scenario: str,
    seed: int,
    out_dir: str,
    duration: float | None,
    aoa_rate: str,
    stick_fixed: bool,
    vane_bias: float,
    accel_bias: tuple[float, float, float],
    no_noise: bool,
    no_quantize: bool,
    rates: bool,
    severity: str,
    altitude_ft: float,
    mach: float,
    heading_deg: float,
    model: str,
    anti_alias: bool,
    truth_rate: str,
) -> None:
    """Simulate a synthetic FDR flight (the independent truth) and write it to OUT."""
    from tqdm import tqdm  # deferred: CLI start-up

    from turbenv.jsbsim.models import MODELS  # deferred: CLI start-up
    from turbenv.synth import SCENARIOS, fly, write_flight  # deferred: CLI start-up

    if scenario not in SCENARIOS:
        raise click.BadParameter(f"choose from {', '.join(SCENARIOS)}", param_hint="--scenario")
    if model not in MODELS:
        raise click.BadParameter(f"choose from {', '.join(MODELS)}", param_hint="--model")
    total = SCENARIOS[scenario].default_duration_s if duration is None else duration
    with tqdm(total=round(total), unit="s", desc=f"synth {model} {scenario}", leave=False) as bar:
        try:
            flight = fly(
                scenario,
                seed,
                duration_s=duration,
                aoa_rate_hz=float(aoa_rate),
                stick_fixed=stick_fixed,
                vane_bias_deg=vane_bias,
                accel_bias_g=tuple(accel_bias),
                noise=not no_noise,
                quantize=not no_quantize,
                rates=rates,
                severity=severity,
                altitude_ft=altitude_ft,
                mach=mach,
                heading_deg=heading_deg,
                model=model,
                anti_alias=anti_alias,
                progress=bar.update,
            )
        except RuntimeError as exc:  # JSBSim could not trim the model at that condition
            raise click.ClickException(str(exc)) from exc
    paths = write_flight(flight, out_dir, truth_rate_hz=float(truth_rate))
    peak = flight.meta["peak_nz_g"]["fdr"]
    click.echo(f"wrote {', '.join(str(p) for p in paths.values())} (peak nz {peak:.3f} g)")
