"""JSBSim, the optional flight dynamics model (the ``jsbsim`` extra): the truth turbenv is checked against.

- :mod:`turbenv.jsbsim.plant` -- :class:`JsbsimPlant`, a trimmed JSBSim jet transport with wind and controls.
- :mod:`turbenv.jsbsim.models` -- the aircraft it flies (737, A320, B747, 787-8, MD11), their verified FCS conventions.
- :mod:`turbenv.jsbsim.state` -- its trim and state, and JSBSim's units.
- :mod:`turbenv.jsbsim.aircraft` -- the model's own aircraft data and stability derivatives.
- :mod:`turbenv.jsbsim.env_plant` -- the 737 as the plunge env's plant; :mod:`turbenv.jsbsim.env` -- that env
  (``turbenv/TurbulencePlunge-JSBSim-v0``).

JSBSim itself is imported only when a plant is created.
"""

from turbenv.jsbsim.aircraft import AeroDerivatives, aircraft_from_jsbsim, jsbsim_derivatives
from turbenv.jsbsim.models import MODELS
from turbenv.jsbsim.plant import JsbsimPlant
from turbenv.jsbsim.state import JsbsimTrim, PlantState

__all__ = ["MODELS", "AeroDerivatives", "JsbsimPlant", "JsbsimTrim", "PlantState", "aircraft_from_jsbsim",
           "jsbsim_derivatives"]
