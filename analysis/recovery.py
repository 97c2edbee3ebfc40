"""Objective recovery test and run summary (SCENARIOS.md section 1.3).

No authoritative numeric definition of "recovery complete" exists; the project
criterion (all limits are parameters of :class:`RecoveryCriteria`) is: after the
upset began, the first time t* from which, for ``hold_time`` seconds, pitch is
within (-10, +25) deg and |bank| < 45 deg (the FAA upset box), alpha is below the
stick-shaker alpha, the equivalent airspeed is between ``airspeed_min`` (a margin
over the 1-g stall speed) and VMO, the flight-path angle is >= ``flight_path_min``
(descent arrested), |roll rate| < ``roll_rate_max``, |pitch rate| <
``pitch_rate_max`` and the load factor inside [nz_min, nz_max]. The field names
are the keys of a scenario file's ``[recovery]`` table. Altitude lost is
reported, not judged (FAA AC 120-109A).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from analysis.display_units import to_display

DEG = math.pi / 180.0


@dataclass(frozen=True)
class RecoveryCriteria:
    """Limits of the recovered state (SI units); field names are the scenario file's [recovery] keys."""

    pitch_max: float = 25.0 * DEG
    pitch_min: float = -10.0 * DEG
    bank_max: float = 45.0 * DEG
    alpha_max: float = 15.0 * DEG          # the stick-shaker alpha of the model
    airspeed_min: float = 66.0             # m/s EAS: 1.1 x a 60 m/s 1-g stall speed
    airspeed_max: float = 192.9            # m/s EAS: VMO 375 KEAS (TCDS A20WE)
    flight_path_min: float = 0.0
    roll_rate_max: float = 5.0 * DEG
    pitch_rate_max: float = 10.0 * DEG
    nz_min: float = -1.0
    nz_max: float = 2.5
    altitude_min: float = 0.0
    hold_time: float = 5.0
    after_time: float = 0.0

    @classmethod
    def from_mapping(cls, values: dict[str, float]) -> RecoveryCriteria:
        """Criteria from a scenario's [recovery] table (unknown keys are an error)."""
        known = cls.__dataclass_fields__
        unknown = sorted(set(values) - set(known))
        if unknown:
            raise ValueError(f"[recovery]: unknown criteria {unknown}; known: {sorted(known)}")
        return cls(**{k: float(v) for k, v in values.items()})


def upset_onset(time: np.ndarray, alpha: np.ndarray, phi: np.ndarray, theta: np.ndarray,
                criteria: RecoveryCriteria) -> float:
    """First time the upset box or the stall warning is exceeded (nan if never)."""
    upset = ((theta > criteria.pitch_max) | (theta < criteria.pitch_min)
             | (np.abs(phi) > criteria.bank_max) | (alpha > criteria.alpha_max))
    return float(time[np.argmax(upset)]) if upset.any() else math.nan


def recovery_time(time: np.ndarray, *, alpha: np.ndarray, phi: np.ndarray, theta: np.ndarray,
                  gamma: np.ndarray, p: np.ndarray, V_eas: np.ndarray, criteria: RecoveryCriteria,
                  q: np.ndarray | None = None, nz: np.ndarray | None = None,
                  altitude: np.ndarray | None = None) -> float:
    """Time at which the recovered state begins and is then held for ``hold_time`` (nan if never)."""
    onset = upset_onset(time, alpha, phi, theta, criteria)
    if math.isnan(onset):
        return math.nan
    c = criteria
    good = ((theta < c.pitch_max) & (theta > c.pitch_min) & (np.abs(phi) < c.bank_max)
            & (alpha < c.alpha_max) & (V_eas > c.airspeed_min) & (V_eas < c.airspeed_max)
            & (gamma >= c.flight_path_min) & (np.abs(p) < c.roll_rate_max)
            & (time > max(onset, c.after_time)))
    if q is not None:
        good &= np.abs(q) < c.pitch_rate_max
    if nz is not None:
        good &= (nz > c.nz_min) & (nz < c.nz_max)
    if altitude is not None:
        good &= altitude > c.altitude_min
    start = math.nan
    for t, ok in zip(time, good, strict=True):
        if ok and math.isnan(start):
            start = t
        elif not ok:
            start = math.nan
        if not math.isnan(start) and t - start >= criteria.hold_time:
            return float(start)
    return math.nan


@dataclass(frozen=True)
class RunSummary:
    """The numbers a researcher reads first (SI; angles in rad)."""

    peak_alpha: float
    nz_min: float
    nz_max: float
    max_bank: float
    altitude_lost: float
    upset_onset: float
    recovered: bool
    recovery_time: float

    def as_display(self) -> dict[str, str]:
        """Human-readable values in the display units of analysis.display_units (deg, g, m, s)."""
        alpha, angle = to_display(self.peak_alpha, "rad")
        bank, _ = to_display(self.max_bank, "rad")
        lost, length = to_display(self.altitude_lost, "m")
        return {
            "peak alpha": f"{alpha:.1f} {angle}",
            "nz range": f"{self.nz_min:.2f} .. {self.nz_max:.2f} g",
            "max bank": f"{bank:.1f} {angle}",
            "altitude lost": f"{lost:.0f} {length}",
            "upset onset": "none" if math.isnan(self.upset_onset) else f"{self.upset_onset:.1f} s",
            "recovered": (f"yes, at {self.recovery_time:.1f} s" if self.recovered
                          else "no upset to recover from" if math.isnan(self.upset_onset) else "no"),
        }


def summarise(time: np.ndarray, *, alpha: np.ndarray, phi: np.ndarray, theta: np.ndarray,
              gamma: np.ndarray, p: np.ndarray, nz: np.ndarray, altitude: np.ndarray,
              V_eas: np.ndarray, criteria: RecoveryCriteria) -> RunSummary:
    """Peak alpha, nz range, maximum bank, altitude lost after the upset onset, recovery."""
    onset = upset_onset(time, alpha, phi, theta, criteria)
    after = time >= (onset if not math.isnan(onset) else time[0])
    start_altitude = float(altitude[after][0])
    t_rec = recovery_time(time, alpha=alpha, phi=phi, theta=theta, gamma=gamma, p=p, V_eas=V_eas,
                          criteria=criteria, nz=nz, altitude=altitude)
    return RunSummary(
        peak_alpha=float(alpha.max()), nz_min=float(nz.min()), nz_max=float(nz.max()),
        max_bank=float(np.abs(phi).max()),
        altitude_lost=max(0.0, start_altitude - float(altitude[after].min())),
        upset_onset=onset, recovered=not math.isnan(t_rec), recovery_time=t_rec)
