"""Small pythonfmu units for the report tests: a scripted aircraft and a scripted pilot.

``rptaircraft`` outputs the eom variables of docs/icd.md that the analyses read, as closed-form
functions of time describing a nose-high upset with a roll-off (alpha to 25 deg, bank to 80 deg,
nz to 3 g) and its recovery, with a surge
reversal (nx +0.4 g from 2.5 s, -0.4 g from 8.5 to 13 s) that drives the MDA into its actuator
limiter; its specific force at the pilot follows from the load factors
(f = g (nx, ny, -nz)) and its body rates are the time derivatives of the Euler angles for the
level-heading case (p = phi', q = theta' cos(phi), r = -theta' sin(phi)). ``rptpilot`` outputs
column, wheel, throttles and a phase number. Both are ``UnitSlave`` facades built with the project
build, like the real units; in the test system they are the components ``eom`` and ``pilot`` and
feed the real ``Mda`` FMU.
"""

from __future__ import annotations

import textwrap
from pathlib import Path

from upset.build import UnitSource, build_unit

HEADER = '''
import math
from upset_common.facade import UnitSlave

G = 9.80665
DEG = math.pi / 180.0


def bump(t, centre, width):
    """Smooth bump 0..1..0 (Gaussian) and its time derivative."""
    x = (t - centre) / width
    value = math.exp(-x * x)
    return value, -2.0 * x / width * value


def step(t, at, rise=0.2):
    """Smooth step 0 -> 1 at ``at`` over about ``rise`` seconds."""
    return 0.5 * (1.0 + math.tanh((t - at) / rise))
'''

AIRCRAFT = '''
EOM_NAMES = ("altitude", "V_tas", "alpha", "beta", "p", "q", "r", "phi", "theta", "psi", "gamma",
             "nx", "ny", "nz", "fx_pilot", "fy_pilot", "fz_pilot")


class Rptaircraft(UnitSlave):
    unit_name = "rptaircraft"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        for name in EOM_NAMES:
            self.add_output(name, 0.0, depends_on=())

    def enter_initialization_mode(self):
        self._publish(0.0)             # initial outputs visible in initialization mode (FMI 2.0)

    def _publish(self, t):
        pitch, dpitch = bump(t, 6.0, 2.0)
        roll, droll = bump(t, 9.0, 1.3)
        pull, _ = bump(t, 5.0, 0.8)
        self.theta = 3.0 * DEG + 27.0 * DEG * pitch
        self.phi = 80.0 * DEG * roll
        self.psi = 0.0
        dtheta, dphi = 27.0 * DEG * dpitch, 80.0 * DEG * droll
        self.p = dphi
        self.q = dtheta * math.cos(self.phi)
        self.r = -dtheta * math.sin(self.phi)
        self.alpha = 3.0 * DEG + 22.0 * DEG * pitch
        self.beta = 4.0 * DEG * droll * 1.3 / 0.8578
        self.gamma = self.theta - self.alpha
        self.V_tas = 150.0 - 40.0 * pitch
        self.altitude = 3000.0 + 200.0 * pitch - 5.0 * t
        self.nz = 1.0 + 2.0 * pull - 0.6 * roll
        self.nx = 0.4 * (step(t, 2.5) - 2.0 * step(t, 8.5) + step(t, 13.0))
        self.ny = 0.04 * droll
        self.fx_pilot, self.fy_pilot, self.fz_pilot = G * self.nx, G * self.ny, -G * self.nz

    def do_step(self, current_time, step_size):
        self._publish(current_time + step_size)
        return True
'''

PILOT = '''
class Rptpilot(UnitSlave):
    unit_name = "rptpilot"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        for name in ("column", "wheel", "throttle_1", "throttle_4"):
            self.add_output(name, 0.0, depends_on=())
        self.add_integer_output("phase", 0, depends_on=())

    def enter_initialization_mode(self):
        self._publish(0.0)             # initial outputs visible in initialization mode (FMI 2.0)

    def _publish(self, t):
        push, _ = bump(t, 7.5, 1.5)
        level, _ = bump(t, 10.5, 1.5)
        self.column = 0.4 * bump(t, 4.0, 1.0)[0] - 0.8 * push
        self.wheel = -0.7 * level
        self.throttle_1 = self.throttle_4 = 0.6 if t < 7.0 else 0.2
        self.phase = 0 if t < 6.0 else (1 if t < 12.0 else 2)

    def do_step(self, current_time, step_size):
        self._publish(current_time + step_size)
        return True
'''

SOURCES = {"rptaircraft": AIRCRAFT, "rptpilot": PILOT}


def build_report_unit(name: str, root: Path, build_dir: Path) -> Path:
    """Write ``root/<name>/upset_<name>_fmu.py`` (and an empty core package) and build its FMU."""
    folder = root / name
    (folder / f"upset_{name}").mkdir(parents=True, exist_ok=True)
    (folder / f"upset_{name}" / "__init__.py").write_text('"""Report test unit core (empty)."""\\n')
    (folder / f"upset_{name}_fmu.py").write_text(HEADER + textwrap.dedent(SOURCES[name]))
    return build_unit(UnitSource(name, folder), build_dir)
