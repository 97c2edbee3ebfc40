"""SSP 1.0 reading and writing: round trips, external .ssv files, zipped .ssp, errors."""

from __future__ import annotations

import zipfile
from pathlib import Path

import pytest

from master.ssp import (
    NS,
    Component,
    Connection,
    Connector,
    ParameterBinding,
    ParameterValue,
    SspError,
    System,
    Unit,
    read_ssd,
    read_ssp,
    write_ssd,
    write_ssp,
)

HANDWRITTEN = """<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription version="1.0" name="demo"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues">
  <ssd:System name="demo">
    <ssd:Elements>
      <ssd:Component name="a" source="fmus/A.fmu" type="application/x-fmu-sharedlibrary">
        <ssd:Connectors>
          <ssd:Connector name="y" kind="output"><ssc:Real unit="m"/></ssd:Connector>
          <ssd:Connector name="n" kind="parameter"><ssc:Integer/></ssd:Connector>
        </ssd:Connectors>
        <ssd:ParameterBindings>
          <ssd:ParameterBinding>
            <ssd:ParameterValues>
              <ssv:ParameterSet version="1.0" name="inline">
                <ssv:Parameters>
                  <ssv:Parameter name="gain"><ssv:Real value="2.5"/></ssv:Parameter>
                  <ssv:Parameter name="n"><ssv:Integer value="3"/></ssv:Parameter>
                  <ssv:Parameter name="on"><ssv:Boolean value="true"/></ssv:Parameter>
                  <ssv:Parameter name="label"><ssv:String value="x y"/></ssv:Parameter>
                </ssv:Parameters>
              </ssv:ParameterSet>
            </ssd:ParameterValues>
          </ssd:ParameterBinding>
          <ssd:ParameterBinding source="params/a.ssv" prefix="sub."/>
        </ssd:ParameterBindings>
      </ssd:Component>
      <ssd:Component name="b" source="/abs/B.fmu"/>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="a" startConnector="y" endElement="b" endConnector="u"/>
    </ssd:Connections>
  </ssd:System>
  <ssd:Units><ssc:Unit name="ft"><ssc:BaseUnit m="1" factor="0.3048"/></ssc:Unit></ssd:Units>
  <ssd:DefaultExperiment startTime="0.5" stopTime="10"/>
</ssd:SystemStructureDescription>
"""

SSV = """<?xml version="1.0" encoding="UTF-8"?>
<ssv:ParameterSet version="1.0" name="external"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues">
  <ssv:Parameters>
    <ssv:Parameter name="sub.gain"><ssv:Real value="4"/></ssv:Parameter>
    <ssv:Parameter name="sub.tau"><ssv:Real value="0.25"/></ssv:Parameter>
  </ssv:Parameters>
</ssv:ParameterSet>
"""


def _handwritten(tmp_path: Path) -> Path:
    (tmp_path / "params").mkdir()
    (tmp_path / "params" / "a.ssv").write_text(SSV)
    path = tmp_path / "demo.ssd"
    path.write_text(HANDWRITTEN)
    return path


def test_read_handwritten_ssd(tmp_path):
    system = read_ssd(_handwritten(tmp_path))
    assert system.name == "demo" and list(system.components) == ["a", "b"]
    a = system.components["a"]
    assert a.connectors == [Connector("y", "output", "Real", "m"), Connector("n", "parameter", "Integer")]
    values = {k: v.value for k, v in a.parameter_values().items()}
    # the external set (prefix "sub." stripped) comes later and overrides the inline gain
    assert values == {"gain": 4.0, "n": 3, "on": True, "label": "x y", "tau": 0.25}
    assert system.connections == [Connection("a", "y", "b", "u")]
    assert system.source_path("a") == (tmp_path / "fmus" / "A.fmu").resolve()
    assert system.source_path("b") == Path("/abs/B.fmu")
    assert system.units["ft"].factor == 0.3048 and system.units["ft"].exponents == {"m": 1}
    assert (system.start_time, system.stop_time) == (0.5, 10.0)


def test_write_then_read_round_trip_with_external_ssv(tmp_path):
    system = System("rt", description="round trip", stop_time=3.0)
    system.add_component(Component("p", "P.fmu", [Connector("out", "output", "Real", "rad")], [
        ParameterBinding([ParameterValue("k", "Real", 0.1), ParameterValue("flag", "Boolean", False)]),
        ParameterBinding([ParameterValue("seed", "Integer", 7), ParameterValue("s", "String", "a&b<c>")],
                         source="p.ssv", name="p_set"),
    ]))
    system.add_component(Component("q", "sub/Q.fmu"))
    system.connections.append(Connection("p", "out", "q", "in"))
    system.units["deg"] = Unit("deg", {"rad": 1}, 0.017453292519943295)
    path = write_ssd(system, tmp_path / "rt.ssd")
    assert (tmp_path / "p.ssv").exists()
    back = read_ssd(path)
    assert back.components["p"].parameter_values() == system.components["p"].parameter_values()
    assert back.components["p"].bindings[1].source == "p.ssv"
    assert back.connections == system.connections
    assert back.units == system.units and back.description == "round trip" and back.stop_time == 3.0
    assert back.components["p"].connectors == system.components["p"].connectors


def test_write_ssp_packs_fmus_and_reads_back(tmp_path, test_fmus):
    system = System("packed")
    system.add_component(Component("src", str(test_fmus["tsource"]),
                                   bindings=[ParameterBinding([ParameterValue("amplitude", "Real", 1.0)],
                                                              source="src.ssv")]))
    system.add_component(Component("gain", str(test_fmus["tgain"])))
    system.connections.append(Connection("src", "y", "gain", "u"))
    ssp = write_ssp(system, tmp_path / "packed.ssp")
    with zipfile.ZipFile(ssp) as archive:
        names = set(archive.namelist())
    assert {"SystemStructure.ssd", "src.ssv", "resources/Tsource.fmu", "resources/Tgain.fmu"} <= names
    back = read_ssp(ssp, tmp_path / "x")
    assert back.components["src"].source == "resources/Tsource.fmu"
    assert back.source_path("src").read_bytes() == Path(test_fmus["tsource"]).read_bytes()
    assert back.components["src"].parameter_values()["amplitude"].value == 1.0
    assert read_ssd(ssp).connections == system.connections  # read_ssd accepts .ssp too


@pytest.mark.parametrize("snippet, message", [
    ('<ssd:System name="s"><ssd:Elements><ssd:System name="inner"/></ssd:Elements></ssd:System>',
     "element 'inner' is a nested ssd:System; nested systems are not supported"),
    ('<ssd:System name="s"><ssd:Elements><ssd:SignalDictionaryReference name="d"/></ssd:Elements>'
     '</ssd:System>', "element 'd' is a SignalDictionaryReference; only Component is supported"),
    ('<ssd:System name="s"><ssd:Elements><ssd:Component name="c"/></ssd:Elements></ssd:System>',
     "lacks 'name' or 'source'"),
    ('<ssd:System name="s"><ssd:Connections><ssd:Connection startConnector="x" endElement="c" '
     'endConnector="y"/></ssd:Connections></ssd:System>', "system-level connectors are not supported"),
    ('<ssd:System name="s"><ssd:Elements><ssd:Component name="c" source="c.fmu"><ssd:ParameterBindings>'
     '<ssd:ParameterBinding><ssd:ParameterValues><ssv:ParameterSet version="1.0" name="p"><ssv:Parameters>'
     '<ssv:Parameter name="k"><ssv:Real value="abc"/></ssv:Parameter></ssv:Parameters></ssv:ParameterSet>'
     '</ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings></ssd:Component></ssd:Elements>'
     '</ssd:System>', "component 'c', parameter 'k': 'abc' is not a valid Real"),
])
def test_malformed_or_unsupported_ssd_is_named(tmp_path, snippet, message):
    path = tmp_path / "bad.ssd"
    path.write_text(f'<ssd:SystemStructureDescription xmlns:ssd="{NS["ssd"]}" xmlns:ssv="{NS["ssv"]}" '
                    f'version="1.0" name="s">{snippet}</ssd:SystemStructureDescription>')
    with pytest.raises(SspError, match=message):
        read_ssd(path)


def test_missing_ssv_file_is_named(tmp_path):
    path = _handwritten(tmp_path)
    (tmp_path / "params" / "a.ssv").unlink()
    with pytest.raises(SspError, match="a.ssv"):
        read_ssd(path)
