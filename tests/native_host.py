# ruff: noqa: E501  (embedded C source and XML keep their natural line lengths)
"""A minimal FMI 2.0 host in C (no Python inside): shows what a non-Python tool needs for pythonfmu FMUs.

``host <binary.so> <resources-uri> <guid> <instance> <vr> <steps> <h> [leave]`` instantiates the
FMU, initializes it, steps it and prints the Real variable ``vr`` after each step. After freeing
the instance it calls the library's ``finalizePythonInterpreter`` where it exports one, as
docs/third_party_tools.md tells a C host running third-party pythonfmu FMUs (pythonfmu 0.7
releases that state twice at exit), unless a ninth argument asks it to leave the state to the
FMU (this project's units register the release themselves, ``upset_common.exit_release``).
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import fmpy

HOST_C = r"""
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include "fmi2Functions.h"

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    va_list args; va_start(args, message);
    fprintf(stderr, "[%s status %d] ", name, (int) status); vfprintf(stderr, message, args);
    fprintf(stderr, "\n"); va_end(args);
}

#define LOAD(T, name) T name = (T) dlsym(lib, #name); if (!name) { fprintf(stderr, "missing %s\n", #name); return 3; }

int main(int argc, char **argv) {
    if (argc != 8 && argc != 9) { fprintf(stderr, "usage\n"); return 2; }
    void *lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "dlopen failed: %s\n", dlerror()); return 4; }
    LOAD(fmi2InstantiateTYPE *, fmi2Instantiate)
    LOAD(fmi2SetupExperimentTYPE *, fmi2SetupExperiment)
    LOAD(fmi2EnterInitializationModeTYPE *, fmi2EnterInitializationMode)
    LOAD(fmi2ExitInitializationModeTYPE *, fmi2ExitInitializationMode)
    LOAD(fmi2DoStepTYPE *, fmi2DoStep)
    LOAD(fmi2GetRealTYPE *, fmi2GetReal)
    LOAD(fmi2TerminateTYPE *, fmi2Terminate)
    LOAD(fmi2FreeInstanceTYPE *, fmi2FreeInstance)
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    fmi2Component c = fmi2Instantiate(argv[4], fmi2CoSimulation, argv[3], argv[2], &callbacks, fmi2False, fmi2True);
    if (!c) { fprintf(stderr, "fmi2Instantiate failed\n"); return 5; }
    fmi2ValueReference vr = (fmi2ValueReference) atoi(argv[5]);
    int steps = atoi(argv[6]); double h = atof(argv[7]), value = 0.0;
    if (fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) > fmi2Warning) return 6;
    if (fmi2EnterInitializationMode(c) > fmi2Warning || fmi2ExitInitializationMode(c) > fmi2Warning) return 7;
    for (int k = 0; k < steps; k++) {
        if (fmi2DoStep(c, k * h, h, fmi2True) > fmi2Warning) return 8;
        if (fmi2GetReal(c, &vr, 1, &value) > fmi2Warning) return 9;
        printf("%.17g\n", value);
    }
    fmi2Terminate(c);
    fmi2FreeInstance(c);
    /* pythonfmu 0.7 releases its interpreter state twice at exit: drop the library's reference
       first, as docs/third_party_tools.md tells other hosts to (a no-op for other FMUs) */
    void (*release)(void) = (void (*)(void)) dlsym(lib, "finalizePythonInterpreter");
    if (release && argc == 8) release();
    return 0;
}
"""


def build_host(out_dir: Path) -> Path:
    """Compile the host with gcc against fmpy's FMI 2.0 headers."""
    gcc = shutil.which("gcc")
    if gcc is None:
        raise RuntimeError("gcc not found")
    source = out_dir / "host.c"
    source.write_text(HOST_C)
    binary = out_dir / "fmi_host"
    subprocess.run([gcc, "-O1", f"-I{Path(fmpy.__file__).parent / 'c-code'}", str(source), "-o", str(binary),
                    "-ldl"], check=True, capture_output=True, text=True)
    return binary


def libpython() -> Path:
    """The shared libpython of the interpreter that built the FMUs."""
    return Path(sysconfig.get_config_var("LIBDIR")) / sysconfig.get_config_var("LDLIBRARY")


def python_environment() -> dict[str, str]:
    """What a non-Python host must set for a pythonfmu FMU (see docs/third_party_tools.md)."""
    site = [p for p in sys.path if p.endswith("site-packages")]
    return {"LD_PRELOAD": str(libpython()), "PYTHONHOME": sys.base_prefix,
            "PYTHONPATH": ":".join(site)}
