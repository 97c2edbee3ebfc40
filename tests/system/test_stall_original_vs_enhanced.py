"""Thesis fig 3.21: the same maximum-elevator stall entry flown with the original and the enhanced model.

The thesis (section 3.5.2) applied the NASA EUR stall simulation's elevator history to both B-747
models: "the increase in alpha and corresponding decrease in airspeed that characterize stall are
seen for the enhanced B-747 model while alpha stayed at 30 deg for the original B-747 model".
The EUR elevator history is not public; here: trimmed clean at 3,000 m and 130 m/s TAS with the CG at
30 % MAC (the reference flight test's aft CG, thesis 4.1 scenario 6), thrust to idle at 2-3 s (a
flight-test stall), column ramped to full aft (-23 deg, the EUR -30 deg scaled as thesis footnote 8)
over 2-6 s and held (the pilot's recovery is off), 40 s. Why the enhanced alpha does not keep rising:
docs/aero_enhanced.md, "Thesis fig 3.21".
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from master.runner import Simulation
from master.ssp import read_ssd
from upset.trim import TrimRequest, trim

DEG = math.pi / 180.0
ENTRY = TrimRequest(altitude=3000.0, airspeed=130.0, cg_frac_mac=0.30)
SCRIPT = {"column": [[0, "trim"], [2, "trim"], [6, 1.0]], "throttle": [[0, "trim"], [2, "trim"], [3, 0.0]]}
DURATION = 40.0


def _fly(default_ssd: Path, variant: str) -> dict[str, np.ndarray]:
    parameters = {"aero": {"variant": variant},
                  "pilot": {"script_end_time": 1e6, "script": json.dumps(SCRIPT)}}
    simulation = Simulation(read_ssd(default_ssd), 0.01, parameters)
    simulation.parameters = trim(simulation, ENTRY).parameters
    run = simulation.run(DURATION, record=True)
    flown = {name: np.asarray(run.series("eom", name)) for name in ("alpha", "V_tas", "theta")}
    flown["cd"] = np.asarray(run.series("aero", "CD"))
    return flown


@pytest.fixture(scope="module")
def flights(default_ssd) -> dict[str, dict[str, np.ndarray]]:
    return {variant: _fly(default_ssd, variant) for variant in ("original_extrapolate", "enhanced")}


def test_original_model_alpha_stays_near_30_deg(flights):
    alpha = flights["original_extrapolate"]["alpha"] / DEG
    settled = alpha[len(alpha) // 4:]                      # after the pitch-up
    assert 20.0 < settled.max() < 32.0
    assert settled.std() < 2.0                             # it stays there


def test_enhanced_model_stalls_with_more_drag_and_a_deeper_airspeed_decay(flights):
    original, enhanced = flights["original_extrapolate"], flights["enhanced"]
    # past the break the enhanced drag rises (T2 post-stall data) while the original polar does not
    assert enhanced["cd"].max() > 2.0 * original["cd"].max()
    assert enhanced["V_tas"].min() < original["V_tas"].min() - 5.0


@pytest.mark.xfail(strict=True, reason="static pitch balance: with full nose-up elevator the enhanced "
                   "total Cm (T2-derived Cm,basic -0.64 at 30 deg, T2 elevator 0.43) crosses zero at "
                   "23.9 deg and is -0.15 at 30 deg, so alpha settles near 23.5 deg as the original's "
                   "(24.3); fig 3.21 needs Menzies' curves from NASA publications (thesis refs 9, 12) or "
                   "the non-public EUR entry, see docs/aero_enhanced.md 'Thesis fig 3.21'")
def test_enhanced_model_alpha_keeps_rising_past_the_original(flights):
    alpha = flights["enhanced"]["alpha"] / DEG
    assert alpha.max() > flights["original_extrapolate"]["alpha"].max() / DEG + 10.0
