"""The plunge env's configuration: a few dataclasses, and the ``gymnasium.make`` keywords that map onto them.

:class:`EnvConfig` gathers the sections a user changes: the plant (:class:`PlantSpec`), the wind scenario
(:class:`WindScenario`), its randomisation (:class:`~turbenv.envs.scenario.Randomisation`), the control
channels (:class:`Controls`), the wind preview of the observation (:class:`Preview`), the reward weights
(:class:`~turbenv.envs.reward.RewardWeights`) and the termination limits (:class:`~turbenv.envs.reward.Limits`).
Every keyword of ``gymnasium.make("turbenv/TurbulencePlunge-v0", ...)`` is a field of one section
(:data:`KEYWORDS` says which); :meth:`EnvConfig.from_kwargs` sorts them.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from turbenv.envs.plant import PlantConfig
from turbenv.envs.reward import Limits, RewardWeights, with_overrides
from turbenv.envs.scenario import Randomisation

if TYPE_CHECKING:
    from turbenv.aero.aerodynamics import FuzzyAerodynamics

__all__ = ["INTEGRATORS", "KEYWORDS", "Controls", "EnvConfig", "PlantSpec", "Preview", "WindScenario"]

INTEGRATORS: dict[str, int] = {"exact": 2, "reference": 5}
"""The integration schemes and their default steps per decision step (:mod:`turbenv.envs.stepper`)."""


@dataclass(frozen=True)
class PlantSpec:
    """The aircraft and how it is stepped.

    Attributes
    ----------
    model
        Fuzzy-model file or :class:`~turbenv.aero.aerodynamics.FuzzyAerodynamics` (None: the shipped flight's).
    decision_hz
        Decisions per second.
    integrator
        "exact": actuators in closed form, the airframe by ``substeps`` Lawson-RK4 steps per decision (default
        2); "reference": actuators integrated with the airframe (default 5 steps).
    substeps
        Airframe integration steps per decision step (None: the integrator's default).
    lateral
        Fly the lateral-directional models too (False: symmetric flight).
    actuators
        Actuator, direct-lift and evaluation options (:class:`~turbenv.envs.plant.PlantConfig`; None: defaults).
    """

    model: str | Path | FuzzyAerodynamics | None = None
    decision_hz: float = 8.0
    integrator: str = "exact"
    substeps: int | None = None
    lateral: bool = False
    actuators: PlantConfig | None = None

    @property
    def steps_per_decision(self) -> int:
        return INTEGRATORS[self.integrator] if self.substeps is None else int(self.substeps)

    def check(self) -> None:
        if self.integrator not in INTEGRATORS:
            raise ValueError(f"integrator must be one of {', '.join(INTEGRATORS)}, got {self.integrator!r}")
        n = INTEGRATORS[self.integrator] if self.substeps is None else self.substeps
        if not (self.decision_hz > 0 and int(n) == n and n >= 1):
            raise ValueError("decision_hz must be positive and substeps an integer >= 1")


@dataclass(frozen=True)
class WindScenario:
    """The wind replayed.

    Attributes
    ----------
    wind_files
        A wind-estimate CSV, a list of them, or a folder (None: the shipped wind).
    wind_dt
        Spacing (s) of the wind samples the plant's cubic wind track passes through.
    """

    wind_files: str | Path | Sequence[str | Path] | None = None
    wind_dt: float = 0.0125

    def check(self) -> None:
        if not self.wind_dt > 0:
            raise ValueError(f"wind_dt must be positive, got {self.wind_dt}")


@dataclass(frozen=True)
class Controls:
    """The action's channels and their ranges (:mod:`turbenv.envs.channels`).

    Attributes
    ----------
    controls
        Channel names, in action order: elevator, aileron, dlc, spoiler, throttle.
    elevator_range_deg, aileron_range_deg
        Deflection for an action of ±1 about trim, deg.
    throttle_range
        Throttle change for an action of ±1 about trim.
    """

    controls: tuple[str, ...] = ("elevator",)
    elevator_range_deg: float = 5.0
    aileron_range_deg: float = 10.0
    throttle_range: float = 0.3


@dataclass(frozen=True)
class Preview:
    """The vertical wind ahead in the observation: ``points`` samples evenly spread over ``seconds``."""

    seconds: float = 0.0
    points: int = 0

    def check(self) -> None:
        if self.points < 0 or (self.points > 0 and not self.seconds > 0):
            raise ValueError("preview_points must be >= 0, and preview_s > 0 when there are preview points")


KEYWORDS: dict[str, tuple[str, str]] = {
    "model": ("plant", "model"), "decision_hz": ("plant", "decision_hz"), "integrator": ("plant", "integrator"),
    "substeps": ("plant", "substeps"), "lateral": ("plant", "lateral"), "plant_config": ("plant", "actuators"),
    "wind_files": ("wind", "wind_files"), "wind_dt": ("wind", "wind_dt"),
    "randomize": ("randomisation", "randomize"), "scale_range": ("randomisation", "scale_range"),
    "flip_probability": ("randomisation", "flip_probability"), "min_episode_s": ("randomisation", "min_episode_s"),
    "add_turbulence": ("randomisation", "turbulence"), "turbulence_severity": ("randomisation", "severity"),
    "add_gusts": ("randomisation", "gusts"),
    "controls": ("controls", "controls"), "elevator_range_deg": ("controls", "elevator_range_deg"),
    "aileron_range_deg": ("controls", "aileron_range_deg"), "throttle_range": ("controls", "throttle_range"),
    "preview_s": ("preview", "seconds"), "preview_points": ("preview", "points"),
}
"""``gymnasium.make`` keyword -> (section of :class:`EnvConfig`, field). ``reward_weights`` and ``limits`` take
mappings of :class:`~turbenv.envs.reward.RewardWeights` and :class:`~turbenv.envs.reward.Limits` fields."""

_CAST: dict[str, Any] = {"controls": tuple, "scale_range": tuple, "flip_probability": float,
                         "min_episode_s": float, "add_gusts": int, "randomize": bool, "lateral": bool}


@dataclass(frozen=True)
class EnvConfig:
    """Everything that defines a plunge env (each section's defaults are the registered env's)."""

    plant: PlantSpec = field(default_factory=PlantSpec)
    wind: WindScenario = field(default_factory=WindScenario)
    randomisation: Randomisation = field(default_factory=Randomisation)
    controls: Controls = field(default_factory=Controls)
    preview: Preview = field(default_factory=Preview)
    reward: RewardWeights = field(default_factory=RewardWeights)
    limits: Limits = field(default_factory=Limits)

    @classmethod
    def from_kwargs(cls, base: EnvConfig | None = None, reward_weights: Mapping[str, float] | None = None,
                    limits: Mapping[str, float] | None = None, **kwargs: Any) -> EnvConfig:
        """``base`` (default: the defaults) with the ``gymnasium.make`` keywords of :data:`KEYWORDS` applied.

        Raises
        ------
        TypeError
            A keyword that is not one of the env's.
        ValueError
            An unknown reward weight or limit, or a value out of range.
        """
        unknown = sorted(set(kwargs) - set(KEYWORDS))
        if unknown:
            raise TypeError(f"unknown env argument(s) {', '.join(unknown)} (known: {', '.join(sorted(KEYWORDS))}, "
                            "reward_weights, limits)")
        config = base or cls()
        changes: dict[str, dict[str, Any]] = {}
        for name, value in kwargs.items():
            section, attr = KEYWORDS[name]
            changes.setdefault(section, {})[attr] = _CAST[name](value) if name in _CAST else value
        sections = {s: replace(getattr(config, s), **c) for s, c in changes.items()}
        sections["reward"] = with_overrides(config.reward, reward_weights, "reward weight(s)")
        sections["limits"] = with_overrides(config.limits, limits, "limit(s)")
        out = replace(config, **sections)
        out.check()
        return out

    def check(self) -> None:
        """ValueError for a setting out of range or channels the plant options cannot fly."""
        for section in (self.plant, self.wind, self.preview):
            section.check()
        if "aileron" in self.controls.controls and not self.plant.lateral:
            raise ValueError("the aileron channel needs lateral=True (the lateral-directional models)")

    def as_kwargs(self) -> dict[str, Any]:
        """The ``gymnasium.make`` keywords of this configuration (the inverse of :meth:`from_kwargs`)."""
        out = {name: getattr(getattr(self, s), a) for name, (s, a) in KEYWORDS.items()}
        for name, section in (("reward_weights", self.reward), ("limits", self.limits)):
            out[name] = {f.name: getattr(section, f.name) for f in fields(section)}
        return out
