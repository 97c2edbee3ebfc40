"""The Foxglove scene in the run log (upset.scene): frames, the aircraft, the hexapod, decoding.

Frames are checked against hand-derived attitudes (a heading of 90 deg points the nose east, 30 deg
of pitch lifts it by sin 30 deg, 90 deg of right bank puts the left wing up) and against the
direction-cosine matrix of the shared frames module: R_world_aircraft = M_enu_ned L_EB diag(1,-1,-1).
The logs are read back with the mcap package's reader and Foxglove's protobuf schemas through
mcap-protobuf-support, as any MCAP tool would read them.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

from master.logging import read_log, read_metadata
from upset.scene import (
    AIRCRAFT_TOPIC,
    HEXAPOD_TOPIC,
    LEG_SIGNALS,
    LIMIT_COLOUR,
    PATH_TOPIC,
    PLATFORM_SIGNALS,
    SCENE_METADATA_NAME,
    TF_TOPIC,
    HexapodShape,
    SceneRunLogger,
    aircraft_rotation,
    aircraft_translation,
    rotate,
)
from upset_common.frames import body_to_ned_matrix
from upset_mda.hexapod import Hexapod
from upset_mda.parameters import load_parameter_set

DEG = math.pi / 180.0
M_ENU_NED = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
FRD_FROM_FLU = np.diag([1.0, -1.0, -1.0])
EOM_NAMES = ["pos_north", "pos_east", "pos_down", "altitude", "phi", "theta", "psi", "alpha"]
MDA_NAMES = [*PLATFORM_SIGNALS, *LEG_SIGNALS, "limiting_active"]


def _axes(q: np.ndarray) -> np.ndarray:
    """Columns: the frame's x, y, z axes in the parent frame."""
    return np.column_stack([rotate(q, e) for e in np.eye(3)])


def _matrix(q) -> np.ndarray:
    return _axes(np.array([q.x, q.y, q.z, q.w]))


@pytest.mark.parametrize(("euler_deg", "nose", "left_wing"), [
    ((0.0, 0.0, 0.0), (0, 1, 0), (-1, 0, 0)),                                   # heading north
    ((0.0, 0.0, 90.0), (1, 0, 0), (0, 1, 0)),                                   # heading east
    ((0.0, 30.0, 90.0), (math.cos(30 * DEG), 0, math.sin(30 * DEG)), (0, 1, 0)),  # nose 30 deg up
    ((90.0, 0.0, 0.0), (0, 1, 0), (0, 0, 1)),                                   # right wing down
])
def test_known_attitudes_in_the_z_up_world(euler_deg, nose, left_wing):
    phi, theta, psi = (a * DEG for a in euler_deg)
    axes = _axes(aircraft_rotation(phi, theta, psi)[0])
    np.testing.assert_allclose(axes[:, 0], nose, atol=1e-12)
    np.testing.assert_allclose(axes[:, 1], left_wing, atol=1e-12)
    np.testing.assert_allclose(axes[:, 2], np.cross(nose, left_wing), atol=1e-12)


def test_ned_position_is_east_north_up():
    np.testing.assert_allclose(aircraft_translation(np.array([100.0]), np.array([-20.0]), np.array([-450.0])),
                               [[-20.0, 100.0, 450.0]])


def _write_log(path: Path, parameter_set: str = "cw2_like", steps: int = 300,
               eom_names: list[str] = EOM_NAMES) -> dict[str, np.ndarray]:
    """A log written as the runner writes one: eom and mda channels, one message per step each.

    The platform pose follows a slow heave-and-roll; the legs are the MDA's own inverse kinematics
    of that pose, so a leg drawn from its base joint with the logged length ends at its upper joint.
    """
    params = load_parameter_set(parameter_set)
    kinematics = Hexapod(params.hexapod, params.usable_extension)
    t = np.arange(steps) * 0.01
    eom = np.column_stack([50.0 * t, 3.0 * t, -400.0 + 2.0 * t, 400.0 - 2.0 * t, 0.6 * np.sin(t),
                           0.3 * np.cos(2 * t), 0.5 + 0.2 * t, 0.1 * t])
    pose = np.column_stack([0.1 * np.sin(3 * t), -0.05 * t, 0.08 * np.sin(5 * t), 0.1 * np.sin(2 * t),
                            -0.07 * np.cos(t), 0.02 * t])
    legs = np.array([kinematics.extensions(*row) for row in pose])
    limiting = (t > 1.5).astype(float)
    mda = np.column_stack([pose, legs, limiting])
    keep = [EOM_NAMES.index(n) for n in eom_names]
    metadata = {"scenario": "scene test", "parameters": json.dumps({"mda": {"parameter_set": parameter_set}})}
    with SceneRunLogger(path, metadata) as logger:
        eom_channel = logger.add_channel("eom", eom_names, ["m"] * len(eom_names))
        mda_channel = logger.add_channel("mda", MDA_NAMES, ["m"] * len(MDA_NAMES))
        for k, time in enumerate(t):
            logger.write(eom_channel, time, eom[k, keep])
            logger.write(mda_channel, time, mda[k])
    return {"time": t, "eom": eom, "pose": pose, "legs": legs, "limiting": limiting}


def _decoded(path: Path) -> dict[str, list]:
    """Every protobuf message of the log, decoded against the schema stored in the file."""
    out: dict[str, list] = {}
    with open(path, "rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        topics = [c.topic for c in summary.channels.values() if c.message_encoding == "protobuf"]
        for schema, channel, message, decoded in reader.iter_decoded_messages(topics=topics):
            assert schema.encoding == "protobuf" and schema.name.startswith("foxglove.")
            out.setdefault(channel.topic, []).append((message.log_time / 1e9, decoded))
    return out


def _scene_record(path: Path) -> dict[str, str]:
    with open(path, "rb") as stream:
        for record in make_reader(stream).iter_metadata():
            if record.name == SCENE_METADATA_NAME:
                return dict(record.metadata)
    raise AssertionError("no scene metadata record")


@pytest.fixture(scope="module")
def scene_log(tmp_path_factory) -> tuple[Path, dict[str, np.ndarray]]:
    path = tmp_path_factory.mktemp("scene") / "scene.mcap"
    return path, _write_log(path)


def test_log_reads_back_with_the_unit_tables_and_the_scene_channels(scene_log):
    path, data = scene_log
    tables = read_log(path)
    assert sorted(tables) == ["eom", "mda"]                  # scene channels are not unit tables
    np.testing.assert_array_equal(tables["eom"]["pos_north"].to_numpy(), data["eom"][:, 0])
    assert read_metadata(path)["status"] == "completed"
    assert _scene_record(path)["status"] == "written"
    messages = _decoded(path)
    assert sorted(messages) == sorted([TF_TOPIC, AIRCRAFT_TOPIC, PATH_TOPIC, HEXAPOD_TOPIC])
    assert len(messages[AIRCRAFT_TOPIC]) == 3                 # once a second over 3 s
    path_points = messages[PATH_TOPIC][-1][1].entities[0].lines[0].points
    last = path_points[-1]
    north, east, down = data["eom"][-1, :3]
    assert (last.x, last.y, last.z) == pytest.approx((east, north, -down))


def test_aircraft_transform_equals_the_attitude_of_the_eom_outputs(scene_log):
    path, data = scene_log
    aircraft = [(t, tf) for t, message in _decoded(path)[TF_TOPIC] for tf in message.transforms
                if tf.child_frame_id == "aircraft"]
    assert len(aircraft) == len(data["time"])
    for k in (0, 137, len(aircraft) - 1):
        t, tf = aircraft[k]
        north, east, down, _, phi, theta, psi, _ = data["eom"][k]
        assert tf.parent_frame_id == "world" and t == pytest.approx(data["time"][k])
        expected = M_ENU_NED @ body_to_ned_matrix(phi, theta, psi) @ FRD_FROM_FLU
        np.testing.assert_allclose(_matrix(tf.rotation), expected, atol=1e-12)
        translation = tf.translation
        assert (translation.x, translation.y, translation.z) == pytest.approx((east, north, -down))


def test_hexapod_legs_follow_the_actuators_and_turn_orange_while_limiting(scene_log):
    path, data = scene_log
    shape = HexapodShape.from_parameter_set("cw2_like")
    messages = _decoded(path)
    platform = {round(t, 6): tf for t, message in messages[TF_TOPIC] for tf in message.transforms
                if tf.child_frame_id == "mda_platform"}
    updates = messages[HEXAPOD_TOPIC]
    assert len(updates) == len(data["time"]) // 2            # 50 Hz of a 100 Hz log
    for t, update in updates[::25]:
        k = int(round(t / 0.01))
        legs = next(e for e in update.entities if e.id == "hexapod_legs")
        assert legs.frame_id == "mda_base" and len(legs.cylinders) == 6
        tf = platform[round(t, 6)]
        offset = np.array([tf.translation.x, tf.translation.y, tf.translation.z])
        upper = offset + (_matrix(tf.rotation) @ shape.platform_joints.T).T
        for i, leg in enumerate(legs.cylinders):
            assert leg.size.z == pytest.approx(shape.mid_stroke_length + data["legs"][k, i], abs=1e-12)
            axis = _matrix(leg.pose.orientation)[:, 2]
            centre = np.array([leg.pose.position.x, leg.pose.position.y, leg.pose.position.z])
            np.testing.assert_allclose(centre + 0.5 * leg.size.z * axis, upper[i], atol=1e-9)
            np.testing.assert_allclose(centre - 0.5 * leg.size.z * axis, shape.base_joints[i], atol=1e-9)
            orange = (leg.color.r, leg.color.g, leg.color.b) == pytest.approx(
                (LIMIT_COLOUR.r, LIMIT_COLOUR.g, LIMIT_COLOUR.b))
            assert orange == bool(data["limiting"][k])
    # platform heave: z up in the base frame = neutral height minus the NED excursion
    first = platform[0.0]
    assert first.translation.z == pytest.approx(shape.neutral_height - data["pose"][0, 2])


def test_aircraft_model_has_the_size_and_parts_of_a_747(scene_log):
    path, _ = scene_log
    entity = _decoded(path)[AIRCRAFT_TOPIC][0][1].entities[0]
    assert entity.frame_id == "aircraft" and entity.frame_locked
    points = np.array([(p.x, p.y, p.z) for tri in entity.triangles for p in tri.points])
    span = points[:, 1].max() - points[:, 1].min()
    assert span == pytest.approx(59.6, abs=0.5)               # B-747-100 span
    ends = [c.pose.position.x + s * 0.5 * c.size.z for c in entity.cylinders for s in (-1, 1)]
    assert max(ends) - min(ends) == pytest.approx(70.7, abs=2.0)   # overall length
    engines = [c for c in entity.cylinders if c.size.x < 3.0]
    assert len(engines) == 4
    assert len(entity.triangles) == 3                          # wings, tailplane, fin


def test_a_scene_that_cannot_be_built_costs_nothing_of_the_run(tmp_path):
    """An MDA parameter set the scene cannot load: the scene is reported failed, the run is whole."""
    path = tmp_path / "bad_set.mcap"
    data = _write_log(tmp_path / "ok.mcap", steps=20)
    metadata = {"parameters": json.dumps({"mda": {"parameter_set": "no_such_set"}})}
    with SceneRunLogger(path, metadata) as logger:
        channel = logger.add_channel("mda", MDA_NAMES, ["m"] * len(MDA_NAMES))
        for k, time in enumerate(data["time"]):
            logger.write(channel, time, np.r_[data["pose"][k], data["legs"][k], data["limiting"][k]])
    record = _scene_record(path)
    assert record["status"] == "failed" and "no_such_set" in record["error"]
    assert read_metadata(path)["status"] == "completed"
    assert len(read_log(path)["mda"]) == 20


def test_missing_position_leaves_the_aircraft_out_and_says_so(tmp_path):
    path = tmp_path / "no_position.mcap"
    _write_log(path, steps=50, eom_names=["phi", "theta", "psi", "alpha"])
    record = _scene_record(path)
    assert record["status"] == "written"
    assert "eom.pos_north" in record["notes"]
    assert sorted(_decoded(path)) == sorted([TF_TOPIC, HEXAPOD_TOPIC])


LAYOUT = Path(__file__).resolve().parents[2] / "docs" / "foxglove" / "upset_layout.json"


def _paths(config: dict) -> list[str]:
    return [p["value"] for p in config.get("paths", [])]


def test_the_foxglove_layout_shows_the_logged_topics_frames_and_signals(build_fmu):
    """Every plotted signal is an output of the unit FMU (the facades are the source of truth)."""
    from master.interface import read_interface

    layout = json.loads(LAYOUT.read_text(encoding="utf-8"))
    panels = layout["configById"]
    kinds = sorted(panel_id.split("!")[0] for panel_id in panels)
    assert kinds.count("3D") == 2 and "StateTransitions" in kinds and kinds.count("Plot") >= 4
    follows = {panels[p]["followTf"] for p in panels if p.startswith("3D!")}
    assert follows == {"aircraft", "mda_base"}
    topics = {t for p in panels if p.startswith("3D!") for t in panels[p]["topics"]}
    assert topics == {TF_TOPIC, AIRCRAFT_TOPIC, PATH_TOPIC, HEXAPOD_TOPIC}
    signals = {path.removesuffix(".@degrees") for config in panels.values() for path in _paths(config)}
    assert {"eom.alpha", "eom.nz", "eom.phi", "pilot.phase", "mda.limiting_active"} <= signals
    for signal in signals:
        unit, variable = signal.split(".", 1)
        assert read_interface(build_fmu(unit)).variables[variable].causality == "output", signal
    referenced = set()

    def walk(node):
        if isinstance(node, str):
            referenced.add(node)
        else:
            walk(node["first"])
            walk(node["second"])
    walk(layout["layout"])
    assert referenced == set(panels)


def test_the_log_refuses_a_second_channel_of_a_topic_and_an_unknown_channel(tmp_path):
    from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms

    from master.logging import LogError, RunLogger
    from upset.scene import descriptor_set

    with RunLogger(tmp_path / "raw.mcap", {}) as logger:
        channel = logger.add_protobuf_channel(TF_TOPIC, descriptor_set(FrameTransforms),
                                              "foxglove.FrameTransforms")
        with pytest.raises(LogError, match="'/tf' already exists"):
            logger.add_protobuf_channel(TF_TOPIC, b"", "foxglove.FrameTransforms")
        with pytest.raises(LogError, match="unknown protobuf log channel 5"):
            logger.write_message(5, 0.0, b"")
        with pytest.raises(LogError, match="'/tf': log time must be >= 0"):
            logger.write_message(channel, -1.0, b"")
        logger.write_message(channel, 0.5, FrameTransforms().SerializeToString())
    assert read_log(tmp_path / "raw.mcap") == {}
    assert read_metadata(tmp_path / "raw.mcap")["status"] == "completed"
