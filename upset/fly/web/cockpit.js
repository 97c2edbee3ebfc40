// The upset-sim cockpit: draws the flight streamed by `upset fly` (/events) and sends the human
// pilot's controls (/input) and commands (/command). No other server, no libraries.
"use strict";

const DEG = Math.PI / 180;
const PHASES = ["script", "monitor", "reacting", "stall unload", "nose high unload", "roll to level",
  "windshear escape", "pull out", "stabilised", "human"];
const UPSETS = ["none", "stall", "windshear", "nose high", "nose low / high bank", "yaw / roll divergence"];
const STEP = 0.05;                      // column / wheel / pedal per key press
const THROTTLE_RATE = 0.5;              // throttle per second on held gamepad buttons
const DEADBAND = 0.05;                  // gamepad axes
const TAKE_OVER_AXIS = 0.15;            // a stick moved this far hands the controls to the human

let state = null;                       // the latest streamed state
let setup = { events: [] };
let nzMin = Infinity, nzMax = -Infinity;
const $ = (id) => document.getElementById(id);

// ---------------------------------------------------------------- the human pilot's controls
const human = {
  active: false,
  base: { column: 0, wheel: 0, pedal: 0 },          // the controls where the human took over
  keys: { column: 0, wheel: 0, pedal: 0 },          // keyboard deflection (held)
  pad: { column: 0, wheel: 0, pedal: 0 },           // gamepad deflection
  throttle: 0.5, flap_lever: 0, gear_lever: 0, speedbrake_handle: 0, stab_trim_cmd: 0,
};
const clamp = (x, lo, hi) => Math.min(hi, Math.max(lo, x));

function controlsNow() {
  const axis = (n) => clamp(human.base[n] + human.keys[n] + human.pad[n], -1, 1);
  return {
    column: axis("column"), wheel: axis("wheel"), pedal: axis("pedal"),
    throttle: clamp(human.throttle, 0, 1), flap_lever: clamp(human.flap_lever, 0, 30 * DEG),
    gear_lever: human.gear_lever, speedbrake_handle: clamp(human.speedbrake_handle, 0, 1),
    stab_trim_cmd: human.stab_trim_cmd,
  };
}

function takeOver() {
  if (human.active) return;
  if (state) {
    const c = state.controls;
    human.base = { column: c.column, wheel: c.wheel, pedal: c.pedal };
    human.throttle = (c.throttle_1 + c.throttle_2 + c.throttle_3 + c.throttle_4) / 4;
    human.flap_lever = state.flap_lever * DEG;
    human.gear_lever = c.gear_lever >= 0.5 ? 1 : 0;
    human.speedbrake_handle = c.speedbrake_handle;
  }
  human.active = true;
  pendingTakeOver = true;
  syncWidgets();
  sendControls();
}

// One /input request in flight at a time; the latest controls win.
let sending = false, resend = false, pendingTakeOver = false;
function sendControls() {
  if (!human.active) return;
  if (sending) { resend = true; return; }
  sending = true;
  const body = { controls: controlsNow(), take_over: pendingTakeOver };
  pendingTakeOver = false;
  fetch("/input", { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(body) })
    .then((r) => { if (!r.ok) r.text().then((t) => console.warn(t)); })
    .catch(() => {})
    .finally(() => { sending = false; if (resend) { resend = false; sendControls(); } });
}

function command(name, extra = {}) {
  return fetch("/command", { method: "POST", headers: { "Content-Type": "application/json" },
    body: JSON.stringify({ command: name, ...extra }) });
}

function syncWidgets() {
  $("throttle").value = human.throttle;
  $("speedbrake").value = human.speedbrake_handle;
  $("flap-select").value = String(Math.round(human.flap_lever / DEG));
}

// ---------------------------------------------------------------- keyboard
const FLAP_DETENTS = [0, 1, 5, 10, 20, 25, 30];
function flapStep(direction) {
  const now = Math.round(human.flap_lever / DEG);
  let k = FLAP_DETENTS.findIndex((d) => d >= now);
  if (k < 0) k = FLAP_DETENTS.length - 1;
  k = clamp(k + direction, 0, FLAP_DETENTS.length - 1);
  human.flap_lever = FLAP_DETENTS[k] * DEG;
}

function onKey(event, down) {
  const key = event.key;
  const flight = { ArrowUp: ["column", -STEP], ArrowDown: ["column", STEP], ArrowLeft: ["wheel", -STEP],
    ArrowRight: ["wheel", STEP], z: ["pedal", -STEP], x: ["pedal", STEP] };
  let handled = true;
  if (down && key in flight) {
    takeOver();
    const [name, delta] = flight[key];
    human.keys[name] = clamp(human.keys[name] + delta, -2, 2);
  } else if (down && key === "c") {
    human.keys = { column: 0, wheel: 0, pedal: 0 };
  } else if (key === "Home" || key === "End") {
    if (down) takeOver();
    human.stab_trim_cmd = down ? (key === "Home" ? -1 : 1) : 0;
  } else if (down && (key === "PageUp" || key === "PageDown")) {
    takeOver();
    human.throttle = clamp(human.throttle + (key === "PageUp" ? STEP : -STEP), 0, 1);
  } else if (down && (key === "f" || key === "v")) {
    takeOver(); flapStep(key === "v" ? 1 : -1);
  } else if (down && key === "g") {
    takeOver(); human.gear_lever = 1 - human.gear_lever;
  } else if (down && key === "b") {
    takeOver(); human.speedbrake_handle = human.speedbrake_handle > 0 ? 0 : 1;
  } else if (down && key === "t") {
    takeOver();
  } else if (down && key === "p") {
    togglePause();
  } else if (down && key === "r") {
    restart();
  } else {
    handled = false;
  }
  if (handled) {
    event.preventDefault();
    startAudio();
    syncWidgets();
    sendControls();
  }
}
document.addEventListener("keydown", (e) => onKey(e, true));
document.addEventListener("keyup", (e) => onKey(e, false));

// ---------------------------------------------------------------- buttons and sliders
function togglePause() { command(state && state.paused ? "resume" : "pause"); }
function restart() {
  human.active = false;
  human.keys = { column: 0, wheel: 0, pedal: 0 };
  nzMin = Infinity; nzMax = -Infinity;
  command("restart");
}
$("take-over").addEventListener("click", () => {
  if (human.active) { human.active = false; command("hand_back"); } else takeOver();
});
$("throttle").addEventListener("input", (e) => { takeOver(); human.throttle = +e.target.value; sendControls(); });
$("speedbrake").addEventListener("input", (e) => { takeOver(); human.speedbrake_handle = +e.target.value; sendControls(); });
$("flap-select").addEventListener("change", (e) => { takeOver(); human.flap_lever = +e.target.value * DEG; sendControls(); });
$("gear").addEventListener("click", () => { takeOver(); human.gear_lever = 1 - human.gear_lever; sendControls(); });
for (const [id, value] of [["trim-down", -1], ["trim-up", 1]]) {
  $(id).addEventListener("pointerdown", () => { takeOver(); human.stab_trim_cmd = value; sendControls(); });
  for (const type of ["pointerup", "pointerleave"]) {
    $(id).addEventListener(type, () => { if (human.stab_trim_cmd === value) { human.stab_trim_cmd = 0; sendControls(); } });
  }
}
$("pause").addEventListener("click", togglePause);
$("restart").addEventListener("click", restart);
$("end").addEventListener("click", () => command("end"));
$("sound").addEventListener("click", startAudio);

// ---------------------------------------------------------------- gamepad (Gamepad API)
const padButtons = {};
let lastPadPoll = performance.now();
function pollGamepad(now) {
  const dt = (now - lastPadPoll) / 1000;
  lastPadPoll = now;
  const pads = navigator.getGamepads ? Array.from(navigator.getGamepads()).filter(Boolean) : [];
  if (!pads.length) return;
  const pad = pads[0];
  const axis = (k) => { const v = pad.axes[k] || 0; return Math.abs(v) < DEADBAND ? 0 : v; };
  const moved = { wheel: axis(0), column: axis(1), pedal: axis(2) };
  if (!human.active && Object.values(moved).some((v) => Math.abs(v) > TAKE_OVER_AXIS)) takeOver();
  if (!human.active) return;
  human.pad = moved;
  const held = (k) => pad.buttons[k] && pad.buttons[k].pressed;
  const edge = (k) => { const was = padButtons[k]; padButtons[k] = held(k); return held(k) && !was; };
  if (held(4)) human.throttle = clamp(human.throttle - THROTTLE_RATE * dt, 0, 1);
  if (held(5)) human.throttle = clamp(human.throttle + THROTTLE_RATE * dt, 0, 1);
  if (held(12) || held(13)) {
    human.stab_trim_cmd = held(12) ? -1 : 1;
    padButtons.trimming = true;
  } else if (padButtons.trimming) {
    human.stab_trim_cmd = 0;
    padButtons.trimming = false;
  }
  if (edge(14)) flapStep(-1);
  if (edge(15)) flapStep(1);
  if (edge(3)) human.gear_lever = 1 - human.gear_lever;
  if (edge(9)) togglePause();
  syncWidgets();
  sendControls();
}

// ---------------------------------------------------------------- stick shaker sound (WebAudio)
let audio = null;
function startAudio() {
  if (audio) return;
  const Context = window.AudioContext || window.webkitAudioContext;
  if (!Context) return;
  const context = new Context();
  const rattle = context.createOscillator();        // the shaker motor's buzz
  rattle.type = "sawtooth"; rattle.frequency.value = 95;
  const tremolo = context.createOscillator();       // the eccentric weight's beat
  tremolo.type = "square"; tremolo.frequency.value = 18;
  const depth = context.createGain(); depth.gain.value = 0.5;
  const level = context.createGain(); level.gain.value = 0;
  const beat = context.createGain(); beat.gain.value = 0.5;
  tremolo.connect(depth).connect(beat.gain);
  rattle.connect(beat).connect(level).connect(context.destination);
  rattle.start(); tremolo.start();
  audio = { context, level };
  $("sound").textContent = "Sound is on";
}
function shakerSound(on) {
  if (audio) audio.level.gain.setTargetAtTime(on ? 0.25 : 0, audio.context.currentTime, 0.01);
}

// ---------------------------------------------------------------- drawing
function drawPfd(s) {
  const canvas = $("pfd"), g = canvas.getContext("2d");
  const W = canvas.width, H = canvas.height, cx = W / 2, cy = H / 2 - 20, R = 150;
  const pxPerDeg = 5;
  g.clearRect(0, 0, W, H);
  // attitude: sky and ground rotated by bank and shifted by pitch
  g.save();
  g.beginPath(); g.rect(cx - R, cy - R, 2 * R, 2 * R); g.clip();
  g.translate(cx, cy); g.rotate(-s.bank * DEG); g.translate(0, s.pitch * pxPerDeg);
  g.fillStyle = "#2a6fc9"; g.fillRect(-3 * R, -6 * R, 6 * R, 6 * R);
  g.fillStyle = "#8a5a2b"; g.fillRect(-3 * R, 0, 6 * R, 6 * R);
  g.strokeStyle = "#fff"; g.fillStyle = "#fff"; g.lineWidth = 1.5; g.font = "11px sans-serif";
  g.beginPath(); g.moveTo(-3 * R, 0); g.lineTo(3 * R, 0); g.stroke();
  for (let p = -90; p <= 90; p += 5) {                 // pitch ladder
    if (p === 0) continue;
    const y = -p * pxPerDeg, half = p % 10 === 0 ? 40 : 18;
    g.beginPath(); g.moveTo(-half, y); g.lineTo(half, y); g.stroke();
    if (p % 10 === 0) { g.fillText(String(p), half + 4, y + 4); g.fillText(String(p), -half - 20, y + 4); }
  }
  g.restore();
  // bank scale (fixed) and pointer (rotates with the bank)
  g.save(); g.translate(cx, cy); g.strokeStyle = "#fff"; g.lineWidth = 2;
  for (const a of [-60, -45, -30, -20, -10, 0, 10, 20, 30, 45, 60]) {
    const r0 = R - 12, r1 = a % 30 === 0 ? R + 4 : R - 2, t = (a - 90) * DEG;
    g.beginPath(); g.moveTo(r0 * Math.cos(t), r0 * Math.sin(t)); g.lineTo(r1 * Math.cos(t), r1 * Math.sin(t)); g.stroke();
  }
  g.rotate(-s.bank * DEG); g.fillStyle = "#ff0";
  g.beginPath(); g.moveTo(0, -R + 12); g.lineTo(-7, -R + 24); g.lineTo(7, -R + 24); g.closePath(); g.fill();
  g.restore();
  // aircraft symbol
  g.strokeStyle = "#ff0"; g.lineWidth = 4;
  g.beginPath(); g.moveTo(cx - 60, cy); g.lineTo(cx - 20, cy); g.lineTo(cx - 10, cy + 10);
  g.moveTo(cx + 60, cy); g.lineTo(cx + 20, cy); g.lineTo(cx + 10, cy + 10); g.stroke();
  drawTape(g, 10, cy, s.airspeed, 10, 2, "kt");     // airspeed tape, left
  drawTape(g, W - 90, cy, s.altitude, 100, 0.2, "ft"); // altitude tape, right
  drawVs(g, W - 20, cy, s.vs);
  drawHeading(g, cx, H - 30, s.heading);
}

function drawTape(g, x, cy, value, tick, pxPerUnit, unit) {
  const w = 70, h = 300;
  g.save();
  g.fillStyle = "#222"; g.fillRect(x, cy - h / 2, w, h);
  g.beginPath(); g.rect(x, cy - h / 2, w, h); g.clip();
  g.strokeStyle = "#ccc"; g.fillStyle = "#ccc"; g.font = "11px sans-serif"; g.lineWidth = 1;
  const first = Math.floor((value - h / 2 / pxPerUnit) / tick) * tick;
  for (let v = first; v <= value + h / 2 / pxPerUnit; v += tick) {
    const y = cy - (v - value) * pxPerUnit;
    g.beginPath(); g.moveTo(x + w - 10, y); g.lineTo(x + w, y); g.stroke();
    if (Math.round(v / tick) % 2 === 0) g.fillText(String(Math.round(v)), x + 4, y + 4);
  }
  g.restore();
  g.fillStyle = "#000"; g.fillRect(x, cy - 12, w, 24);
  g.strokeStyle = "#ff0"; g.strokeRect(x, cy - 12, w, 24);
  g.fillStyle = "#fff"; g.font = "bold 14px sans-serif";
  g.fillText(`${Math.round(value)}`, x + 6, cy + 5);
  g.font = "10px sans-serif"; g.fillText(unit, x + w - 18, cy + 22);
}

function drawVs(g, x, cy, vs) {
  const h = 300, full = 6000;                 // ft/min at the ends of the scale
  g.fillStyle = "#222"; g.fillRect(x - 8, cy - h / 2, 16, h);
  const y = cy - clamp(vs / full, -1, 1) * h / 2;
  g.strokeStyle = "#0f0"; g.lineWidth = 3;
  g.beginPath(); g.moveTo(x - 8, cy); g.lineTo(x + 8, y); g.stroke();
}

function drawHeading(g, cx, y, heading) {
  const w = 300, pxPerDeg = 4;
  g.save(); g.fillStyle = "#222"; g.fillRect(cx - w / 2, y - 14, w, 28);
  g.beginPath(); g.rect(cx - w / 2, y - 14, w, 28); g.clip();
  g.strokeStyle = "#ccc"; g.fillStyle = "#ccc"; g.font = "11px sans-serif";
  for (let d = Math.floor(heading / 5) * 5 - 40; d <= heading + 40; d += 5) {
    const x = cx + (d - heading) * pxPerDeg;
    g.beginPath(); g.moveTo(x, y - 14); g.lineTo(x, y - (d % 10 === 0 ? 4 : 9)); g.stroke();
    if (d % 10 === 0) g.fillText(String(((d % 360) + 360) % 360).padStart(3, "0"), x - 9, y + 10);
  }
  g.restore();
  g.fillStyle = "#ff0"; g.beginPath(); g.moveTo(cx, y - 14); g.lineTo(cx - 5, y - 22); g.lineTo(cx + 5, y - 22); g.fill();
}

function drawGMeter(nz) {
  const canvas = $("gmeter"), g = canvas.getContext("2d");
  const cx = canvas.width / 2, cy = canvas.height - 15, r = 90, lo = -1, hi = 3;
  const angle = (v) => Math.PI + (clamp(v, lo, hi) - lo) / (hi - lo) * Math.PI;
  g.clearRect(0, 0, canvas.width, canvas.height);
  g.strokeStyle = "#555"; g.lineWidth = 8; g.beginPath(); g.arc(cx, cy, r, Math.PI, 2 * Math.PI); g.stroke();
  g.strokeStyle = "#c60"; g.beginPath(); g.arc(cx, cy, r, angle(2.5), 2 * Math.PI); g.stroke();
  g.beginPath(); g.arc(cx, cy, r, Math.PI, angle(-1)); g.stroke();
  g.fillStyle = "#ccc"; g.font = "10px sans-serif";
  for (let v = lo; v <= hi; v += 1) {
    const a = angle(v); g.fillText(String(v), cx + (r - 20) * Math.cos(a) - 4, cy + (r - 20) * Math.sin(a) + 4);
  }
  for (const [v, color] of [[nzMin, "#888"], [nzMax, "#888"], [nz, "#fff"]]) {
    if (!isFinite(v)) continue;
    const a = angle(v); g.strokeStyle = color; g.lineWidth = color === "#fff" ? 3 : 1.5;
    g.beginPath(); g.moveTo(cx, cy); g.lineTo(cx + r * Math.cos(a), cy + r * Math.sin(a)); g.stroke();
  }
}

const fixed = (v, digits) => (v === null || v === undefined ? "-" : Number(v).toFixed(digits));

function showState(s) {
  $("sim-time").textContent = fixed(s.t, 2);
  $("flight").textContent = s.flight;
  $("pitch").textContent = fixed(s.pitch, 1);
  $("bank").textContent = fixed(s.bank, 1);
  $("heading").textContent = fixed(s.heading, 1);
  $("airspeed").textContent = fixed(s.airspeed, 1);
  $("altitude").textContent = fixed(s.altitude, 0);
  $("vs").textContent = fixed(s.vs, 0);
  $("alpha").textContent = fixed(s.alpha, 1); $("alpha-bar").value = s.alpha;
  $("beta").textContent = fixed(s.beta, 1); $("beta-bar").value = s.beta;
  nzMin = Math.min(nzMin, s.nz); nzMax = Math.max(nzMax, s.nz);
  $("nz").textContent = fixed(s.nz, 2); $("nz-min").textContent = fixed(nzMin, 2); $("nz-max").textContent = fixed(nzMax, 2);
  $("phase").textContent = PHASES[s.phase] || s.phase;
  $("upset").textContent = UPSETS[s.upset] || s.upset;
  $("shaker").className = s.stick_shaker ? "on" : "off";
  shakerSound(!!s.stick_shaker);
  const c = s.controls;
  for (const n of ["column", "wheel", "pedal"]) { $(`in-${n}`).textContent = fixed(c[n], 3); $(`bar-${n}`).value = c[n]; }
  $("in-throttle").textContent = [c.throttle_1, c.throttle_2, c.throttle_3, c.throttle_4].map((v) => fixed(v, 2)).join(" ");
  $("in-trim").textContent = fixed(c.stab_trim_cmd, 2);
  $("stabilizer").textContent = fixed(s.stabilizer, 2);
  $("in-flaps").textContent = fixed(s.flap_lever, 0); $("flaps").textContent = fixed(s.flaps, 1);
  $("in-gear").textContent = c.gear_lever >= 0.5 ? "down" : "up";
  $("in-speedbrake").textContent = fixed(c.speedbrake_handle, 2);
  const pilot = $("pilot-status");
  pilot.textContent = s.human ? "HUMAN PILOT" : "SCRIPTED PILOT";
  pilot.className = s.human ? "human" : "auto";
  $("take-over").textContent = human.active ? "Hand back" : "Take over";
  $("pause-status").textContent = s.ended ? `FLIGHT OVER (${s.ended}): restart or end` : s.paused ? "PAUSED" : "";
  $("pause").textContent = s.paused ? "Resume" : "Pause";
  const p = s.platform;
  $("plat-x").textContent = fixed(p.x, 3); $("plat-y").textContent = fixed(p.y, 3); $("plat-z").textContent = fixed(p.z, 3);
  $("plat-phi").textContent = fixed(p.phi, 1); $("plat-theta").textContent = fixed(p.theta, 1); $("plat-psi").textContent = fixed(p.psi, 1);
  $("plat-limiting").textContent = ["free", "pose scaled", "tilt held"][p.limiting] || p.limiting;
  $("plat-scale").textContent = fixed(p.scale, 2);
  p.legs.forEach((v, k) => { const m = $(`leg-${k + 1}`); if (m) { m.value = v; m.title = `leg ${k + 1}: ${fixed(v, 3)} m`; } });
  $("late-share").textContent = fixed(100 * s.late_step_share, 2);
  $("worst-late").textContent = fixed(s.worst_lateness_ms, 1);
}

let drawn = null;                       // the state last drawn (draw only what is new)
function frame(now) {
  pollGamepad(now);
  if (state && state !== drawn) { drawPfd(state); drawGMeter(state.nz); drawn = state; }
  requestAnimationFrame(frame);
}

// ---------------------------------------------------------------- start
function buildEvents() {
  const box = $("events");
  if (!setup.events.length) return;
  box.textContent = "";
  for (const e of setup.events) {
    const button = document.createElement("button");
    button.textContent = `Trigger ${e.target} = ${e.value}` + (e.time === null ? "" : ` (due at ${e.time} s)`);
    button.addEventListener("click", () => command("trigger", { index: e.index }));
    box.appendChild(button);
  }
}

function buildLegs() {
  const box = $("legs");
  for (let k = 1; k <= 6; k++) {
    const m = document.createElement("meter");
    m.id = `leg-${k}`; m.min = -0.5; m.max = 0.5; box.appendChild(m);  // m from mid-stroke
  }
}

fetch("/setup").then((r) => r.json()).then((s) => {
  setup = s;
  $("scenario").textContent = s.scenario;
  buildEvents();
});
buildLegs();
const stream = new EventSource("/events");
stream.onopen = () => { $("connection").textContent = "connected"; };
stream.onerror = () => { $("connection").textContent = "disconnected"; };
stream.onmessage = (message) => {
  const s = JSON.parse(message.data);
  if (s.t === undefined) return;
  if (state && s.flight !== state.flight) { human.active = false; nzMin = Infinity; nzMax = -Infinity; }
  state = s;
  showState(s);
};
requestAnimationFrame(frame);
