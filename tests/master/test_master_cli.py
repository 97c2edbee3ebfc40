"""The ``upset`` command line and the default system description."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
from fmpy.validation import validate_fmu

from master.logging import read_log, read_metadata
from master.ssp import read_ssd, write_ssd
from upset.cli import main
from upset.system_file import DEFAULT_SSD, DEFAULT_TOML, PROJECT_ROOT, load_system_toml, relative_sources

ICD = PROJECT_ROOT / "docs" / "icd.md"
UNITS = ("atmosphere", "eom", "aero", "propulsion", "controls", "mda", "pilot")


def test_default_ssd_is_generated_from_the_toml_and_up_to_date(tmp_path):
    # same relative sources as the committed file: generate for its folder, write elsewhere
    generated = write_ssd(relative_sources(load_system_toml(DEFAULT_TOML), DEFAULT_SSD.parent),
                          tmp_path / "default.ssd")
    assert generated.read_text() == DEFAULT_SSD.read_text(), "run 'upset system write' and commit"
    system = read_ssd(DEFAULT_SSD)
    assert sorted(system.components) == sorted(UNITS)
    for name in UNITS:
        assert system.source_path(name) == PROJECT_ROOT / "build" / "fmus" / f"{name.capitalize()}.fmu"


def _icd_names() -> dict[str, set[str]]:
    """unit -> every variable name its ICD section mentions (``a_1 .. a_4`` ranges expanded)."""
    sections = re.split(r"^### ", ICD.read_text(), flags=re.M)[1:]
    names = {}
    for section in sections:
        unit = section.split()[0].lower()
        text = re.sub(r"`(\w+?)_?(\d+)\s*\.\.\s*\w+?_?(\d+)`",
                      lambda m: " ".join(f"{m[1]}_{i}" for i in range(int(m[2]), int(m[3]) + 1)), section)
        text = re.sub(r"(\w+?)_(\d+) \.\. (\w+?)_(\d+)",
                      lambda m: " ".join(f"{m[1]}_{i}" for i in range(int(m[2]), int(m[4]) + 1)), text)
        text = re.sub(r"quat_0\.\.quat_3", "quat_0 quat_1 quat_2 quat_3", text)
        names[unit] = set(re.findall(r"[A-Za-z_][A-Za-z0-9_]*", text))
    return names


def test_every_default_connection_uses_icd_names():
    icd = _icd_names()
    system = load_system_toml()
    assert len(system.connections) > 80
    for c in system.connections:
        assert c.start_connector in icd[c.start_element], f"{c}: '{c.start_connector}' not in ICD"
        assert c.end_connector in icd[c.end_element], f"{c}: '{c.end_connector}' not in ICD"
    driven = [(c.end_element, c.end_connector) for c in system.connections]
    assert len(driven) == len(set(driven))


def _all_unit_fmus(build_fmu):
    return {u: build_fmu(u) for u in UNITS}


def test_default_system_checks_against_the_built_unit_fmus(build_fmu, capsys):
    fmus = _all_unit_fmus(build_fmu)
    for path in fmus.values():
        assert validate_fmu(str(path)) == []
    assert main(["check", str(DEFAULT_SSD)]) == 0
    out = capsys.readouterr().out
    assert "95 connections OK" in out and "one-step delay" not in out


def test_system_write_command(tmp_path, capsys):
    target = tmp_path / "x.ssd"
    assert main(["system", "write", "--ssd", str(target)]) == 0
    assert read_ssd(target).connections == read_ssd(DEFAULT_SSD).connections


def test_check_reports_errors_with_exit_code(tmp_path, chain, capsys):
    chain.connections[0] = chain.connections[0].__class__("src", "why", "gain", "u")
    ssd = write_ssd(chain, tmp_path / "bad.ssd")
    assert main(["check", str(ssd)]) == 1
    assert "src: no variable 'why'" in capsys.readouterr().err


SCENARIO = """
[scenario]
name = "chain_cli"
system = "chain.ssd"
duration = 1.0
step = 0.1
seed = 5

[parameters.gain]
k = 4.0

[[timetable]]
target = "gain.u"
points = [[0.0, 1.0], [1.0, 3.0]]

[log]
inputs = ["lag.u"]
"""


def test_run_command_writes_the_log(tmp_path, chain, capsys):
    write_ssd(chain, tmp_path / "chain.ssd")
    scenario = tmp_path / "chain.toml"
    scenario.write_text(SCENARIO)
    out = tmp_path / "out"
    assert main(["run", str(scenario), "--out", str(out), "--seed", "9"]) == 0
    frames = read_log(out / "chain_cli.mcap")
    np.testing.assert_allclose(frames["gain"]["y"], 4.0 * (1.0 + 2.0 * frames["gain"]["time"]), rtol=1e-12)
    assert "u" in frames["lag"].columns
    assert np.all(frames["src"]["seed_out"] == 9.0)
    meta = read_metadata(out / "chain_cli.mcap")
    assert "chain_cli" in str(meta)
    assert "t =" in capsys.readouterr().err  # progress display


def test_run_command_sets_parameters_with_quantities_and_rejects_bad_settings(tmp_path, chain, capsys):
    write_ssd(chain, tmp_path / "chain.ssd")
    scenario = tmp_path / "chain.toml"
    scenario.write_text(SCENARIO)
    out = tmp_path / "out"
    assert main(["run", str(scenario), "--out", str(out), "--set", "gain.k=5",
                 "--set", "lag.tau=0.5 s", "--set", 'src.label="abc"']) == 0
    frames = read_log(out / "chain_cli.mcap")
    np.testing.assert_allclose(frames["gain"]["y"], 5.0 * (1.0 + 2.0 * frames["gain"]["time"]), rtol=1e-12)
    assert np.all(frames["src"]["label_len"] == 3.0)
    assert '"tau": 0.5' in read_metadata(out / "chain_cli.mcap")["parameters"]
    with pytest.raises(SystemExit, match="not TARGET=VALUE"):
        main(["run", str(scenario), "--out", str(out), "--set", "gain.k"])
    with pytest.raises(SystemExit, match="lag.tau=3 sekunden.*unknown unit"):
        main(["run", str(scenario), "--out", str(out), "--set", "lag.tau=3 sekunden"])


S1 = PROJECT_ROOT / "scenarios" / "s1_nagoya_deep_stall.toml"


def test_run_command_trims_flies_and_writes_figures_report_and_summary(build_fmu, tmp_path, capsys):
    _all_unit_fmus(build_fmu)
    out = tmp_path / "s1"
    code = main(["run", str(S1), "--duration", "2", "--variant", "original_extrapolate", "--seed", "3",
                 "--out", str(out)])
    printed = capsys.readouterr()
    assert code == 0, printed.err
    log = out / "s1_nagoya_deep_stall.mcap"
    meta = read_metadata(log)
    assert meta["status"] == "completed" and meta["seed"] == "3"
    assert "original_extrapolate" in meta["parameters"]
    trim = json.loads(meta["trim"])
    assert float(trim["max residual"].split()[0]) < 1e-6              # started in trim
    frames = read_log(log)
    assert frames["eom"]["time"].iloc[-1] == pytest.approx(2.0)
    for name in ("time_history.png", "qlc.png"):
        assert (out / "figures" / name).stat().st_size > 20_000
    assert (out / "report.html").is_file()
    for line in ("trim    alpha", "peak alpha", "nz range", "max bank", "altitude lost", "recovered"):
        assert line in printed.out, line
    assert "x real time" in printed.err


def test_run_command_names_the_parameter_and_the_valid_names_of_a_bad_variant(tmp_path, capsys):
    # --variant has the aero unit's VARIANTS as choices: a typo stops before any FMU starts
    with pytest.raises(SystemExit) as exit_info:
        main(["run", str(S1), "--duration", "1", "--variant", "enhancd", "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert exit_info.value.code == 2
    assert "--variant" in err and "'enhancd'" in err and "'enhanced'" in err   # option, typo, valid names
    assert not (tmp_path / "s1_nagoya_deep_stall.mcap").exists()
