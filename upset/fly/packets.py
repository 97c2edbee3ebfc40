"""UDP packets for real hardware: FlightGear's native-fdm visuals and the motion platform stream.

**FlightGear** (``--native-fdm=socket,in,<rate>,,<port>,udp --fdm=null``): one ``FGNetFDM``
structure per packet, version 24, the layout of ``src/Network/net_fdm.hxx`` in FlightGear's
source at commit ecfdf354 (2013-10-27, ``FG_NET_FDM_VERSION = 24``, before version 25 added the
fuel-tank details). Every field is in network byte order (big-endian), as FlightGear's
``native_fdm.cxx`` swaps them; the layout below is written from the header's field list
(:data:`FDM_FIELDS`: 408 bytes, no padding beyond the header's own ``padding`` word).

**Motion platform** (:data:`MOTION_PACKET`, docs/fly.md): the platform pose and the six actuator
extensions of the motion-cueing unit, one packet per communication step, big-endian.

The flat-earth NED position of the flight (docs/icd.md: origin on the ground) is placed on the
globe around an :class:`Origin` (geodetic latitude, longitude [deg] and field elevation [m]) with
the WGS-84 radii of curvature at the origin (meridian ``M``, prime vertical ``N``):
``lat = lat0 + north / M``, ``lon = lon0 + east / (N cos lat0)``.
"""

from __future__ import annotations

import math
import socket
import struct
from collections.abc import Mapping
from dataclasses import dataclass

from upset.fly.aircraft_state import FT, AircraftView

FDM_VERSION = 24
FDM_MAX_ENGINES, FDM_MAX_WHEELS, FDM_MAX_TANKS = 4, 3, 4
#: (field, struct code, count) of FGNetFDM version 24, in the header's order
FDM_FIELDS: tuple[tuple[str, str, int], ...] = (
    ("version", "I", 1), ("padding", "I", 1),
    ("longitude", "d", 1), ("latitude", "d", 1), ("altitude", "d", 1),
    ("agl", "f", 1), ("phi", "f", 1), ("theta", "f", 1), ("psi", "f", 1), ("alpha", "f", 1),
    ("beta", "f", 1),
    ("phidot", "f", 1), ("thetadot", "f", 1), ("psidot", "f", 1), ("vcas", "f", 1), ("climb_rate", "f", 1),
    ("v_north", "f", 1), ("v_east", "f", 1), ("v_down", "f", 1),
    ("v_body_u", "f", 1), ("v_body_v", "f", 1), ("v_body_w", "f", 1),
    ("A_X_pilot", "f", 1), ("A_Y_pilot", "f", 1), ("A_Z_pilot", "f", 1),
    ("stall_warning", "f", 1), ("slip_deg", "f", 1),
    ("num_engines", "I", 1), ("eng_state", "I", FDM_MAX_ENGINES), ("rpm", "f", FDM_MAX_ENGINES),
    ("fuel_flow", "f", FDM_MAX_ENGINES), ("fuel_px", "f", FDM_MAX_ENGINES), ("egt", "f", FDM_MAX_ENGINES),
    ("cht", "f", FDM_MAX_ENGINES), ("mp_osi", "f", FDM_MAX_ENGINES), ("tit", "f", FDM_MAX_ENGINES),
    ("oil_temp", "f", FDM_MAX_ENGINES), ("oil_px", "f", FDM_MAX_ENGINES),
    ("num_tanks", "I", 1), ("fuel_quantity", "f", FDM_MAX_TANKS),
    ("num_wheels", "I", 1), ("wow", "I", FDM_MAX_WHEELS), ("gear_pos", "f", FDM_MAX_WHEELS),
    ("gear_steer", "f", FDM_MAX_WHEELS), ("gear_compression", "f", FDM_MAX_WHEELS),
    ("cur_time", "I", 1), ("warp", "i", 1), ("visibility", "f", 1),
    ("elevator", "f", 1), ("elevator_trim_tab", "f", 1), ("left_flap", "f", 1), ("right_flap", "f", 1),
    ("left_aileron", "f", 1), ("right_aileron", "f", 1), ("rudder", "f", 1), ("nose_wheel", "f", 1),
    ("speedbrake", "f", 1), ("spoilers", "f", 1),
)
FDM_PACKET = struct.Struct(">" + "".join(f"{count}{code}" for _, code, count in FDM_FIELDS))
ENGINE_RUNNING = 2            # FGNetFDM eng_state: 0 off, 1 cranking, 2 running

#: motion packet: magic, version, limiting flag, sequence, time [s], pose (x, y, z [m];
#: phi, theta, psi [rad]), leg_1..6 [m], limit scale [1]
MOTION_MAGIC = b"UPMP"
MOTION_VERSION = 1
MOTION_PACKET = struct.Struct(">4sHHId6f6ff")
MOTION_POSE = ("plat_x", "plat_y", "plat_z", "plat_phi", "plat_theta", "plat_psi")
MOTION_LEGS = tuple(f"leg_{n}" for n in range(1, 7))

WGS84_A = 6378137.0                 # m, equatorial radius
WGS84_E2 = 6.69437999014e-3         # first eccentricity squared


class PacketError(ValueError):
    """A packet that does not decode (wrong size, magic or version)."""


@dataclass(frozen=True)
class Origin:
    """Where the flat earth's origin lies on the globe: latitude, longitude [deg], elevation [m]."""

    latitude: float = 37.6139       # near San Francisco International, FlightGear's default airport
    longitude: float = -122.3572
    elevation: float = 4.0

    @classmethod
    def parse(cls, text: str) -> Origin:
        """``"LAT,LON"`` or ``"LAT,LON,ELEVATION_M"`` (deg, deg, m)."""
        parts = [p.strip() for p in text.split(",")]
        try:
            numbers = [float(p) for p in parts]
        except ValueError:
            numbers = []
        if len(numbers) not in (2, 3) or not all(map(math.isfinite, numbers)) \
                or abs(numbers[0]) > 90 or abs(numbers[1]) > 180:
            raise ValueError(f"origin {text!r}: expected LAT,LON[,ELEVATION_M] in degrees and metres")
        return cls(*numbers)

    def geodetic(self, north: float, east: float) -> tuple[float, float]:
        """(latitude, longitude) [rad] of a point ``north``, ``east`` [m] of the origin."""
        lat0 = math.radians(self.latitude)
        w = 1.0 - WGS84_E2 * math.sin(lat0) ** 2
        meridian = WGS84_A * (1.0 - WGS84_E2) / w ** 1.5
        normal = WGS84_A / math.sqrt(w)
        return lat0 + north / meridian, math.radians(self.longitude) + east / (normal * math.cos(lat0))


def fdm_fields(view: AircraftView, origin: Origin, unix_time: int = 0) -> dict[str, object]:
    """The FGNetFDM fields of an aircraft state (SI in, the header's units out: ft, fps, ft/s2, kt).

    The surface fields are the pilot's normalised controls in FlightGear's signs: elevator
    positive trailing edge down (``-column``: a pull raises it), left aileron ``wheel`` and right
    aileron ``-wheel`` (right roll positive), rudder ``pedal`` (right pedal positive)."""
    lat, lon = origin.geodetic(view.north, view.east)
    fields: dict[str, object] = {name: ([0] * count if count > 1 else 0) for name, _, count in FDM_FIELDS}
    fields.update(
        version=FDM_VERSION, longitude=lon, latitude=lat, altitude=view.altitude + origin.elevation,
        agl=view.altitude, phi=view.phi, theta=view.theta, psi=view.psi, alpha=view.alpha, beta=view.beta,
        phidot=view.p, thetadot=view.q, psidot=view.r, vcas=view.calibrated_airspeed_kt,
        climb_rate=-view.vel_down / FT, v_north=view.vel_north / FT, v_east=view.vel_east / FT,
        v_down=view.vel_down / FT, v_body_u=view.u / FT, v_body_v=view.v / FT, v_body_w=view.w / FT,
        A_X_pilot=view.fx_pilot / FT, A_Y_pilot=view.fy_pilot / FT, A_Z_pilot=view.fz_pilot / FT,
        stall_warning=float(view.stick_shaker), slip_deg=math.degrees(view.beta),
        num_engines=FDM_MAX_ENGINES, eng_state=[ENGINE_RUNNING] * FDM_MAX_ENGINES,
        num_wheels=FDM_MAX_WHEELS, gear_pos=[view.gear] * FDM_MAX_WHEELS, cur_time=unix_time,
        visibility=20000.0, elevator=-view.column, left_aileron=view.wheel, right_aileron=-view.wheel,
        rudder=view.pedal, left_flap=view.flaps_fraction, right_flap=view.flaps_fraction,
        speedbrake=view.speedbrake, spoilers=view.speedbrake)
    return fields


def encode_fdm(fields: Mapping[str, object]) -> bytes:
    """One FGNetFDM v24 packet from its fields (arrays as sequences; missing fields are an error)."""
    flat: list[object] = []
    for name, _, count in FDM_FIELDS:
        if name not in fields:
            raise PacketError(f"FGNetFDM field '{name}' is missing")
        value = fields[name]
        if count > 1:
            values = list(value)  # type: ignore[call-overload]
            if len(values) != count:
                raise PacketError(f"FGNetFDM field '{name}' needs {count} values, got {len(values)}")
            flat.extend(values)
        else:
            flat.append(value)
    return FDM_PACKET.pack(*flat)


def decode_fdm(data: bytes) -> dict[str, object]:
    """The fields of one FGNetFDM v24 packet (what FlightGear reads)."""
    if len(data) != FDM_PACKET.size:
        raise PacketError(f"FGNetFDM packet of {len(data)} bytes; version {FDM_VERSION} has "
                          f"{FDM_PACKET.size}")
    flat = FDM_PACKET.unpack(data)
    fields: dict[str, object] = {}
    position = 0
    for name, _, count in FDM_FIELDS:
        fields[name] = list(flat[position:position + count]) if count > 1 else flat[position]
        position += count
    if fields["version"] != FDM_VERSION:
        raise PacketError(f"FGNetFDM version {fields['version']}, expected {FDM_VERSION}")
    return fields


def encode_motion(sequence: int, time: float, platform: Mapping[str, float]) -> bytes:
    """One motion packet from the motion unit's outputs (``plat_*``, ``leg_*``, ``limiting_active``,
    ``limit_scale``)."""
    return MOTION_PACKET.pack(MOTION_MAGIC, MOTION_VERSION, int(platform["limiting_active"]),
                              sequence & 0xFFFFFFFF, time, *(platform[n] for n in MOTION_POSE),
                              *(platform[n] for n in MOTION_LEGS), platform["limit_scale"])


def decode_motion(data: bytes) -> dict[str, float]:
    """The fields of one motion packet (``sequence``, ``time`` and the motion unit's names)."""
    if len(data) != MOTION_PACKET.size:
        raise PacketError(f"motion packet of {len(data)} bytes; version {MOTION_VERSION} has "
                          f"{MOTION_PACKET.size}")
    magic, version, limiting, sequence, time, *rest = MOTION_PACKET.unpack(data)
    if magic != MOTION_MAGIC or version != MOTION_VERSION:
        raise PacketError(f"not a motion packet version {MOTION_VERSION} (magic {magic!r}, "
                          f"version {version})")
    values = dict(zip(MOTION_POSE + MOTION_LEGS + ("limit_scale",), rest, strict=True))
    return {"sequence": sequence, "time": time, "limiting_active": limiting, **values}


def parse_address(text: str, what: str) -> tuple[str, int]:
    """``HOST:PORT`` (or ``PORT`` for 127.0.0.1) as a socket address; ``what`` names the option."""
    host, sep, port = text.rpartition(":")
    if not sep:
        host, port = "127.0.0.1", text
    try:
        number = int(port)
    except ValueError:
        number = -1
    if not 0 < number < 65536:
        raise ValueError(f"{what} {text!r}: expected HOST:PORT with a port in 1..65535")
    return host or "127.0.0.1", number


class UdpSender:
    """Sends datagrams to one address; a send that fails (nobody listening) is counted, not raised."""

    def __init__(self, address: tuple[str, int]) -> None:
        host, port = address
        try:
            self.address = socket.getaddrinfo(host, port, socket.AF_INET, socket.SOCK_DGRAM)[0][4]
        except socket.gaierror as exc:
            raise OSError(f"UDP output {host}:{port}: cannot resolve '{host}' ({exc.strerror})") from None
        self.socket = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.socket.setblocking(False)
        self.sent = self.failed = 0

    def send(self, data: bytes) -> None:
        try:
            self.socket.sendto(data, self.address)
            self.sent += 1
        except OSError:
            self.failed += 1

    def close(self) -> None:
        self.socket.close()
