"""Self-contained HTML reports of a run and of a campaign, and the ``upset report`` command.

Run report (:func:`write_run_report`): one HTML file, plotly.js and every image embedded:

1. summary (``Flight.summary().as_display()``, run status);
2. time histories: interactive (plotly, ``analysis.interactive``: zoom, hover, one linked time
   axis, upset onset and recovery marked), and the thesis-style PNG (figs 4.1-4.6,
   ``analysis.figures.time_history_figure``) below it;
3. QLC envelopes (thesis fig 4.7, ``analysis.figures.qlc_figure``) and the per-envelope table;
4. motion cueing (thesis figs 4.8/4.9, ``analysis.mda_figures``) and the cueing metrics of
   ``analysis.cueing`` (per channel false and missing cues, RMS and peak error, correlation, lag,
   jerkiness; limiting fraction);
5. scenario, trim and unit parameters from the log metadata, in display units with a unit column;
6. provenance (system, components with FMU file and GUID, package versions, log file digest, how
   the master's initialization ended).

Every value a person reads is in the display units of :mod:`analysis.display_units`.

A section that cannot be built (a signal missing from the log) is shown with the reason instead of
failing the whole page, unless ``strict=True``. Campaign report (:func:`write_campaign_report`): a
summary, the runs' time histories overlaid and coloured by the swept parameter, histograms of the
metrics, the results table (one row per run, units in the column names) and every figure found
beside it.

Command line (``upset report``, :func:`report_main`)::

    upset report RUN.mcap [--out FILE.html] [--csv DIR] [--parquet DIR] [--mda auto|logged|offline]
    upset report CAMPAIGN_DIR|RESULTS.parquet [--out FILE.html] [--csv DIR] [--parquet DIR] [--run-reports]
"""

from __future__ import annotations

import argparse
import ast
import base64
import datetime as _dt
import hashlib
import html
import json
import math
import os
import sys
import tempfile
import traceback
import warnings
import xml.etree.ElementTree as ElementTree
import zipfile
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

import numpy as np
import pandas as pd

from analysis import cueing, interactive
from analysis.display_units import display_unit, to_display, unit_label
from analysis.figures import qlc_figure, time_history_figure
from analysis.flight import DEFAULT_QLC_LIMITS, Flight
from analysis.mda_figures import (
    FORCE_CHANNELS,
    RATE_CHANNELS,
    MdaTrace,
    mda_figures,
    mda_trace,
)
from analysis.qlc import opposing_fraction
from analysis.recovery import RecoveryCriteria
from master.logging import (
    INITIALIZATION_METADATA_NAME,
    LogDamageWarning,
    LogError,
    export_csv,
    export_parquet,
    read_log,
    read_metadata,
    read_metadata_record,
)

#: Section ids of the run report, in page order (tests check every one is present).
RUN_SECTIONS = ("summary", "time-histories", "qlc", "motion-cueing", "scenario", "provenance")
CAMPAIGN_SECTIONS = ("campaign-summary", "campaign-time-histories", "campaign-histograms", "runs",
                     "campaign-figures")
#: Runs of a campaign whose logs are overlaid in its time histories, at most.
MAX_OVERLAID_RUNS = 60
#: Metadata keys shown under "scenario and parameters" (the rest goes to provenance).
SCENARIO_KEYS = ("scenario", "scenario_file", "seed", "step", "duration", "initial", "recovery",
                 "timetables", "events")
PROVENANCE_KEYS = ("system", "system_file", "schedule", "components", "versions", "log_encoding",
                   "status", "messages", "end_time", "error", "stopped", "interrupted", "terminated")
RESULTS_FILE_NAMES = ("results.parquet", "campaign.parquet", "runs.parquet")
_IMAGE_SUFFIXES = {".png": "image/png", ".svg": "image/svg+xml", ".jpg": "image/jpeg", ".jpeg": "image/jpeg"}
_OFFLINE_MODES = {"auto": "auto", "logged": "never", "offline": "always"}

_STYLE = """
body { font-family: sans-serif; margin: 1.5em auto; max-width: 1200px; color: #222; }
h1 { font-size: 1.5em; } h2 { border-bottom: 1px solid #ccc; padding-bottom: .2em; margin-top: 1.6em; }
table { border-collapse: collapse; margin: .5em 0 1em; font-size: .9em; }
th, td { border: 1px solid #ccc; padding: .25em .6em; text-align: left; vertical-align: top; }
th { background: #f0f0f0; } td.num { text-align: right; font-family: monospace; }
img { max-width: 100%; border: 1px solid #ddd; margin: .4em 0; }
.note { color: #555; font-size: .9em; } .warn { color: #a40000; }
pre { background: #f7f7f7; padding: .5em; overflow-x: auto; font-size: .8em; max-height: 20em; }
nav a { margin-right: 1em; }
"""


class ReportError(RuntimeError):
    """A report cannot be written; the message names the file or the missing piece."""


class NoAircraftStateError(ReportError):
    """The log holds no aircraft state (an ``eom`` channel): it is a log, but not of a flight."""


# -- HTML helpers ------------------------------------------------------------------------------
def _esc(value: object) -> str:
    return html.escape(str(value), quote=True)


def _format(value: object) -> str:
    """A table cell: floats with 4 significant digits, NaN as an en dash, the rest as text."""
    if isinstance(value, bool | np.bool_):
        return "yes" if value else "no"
    if isinstance(value, float | np.floating):
        return "–" if not math.isfinite(float(value)) else f"{float(value):.4g}"
    if isinstance(value, int | np.integer):
        return str(int(value))
    return _esc(value)


@dataclass(frozen=True)
class Link:
    """A table cell that links to another file (relative ``href``)."""

    text: str
    href: str


def _cell(value: object) -> str:
    if isinstance(value, Link):
        return f'<td><a href="{_esc(value.href)}">{_esc(value.text)}</a></td>'
    numeric = isinstance(value, int | float | np.integer | np.floating) and not isinstance(value, bool)
    return f'<td class="num">{_format(value)}</td>' if numeric else f"<td>{_format(value)}</td>"


def html_table(rows: Sequence[Mapping[str, object]], columns: Sequence[str] | None = None) -> str:
    """An HTML table of dict rows (columns: given, or the keys of the first row)."""
    if not rows:
        return '<p class="note">(no rows)</p>'
    columns = list(columns or rows[0].keys())
    head = "".join(f"<th>{_esc(c)}</th>" for c in columns)
    body = "".join("<tr>" + "".join(_cell(row.get(c, "")) for c in columns) + "</tr>" for row in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def key_value_table(items: Mapping[str, object]) -> str:
    """A two-column table (key, value)."""
    if not items:
        return '<p class="note">(none)</p>'
    body = "".join(f"<tr><th>{_esc(k)}</th>{_cell(v)}</tr>" for k, v in items.items())
    return f"<table><tbody>{body}</tbody></table>"


def embedded_image(path: Path, alt: str) -> str:
    """An ``<img>`` with the file's bytes inline as a base64 data URI (the page stays one file)."""
    path = Path(path)
    mime = _IMAGE_SUFFIXES.get(path.suffix.lower(), "application/octet-stream")
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    return f'<img src="data:{mime};base64,{data}" alt="{_esc(alt)}">'


def _page(title: str, sections: Iterable[tuple[str, str, str]], subtitle: str = "", head: str = "") -> str:
    sections = list(sections)
    nav = "".join(f'<a href="#{sid}">{_esc(heading)}</a>' for sid, heading, _ in sections)
    parts = [f'<section id="{sid}"><h2>{_esc(heading)}</h2>\n{body}\n</section>'
             for sid, heading, body in sections]
    generated = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
    return (f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
            f"<title>{_esc(title)}</title><style>{_STYLE}</style>{head}</head><body>"
            f"<h1>{_esc(title)}</h1><p class=\"note\">{_esc(subtitle)} Report written {generated} "
            f"by analysis.report.</p><nav>{nav}</nav>\n" + "\n".join(parts) + "\n</body></html>\n")


# -- run report --------------------------------------------------------------------------------
@dataclass
class _Section:
    sid: str
    heading: str
    body: str = ""
    problems: list[str] = field(default_factory=list)


def _guarded(section: _Section, strict: bool, build: Callable[[], str]) -> _Section:
    """Run ``build`` for a section; on an error show it in the section (or raise when strict)."""
    try:
        section.body = build()
    except Exception as exc:
        if strict:
            raise
        reason = f"{type(exc).__name__}: {exc}"
        section.problems.append(reason)
        section.body = (f'<p class="warn">This section could not be built: {_esc(reason)}</p>'
                        f"<pre>{_esc(traceback.format_exc(limit=4))}</pre>")
    return section


def _json_or_text(text: str) -> object:
    try:
        return json.loads(text)
    except (TypeError, ValueError):
        return text


@cache
def fmu_variable_units(fmu_path: str) -> dict[str, str]:
    """Variable name -> unit of the Real variables of an FMU's modelDescription ({} if unreadable)."""
    try:
        with zipfile.ZipFile(fmu_path) as archive:
            root = ElementTree.fromstring(archive.read("modelDescription.xml"))
    except (OSError, KeyError, zipfile.BadZipFile, ElementTree.ParseError):
        return {}
    units = {}
    for variable in root.iter("ScalarVariable"):
        real = variable.find("Real")
        if real is not None and real.get("unit"):
            units[variable.get("name", "")] = real.get("unit", "")
    return units


def _component_units(metadata: Mapping[str, str]) -> dict[str, dict[str, str]]:
    """Units of every component's variables, from the FMU files named in the ``components`` metadata."""
    components = _json_or_text(metadata.get("components", "{}"))
    if not isinstance(components, dict):
        return {}
    return {name: fmu_variable_units(str(info.get("fmu", ""))) for name, info in components.items()
            if isinstance(info, dict)}


def _displayed(value: object, si_unit: str) -> tuple[object, str]:
    """A parameter value and its unit for the table: numbers converted to the display unit."""
    if isinstance(value, bool) or not isinstance(value, int | float) or not si_unit:
        return value, si_unit
    return to_display(float(value), si_unit)


def _parameter_rows(metadata: Mapping[str, str]) -> list[dict[str, object]]:
    """``parameters`` metadata (JSON ``{component: {variable: value}}``) as table rows in display
    units, with the unit each FMU declares (blank when the FMU is not at hand or declares none)."""
    parsed = _json_or_text(metadata.get("parameters", "{}"))
    if not isinstance(parsed, dict):
        return [dict(component="?", variable="parameters", value=str(parsed), unit="")]
    units = _component_units(metadata)
    rows = []
    for component, values in sorted(parsed.items()):
        if not isinstance(values, dict):
            continue
        for variable, value in sorted(values.items()):
            shown, unit = _displayed(value, units.get(component, {}).get(variable, ""))
            rows.append(dict(component=component, variable=variable, value=shown, unit=unit))
    return rows


def run_criteria(metadata: Mapping[str, str]) -> tuple[RecoveryCriteria, str]:
    """The recovery criteria of the run (the scenario's ``recovery`` metadata when
    ``RecoveryCriteria`` understands it, else the defaults) and a note saying which were used."""
    text = metadata.get("recovery", "")
    if not text:
        return RecoveryCriteria(), "RecoveryCriteria defaults (no recovery criteria in the log)"
    try:
        values = ast.literal_eval(text) if not text.lstrip().startswith("{\"") else json.loads(text)
        return RecoveryCriteria.from_mapping(dict(values)), "the scenario's [recovery] criteria"
    except (ValueError, SyntaxError, TypeError) as exc:
        return RecoveryCriteria(), ("RecoveryCriteria defaults: the scenario's [recovery] table was not "
                                    f"used ({exc})")


def _summary_section(flight: Flight, metadata: Mapping[str, str], log_path: Path) -> str:
    display = {"scenario": metadata.get("scenario", log_path.stem),
               "run status": metadata.get("status", "?")}
    if metadata.get("error"):
        display["error"] = metadata["error"]
    for key in ("stopped", "interrupted", "terminated"):  # a [[stop]], a signal, a unit ended it early
        if metadata.get(key):
            display[key] = metadata[key]
    display["simulated time"] = (f"{flight.time[0]:.2f} .. {flight.time[-1]:.2f} s "
                                 f"({flight.time.size} samples)")
    criteria, note = run_criteria(metadata)
    display.update(flight.summary(criteria).as_display())
    return key_value_table(display) + (f'<p class="note">Recovery judged by analysis.recovery with '
                                       f"{_esc(note)}.</p>")


def _readable(text: str) -> str:
    """A metadata value written as JSON or a Python literal, shown as ``key = value; ...`` with
    numbers to 4 significant digits; anything else as it is."""
    value: object = text
    for parse in (json.loads, ast.literal_eval):
        try:
            value = parse(text)
            break
        except (ValueError, SyntaxError, TypeError, MemoryError, RecursionError):
            continue

    def show(item: object) -> str:
        if isinstance(item, bool):
            return str(item)
        if isinstance(item, float):
            return f"{item:.4g}"
        if isinstance(item, dict):
            return "; ".join(f"{k} = {show(v)}" for k, v in item.items())
        if isinstance(item, list | tuple):
            return "[" + ", ".join(show(v) for v in item) + "]"
        return str(item)

    return show(value) if isinstance(value, dict | list | tuple) else text


def _scenario_section(metadata: Mapping[str, str]) -> str:
    shown = {k: _readable(metadata[k]) for k in SCENARIO_KEYS if k in metadata}
    trim = {k: v for k, v in metadata.items() if k.lower().startswith("trim")}
    parts = ["<h3>Scenario</h3>", key_value_table(shown),
             '<p class="note">Scenario values in SI units (m, m/s, rad, kg, s) as the runner logs them; '
             "the unit parameters below in display units.</p>",
             "<h3>Trim</h3>"]
    if trim:
        parts.append(key_value_table({k: _readable(v) for k, v in trim.items()}))
    else:
        parts.append('<p class="note">No trim record in the log metadata (keys starting with '
                     "'trim'); the initial state above is what the run started from.</p>")
    parts += ["<h3>Unit parameters</h3>", html_table(_parameter_rows(metadata),
                                                     ["component", "variable", "value", "unit"])]
    return "\n".join(parts)


def _file_digest(path: Path) -> str:
    """sha256 of a file's bytes, in hex."""
    with open(path, "rb") as stream:
        return hashlib.file_digest(stream, "sha256").hexdigest()


def _provenance_section(metadata: Mapping[str, str], log_path: Path,
                        tables: Mapping[str, pd.DataFrame]) -> str:
    items: dict[str, object] = {"log file": str(log_path), "log size": f"{log_path.stat().st_size} bytes",
                                "log sha256": _file_digest(log_path)}
    for key in PROVENANCE_KEYS:
        if key in metadata and key not in ("components", "versions"):
            items[key] = metadata[key]
    versions = _json_or_text(metadata.get("versions", "{}"))
    versions = dict(versions) if isinstance(versions, dict) else {}
    versions.update({k.split(".", 1)[1]: v for k, v in metadata.items() if k.startswith("version.")})
    components = _json_or_text(metadata.get("components", "{}"))
    component_rows = [dict(component=name, fmu=info.get("fmu", ""), guid=info.get("guid", ""),
                           logged=f"{len(tables[name])} samples, {tables[name].shape[1] - 1} variables"
                           if name in tables else "not logged")
                      for name, info in sorted(components.items()) if isinstance(info, dict)] \
        if isinstance(components, dict) else []
    if not component_rows:
        component_rows = [dict(component=name, fmu="", guid="",
                               logged=f"{len(frame)} samples, {frame.shape[1] - 1} variables")
                          for name, frame in sorted(tables.items())]
    other = {k: v for k, v in metadata.items()
             if k not in SCENARIO_KEYS and k not in PROVENANCE_KEYS and k != "parameters"
             and not k.startswith("version.") and not k.lower().startswith("trim")}
    parts = [key_value_table(items), "<h3>Components</h3>",
             html_table(component_rows, ["component", "fmu", "guid", "logged"]),
             "<h3>Package versions</h3>", key_value_table(dict(sorted(versions.items())))]
    initialization = read_metadata_record(log_path, INITIALIZATION_METADATA_NAME)
    if initialization is not None:   # the master's record: sweeps, settled, the value that moved most
        parts += ["<h3>Initialization</h3>", key_value_table(initialization)]
    if other:
        parts += ["<h3>Other metadata</h3>", key_value_table(dict(sorted(other.items())))]
    return "\n".join(parts)


def _time_history_section(flight: Flight, metadata: Mapping[str, str], title: str, figure_dir: Path) -> str:
    """The interactive time histories (onset and recovery marked) and the thesis-style PNG."""
    summary = flight.summary(run_criteria(metadata)[0])
    recovery = summary.recovery_time if summary.recovered else math.nan
    figure = interactive.time_history_figure([(title, flight)], title, onset=summary.upset_onset,
                                             recovery=recovery)
    path = time_history_figure([(title, flight)], figure_dir / "time_history.png", title)
    return (interactive.figure_html(figure, "time-history-plot")
            + '<p class="note">Drag to zoom (every panel follows the time axis), double-click to reset; '
              "hover for values. Display units: deg, deg/s, kt, m, g; dashed lines: upset onset and "
              "recovery. Traces are decimated for display to at most 2,000 points keeping each "
              "interval's minimum and maximum; the log keeps every sample. Panels whose signal is not "
              "in the log are left empty.</p>"
            + "<details><summary>Thesis-style figure (PNG, figs 4.1-4.6)</summary>"
            + embedded_image(path, "time histories") + "</details>")


def _qlc_section(flight: Flight, title: str, figure_dir: Path) -> str:
    result = flight.qlc(DEFAULT_QLC_LIMITS)
    path = qlc_figure([(title, result)], figure_dir / "qlc.png", title, limits=DEFAULT_QLC_LIMITS)
    rows = result.table()
    for row, env in zip(rows, result.envelopes, strict=True):
        row["opposing control (fraction of time)"] = (opposing_fraction(env)
                                                      if env.name.startswith("dynamic") else math.nan)
    verdict = (f"{result.count} of 5 envelopes exceeded: "
               + ("<strong>loss of control</strong> (three or more, Wilborn and Foster)"
                  if result.loss_of_control else "not a loss of control (fewer than three)"))
    return (f"<p>{verdict}</p>" + embedded_image(path, "QLC envelopes") + html_table(rows)
            + '<p class="note">Boundaries at 1 in normalised coordinates (analysis.qlc.QlcLimits, '
              "thesis sec. 4.3 and footnote 14).</p>")


#: Below this fraction of the perception threshold the aircraft's high-frequency content is taken
#: as none, and the jerkiness ratio (HF felt / HF aircraft) is not shown: it would only measure
#: round-off of a smooth signal (ratios of 1e10 for a scripted flight).
JERKINESS_FLOOR = 1e-3


def _lag_text(lag: float, max_lag: float) -> object:
    """The lag [s], flagged when the cross-correlation peak sits at the edge of the searched range."""
    if math.isfinite(lag) and abs(lag) >= 0.99 * max_lag:
        return f"{lag:.2f} (search edge: no clear peak)"
    return lag


def _jerkiness_text(score) -> object:
    if score.hf_rms_aircraft < JERKINESS_FLOOR * score.threshold:
        return "aircraft has no HF content" if score.hf_rms_felt > 0.0 else math.nan
    return score.jerkiness


def cueing_metrics(trace: MdaTrace) -> tuple[list[dict[str, object]], dict[str, object]]:
    """Per-channel metrics rows and run-level figures from ``analysis.cueing``.

    Each channel is scored against what the MDA aims at: the aircraft cue times that axis' scale
    factor K (fz as its deviation from 1 g), felt cue as logged, thresholds of
    ``analysis.cueing.THRESHOLDS``.
    """
    rows: list[dict[str, object]] = []
    for channel in (*FORCE_CHANNELS, *RATE_CHANNELS):
        forces = channel in FORCE_CHANNELS
        gain = (trace.force_scale[FORCE_CHANNELS.index(channel)] if forces
                else trace.rate_scale[RATE_CHANNELS.index(channel)])
        aircraft = gain * cueing.channel_signal(channel, trace.aircraft[channel])
        felt = cueing.channel_signal(channel, trace.felt[channel])
        score = cueing.score_channel(trace.time, aircraft, felt, channel)
        factor, unit = (1.0, "m/s2") if forces else (180.0 / math.pi, "deg/s")
        rows.append({
            "channel": channel, "unit": unit, "threshold": score.threshold * factor,
            "false cues (reversed)": score.false_cues.count,
            "false cues duration [s]": score.false_cues.duration,
            "spurious cues": score.spurious_cues.count,
            "spurious duration [s]": score.spurious_cues.duration,
            "missing cues": score.missing_cues.count,
            "missing duration [s]": score.missing_cues.duration,
            "RMS error": score.rms_error * factor, "peak error": score.peak_error * factor,
            "RMS error / RMS aircraft": score.normalised_rms_error,
            "correlation": score.correlation, "lag [s]": _lag_text(score.lag, cueing.MAX_LAG_S),
            "HF RMS felt": score.hf_rms_felt * factor, "HF RMS aircraft": score.hf_rms_aircraft * factor,
            "jerkiness (HF felt / HF aircraft)": _jerkiness_text(score),
        })
    overall = {"fraction of time limiting": cueing.fraction_limiting(trace.time, trace.limiting),
               "jerkiness cut-off [Hz]": cueing.JERK_CUTOFF_HZ,
               "HF RMS": "RMS of the signal above the cut-off (display units of the channel)",
               "lag search range [s]": f"±{cueing.MAX_LAG_S:g}",
               "scored against": "aircraft cue x scale factor (fz: deviation from 1 g); "
                                 "lag > 0: the felt cue lags the aircraft's"}
    return rows, overall


def _motion_section(flight: Flight, metadata: Mapping[str, str], title: str, figure_dir: Path,
                    offline: str) -> str:
    trace = mda_trace(flight, metadata, offline=offline)
    figures = mda_figures(trace, figure_dir, title)
    rows, overall = cueing_metrics(trace)
    parts = [f'<p class="note">MDA outputs: {_esc(trace.source)}; parameter set '
             f"'{_esc(trace.parameter_set)}', force scale {trace.force_scale}, rate scale "
             f"{trace.rate_scale}.</p>"]
    parts += [f'<p class="warn">{_esc(n)}</p>' for n in trace.notes]
    parts += ["<h3>Cueing metrics</h3>", html_table(rows), key_value_table(overall)]
    for caption, path in figures.items():
        parts += [f"<h3>{_esc(caption)}</h3>", embedded_image(path, caption)]
    return "\n".join(parts)


def write_text_atomic(path: Path, text: str) -> None:
    """Write ``text`` to a temporary file beside ``path``, then rename it: a failed write never
    replaces an earlier complete file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_run_report(log_path: Path | str, out_path: Path | str, *, figure_dir: Path | str | None = None,
                     mda: str = "auto", strict: bool = False, shared_plotly: str | None = None) -> Path:
    """Write the self-contained HTML report of one run log (MCAP) to ``out_path``; returns it.

    ``figure_dir`` keeps the PNG figures (default: a temporary folder, removed after embedding);
    ``mda``: ``auto`` (logged mda channel, else the MDA run offline), ``logged`` or ``offline``;
    ``strict``: raise on the first section that fails instead of showing the error in the page;
    ``shared_plotly``: the page loads plotly.js from this path beside it (pages of one folder
    sharing one copy, :func:`analysis.interactive.write_plotly_js`) instead of embedding it.
    """
    log_path, out_path = Path(log_path), Path(out_path)
    if mda not in _OFFLINE_MODES:
        raise ReportError(f"mda mode {mda!r}: use one of {sorted(_OFFLINE_MODES)}")
    if not log_path.is_file():
        raise ReportError(f"run log {log_path} does not exist")
    tables = read_log(log_path)
    metadata = read_metadata(log_path)
    if "eom" not in tables or tables["eom"].empty:
        raise NoAircraftStateError(f"run log {log_path}: no 'eom' channel with samples "
                          f"(channels: {', '.join(sorted(tables)) or 'none'})")
    flight = Flight.from_log(tables)
    title = str(metadata.get("scenario") or log_path.stem)
    with tempfile.TemporaryDirectory(prefix="upset_report_") as scratch:
        figures = Path(figure_dir) if figure_dir is not None else Path(scratch)
        figures.mkdir(parents=True, exist_ok=True)
        builders: dict[str, tuple[str, Callable[[], str]]] = {
            "summary": ("Summary", lambda: _summary_section(flight, metadata, log_path)),
            "time-histories": ("Time histories",
                               lambda: _time_history_section(flight, metadata, title, figures)),
            "qlc": ("Quantitative loss-of-control criteria",
                    lambda: _qlc_section(flight, title, figures)),
            "motion-cueing": ("Motion cueing", lambda: _motion_section(
                flight, metadata, title, figures, _OFFLINE_MODES[mda])),
            "scenario": ("Scenario, trim and parameters", lambda: _scenario_section(metadata)),
            "provenance": ("Provenance", lambda: _provenance_section(metadata, log_path, tables)),
        }
        sections = [_guarded(_Section(sid, heading), strict, build)
                    for sid, (heading, build) in builders.items()]
        page = _page(f"Run report: {title}", [(s.sid, s.heading, s.body) for s in sections],
                     subtitle=f"Log {log_path.name}, status {metadata.get('status', '?')}"
                     + (f"; the log is {metadata['damage']}: what precedes the damage is shown." if
                        metadata.get("damage") else "."),
                     head=interactive.plotly_script(shared_plotly))
    write_text_atomic(out_path, page)
    return out_path


# -- campaign report ---------------------------------------------------------------------------
def _campaign_figures(folder: Path, out_path: Path) -> list[Path]:
    found: list[Path] = []
    for where in (folder, folder / "figures"):
        if where.is_dir():
            found += sorted(p for p in where.iterdir()
                            if p.suffix.lower() in _IMAGE_SUFFIXES and p.resolve() != out_path.resolve())
    return found


#: The SI unit suffixes of results-table column names (master.campaign.results, upset.metrics).
UNIT_SUFFIXES = {"_rad": "rad", "_m": "m", "_g": "g", "_s": "s"}
#: Metric columns shown as histograms in the campaign report.
HISTOGRAM_COLUMNS = ("peak_alpha_rad", "max_bank_rad", "altitude_lost_m", "nz_max_g", "nz_min_g", "qlc_count")
_SPREAD_COLUMNS = ("peak_alpha_rad", "max_bank_rad", "altitude_lost_m", "nz_max_g", "qlc_count",
                   "mda_limiting_fraction")


def column_unit(column: str) -> tuple[str, str]:
    """A results-table column's quantity and SI unit from its suffix: ``("peak_alpha", "rad")`` for
    ``peak_alpha_rad``; ``(column, "")`` for a column without one."""
    for suffix, unit in UNIT_SUFFIXES.items():
        if column.endswith(suffix) and len(column) > len(suffix):
            return column[: -len(suffix)], unit
    return column, ""


def campaign_display(column: str) -> tuple[float, str]:
    """The factor from SI to display units and the header (``peak_alpha [deg]``) of a column."""
    quantity, unit = column_unit(column)
    if not unit:
        return 1.0, column
    return display_unit(unit).factor, unit_label(quantity, unit)


def _bool_count(frame: pd.DataFrame, column: str) -> str:
    values = frame[column].astype("boolean")
    known = int(values.notna().sum())
    hits = int(values.fillna(False).sum())
    return f"{hits} of {known} ({100.0 * hits / known:.0f} %)" if known else "no data"


def _campaign_summary(frame: pd.DataFrame, results: Path) -> dict[str, object]:
    summary: dict[str, object] = {"results table": str(results), "runs": len(frame)}
    if "status" in frame:
        for value, count in frame["status"].astype(str).value_counts().sort_index().items():
            summary[f"status {value}"] = int(count)
    if "error" in frame:
        errors = frame["error"].fillna("").astype(str).replace({"None": "", "nan": ""})
        summary["runs with an error"] = int((errors.str.len() > 0).sum())
    for column in ("success", "recovered", "loss_of_control"):
        if column in frame:
            summary[column] = _bool_count(frame, column)
    if "stopped" in frame:  # the reason of each run's [[stop]], e.g. "ground impact: eom.altitude ..."
        reasons = frame["stopped"].dropna().astype(str).map(lambda text: text.split(":", 1)[0].strip())
        counts = reasons[reasons != ""].value_counts()
        summary["stopped early"] = ", ".join(f"{n} {reason}" for reason, n in counts.items()) or "none"
    for column in _SPREAD_COLUMNS:
        if column in frame and pd.api.types.is_numeric_dtype(frame[column]):
            factor, header = campaign_display(column)
            values = pd.to_numeric(frame[column], errors="coerce").dropna() * factor
            if len(values):
                summary[f"{header} min / median / max"] = (
                    f"{values.min():.4g} / {values.median():.4g} / {values.max():.4g}")
    return summary


def _run_rows(frame: pd.DataFrame) -> tuple[list[dict[str, object]], list[str]]:
    """Rows of the runs table in display units, and the column headers."""
    display = {str(c): campaign_display(str(c)) for c in frame.columns}
    headers = [display[str(c)][1] for c in frame.columns]
    rows = []
    for record in frame.to_dict(orient="records"):
        row: dict[str, object] = {}
        for (column, value), header in zip(record.items(), headers, strict=True):
            if value is pd.NA or value is None:
                value = ""
            elif isinstance(value, np.ndarray):
                value = json.dumps(value.tolist(), default=str)
            elif isinstance(value, dict | list):
                value = json.dumps(value, default=str)
            elif column_unit(str(column))[1] and isinstance(value, int | float | np.number):
                value = float(value) * display[str(column)][0]
            row[header] = value
        rows.append(row)
    return rows, headers


def _write_run_reports(frame: pd.DataFrame, rows: list[dict[str, object]], headers: list[str],
                       out_path: Path) -> list[str]:
    """Write a run report per row whose log exists into ``<out dir>/run_reports/`` and add a
    ``report`` column linking to it; returns the headers with that column."""
    folder = out_path.parent / "run_reports"
    shared = interactive.write_plotly_js(folder)  # one copy of plotly.js for every run's page
    for record, row in zip(frame.to_dict(orient="records"), rows, strict=True):
        log = record.get("log_path")
        if not log or not isinstance(log, str) or not Path(log).is_file():
            row["report"] = "no log"
            continue
        name = f"{record.get('run_id') or Path(log).stem}.html"
        try:
            write_run_report(log, folder / name, shared_plotly=shared)
            row["report"] = Link(name, f"run_reports/{name}")
        except (ReportError, OSError, ValueError, KeyError) as exc:
            row["report"] = f"report failed: {exc}"
    return [*headers, "report"]


CAMPAIGN_PLAN_FILE = "campaign.json"  # written beside the table by master.campaign (name, targets)


def campaign_plan(folder: Path) -> dict:
    """The campaign's plan beside its results table (``campaign``: name, ``targets``), {} if absent."""
    try:
        plan = json.loads((folder / CAMPAIGN_PLAN_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    return plan if isinstance(plan, dict) else {}


def _swept_column(frame: pd.DataFrame, plan: Mapping[str, object]) -> str | None:
    """The first varied target with numbers in the table (the runs are coloured by it)."""
    targets = [str(t) for t in plan.get("targets", []) or []]
    known = {"run_id", "index", "grid_index", "sample", "status", "error", "log_path"}
    candidates = targets or [str(c) for c in frame.columns
                             if str(c) not in known and not column_unit(str(c))[1]]
    for column in candidates:
        if column in frame and pd.api.types.is_numeric_dtype(frame[column]) and frame[column].notna().any():
            return column
    return None


def _campaign_time_histories(frame: pd.DataFrame, swept: str | None, title: str) -> str:
    """The logged runs' time histories overlaid, coloured by the swept parameter."""
    if "log_path" not in frame:
        return '<p class="note">The results table has no log_path column.</p>'
    runs = [(record, Path(str(record["log_path"]))) for record in frame.to_dict(orient="records")
            if record.get("log_path") and Path(str(record["log_path"])).is_file()]
    if not runs:
        return '<p class="note">No run logs found (log_path) for the time histories.</p>'
    shown = runs[:MAX_OVERLAID_RUNS]
    flights, values = [], []
    for record, log in shown:
        tables = read_log(log)
        if "eom" in tables and not tables["eom"].empty:
            value = record.get(swept) if swept else record.get("index")
            flights.append((f"{record.get('run_id', log.stem)} ({swept} = {value})" if swept
                            else str(record.get("run_id", log.stem)), Flight.from_log(tables)))
            values.append(float(value) if isinstance(value, int | float | np.number) else math.nan)
    if not flights:
        return '<p class="note">No run log with an eom channel.</p>'
    colours = interactive.parameter_colours(values) if swept and np.isfinite(values).any() else None
    figure = interactive.time_history_figure(flights, f"{title}: time histories", colours=colours)
    if colours is not None:
        interactive.colour_bar(figure, values, swept)
    note = (f"{len(flights)} runs, coloured by <code>{_esc(swept)}</code>." if swept
            else f"{len(flights)} runs.")
    if len(runs) > len(shown):
        note += f" The first {len(shown)} of {len(runs)} logged runs are shown."
    return interactive.figure_html(figure, "campaign-time-history-plot") + f'<p class="note">{note}</p>'


def _campaign_histograms(frame: pd.DataFrame, title: str) -> str:
    """Histograms of the metric columns in display units; the counts are whole runs."""
    columns = []
    for name in HISTOGRAM_COLUMNS:
        if name in frame and pd.api.types.is_numeric_dtype(frame[name]):
            factor, header = campaign_display(name)
            columns.append((header, pd.to_numeric(frame[name], errors="coerce").to_numpy(float) * factor))
    if not columns:
        return '<p class="note">No numeric metric columns in the results table.</p>'
    figure = interactive.histogram_figure(columns, f"{title}: distributions over the runs")
    return interactive.figure_html(figure, "campaign-histogram-plot")


def write_campaign_report(results_parquet: Path | str, out_path: Path | str,
                          run_reports: bool = False) -> Path:
    """Write the HTML report of a campaign: its results table (a row per run) and the figures
    (PNG/SVG) found beside the table or in a ``figures/`` folder next to it; returns ``out_path``.

    ``run_reports``: also write each run's report (``run_reports/<run_id>.html`` next to the page)
    and link it from the table; the page itself then refers to those files."""
    results, out_path = Path(results_parquet), Path(out_path)
    if not results.is_file():
        raise ReportError(f"campaign results table {results} does not exist")
    try:
        frame = pd.read_parquet(results)
    except Exception as exc:
        raise ReportError(f"campaign results table {results}: {exc}") from exc
    figures = _campaign_figures(results.parent, out_path)
    figure_html = "\n".join(f"<h3>{_esc(p.name)}</h3>" + embedded_image(p, p.stem) for p in figures) \
        or '<p class="note">No campaign figures (PNG/SVG) beside the results table.</p>'
    rows, headers = _run_rows(frame)
    if run_reports:
        headers = _write_run_reports(frame, rows, headers, out_path)
    plan = campaign_plan(results.parent)
    name = str(plan.get("campaign") or results.parent.name)
    swept = _swept_column(frame, plan)
    sections = [
        ("campaign-summary", "Campaign summary", key_value_table(_campaign_summary(frame, results))),
        ("campaign-time-histories", "Time histories", _campaign_time_histories(frame, swept, name)),
        ("campaign-histograms", "Distributions", _campaign_histograms(frame, name)),
        ("runs", "Runs", html_table(rows, headers)),
        ("campaign-figures", "Campaign figures", figure_html),
    ]
    page = _page(f"Campaign report: {name}", sections, subtitle=f"{len(frame)} runs from {results.name}.",
                 head=interactive.plotly_script())
    out_path.parent.mkdir(parents=True, exist_ok=True)
    write_text_atomic(out_path, page)
    return out_path


def find_results_table(folder: Path) -> Path:
    """The campaign results Parquet file of a campaign folder."""
    for name in RESULTS_FILE_NAMES:
        if (folder / name).is_file():
            return folder / name
    candidates = sorted(folder.glob("*.parquet"))
    if len(candidates) == 1:
        return candidates[0]
    found = ", ".join(p.name for p in candidates) or "none"
    raise ReportError(f"campaign folder {folder}: expected one of {', '.join(RESULTS_FILE_NAMES)} "
                      f"(Parquet files found: {found})")


# -- exports and command line ------------------------------------------------------------------
def _run_report_and_exports(log_path: Path, args: argparse.Namespace) -> list[Path]:
    """The exports of any log, then its flight report; a log of no flight (no aircraft state) is
    exported only, with a note, when exports were asked for."""
    written = export_run(log_path, args.csv, args.parquet, csv_units=args.csv_units)
    try:
        page = write_run_report(log_path, args.out or log_path.with_suffix(".html"), figure_dir=args.figures,
                                mda=args.mda)
    except NoAircraftStateError as exc:
        if not written:
            raise
        print(f"upset report: {exc}: no flight report, the channels are exported", file=sys.stderr)
        return written
    return [page, *written]


def export_run(log_path: Path | str, csv_dir: Path | str | None = None,
               parquet_dir: Path | str | None = None, csv_units: bool = False) -> list[Path]:
    """One CSV and/or Parquet file per unit channel of a run log (``master.logging`` exports;
    ``csv_units``: CSV headers like ``alpha [rad]``; Parquet fields always carry their unit)."""
    files: list[Path] = []
    if csv_dir is not None:
        files += export_csv(log_path, csv_dir, units_in_header=csv_units)
    if parquet_dir is not None:
        files += export_parquet(log_path, parquet_dir)
    return files


def _export_results(results: Path, csv_dir: Path | None, parquet_dir: Path | None) -> list[Path]:
    frame = pd.read_parquet(results)
    files = []
    for folder, suffix in ((csv_dir, "csv"), (parquet_dir, "parquet")):
        if folder is None:
            continue
        folder.mkdir(parents=True, exist_ok=True)
        target = folder / f"{results.stem}.{suffix}"
        frame.to_csv(target, index=False) if suffix == "csv" else frame.to_parquet(target, index=False)
        files.append(target)
    return files


def make_report_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="upset report",
        description="Write a self-contained HTML report of a run log (.mcap) or of a campaign "
                    "(its folder or results .parquet); optionally export the data to CSV/Parquet.")
    parser.add_argument("target", type=Path, help="run log .mcap, campaign folder or results .parquet")
    parser.add_argument("--out", type=Path, help="HTML file (default: <log>.html beside the log, "
                                                 "or report.html in the campaign folder)")
    parser.add_argument("--csv", type=Path, metavar="DIR", help="also export to CSV files in DIR")
    parser.add_argument("--csv-units", action="store_true", help="CSV headers with units: 'alpha [rad]'")
    parser.add_argument("--parquet", type=Path, metavar="DIR", help="also export to Parquet files in DIR")
    parser.add_argument("--figures", type=Path, metavar="DIR", help="keep the run's PNG figures in DIR")
    parser.add_argument("--run-reports", action="store_true",
                        help="campaign: also write each run's report and link it from the table")
    parser.add_argument("--mda", choices=sorted(_OFFLINE_MODES), default="auto",
                        help="motion cueing from the logged mda channel, or the MDA run offline over "
                             "the recorded flight (auto: logged when present)")
    return parser


def report_main(argv: Sequence[str] | None = None) -> int:
    """``upset report``: returns 0 on success, 1 with a message on stderr when the input is wrong."""
    args = make_report_parser().parse_args(argv)
    target: Path = args.target
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", LogDamageWarning)
        code = _report(args, target)
    for warning in caught:
        if issubclass(warning.category, LogDamageWarning):
            print(f"upset report: warning: {warning.message}; the report and exports hold what was "
                  "salvaged", file=sys.stderr)
            break
    return code


def _report(args, target: Path) -> int:
    """``upset report`` once the arguments are parsed."""
    try:
        if target.is_dir() or target.suffix.lower() == ".parquet":
            results = find_results_table(target) if target.is_dir() else target
            out = args.out or results.parent / "report.html"
            written = [write_campaign_report(results, out, run_reports=args.run_reports)]
            if args.csv or args.parquet:
                written += _export_results(results, args.csv, args.parquet)
        else:
            written = _run_report_and_exports(target, args)
    except (ReportError, LogError, OSError, ValueError) as exc:
        print(f"upset report: {exc}", file=sys.stderr)
        return 1
    for path in written:
        print(path)
    return 0



if __name__ == "__main__":
    sys.exit(report_main())
