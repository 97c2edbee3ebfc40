"""The caches of what was read from a file (modelDescriptions, extracted FMUs, systems, scenarios)
see an edit that keeps the file's size and modification time, as a tool that sets fixed
timestamps writes it."""

from __future__ import annotations

import os
import zipfile
from pathlib import Path

from master.file_version import file_version
from master.instances import extract_once
from master.interface import read_interface

ROOT = Path(__file__).resolve().parents[2]

MODEL_DESCRIPTION = """<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="gain" guid="{{0}}" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="gain"/>
  <ModelVariables>
    <ScalarVariable name="k" valueReference="0" causality="parameter" variability="fixed">
      <Real start="{start}"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="1" causality="output">
      <Real/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="2"/></Outputs>
  </ModelStructure>
</fmiModelDescription>
"""


def rewrite_keeping_size_and_mtime(path: Path, write) -> None:
    """Call ``write(path)``, then set the modification time back to what it was; the size must stay."""
    before = path.stat()
    write(path)
    os.utime(path, ns=(before.st_atime_ns, before.st_mtime_ns))
    after = path.stat()
    assert (after.st_size, after.st_mtime_ns) == (before.st_size, before.st_mtime_ns)


def write_fmu(path: Path, start: str) -> None:
    with zipfile.ZipFile(path, "w", zipfile.ZIP_STORED) as archive:   # stored: the size follows the text
        info = zipfile.ZipInfo("modelDescription.xml", date_time=(1980, 1, 1, 0, 0, 0))
        archive.writestr(info, MODEL_DESCRIPTION.format(start=start))


def test_the_version_changes_with_an_edit_that_keeps_size_and_modification_time(tmp_path):
    path = tmp_path / "notes.txt"
    path.write_text("seed = 1\n")
    first = file_version(path)
    rewrite_keeping_size_and_mtime(path, lambda p: p.write_text("seed = 2\n"))
    assert file_version(path) != first
    assert file_version(path) == file_version(path)       # and stays put without an edit


def test_a_same_size_same_mtime_fmu_edit_is_read_again_and_extracted_again(tmp_path, monkeypatch):
    monkeypatch.setenv("FMI_MASTER_FMU_CACHE", str(tmp_path / "cache"))
    fmu = tmp_path / "gain.fmu"
    write_fmu(fmu, "1.0")
    assert read_interface(fmu).variables["k"].start == "1.0"
    extracted = extract_once(fmu)
    rewrite_keeping_size_and_mtime(fmu, lambda p: write_fmu(p, "2.0"))
    assert read_interface(fmu).variables["k"].start == "2.0"
    again = extract_once(fmu)
    assert again != extracted and 'start="2.0"' in (Path(again) / "modelDescription.xml").read_text()


def test_a_campaign_worker_loads_a_same_size_same_mtime_scenario_edit(tmp_path):
    from upset.campaign.runs import base_scenario

    source = (ROOT / "scenarios" / "s1_nagoya_deep_stall.toml").read_text()
    system = ROOT / "scenarios" / "systems" / "default.ssd"
    source = source.replace('system = "systems/default.ssd"', f'system = "{system}"')
    assert "\nseed = 1\n" in source
    path = tmp_path / "s1.toml"
    path.write_text(source)
    assert base_scenario(str(path)).seed == 1
    edited = source.replace("\nseed = 1\n", "\nseed = 2\n")
    rewrite_keeping_size_and_mtime(path, lambda p: p.write_text(edited))
    assert base_scenario(str(path)).seed == 2
