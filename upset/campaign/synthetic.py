"""A small synthetic upset system of pythonfmu units, for campaign tests and the scaling benchmark.

It is *not* the B-747 model: it stands in for it where the real units or scenarios are not
available, with the same structure (7 components, the ICD names the analysis reads) and a
comparable per-step cost (one Python call per unit and FMI function, RK4 sub-steps in the EOM):

* ``eom`` (FMU ``Syneom``): point-mass longitudinal dynamics with a short-period pitch mode.
  States theta, q, gamma, V, altitude; alpha = theta - gamma. A scripted nose-up pitching
  moment ``upset_moment`` [rad/s2] acts between ``upset_start`` and ``upset_end``; the column
  adds ``column_power`` * column. Lift slope gives nz = V^2 / V0^2 * (alpha - alpha0) / (alpha_trim -
  alpha0), stalled above ``alpha_stall`` (lift falls off). Outputs: alpha, beta, phi, theta, psi,
  gamma, p, q, r, nz, altitude, V_tas, vel_down (SI).
* ``pilot`` (``Synpilot``, feedthrough): waits ``reaction_delay`` [s] after the upset starts, then
  pushes: column = clip(-gain * (alpha - alpha_target) - damping * q, -1, 1).
* ``atmosphere`` (``Synturb``): vertical gust, first-order Gauss-Markov with ``intensity`` [m/s]
  and the Integer ``seed``; outputs wind_down and rho.
* ``aero``, ``propulsion``, ``controls`` (``Synload``): units doing ``work`` numpy operations
  per step (to weigh like the real ones) that pass ``u1`` on as ``y1``; ``mda`` (``Synload`` too)
  outputs ``limiting_active`` = 1 while |q| exceeds ``limit_rate``.
"""

from __future__ import annotations

import textwrap
from pathlib import Path

from upset.build import UnitSource, build_unit
from upset.system_file import write_default_ssd

HEADER = '''
import math
import numpy as np
from upset_common.facade import UnitSlave
'''

SOURCES: dict[str, str] = {
    "syneom": '''
class Syneom(UnitSlave):
    unit_name = "syneom"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.add_input("column", 0.0, "1", low=-1.0, high=1.0)
        self.add_input("wind_down", 0.0, "m/s")
        self.add_parameter("V0", 120.0, "m/s", low=1.0)
        self.add_parameter("init_altitude", 3000.0, "m")
        self.add_parameter("alpha_trim", 0.06, "rad")
        self.add_parameter("alpha_stall", 0.30, "rad")
        self.add_parameter("upset_moment", 0.7, "rad/s2")
        self.add_parameter("upset_start", 2.0, "s")
        self.add_parameter("upset_end", 8.0, "s")
        self.add_parameter("column_power", 0.8, "rad/s2")
        self.add_parameter("path_coupling", 0.3, "1", low=0.0)
        self.add_parameter("substeps", 4.0, "1", low=1.0, high=100.0)
        for name, unit in (("alpha", "rad"), ("beta", "rad"), ("phi", "rad"), ("theta", "rad"),
                           ("psi", "rad"), ("gamma", "rad"), ("p", "rad/s"), ("q", "rad/s"),
                           ("r", "rad/s"), ("nz", "1"), ("altitude", "m"), ("V_tas", "m/s"),
                           ("vel_down", "m/s")):
            self.add_output(name, 0.0, unit)

    def exit_initialization_mode(self):
        self.x = np.array([self.alpha_trim, 0.0, 0.0, self.V0, self.init_altitude])
        self._publish(0.0)

    def _derivatives(self, t, x):
        theta, q, gamma, V, h = x
        alpha = theta - gamma + self.wind_down / max(V, 1.0)
        lift = (alpha / self.alpha_trim if alpha < self.alpha_stall
                else self.alpha_stall / self.alpha_trim * math.exp(-(alpha - self.alpha_stall) / 0.2))
        nz = (V / self.V0) ** 2 * lift
        upset = self.upset_moment if self.upset_start <= t < self.upset_end else 0.0
        q_dot = upset + self.column_power * self.column - 1.2 * q + self._pitch_stiffness(alpha)
        gamma_dot = self.path_coupling * 9.80665 / V * (nz - math.cos(gamma))
        V_dot = -9.80665 * math.sin(gamma) - 0.002 * V * (1.0 + 20.0 * alpha * alpha)
        return np.array([q, q_dot, gamma_dot, V_dot, V * math.sin(gamma)]), nz

    def _pitch_stiffness(self, alpha):
        """Static pitching moment [rad/s2]: stable below the stall, pitch break above, stop at 0.9."""
        if alpha < self.alpha_stall:
            return -2.0 * (alpha - self.alpha_trim)
        moment = -2.0 * (self.alpha_stall - self.alpha_trim) + 2.5 * (alpha - self.alpha_stall)
        return moment - (10.0 * (alpha - 0.9) if alpha > 0.9 else 0.0)

    def do_step(self, current_time, step_size):
        n = int(self.substeps)
        h = step_size / n
        t = current_time
        for _ in range(n):  # RK4
            k1, _ = self._derivatives(t, self.x)
            k2, _ = self._derivatives(t + h / 2, self.x + h / 2 * k1)
            k3, _ = self._derivatives(t + h / 2, self.x + h / 2 * k2)
            k4, _ = self._derivatives(t + h, self.x + h * k3)
            self.x = self.x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            t += h
        if not np.all(np.isfinite(self.x)):
            self.fail(f"state not finite at t={t:g} s")
        self._publish(t)
        return True

    def _publish(self, t):
        theta, q, gamma, V, h = self.x
        _, nz = self._derivatives(t, self.x)
        self.theta, self.q, self.gamma, self.V_tas, self.altitude = theta, q, gamma, V, h
        self.alpha = theta - gamma + self.wind_down / max(V, 1.0)
        self.nz = nz
        self.vel_down = -V * math.sin(gamma)
''',
    "synpilot": '''
class Synpilot(UnitSlave):
    unit_name = "synpilot"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.add_input("alpha", 0.0, "rad")
        self.add_input("q", 0.0, "rad/s")
        self.add_parameter("reaction_delay", 2.0, "s", low=0.0)
        self.add_parameter("upset_start", 2.0, "s")
        self.add_parameter("gain", 6.0, "1")
        self.add_parameter("damping", 2.0, "s")
        self.add_parameter("alpha_target", 0.06, "rad")
        self.add_output("column", 0.0, "1", depends_on=("alpha", "q"))
        self.add_output("wheel", 0.0, "1")
        self.time = 0.0

    def evaluate(self):
        if self.time < self.upset_start + self.reaction_delay:
            self.column = 0.0
        else:
            command = -self.gain * (self.alpha - self.alpha_target) - self.damping * self.q
            self.column = min(1.0, max(-1.0, command))

    def do_step(self, current_time, step_size):
        self.time = current_time + step_size
        self._dirty = True
        return True
''',
    "synturb": '''
class Synturb(UnitSlave):
    unit_name = "synturb"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.add_parameter("intensity", 1.0, "m/s", low=0.0)
        self.add_parameter("time_constant", 2.0, "s", low=1e-3)
        self.add_integer_parameter("seed", 0, low=0)
        self.add_output("wind_down", 0.0, "m/s")
        self.add_output("rho", 0.909, "kg/m3")

    def exit_initialization_mode(self):
        self.rng = np.random.default_rng(self.seed)
        self.wind_down = 0.0

    def do_step(self, current_time, step_size):
        a = math.exp(-step_size / self.time_constant)
        gust = self.intensity * math.sqrt(1 - a * a) * self.rng.standard_normal()
        self.wind_down = a * self.wind_down + gust
        return True
''',
    "synload": '''
class Synload(UnitSlave):
    unit_name = "synload"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.add_input("u1", 0.0, "")  # no unit: a load input takes any signal, copied unchanged
        self.add_input("u2", 0.0, "")
        self.add_parameter("work", 20.0, "1", low=0.0)
        self.add_parameter("limit_rate", 0.05, "rad/s")
        self.add_output("y1", 0.0, "1")
        self.add_output("limiting_active", 0.0, "1")
        self.state = np.zeros(6)

    def do_step(self, current_time, step_size):
        s = self.state
        for _ in range(int(self.work)):
            s = 0.999 * s + 0.001 * np.array([self.u1, self.u2, 1.0, 0.0, -1.0, 0.5])
        self.state = s
        self.y1 = self.u1  # the load is only weight: y1 passes u1 on with one step of delay
        self.limiting_active = 1.0 if abs(self.u2) > self.limit_rate else 0.0
        return True
''',
}

SYSTEM_TOML = '''
name = "synthetic"
description = "synthetic 7-unit upset system (upset.campaign.synthetic), not the B-747"

[components.atmosphere]
source = "{fmus}/Synturb.fmu"
[components.eom]
source = "{fmus}/Syneom.fmu"
[components.aero]
source = "{fmus}/Synload.fmu"
[components.propulsion]
source = "{fmus}/Synload.fmu"
[components.controls]
source = "{fmus}/Synload.fmu"
[components.mda]
source = "{fmus}/Synload.fmu"
[components.pilot]
source = "{fmus}/Synpilot.fmu"

[[connections]]
from = "atmosphere"
to = "eom"
signals = ["wind_down"]
[[connections]]
from = "eom"
to = "pilot"
signals = ["alpha", "q"]
[[connections]]
from = "pilot"
to = "controls"
signals = {{ column = "u1", wheel = "u2" }}
[[connections]]
from = "controls"
to = "eom"
signals = {{ y1 = "column" }}
[[connections]]
from = "eom"
to = "aero"
signals = {{ alpha = "u1", V_tas = "u2" }}
[[connections]]
from = "eom"
to = "propulsion"
signals = {{ V_tas = "u1", altitude = "u2" }}
[[connections]]
from = "eom"
to = "mda"
signals = {{ nz = "u1", q = "u2" }}
'''

SCENARIO_TOML = '''
[scenario]
name = "synthetic_upset"
description = "Scripted nose-up moment from 2 to 8 s, pilot pushes after a reaction delay (synthetic system)"
system = "synthetic.ssd"
duration = "{duration} s"
step = "{step} s"
seed = 3

[parameters.eom]
upset_moment = 0.7
substeps = {substeps}

[parameters.pilot]
reaction_delay = "2 s"

[parameters.aero]
work = {work}
[parameters.propulsion]
work = {work}
[parameters.controls]
work = 1
[parameters.mda]
work = {work}

[parameters.atmosphere]
intensity = 0.5

[recovery]
alpha_max = "12 deg"
pitch_max = "25 deg"
flight_path_min = "-10 deg"
hold_time = "3 s"
'''


def write_units(root: Path) -> list:
    """Write the four unit sources under ``root``; returns their :class:`upset.build.UnitSource` s."""
    units = []
    for name, body in SOURCES.items():
        folder = root / name
        (folder / f"upset_{name}").mkdir(parents=True, exist_ok=True)
        (folder / f"upset_{name}" / "__init__.py").write_text('"""Synthetic unit core (empty)."""\n')
        (folder / f"upset_{name}_fmu.py").write_text(HEADER + textwrap.dedent(body))
        units.append(UnitSource(name, folder))
    return units


def build_synthetic_case(folder: Path | str, duration: float = 30.0, step: float = 0.01, work: int = 20,
                         substeps: int = 4) -> Path:
    """Build the FMUs, write ``synthetic.ssd`` and ``synthetic_upset.toml`` in ``folder``.

    Returns the scenario path. FMUs are rebuilt only when their sources change.
    """
    folder = Path(folder).resolve()
    build_dir = folder / "build"
    for unit in write_units(folder / "src"):
        build_unit(unit, build_dir)
    fmus = (build_dir / "fmus").as_posix()
    toml = folder / "synthetic_system.toml"
    toml.write_text(SYSTEM_TOML.format(fmus=fmus))
    write_default_ssd(toml, folder / "synthetic.ssd")
    scenario = folder / "synthetic_upset.toml"
    scenario.write_text(SCENARIO_TOML.format(duration=duration, step=step, work=work, substeps=substeps))
    return scenario
