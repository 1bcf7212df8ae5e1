/* FMI 2.0 co-simulation glue over the vbi-cosim kernel (vbi_model.h).
 * Every function checks the instance's state first (the allowed states of the
 * FMI 2.0 standard's state machine, as bit flags) and returns fmi2Error with a
 * log line for a call in a wrong state, without changing the state. */
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "vbi_model.h"

typedef struct {
    VbiInstance *inst;
    fmi2CallbackFunctions callbacks;
    char *name;
} Fmi2Component;

#define ANY (ST_INSTANTIATED | ST_INIT | ST_STEP | ST_TERMINATED | ST_ERROR)
#define GETTABLE (ST_INIT | ST_STEP | ST_TERMINATED | ST_ERROR)
#define SETTABLE (ST_INSTANTIATED | ST_INIT | ST_STEP)

static void logger2(void *env, int status, const char *category, const char *message) {
    Fmi2Component *c = (Fmi2Component *)env;
    char escaped[2048];
    size_t i, j = 0;
    if (!c->callbacks.logger) return;
    for (i = 0; message[i] && j + 2 < sizeof escaped; i++) {   /* the logger formats */
        if (message[i] == '%') escaped[j++] = '%';
        escaped[j++] = message[i];
    }
    escaped[j] = 0;
    c->callbacks.logger(c->callbacks.componentEnvironment, c->name, (fmi2Status)status, category,
                        escaped);
}

static int allowed(fmi2Component comp, const char *function, int states) {
    Fmi2Component *c = (Fmi2Component *)comp;
    if (!c) return 0;
    if (c->inst->state & states) return 1;
    vbi_log(c->inst, VBI_ERROR, "%s must not be called in the current state (%s)", function,
            c->inst->state == ST_INSTANTIATED ? "instantiated" :
            c->inst->state == ST_INIT ? "initialization mode" :
            c->inst->state == ST_STEP ? "step complete" :
            c->inst->state == ST_TERMINATED ? "terminated" : "error");
    return 0;
}

#define CHECK(function, states) \
    if (!allowed(c, function, states)) return fmi2Error; \
    VbiInstance *inst = ((Fmi2Component *)c)->inst; (void)inst

static fmi2Status fail(VbiInstance *inst, VbiStatus s) {
    if (s == VBI_REFUSED) return fmi2Error;       /* refused, the instance unchanged */
    if (s >= VBI_ERROR) inst->state = ST_ERROR;
    return (fmi2Status)s;
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn) {
    Fmi2Component *c;
    char *dir;
    (void)visible;
    if (!functions || !functions->logger) return NULL;
    if (!instanceName) instanceName = "";
    if (fmuType != fmi2CoSimulation) {
        functions->logger(functions->componentEnvironment, instanceName, fmi2Error,
                          "logStatusError", "this FMU supports co-simulation only");
        return NULL;
    }
    c = (Fmi2Component *)calloc(1, sizeof *c);
    if (!c) return NULL;
    c->callbacks = *functions;
    c->name = (char *)malloc(strlen(instanceName) + 1);
    strcpy(c->name, instanceName);
    dir = vbi_resource_dir(fmuResourceLocation);
    c->inst = vbi_instantiate(instanceName, dir, fmuGUID, logger2, c, loggingOn);
    free(dir);
    if (!c->inst) {
        functions->logger(functions->componentEnvironment, instanceName, fmi2Error,
                          "logStatusError", "instantiation failed (see the message before)");
        free(c->name);
        free(c);
        return NULL;
    }
    return c;
}

void fmi2FreeInstance(fmi2Component c) {
    Fmi2Component *comp = (Fmi2Component *)c;
    if (!comp) return;
    vbi_free(comp->inst);
    free(comp->name);
    free(comp);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    CHECK("fmi2SetDebugLogging", ANY);
    (void)nCategories; (void)categories;
    inst->logging_on = loggingOn;
    return fmi2OK;
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined,
                               fmi2Real stopTime) {
    CHECK("fmi2SetupExperiment", ST_INSTANTIATED);
    (void)toleranceDefined; (void)tolerance; (void)stopTimeDefined; (void)stopTime;
    vbi_setup(inst, startTime);
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    CHECK("fmi2EnterInitializationMode", ST_INSTANTIATED);
    inst->state = ST_INIT;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    VbiStatus s;
    CHECK("fmi2ExitInitializationMode", ST_INIT);
    s = vbi_exit_initialization(inst);
    if (s != VBI_OK) return fail(inst, s);
    inst->state = ST_STEP;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    CHECK("fmi2Terminate", ST_STEP);
    inst->state = ST_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    CHECK("fmi2Reset", ANY);
    vbi_reset(inst);
    return fmi2OK;
}

#define GET_SET(Type, ctype, setter_body, getter_body)                                     \
    fmi2Status fmi2Get##Type(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,   \
                             ctype value[]) {                                            \
        size_t i;                                                                        \
        CHECK("fmi2Get" #Type, GETTABLE);                                                \
        if (nvr > 0 && (!vr || !value)) return fmi2Error;                                \
        for (i = 0; i < nvr; i++) {                                                      \
            VbiStatus s = getter_body;                                                   \
            if (s != VBI_OK) return (fmi2Status)s;                                       \
        }                                                                                \
        return fmi2OK;                                                                   \
    }                                                                                    \
    fmi2Status fmi2Set##Type(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,   \
                             const ctype value[]) {                                      \
        size_t i;                                                                        \
        CHECK("fmi2Set" #Type, SETTABLE);                                                \
        if (nvr > 0 && (!vr || !value)) return fmi2Error;                                \
        for (i = 0; i < nvr; i++) {                                                      \
            VbiStatus s = setter_body;                                                   \
            if (s != VBI_OK) return (fmi2Status)s;                                       \
        }                                                                                \
        return fmi2OK;                                                                   \
    }

GET_SET(Real, fmi2Real, vbi_set_real(inst, vr[i], value[i]), vbi_get_real(inst, vr[i], &value[i]))
GET_SET(Integer, fmi2Integer, vbi_set_int(inst, vr[i], value[i], T_INT),
        vbi_get_int(inst, vr[i], &value[i], T_INT))
GET_SET(Boolean, fmi2Boolean, vbi_set_int(inst, vr[i], value[i], T_BOOL),
        vbi_get_int(inst, vr[i], &value[i], T_BOOL))
GET_SET(String, fmi2String, vbi_set_string(inst, vr[i], value[i]),
        vbi_get_string(inst, vr[i], &value[i]))

/* ---- FMU state */
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) {
    VbiSaved *s;
    CHECK("fmi2GetFMUstate", ANY);
    if (!state) return fmi2Error;
    s = vbi_get_state(inst, (VbiSaved *)*state);
    if (!s) { vbi_log(inst, VBI_ERROR, "fmi2GetFMUstate: not a state of this FMU"); return fmi2Error; }
    *state = s;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    CHECK("fmi2SetFMUstate", ANY);
    return (fmi2Status)vbi_set_state(inst, (const VbiSaved *)state);
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {
    CHECK("fmi2FreeFMUstate", ANY);
    if (!state) return fmi2Error;
    vbi_free_state((VbiSaved *)*state);
    *state = NULL;
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size) {
    CHECK("fmi2SerializedFMUstateSize", ANY);
    (void)state;
    if (!size) return fmi2Error;
    *size = vbi_serialized_size(inst);
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte data[],
                                 size_t size) {
    CHECK("fmi2SerializeFMUstate", ANY);
    return (fmi2Status)vbi_serialize(inst, (const VbiSaved *)state, data, size);
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte data[], size_t size,
                                   fmi2FMUstate *state) {
    VbiSaved *s;
    CHECK("fmi2DeSerializeFMUstate", ANY);
    if (!state) return fmi2Error;
    s = vbi_deserialize(inst, data, size);
    if (!s) return fmi2Error;
    if (*state) vbi_free_state((VbiSaved *)*state);
    *state = s;
    return fmi2OK;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown[],
                                        size_t nUnknown, const fmi2ValueReference vKnown[],
                                        size_t nKnown, const fmi2Real dvKnown[],
                                        fmi2Real dvUnknown[]) {
    CHECK("fmi2GetDirectionalDerivative", 0);
    (void)vUnknown; (void)nUnknown; (void)vKnown; (void)nKnown; (void)dvKnown; (void)dvUnknown;
    return fmi2Error;
}

/* ---- co-simulation */
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    (void)vr; (void)nvr; (void)order; (void)value;
    if (!c) return fmi2Error;
    vbi_log(((Fmi2Component *)c)->inst, VBI_ERROR,
            "fmi2SetRealInputDerivatives: canInterpolateInputs is false");
    return fmi2Error;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    (void)vr; (void)nvr; (void)order; (void)value;
    if (!c) return fmi2Error;
    vbi_log(((Fmi2Component *)c)->inst, VBI_ERROR,
            "fmi2GetRealOutputDerivatives: maxOutputDerivativeOrder is 0");
    return fmi2Error;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    VbiStatus s;
    CHECK("fmi2DoStep", ST_STEP);
    (void)noSetFMUStatePriorToCurrentPoint;
    s = vbi_do_step(inst, currentCommunicationPoint, communicationStepSize);
    return s == VBI_OK ? fmi2OK : fail(inst, s);
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    CHECK("fmi2CancelStep", 0);
    return fmi2Error;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    CHECK("fmi2GetStatus", 0);
    (void)s; (void)value;
    return fmi2Error;
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    CHECK("fmi2GetRealStatus", GETTABLE);
    if (s == fmi2LastSuccessfulTime && value) {
        *value = inst->dyn[0];
        return fmi2OK;
    }
    return fmi2Discard;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    CHECK("fmi2GetIntegerStatus", 0);
    (void)s; (void)value;
    return fmi2Error;
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    CHECK("fmi2GetBooleanStatus", GETTABLE);
    if (s == fmi2Terminated && value) {
        *value = fmi2False;
        return fmi2OK;
    }
    return fmi2Discard;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    CHECK("fmi2GetStringStatus", 0);
    (void)s; (void)value;
    return fmi2Error;
}

/* ---- model exchange: not supported (the functions exist for hosts that bind all) */
fmi2Status fmi2EnterEventMode(fmi2Component c) { CHECK("fmi2EnterEventMode", 0); return fmi2Error; }
fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *e) {
    (void)e; CHECK("fmi2NewDiscreteStates", 0); return fmi2Error; }
fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) {
    CHECK("fmi2EnterContinuousTimeMode", 0); return fmi2Error; }
fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean n, fmi2Boolean *e,
                                       fmi2Boolean *t) {
    (void)n; (void)e; (void)t; CHECK("fmi2CompletedIntegratorStep", 0); return fmi2Error; }
fmi2Status fmi2SetTime(fmi2Component c, fmi2Real t) { (void)t; CHECK("fmi2SetTime", 0); return fmi2Error; }
fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t n) {
    (void)x; (void)n; CHECK("fmi2SetContinuousStates", 0); return fmi2Error; }
fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real d[], size_t n) {
    (void)d; (void)n; CHECK("fmi2GetDerivatives", 0); return fmi2Error; }
fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real e[], size_t n) {
    (void)e; (void)n; CHECK("fmi2GetEventIndicators", 0); return fmi2Error; }
fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t n) {
    (void)x; (void)n; CHECK("fmi2GetContinuousStates", 0); return fmi2Error; }
fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x[], size_t n) {
    (void)x; (void)n; CHECK("fmi2GetNominalsOfContinuousStates", 0); return fmi2Error; }
