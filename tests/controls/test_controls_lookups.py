"""The controls' per-step lookups: the spoiler schedule's flat tables and the written-out bisections.

SpoilerSchedule (the step's lookup of the 12 panels) gives each panel's own table interpolation
(SpoilerPanelTable, D6-30643 graph 19.0-10) bit for bit, and the bisections that replace the
``bisect`` module in the spoiler and flap-traverse lookups find the same segment as ``bisect``.
"""

from __future__ import annotations

import bisect
import math
from array import array

import numpy as np
import pytest

from upset.build import default_data_dir
from upset_controls import FcsTables
from upset_controls.actuators import _bisect
from upset_controls.bundle import extract_tables
from upset_controls.schedules import _segment, spoiler_command_buffer

DEG = math.pi / 180


@pytest.fixture(scope="module")
def tables() -> FcsTables:
    return FcsTables.from_dict(extract_tables(default_data_dir()))


def test_the_spoiler_schedule_gives_each_panels_table_bit_for_bit(tables):
    schedule = tables.spoiler_schedule()
    breakpoints = sorted({v for table in tables.spoilers for v in table._handle + (table._wheel or ())})
    handles = [-5.0, *np.linspace(0.0, tables.handle_full_deg, 23), *breakpoints, 90.0]
    wheels = [-100.0, *np.linspace(-tables.wheel_full_deg, tables.wheel_full_deg, 41),
              *breakpoints, *(-v for v in breakpoints), 100.0]
    values = spoiler_command_buffer()
    for handle in handles:
        for wheel in wheels:
            schedule.commands_into(float(handle), float(wheel), values)
            expected = [table(float(handle), float(wheel)) * DEG for table in tables.spoilers]
            assert [v.hex() for v in values] == [v.hex() for v in expected], (handle, wheel)


@pytest.mark.parametrize("values", [(0.0, 1.0, 5.0, 10.0, 20.0, 25.0, 30.0), (-40.0, -20.0, 0.0, 20.0, 40.0)])
def test_the_written_out_bisections_find_the_bisect_modules_segment(values):
    buffer = array("d", values)
    probes = [*values, *(v + d for v in values for d in (-1e-9, 1e-9, -0.5, 0.5)), -1e6, 1e6]
    for value in probes:
        assert _bisect(buffer, value, True) == bisect.bisect_right(values, value)
        assert _bisect(buffer, value, False) == bisect.bisect_left(values, value)
        clamped = min(max(value, values[0]), values[-1])
        i = min(max(bisect.bisect_right(values, clamped) - 1, 0), len(values) - 2)
        fraction = (clamped - values[i]) / (values[i + 1] - values[i])
        assert _segment(buffer, 0, len(values), value) == (i, fraction)
