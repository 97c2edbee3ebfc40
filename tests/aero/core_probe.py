"""Replay the recorded inputs through one copy of the aero core or one Aero.fmu, in this process.

Run in a fresh interpreter by test_aero_replay.py (a test process has the source core imported
already, and pythonfmu runs an FMU's modules in the interpreter that loads it)::

    python core_probe.py core PACKAGE_DIR DATA_FOLDER [OUT.npz]   # PACKAGE_DIR holds upset_aero and
                                                                   # upset_common[_<digest>]
    python core_probe.py fmu FMU_FILE                     # through fmpy, the FMU's own core

Prints one JSON object: the core report (upset_common.compiled.core_report; for an FMU, its log
messages), which modules ran compiled, and the outputs' differences from the recorded ones
("failures": one line per output beyond the tolerances of test_aero_replay.assert_same_outputs).
With ``OUT.npz`` a core probe also writes every output (``<case>__<output>``) there.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
#: Cases replayed through an FMU (one variant of each build-up, the default first).
FMU_CASES = ("enhanced", "t2", "roll_asym")


def _failures(case: str, got: dict, recorded: dict) -> list[str]:
    import test_aero_replay as t

    try:
        t.assert_same_outputs(case, got, recorded)
    except AssertionError as error:
        return [f"{case}: {str(error).splitlines()[0]}"]
    return []


def _compiled_helpers():
    """core_report and is_compiled of the shared package the loaded core uses (upset_common, or
    its bundled copy ``upset_common_<digest>`` inside an FMU)."""
    from upset.build import COMMON_NAME

    module = next(module for name, module in sys.modules.items()
                  if name.endswith(".compiled") and COMMON_NAME.fullmatch(name.rpartition(".")[0]))
    return module.core_report, module.is_compiled


def probe_core(package_dir: str, data_folder: str, out_file: str | None = None) -> dict:
    sys.path[:0] = [package_dir, str(HERE), str(HERE.parents[1])]
    import numpy as np
    import test_aero_replay as t
    from replay_fixture import CASES, evaluate_case

    import upset_aero.model  # noqa: F401  (imports the whole core)

    core_report, is_compiled = _compiled_helpers()

    with np.load(t.FIXTURE) as data:
        recorded = {k: data[k] for k in data.files}
    names = tuple(recorded["input_names"])
    failures = []
    outputs = {}
    for case in CASES:
        got = evaluate_case(Path(data_folder), case, recorded["inputs"], names)
        failures += _failures(case, got, recorded)
        outputs.update({f"{case}__{key}": value for key, value in got.items()})
    if out_file:
        np.savez(out_file, **outputs)
    modules = {n.rpartition(".")[2]: is_compiled(m) for n, m in sys.modules.items()
               if n.startswith("upset_aero.") and m is not None}
    return {"report": core_report("upset_aero"), "compiled": modules, "failures": failures}


def probe_fmu(fmu_file: str) -> dict:
    sys.path[:0] = [str(HERE), str(HERE.parents[1])]
    import numpy as np
    import test_aero_replay as t
    from fmpy import extract

    from master.instances import LOG_SINKS, new_instance
    from master.interface import read_interface

    unzipped = extract(fmu_file)
    sys.path.insert(0, str(Path(unzipped) / "resources"))   # the FMU's own core for the names
    LOG_SINKS["probe"] = {}
    slave = new_instance("probe", read_interface(fmu_file))
    slave.setupExperiment(startTime=0.0)
    messages = [text for _, text in LOG_SINKS["probe"].get("probe", [])]
    slave.terminate()
    slave.freeInstance()
    with np.load(t.FIXTURE) as data:
        recorded = {k: data[k] for k in data.files}
    names = tuple(recorded["input_names"])
    failures = []
    for case in FMU_CASES:
        failures += _failures(case, t.fmu_outputs(fmu_file, case, recorded["inputs"], names), recorded)
    _, is_compiled = _compiled_helpers()
    modules = {n.rpartition(".")[2]: is_compiled(m) for n, m in sys.modules.items()
               if n.startswith("upset_aero.") and m is not None}
    return {"report": " | ".join(messages), "compiled": modules, "failures": failures}


if __name__ == "__main__":
    kind, *args = sys.argv[1:]
    result = probe_core(*args) if kind == "core" else probe_fmu(*args)
    print(json.dumps(result))
