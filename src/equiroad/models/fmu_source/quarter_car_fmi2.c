/* A linear quarter car as an FMI 2.0 co-simulation FMU, for equiroad's tests and
 * benchmarks: inputs h, hd (excitation and its rate), outputs accel_unsprung,
 * z_unsprung, v_unsprung; parameters the six Table 1 values. Each doStep integrates
 * with RK4 in sub-steps of at most 1e-5 s, inputs held. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "fmi2Functions.h"

enum { VR_H = 0, VR_HD = 1, VR_ACC = 2, VR_Z = 3, VR_V = 4,
       VR_M = 10, VR_BIGM = 11, VR_KM = 12, VR_CM = 13, VR_KS = 14, VR_CS = 15 };

typedef struct {
    double x[4];            /* z_M, z_M', z_m, z_m' */
    double h, hd;
    double m, big_m, km, cm, ks, cs;
    double time;
} Model;

static void rhs(const Model *s, const double *x, double *dx) {
    double fs = s->ks * (x[0] - x[2]) + s->cs * (x[1] - x[3]);
    double ft = s->km * (s->h - x[2]) + s->cm * (s->hd - x[3]);
    dx[0] = x[1];
    dx[1] = -fs / s->big_m;
    dx[2] = x[3];
    dx[3] = (fs + ft) / s->m;
}

static double accel(const Model *s) {
    double dx[4];
    rhs(s, s->x, dx);
    return dx[3];
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }
fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean l, size_t n, const fmi2String cat[]) { return fmi2OK; }

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String loc,
                              const fmi2CallbackFunctions *cb, fmi2Boolean vis, fmi2Boolean log) {
    Model *s = (Model *)calloc(1, sizeof(Model));
    s->m = 50.0; s->big_m = 400.0; s->km = 138200.0; s->cm = 220.0; s->ks = 19300.0; s->cs = 2500.0;
    return s;
}
void fmi2FreeInstance(fmi2Component c) { free(c); }
fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol, fmi2Real t, fmi2Real t0, fmi2Boolean stop, fmi2Real tstop) {
    ((Model *)c)->time = t0; return fmi2OK;
}
fmi2Status fmi2EnterInitializationMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2Terminate(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2Reset(fmi2Component c) {
    Model *s = (Model *)c;
    memset(s->x, 0, sizeof s->x); s->h = s->hd = 0.0; s->time = 0.0; return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    Model *s = (Model *)c;
    for (size_t i = 0; i < n; ++i) {
        switch (vr[i]) {
        case VR_H: v[i] = s->h; break;
        case VR_HD: v[i] = s->hd; break;
        case VR_ACC: v[i] = accel(s); break;
        case VR_Z: v[i] = s->x[2]; break;
        case VR_V: v[i] = s->x[3]; break;
        case VR_M: v[i] = s->m; break;
        case VR_BIGM: v[i] = s->big_m; break;
        case VR_KM: v[i] = s->km; break;
        case VR_CM: v[i] = s->cm; break;
        case VR_KS: v[i] = s->ks; break;
        case VR_CS: v[i] = s->cs; break;
        default: return fmi2Error;
        }
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    Model *s = (Model *)c;
    for (size_t i = 0; i < n; ++i) {
        switch (vr[i]) {
        case VR_H: s->h = v[i]; break;
        case VR_HD: s->hd = v[i]; break;
        case VR_M: s->m = v[i]; break;
        case VR_BIGM: s->big_m = v[i]; break;
        case VR_KM: s->km = v[i]; break;
        case VR_CM: s->cm = v[i]; break;
        case VR_KS: s->ks = v[i]; break;
        case VR_CS: s->cs = v[i]; break;
        default: return fmi2Error;
        }
    }
    return fmi2OK;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noPrior) {
    Model *s = (Model *)c;
    int n = (int)ceil(h / 1e-5 - 1e-9);
    if (n < 1) n = 1;
    double dt = h / n, k1[4], k2[4], k3[4], k4[4], y[4];
    for (int step = 0; step < n; ++step) {
        rhs(s, s->x, k1);
        for (int i = 0; i < 4; ++i) y[i] = s->x[i] + 0.5 * dt * k1[i];
        rhs(s, y, k2);
        for (int i = 0; i < 4; ++i) y[i] = s->x[i] + 0.5 * dt * k2[i];
        rhs(s, y, k3);
        for (int i = 0; i < 4; ++i) y[i] = s->x[i] + dt * k3[i];
        rhs(s, y, k4);
        for (int i = 0; i < 4; ++i) s->x[i] += dt / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    }
    s->time = t + h;
    return fmi2OK;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) {
    Model *copy = (Model *)malloc(sizeof(Model));
    memcpy(copy, c, sizeof(Model));
    *state = copy;
    return fmi2OK;
}
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) { memcpy(c, state, sizeof(Model)); return fmi2OK; }
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) { free(*state); *state = NULL; return fmi2OK; }

/* the rest of the API, not used: */
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) { return fmi2Error; }
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) { return fmi2Error; }
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) { return fmi2Error; }
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) { return fmi2Error; }
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) { return fmi2Error; }
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) { return fmi2Error; }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) { return fmi2Error; }
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) { return fmi2Error; }
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) { return fmi2Error; }
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz, const fmi2Real dv[], fmi2Real d[]) { return fmi2Error; }
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[], const fmi2Real v[]) { return fmi2Error; }
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[], fmi2Real v[]) { return fmi2Error; }
fmi2Status fmi2CancelStep(fmi2Component c) { return fmi2Error; }
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *v) { return fmi2Error; }
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *v) { return fmi2Error; }
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *v) { return fmi2Error; }
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v) { return fmi2Error; }
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *v) { return fmi2Error; }
