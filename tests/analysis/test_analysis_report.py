"""Run and campaign reports built from real co-simulation logs, the ``upset report`` command, exports.

The "real run" is a 16 s co-simulation through the project's master of two small pythonfmu units
(``report_test_units``: a scripted aircraft as component ``eom`` and a scripted pilot as
``pilot``) feeding the real ``Mda`` FMU, logged to MCAP by the runner. A second test uses the real
default system (all seven project FMUs) and skips with the reason when they are not built or the
system cannot start yet.
"""

from __future__ import annotations

import base64
import io
import re
from html.parser import HTMLParser
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest
from report_test_units import build_report_unit

from analysis.flight import Flight
from analysis.mda_figures import ACTUATOR_TRAVEL, limiting_intervals, mda_trace
from analysis.report import (
    CAMPAIGN_SECTIONS,
    RUN_SECTIONS,
    ReportError,
    report_main,
    write_campaign_report,
    write_run_report,
)
from master.logging import RunLogger, read_log, read_metadata
from master.runner import run_system
from master.ssp import Component, Connection, System

PROJECT_ROOT = Path(__file__).resolve().parents[2]
MDA_INPUTS = ("fx_pilot", "fy_pilot", "fz_pilot", "p", "q", "r", "phi", "theta", "psi")
RUN_METADATA = {"scenario": "report test upset", "initial": repr({"altitude": 3000.0, "airspeed": 150.0}),
                "recovery": repr({"hold_time": 5.0}), "trim": '{"stabilizer": -0.05, "alpha": 0.052}'}


@pytest.fixture(scope="module")
def run_log(tmp_path_factory, build_fmu) -> Path:
    """A 16 s co-simulation: scripted aircraft (eom) and pilot, real Mda FMU, logged to MCAP."""
    root = tmp_path_factory.mktemp("report_units")
    system = System("report_test")
    for component, unit in (("eom", "rptaircraft"), ("pilot", "rptpilot")):
        system.add_component(Component(component, str(build_report_unit(unit, root / "src", root / "build"))))
    system.add_component(Component("mda", str(build_fmu("mda"))))
    system.connections += [Connection("eom", name, "mda", name) for name in MDA_INPUTS]
    log = root / "run" / "report_test.mcap"
    run_system(system, 16.0, 0.01, log_path=log, metadata=RUN_METADATA, record=False)
    return log


@pytest.fixture(scope="module")
def run_report(run_log, tmp_path_factory) -> tuple[Path, Path]:
    """(HTML page, folder of its kept figures) of the short run."""
    folder = tmp_path_factory.mktemp("report_page")
    page = write_run_report(run_log, folder / "report.html", figure_dir=folder / "figures", strict=True)
    return page, folder / "figures"


class _Page(HTMLParser):
    """Section ids, images (data URIs) and any external reference of an HTML page."""

    def __init__(self) -> None:
        super().__init__()
        self.sections: list[str] = []
        self.images: list[str] = []
        self.external: list[str] = []
        self.table_rows = 0

    def handle_starttag(self, tag, attrs):
        values = dict(attrs)
        if tag == "section":
            self.sections.append(values.get("id", ""))
        if tag == "img":
            self.images.append(values.get("src", ""))
        if tag == "tr":
            self.table_rows += 1
        for key in ("src", "href"):
            ref = values.get(key, "") or ""
            if ref and not ref.startswith(("data:", "#")):
                self.external.append(ref)


def _parse(path: Path) -> tuple[_Page, str]:
    text = path.read_text(encoding="utf-8")
    page = _Page()
    page.feed(text)
    return page, text


def _png(data_uri: str, min_bytes: int = 20_000) -> np.ndarray:
    assert data_uri.startswith("data:image/png;base64,")
    raw = base64.b64decode(data_uri.split(",", 1)[1])
    assert raw[:8] == b"\x89PNG\r\n\x1a\n" and len(raw) > min_bytes
    return mpimg.imread(io.BytesIO(raw), format="png")


def _visible_text(text: str) -> str:
    return re.sub(r"<[^>]+>", " ", re.sub(r"base64,[A-Za-z0-9+/=]+", "", text))


def test_run_report_is_one_file_with_every_section(run_report):
    page, text = _parse(run_report[0])
    assert page.sections == list(RUN_SECTIONS)
    assert page.external == []                        # self-contained: nothing but data URIs
    assert len(page.images) == 6                      # history, QLC, four MDA figures
    for uri in page.images:
        image = _png(uri)
        assert image.std() > 0.05                     # not a blank canvas
    visible = _visible_text(text)
    assert "could not be built" not in visible
    for expected in ("report test upset", "peak alpha", "25.0 deg", "max bank", "80.0 deg",
                     "loss of control", "dynamic roll control", "opposing control",
                     "stabilizer", "-0.05",                      # trim record shown
                     "airspeed", "Mda.fmu", "sha256", "fmpy",    # scenario and provenance
                     "Initialization", "sweeps", "settled",      # the master's initialization record
                     "false cues (reversed)", "missing cues", "correlation", "lag [s]", "jerkiness",
                     "fraction of time limiting", "logged (mda channel"):
        assert expected in visible, expected
    metric_rows = re.findall(r"<tr><td>(fx|fy|fz|p|q|r)</td><td>(m/s2|deg/s)</td>", text)
    assert [row[0] for row in metric_rows] == ["fx", "fy", "fz", "p", "q", "r"]


def test_report_figures_are_written_non_empty_and_show_the_limiter(run_log, run_report):
    figures = run_report[1]
    names = sorted(p.name for p in figures.iterdir())
    assert names == ["mda_actuators.png", "mda_forces.png", "mda_rates.png", "mda_tilt.png", "qlc.png",
                     "time_history.png"]
    for path in figures.iterdir():
        assert path.stat().st_size > 20_000
        assert plt.imread(path).std() > 0.05
    trace = mda_trace(Flight.from_log(read_log(run_log)), read_metadata(run_log))
    # the scripted surge reversal drives the hexapod into its software limit: shaded intervals exist,
    # a leg sits at the limit inside them, and no leg ever passes the +-0.457 m travel
    intervals = limiting_intervals(trace.time, trace.limiting)
    assert intervals and 0.0 < trace.limiting_fraction < 0.2
    legs = np.abs(np.column_stack([trace.outputs[f"leg_{i}"] for i in range(1, 7)]))
    assert legs.max() <= ACTUATOR_TRAVEL
    inside = (trace.time >= intervals[0][0]) & (trace.time <= intervals[0][1])
    assert legs[inside].max() >= 0.95 * trace.software_limit


def test_offline_mda_over_the_recorded_flight_reproduces_the_logged_channel(run_log):
    """The MDA core run over the logged eom signals gives what the Mda FMU logged in the run."""
    flight = Flight.from_log(read_log(run_log))
    logged = mda_trace(flight, read_metadata(run_log), offline="never")
    offline = mda_trace(flight, read_metadata(run_log), offline="always")
    assert offline.source.startswith("computed offline")
    for name in ("felt_fx", "felt_fz", "felt_q", "leg_1", "leg_4", "pitch_tilt", "roll_hp"):
        np.testing.assert_allclose(offline.outputs[name], logged.outputs[name], atol=1e-9, err_msg=name)
    np.testing.assert_array_equal(offline.limiting, logged.limiting)


def test_report_command_writes_the_page_and_exports_csv_and_parquet(run_log, tmp_path, capsys):
    out = run_log.with_suffix(".html")                # default: beside the log
    code = report_main([str(run_log), "--csv", str(tmp_path / "csv"), "--parquet", str(tmp_path / "pq")])
    assert code == 0 and out.is_file()
    printed = capsys.readouterr().out.split()
    assert str(out) in printed
    tables = read_log(run_log)
    for unit, frame in tables.items():
        csv = pd.read_csv(tmp_path / "csv" / f"{unit}.csv")
        pq = pd.read_parquet(tmp_path / "pq" / f"{unit}.parquet")
        pd.testing.assert_frame_equal(pq, frame)
        np.testing.assert_allclose(csv.to_numpy(), frame.to_numpy(), rtol=0, atol=0)


def test_report_command_names_a_missing_file(tmp_path, capsys):
    missing = tmp_path / "nothing.mcap"
    assert report_main([str(missing)]) == 1
    assert f"run log {missing} does not exist" in capsys.readouterr().err
    assert report_main([str(tmp_path)]) == 1        # a folder without a results table
    assert "expected one of results.parquet" in capsys.readouterr().err


def _write_log(path: Path, eom: dict[str, np.ndarray]) -> Path:
    names = [n for n in eom if n != "time"]
    with RunLogger(path, {"scenario": "partial"}) as log:
        channel = log.add_channel("eom", names, ["1"] * len(names))
        for k, t in enumerate(eom["time"]):
            log.write(channel, float(t), np.array([eom[n][k] for n in names]))
    return path


def test_a_section_that_cannot_be_built_says_why_and_the_rest_still_appears(tmp_path):
    t = np.arange(0.0, 5.0, 0.01)
    eom = dict(time=t, alpha=0.05 + 0 * t, beta=0 * t, phi=0.1 * np.sin(t), theta=0.05 + 0 * t, psi=0 * t,
               p=0.1 * np.cos(t), q=0 * t, r=0 * t, gamma=0 * t, nx=0 * t, ny=0 * t, nz=1 + 0 * t,
               V_tas=150 + 0 * t, altitude=3000 - t)          # no fx_pilot: no motion cueing
    log = _write_log(tmp_path / "partial.mcap", eom)
    page, text = _parse(write_run_report(log, tmp_path / "partial.html"))
    assert page.sections == list(RUN_SECTIONS)
    cueing = text[text.index('<section id="motion-cueing">'):]
    assert "could not be built" in cueing and "eom.fx_pilot" in cueing
    assert "could not be built" not in text[:text.index('<section id="motion-cueing">')]
    with pytest.raises(ValueError, match="eom.fx_pilot"):
        write_run_report(log, tmp_path / "strict.html", strict=True)


def test_a_failed_run_shows_its_status_and_error(tmp_path):
    t = np.arange(0.0, 2.0, 0.01)
    names = ["alpha", "beta", "phi", "theta", "psi", "p", "q", "r", "gamma", "nx", "ny", "nz", "V_tas",
             "altitude"]
    path = tmp_path / "failed.mcap"
    log = RunLogger(path, {"scenario": "failing run"})
    channel = log.add_channel("eom", names, ["1"] * len(names))
    for time in t:
        values = [0.05, 0, 0, 0.05, 0, 0, 0, 0, 0, 0, 0, 1, 150, 3000 - time]
        log.write(channel, float(time), np.array(values))
    log.close("unit 'atmosphere' failed at t=1.99 s: altitude outside the ISA range")
    text = re.sub(r"\s+", " ", _visible_text(write_run_report(path, tmp_path / "failed.html").read_text()))
    assert "run status failed" in text and "altitude outside the ISA range" in text


def test_report_command_help_lists_its_options(capsys):
    with pytest.raises(SystemExit) as info:
        report_main(["--help"])
    assert info.value.code == 0
    out = capsys.readouterr().out
    assert "--csv DIR" in out and "--parquet DIR" in out and "--mda" in out


def test_a_log_without_an_eom_channel_is_refused(tmp_path):
    path = tmp_path / "noeom.mcap"
    with RunLogger(path, {}) as log:
        log.write(log.add_channel("pilot", ["column"], ["1"]), 0.0, np.array([0.0]))
    with pytest.raises(ReportError, match="no 'eom' channel.*pilot"):
        write_run_report(path, tmp_path / "x.html")


def _campaign(folder: Path, run_log: Path) -> Path:
    """A results table in the layout of master.campaign (results.parquet, figures/), three runs."""
    folder.mkdir(parents=True)
    frame = pd.DataFrame(dict(
        run_id=["r0", "r1", "r2"], index=[0, 1, 2], seed=pd.array([1, 2, 3], dtype="Int64"),
        turbulence_intensity=[0.0, 1.5, 3.0], peak_alpha_rad=[np.radians(18.2), np.radians(25.0), np.nan],
        max_bank_rad=[np.radians(30.0), np.radians(80.0), np.nan], altitude_lost_m=[120.0, 167.0, np.nan],
        recovered=pd.array([True, False, None], dtype="boolean"),
        qlc_count=pd.array([2, 5, None], dtype="Int64"),
        loss_of_control=pd.array([False, True, None], dtype="boolean"),
        mda_limiting_fraction=[0.0, 0.013, np.nan],
        success=pd.array([True, False, None], dtype="boolean"), status=["ok", "ok", "failed"],
        error=[None, None, "RunError: aero: input 'V_tas' = 0.0 m/s must be > 0"],
        log_path=[str(run_log), str(run_log), None]))
    results = folder / "results.parquet"
    frame.to_parquet(results, index=False)
    for where, name in ((folder, "overview.png"), (folder / "figures", "peaks.png")):
        where.mkdir(exist_ok=True)
        fig, ax = plt.subplots()
        ax.bar(frame["run_id"], [2, 5, 0])
        fig.savefig(where / name, dpi=150)
        plt.close(fig)
    return results


def test_campaign_report_has_the_runs_table_and_the_figures_beside_it(run_log, tmp_path, capsys):
    results = _campaign(tmp_path / "campaign", run_log)
    out = write_campaign_report(results, tmp_path / "campaign.html")
    page, text = _parse(out)
    assert page.sections == list(CAMPAIGN_SECTIONS)
    assert page.external == [] and len(page.images) == 2
    for uri in page.images:
        _png(uri, min_bytes=5_000)
    visible = _visible_text(text)
    for expected in ("status ok", "status failed", "runs with an error", "success", "1 of 2 (50 %)",
                     "peak_alpha [deg] min / median / max", "18.2 / 21.6 / 25",   # rad shown in deg
                     "max_bank [deg]", "overview.png", "peaks.png", "must be &gt; 0", "turbulence_intensity"):
        assert expected in visible, expected
    assert text.count("<tr><td>r") == 3
    # through the command on the folder: default report.html inside it, and the table exported
    assert report_main([str(results.parent), "--csv", str(tmp_path / "exp")]) == 0
    assert (results.parent / "report.html").is_file()
    exported = pd.read_csv(tmp_path / "exp" / "results.csv")
    assert list(exported["run_id"]) == ["r0", "r1", "r2"]
    # the page written into the folder is not itself taken for a figure on a second pass
    assert report_main([str(results.parent)]) == 0
    assert len(_parse(results.parent / "report.html")[0].images) == 2


def test_campaign_report_can_link_a_report_per_run(run_log, tmp_path):
    results = _campaign(tmp_path / "campaign", run_log)
    frame = pd.read_parquet(results).iloc[1:]                 # r1 (with its log) and r2 (failed, no log)
    frame.to_parquet(results, index=False)
    out = write_campaign_report(results, tmp_path / "out" / "campaign.html", run_reports=True)
    page, text = _parse(out)
    assert page.external == ["run_reports/r1.html"]
    assert "no log" in text
    linked, _ = _parse(out.parent / "run_reports" / "r1.html")
    assert linked.sections == list(RUN_SECTIONS) and len(linked.images) == 6
    # the run pages share one plotly.js beside them instead of embedding 4 MB each
    assert linked.external == ["plotly.min.js"]
    shared = out.parent / "run_reports" / "plotly.min.js"
    assert shared.stat().st_size > 1_000_000 and b"plotly" in shared.read_bytes()[:2000].lower()
    assert (out.parent / "run_reports" / "r1.html").stat().st_size < shared.stat().st_size


def test_report_of_a_short_run_of_the_real_default_system(build_fmu, tmp_path):
    """The real seven-unit system, scenario 1 trimmed and flown for 2 s through ``upset.api``."""
    from upset import api

    for unit in ("atmosphere", "eom", "aero", "propulsion", "controls", "mda", "pilot"):
        build_fmu(unit)
    log = tmp_path / "s1.mcap"
    api.run(PROJECT_ROOT / "scenarios" / "s1_nagoya_deep_stall.toml", log, duration=2.0)
    page, text = _parse(write_run_report(log, tmp_path / "s1.html", strict=True))
    assert page.sections == list(RUN_SECTIONS) and len(page.images) == 6
    assert "Aero.fmu" in text and "logged (mda channel" in text
    assert "stabilizer" in _visible_text(text)                     # the trim record is shown
