"""State-space A and B about a trim, taken through the FMUs (the co-simulation system itself).

States (body axes, air-relative, SI): ``u v w`` [m/s], ``p q r`` [rad/s], ``phi theta psi`` [rad]
(3-2-1 Euler), ``h`` [m] (height above ground). Inputs: ``elevator``, ``aileron``, ``rudder``
[rad of surface] and ``throttle`` [1].

How a column of A is taken: the state is perturbed by +-delta (central differences), written into
the equations-of-motion unit's initial-state parameters (``init_V_tas``, ``init_alpha``,
``init_beta``, ``init_p`` .. ``init_psi``, ``init_altitude``), and the system is stepped once, as
the trim steps it (:func:`upset.trim.trim`): the master's initialization sweeps settle every
connection at t0 (so forces that depend on the rates of alpha and beta see them), the forces and
moments are held over the step, and the state derivative is ``(x(h) - x(0)) / h`` of the unit's
state outputs. A column of B perturbs a pilot control (column, wheel, pedal, throttle) the same way
and divides by the surface deflection the controls unit reports at t0, so B is per radian of
surface whatever the gearing. With the forces held over the step h, the one-step derivative is
A + (h/2) A_held A to first order in h (A_held: the Jacobian with forces and moments held), an
error of (h/2) |A A|: 0.25 % in d(theta_dot)/dq at h = 0.01 s and the short-period roots, 1 % in
the smaller cross terms; the communication step of the simulation passed in is the step used.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from master.runner import Simulation
from upset.trim import TrimMapping, TrimResult, instances_kept

STATES = ("u", "v", "w", "p", "q", "r", "phi", "theta", "psi", "h")
STATE_UNITS = ("m/s", "m/s", "m/s", "rad/s", "rad/s", "rad/s", "rad", "rad", "rad", "m")
INPUTS = ("elevator", "aileron", "rudder", "throttle")
INPUT_UNITS = ("rad", "rad", "rad", "1")
DEG = math.pi / 180.0


class LinearizationError(RuntimeError):
    """The system cannot be linearised as asked; the message names the variable or the input."""


@dataclass(frozen=True)
class ControlInput:
    """One input of B: the parameters a perturbation writes and the outputs that measure it.

    ``measured`` maps ``component.variable`` outputs to coefficients; their weighted sum at t0 is
    the input's value (empty: the written value itself).
    """

    targets: tuple[str, ...]
    measured: tuple[tuple[str, float], ...] = ()


@dataclass(frozen=True)
class LinearizeMapping:
    """Where the linearisation writes the state and controls and reads the state (``component.variable``)."""

    trim: TrimMapping = field(default_factory=TrimMapping)
    beta: str = "eom.init_beta"
    phi: str = "eom.init_phi"
    rates: tuple[str, str, str] = ("eom.init_p", "eom.init_q", "eom.init_r")
    state_outputs: tuple[str, ...] = ("eom.u", "eom.v", "eom.w", "eom.p", "eom.q", "eom.r", "eom.phi",
                                      "eom.theta", "eom.psi", "eom.altitude")
    #: elevator per controls.elevator; aileron as CR-2144 Table IX-2 defines delta_a: the total
    #: deflection left inboard minus right inboard (positive: right wing down); rudder per controls.rudder
    inputs: tuple[tuple[str, ControlInput], ...] = (
        ("elevator", ControlInput(("pilot.trim_column", "controls.init_column"),
                                  (("controls.elevator", 1.0),))),
        ("aileron", ControlInput(("pilot.trim_wheel",), (("controls.aileron_left_inboard", 1.0),
                                                         ("controls.aileron_right_inboard", -1.0)))),
        ("rudder", ControlInput(("pilot.trim_pedal",), (("controls.rudder", 1.0),))),
        ("throttle", ControlInput(("pilot.trim_throttle", "propulsion.init_throttle"))),
    )


@dataclass(frozen=True)
class Perturbations:
    """Central-difference half steps: of the state (SI) and of each pilot control (its own unit)."""

    velocity: float = 0.1           # m/s, u v w
    rate: float = 0.1 * DEG         # rad/s, p q r
    angle: float = 0.1 * DEG        # rad, phi theta psi
    height: float = 1.0             # m
    controls: tuple[float, ...] = (0.01, 0.01, 0.01, 0.01)  # column, wheel, pedal [1], throttle [1]

    def of_states(self) -> np.ndarray:
        """The half step of each state, in STATES order."""
        return np.array([self.velocity] * 3 + [self.rate] * 3 + [self.angle] * 3 + [self.height])

    def as_dict(self) -> dict[str, float]:
        out = {"velocity_m_s": self.velocity, "rate_rad_s": self.rate, "angle_rad": self.angle,
               "height_m": self.height}
        out.update({f"control_{name}": value for name, value in zip(INPUTS, self.controls, strict=True)})
        return out


@dataclass
class StateSpace:
    """x_dot = A x + B u about a trim: states STATES, inputs INPUTS, SI units."""

    A: np.ndarray
    B: np.ndarray
    x0: np.ndarray
    u0: np.ndarray
    x_dot0: np.ndarray              # the state derivative at the trim (near zero: the trim's quality)
    step: float
    perturbations: Perturbations
    method: str = "through the FMUs: one co-simulation step per perturbation, central differences"
    states: tuple[str, ...] = STATES
    inputs: tuple[str, ...] = INPUTS


def trim_state(trim_result: TrimResult, mapping: LinearizeMapping) -> np.ndarray:
    """The trimmed state vector (STATES order) from the trim's EOM parameters."""
    eom = _eom_values(trim_result.parameters, mapping)
    speed, alpha, beta = eom["airspeed"], eom["alpha"], eom.get("beta", 0.0)
    u = speed * math.cos(alpha) * math.cos(beta)
    v = speed * math.sin(beta)
    w = speed * math.sin(alpha) * math.cos(beta)
    rates = [eom.get(name, 0.0) for name in ("p", "q", "r")]
    return np.array([u, v, w, *rates, eom.get("phi", 0.0), eom["theta"], eom.get("heading", 0.0),
                     eom["altitude"]])


def _eom_values(parameters: dict, mapping: LinearizeMapping) -> dict[str, float]:
    names = {"airspeed": mapping.trim.airspeed, "alpha": mapping.trim.alpha, "theta": mapping.trim.theta,
             "heading": mapping.trim.heading, "altitude": mapping.trim.altitude, "beta": mapping.beta,
             "phi": mapping.phi, **dict(zip(("p", "q", "r"), mapping.rates, strict=True))}
    values = {}
    for key, target in names.items():
        component, _, variable = target.partition(".")
        if variable in parameters.get(component, {}):
            values[key] = float(parameters[component][variable])
    missing = [names[k] for k in ("airspeed", "alpha", "theta", "altitude") if k not in values]
    if missing:
        raise LinearizationError(f"the trim's parameters lack {missing}: not a trim of this system")
    return values


def state_parameters(x: np.ndarray, mapping: LinearizeMapping) -> dict[str, dict[str, object]]:
    """The EOM unit's initial-state parameters that start the system in state ``x`` (STATES order)."""
    u, v, w, p, q, r, phi, theta, psi, h = (float(value) for value in x)
    speed = math.sqrt(u * u + v * v + w * w)
    if not speed > 0.0:
        raise LinearizationError(f"state {dict(zip(STATES, x, strict=True))}: zero airspeed")
    values = {mapping.trim.airspeed: speed, mapping.trim.alpha: math.atan2(w, u),
              mapping.beta: math.asin(v / speed), mapping.phi: phi, mapping.trim.theta: theta,
              mapping.trim.heading: psi, mapping.trim.altitude: h,
              **dict(zip(mapping.rates, (p, q, r), strict=True))}
    parameters: dict[str, dict[str, object]] = {}
    for target, value in values.items():
        component, _, variable = target.partition(".")
        parameters.setdefault(component, {})[variable] = value
    return parameters


def _merged(*layers: dict[str, dict[str, object]]) -> dict[str, dict[str, object]]:
    merged: dict[str, dict[str, object]] = {}
    for layer in layers:
        for component, values in layer.items():
            merged.setdefault(component, {}).update(values)
    return merged


class _OneStep:
    """One co-simulation step from given parameters: the state derivative and the inputs at t0."""

    def __init__(self, simulation: Simulation, mapping: LinearizeMapping) -> None:
        self.simulation, self.mapping = simulation, mapping

    def _series(self, result, target: str) -> np.ndarray:
        component, _, variable = target.partition(".")
        try:
            return result.series(component, self.simulation.rename(component, variable))
        except KeyError as exc:
            raise LinearizationError(f"output {target} is not in the system's recorded outputs "
                                     f"(swapped unit without a --map?)") from exc

    def run(self, parameters: dict,
            measured: tuple[tuple[tuple[str, float], ...], ...] = ()) -> tuple[np.ndarray, list[float]]:
        """(x_dot in STATES order, per group of ``measured`` outputs its weighted sum at t0)."""
        self.simulation.parameters = parameters
        result = self.simulation.run(self.simulation.step, record=True)
        if not result.initialization.settled:   # the derivative would carry the unsettled change
            raise LinearizationError(f"the one-step derivative needs settled initial values: "
                                     f"{result.initialization.warning()}")
        states = np.array([self._series(result, target)[[0, -1]] for target in self.mapping.state_outputs])
        rates = (states[:, 1] - states[:, 0]) / self.simulation.step
        values = [sum(weight * float(self._series(result, target)[0]) for target, weight in group)
                  for group in measured]
        return rates, values


def linearize(simulation: Simulation, trim_result: TrimResult, mapping: LinearizeMapping | None = None,
              perturbations: Perturbations | None = None) -> StateSpace:
    """A and B of ``simulation``'s system about ``trim_result`` (from :func:`upset.trim.trim` on it);
    afterwards the simulation's parameters are the trim's."""
    mapping = mapping or LinearizeMapping()
    perturbations = perturbations or Perturbations()
    if len(perturbations.controls) != len(mapping.inputs):
        raise LinearizationError(f"perturbations.controls has {len(perturbations.controls)} values for "
                                 f"{len(mapping.inputs)} inputs {[name for name, _ in mapping.inputs]}")
    base = trim_result.parameters
    x0 = trim_state(trim_result, mapping)
    deltas = perturbations.of_states()
    one_step = _OneStep(simulation, mapping)
    n_states = len(STATES)
    a_matrix = np.zeros((n_states, n_states))
    b_matrix = np.zeros((n_states, len(mapping.inputs)))
    inputs_at_trim = np.zeros(len(mapping.inputs))
    with instances_kept(simulation):
        rates_at_trim, measured = one_step.run(base, tuple(control.measured for _, control in mapping.inputs))
        for j, (_, control) in enumerate(mapping.inputs):
            inputs_at_trim[j] = measured[j] if control.measured else _control_value(base, control)
        for j in range(n_states):
            rates = []
            for sign in (1.0, -1.0):
                x = x0.copy()
                x[j] += sign * deltas[j]
                rates.append(one_step.run(_merged(base, state_parameters(x, mapping)))[0])
            a_matrix[:, j] = (rates[0] - rates[1]) / (2.0 * deltas[j])
        for j, (name, control) in enumerate(mapping.inputs):
            b_matrix[:, j] = _input_column(one_step, base, name, control, perturbations.controls[j])
    simulation.parameters = base                     # the simulation starts in the trim again
    return StateSpace(a_matrix, b_matrix, x0, inputs_at_trim, rates_at_trim, simulation.step, perturbations)


def _control_value(base: dict, control: ControlInput) -> float:
    component, _, variable = control.targets[0].partition(".")
    try:
        return float(base[component][variable])
    except KeyError:
        return 0.0


def _input_column(one_step: _OneStep, base: dict, name: str, control: ControlInput,
                  delta: float) -> np.ndarray:
    """d(x_dot)/d(input) from +-delta of the pilot control, per unit of the measured input."""
    trimmed = _control_value(base, control)
    outcomes = []
    for value in (trimmed + delta, trimmed - delta):
        layer: dict[str, dict[str, object]] = {}
        for target in control.targets:
            component, _, variable = target.partition(".")
            layer.setdefault(component, {})[variable] = value
        rates, measured = one_step.run(_merged(base, layer), (control.measured,))
        outcomes.append((rates, measured[0] if control.measured else value))
    (rates_up, input_up), (rates_down, input_down) = outcomes
    if abs(input_up - input_down) < 1e-12:
        raise LinearizationError(f"input {name}: perturbing {', '.join(control.targets)} by +-{delta:g} "
                                 f"does not move {', '.join(t for t, _ in control.measured)}")
    return (rates_up - rates_down) / (input_up - input_down)
