"""System structures written by other tools run as they are.

Hand-written in the style of OMSimulator (``oms:`` annotations, geometry everywhere, an unused
system-level connector), FMI Composer / Dymola (external ``.ssv`` with ``ssv:Units``, graphical
notes, ``ssd:Units``) and a Simulink export (other namespace prefixes, enumerations), over the
small test units: ``src`` y = A sin(omega t) -> ``gain`` y = k u -> ``lag`` x' = (u - x)/tau with
the exact zero-order-hold step x(t+h) = u + (x - u) exp(-h/tau).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from master.checks import SystemCheckError
from master.runner import SetupError, run_system
from master.ssp import NS, Connector, SspError, read_ssd, write_ssd

OMS_NS = "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd"
HEAD = (f'<ssd:SystemStructureDescription xmlns:ssd="{NS["ssd"]}" xmlns:ssc="{NS["ssc"]}" '
        f'xmlns:ssv="{NS["ssv"]}" xmlns:oms="{OMS_NS}" version="1.0" name="chain">')


def _component(name: str, fmu: Path, connectors: str, extra: str = "") -> str:
    return (f'<ssd:Component name="{name}" type="application/x-fmu-sharedlibrary" source="{fmu}">'
            f'<ssd:Connectors>{connectors}</ssd:Connectors>{extra}'
            '<ssd:ElementGeometry x1="10" y1="-10" x2="30" y2="10" rotation="0" iconRotation="0" '
            'iconFlip="false" iconFixedAspectRatio="false"/></ssd:Component>')


def _connector(name: str, kind: str, unit: str = "m") -> str:
    return (f'<ssd:Connector name="{name}" kind="{kind}"><ssc:Real unit="{unit}"/>'
            '<ssd:ConnectorGeometry x="1.0" y="0.5"/></ssd:Connector>')


GEOMETRY = '<ssd:ConnectionGeometry pointsX="40" pointsY="0"/>'


def _connection(start: str, end: str, inner: str = GEOMETRY) -> str:
    (a, b), (c, d) = start.split("."), end.split(".")
    return (f'<ssd:Connection startElement="{a}" startConnector="{b}" endElement="{c}" endConnector="{d}">'
            f'{inner}</ssd:Connection>')


def omsimulator_ssd(fmus: dict[str, Path], connection_inner: str | None = None, lag_extra: str = "") -> str:
    """OMSimulator style: annotations on system and experiment, geometry, an unused system connector."""
    inner = {} if connection_inner is None else {"inner": connection_inner}
    return (
        HEAD + '<ssd:System name="root"><ssd:Annotations><ssc:Annotation type="org.openmodelica">'
        '<oms:Annotations><oms:SimulationInformation><oms:FixedStepMaster description="oms-ma" '
        'stepSize="0.01" absoluteTolerance="1e-4" relativeTolerance="1e-4"/></oms:SimulationInformation>'
        '</oms:Annotations></ssc:Annotation></ssd:Annotations>'
        '<ssd:Connectors><ssd:Connector name="unused_out" kind="output"><ssc:Real/>'
        '<ssd:ConnectorGeometry x="1" y="0.5"/></ssd:Connector></ssd:Connectors>'
        '<ssd:Elements>'
        + _component("src", fmus["tsource"], _connector("y", "output"))
        + _component("gain", fmus["tgain"], _connector("u", "input") + _connector("y", "output"))
        + _component("lag", fmus["tlag"], _connector("u", "input") + _connector("x", "output"), lag_extra)
        + '</ssd:Elements><ssd:Connections>'
        + _connection("src.y", "gain.u") + _connection("gain.y", "lag.u", **inner)
        + '</ssd:Connections><ssd:SystemGeometry x1="-100" y1="-100" x2="100" y2="100"/>'
        '<ssd:GraphicalElements><ssd:Note x1="0" y1="0" x2="10" y2="10" text="lag chain"/>'
        '</ssd:GraphicalElements></ssd:System>'
        '<ssd:DefaultExperiment startTime="0.0" stopTime="1.0"><ssd:Annotations>'
        '<ssc:Annotation type="org.openmodelica"><oms:Annotations><oms:SimulationInformation '
        'resultFile="chain_res.mat" loggingInterval="0" bufferSize="10" signalFilter="resultFile"/>'
        '</oms:Annotations></ssc:Annotation></ssd:Annotations></ssd:DefaultExperiment>'
        '</ssd:SystemStructureDescription>')


def _lag_recurrence(u: np.ndarray, x0: float, tau: float, h: float) -> np.ndarray:
    """x_{k+1} = u_k + (x_k - u_k) exp(-h/tau): the exact step of the lag with its input held."""
    x = np.empty_like(u)
    x[0] = x0
    decay = math.exp(-h / tau)
    for k in range(len(u) - 1):
        x[k + 1] = u[k] + (x[k] - u[k]) * decay
    return x


def _check_chain(result, h: float, x0: float, tau: float, k: float = 2.0, amplitude: float = 2.0,
                 omega: float = 3.0, skip: int = 0) -> None:
    t = result.times
    y = result.series("src", "y")
    np.testing.assert_allclose(y[1:], amplitude * np.sin(omega * t[1:]), atol=1e-12)
    u = result.series("gain", "y")
    np.testing.assert_allclose(u, k * y, atol=1e-12)
    x = result.series("lag", "x")
    np.testing.assert_allclose(x[skip:], _lag_recurrence(u, x0, tau, h)[skip:], atol=1e-12)
    assert np.ptp(x) > 0.5


def test_an_omsimulator_style_ssd_runs_over_its_default_experiment(test_fmus, tmp_path):
    path = tmp_path / "SystemStructure.ssd"
    path.write_text(omsimulator_ssd(test_fmus))
    system = read_ssd(path)
    assert list(system.components) == ["src", "gain", "lag"] and len(system.connections) == 2
    assert (system.start_time, system.stop_time) == (0.0, 1.0)
    result = run_system(path, None, 0.01)  # no duration: the DefaultExperiment's 0 .. 1 s
    assert result.steps == 100 and result.times[-1] == pytest.approx(1.0)
    _check_chain(result, 0.01, 0.0, 0.5)


def test_the_default_experiment_start_time_is_used_and_the_callers_wins(test_fmus, tmp_path):
    path = tmp_path / "chain.ssd"
    path.write_text(omsimulator_ssd(test_fmus).replace('startTime="0.0" stopTime="1.0"',
                                                       'startTime="0.5" stopTime="1.5"'))
    result = run_system(path, None, 0.01)
    assert result.steps == 100 and result.times[0] == pytest.approx(0.5)
    _check_chain(result, 0.01, 0.0, 0.5)
    # the test source publishes sin(0) at initialization whatever the start time: compare from t1
    given = run_system(path, 0.2, 0.01, start_time=2.0)
    assert given.steps == 20 and given.times[0] == pytest.approx(2.0)
    np.testing.assert_allclose(given.series("src", "y")[1:], 2.0 * np.sin(3.0 * given.times[1:]), atol=1e-12)


def test_no_duration_and_no_stop_time_is_an_error_naming_the_system(test_fmus, tmp_path):
    path = tmp_path / "chain.ssd"
    path.write_text(omsimulator_ssd(test_fmus).replace(' stopTime="1.0"', ""))
    with pytest.raises(SetupError, match="system 'root': no duration given and its ssd:DefaultExperiment "
                                         "has no stopTime"):
        run_system(path, None, 0.01)
    path.write_text(omsimulator_ssd(test_fmus))
    with pytest.raises(SetupError, match="start time 2 s is after its ssd:DefaultExperiment stopTime 1 s"):
        run_system(path, None, 0.01, start_time=2.0)


@pytest.mark.parametrize("transformation", [
    '<ssc:LinearTransformation factor="2" offset="0"/>',
    '<ssc:BooleanMappingTransformation><ssc:MapEntry source="true" target="false"/>'
    '</ssc:BooleanMappingTransformation>',
    '<ssc:IntegerMappingTransformation><ssc:MapEntry source="1" target="2"/>'
    '</ssc:IntegerMappingTransformation>',
    '<ssc:EnumerationMappingTransformation><ssc:MapEntry source="a" target="b"/>'
    '</ssc:EnumerationMappingTransformation>',
])
def test_a_transformation_on_a_connection_is_refused_naming_it_and_the_connection(test_fmus, tmp_path,
                                                                                   transformation):
    path = tmp_path / "chain.ssd"
    path.write_text(omsimulator_ssd(test_fmus, connection_inner='<ssd:ConnectionGeometry pointsX="1" '
                                    f'pointsY="2"/>{transformation}'))
    name = transformation[5:].split(">")[0].split()[0].rstrip("/")
    with pytest.raises(SspError, match=f"connection gain.y -> lag.u has an ssc:{name}; connection "
                                       "transformations are not supported"):
        read_ssd(path)


SSV_WITH_UNITS = f"""<?xml version="1.0" encoding="UTF-8"?>
<ssv:ParameterSet xmlns:ssv="{NS['ssv']}" xmlns:ssc="{NS['ssc']}" version="1.0" name="lag_parameters">
  <ssv:Parameters>
    <ssv:Parameter name="lag.tau"><ssv:Real value="200" unit="ms"/></ssv:Parameter>
    <ssv:Parameter name="lag.x0"><ssv:Real value="{{x0}}" unit="{{x0_unit}}"/></ssv:Parameter>
  </ssv:Parameters>
  <ssv:Units>
    <ssc:Unit name="ms"><ssc:BaseUnit s="1" factor="0.001"/></ssc:Unit>
    <ssc:Unit name="in"><ssc:BaseUnit m="1" factor="0.0254"/></ssc:Unit>
  </ssv:Units>
</ssv:ParameterSet>
"""


def composer_ssd(fmus: dict[str, Path], ssv: str, amplitude: str = '<ssv:Real value="2" unit="m"/>') -> str:
    """FMI Composer / Dymola style: an external .ssv with a prefix, ssd:Units, graphical notes."""
    lag_bindings = (f'<ssd:ParameterBindings><ssd:ParameterBinding source="{ssv}" prefix="lag."/>'
                    '</ssd:ParameterBindings>')
    src_bindings = ('<ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>'
                    '<ssv:ParameterSet version="1.0" name="src_start"><ssv:Parameters>'
                    f'<ssv:Parameter name="amplitude">{amplitude}</ssv:Parameter>'
                    '</ssv:Parameters></ssv:ParameterSet></ssd:ParameterValues></ssd:ParameterBinding>'
                    '</ssd:ParameterBindings>')
    return (
        HEAD + '<ssd:System name="System1" description="">'
        '<ssd:Elements>'
        + _component("src", fmus["tsource"], _connector("y", "output"), src_bindings)
        + _component("gain", fmus["tgain"], _connector("u", "input") + _connector("y", "output"))
        + _component("lag", fmus["tlag"], _connector("u", "input") + _connector("x", "output"), lag_bindings)
        + '</ssd:Elements><ssd:Connections>' + _connection("src.y", "gain.u") + _connection("gain.y", "lag.u")
        + '</ssd:Connections><ssd:Annotations><ssc:Annotation type="com.dassault.dymola">'
        '<Placement xmlns="urn:example:dymola" x="0"/></ssc:Annotation></ssd:Annotations></ssd:System>'
        '<ssd:Units><ssc:Unit name="cm"><ssc:BaseUnit m="1" factor="0.01"/></ssc:Unit>'
        '<ssc:Unit name="m"><ssc:BaseUnit m="1"/></ssc:Unit></ssd:Units>'
        '<ssd:DefaultExperiment startTime="0" stopTime="0.5"/></ssd:SystemStructureDescription>')


def test_parameter_units_from_the_ssv_and_the_ssd_are_converted_to_the_fmus_units(test_fmus, tmp_path):
    (tmp_path / "lag.ssv").write_text(SSV_WITH_UNITS.format(x0="10", x0_unit="in"))
    path = tmp_path / "composer.ssd"
    path.write_text(composer_ssd(test_fmus, "lag.ssv", '<ssv:Real value="150" unit="cm"/>'))
    system = read_ssd(path)
    bound = system.components["lag"].parameter_values()
    assert (bound["tau"].value, bound["tau"].unit) == (200.0, "ms")  # read as written
    result = run_system(path, None, 0.01)
    # tau = 200 ms = 0.2 s, x0 = 10 in = 0.254 m (ssv:Units), amplitude = 150 cm = 1.5 m (ssd:Units)
    _check_chain(result, 0.01, 0.254, 0.2, amplitude=1.5, skip=1)
    assert result.series("lag", "x")[0] == pytest.approx(0.254, abs=1e-15)


def test_an_incompatible_parameter_unit_is_an_error_naming_the_parameter_and_both_units(test_fmus, tmp_path):
    (tmp_path / "lag.ssv").write_text(SSV_WITH_UNITS.format(x0="10", x0_unit="ms"))
    path = tmp_path / "composer.ssd"
    path.write_text(composer_ssd(test_fmus, "lag.ssv"))
    with pytest.raises(SystemCheckError, match=r"lag: parameter 'x0' \(lag.ssv\): unit 'ms' is not "
                                               r"convertible to the FMU's 'm'"):
        run_system(path, None, 0.01)


def test_an_undefined_parameter_unit_is_an_error_naming_it(test_fmus, tmp_path):
    (tmp_path / "lag.ssv").write_text(SSV_WITH_UNITS.format(x0="1", x0_unit="m"))
    path = tmp_path / "composer.ssd"
    path.write_text(composer_ssd(test_fmus, "lag.ssv", '<ssv:Real value="1" unit="furlong"/>'))
    with pytest.raises(SystemCheckError, match=r"src: parameter 'amplitude' \(inline parameter set\): "
                                               r"unit 'furlong' has no definition"):
        run_system(path, None, 0.01)


def test_parameter_units_survive_a_write_and_read_round_trip(test_fmus, tmp_path):
    (tmp_path / "lag.ssv").write_text(SSV_WITH_UNITS.format(x0="10", x0_unit="in"))
    path = tmp_path / "composer.ssd"
    path.write_text(composer_ssd(test_fmus, "lag.ssv"))
    system = read_ssd(path)
    out = tmp_path / "written"
    back = read_ssd(write_ssd(system, out / "composer.ssd"))
    assert back.components["lag"].bindings == system.components["lag"].bindings
    assert back.components["lag"].bindings[0].units["ms"].factor == 0.001
    assert back.units == system.units


SIMULINK_SSD = """<?xml version="1.0" encoding="UTF-8"?>
<sd:SystemStructureDescription xmlns:sd="{ssd}" xmlns:sc="{ssc}" version="1.0" name="slexport">
  <sd:System name="slexport">
    <sd:Elements>
      <sd:Component name="lag" source="{clag}">
        <sd:Connectors>
          <sd:Connector name="u_in" kind="input"><sc:Real unit="m"/></sd:Connector>
          <sd:Connector name="x_out" kind="output"><sc:Real unit="m"/></sd:Connector>
          <sd:Connector name="mode" kind="parameter"><sc:Enumeration name="LagMode"/></sd:Connector>
        </sd:Connectors>
        <sd:Annotations><sc:Annotation type="com.mathworks.simulink"><block xmlns="urn:example:sl"/>
        </sc:Annotation></sd:Annotations>
      </sd:Component>
      {nested}
    </sd:Elements>
  </sd:System>
  <sd:Enumerations>
    <sc:Enumeration name="LagMode"><sc:Item name="fast" value="1"/><sc:Item name="slow" value="2"/>
    </sc:Enumeration>
  </sd:Enumerations>
  <sd:DefaultExperiment startTime="0" stopTime="0.3"/>
</sd:SystemStructureDescription>
"""


def test_a_simulink_style_export_with_other_prefixes_reads_enumerations_and_writes_them_back(tmp_path,
                                                                                            c_lag_fmu):
    path = tmp_path / "sl.ssd"
    path.write_text(SIMULINK_SSD.format(ssd=NS["ssd"], ssc=NS["ssc"], clag=c_lag_fmu, nested=""))
    system = read_ssd(path)
    lag = system.components["lag"]
    assert lag.connector("mode") == Connector("mode", "parameter", "Enumeration", None, "LagMode")
    assert lag.connector("x_out") == Connector("x_out", "output", "Real", "m")
    assert system.enumerations == {"LagMode": [("fast", 1), ("slow", 2)]}
    back = read_ssd(write_ssd(system, tmp_path / "out" / "sl.ssd"))
    assert back.components["lag"].connectors == lag.connectors
    assert back.enumerations == system.enumerations


def test_a_simulink_style_export_runs_the_c_fmu_over_its_default_experiment(tmp_path, c_lag_fmu):
    text = SIMULINK_SSD.format(ssd=NS["ssd"], ssc=NS["ssc"], clag=c_lag_fmu, nested="")
    text = text.replace('<sd:Connector name="mode" kind="parameter"><sc:Enumeration name="LagMode"/>'
                        '</sd:Connector>', "")
    path = tmp_path / "sl.ssd"
    path.write_text(text)
    result = run_system(path, None, 0.01, {"lag": {"u_in": 1.0, "tau": 0.1}})
    assert result.steps == 30
    # a constant input 1 from x = 0: x(t) = 1 - exp(-t/tau), exact at every step
    np.testing.assert_allclose(result.series("lag", "x_out"), 1.0 - np.exp(-result.times / 0.1), atol=1e-12)


def test_a_nested_system_is_refused_by_name(tmp_path, c_lag_fmu):
    nested = '<sd:System name="controller"><sd:Elements/></sd:System>'
    path = tmp_path / "sl.ssd"
    path.write_text(SIMULINK_SSD.format(ssd=NS["ssd"], ssc=NS["ssc"], clag=c_lag_fmu, nested=nested))
    with pytest.raises(SspError, match="element 'controller' is a nested ssd:System; nested systems are "
                                       "not supported"):
        read_ssd(path)


def test_a_connection_to_a_system_level_connector_is_refused_by_name(test_fmus, tmp_path):
    text = omsimulator_ssd(test_fmus).replace(
        "</ssd:Connections>", '<ssd:Connection startConnector="unused_out" endElement="gain" '
                              'endConnector="u"/></ssd:Connections>')
    path = tmp_path / "chain.ssd"
    path.write_text(text)
    with pytest.raises(SspError, match=r"connection <system>.unused_out -> gain.u connects a system-level "
                                       "connector"):
        read_ssd(path)


def test_a_component_that_is_not_an_fmu_is_refused_by_name(tmp_path):
    path = tmp_path / "s.ssd"
    path.write_text(HEAD + '<ssd:System name="s"><ssd:Elements><ssd:Component name="sub" '
                    'type="application/x-ssp-definition" source="sub.ssd"/></ssd:Elements></ssd:System>'
                    '</ssd:SystemStructureDescription>')
    with pytest.raises(SspError, match="component 'sub' has type 'application/x-ssp-definition'"):
        read_ssd(path)
