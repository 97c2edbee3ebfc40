# ruff: noqa: E501  (embedded C source and XML keep their natural line lengths)
"""An FMI 2.0 co-simulation FMU written in C that behaves the way vendor FMUs do.

``CVendor`` has variables of every FMI 2.0 type, asks to stop (fmi2Discard with
fmi2Terminated) at ``stop_time``, fails with fmi2Error at ``fail_time`` and logs through the
fmi2CallbackLogger with printf arguments (``"%s: value %g at t=%f"`` and its varargs), as
OpenModelica and Dymola runtimes do. Compiled with gcc against fmpy's FMI 2.0 headers.

Behaviour (outputs are state outputs: computed at initialization and at the end of each step
from the inputs set before it; ``t`` is the time reached):

* ``x`` = t; ``flag`` = x >= ``threshold``; ``count`` = steps done; ``mode`` = 1 + count mod 3
  (Enumeration ``Mode``: idle=1, climb=2, cruise=3);
* ``echo`` = ``k_in`` + 10 ``mode_in`` + 100 ``b_in``; ``s_out`` = ``label`` if ``b_in`` else ``s_in``.
"""

from __future__ import annotations

import shutil
import subprocess
import zipfile
from pathlib import Path

from c_lag_fmu import headers_dir

MODEL_IDENTIFIER = "CVendor"
GUID = "{2f6a4c1e-7b2d-4e0a-9c55-3d1e8f0a7b21}"
LOG_FORMAT = "%s: value %g at t=%f (step %d of %s)"

C_SOURCE = r"""
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "fmi2Functions.h"

enum { VR_U, VR_THRESHOLD, VR_STOP, VR_TERMINATE, VR_LABEL, VR_B_IN, VR_K_IN, VR_MODE_IN, VR_S_IN,
       VR_X, VR_FLAG, VR_COUNT, VR_MODE, VR_ECHO, VR_S_OUT, VR_FAIL, NVARS };
#define TEXT 256

typedef struct {
    double u, threshold, stop_time, fail_time, x, echo;
    int terminate_at_stop, b_in, flag, terminated;
    int k_in, mode_in, count, mode;
    char label[TEXT], s_in[TEXT], s_out[TEXT];
    const fmi2CallbackFunctions *cb;
    char name[128];
} Vendor;

#define LOG(m, status, category, ...) \
    do { if ((m)->cb && (m)->cb->logger) (m)->cb->logger((m)->cb->componentEnvironment, (m)->name, status, category, __VA_ARGS__); } while (0)

static void copy_text(char *to, const char *from) { strncpy(to, from ? from : "", TEXT - 1); to[TEXT - 1] = 0; }

static void update(Vendor *m, double t) {
    m->x = t;
    m->flag = t >= m->threshold;
    m->mode = 1 + m->count % 3;
    m->echo = m->k_in + 10.0 * m->mode_in + 100.0 * (m->b_in != 0);
    copy_text(m->s_out, m->b_in ? m->label : m->s_in);
}

static void defaults(Vendor *m) {  /* every variable at its start value, as after fmi2Instantiate */
    const fmi2CallbackFunctions *cb = m->cb;
    char name[128];
    memcpy(name, m->name, sizeof(name));
    memset(m, 0, sizeof(Vendor));
    m->cb = cb;
    memcpy(m->name, name, sizeof(name));
    m->threshold = 0.5; m->stop_time = 1e9; m->fail_time = 1e9; m->terminate_at_stop = 1; m->mode_in = 1;
    copy_text(m->label, "none");
}

const char* fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char* fmi2GetVersion(void) { return fmi2Version; }
fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cat[]) { return fmi2OK; }

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String res,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    if (type != fmi2CoSimulation || strcmp(guid, "GUID_VALUE") != 0) return NULL;
    Vendor *m = (Vendor *) calloc(1, sizeof(Vendor));
    m->cb = cb;
    strncpy(m->name, name, sizeof(m->name) - 1);
    defaults(m);
    return m;
}
void fmi2FreeInstance(fmi2Component c) { free(c); }
fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean td, fmi2Real tol, fmi2Real t0, fmi2Boolean sd, fmi2Real t1) { return fmi2OK; }
fmi2Status fmi2EnterInitializationMode(fmi2Component c) { update((Vendor *) c, 0.0); return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Vendor *m = c;
    update(m, m->x);
    LOG(m, fmi2OK, "logStatusOK", "%s: initialized with threshold %g and label '%s'", m->name, m->threshold, m->label);
    return fmi2OK;
}
fmi2Status fmi2Terminate(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2Reset(fmi2Component c) { defaults((Vendor *) c); return fmi2OK; }

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    Vendor *m = c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
            case VR_U: v[i] = m->u; break;
            case VR_THRESHOLD: v[i] = m->threshold; break;
            case VR_STOP: v[i] = m->stop_time; break;
            case VR_FAIL: v[i] = m->fail_time; break;
            case VR_X: v[i] = m->x; break;
            case VR_ECHO: v[i] = m->echo; break;
            default: return fmi2Error;
        }
    }
    return fmi2OK;
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    Vendor *m = c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
            case VR_U: m->u = v[i]; break;
            case VR_THRESHOLD: m->threshold = v[i]; break;
            case VR_STOP: m->stop_time = v[i]; break;
            case VR_FAIL: m->fail_time = v[i]; break;
            default: return fmi2Error;
        }
    }
    return fmi2OK;
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    Vendor *m = c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
            case VR_K_IN: v[i] = m->k_in; break;
            case VR_MODE_IN: v[i] = m->mode_in; break;
            case VR_COUNT: v[i] = m->count; break;
            case VR_MODE: v[i] = m->mode; break;
            default: return fmi2Error;
        }
    }
    return fmi2OK;
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    Vendor *m = c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
            case VR_K_IN: m->k_in = v[i]; break;
            case VR_MODE_IN:
                if (v[i] < 1 || v[i] > 3) { LOG(m, fmi2Error, "logStatusError", "%s: mode_in = %d is not a Mode", m->name, v[i]); return fmi2Error; }
                m->mode_in = v[i]; break;
            default: return fmi2Error;
        }
    }
    return fmi2OK;
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
    Vendor *m = c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
            case VR_TERMINATE: v[i] = m->terminate_at_stop; break;
            case VR_B_IN: v[i] = m->b_in; break;
            case VR_FLAG: v[i] = m->flag; break;
            default: return fmi2Error;
        }
    }
    return fmi2OK;
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
    Vendor *m = c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
            case VR_TERMINATE: m->terminate_at_stop = v[i] != 0; break;
            case VR_B_IN: m->b_in = v[i] != 0; break;
            default: return fmi2Error;
        }
    }
    return fmi2OK;
}
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {
    Vendor *m = c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
            case VR_LABEL: v[i] = m->label; break;
            case VR_S_IN: v[i] = m->s_in; break;
            case VR_S_OUT: v[i] = m->s_out; break;
            default: return fmi2Error;
        }
    }
    return fmi2OK;
}
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) {
    Vendor *m = c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
            case VR_LABEL: copy_text(m->label, v[i]); break;
            case VR_S_IN: copy_text(m->s_in, v[i]); break;
            default: return fmi2Error;
        }
    }
    return fmi2OK;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { return fmi2Error; }
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { return fmi2Error; }
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { return fmi2Error; }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) { return fmi2Error; }
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) { return fmi2Error; }
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) { return fmi2Error; }
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
    const fmi2ValueReference z[], size_t nz, const fmi2Real dv[], fmi2Real dz[]) { return fmi2Error; }
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
    const fmi2Integer order[], const fmi2Real value[]) { return fmi2Error; }
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
    const fmi2Integer order[], fmi2Real value[]) { return fmi2Error; }

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean newStep) {
    Vendor *m = c;
    if (t >= m->fail_time - 1e-9) {
        LOG(m, fmi2Error, "logStatusError", "FORMAT_VALUE", m->name, m->threshold, t, m->count, "CVendor");
        return fmi2Error;
    }
    if (t >= m->stop_time - 1e-9) {
        m->terminated = m->terminate_at_stop;
        LOG(m, fmi2Discard, "logStatusDiscard", "%s: step from t=%g discarded (terminate: %d)", m->name, t, m->terminated);
        return fmi2Discard;
    }
    m->count += 1;
    update(m, t + h);
    return fmi2OK;
}
fmi2Status fmi2CancelStep(fmi2Component c) { return fmi2Error; }
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *v) { return fmi2Discard; }
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *v) { return fmi2Discard; }
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *v) { return fmi2Discard; }
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v) {
    if (s != fmi2Terminated) return fmi2Discard;
    *v = ((Vendor *) c)->terminated;
    return fmi2OK;
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *v) { return fmi2Discard; }
""".replace("GUID_VALUE", GUID).replace("FORMAT_VALUE", LOG_FORMAT)

MODEL_DESCRIPTION = f"""<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="CVendor" guid="{GUID}" generationTool="gcc (test)"
    variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions><Unit name="s"><BaseUnit s="1"/></Unit></UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Mode">
      <Enumeration><Item name="idle" value="1"/><Item name="climb" value="2"/><Item name="cruise" value="3"/></Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" causality="input" variability="continuous"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="threshold" valueReference="1" causality="parameter" variability="fixed" initial="exact"><Real start="0.5"/></ScalarVariable>
    <ScalarVariable name="stop_time" valueReference="2" causality="parameter" variability="fixed" initial="exact"><Real start="1e9"/></ScalarVariable>
    <ScalarVariable name="terminate_at_stop" valueReference="3" causality="parameter" variability="fixed" initial="exact"><Boolean start="true"/></ScalarVariable>
    <ScalarVariable name="label" valueReference="4" causality="parameter" variability="fixed" initial="exact"><String start="none"/></ScalarVariable>
    <ScalarVariable name="b_in" valueReference="5" causality="input" variability="discrete"><Boolean start="false"/></ScalarVariable>
    <ScalarVariable name="k_in" valueReference="6" causality="input" variability="discrete"><Integer start="0"/></ScalarVariable>
    <ScalarVariable name="mode_in" valueReference="7" causality="input" variability="discrete"><Enumeration declaredType="Mode" start="1"/></ScalarVariable>
    <ScalarVariable name="s_in" valueReference="8" causality="input" variability="discrete"><String start=""/></ScalarVariable>
    <ScalarVariable name="x" valueReference="9" causality="output" variability="continuous" initial="calculated"><Real unit="s"/></ScalarVariable>
    <ScalarVariable name="flag" valueReference="10" causality="output" variability="discrete" initial="calculated"><Boolean/></ScalarVariable>
    <ScalarVariable name="count" valueReference="11" causality="output" variability="discrete" initial="calculated"><Integer/></ScalarVariable>
    <ScalarVariable name="mode" valueReference="12" causality="output" variability="discrete" initial="calculated"><Enumeration declaredType="Mode"/></ScalarVariable>
    <ScalarVariable name="echo" valueReference="13" causality="output" variability="discrete" initial="calculated"><Real/></ScalarVariable>
    <ScalarVariable name="s_out" valueReference="14" causality="output" variability="discrete" initial="calculated"><String/></ScalarVariable>
    <ScalarVariable name="fail_time" valueReference="15" causality="parameter" variability="fixed" initial="exact"><Real start="1e9"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="10" dependencies=""/><Unknown index="11" dependencies=""/><Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/><Unknown index="14" dependencies=""/><Unknown index="15" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="10" dependencies=""/><Unknown index="11" dependencies=""/><Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/><Unknown index="14" dependencies=""/><Unknown index="15" dependencies=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
"""


def compile_shared(source: str, work: Path, library: Path, *extra: Path) -> Path:
    """``source`` (and ``extra`` C files) compiled by gcc into the shared ``library``."""
    gcc = shutil.which("gcc")
    if gcc is None:
        raise RuntimeError("gcc not found: cannot compile the C test FMU")
    library.parent.mkdir(parents=True, exist_ok=True)
    main = work / f"{library.stem}.c"
    main.write_text(source)
    subprocess.run([gcc, "-shared", "-fPIC", "-O2", "-Wall", "-Wno-unused-variable", f"-I{headers_dir()}",
                    str(main), *map(str, extra), "-o", str(library), "-lm"],
                   check=True, capture_output=True, text=True)
    return main


def pack_fmu(fmu: Path, model_description: str, library: Path, platform: str, source: Path) -> Path:
    """Zip ``modelDescription.xml``, the binary under ``binaries/<platform>`` and the C source."""
    with zipfile.ZipFile(fmu, "w", zipfile.ZIP_DEFLATED) as archive:
        archive.writestr("modelDescription.xml", model_description)
        archive.write(library, f"binaries/{platform}/{library.name}")
        archive.write(source, f"sources/{source.name}")
    return fmu


def build_c_vendor(out_dir: Path) -> Path:
    """Compile the vendor-like FMU into ``out_dir/CVendor.fmu`` (needs gcc)."""
    work = out_dir / "cvendor_src"
    library = work / "binaries" / "linux64" / f"{MODEL_IDENTIFIER}.so"
    source = compile_shared(C_SOURCE, work, library)
    return pack_fmu(out_dir / f"{MODEL_IDENTIFIER}.fmu", MODEL_DESCRIPTION, library, "linux64", source)
