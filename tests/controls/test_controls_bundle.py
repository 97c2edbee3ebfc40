"""Build-time extraction of the FCS tables: output location, cross-check against the curator's JSON."""

from __future__ import annotations

import json
import shutil

import pytest

from upset.build import default_data_dir
from upset_controls.bundle import JSON_RELATIVE, XML_RELATIVE, BundleError, extract_tables, prebuild
from upset_controls.constants import TABLES_FILE_NAME


def _copy_sources(tmp_path):
    for relative in (XML_RELATIVE, JSON_RELATIVE):
        target = tmp_path / relative
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(default_data_dir() / relative, target)
    return tmp_path


def test_prebuild_writes_the_tables_under_build_data_controls(tmp_path):
    files = prebuild(default_data_dir(), tmp_path / "build")
    assert files == [tmp_path / "build" / "data" / "controls" / TABLES_FILE_NAME]
    tables = json.loads(files[0].read_text())
    assert [p["panel"] for p in tables["spoilers"]] == list(range(1, 13))
    assert tables["handle_full_deg"] == 77.0 and tables["wheel_full_deg"] == 89.0
    assert sum(tables["flaps"]["times_s"]) == pytest.approx(43.0)   # 747-400.xml flap traverse


def test_xml_and_curated_json_must_agree(tmp_path):
    data = _copy_sources(tmp_path / "data")
    path = data / JSON_RELATIVE
    raw = json.loads(path.read_text())
    for function in raw["functions"]:
        if function["name"] == "fcs/spoiler[2]/cmd-deg":
            function["tables"][0]["data"][2][2] = 30.0
    path.write_text(json.dumps(raw))
    with pytest.raises(BundleError, match=r"fcs/spoiler\[2\]/cmd-deg differs"):
        extract_tables(data)


def test_unparsable_xml_is_reported_with_its_path(tmp_path):
    data = _copy_sources(tmp_path / "data")
    (data / XML_RELATIVE).write_text("<fdm_config><flight_control>")
    with pytest.raises(BundleError, match="747-400.xml"):
        extract_tables(data)
