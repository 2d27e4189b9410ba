/* fmi3_wrapper.c - the FMI 3.0 API (Co-Simulation and Model Exchange) over model.h.
 * Arrays: the variable at value reference vr spans the model scalars vr .. vr+n-1. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <stdlib.h>
#include "fmi3Functions.h"
#include "model.h"

typedef enum { PH_INSTANTIATED, PH_INIT, PH_EVENT, PH_CONTINUOUS, PH_STEP,
               PH_TERMINATED, PH_FATAL } Phase;

typedef struct {
    Model *model;
    int model_exchange;
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback logger;
    fmi3Boolean logging_on;
    Phase phase;
    double start_time;
    double time;
} Instance;

#define INST ((Instance *)instance)
#define GUARD() do { if (!instance) return fmi3Error; \
    if (INST->phase == PH_FATAL) return fmi3Fatal; } while (0)

static void log_msg(Instance *in, fmi3Status status, const char *category, const char *text) {
    if (in->logger && (status != fmi3OK || in->logging_on))
        in->logger(in->env, status, category, text);
}

static fmi3Status result(Instance *in, ModelStatus st, const char *call) {
    if (st >= MODEL_WARNING) {
        char text[400];
        snprintf(text, sizeof text, "%s: %s", call, model_message(in->model));
        log_msg(in, (fmi3Status)st, st >= MODEL_ERROR ? "logStatusError" : "logStatusWarning", text);
        if (st == MODEL_FATAL) in->phase = PH_FATAL;
    }
    return (fmi3Status)st;
}

static fmi3Status refuse(Instance *in, const char *call, const char *why) {
    char text[400];
    snprintf(text, sizeof text, "%s: %s", call, why);
    log_msg(in, fmi3Error, "logStatusError", text);
    return fmi3Error;
}

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t n,
                               const fmi3String categories[]) {
    (void)n; (void)categories;
    GUARD();
    INST->logging_on = loggingOn;
    return fmi3OK;
}

static Instance *instantiate(fmi3String name, fmi3String token, int me, fmi3Boolean loggingOn,
                             fmi3InstanceEnvironment env, fmi3LogMessageCallback logger) {
    (void)name;
    if (!token || strcmp(token, MODEL_TOKEN) != 0) {
        if (logger) {
            char text[200];
            snprintf(text, sizeof text, "fmi3Instantiate: wrong instantiationToken %s, expected %s",
                     token ? token : "(null)", MODEL_TOKEN);
            logger(env, fmi3Error, "logStatusError", text);
        }
        return NULL;
    }
    Instance *in = (Instance *)calloc(1, sizeof(Instance));
    if (!in) return NULL;
    in->model = (Model *)calloc(1, model_size());
    if (!in->model) { free(in); return NULL; }
    in->model_exchange = me;
    in->env = env;
    in->logger = logger;
    in->logging_on = loggingOn;
    in->phase = PH_INSTANTIATED;
    model_reset(in->model);
    return in;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible,
                                          fmi3Boolean loggingOn, fmi3InstanceEnvironment env,
                                          fmi3LogMessageCallback logMessage) {
    (void)resourcePath; (void)visible;
    return instantiate(instanceName, instantiationToken, 1, loggingOn, env, logMessage);
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible,
                                         fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
                                         fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment env,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate) {
    (void)resourcePath; (void)visible; (void)earlyReturnAllowed;
    (void)requiredIntermediateVariables; (void)nRequiredIntermediateVariables; (void)intermediateUpdate;
    if (eventModeUsed) {
        if (logMessage) logMessage(env, fmi3Error, "logStatusError",
                                   "fmi3InstantiateCoSimulation: event mode is not supported");
        return NULL;
    }
    return instantiate(instanceName, instantiationToken, 0, loggingOn, env, logMessage);
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible,
                                               fmi3Boolean loggingOn, fmi3InstanceEnvironment env,
                                               fmi3LogMessageCallback logMessage,
                                               fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption) {
    (void)instanceName; (void)instantiationToken; (void)resourcePath; (void)visible; (void)loggingOn;
    (void)clockUpdate; (void)lockPreemption; (void)unlockPreemption;
    if (logMessage) logMessage(env, fmi3Error, "logStatusError", "scheduled execution is not supported");
    return NULL;
}

void fmi3FreeInstance(fmi3Instance instance) {
    if (!instance) return;
    free(INST->model);
    free(instance);
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined,
                                       fmi3Float64 tolerance, fmi3Float64 startTime,
                                       fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    (void)toleranceDefined; (void)tolerance; (void)stopTimeDefined; (void)stopTime;
    GUARD();
    INST->start_time = startTime;
    INST->phase = PH_INIT;
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
    GUARD();
    fmi3Status st = result(INST, model_initialize(INST->model, INST->start_time),
                           "fmi3ExitInitializationMode");
    if (st >= fmi3Error) return st;
    INST->time = INST->start_time;
    INST->phase = INST->model_exchange ? PH_EVENT : PH_STEP;
    return st;
}

fmi3Status fmi3EnterEventMode(fmi3Instance instance) { GUARD(); INST->phase = PH_EVENT; return fmi3OK; }
fmi3Status fmi3Terminate(fmi3Instance instance) { GUARD(); INST->phase = PH_TERMINATED; return fmi3OK; }
fmi3Status fmi3Reset(fmi3Instance instance) {
    GUARD();
    model_reset(INST->model);
    INST->phase = PH_INSTANTIATED;
    return fmi3OK;
}

/* ---- values ------------------------------------------------------------------------ */
fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          fmi3Float64 values[], size_t nValues) {
    GUARD();
    size_t j = 0;
    for (size_t k = 0; k < nvr; k++) {
        size_t n = model_array_size(vr[k]);
        for (size_t e = 0; e < n; e++, j++) {
            if (j >= nValues) return refuse(INST, "fmi3GetFloat64", "nValues too small");
            ModelStatus st = model_get_real(INST->model, vr[k] + (unsigned)e, &values[j]);
            if (st >= MODEL_ERROR) return result(INST, st, "fmi3GetFloat64");
        }
    }
    return j == nValues ? fmi3OK : refuse(INST, "fmi3GetFloat64", "nValues does not match");
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          const fmi3Float64 values[], size_t nValues) {
    GUARD();
    size_t j = 0;
    for (size_t k = 0; k < nvr; k++) {
        size_t n = model_array_size(vr[k]);
        for (size_t e = 0; e < n; e++, j++) {
            if (j >= nValues) return refuse(INST, "fmi3SetFloat64", "nValues too small");
            ModelStatus st = model_set_real(INST->model, vr[k] + (unsigned)e, values[j]);
            if (st >= MODEL_ERROR) return result(INST, st, "fmi3SetFloat64");
        }
    }
    return j == nValues ? fmi3OK : refuse(INST, "fmi3SetFloat64", "nValues does not match");
}

fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        fmi3Int32 values[], size_t nValues) {
    GUARD();
    if (nValues != nvr) return refuse(INST, "fmi3GetInt32", "nValues does not match");
    for (size_t k = 0; k < nvr; k++) {
        int v = 0;
        ModelStatus st = model_get_int(INST->model, vr[k], &v);
        if (st >= MODEL_ERROR) return result(INST, st, "fmi3GetInt32");
        values[k] = v;
    }
    return fmi3OK;
}

fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        const fmi3Int32 values[], size_t nValues) {
    GUARD();
    if (nValues != nvr) return refuse(INST, "fmi3SetInt32", "nValues does not match");
    for (size_t k = 0; k < nvr; k++) {
        ModelStatus st = model_set_int(INST->model, vr[k], values[k]);
        if (st >= MODEL_ERROR) return result(INST, st, "fmi3SetInt32");
    }
    return fmi3OK;
}

fmi3Status fmi3GetBoolean(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          fmi3Boolean values[], size_t nValues) {
    GUARD();
    if (nValues != nvr) return refuse(INST, "fmi3GetBoolean", "nValues does not match");
    for (size_t k = 0; k < nvr; k++) {
        int v = 0;
        ModelStatus st = model_get_int(INST->model, vr[k], &v);
        if (st >= MODEL_ERROR) return result(INST, st, "fmi3GetBoolean");
        values[k] = v != 0;
    }
    return fmi3OK;
}

fmi3Status fmi3SetBoolean(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          const fmi3Boolean values[], size_t nValues) {
    GUARD();
    if (nValues != nvr) return refuse(INST, "fmi3SetBoolean", "nValues does not match");
    for (size_t k = 0; k < nvr; k++) {
        ModelStatus st = model_set_int(INST->model, vr[k], values[k] ? 1 : 0);
        if (st >= MODEL_ERROR) return result(INST, st, "fmi3SetBoolean");
    }
    return fmi3OK;
}

/* small and 64-bit integers (Int8, UInt8, Int64 = FMI 3.0 Enumeration) through the model's int */
#define INT_VARIABLES(TYPE)                                                               \
    fmi3Status fmi3Get##TYPE(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, \
                             fmi3##TYPE values[], size_t nValues) {                       \
        GUARD();                                                                          \
        if (nValues != nvr) return refuse(INST, "fmi3Get" #TYPE, "nValues does not match"); \
        for (size_t k = 0; k < nvr; k++) {                                                \
            int v = 0;                                                                    \
            ModelStatus st = model_get_int(INST->model, vr[k], &v);                       \
            if (st >= MODEL_ERROR) return result(INST, st, "fmi3Get" #TYPE);              \
            values[k] = (fmi3##TYPE)v;                                                    \
        }                                                                                 \
        return fmi3OK;                                                                    \
    }                                                                                     \
    fmi3Status fmi3Set##TYPE(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, \
                             const fmi3##TYPE values[], size_t nValues) {                 \
        GUARD();                                                                          \
        if (nValues != nvr) return refuse(INST, "fmi3Set" #TYPE, "nValues does not match"); \
        for (size_t k = 0; k < nvr; k++) {                                                \
            ModelStatus st = model_set_int(INST->model, vr[k], (int)values[k]);           \
            if (st >= MODEL_ERROR) return result(INST, st, "fmi3Set" #TYPE);              \
        }                                                                                 \
        return fmi3OK;                                                                    \
    }
INT_VARIABLES(Int8)
INT_VARIABLES(UInt8)
INT_VARIABLES(Int64)

/* types the model does not use: only empty requests succeed */
#define NO_VARIABLES(NAME, TYPE, CONST)                                                  \
    fmi3Status NAME(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,    \
                    CONST TYPE values[], size_t nValues) {                                \
        (void)vr; (void)values; (void)nValues; GUARD();                                   \
        return nvr ? refuse(INST, #NAME, "the model has no variables of this type") : fmi3OK; \
    }
NO_VARIABLES(fmi3GetFloat32, fmi3Float32, )
NO_VARIABLES(fmi3GetInt16, fmi3Int16, )
NO_VARIABLES(fmi3GetUInt16, fmi3UInt16, )
NO_VARIABLES(fmi3GetUInt32, fmi3UInt32, )
NO_VARIABLES(fmi3GetUInt64, fmi3UInt64, )
NO_VARIABLES(fmi3GetString, fmi3String, )
NO_VARIABLES(fmi3SetFloat32, fmi3Float32, const)
NO_VARIABLES(fmi3SetInt16, fmi3Int16, const)
NO_VARIABLES(fmi3SetUInt16, fmi3UInt16, const)
NO_VARIABLES(fmi3SetUInt32, fmi3UInt32, const)
NO_VARIABLES(fmi3SetUInt64, fmi3UInt64, const)
NO_VARIABLES(fmi3SetString, fmi3String, const)

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                         size_t sizes[], fmi3Binary values[], size_t nValues) {
    (void)vr; (void)sizes; (void)values; (void)nValues; GUARD();
    return nvr ? refuse(INST, "fmi3GetBinary", "the model has no Binary variables") : fmi3OK;
}
fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                         const size_t sizes[], const fmi3Binary values[], size_t nValues) {
    (void)vr; (void)sizes; (void)values; (void)nValues; GUARD();
    return nvr ? refuse(INST, "fmi3SetBinary", "the model has no Binary variables") : fmi3OK;
}
fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3Clock values[]) {
    (void)vr; (void)values; GUARD();
    return nvr ? refuse(INST, "fmi3GetClock", "the model has no clocks") : fmi3OK;
}
fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const fmi3Clock values[]) {
    (void)vr; (void)values; GUARD();
    return nvr ? refuse(INST, "fmi3SetClock", "the model has no clocks") : fmi3OK;
}

/* ---- not supported (declared so in the model description) ------------------------ */
fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance, fmi3ValueReference vr, size_t *n) {
    (void)vr; (void)n; GUARD(); return refuse(INST, "fmi3GetNumberOfVariableDependencies", "not supported");
}
fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference d, size_t a[],
                                       fmi3ValueReference b[], size_t e[], fmi3DependencyKind k[], size_t n) {
    (void)d; (void)a; (void)b; (void)e; (void)k; (void)n; GUARD();
    return refuse(INST, "fmi3GetVariableDependencies", "not supported");
}
/* ---- FMU state: the instance's phase and time and the Model's bytes (plain data) ---- */
typedef struct { unsigned magic; size_t model_bytes; Phase phase; double time; } Saved;
#define SAVED_MAGIC 0x434b5033u   /* "CKP3" */
#define SAVED_SIZE (sizeof(Saved) + model_size())

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *s) {
    GUARD();
    if (!s) return refuse(INST, "fmi3GetFMUState", "null state pointer");
    Saved *v = (Saved *)(*s ? *s : malloc(SAVED_SIZE));
    if (!v) return refuse(INST, "fmi3GetFMUState", "out of memory");
    v->magic = SAVED_MAGIC; v->model_bytes = model_size(); v->phase = INST->phase;
    v->time = INST->time;
    memcpy(v + 1, INST->model, model_size());
    *s = v;
    return fmi3OK;
}
fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState s) {
    GUARD();
    const Saved *v = (const Saved *)s;
    if (!v || v->magic != SAVED_MAGIC || v->model_bytes != model_size())
        return refuse(INST, "fmi3SetFMUState", "not a state of this model");
    INST->phase = v->phase; INST->time = v->time;
    memcpy(INST->model, v + 1, model_size());
    return fmi3OK;
}
fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *s) {
    GUARD();
    if (s && *s) { free(*s); *s = NULL; }
    return fmi3OK;
}
fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState s, size_t *n) {
    (void)s; GUARD();
    *n = SAVED_SIZE;
    return fmi3OK;
}
fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState s, fmi3Byte b[], size_t n) {
    GUARD();
    if (!s || n < SAVED_SIZE) return refuse(INST, "fmi3SerializeFMUState", "buffer too small");
    memcpy(b, s, SAVED_SIZE);
    return fmi3OK;
}
fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte b[], size_t n, fmi3FMUState *s) {
    GUARD();
    Saved head;
    if (n != SAVED_SIZE) return refuse(INST, "fmi3DeserializeFMUState", "wrong size");
    memcpy(&head, b, sizeof head);
    if (head.magic != SAVED_MAGIC || head.model_bytes != model_size())
        return refuse(INST, "fmi3DeserializeFMUState", "not a state of this model");
    void *v = malloc(SAVED_SIZE);
    if (!v) return refuse(INST, "fmi3DeserializeFMUState", "out of memory");
    memcpy(v, b, SAVED_SIZE);
    *s = v;
    return fmi3OK;
}
fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference u[], size_t nu,
                                        const fmi3ValueReference k[], size_t nk, const fmi3Float64 s[],
                                        size_t ns, fmi3Float64 r[], size_t nr) {
    (void)u; (void)nu; (void)k; (void)nk; (void)s; (void)ns; (void)r; (void)nr; GUARD();
    return refuse(INST, "fmi3GetDirectionalDerivative", "not supported");
}
fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference u[], size_t nu,
                                    const fmi3ValueReference k[], size_t nk, const fmi3Float64 s[],
                                    size_t ns, fmi3Float64 r[], size_t nr) {
    (void)u; (void)nu; (void)k; (void)nk; (void)s; (void)ns; (void)r; (void)nr; GUARD();
    return refuse(INST, "fmi3GetAdjointDerivative", "not supported");
}
fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance) {
    GUARD(); return refuse(INST, "fmi3EnterConfigurationMode", "not supported");
}
fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance) {
    GUARD(); return refuse(INST, "fmi3ExitConfigurationMode", "not supported");
}
fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
                                  fmi3Float64 i[], fmi3IntervalQualifier q[]) {
    (void)vr; (void)n; (void)i; (void)q; GUARD(); return refuse(INST, "fmi3GetIntervalDecimal", "no clocks");
}
fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
                                   fmi3UInt64 c[], fmi3UInt64 r[], fmi3IntervalQualifier q[]) {
    (void)vr; (void)n; (void)c; (void)r; (void)q; GUARD(); return refuse(INST, "fmi3GetIntervalFraction", "no clocks");
}
fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t n, fmi3Float64 s[]) {
    (void)vr; (void)n; (void)s; GUARD(); return refuse(INST, "fmi3GetShiftDecimal", "no clocks");
}
fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
                                fmi3UInt64 c[], fmi3UInt64 r[]) {
    (void)vr; (void)n; (void)c; (void)r; GUARD(); return refuse(INST, "fmi3GetShiftFraction", "no clocks");
}
fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t n, const fmi3Float64 i[]) {
    (void)vr; (void)n; (void)i; GUARD(); return refuse(INST, "fmi3SetIntervalDecimal", "no clocks");
}
fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
                                   const fmi3UInt64 c[], const fmi3UInt64 r[]) {
    (void)vr; (void)n; (void)c; (void)r; GUARD(); return refuse(INST, "fmi3SetIntervalFraction", "no clocks");
}
fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t n, const fmi3Float64 s[]) {
    (void)vr; (void)n; (void)s; GUARD(); return refuse(INST, "fmi3SetShiftDecimal", "no clocks");
}
fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
                                const fmi3UInt64 c[], const fmi3UInt64 r[]) {
    (void)vr; (void)n; (void)c; (void)r; GUARD(); return refuse(INST, "fmi3SetShiftFraction", "no clocks");
}
fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference c, fmi3Float64 t) {
    (void)c; (void)t; GUARD(); return refuse(INST, "fmi3ActivateModelPartition", "not supported");
}
fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
                                    const fmi3Int32 o[], fmi3Float64 v[], size_t nv) {
    (void)vr; (void)n; (void)o; (void)v; (void)nv; GUARD();
    return refuse(INST, "fmi3GetOutputDerivatives", "not supported (maxOutputDerivativeOrder=0)");
}

/* ---- events (ME) ------------------------------------------------------------------- */
fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance) { GUARD(); return fmi3OK; }

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation,
                                    fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged,
                                    fmi3Boolean *nextEventTimeDefined, fmi3Float64 *nextEventTime) {
    GUARD();
    int changed = 0, term = 0;
    double next = -1.0;
    fmi3Status st = result(INST, model_event_update(INST->model, &changed, &term, &next),
                           "fmi3UpdateDiscreteStates");
    *discreteStatesNeedUpdate = false;
    *terminateSimulation = term != 0;
    *nominalsOfContinuousStatesChanged = false;
    *valuesOfContinuousStatesChanged = changed != 0;
    *nextEventTimeDefined = next >= 0.0;
    *nextEventTime = next >= 0.0 ? next : 0.0;
    return st;
}

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance) {
    GUARD(); INST->phase = PH_CONTINUOUS; return fmi3OK;
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation) {
    (void)noSetFMUStatePriorToCurrentPoint;
    GUARD();
    *enterEventMode = false;
    *terminateSimulation = false;
    return fmi3OK;
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time) {
    GUARD(); INST->time = time; model_set_time(INST->model, time); return fmi3OK;
}

fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 x[], size_t nx) {
    GUARD();
    if (nx != MODEL_NX) return refuse(INST, "fmi3SetContinuousStates", "wrong number of states");
    model_set_states(INST->model, x);
    return fmi3OK;
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 dx[], size_t nx) {
    GUARD();
    if (nx != MODEL_NX) return refuse(INST, "fmi3GetContinuousStateDerivatives", "wrong number of states");
    return result(INST, model_derivatives(INST->model, dx), "fmi3GetContinuousStateDerivatives");
}

fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 z[], size_t nz) {
    GUARD();
    if (nz != MODEL_NZ) return refuse(INST, "fmi3GetEventIndicators", "wrong number of event indicators");
    return result(INST, model_event_indicators(INST->model, z), "fmi3GetEventIndicators");
}

fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 x[], size_t nx) {
    GUARD();
    if (nx != MODEL_NX) return refuse(INST, "fmi3GetContinuousStates", "wrong number of states");
    model_get_states(INST->model, x);
    return fmi3OK;
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[], size_t nx) {
    GUARD();
    for (size_t k = 0; k < nx; k++) nominals[k] = 1.0;
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *n) { GUARD(); *n = MODEL_NZ; return fmi3OK; }
fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *n) { GUARD(); *n = MODEL_NX; return fmi3OK; }

/* ---- Co-Simulation ----------------------------------------------------------------- */
fmi3Status fmi3EnterStepMode(fmi3Instance instance) { GUARD(); INST->phase = PH_STEP; return fmi3OK; }

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 t, fmi3Float64 h,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint, fmi3Boolean *eventHandlingNeeded,
                      fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn,
                      fmi3Float64 *lastSuccessfulTime) {
    (void)noSetFMUStatePriorToCurrentPoint;
    GUARD();
    *eventHandlingNeeded = false;
    *terminateSimulation = false;
    *earlyReturn = false;
    *lastSuccessfulTime = INST->time;
    if (INST->phase != PH_STEP) return refuse(INST, "fmi3DoStep", "not in step mode");
    if (fabs(t - INST->time) > 1e-9 * fmax(1.0, fabs(t))) {
        char why[160];
        snprintf(why, sizeof why, "currentCommunicationPoint %.17g differs from the FMU time %.17g",
                 t, INST->time);
        return refuse(INST, "fmi3DoStep", why);
    }
    ModelStatus ms = model_do_step(INST->model, t, h);
    if (ms == MODEL_DISCARD) {            /* the model asks to end the simulation */
        *terminateSimulation = true;
        ms = MODEL_OK;
    }
    fmi3Status st = result(INST, ms, "fmi3DoStep");
    if (st <= fmi3Warning) INST->time = t + h;
    *lastSuccessfulTime = INST->time;
    return st;
}
