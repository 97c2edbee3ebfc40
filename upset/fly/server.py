"""The cockpit's local web server: the page, a server-sent event stream of the flight, the pilot's inputs.

Stdlib only (``http.server``), bound to 127.0.0.1 by default, no network beyond it:

=================  ==========================================================================
``GET /``          the cockpit page (``upset/fly/web/``: HTML, JS, CSS; nothing from elsewhere)
``GET /setup``     JSON: scenario, step, the scenario's events (one trigger each), input ranges
``GET /events``    ``text/event-stream``: one JSON state per message (the latest, at most
                   :data:`STREAM_RATE` per second): :meth:`AircraftView.cockpit` plus the run's
                   status (``paused``, ``flight``, pacing figures, events fired)
``POST /input``    JSON ``{"controls": {name: value}, "take_over": bool}``: the human pilot's
                   controls (the names and ranges of the pilot unit's ``manual_*`` inputs);
                   ``take_over`` hands the controls to the human from the next step
``POST /command``  JSON ``{"command": name, "index": i}``: one of :data:`COMMANDS`
=================  ==========================================================================

A bad request (unknown name, non-finite or out-of-range value, broken JSON) is answered with
400 and a message naming the field; the flight goes on.
"""

from __future__ import annotations

import json
import math
import threading
from collections import deque
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

WEB_DIR = Path(__file__).resolve().parent / "web"
STATIC_FILES = {"/": ("index.html", "text/html"), "/index.html": ("index.html", "text/html"),
                "/cockpit.js": ("cockpit.js", "text/javascript"), "/cockpit.css": ("cockpit.css", "text/css")}
#: name -> (low, high, unit) of each human control (read from the pilot FMU: upset.fly.loop.human_controls)
ControlRanges = dict[str, tuple[float, float, str]]
COMMANDS = ("take_over", "hand_back", "pause", "resume", "restart", "end", "trigger")
STREAM_RATE = 30.0               # states per second on /events at most
MAX_BODY = 16384                 # bytes of a POST body


class CockpitRequestError(ValueError):
    """A request from the page that cannot be applied (the message names the field)."""


class CockpitLink:
    """What the fly loop and the page exchange; every method is safe from any thread."""

    def __init__(self, setup: dict[str, object], ranges: ControlRanges) -> None:
        self.setup, self.ranges = setup, ranges
        self._lock = threading.Lock()
        self._new_state = threading.Condition(self._lock)
        self._state, self._state_id = "{}", 0
        self._human = {name: min(max(0.0, low), high) for name, (low, high, _) in ranges.items()}
        self._commands: deque[dict[str, object]] = deque()
        self._command_ready = threading.Event()
        self.closed = False

    # -- the flight's state, from the loop to the page
    def publish(self, state: dict[str, object]) -> None:
        text = json.dumps(state, allow_nan=False, default=float)
        with self._new_state:
            self._state, self._state_id = text, self._state_id + 1
            self._new_state.notify_all()

    def next_state(self, after: int, timeout: float) -> tuple[int, str]:
        """The latest state once it is newer than ``after`` (or the current one after ``timeout``)."""
        with self._new_state:
            self._new_state.wait_for(lambda: self._state_id != after or self.closed, timeout)
            return self._state_id, self._state

    # -- the human pilot's controls and the page's commands, to the loop
    def set_controls(self, controls: dict[str, object]) -> None:
        values = {name: _control_value(self.ranges, name, value) for name, value in controls.items()}
        with self._lock:
            self._human.update(values)

    def controls(self) -> dict[str, float]:
        with self._lock:
            return dict(self._human)

    def command(self, command: dict[str, object]) -> None:
        name = command.get("command")
        if name not in COMMANDS:
            raise CockpitRequestError(f"command {name!r} is not one of {', '.join(COMMANDS)}")
        if name == "trigger":
            events = self.setup.get("events", [])
            index = command.get("index")
            if not isinstance(index, int) or not 0 <= index < len(events):  # type: ignore[arg-type]
                raise CockpitRequestError(f"command 'trigger': 'index' {index!r} is not an event of this "
                                          f"scenario (0..{len(events) - 1})")  # type: ignore[arg-type]
        self._commands.append(dict(command))
        self._command_ready.set()

    def take_commands(self) -> list[dict[str, object]]:
        """The commands since the last call, oldest first."""
        if not self._commands:
            return []
        self._command_ready.clear()
        taken = []
        while self._commands:
            taken.append(self._commands.popleft())
        return taken

    def wait_for_command(self, timeout: float) -> None:
        """Return when a command is waiting, or after ``timeout`` seconds."""
        if self._commands:
            return
        self._command_ready.clear()
        if not self._commands:          # a command queued just before the clear is not missed
            self._command_ready.wait(timeout)

    def last_state(self) -> dict[str, object]:
        with self._lock:
            return json.loads(self._state)

    def close(self) -> None:
        with self._new_state:
            self.closed = True
            self._new_state.notify_all()


def _control_value(ranges: ControlRanges, name: str, value: object) -> float:
    if name not in ranges:
        raise CockpitRequestError(f"control {name!r} is not one of {', '.join(ranges)}")
    low, high, unit = ranges[name]
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise CockpitRequestError(f"control '{name}' = {value!r} is not a finite number")
    if not low <= value <= high:
        shown = f"{value:g} {unit}" if unit else f"{value:g}"
        raise CockpitRequestError(f"control '{name}' = {shown} outside [{low:g}, {high:g}]")
    return float(value)


class _Handler(BaseHTTPRequestHandler):
    server: CockpitServer

    def log_message(self, format: str, *args: object) -> None:  # noqa: A002 - the base's signature
        pass  # the terminal is the flight's; requests are not logged

    def do_GET(self) -> None:  # noqa: N802 - http.server's name
        path = self.path.split("?", 1)[0]
        if path in STATIC_FILES:
            name, kind = STATIC_FILES[path]
            self._send(HTTPStatus.OK, (WEB_DIR / name).read_bytes(), f"{kind}; charset=utf-8")
        elif path == "/setup":
            self._send(HTTPStatus.OK, json.dumps(self.server.link.setup).encode(), "application/json")
        elif path == "/events":
            self._stream()
        elif path == "/favicon.ico":
            self._send(HTTPStatus.NO_CONTENT, b"", "image/x-icon")
        else:
            self._send(HTTPStatus.NOT_FOUND, f"no {path} here".encode(), "text/plain")

    def do_POST(self) -> None:  # noqa: N802
        link = self.server.link
        try:
            body = self._json_body()
            if self.path == "/input":
                controls = body.get("controls", {})
                if not isinstance(controls, dict):
                    raise CockpitRequestError("'controls' must be an object of control names and values")
                link.set_controls(controls)
                if body.get("take_over"):
                    link.command({"command": "take_over"})
            elif self.path == "/command":
                link.command(body)
            else:
                self._send(HTTPStatus.NOT_FOUND, f"no {self.path} here".encode(), "text/plain")
                return
        except CockpitRequestError as exc:
            self._send(HTTPStatus.BAD_REQUEST, f"cockpit: {exc}".encode(), "text/plain")
            return
        self._send(HTTPStatus.NO_CONTENT, b"", "text/plain")

    def _json_body(self) -> dict[str, object]:
        length = int(self.headers.get("Content-Length") or 0)
        if not 0 < length <= MAX_BODY:
            raise CockpitRequestError(f"request body of {length} bytes (1..{MAX_BODY})")
        try:
            body = json.loads(self.rfile.read(length))
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise CockpitRequestError(f"request body is not JSON: {exc}") from None
        if not isinstance(body, dict):
            raise CockpitRequestError("request body must be a JSON object")
        return body

    def _send(self, status: HTTPStatus, body: bytes, kind: str) -> None:
        self.send_response(status)
        self.send_header("Content-Type", kind)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.end_headers()
        if body:
            self.wfile.write(body)

    def _stream(self) -> None:
        self.send_response(HTTPStatus.OK)
        self.send_header("Content-Type", "text/event-stream")
        self.send_header("Cache-Control", "no-store")
        self.end_headers()
        link, last, gap = self.server.link, -1, 1.0 / STREAM_RATE
        try:
            while not link.closed:
                last, state = link.next_state(last, timeout=1.0)
                self.wfile.write(f"data: {state}\n\n".encode())
                self.wfile.flush()
                self.server.closing.wait(gap)
        except (BrokenPipeError, ConnectionResetError):
            return


class CockpitServer(ThreadingHTTPServer):
    """Serves the cockpit for one :class:`CockpitLink` in a background thread (:meth:`start`)."""

    daemon_threads = True

    def __init__(self, link: CockpitLink, host: str = "127.0.0.1", port: int = 0) -> None:
        super().__init__((host, port), _Handler)
        self.link = link
        self.closing = threading.Event()
        self._thread: threading.Thread | None = None

    @property
    def url(self) -> str:
        host, port = self.server_address[:2]
        return f"http://{host}:{port}/"

    def start(self) -> CockpitServer:
        self._thread = threading.Thread(target=self.serve_forever, kwargs={"poll_interval": 0.2},
                                        name="cockpit-server", daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        self.closing.set()
        self.link.close()
        self.shutdown()
        self.server_close()
