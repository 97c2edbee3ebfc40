"""Motion-cueing figures in the style of thesis figs 4.8 and 4.9 (section 4.4).

* (a) specific forces fx fy fz and (b) body rates p q r: aircraft (``eom.fx_pilot`` ...) against
  what the pilot feels in the simulator (``mda.felt_*``). As in the thesis, the MDA output is
  divided by the scale factor so the shapes compare directly. Our MDA scales the specific-force
  *deviation from 1 g* (upset_mda.washout step 1), so fz is shown as ``-g + (felt_fz + g) / K``;
  fx, fy and the rates are plainly divided by K (identical to the thesis for those channels).
* (c) platform roll and pitch: total, high-pass and tilt-coordination parts and their rates
  (``mda.plat_phi plat_theta roll_hp roll_tilt pitch_hp pitch_tilt``).
* (d) the six actuator extensions from mid-stroke (``mda.leg_1..leg_6``) with the +-0.457 m travel
  of the UTIAS FRS (thesis 4.4) drawn and the intervals where the software limiter acts
  (``mda.limiting_active`` > 0) shaded in every panel.

When the log has no ``mda`` channel the MDA is run over the recorded aircraft signals with
``upset_mda.offline.run_offline`` (the thesis ran its classical MDA over recorded flights).
Display units: m/s2, deg, deg/s, m.
"""

from __future__ import annotations

import math
import sys
import textwrap
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from analysis.figures import enforce_min_span  # noqa: E402
from analysis.flight import Flight  # noqa: E402
from analysis.mda_settings import DEFAULT_PARAMETER_SET, mda_settings  # noqa: E402, F401 - part of this API
from analysis.unit_packages import import_unit_module  # noqa: E402

RAD_TO_DEG = 180.0 / math.pi
G = 9.80665  # m/s2, the MDA's gravity (upset_mda.constants.G)
#: Actuator travel from mid-stroke [m], UTIAS FRS (thesis section 4.4).
ACTUATOR_TRAVEL = 0.457
#: The thesis' scale factor (section 4.4), used when the parameter set cannot be read.
THESIS_SCALE = 0.5
FORCE_CHANNELS = ("fx", "fy", "fz")
RATE_CHANNELS = ("p", "q", "r")
LEG_NAMES = tuple(f"leg_{i}" for i in range(1, 7))
_AIRCRAFT_SIGNAL = {"fx": "fx_pilot", "fy": "fy_pilot", "fz": "fz_pilot", "p": "p", "q": "q", "r": "r"}
_MDA_OUTPUTS = ("plat_phi", "plat_theta", "pitch_hp", "pitch_tilt", "roll_hp", "roll_tilt",
                *LEG_NAMES, "felt_fx", "felt_fy", "felt_fz", "felt_p", "felt_q", "felt_r")
AIRCRAFT_COLOUR, MDA_COLOUR, LIMIT_COLOUR = "tab:blue", "tab:red", "tab:orange"


class MdaDataError(ValueError):
    """A flight lacks the signals a motion-cueing figure needs; the message names them."""


@dataclass
class MdaTrace:
    """Aircraft cues, MDA outputs and limiter state of one run on one time base (SI units).

    ``aircraft`` and ``felt`` hold fx fy fz [m/s2] and p q r [rad/s]; ``outputs`` the MDA outputs
    by ICD name; ``force_scale``/``rate_scale`` the MDA gains per axis; ``source`` says whether the
    MDA outputs were logged or computed offline.
    """

    time: np.ndarray
    aircraft: dict[str, np.ndarray]
    felt: dict[str, np.ndarray]
    outputs: dict[str, np.ndarray]
    limiting: np.ndarray
    force_scale: tuple[float, float, float] = (THESIS_SCALE,) * 3
    rate_scale: tuple[float, float, float] = (THESIS_SCALE,) * 3
    parameter_set: str = DEFAULT_PARAMETER_SET
    source: str = "logged"
    #: Extension the software limiter holds the legs to [m] (stroke - margin of the set), if known.
    software_limit: float | None = None
    notes: list[str] = field(default_factory=list)

    def unscaled_felt(self, channel: str) -> np.ndarray:
        """The felt cue divided by the scale factor (forces: the deviation from 1 g), thesis fig 4.8."""
        if channel in FORCE_CHANNELS:
            k = self.force_scale[FORCE_CHANNELS.index(channel)]
            rest = -G if channel == "fz" else 0.0
            return rest + (self.felt[channel] - rest) / k
        k = self.rate_scale[RATE_CHANNELS.index(channel)]
        return self.felt[channel] / k

    @property
    def limiting_fraction(self) -> float:
        """Fraction of the run time with the actuator limiter acting."""
        return limiting_fraction(self.time, self.limiting)


def limiting_fraction(time: np.ndarray, active: np.ndarray) -> float:
    """Time-weighted fraction of samples where ``active`` (sample k held over [t_k, t_k+1])."""
    if time.size < 2:
        return 0.0
    dt = np.diff(time)
    return float(dt[np.asarray(active[:-1], dtype=bool)].sum() / (time[-1] - time[0]))


def limiting_intervals(time: np.ndarray, active: np.ndarray) -> list[tuple[float, float]]:
    """(start, end) [s] of each run of consecutive active samples (sample k held to t_k+1)."""
    flags = np.asarray(active, dtype=bool)
    intervals = []
    k, n = 0, flags.size
    while k < n:
        if flags[k]:
            j = k
            while j + 1 < n and flags[j + 1]:
                j += 1
            intervals.append((float(time[k]), float(time[min(j + 1, n - 1)])))
            k = j + 1
        else:
            k += 1
    return intervals


def _import_upset_mda():
    """The MDA core package (its ``offline`` module loaded)."""
    import_unit_module("mda", "offline")
    return sys.modules["upset_mda"]


def _gains(parameter_set: str, scale: float | None, notes: list[str]):
    """Force and rate gains per axis of the MDA parameter set (or the override ``scale``), and the
    software extension limit [m] (None when the set cannot be read)."""
    try:
        params = _import_upset_mda().load_parameter_set(parameter_set)
    except Exception as exc:  # a set we cannot read: fall back to the thesis' factor, and say so
        notes.append(f"MDA parameter set '{parameter_set}' not readable ({exc}); "
                     f"scale factor {THESIS_SCALE} of the thesis assumed")
        gain = THESIS_SCALE if scale is None else scale
        return (gain,) * 3, (gain,) * 3, None
    if scale is not None:
        return (scale,) * 3, (scale,) * 3, params.usable_extension
    return tuple(params.scaling.force_gain), tuple(params.scaling.rate_gain), params.usable_extension


def _aircraft_cues(flight: Flight) -> dict[str, np.ndarray]:
    missing = [f"eom.{s}" for s in _AIRCRAFT_SIGNAL.values() if f"eom.{s}" not in flight.signals]
    if missing:
        raise MdaDataError(f"motion-cueing figures need {', '.join(missing)} in the log's eom channel")
    return {c: flight[f"eom.{s}"] for c, s in _AIRCRAFT_SIGNAL.items()}


def mda_trace(flight: Flight, metadata: Mapping[str, str] | None = None, offline: str = "auto") -> MdaTrace:
    """Aircraft cues and MDA outputs of a flight.

    ``offline``: ``"auto"`` uses the logged ``mda`` channel when present and otherwise runs the MDA
    core over the recorded aircraft signals; ``"always"`` always recomputes; ``"never"`` raises
    :class:`MdaDataError` when there is no mda channel.
    """
    if offline not in ("auto", "always", "never"):
        raise ValueError(f"offline must be 'auto', 'always' or 'never', not {offline!r}")
    aircraft = _aircraft_cues(flight)
    parameter_set, scale = mda_settings(metadata)
    notes: list[str] = []
    logged = all(f"mda.{name}" in flight.signals for name in _MDA_OUTPUTS)
    if offline == "never" and not logged:
        missing = [f"mda.{n}" for n in _MDA_OUTPUTS if f"mda.{n}" not in flight.signals]
        raise MdaDataError(f"the log has no complete mda channel (missing {', '.join(missing[:6])}...)")
    if logged and offline != "always":
        outputs = {name: flight[f"mda.{name}"] for name in _MDA_OUTPUTS}
        limiting = flight.get("mda.limiting_active", 0.0)
        source = "logged (mda channel of the run log)"
    else:
        outputs, limiting = _run_offline(flight, parameter_set, scale)
        source = f"computed offline over the recorded flight (upset_mda.run_offline, set '{parameter_set}')"
    force_scale, rate_scale, software_limit = _gains(parameter_set, scale, notes)
    felt = {c: outputs[f"felt_{c}"] for c in (*FORCE_CHANNELS, *RATE_CHANNELS)}
    return MdaTrace(flight.time, aircraft, felt, outputs, np.asarray(limiting, dtype=float) > 0.5,
                    force_scale, rate_scale, parameter_set, source, software_limit, notes)


def _run_offline(flight: Flight, parameter_set: str, scale: float | None):
    offline = _import_upset_mda().offline
    psi = flight.get("eom.psi", 0.0)
    result = offline.run_offline(flight.time, flight["eom.fx_pilot"], flight["eom.fy_pilot"],
                                 flight["eom.fz_pilot"], flight["eom.p"], flight["eom.q"], flight["eom.r"],
                                 flight["eom.phi"], flight["eom.theta"], np.nan_to_num(psi),
                                 parameter_set=parameter_set, scale=scale)
    return {name: np.asarray(result[name], dtype=float) for name in _MDA_OUTPUTS}, result["limiting_active"]


# -- figures ---------------------------------------------------------------------------------
def _shade_limiting(ax, trace: MdaTrace) -> None:
    for start, end in limiting_intervals(trace.time, trace.limiting):
        ax.axvspan(start, end, color=LIMIT_COLOUR, alpha=0.25, lw=0)


def _limit_handle(trace: MdaTrace) -> list:
    share = 100.0 * trace.limiting_fraction
    return [Patch(color=LIMIT_COLOUR, alpha=0.25, label=f"actuator limiter active ({share:.1f} % of time)")]


def _save(fig, path: Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _robust_limits(ax, aircraft: np.ndarray, felt: np.ndarray, unit: str) -> None:
    """Axis range from the aircraft signal and the bulk (0.5-99.5 %) of the felt one, so one-step
    spikes (limiter onsets) do not flatten the comparison; clipped peaks are written in the panel."""
    lo = min(float(np.min(aircraft)), float(np.percentile(felt, 0.5)))
    hi = max(float(np.max(aircraft)), float(np.percentile(felt, 99.5)))
    pad = 0.1 * max(hi - lo, 1e-3)
    lo, hi = lo - pad, hi + pad
    if felt.min() < lo or felt.max() > hi:
        ax.set_ylim(lo, hi)
        ax.text(0.99, 0.03, f"MDA curve beyond the axis: its range is {felt.min():.3g} .. "
                f"{felt.max():.3g} {unit}",
                transform=ax.transAxes, ha="right", va="bottom", fontsize=7, color=MDA_COLOUR,
                bbox=dict(facecolor="white", edgecolor="none", alpha=0.8, pad=1.0))


def _cue_figure(trace: MdaTrace, channels: tuple[str, ...], factor: float, unit: str,
                path: Path, title: str, panel: str) -> Path:
    fig, axes = plt.subplots(3, 1, figsize=(9, 7.2), sharex=True)
    for ax, channel in zip(axes, channels, strict=True):
        _shade_limiting(ax, trace)
        ax.plot(trace.time, trace.aircraft[channel] * factor, color=AIRCRAFT_COLOUR, lw=1.1,
                label="aircraft motion (at the pilot)")
        ax.plot(trace.time, trace.unscaled_felt(channel) * factor, color=MDA_COLOUR, lw=1.0,
                label="classical MDA, felt at the pilot's head / scale")
        ax.set_ylabel(f"{channel} [{unit}]")
        ax.grid(True, lw=0.3)
        _robust_limits(ax, trace.aircraft[channel] * factor, trace.unscaled_felt(channel) * factor, unit)
        enforce_min_span(ax, f"[{unit}]")
    axes[-1].set_xlabel("time [s]")
    handles, _ = axes[0].get_legend_handles_labels()
    if trace.limiting.any():
        handles += _limit_handle(trace)
    axes[0].legend(handles=handles, fontsize=8, loc="best")
    gains = trace.force_scale if channels == FORCE_CHANNELS else trace.rate_scale
    gain_text = ", ".join(f"{g:g}" for g in gains) if len(set(gains)) > 1 else f"{gains[0]:g}"
    note = (f"Note: MDA outputs are divided by the scale factor ({gain_text})"
            + ("; fz as -g + (felt fz + g) / scale, since the MDA scales the deviation from 1 g"
               if channels == FORCE_CHANNELS else "")
            + f". MDA set '{trace.parameter_set}', {trace.source.split(' (')[0]}.")
    fig.suptitle(f"{title}\n({panel}", fontsize=11)
    fig.text(0.01, 0.005, textwrap.fill(note, 150), fontsize=7, ha="left", va="bottom")
    fig.tight_layout(rect=(0, 0.045, 1, 1))
    return _save(fig, path)


def specific_force_figure(trace: MdaTrace, path: Path, title: str) -> Path:
    """Thesis fig 4.8(a): aircraft against MDA specific forces fx fy fz [m/s2], body axes."""
    return _cue_figure(trace, FORCE_CHANNELS, 1.0, "m/s²", path, title, "a) specific forces at the pilot")


def rate_figure(trace: MdaTrace, path: Path, title: str) -> Path:
    """Thesis fig 4.8(b): aircraft against MDA body rates p q r [deg/s]."""
    return _cue_figure(trace, RATE_CHANNELS, RAD_TO_DEG, "deg/s", path, title, "b) body angular rates")


def tilt_figure(trace: MdaTrace, path: Path, title: str) -> Path:
    """Thesis fig 4.8(c): platform roll and pitch, total against high-pass and tilt parts, and rates."""
    out = trace.outputs
    parts = (("φ roll", out["plat_phi"], out["roll_hp"], out["roll_tilt"]),
             ("θ pitch", out["plat_theta"], out["pitch_hp"], out["pitch_tilt"]))
    fig, axes = plt.subplots(4, 1, figsize=(9, 8.5), sharex=True)
    styles = (("MDA total", "k", "-", 1.3), ("high-pass filter", "tab:green", "--", 1.0),
              ("tilt coordination", "tab:purple", "-.", 1.0))
    for row, (label, *signals) in enumerate(parts):
        for ax, derivative in ((axes[row], False), (axes[row + 2], True)):
            _shade_limiting(ax, trace)
            for (name, colour, style, width), values in zip(styles, signals, strict=True):
                shown = np.gradient(values, trace.time) if derivative and trace.time.size > 1 else values
                ax.plot(trace.time, shown * RAD_TO_DEG, color=colour, ls=style, lw=width, label=name)
            symbol = label.split()[0]
            ax.set_ylabel(f"d{symbol}/dt [deg/s]" if derivative else f"{label} [deg]")
            enforce_min_span(ax, "[deg/s]" if derivative else "[deg]")
            ax.grid(True, lw=0.3)
    axes[-1].set_xlabel("time [s]")
    handles, _ = axes[0].get_legend_handles_labels()
    if trace.limiting.any():
        handles += _limit_handle(trace)
    axes[0].legend(handles=handles, fontsize=8, loc="best", ncol=2)
    fig.suptitle(f"{title}\n(c) platform roll and pitch: high-pass against tilt coordination",
                 fontsize=11)
    fig.text(0.01, 0.005, "Tilt-coordination rate limited to 3 deg/s by the MDA; rates are numerical "
             "derivatives of the logged angles.", fontsize=7, ha="left", va="bottom")
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    return _save(fig, path)


def actuator_figure(trace: MdaTrace, path: Path, title: str, travel: float = ACTUATOR_TRAVEL) -> Path:
    """Thesis fig 4.8(d): the six actuator extensions from mid-stroke [m] with the +-travel drawn.

    The software limit the MDA holds the legs to (travel minus margin, when known) is dotted."""
    fig, axes = plt.subplots(3, 2, figsize=(10, 7.2), sharex=True, sharey=True)
    for ax, name in zip(axes.flat, LEG_NAMES, strict=True):
        _shade_limiting(ax, trace)
        ax.plot(trace.time, trace.outputs[name], color="k", lw=1.0, label="extension")
        for sign in (1.0, -1.0):
            ax.axhline(sign * travel, color="tab:red", ls="--", lw=1.0,
                       label=f"actuator travel limit ±{travel:g} m" if sign > 0 else None)
            if trace.software_limit is not None and trace.software_limit < travel:
                ax.axhline(sign * trace.software_limit, color="tab:red", ls=":", lw=0.9,
                           label=f"software limit ±{trace.software_limit:.3f} m" if sign > 0 else None)
        ax.set_ylabel(f"L{name[-1]} [m]")
        ax.set_ylim(-1.15 * travel, 1.15 * travel)
        ax.grid(True, lw=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    handles, _ = axes[0, 0].get_legend_handles_labels()
    if trace.limiting.any():
        handles += _limit_handle(trace)
    peak = max(float(np.max(np.abs(trace.outputs[n]))) for n in LEG_NAMES)
    fig.suptitle(f"{title}\n(d) actuator extensions from mid-stroke (peak |L| {peak:.3f} m)",
                 fontsize=11)
    fig.legend(handles=handles, fontsize=8, loc="lower center", ncol=len(handles))
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    return _save(fig, path)


def mda_figures(trace: MdaTrace, out_dir: Path, title: str, stem: str = "mda") -> dict[str, Path]:
    """All four figures of thesis fig 4.8 as ``<stem>_forces.png`` ... in ``out_dir``."""
    out_dir = Path(out_dir)
    return {
        "specific forces": specific_force_figure(trace, out_dir / f"{stem}_forces.png", title),
        "angular rates": rate_figure(trace, out_dir / f"{stem}_rates.png", title),
        "high-pass and tilt": tilt_figure(trace, out_dir / f"{stem}_tilt.png", title),
        "actuator extensions": actuator_figure(trace, out_dir / f"{stem}_actuators.png", title),
    }
