"""Errors name what the user wrote: the ``[initial]`` key behind an unreachable trim, the FMI version
of an FMI 3 FMU, the option that gives replay its system, a non-MCAP file given to replay."""

from __future__ import annotations

import zipfile
from pathlib import Path

import numpy as np
import pytest

from master.interface import InterfaceError, read_interface
from master.logging import RunLogger
from upset.cli import main
from upset.trim import TrimError, TrimRequest, trim


class _RefusingSimulation:
    """A simulation whose pilot unit refuses the reference airspeed (as the FMU does above 300 m/s)."""

    step = 0.01
    instance_pool = object()  # keeps trim from opening an instance pool

    def __init__(self) -> None:
        self.parameters: dict = {}

    def run(self, duration, record=True):
        raise RuntimeError("unit 'pilot' failed at t=0 s: setting parameter 'reference_airspeed' = 1028.9 "
                           "failed: outside its physical range [30, 300]")


def test_an_unreachable_trim_names_the_initial_condition_not_the_unit_parameter():
    with pytest.raises(TrimError, match=r"^initial\.airspeed = 1028\.9 \(SI\) cannot be trimmed for") as info:
        trim(_RefusingSimulation(), TrimRequest(altitude=3000.0, airspeed=1028.9))
    assert "reference_airspeed" in str(info.value)  # the unit's own words follow


def _fmu_with_version(path: Path, version: str) -> Path:
    description = (f'<?xml version="1.0" encoding="UTF-8"?>\n<fmiModelDescription fmiVersion="{version}" '
                   'modelName="m" instantiationToken="{1}" guid="{1}"><CoSimulation modelIdentifier="m"/>'
                   '<ModelVariables><Float64 name="x" valueReference="0" causality="output" '
                   'variability="continuous"/></ModelVariables><ModelStructure><Output valueReference="0"/>'
                   '</ModelStructure></fmiModelDescription>')
    with zipfile.ZipFile(path, "w") as archive:
        archive.writestr("modelDescription.xml", description)
    return path


def test_an_fmi3_fmu_is_named_as_fmi3(tmp_path):
    """FMI 3.0 runs (tests/master/test_master_fmi3.py); its version is read as 3.0, and a version
    the master does not run is named as what it is."""
    assert read_interface(_fmu_with_version(tmp_path / "three.fmu", "3.0")).fmi_version == "3.0"
    with pytest.raises(InterfaceError, match=r"four\.fmu.*FMI version: 4\.0"):
        read_interface(_fmu_with_version(tmp_path / "four.fmu", "4.0"))


def test_replay_without_a_system_names_the_option_that_gives_it(tmp_path, capsys):
    log = tmp_path / "run.mcap"
    with RunLogger(log, {"scenario": "x"}) as writer:
        channel = writer.add_channel("unit", ["y"], ["1"])
        writer.write(channel, 0.0, np.zeros(1))
    assert main(["replay", str(log), "--component", "unit"]) == 1
    error = capsys.readouterr().err
    assert "no 'system_file' in the metadata" in error and "--system FILE.ssd" in error


def test_replay_of_a_file_that_is_not_mcap_says_so(tmp_path, capsys):
    path = tmp_path / "table.mcap"
    path.write_text("time,y\n0,1\n")
    assert main(["replay", str(path), "--component", "unit"]) == 1
    assert f"{path} is not an MCAP run log" in capsys.readouterr().err
