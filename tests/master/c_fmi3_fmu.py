# ruff: noqa: E501  (embedded C source and XML keep their natural line lengths)
"""An FMI 3.0 co-simulation FMU written in C (``CStep3``), compiled with gcc against fmpy's headers.

Behaviour (state outputs, computed at initialization and at the end of each step from the
inputs set before it):

* ``y`` += h ``gain`` ``u`` (explicit Euler: with ``u`` = t the exact left Riemann sum of
  gain * t); ``n`` = steps done (Int32); ``on`` = y > ``limit`` (Boolean);
* ``echo`` = ``k_in`` + 100 ``b_in``; ``tag`` = ``label`` (String);
* at ``stop_time`` fmi3DoStep sets terminateSimulation, at ``early_time`` it returns early
  (earlyReturn, although the master does not allow it), at ``fail_time`` it logs and fails.

:func:`model_description` can declare extra variables the master does not support (a Float32,
an array, a clock) without changing the binary: the master must refuse to use them.
"""

from __future__ import annotations

from pathlib import Path

from c_vendor_fmu import compile_shared, pack_fmu
from fmpy.fmi3 import FMU3Slave

MODEL_IDENTIFIER = "CStep3"
TOKEN = "{7d1b3f52-0c4e-4a8e-b2f6-91a0c3e5d417}"

C_SOURCE = r"""
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "fmi3Functions.h"

enum { VR_TIME, VR_U, VR_GAIN, VR_Y, VR_N, VR_ON, VR_LIMIT, VR_B_IN, VR_K_IN, VR_ECHO, VR_STOP, VR_EARLY,
       VR_FAIL, VR_LABEL, VR_TAG };
#define TEXT 256

typedef struct {
    double time, u, gain, y, limit, echo, stop_time, early_time, fail_time;
    int n, k_in;
    bool on, b_in;
    char label[TEXT], name[128];
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
} Step3;

static void update(Step3 *m) { m->on = m->y > m->limit; m->echo = m->k_in + 100.0 * m->b_in; }

static void defaults(Step3 *m) {  /* every variable at its start value, as after instantiation */
    m->time = m->u = m->y = m->echo = 0.0; m->n = m->k_in = 0; m->on = m->b_in = false;
    m->gain = 2.0; m->limit = 1.0; m->stop_time = 1e9; m->early_time = 1e9; m->fail_time = 1e9;
    strcpy(m->label, "none");
}

const char* fmi3GetVersion(void) { return fmi3Version; }
fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t n, const fmi3String cat[]) { return fmi3OK; }

fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String resources,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
    const fmi3ValueReference required[], size_t nRequired, fmi3InstanceEnvironment env,
    fmi3LogMessageCallback log, fmi3IntermediateUpdateCallback intermediate) {
    if (strcmp(token, "TOKEN_VALUE") != 0 || eventModeUsed) return NULL;
    Step3 *m = (Step3 *) calloc(1, sizeof(Step3));
    strncpy(m->name, name, sizeof(m->name) - 1);
    m->env = env; m->log = log;
    defaults(m);
    return m;
}
void fmi3FreeInstance(fmi3Instance c) { free(c); }
fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean td, fmi3Float64 tol, fmi3Float64 t0, fmi3Boolean sd, fmi3Float64 t1) {
    Step3 *m = c; m->time = t0; update(m); return fmi3OK;
}
fmi3Status fmi3ExitInitializationMode(fmi3Instance c) { update((Step3 *) c); return fmi3OK; }
fmi3Status fmi3Terminate(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3Reset(fmi3Instance c) { defaults((Step3 *) c); return fmi3OK; }

static double *real_of(Step3 *m, fmi3ValueReference vr) {
    switch (vr) {
        case VR_TIME: return &m->time; case VR_U: return &m->u; case VR_GAIN: return &m->gain; case VR_Y: return &m->y;
        case VR_LIMIT: return &m->limit; case VR_ECHO: return &m->echo; case VR_STOP: return &m->stop_time;
        case VR_EARLY: return &m->early_time; case VR_FAIL: return &m->fail_time; default: return NULL;
    }
}
fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 v[], size_t nv) {
    if (nv != nvr) return fmi3Error;
    for (size_t i = 0; i < nvr; i++) { double *p = real_of(c, vr[i]); if (!p) return fmi3Error; v[i] = *p; }
    return fmi3OK;
}
fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Float64 v[], size_t nv) {
    if (nv != nvr) return fmi3Error;
    for (size_t i = 0; i < nvr; i++) { double *p = real_of(c, vr[i]); if (!p || vr[i] == VR_Y || vr[i] == VR_ECHO) return fmi3Error; *p = v[i]; }
    return fmi3OK;
}
fmi3Status fmi3GetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Int32 v[], size_t nv) {
    Step3 *m = c;
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] == VR_N) v[i] = m->n; else if (vr[i] == VR_K_IN) v[i] = m->k_in; else return fmi3Error;
    }
    return fmi3OK;
}
fmi3Status fmi3SetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Int32 v[], size_t nv) {
    Step3 *m = c;
    for (size_t i = 0; i < nvr; i++) { if (vr[i] != VR_K_IN) return fmi3Error; m->k_in = v[i]; }
    return fmi3OK;
}
fmi3Status fmi3GetBoolean(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Boolean v[], size_t nv) {
    Step3 *m = c;
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] == VR_ON) v[i] = m->on; else if (vr[i] == VR_B_IN) v[i] = m->b_in; else return fmi3Error;
    }
    return fmi3OK;
}
fmi3Status fmi3SetBoolean(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Boolean v[], size_t nv) {
    Step3 *m = c;
    for (size_t i = 0; i < nvr; i++) { if (vr[i] != VR_B_IN) return fmi3Error; m->b_in = v[i]; }
    return fmi3OK;
}
fmi3Status fmi3GetString(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3String v[], size_t nv) {
    Step3 *m = c;
    for (size_t i = 0; i < nvr; i++) { if (vr[i] != VR_LABEL && vr[i] != VR_TAG) return fmi3Error; v[i] = m->label; }
    return fmi3OK;
}
fmi3Status fmi3SetString(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3String v[], size_t nv) {
    Step3 *m = c;
    for (size_t i = 0; i < nvr; i++) { if (vr[i] != VR_LABEL) return fmi3Error; strncpy(m->label, v[i], TEXT - 1); }
    return fmi3OK;
}
fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h, fmi3Boolean noSetPrior,
                      fmi3Boolean *eventNeeded, fmi3Boolean *terminate, fmi3Boolean *early, fmi3Float64 *last) {
    Step3 *m = c;
    *eventNeeded = false; *terminate = false; *early = false; *last = t;
    if (t >= m->fail_time - 1e-9) {
        char text[200];
        snprintf(text, sizeof(text), "%s: y = %g too large at t=%g", m->name, m->y, t);
        if (m->log) m->log(m->env, fmi3Error, "logStatusError", text);
        return fmi3Error;
    }
    if (t >= m->stop_time - 1e-9) { *terminate = true; return fmi3OK; }
    if (t >= m->early_time - 1e-9) { *early = true; *last = t + 0.5 * h; m->time = *last; return fmi3OK; }
    m->y += h * m->gain * m->u;
    m->n += 1;
    m->time = t + h;
    *last = m->time;
    update(m);
    return fmi3OK;
}
""".replace("TOKEN_VALUE", TOKEN)

IMPLEMENTED = {"fmi3GetVersion", "fmi3SetDebugLogging", "fmi3InstantiateCoSimulation", "fmi3FreeInstance",
               "fmi3EnterInitializationMode", "fmi3ExitInitializationMode", "fmi3Terminate", "fmi3Reset",
               "fmi3GetFloat64", "fmi3SetFloat64", "fmi3GetInt32", "fmi3SetInt32", "fmi3GetBoolean",
               "fmi3SetBoolean", "fmi3GetString", "fmi3SetString", "fmi3DoStep"}

VARIABLES = """
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="u" valueReference="1" causality="input" start="0"/>
    <Float64 name="gain" valueReference="2" causality="parameter" variability="fixed" start="2"/>
    <Float64 name="y" valueReference="3" causality="output"/>
    <Int32 name="n" valueReference="4" causality="output" variability="discrete"/>
    <Boolean name="on" valueReference="5" causality="output" variability="discrete"/>
    <Float64 name="limit" valueReference="6" causality="parameter" variability="fixed" start="1"/>
    <Boolean name="b_in" valueReference="7" causality="input" variability="discrete" start="false"/>
    <Int32 name="k_in" valueReference="8" causality="input" variability="discrete" start="0"/>
    <Float64 name="echo" valueReference="9" causality="output" variability="discrete"/>
    <Float64 name="stop_time" valueReference="10" causality="parameter" variability="fixed" start="1e9"/>
    <Float64 name="early_time" valueReference="11" causality="parameter" variability="fixed" start="1e9"/>
    <Float64 name="fail_time" valueReference="12" causality="parameter" variability="fixed" start="1e9"/>
    <String name="label" valueReference="13" causality="parameter" variability="fixed"><Start value="none"/></String>
    <String name="tag" valueReference="14" causality="output" variability="discrete"/>"""
OUTPUTS = (3, 4, 5, 9, 14)

#: declarations the binary does not implement, by the feature they stand for
EXTRAS = {
    "float32": ('<Float32 name="f32" valueReference="20" causality="output"/>', 20),
    "array": ('<Float64 name="vec" valueReference="21" causality="output"><Dimension start="3"/></Float64>', 21),
    "clock": ('<Clock name="tick" valueReference="22" causality="output" intervalVariability="constant" '
              'intervalDecimal="0.1"/>', 22),
}


def model_description(extras: tuple[str, ...] = ()) -> str:
    """The modelDescription.xml, with the :data:`EXTRAS` named in ``extras`` declared too."""
    variables = VARIABLES + "".join(f"\n    {EXTRAS[e][0]}" for e in extras)
    outputs = list(OUTPUTS) + [EXTRAS[e][1] for e in extras]
    structure = "".join(f'\n    <Output valueReference="{vr}" dependencies=""/>' for vr in outputs)
    structure += "".join(f'\n    <InitialUnknown valueReference="{vr}" dependencies=""/>' for vr in outputs
                         if vr not in (22,))
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="CStep3" instantiationToken="{TOKEN}" generationTool="gcc (test)">
  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" canHandleVariableCommunicationStepSize="true"
      canReturnEarlyAfterIntermediateUpdate="false"/>
  <ModelVariables>{variables}
  </ModelVariables>
  <ModelStructure>{structure}
  </ModelStructure>
</fmiModelDescription>
"""


def stubs_source() -> str:
    """Every other FMI 3.0 function (fmpy binds them all): returns fmi3Error (3), never called."""
    names = sorted(n for n in dir(FMU3Slave) if n.startswith("fmi3") and n not in IMPLEMENTED)
    return "".join(f"int {name}(void) {{ return 3; }}\n" for name in names)


def build_c_fmi3(out_dir: Path, extras: tuple[str, ...] = ()) -> Path:
    """Compile CStep3 into ``out_dir/CStep3[_<extras>].fmu`` (needs gcc)."""
    work = out_dir / "cstep3_src"
    library = work / "binaries" / "x86_64-linux" / f"{MODEL_IDENTIFIER}.so"
    if not library.exists():
        stubs = work / "stubs.c"
        work.mkdir(parents=True, exist_ok=True)
        stubs.write_text(stubs_source())
        compile_shared(C_SOURCE, work, library, stubs)
    name = "_".join((MODEL_IDENTIFIER, *extras))
    return pack_fmu(out_dir / f"{name}.fmu", model_description(extras), library, "x86_64-linux",
                    work / f"{MODEL_IDENTIFIER}.c")
