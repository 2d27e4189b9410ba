/* fmi2_wrapper.c - the FMI 2.0 API (Co-Simulation and Model Exchange) over model.h.
 * Generic: knows nothing of the model but the functions declared in model.h. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "fmi2Functions.h"
#include "model.h"

typedef enum { PH_INSTANTIATED, PH_INIT, PH_EVENT, PH_CONTINUOUS, PH_STEP,
               PH_TERMINATED, PH_FATAL } Phase;

typedef struct {
    Model *model;
    fmi2Type type;
    char *name;
    fmi2CallbackFunctions cb;
    fmi2Boolean logging_on;
    Phase phase;
    double start_time;
    double time;
    fmi2Boolean terminated;      /* the model asked to end the simulation (doStep) */
} Instance;

#define INST ((Instance *)c)

static void log_msg(Instance *in, fmi2Status status, const char *category, const char *text) {
    if (in->cb.logger && (status != fmi2OK || in->logging_on))
        in->cb.logger(in->cb.componentEnvironment, in->name, status, category, "%s", text);
}

/* map a model status, logging the model's message on failure */
static fmi2Status result(Instance *in, ModelStatus st, const char *call) {
    if (st >= MODEL_WARNING) {
        char text[400];
        snprintf(text, sizeof text, "%s: %s", call, model_message(in->model));
        log_msg(in, (fmi2Status)st, st >= MODEL_ERROR ? "logStatusError" : "logStatusWarning", text);
        if (st == MODEL_FATAL) in->phase = PH_FATAL;
    }
    return (fmi2Status)st;
}

static fmi2Status refuse(Instance *in, const char *call, const char *why) {
    char text[400];
    snprintf(text, sizeof text, "%s: %s", call, why);
    log_msg(in, fmi2Error, "logStatusError", text);
    return fmi2Error;
}

#define GUARD(call) do { if (!c) return fmi2Error; \
    if (INST->phase == PH_FATAL) return fmi2Fatal; } while (0)

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t n,
                               const fmi2String categories[]) {
    (void)n; (void)categories;
    GUARD("fmi2SetDebugLogging");
    INST->logging_on = loggingOn;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String resourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    (void)resourceLocation; (void)visible;
    if (!functions || !functions->allocateMemory || !functions->freeMemory) return NULL;
    if (!instanceName) instanceName = "";
    if (!fmuGUID || strcmp(fmuGUID, MODEL_TOKEN) != 0) {
        if (functions->logger)
            functions->logger(functions->componentEnvironment, instanceName, fmi2Error,
                              "logStatusError", "fmi2Instantiate: wrong GUID %s, expected %s",
                              fmuGUID ? fmuGUID : "(null)", MODEL_TOKEN);
        return NULL;
    }
    Instance *in = (Instance *)functions->allocateMemory(1, sizeof(Instance));
    if (!in) return NULL;
    in->model = (Model *)functions->allocateMemory(1, model_size());
    in->name = (char *)functions->allocateMemory(strlen(instanceName) + 1, 1);
    if (!in->model || !in->name) return NULL;
    strcpy(in->name, instanceName);
    in->type = fmuType;
    in->cb = *functions;
    in->logging_on = loggingOn;
    in->phase = PH_INSTANTIATED;
    model_reset(in->model);
    return in;
}

void fmi2FreeInstance(fmi2Component c) {
    if (!c) return;
    fmi2CallbackFreeMemory free_memory = INST->cb.freeMemory;
    free_memory(INST->model);
    free_memory(INST->name);
    free_memory(c);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    (void)toleranceDefined; (void)tolerance; (void)stopTimeDefined; (void)stopTime;
    GUARD("fmi2SetupExperiment");
    INST->start_time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    GUARD("fmi2EnterInitializationMode");
    INST->phase = PH_INIT;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    GUARD("fmi2ExitInitializationMode");
    fmi2Status st = result(INST, model_initialize(INST->model, INST->start_time),
                           "fmi2ExitInitializationMode");
    if (st >= fmi2Error) return st;
    INST->time = INST->start_time;
    INST->phase = INST->type == fmi2ModelExchange ? PH_EVENT : PH_STEP;
    return st;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    GUARD("fmi2Terminate");
    INST->phase = PH_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    GUARD("fmi2Reset");
    model_reset(INST->model);
    INST->phase = PH_INSTANTIATED; INST->terminated = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    GUARD("fmi2GetReal");
    for (size_t k = 0; k < nvr; k++) {
        ModelStatus st = model_get_real(INST->model, vr[k], &value[k]);
        if (st >= MODEL_ERROR) return result(INST, st, "fmi2GetReal");
    }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    GUARD("fmi2GetInteger");
    for (size_t k = 0; k < nvr; k++) {
        ModelStatus st = model_get_int(INST->model, vr[k], &value[k]);
        if (st >= MODEL_ERROR) return result(INST, st, "fmi2GetInteger");
    }
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    GUARD("fmi2GetBoolean");
    for (size_t k = 0; k < nvr; k++) {
        int v = 0;
        ModelStatus st = model_get_int(INST->model, vr[k], &v);
        if (st >= MODEL_ERROR) return result(INST, st, "fmi2GetBoolean");
        value[k] = v ? fmi2True : fmi2False;
    }
    return fmi2OK;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    (void)vr; (void)value;
    GUARD("fmi2GetString");
    return nvr ? refuse(INST, "fmi2GetString", "the model has no String variables") : fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    GUARD("fmi2SetReal");
    for (size_t k = 0; k < nvr; k++) {
        ModelStatus st = model_set_real(INST->model, vr[k], value[k]);
        if (st >= MODEL_ERROR) return result(INST, st, "fmi2SetReal");
    }
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    GUARD("fmi2SetInteger");
    for (size_t k = 0; k < nvr; k++) {
        ModelStatus st = model_set_int(INST->model, vr[k], value[k]);
        if (st >= MODEL_ERROR) return result(INST, st, "fmi2SetInteger");
    }
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    GUARD("fmi2SetBoolean");
    for (size_t k = 0; k < nvr; k++) {
        ModelStatus st = model_set_int(INST->model, vr[k], value[k] ? 1 : 0);
        if (st >= MODEL_ERROR) return result(INST, st, "fmi2SetBoolean");
    }
    return fmi2OK;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    (void)vr; (void)value;
    GUARD("fmi2SetString");
    return nvr ? refuse(INST, "fmi2SetString", "the model has no String variables") : fmi2OK;
}

/* ---- FMU state: the instance's phase and time and the Model's bytes (plain data) ---- */
typedef struct { unsigned magic; size_t model_bytes; Phase phase; double time;
                 fmi2Boolean terminated; } Saved;
#define SAVED_MAGIC 0x434b5031u   /* "CKP1" */
#define SAVED_SIZE (sizeof(Saved) + model_size())

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) {
    GUARD("fmi2GetFMUstate");
    if (!s) return refuse(INST, "fmi2GetFMUstate", "null state pointer");
    Saved *v = (Saved *)(*s ? *s : INST->cb.allocateMemory(1, SAVED_SIZE));
    if (!v) return refuse(INST, "fmi2GetFMUstate", "out of memory");
    v->magic = SAVED_MAGIC; v->model_bytes = model_size(); v->phase = INST->phase;
    v->time = INST->time; v->terminated = INST->terminated;
    memcpy(v + 1, INST->model, model_size());
    *s = v;
    return fmi2OK;
}
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) {
    GUARD("fmi2SetFMUstate");
    const Saved *v = (const Saved *)s;
    if (!v || v->magic != SAVED_MAGIC || v->model_bytes != model_size())
        return refuse(INST, "fmi2SetFMUstate", "not a state of this model");
    INST->phase = v->phase; INST->time = v->time; INST->terminated = v->terminated;
    memcpy(INST->model, v + 1, model_size());
    return fmi2OK;
}
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) {
    GUARD("fmi2FreeFMUstate");
    if (s && *s) { INST->cb.freeMemory(*s); *s = NULL; }
    return fmi2OK;
}
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) {
    (void)s; GUARD("fmi2SerializedFMUstateSize");
    *n = SAVED_SIZE;
    return fmi2OK;
}
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) {
    GUARD("fmi2SerializeFMUstate");
    if (!s || n < SAVED_SIZE) return refuse(INST, "fmi2SerializeFMUstate", "buffer too small");
    memcpy(b, s, SAVED_SIZE);
    return fmi2OK;
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) {
    GUARD("fmi2DeSerializeFMUstate");
    Saved head;
    if (n != SAVED_SIZE) return refuse(INST, "fmi2DeSerializeFMUstate", "wrong size");
    memcpy(&head, b, sizeof head);
    if (head.magic != SAVED_MAGIC || head.model_bytes != model_size())
        return refuse(INST, "fmi2DeSerializeFMUstate", "not a state of this model");
    void *v = INST->cb.allocateMemory(1, SAVED_SIZE);
    if (!v) return refuse(INST, "fmi2DeSerializeFMUstate", "out of memory");
    memcpy(v, b, SAVED_SIZE);
    *s = v;
    return fmi2OK;
}
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference k[], size_t nk,
                                        const fmi2Real dk[], fmi2Real du[]) {
    (void)u; (void)nu; (void)k; (void)nk; (void)dk; (void)du;
    GUARD("fmi2GetDirectionalDerivative");
    return refuse(INST, "fmi2GetDirectionalDerivative", "not supported");
}

/* ---- Model Exchange ---------------------------------------------------------------- */
fmi2Status fmi2EnterEventMode(fmi2Component c) {
    GUARD("fmi2EnterEventMode");
    INST->phase = PH_EVENT;
    return fmi2OK;
}

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) {
    GUARD("fmi2NewDiscreteStates");
    int changed = 0, term = 0;
    double next = -1.0;
    fmi2Status st = result(INST, model_event_update(INST->model, &changed, &term, &next),
                           "fmi2NewDiscreteStates");
    info->newDiscreteStatesNeeded = fmi2False;
    info->terminateSimulation = term ? fmi2True : fmi2False;
    info->nominalsOfContinuousStatesChanged = fmi2False;
    info->valuesOfContinuousStatesChanged = changed ? fmi2True : fmi2False;
    info->nextEventTimeDefined = next >= 0.0 ? fmi2True : fmi2False;
    info->nextEventTime = next >= 0.0 ? next : 0.0;
    return st;
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) {
    GUARD("fmi2EnterContinuousTimeMode");
    INST->phase = PH_CONTINUOUS;
    return fmi2OK;
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode, fmi2Boolean *terminateSimulation) {
    (void)noSetFMUStatePriorToCurrentPoint;
    GUARD("fmi2CompletedIntegratorStep");
    *enterEventMode = fmi2False;
    *terminateSimulation = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) {
    GUARD("fmi2SetTime");
    INST->time = time;
    model_set_time(INST->model, time);
    return fmi2OK;
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
    GUARD("fmi2SetContinuousStates");
    if (nx != MODEL_NX) return refuse(INST, "fmi2SetContinuousStates", "wrong number of states");
    model_set_states(INST->model, x);
    return fmi2OK;
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t nx) {
    GUARD("fmi2GetDerivatives");
    if (nx != MODEL_NX) return refuse(INST, "fmi2GetDerivatives", "wrong number of states");
    return result(INST, model_derivatives(INST->model, dx), "fmi2GetDerivatives");
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t nz) {
    GUARD("fmi2GetEventIndicators");
    if (nz != MODEL_NZ) return refuse(INST, "fmi2GetEventIndicators", "wrong number of event indicators");
    return result(INST, model_event_indicators(INST->model, z), "fmi2GetEventIndicators");
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
    GUARD("fmi2GetContinuousStates");
    if (nx != MODEL_NX) return refuse(INST, "fmi2GetContinuousStates", "wrong number of states");
    model_get_states(INST->model, x);
    return fmi2OK;
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx) {
    GUARD("fmi2GetNominalsOfContinuousStates");
    for (size_t k = 0; k < nx; k++) x_nominal[k] = 1.0;
    return fmi2OK;
}

/* ---- Co-Simulation ----------------------------------------------------------------- */
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    (void)vr; (void)nvr; (void)order; (void)value;
    GUARD("fmi2SetRealInputDerivatives");
    return refuse(INST, "fmi2SetRealInputDerivatives", "not supported (canInterpolateInputs=false)");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    (void)vr; (void)nvr; (void)order; (void)value;
    GUARD("fmi2GetRealOutputDerivatives");
    return refuse(INST, "fmi2GetRealOutputDerivatives", "not supported (maxOutputDerivativeOrder=0)");
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    (void)noSetFMUStatePriorToCurrentPoint;
    GUARD("fmi2DoStep");
    if (INST->phase != PH_STEP) return refuse(INST, "fmi2DoStep", "not in step mode");
    if (fabs(t - INST->time) > 1e-9 * fmax(1.0, fabs(t))) {
        char why[160];
        snprintf(why, sizeof why, "currentCommunicationPoint %.17g differs from the FMU time %.17g",
                 t, INST->time);
        return refuse(INST, "fmi2DoStep", why);
    }
    fmi2Status st = result(INST, model_do_step(INST->model, t, h), "fmi2DoStep");
    if (st <= fmi2Warning) INST->time = t + h;
    if (st == fmi2Discard) { INST->time = t + h; INST->terminated = fmi2True; }
    return st;
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    GUARD("fmi2CancelStep");
    return refuse(INST, "fmi2CancelStep", "not supported");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    (void)s; (void)value; GUARD("fmi2GetStatus");
    return fmi2Discard;
}
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    GUARD("fmi2GetRealStatus");
    if (s == fmi2LastSuccessfulTime) { *value = INST->time; return fmi2OK; }
    return fmi2Discard;
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    (void)s; (void)value; GUARD("fmi2GetIntegerStatus");
    return fmi2Discard;
}
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    (void)s; GUARD("fmi2GetBooleanStatus");
    if (s == fmi2Terminated) { *value = INST->terminated; return fmi2OK; }
    return fmi2Discard;
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    (void)s; (void)value; GUARD("fmi2GetStringStatus");
    return fmi2Discard;
}
