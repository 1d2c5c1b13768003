"""The synthetic-FDR generator on JSBSim jet transports other than the 737 (``turbenv.jsbsim.models``)."""

from __future__ import annotations

import json
import shlex
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

pytest.importorskip("jsbsim")

from turbenv.aircraft.loader import load_aircraft
from turbenv.cli import main
from turbenv.fdr import read_fdr
from turbenv.jsbsim import MODELS, JsbsimPlant
from turbenv.jsbsim.models import Surface, aircraft_model
from turbenv.synth import fly, write_flight
from turbenv.synth.fly import TRUTH_DECIMALS

pytestmark = pytest.mark.jsbsim

OTHERS = [name for name in MODELS if name != "737"]


def test_asymmetric_surface_inverts_its_own_scale():
    s = Surface("c", "t", "p", 0.63, -1.0, 0.45)  # a left-aileron-like surface read with the contract's sign
    for contract in (-0.2, -0.01, 0.0, 0.01, 0.2):
        u = s.normalised(contract)
        jsbsim_position = 0.63 * u if u >= 0.0 else 0.45 * u  # aerosurface_scale with range (-0.45, 0.63)
        assert s.sign * jsbsim_position == pytest.approx(contract, abs=1e-15)
    with pytest.raises(ValueError, match="unknown JSBSim model"):
        aircraft_model("Concorde")


@pytest.mark.parametrize("model", OTHERS)
def test_each_model_trims_clean_and_follows_the_contract_signs(model: str):
    """Trimmed in cruise with gear and flaps up; +-1 deg of each surface moves it by +-1 deg with the contract's
    moment sign (elevator TE down: nose down; aileron right TE down: roll left; rudder TE left: yaw left)."""
    spec = MODELS[model]
    with JsbsimPlant(model=model) as plant:
        trim = plant.trim(spec.cruise_altitude_ft, spec.cruise_mach)
        base = plant.state()
        assert plant["gear/gear-pos-norm"] == 0.0 and plant["fcs/flap-pos-deg"] == 0.0
        assert abs(base.nz - 0.993) < 0.002 and 0.3 < base.throttle < 0.95
        assert all(60.0 < n1 < 95.0 for n1 in base.n1_pct) and len(base.n1_pct) == plant.n_engines
        assert all(0.2 < ff < 1.5 for ff in base.fuel_flow_kgps)
        for surface, axis in (("elevator", 1), ("aileron", 0), ("rudder", 2)):
            for step in (1.0, -1.0):
                plant.set_controls(**{f"{surface}_rad": getattr(trim, f"{surface}_rad") + np.radians(step)})
                plant.evaluate(1)
                s = plant.state()
                moved = np.degrees(getattr(s, f"{surface}_rad") - getattr(base, f"{surface}_rad"))
                assert moved == pytest.approx(step, abs=0.005), (surface, step)
                assert np.sign(s.aero_moment_nm[axis] - base.aero_moment_nm[axis]) == -step, (surface, step)
                plant.set_controls(**{f"{surface}_rad": getattr(trim, f"{surface}_rad")})
                plant.evaluate(3)
        alpha0 = plant.state().alpha_rad
        plant.set_wind(0.0, 0.0, 5.0)  # an updraft raises alpha by atan(5 / V)
        plant.evaluate(1)
        assert plant.state().alpha_rad - alpha0 == pytest.approx(np.arctan(5.0 / base.tas_mps), rel=1e-3)


def test_a320_flight_records_by_the_contract_and_regenerates(tmp_path: Path):
    flight = fly("dryden", 6, duration_s=10.0, model="A320")
    paths = write_flight(flight, tmp_path / "a")
    record = read_fdr(paths["fdr.csv"])
    assert record.time_s.size == 81
    for name, rate in (("nz", 8), ("aoa", 4), ("elev", 4), ("ail", 4), ("mach", 1), ("n1_2", 1), ("ff_1", 1)):
        assert record[name].rate_hz == pytest.approx(rate), name
    truth = pd.read_csv(paths["truth.csv"])
    assert list(truth.columns) == list(TRUTH_DECIMALS)
    assert abs(truth["nz_g"].iloc[0] - 0.9928) < 0.002  # trimmed start, no jolt
    aircraft = load_aircraft(paths["aircraft.json"])
    assert aircraft.name == "JSBSim A320" and aircraft.engine_count == 2
    assert aircraft.wing_area_m2 == pytest.approx(1317.0 * 0.3048**2)
    assert aircraft.max_thrust_n == pytest.approx(25000 * 4.4482216152605)
    meta = json.loads(paths["meta.json"].read_text())
    assert meta["aircraft_model"].startswith("JSBSim aircraft/A320")
    argv = shlex.split(meta["command"])
    assert argv[argv.index("--model") + 1] == "A320"
    argv[argv.index("--out") + 1] = str(tmp_path / "b")
    assert main(argv[1:]) == 0
    for name in ("fdr.csv", "truth.csv", "aircraft.json"):
        assert (tmp_path / "b" / name).read_bytes() == paths[name].read_bytes(), name


def test_four_engines_give_four_engine_channels():
    flight = fly("one-minus-cosine", 8, duration_s=4.0, model="B747", altitude_ft=35000.0, mach=0.85)
    assert [c for c in flight.fdr.columns if c.startswith("n1_")] == [f"n1_{k}_pct" for k in range(1, 5)]
    assert flight.aircraft.engine_count == 4
    n1 = flight.fdr[[f"n1_{k}_pct" for k in range(1, 5)]].dropna(how="all")
    assert n1.notna().sum().min() >= 3 and np.nanmax(n1.to_numpy()) < 85.0
