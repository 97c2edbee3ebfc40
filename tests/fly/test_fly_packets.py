"""FlightGear native-fdm (FGNetFDM v24) and motion-platform packets: layout, UDP round trip, errors."""

from __future__ import annotations

import dataclasses
import math
import socket

import pytest
from flying import Flight

from master.logging import read_log
from upset.fly.aircraft_state import AircraftView
from upset.fly.packets import (
    FDM_PACKET,
    MOTION_PACKET,
    Origin,
    PacketError,
    UdpSender,
    decode_fdm,
    decode_motion,
    encode_fdm,
    encode_motion,
    fdm_fields,
    parse_address,
)

FT, KT, DEG = 0.3048, 1852.0 / 3600.0, math.pi / 180
#: WGS-84 radii of curvature at 45 deg latitude (meridian, prime vertical) [m], geodesy tables
M_45, N_45 = 6367381.8, 6388838.3


def _view(**values) -> AircraftView:
    names = [f.name for f in dataclasses.fields(AircraftView)]
    known = dict.fromkeys(names, 0.0)
    known.update(rho=1.225, limit_scale=1.0)
    known.update(values)
    return AircraftView(**known)


@pytest.fixture
def receiver():
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(("127.0.0.1", 0))
    sock.settimeout(5.0)
    yield sock
    sock.close()


def _through_udp(receiver, data: bytes) -> bytes:
    sender = UdpSender(receiver.getsockname())
    sender.send(data)
    sender.close()
    return receiver.recv(65536)


def test_fgnetfdm_v24_layout_is_the_headers_408_bytes():
    # 2 uint32, 3 double, 22 float, uint32 + 4 uint32 + 9 x 4 float (engines), uint32 + 4 float (tanks),
    # uint32 + 3 uint32 + 9 float (gear), uint32 + int32 + float, 10 float (surfaces)
    assert FDM_PACKET.size == 8 + 24 + 88 + 4 + 16 + 144 + 4 + 16 + 4 + 12 + 36 + 12 + 40 == 408
    assert FDM_PACKET.format.startswith(">")      # network byte order, as FlightGear reads it


def test_fgnetfdm_packet_carries_a_known_state_over_udp(receiver):
    origin = Origin(45.0, 7.0, 100.0)
    view = _view(phi=10 * DEG, theta=5 * DEG, psi=90 * DEG, alpha=4 * DEG, beta=-1 * DEG, V_tas=80.0,
                 altitude=300.0, north=1000.0, east=2000.0, vel_down=-5.0, stick_shaker=1.0, gear_lever=1.0,
                 flaps=15 * DEG)
    fields = decode_fdm(_through_udp(receiver, encode_fdm(fdm_fields(view, origin, 1_700_000_000))))
    assert fields["version"] == 24
    assert fields["latitude"] == pytest.approx(45 * DEG + 1000.0 / M_45, abs=1e-12)
    assert fields["longitude"] == pytest.approx(7 * DEG + 2000.0 / (N_45 * math.cos(45 * DEG)), abs=1e-12)
    assert fields["altitude"] == pytest.approx(400.0) and fields["agl"] == pytest.approx(300.0)
    for name, value in (("phi", 10 * DEG), ("theta", 5 * DEG), ("psi", 90 * DEG), ("alpha", 4 * DEG),
                        ("beta", -1 * DEG)):
        assert fields[name] == pytest.approx(value, rel=1e-6), name
    assert fields["vcas"] == pytest.approx(80.0 / KT, rel=1e-6)          # sea-level density: EAS = TAS
    assert fields["climb_rate"] == pytest.approx(5.0 / FT, rel=1e-6)     # ft/s, up positive
    assert fields["stall_warning"] == 1.0
    assert fields["gear_pos"] == [1.0, 1.0, 1.0]
    assert fields["left_flap"] == pytest.approx(0.5)
    assert fields["num_engines"] == 4 and fields["eng_state"] == [2, 2, 2, 2]
    assert fields["cur_time"] == 1_700_000_000


def test_fgnetfdm_decoder_rejects_a_wrong_size_or_version():
    good = encode_fdm(fdm_fields(_view(), Origin()))
    with pytest.raises(PacketError, match="408"):
        decode_fdm(good[:-4])
    with pytest.raises(PacketError, match="version 25"):
        decode_fdm((25).to_bytes(4, "big") + good[4:])
    fields = fdm_fields(_view(), Origin())
    del fields["rpm"]
    with pytest.raises(PacketError, match="'rpm' is missing"):
        encode_fdm(fields)


def test_motion_packet_carries_pose_and_actuator_lengths_over_udp(receiver):
    platform = {"plat_x": 0.1, "plat_y": -0.05, "plat_z": 0.02, "plat_phi": 2 * DEG, "plat_theta": -3 * DEG,
                "plat_psi": 0.5 * DEG, "limiting_active": 1, "limit_scale": 0.8,
                **{f"leg_{n}": 0.01 * n for n in range(1, 7)}}
    data = _through_udp(receiver, encode_motion(41, 12.34, platform))
    assert len(data) == MOTION_PACKET.size == 72
    decoded = decode_motion(data)
    assert decoded["sequence"] == 41 and decoded["time"] == 12.34
    assert decoded["limiting_active"] == 1
    for name, value in platform.items():
        assert decoded[name] == pytest.approx(value, rel=1e-6), name


def test_motion_decoder_rejects_a_foreign_packet():
    with pytest.raises(PacketError, match="magic"):
        decode_motion(b"XXXX" + bytes(MOTION_PACKET.size - 4))
    with pytest.raises(PacketError, match="72"):
        decode_motion(b"UPMP")


def test_addresses_and_origins_are_parsed_with_clear_errors():
    assert parse_address("localhost:5500", "--flightgear") == ("localhost", 5500)
    assert parse_address("5501", "--motion") == ("127.0.0.1", 5501)
    with pytest.raises(ValueError, match="--motion 'host:x'"):
        parse_address("host:x", "--motion")
    assert Origin.parse("45,7,100") == Origin(45.0, 7.0, 100.0)
    with pytest.raises(ValueError, match="LAT,LON"):
        Origin.parse("95,7")


def test_a_flight_streams_both_packets_with_the_logged_state(fly_session, receiver):
    motion_socket = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    motion_socket.bind(("127.0.0.1", 0))
    motion_socket.settimeout(5.0)
    try:
        session = fly_session(serve=False, flightgear=receiver.getsockname(),
                              motion=motion_socket.getsockname(), origin=Origin(45.0, 7.0, 0.0))
        records = Flight(session, duration=0.5).start().join()
        fdm = [decode_fdm(receiver.recv(1024)) for _ in range(51)]
        motion = [decode_motion(motion_socket.recv(1024)) for _ in range(51)]
    finally:
        motion_socket.close()
    log = read_log(records[0].log_path)
    eom, mda = log["eom"].iloc[-1], log["mda"].iloc[-1]
    assert fdm[-1]["theta"] == pytest.approx(eom["theta"], rel=1e-6)
    assert fdm[-1]["latitude"] == pytest.approx(45 * DEG + eom["pos_north"] / M_45, abs=1e-10)
    assert fdm[-1]["agl"] == pytest.approx(eom["altitude"], rel=1e-6)
    assert [m["sequence"] for m in motion] == list(range(51))            # one per step, in order
    assert motion[-1]["time"] == pytest.approx(0.5)
    for n in range(1, 7):
        assert motion[-1][f"leg_{n}"] == pytest.approx(mda[f"leg_{n}"], rel=1e-6, abs=1e-9)
