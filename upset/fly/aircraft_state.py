"""The flight's state at one communication point, read from the units' latest log rows.

The runner writes one row per unit per step (its Real outputs, Integer outputs, logged inputs:
``master.runner``); a :class:`RowReader` knows where each signal sits in those rows and builds an
:class:`AircraftView` (SI, the ICD's names and frames: docs/icd.md) for the cockpit, FlightGear and
the motion platform. The signal names are the units' own (their facades are the source of truth).

Nothing here imports a unit's package: the FMUs run in this interpreter and must find their own
bundled copies (docs/architecture.md, module-name isolation).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields

from analysis.qlc import equivalent_airspeed
from upset.scenario import FT, UNITS

KT = UNITS["kt"][1]                   # m/s per kt

#: AircraftView field -> (unit, signal) in the log rows
SIGNALS: dict[str, tuple[str, str]] = {
    **{name: ("eom", name) for name in (
        "phi", "theta", "psi", "alpha", "beta", "p", "q", "r", "V_tas", "altitude", "vel_north", "vel_east",
        "vel_down", "u", "v", "w", "nz", "fx_pilot", "fy_pilot", "fz_pilot")},
    "north": ("eom", "pos_north"), "east": ("eom", "pos_east"), "rho": ("atmosphere", "rho"),
    **{name: ("pilot", name) for name in (
        "column", "wheel", "pedal", "stab_trim_cmd", "speedbrake_handle", "flap_lever", "gear_lever",
        "throttle_1", "throttle_2", "throttle_3", "throttle_4", "phase", "upset_kind", "stick_shaker")},
    "manual_control": ("pilot", "manual_control"),
    "flaps": ("controls", "flaps"), "stabilizer": ("controls", "stabilizer"),
    **{name: ("mda", name) for name in (
        "plat_x", "plat_y", "plat_z", "plat_phi", "plat_theta", "plat_psi", "leg_1", "leg_2", "leg_3",
        "leg_4", "leg_5", "leg_6", "limiting_active", "limit_scale")},
}
FULL_FLAPS = math.radians(30.0)      # rad: the flap lever's last detent (FlightGear's flap = 1)


@dataclass(frozen=True)
class AircraftView:
    """One communication point: SI values in the ICD's frames (angles rad, NED, body axes)."""

    time: float
    phi: float
    theta: float
    psi: float
    alpha: float
    beta: float
    p: float
    q: float
    r: float
    V_tas: float
    altitude: float
    vel_north: float
    vel_east: float
    vel_down: float
    u: float
    v: float
    w: float
    nz: float
    fx_pilot: float
    fy_pilot: float
    fz_pilot: float
    north: float
    east: float
    rho: float
    column: float
    wheel: float
    pedal: float
    stab_trim_cmd: float
    speedbrake_handle: float
    flap_lever: float
    gear_lever: float
    throttle_1: float
    throttle_2: float
    throttle_3: float
    throttle_4: float
    phase: float
    upset_kind: float
    stick_shaker: float
    manual_control: float
    flaps: float
    stabilizer: float
    plat_x: float
    plat_y: float
    plat_z: float
    plat_phi: float
    plat_theta: float
    plat_psi: float
    leg_1: float
    leg_2: float
    leg_3: float
    leg_4: float
    leg_5: float
    leg_6: float
    limiting_active: float
    limit_scale: float

    @property
    def equivalent_airspeed(self) -> float:
        """EAS [m/s] = TAS sqrt(rho / rho_SL) (the airspeed tape; CAS at these Mach numbers)."""
        return float(equivalent_airspeed(self.V_tas, max(self.rho, 0.0)))

    @property
    def calibrated_airspeed_kt(self) -> float:
        return self.equivalent_airspeed / KT

    @property
    def gear(self) -> float:
        return self.gear_lever

    @property
    def speedbrake(self) -> float:
        return self.speedbrake_handle

    @property
    def flaps_fraction(self) -> float:
        return min(max(self.flaps / FULL_FLAPS, 0.0), 1.0)

    def platform(self) -> dict[str, float]:
        """The motion unit's outputs by their names."""
        return {name: getattr(self, name) for name, (unit, _) in SIGNALS.items() if unit == "mda"}

    def cockpit(self) -> dict[str, float]:
        """The numbers the cockpit page shows (display units: deg, kt, ft, ft/min, g)."""
        deg = math.degrees
        return {
            "t": self.time, "pitch": deg(self.theta), "bank": deg(self.phi), "heading": deg(self.psi) % 360.0,
            "alpha": deg(self.alpha), "beta": deg(self.beta), "airspeed": self.equivalent_airspeed / KT,
            "tas": self.V_tas / KT, "altitude": self.altitude / FT, "vs": -self.vel_down / FT * 60.0,
            "nz": self.nz, "p": deg(self.p), "q": deg(self.q), "r": deg(self.r),
            "stick_shaker": int(self.stick_shaker), "phase": int(self.phase), "upset": int(self.upset_kind),
            "human": int(self.manual_control >= 0.5),
            "controls": {name: getattr(self, name) for name in (
                "column", "wheel", "pedal", "stab_trim_cmd", "speedbrake_handle", "gear_lever",
                "throttle_1", "throttle_2", "throttle_3", "throttle_4")},
            "flap_lever": deg(self.flap_lever), "flaps": deg(self.flaps), "stabilizer": deg(self.stabilizer),
            "platform": {"x": self.plat_x, "y": self.plat_y, "z": self.plat_z, "phi": deg(self.plat_phi),
                         "theta": deg(self.plat_theta), "psi": deg(self.plat_psi),
                         "legs": [getattr(self, f"leg_{n}") for n in range(1, 7)],
                         "limiting": int(self.limiting_active), "scale": self.limit_scale},
        }


class RowReader:
    """Builds :class:`AircraftView` s from the units' log rows (column names from the log channels)."""

    def __init__(self, columns: Mapping[str, Sequence[str]]) -> None:
        missing = []
        self._plan: list[tuple[str, int]] = []
        for item in fields(AircraftView)[1:]:
            unit, signal = SIGNALS[item.name]
            names = list(columns.get(unit, ()))
            if signal not in names:
                missing.append(f"{unit}.{signal}")
                self._plan.append((unit, -1))
            else:
                self._plan.append((unit, names.index(signal)))
        #: signals this system does not log (shown as NaN)
        self.missing = missing

    def view(self, time: float, rows: Mapping[str, Sequence[float]]) -> AircraftView:
        """The view of the rows at ``time`` [s]."""
        values = [float(rows[unit][i]) if i >= 0 and unit in rows else math.nan for unit, i in self._plan]
        return AircraftView(time, *values)
