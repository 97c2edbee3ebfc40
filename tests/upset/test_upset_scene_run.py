"""The scene in a real scenario run's log: 2 s of scenario 1 on the seven project FMUs.

The log written by ``upset.scenario_run.run_scenario`` carries the unit channels and the scene; the
aircraft's transform at a logged step is the attitude and position of that step's eom outputs, and
each hexapod leg is as long as the mda unit's actuator of that step.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

from master.logging import read_log, read_metadata
from upset.scenario import load_scenario
from upset.scenario_run import apply_values, run_scenario
from upset.scene import HEXAPOD_TOPIC, TF_TOPIC, HexapodShape, rotate
from upset_common.frames import body_to_ned_matrix

PROJECT_ROOT = Path(__file__).resolve().parents[2]
UNITS = ("atmosphere", "aero", "eom", "propulsion", "controls", "pilot", "mda")
M_ENU_NED = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])


@pytest.fixture(scope="module")
def run_log(build_fmu, tmp_path_factory) -> Path:
    for unit in UNITS:
        build_fmu(unit)
    scenario = load_scenario(PROJECT_ROOT / "scenarios" / "s1_nagoya_deep_stall.toml")
    scenario = apply_values(scenario, {}, None, 2.0)
    log = tmp_path_factory.mktemp("scene_run") / "s1.mcap"
    run_scenario(scenario, log, reuse="reinstantiate")
    return log


def _messages(path: Path, topic: str) -> list:
    with open(path, "rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        return [(m.log_time / 1e9, d) for _, _, m, d in reader.iter_decoded_messages(topics=[topic])]


def _matrix(q) -> np.ndarray:
    quaternion = np.array([q.x, q.y, q.z, q.w])
    return np.column_stack([rotate(quaternion, e) for e in np.eye(3)])


def test_the_run_log_has_every_unit_channel_and_the_scene(run_log):
    tables = read_log(run_log)
    assert sorted(tables) == sorted(UNITS)
    assert read_metadata(run_log)["status"] == "completed"
    eom = tables["eom"]
    frames = {round(t, 6): tf for t, message in _messages(run_log, TF_TOPIC) for tf in message.transforms
              if tf.child_frame_id == "aircraft"}
    assert len(frames) == len(eom)
    for k in (0, len(eom) // 2, len(eom) - 1):
        row = eom.iloc[k]
        tf = frames[round(float(row["time"]), 6)]
        expected = M_ENU_NED @ body_to_ned_matrix(row["phi"], row["theta"], row["psi"]) @ np.diag([1, -1, -1])
        np.testing.assert_allclose(_matrix(tf.rotation), expected, atol=1e-12)
        assert (tf.translation.x, tf.translation.y, tf.translation.z) == pytest.approx(
            (row["pos_east"], row["pos_north"], -row["pos_down"]))
        assert tf.translation.z == pytest.approx(row["altitude"])     # the threshold is the origin


def test_the_legs_are_as_long_as_the_logged_actuators(run_log):
    mda = read_log(run_log)["mda"].set_index("time")
    shape = HexapodShape.from_parameter_set("cw2_like")
    updates = _messages(run_log, HEXAPOD_TOPIC)
    assert len(updates) == len(mda) // 2 + 1
    for t, update in updates[::20]:
        legs = next(e for e in update.entities if e.id == "hexapod_legs").cylinders
        logged = mda.loc[mda.index[np.argmin(np.abs(mda.index - t))]]
        for i, leg in enumerate(legs, start=1):
            assert leg.size.z == pytest.approx(shape.mid_stroke_length + logged[f"leg_{i}"], abs=1e-12)
