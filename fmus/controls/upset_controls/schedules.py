"""Pilot controls -> surface commands: the flight-control system gearings (angles in rad).

* column -> elevator, piecewise linear, full aft (+1) = -23 deg (nose up);
* wheel -> inboard ailerons always, outboard ailerons scaled by the lockout gain
  (thesis 3.4.2: "the outboard ailerons ... can only be deployed when flaps are
  extended"); positive wheel (right roll) = right ailerons trailing edge up
  (negative), left ailerons trailing edge down (positive);
* speed-brake handle and wheel -> the 12 spoiler panels, D6-30643 graph 19.0-10
  (bilinear tables extracted by :mod:`upset_controls.bundle`), three modes
  (speed brake only, wheel only, combined: thesis 3.4.2);
* pedal -> rudder, positive pedal (nose right) = negative rudder (trailing edge right).
"""

from __future__ import annotations

import json
from array import array
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .constants import (
    DEG,
    ELEVATOR_LIMITS_DEG,
    INBOARD_AILERON_LIMITS_DEG,
    N_SPOILERS,
    OUTBOARD_AILERON_LIMITS_DEG,
    RUDDER_LIMITS_DEG,
)


def piecewise_gain(command: float, at_plus_one: float, at_minus_one: float) -> float:
    """Linear each side of zero through 0: command +1 -> at_plus_one, -1 -> at_minus_one."""
    return command * at_plus_one if command >= 0.0 else -command * at_minus_one


def elevator_command(column: float) -> float:
    """Elevator [rad] for column in [-1, 1] (+1 full aft = -23 deg, -1 full forward = +17 deg)."""
    return piecewise_gain(column, ELEVATOR_LIMITS_DEG[0], ELEVATOR_LIMITS_DEG[1]) * DEG


def column_for_elevator(elevator: float) -> float:
    """Inverse of :func:`elevator_command`: the column [-1, 1] that commands this elevator [rad]."""
    deg = elevator / DEG
    return deg / ELEVATOR_LIMITS_DEG[0] if deg <= 0.0 else -deg / ELEVATOR_LIMITS_DEG[1]


@dataclass(frozen=True)
class AileronCommands:
    """Aileron commands [rad], positive trailing edge down."""

    left_inboard: float
    left_outboard: float
    right_inboard: float
    right_outboard: float


def aileron_commands(wheel: float, outboard_gain: float) -> AileronCommands:
    """Aileron commands for wheel in [-1, 1] (+1 full right roll) and lockout gain in [0, 1].

    Linear gearing of the JSBSim 747-400 FCS (aerosurface_scale of fcs/aileron[0..3]):
    inboard +-20 deg; outboard 25 deg trailing edge up on the wing that goes down and
    15 deg trailing edge down on the other (differential aileron, thesis Table 3.1 [-25, 15]).
    """
    return AileronCommands(*aileron_command_values(wheel, outboard_gain))


def aileron_command_values(wheel: float, outboard_gain: float):
    """:func:`aileron_commands` as floats (left inboard, left outboard, right inboard, right
    outboard) [rad], for the per-step path (no object built)."""
    up_in, down_in = INBOARD_AILERON_LIMITS_DEG       # (-20, 20)
    up_out, down_out = OUTBOARD_AILERON_LIMITS_DEG    # (-25, 15)
    # right wing: right roll (wheel +1) raises the right ailerons, left roll lowers them
    right_in = piecewise_gain(wheel, up_in, down_in)
    right_out = piecewise_gain(wheel, up_out, down_out) * outboard_gain
    # left wing: mirror image
    left_in = piecewise_gain(wheel, down_in, up_in)
    left_out = piecewise_gain(wheel, down_out, up_out) * outboard_gain
    return left_in * DEG, left_out * DEG, right_in * DEG, right_out * DEG


def rudder_command(pedal: float) -> float:
    """Rudder [rad] for pedal in [-1, 1]: +1 (nose right) = -25 deg (trailing edge right)."""
    return -pedal * RUDDER_LIMITS_DEG[1] * DEG


def outboard_aileron_gain(flaps: float, unlock_flap: float) -> float:
    """Lockout gain: 0 with flaps up, ramping to 1 at ``unlock_flap`` [rad] of flap extension."""
    if unlock_flap <= 0.0:
        return 1.0 if flaps > 0.0 else 0.0
    return float(min(max(flaps / unlock_flap, 0.0), 1.0))


# ------------------------------------------------------------------ spoilers (graph 19.0-10)
def _interp_index(breaks, value: float) -> tuple[int, float]:
    """Segment index and fraction for a clamped linear lookup (JSBSim table semantics) in the
    increasing sequence ``breaks`` (:func:`_segment` of all of it)."""
    return _segment(array("d", breaks), 0, len(breaks), value)


def _segment(breaks, first, count, value: float) -> tuple[int, float]:
    """Segment index and fraction of ``value`` clamped to the ``count`` increasing breakpoints
    ``breaks[first:first + count]`` (a buffer of doubles; ``first`` and ``count`` ints, unhinted:
    compiled, schedules.pxd types them as C integers). The segment is
    ``bisect.bisect_right(those, value) - 1`` (``numpy.searchsorted(side="right")``), its bisection
    written out so that compiled it runs on C doubles."""
    value = min(max(value, breaks[first]), breaks[first + count - 1])
    low_index = 0
    high_index = count
    while low_index < high_index:            # bisect_right: the first break above value
        middle = (low_index + high_index) // 2
        pivot = breaks[first + middle]
        if value < pivot:
            high_index = middle
        else:
            low_index = middle + 1
    i = min(max(low_index - 1, 0), count - 2)
    low = breaks[first + i]
    high = breaks[first + i + 1]
    return i, (value - low) / (high - low)


@dataclass(frozen=True)
class SpoilerPanelTable:
    """Deflection [deg] of one panel vs speed-brake handle [deg] (and wheel [deg])."""

    panel: int
    handle_deg: np.ndarray
    wheel_deg: np.ndarray | None
    deg: np.ndarray
    rate_deg_s: float
    # the same tables as tuples of floats, for the per-step lookup (no numpy scalars)
    _handle: tuple = field(init=False, repr=False, compare=False)
    _wheel: tuple | None = field(init=False, repr=False, compare=False)
    _deg: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_handle", tuple(float(v) for v in self.handle_deg))
        object.__setattr__(self, "_wheel", None if self.wheel_deg is None
                           else tuple(float(v) for v in self.wheel_deg))
        object.__setattr__(self, "_deg", tuple(np.asarray(self.deg, float).tolist()) if np.ndim(self.deg) == 1
                           else tuple(tuple(row) for row in np.asarray(self.deg, float).tolist()))

    def __call__(self, handle_deg: float, wheel_deg: float) -> float:
        i, fi = _interp_index(self._handle, handle_deg)
        if self._wheel is None:
            return self.at(i, fi, 0, 0.0)
        return self.at(i, fi, *_interp_index(self._wheel, wheel_deg))

    def at(self, i: int, fi: float, j: int, fj: float) -> float:
        """The deflection [deg] at handle segment ``i`` and fraction ``fi`` (and wheel segment
        ``j``, fraction ``fj``; ignored for a handle-only panel), as :func:`_interp_index` gives."""
        return _table_at(self._deg, self._wheel is not None, i, fi, j, fj)


def _table_at(d: tuple, by_wheel, i, fi: float, j, fj: float) -> float:
    """:meth:`SpoilerPanelTable.at` of the panel's deflections ``d`` [deg] (rows of wheel values
    when ``by_wheel``, a bool) at segments ``i``, ``j`` (ints; unhinted: compiled, schedules.pxd
    types them as C integers) and fractions ``fi``, ``fj``."""
    if not by_wheel:
        a = d[i]
        b = d[i + 1]
        return a + fi * (b - a)
    row = d[i]
    next_row = d[i + 1]
    a = row[j]
    b = row[j + 1]
    c = next_row[j]
    e = next_row[j + 1]
    low = a + fj * (b - a)
    high = c + fj * (e - c)
    return low + fi * (high - low)


@dataclass(frozen=True)
class FcsTables:
    """The build-time tables: spoiler schedule, wheel and handle travel, flap traverse."""

    wheel_full_deg: float
    handle_full_deg: float
    spoilers: tuple[SpoilerPanelTable, ...]
    flap_positions: np.ndarray  # rad
    flap_rates: np.ndarray      # rad/s of each segment between flap_positions[k] and [k+1]

    @classmethod
    def from_dict(cls, data: dict) -> FcsTables:
        spoilers = tuple(
            SpoilerPanelTable(p["panel"], np.array(p["handle_deg"], float),
                              None if p["wheel_deg"] is None else np.array(p["wheel_deg"], float),
                              np.array(p["deg"], float), float(p["rate_deg_s"]))
            for p in data["spoilers"])
        if [s.panel for s in spoilers] != list(range(1, N_SPOILERS + 1)):
            raise ValueError("controls: the FCS tables must list spoiler panels 1..12 in order")
        positions = np.array(data["flaps"]["positions_deg"], float)
        times = np.array(data["flaps"]["times_s"], float)
        rates = np.diff(positions) / times[1:]
        return cls(float(data["wheel_full_deg"]), float(data["handle_full_deg"]), spoilers,
                   positions * DEG, rates * DEG)

    @classmethod
    def load(cls, path: Path) -> FcsTables:
        path = Path(path)
        if not path.exists():
            raise ValueError(f"controls: FCS table file not found: {path}")
        return cls.from_dict(json.loads(path.read_text()))

    def spoiler_commands(self, speedbrake_handle: float, wheel: float) -> np.ndarray:
        """Panel 1..12 commands [rad] for handle in [0, 1] and wheel in [-1, 1]."""
        return np.array(self.spoiler_command_values(speedbrake_handle, wheel))

    def spoiler_command_values(self, speedbrake_handle: float, wheel: float) -> tuple[float, ...]:
        """:meth:`spoiler_commands` as a tuple of floats (:class:`SpoilerSchedule`)."""
        values = spoiler_command_buffer()
        self.spoiler_schedule().commands_into(speedbrake_handle * self.handle_full_deg,
                                              wheel * self.wheel_full_deg, values)
        return tuple(values)

    def spoiler_schedule(self) -> SpoilerSchedule:
        """The panel tables laid out for the per-step lookup (built once)."""
        schedule = self.__dict__.get("_spoiler_schedule")
        if schedule is None:
            schedule = SpoilerSchedule(self.spoilers)
            object.__setattr__(self, "_spoiler_schedule", schedule)
        return schedule

    @property
    def spoiler_rates(self) -> np.ndarray:
        """Actuator rate limit [rad/s] of each panel."""
        return np.array([table.rate_deg_s for table in self.spoilers]) * DEG


class SpoilerSchedule:
    """The panels' deflection tables in flat buffers of doubles for the per-step lookup: each
    distinct breakpoint set once in ``breaks``, each panel's deflections [deg] (row by handle
    breakpoint, a value per wheel breakpoint) in ``deg``; per panel the offsets and lengths."""

    def __init__(self, panels: tuple[SpoilerPanelTable, ...]) -> None:
        sets: list[tuple] = []
        breaks: list[float] = []
        starts: list[int] = []
        deg: list[float] = []
        layout: list[list[int]] = [[], [], [], [], [], []]
        for table in panels:
            by_wheel = table._wheel is not None
            for breakpoints in (table._handle, table._wheel if by_wheel else ()):
                if breakpoints and breakpoints not in sets:
                    sets.append(breakpoints)
                    starts.append(len(breaks))
                    breaks.extend(breakpoints)
            wheel_set = starts[sets.index(table._wheel)] if by_wheel else -1
            row = (starts[sets.index(table._handle)], len(table._handle), wheel_set,
                   len(table._wheel) if by_wheel else 0, len(deg), len(table._wheel) if by_wheel else 0)
            for column, value in zip(layout, row, strict=True):
                column.append(value)
            for values in table._deg:
                deg.extend(values if by_wheel else (values,))
        self.panels = len(panels)
        self.breaks = array("d", breaks)
        self.deg = array("d", deg)
        (self.handle_first, self.handle_count, self.wheel_first, self.wheel_count, self.deg_first,
         self.deg_width) = (array("i", column) for column in layout)

    def commands_into(self, handle_deg: float, wheel_deg: float, values) -> None:
        """Panel 1..12 commands [rad] at handle and wheel [deg] (:meth:`FcsTables.spoiler_command_values`),
        written into ``values`` (a :func:`spoiler_command_buffer`): one lookup per run of panels on
        the same breakpoints (the panels share the handle's, and a few wheels, panel after panel);
        the interpolation of :meth:`SpoilerPanelTable.at`."""
        breaks = self.breaks
        deg = self.deg
        handle_at = -1
        wheel_at = -1
        i, fi, j, fj = 0, 0.0, 0, 0.0
        for k in range(self.panels):
            first = self.handle_first[k]
            if first != handle_at:
                i, fi = _segment(breaks, first, self.handle_count[k], handle_deg)
                handle_at = first
            width = self.deg_width[k]
            if width == 0:
                row = self.deg_first[k] + i
                a = deg[row]
                b = deg[row + 1]
                value = a + fi * (b - a)
            else:
                first = self.wheel_first[k]
                if first != wheel_at:
                    j, fj = _segment(breaks, first, self.wheel_count[k], wheel_deg)
                    wheel_at = first
                row = self.deg_first[k] + i * width + j
                a = deg[row]
                b = deg[row + 1]
                c = deg[row + width]
                e = deg[row + width + 1]
                low = a + fj * (b - a)
                high = c + fj * (e - c)
                value = low + fi * (high - low)
            values[k] = value * DEG


def spoiler_command_buffer() -> array:
    """A buffer of the 12 panel commands [rad] that :meth:`SpoilerSchedule.commands_into` writes into
    (zeros)."""
    return array("d", bytes(8 * N_SPOILERS))
