"""Synthetic flight-data records from JSBSim: turbenv's independent truth.

- :mod:`turbenv.synth.scenarios` -- the seeded wind scenarios.
- :mod:`turbenv.synth.autopilot` -- the autopilot and pilot doublets that make the controls move.
- :mod:`turbenv.synth.recorder` -- the FDR model (rates, phases, noise, quantisation) and the CSV writer.
- :mod:`turbenv.synth.fly` -- :func:`fly` and :func:`write_flight`.

The aircraft they fly is JSBSim's, through :mod:`turbenv.jsbsim`.
"""

from turbenv.synth.fly import SynthFlight, fly, synth_command, write_flight
from turbenv.synth.scenarios import SCENARIOS

__all__ = ["SCENARIOS", "SynthFlight", "fly", "synth_command", "write_flight"]
