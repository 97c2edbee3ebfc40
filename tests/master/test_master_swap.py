"""Swapping a pythonfmu unit for an FMU compiled from C, with a variable-name map."""

from __future__ import annotations

import numpy as np
import pytest
from fmpy.validation import validate_fmu

from master.runner import Swap, TimeTable, run_system
from master.ssp import write_ssd
from upset.cli import main, parse_swaps

LAG_MAP = {"u": "u_in", "x": "x_out"}


def test_c_fmu_is_a_valid_fmu(c_lag_fmu):
    assert validate_fmu(str(c_lag_fmu)) == []


def test_swap_lag_for_c_fmu_gives_same_trajectories(chain, c_lag_fmu):
    kwargs = dict(parameters={"lag": {"tau": 0.2, "x0": 0.5}, "src": {"omega": 5.0}})
    ours = run_system(chain, 2.0, 0.01, log_inputs=["lag.u"], **kwargs)
    swapped = run_system(chain, 2.0, 0.01, log_inputs=["lag.u"],
                         use=[Swap("lag", c_lag_fmu, dict(LAG_MAP))], **kwargs)
    assert swapped.columns["lag"] == ["x_out", "u_in"]
    np.testing.assert_allclose(swapped.series("lag", "x_out"), ours.series("lag", "x"),
                               rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(swapped.series("lag", "u_in"), ours.series("lag", "u"), rtol=0, atol=0)
    # not a trivial comparison: the lag really moved away from x0 and follows the sine
    assert np.ptp(ours.series("lag", "x")) > 1.0


def test_swap_without_map_names_the_missing_variables(chain, c_lag_fmu):
    with pytest.raises(Exception, match=r"lag: no variable 'u' .*closest: u_in"):
        run_system(chain, 0.1, 0.01, use={"lag": c_lag_fmu})


def test_timetable_and_parameters_follow_the_map(chain, c_lag_fmu):
    swap = Swap("lag", c_lag_fmu, dict(LAG_MAP))
    result = run_system(chain, 1.0, 0.1, parameters={"lag": {"tau": 0.5}}, use=[swap],
                        timetables=[TimeTable("lag", "u", [0.0], [2.0])])
    np.testing.assert_allclose(result.series("lag", "x_out"), 2.0 * (1 - np.exp(-result.times / 0.5)),
                               rtol=1e-12)


def test_cli_use_and_map_files(tmp_path, chain, c_lag_fmu, capsys):
    flat = tmp_path / "flat.toml"
    flat.write_text('u = "u_in"\nx = "x_out"\n')
    tables = tmp_path / "tables.toml"
    tables.write_text('[lag]\nu = "u_in"\nx = "x_out"\n')
    for map_file in (flat, tables):
        (swap,) = parse_swaps([f"lag={c_lag_fmu}"], [str(map_file)])
        assert swap.component == "lag" and swap.name_map == LAG_MAP
    ssd = write_ssd(chain, tmp_path / "chain.ssd")
    assert main(["check", str(ssd), "--use", f"lag={c_lag_fmu}", "--map", str(flat)]) == 0
    assert "OK" in capsys.readouterr().out
    assert main(["check", str(ssd), "--use", f"lag={c_lag_fmu}"]) == 1
    assert "closest: u_in" in capsys.readouterr().err
