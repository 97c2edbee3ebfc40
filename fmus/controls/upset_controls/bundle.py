"""Build-time extraction of the flight-control schedules from the source data.

Reads, from the data directory (``upset.build.default_data_dir()``),

* ``b747/raw/jsbsim_747-400/747-400.xml`` (the JSBSim 747-400 FCS, Gijsrooy/747-400
  @4cb77847, GPL-2.0, citing Boeing D6-30643): the spoiler command tables of D6-30643
  graph 19.0-10 (speed-brake handle x wheel -> panel deflection) with the panels each
  table drives, the spoiler actuator rates, the speed-brake handle and wheel travel,
  and the flap traverse (flap position vs transit time);
* ``b747/raw/gijsrooy_747-400_D6-30643_tables.json``: the same graph 19.0-10 tables as
  extracted by the data curator, used as a cross-check of the XML parse;

and writes ``<build>/data/controls/upset_controls_fcs_tables.json``, which the FMU
bundles in its resources. Nothing from the data folder is committed to the repository.
"""

from __future__ import annotations

import json
import re
import xml.etree.ElementTree as ET
from pathlib import Path

from upset_controls.constants import N_SPOILERS, TABLES_FILE_NAME

XML_RELATIVE = Path("b747") / "raw" / "jsbsim_747-400" / "747-400.xml"
JSON_RELATIVE = Path("b747") / "raw" / "gijsrooy_747-400_D6-30643_tables.json"
SPOILER_FUNCTION = re.compile(r"fcs/spoiler\[(\d+)\]/cmd-deg")


class BundleError(RuntimeError):
    """The source data is missing or not what the extraction expects (message names the file)."""


def prebuild(data_dir: Path, build_dir: Path) -> list[Path]:
    """Write the derived FCS tables under ``build_dir/data/controls/``; return the file to bundle."""
    tables = extract_tables(Path(data_dir))
    out_dir = Path(build_dir) / "data" / "controls"
    out_dir.mkdir(parents=True, exist_ok=True)
    target = out_dir / TABLES_FILE_NAME
    text = json.dumps(tables, indent=1, sort_keys=True)
    if not target.exists() or target.read_text() != text:  # keep the mtime stable for rebuild checks
        target.write_text(text)
    return [target]


def extract_tables(data_dir: Path) -> dict:
    """Parse the FCS schedules from the data directory into a JSON-ready dict."""
    xml_path = data_dir / XML_RELATIVE
    json_path = data_dir / JSON_RELATIVE
    for path in (xml_path, json_path):
        if not path.exists():
            raise BundleError(f"controls: source data file not found: {path} "
                              "(set UPSET_DATA_DIR to the shared data folder)")
    try:
        fcs = ET.parse(xml_path).getroot().find("flight_control")
    except ET.ParseError as exc:
        raise BundleError(f"controls: cannot parse {xml_path}: {exc}") from exc
    if fcs is None:
        raise BundleError(f"controls: no <flight_control> section in {xml_path}")
    spoilers = _spoiler_panels(fcs, xml_path)
    _cross_check_spoilers(spoilers, json.loads(json_path.read_text()), json_path)
    return {
        "provenance": {
            "xml": str(XML_RELATIVE), "json": str(JSON_RELATIVE),
            "origin": "github Gijsrooy/747-400 747-400.xml @4cb778472786fd8144c1f7b8a09b1e5cc01f11a6, "
                      "GPL-2.0; tables cite Boeing D6-30643 (NASA CR-114494) graph 19.0-10",
        },
        "wheel_full_deg": _wheel_full_deg(fcs, xml_path),
        "handle_full_deg": _handle_full_deg(fcs, xml_path),
        "spoilers": spoilers,
        "flaps": _flap_traverse(fcs, xml_path),
    }


# ------------------------------------------------------------------ XML helpers
def _numbers(text: str) -> list[float]:
    return [float(v) for v in text.split()]


def _table(element: ET.Element, where: str) -> dict:
    table = element.find(".//table")
    if table is None:
        raise BundleError(f"controls: {where}: no <table>")
    variables = [v.text.strip() for v in table.findall("independentVar")]
    rows = [_numbers(line) for line in table.find("tableData").text.strip().splitlines() if line.strip()]
    if len(variables) == 1:
        return {"variables": variables, "x": [r[0] for r in rows], "y": [r[1] for r in rows]}
    columns = rows[0]
    return {"variables": variables, "rows": [r[0] for r in rows[1:]], "columns": columns,
            "data": [r[1:] for r in rows[1:]]}


def _find(fcs: ET.Element, tag: str, name: str, path: Path) -> ET.Element:
    for element in fcs.iter(tag):
        if element.get("name") == name:
            return element
    raise BundleError(f"controls: <{tag} name='{name}'> not found in {path}")


def _wheel_full_deg(fcs: ET.Element, path: Path) -> float:
    scale = _find(fcs, "aerosurface_scale", "fcs/wheel-pos-deg", path)
    return float(scale.find("range/max").text)


def _handle_full_deg(fcs: ET.Element, path: Path) -> float:
    table = _table(_find(fcs, "fcs_function", "fcs/speed-brake-handle-pos-deg", path), "speed-brake handle")
    return max(table["y"])


def _spoiler_panels(fcs: ET.Element, path: Path) -> list[dict]:
    rates = {}
    for actuator in fcs.iter("actuator"):
        match = re.fullmatch(r"fcs/spoiler\[(\d+)\]/actuator", actuator.get("name", ""))
        if match:
            rates[int(match.group(1))] = float(actuator.find("rate_limit").text)
    panels: dict[int, dict] = {}
    for function in fcs.iter("fcs_function"):
        match = SPOILER_FUNCTION.fullmatch(function.get("name", ""))
        if not match:
            continue
        table = _table(function, function.get("name"))
        if table["variables"][0] != "fcs/speed-brake-handle-pos-deg":
            raise BundleError(f"controls: {function.get('name')}: first variable is not the handle")
        driven = [int(match.group(1))]
        driven += [int(m.group(1)) for o in function.findall("output")
                   if (m := re.fullmatch(r"fcs/spoiler\[(\d+)\]/cmd-deg", o.text.strip()))]
        for index in driven:
            entry = {"panel": index + 1, "function": function.get("name"), "graph": "19.0-10",
                     "rate_deg_s": rates.get(index)}
            if len(table["variables"]) == 1:
                entry.update(handle_deg=table["x"], deg=table["y"], wheel_deg=None)
            else:
                entry.update(handle_deg=table["rows"], wheel_deg=table["columns"], deg=table["data"])
            panels[index + 1] = entry
    missing = sorted(set(range(1, N_SPOILERS + 1)) - set(panels))
    if missing or any(p["rate_deg_s"] is None for p in panels.values()):
        raise BundleError(f"controls: spoiler panels {missing} (or their actuator rates) missing in {path}")
    return [panels[n] for n in range(1, N_SPOILERS + 1)]


def _cross_check_spoilers(spoilers: list[dict], raw: dict, path: Path) -> None:
    """The XML parse must reproduce the curator's extraction of graph 19.0-10."""
    extracted = {f["name"]: f["tables"][0] for f in raw.get("functions", [])
                 if SPOILER_FUNCTION.fullmatch(f.get("name", ""))}
    if not extracted:
        raise BundleError(f"controls: no graph 19.0-10 spoiler tables in {path}")
    for panel in spoilers:
        reference = extracted.get(panel["function"])
        if reference is None:
            continue
        if panel["wheel_deg"] is None:
            same = reference.get("x") == panel["handle_deg"] and reference.get("y") == panel["deg"]
        else:
            same = (reference.get("row_breakpoints") == panel["handle_deg"]
                    and reference.get("column_breakpoints") == panel["wheel_deg"]
                    and reference.get("data") == panel["deg"])
        if not same:
            raise BundleError(f"controls: {panel['function']} differs between the XML and {path}")


def _flap_traverse(fcs: ET.Element, path: Path) -> dict:
    kinematic = _find(fcs, "kinematic", "fcs/flaps/pos-deg", path)
    settings = kinematic.findall("traverse/setting")
    positions = [float(s.find("position").text) for s in settings]
    times = [float(s.find("time").text) for s in settings]
    return {"positions_deg": positions, "times_s": times,
            "note": "time_s[k] = transit time from positions_deg[k-1] to positions_deg[k]"}
