"""Figures in the style of the thesis: time histories (figs 4.1-4.6) and QLC envelopes (fig 4.7).

Shown in the display units of :mod:`analysis.display_units` (deg, deg/s, kt, m, g); the data stay
SI everywhere else.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from analysis.display_units import display_unit, unit_label  # noqa: E402
from analysis.flight import Flight  # noqa: E402
from analysis.qlc import QlcLimits, QlcResult  # noqa: E402
from analysis.unit_packages import import_unit_module  # noqa: E402


def _panel(signal: str, name: str, si_unit: str) -> tuple[str, str, float]:
    """(signal, axis label, display factor) of a panel in the display units of analysis.display_units."""
    return signal, unit_label(name, si_unit), display_unit(si_unit).factor


#: (signal, axis label, display factor) per panel, in the order of thesis figs 4.1-4.6, then the
#: wind the atmosphere applied (turbulence, microburst: what the pilot flew through).
TIME_HISTORY_PANELS: tuple[tuple[str, str, float], ...] = (
    _panel("altitude", "altitude", "m"),
    _panel("V_tas", "V TAS", "m/s"),
    _panel("alpha", "alpha", "rad"),
    _panel("beta", "beta", "rad"),
    _panel("p", "p", "rad/s"),
    _panel("q", "q", "rad/s"),
    _panel("r", "r", "rad/s"),
    _panel("phi", "roll phi", "rad"),
    _panel("theta", "pitch theta", "rad"),
    _panel("nx", "nx", "g"),
    _panel("ny", "ny", "g"),
    _panel("nz", "nz", "g"),
    _panel("controls.elevator", "elevator", "rad"),
    _panel("controls.stabilizer", "stabilizer", "rad"),
    _panel("controls.aileron_left_inboard", "left inboard aileron", "rad"),
    _panel("controls.rudder", "rudder", "rad"),
    _panel("pilot.throttle_1", "throttle 1 / 4", "0-1"),
    ("pilot.phase", "pilot phase", 1.0),
    _panel("atmosphere.wind_u", "body-x wind, - = headwind", "m/s"),
    _panel("atmosphere.wind_v", "body-y wind", "m/s"),
    _panel("atmosphere.wind_down", "wind down, + = downdraft", "m/s"),
)


#: Smallest y-axis span per display unit: a signal that stays within round-off of a constant
#: (1e-17 deg of sideslip in a wings-level run) is drawn flat instead of filling the panel.
MIN_SPAN: dict[str, float] = {"[deg]": 1.0, "[deg/s]": 1.0, "[g]": 0.05, "[kt]": 5.0,
                              "[0-1]": 0.1, "[m/s²]": 0.5, "[m]": 0.05, "phase": 1.0}


def enforce_min_span(ax, label: str) -> None:
    """Widen the y-axis of ``ax`` to the minimum span of the unit named at the end of ``label``."""
    span = next((v for unit, v in MIN_SPAN.items() if label.endswith(unit)), None)
    low, high = ax.get_ylim()
    if span is not None and high - low < span:
        middle = 0.5 * (low + high)
        ax.set_ylim(middle - 0.5 * span, middle + 0.5 * span)


def label_pilot_phases(ax) -> None:
    """Name the pilot's phases on the y axis (``upset_pilot.pilot.Phase``, the unit's own enum)."""
    try:
        phases = list(import_unit_module("pilot", "pilot").Phase)
    except ImportError:
        return
    ax.set_yticks([int(p) for p in phases], [p.name.lower().replace("_", " ") for p in phases], fontsize=6)
    ax.set_ylim(-0.5, len(phases) - 0.5)


def time_history_figure(flights: Sequence[tuple[str, Flight]], path: Path, title: str) -> Path:
    """Write a thesis-style time-history figure of one or more flights (label, flight) to ``path``."""
    columns = 3
    rows = math.ceil(len(TIME_HISTORY_PANELS) / columns)
    fig, axes = plt.subplots(rows, columns, figsize=(13, 2.0 * rows), sharex=True)
    for ax, (signal, label, factor) in zip(axes.flat, TIME_HISTORY_PANELS, strict=False):
        plotted = False
        for name, flight in flights:
            values = flight.get(signal)
            if np.all(np.isnan(values)):
                continue
            plotted = True
            ax.plot(flight.time, values * factor, lw=1.0, label=name)
            if signal == "pilot.throttle_1":
                ax.plot(flight.time, flight.get("pilot.throttle_4") * factor, lw=0.8, ls="--",
                        label=f"{name} (engine 4)")
                if len(flights) == 1:
                    ax.legend(["engine 1", "engine 4"], fontsize=6, loc="best")
        if plotted and signal == "pilot.phase":
            label_pilot_phases(ax)
        elif plotted:
            enforce_min_span(ax, label)
        else:
            ax.text(0.5, 0.5, f"'{signal}' not in the log", transform=ax.transAxes, ha="center",
                    va="center", fontsize=8, color="grey")
            ax.set_yticks([])
        ax.set_ylabel(label, fontsize=8)
        ax.grid(True, lw=0.3)
        ax.tick_params(labelsize=7)
    for ax in axes.flat[len(TIME_HISTORY_PANELS):]:
        ax.set_visible(False)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]", fontsize=8)
    if len(flights) > 1:
        axes.flat[0].legend(fontsize=7)
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def qlc_figure(results: Sequence[tuple[str, QlcResult]], path: Path, title: str,
               limits: QlcLimits | None = None) -> Path:
    """Write the five QLC envelopes (thesis fig 4.7) with the boundary at 1 drawn.

    Each panel title says which flights exceed it; one legend below the panels names the flights.
    With ``limits`` (those the results were computed with) the structural-integrity panel also
    shows its real boundary: the FAR 25.337 load band and the accelerated stall n = (V/Vs)^2."""
    fig, axes = plt.subplots(1, 5, figsize=(17, 4.2))
    single = len(results) == 1
    for label, result in results:
        for ax, env in zip(axes, result.envelopes, strict=True):
            line, = ax.plot(env.x, env.y, lw=0.9, label="trajectory" if single else label)
            ax.plot(env.x[:1], env.y[:1], "o", ms=3, color=line.get_color())
    for index, (ax, env) in enumerate(zip(axes, results[0][1].envelopes, strict=True)):
        if env.name == "structural integrity" and limits is not None:
            x = np.linspace(0.0, 1.0, 101)
            stall = ((limits.stall_speed_eas + x * (limits.max_operating_speed_eas - limits.stall_speed_eas))
                     / limits.stall_speed_eas) ** 2
            top = np.minimum(stall, limits.nz_max)
            ax.plot(np.r_[x, 1.0, 0.0, 0.0], np.r_[top, limits.nz_min, limits.nz_min, top[0]],
                    "k--", lw=0.8, label="boundary")
        elif env.name == "structural integrity":
            ax.plot([0, 1, 1, 0, 0], [-1, -1, 2.5, 2.5, -1], "k--", lw=0.8, label="boundary")
        else:
            ax.plot([-1, 1, 1, -1, -1], [-1, -1, 1, 1, -1], "k--", lw=0.8, label="boundary")
        ax.axhline(0, color="grey", lw=0.4)
        ax.axvline(0, color="grey", lw=0.4)
        exceeded = [label for label, r in results if r.envelopes[index].exceeded]
        if single:
            status = "EXCEEDED" if exceeded else "inside"
        else:
            status = f"exceeded by {len(exceeded)} of {len(results)}"
        ax.set_title(f"{env.name}\n{status}", fontsize=9, color="tab:red" if exceeded else "black")
        ax.set_xlabel(env.x_label, fontsize=8)
        ax.set_ylabel(env.y_label, fontsize=8)
        ax.tick_params(labelsize=7)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, fontsize=7, loc="lower right", ncol=min(len(labels), 6))
    verdicts = ", ".join(f"{'' if single else label + ': '}{r.count} of 5"
                         f"{' (loss of control)' if r.loss_of_control else ''}" for label, r in results)
    fig.suptitle(f"{title} — QLC envelopes exceeded: {verdicts}", fontsize=10)
    fig.text(0.01, 0.01, "Normalised coordinates, boundary at 1 (dashed); a dot marks the start of "
             "each trajectory. Dynamic control envelopes: exceeded when |rate| > its limit.",
             fontsize=7, ha="left", va="bottom")
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
