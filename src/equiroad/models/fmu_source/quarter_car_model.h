/* The quarter car shared by equiroad's FMI 2 and FMI 3 test FMUs: state, inputs,
 * parameters, the equations of motion and an RK4 step with the inputs held. */
#ifndef EQUIROAD_QUARTER_CAR_MODEL_H
#define EQUIROAD_QUARTER_CAR_MODEL_H
#include <math.h>
#include <stdlib.h>
#include <string.h>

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

static void rk4(Model *s, double h) {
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
}

static Model *model_new(void) {
    Model *s = (Model *)calloc(1, sizeof(Model));
    s->m = 50.0; s->big_m = 400.0; s->km = 138200.0; s->cm = 220.0; s->ks = 19300.0; s->cs = 2500.0;
    return s;
}

static void model_reset(Model *s) {
    memset(s->x, 0, sizeof s->x); s->h = s->hd = 0.0; s->time = 0.0;
}

/* returns 0 when the value reference is unknown */
static int model_get(const Model *s, unsigned vr, double *v) {
    switch (vr) {
    case VR_H: *v = s->h; return 1;
    case VR_HD: *v = s->hd; return 1;
    case VR_ACC: *v = accel(s); return 1;
    case VR_Z: *v = s->x[2]; return 1;
    case VR_V: *v = s->x[3]; return 1;
    case VR_M: *v = s->m; return 1;
    case VR_BIGM: *v = s->big_m; return 1;
    case VR_KM: *v = s->km; return 1;
    case VR_CM: *v = s->cm; return 1;
    case VR_KS: *v = s->ks; return 1;
    case VR_CS: *v = s->cs; return 1;
    default: return 0;
    }
}

static int model_set(Model *s, unsigned vr, double v) {
    switch (vr) {
    case VR_H: s->h = v; return 1;
    case VR_HD: s->hd = v; return 1;
    case VR_M: s->m = v; return 1;
    case VR_BIGM: s->big_m = v; return 1;
    case VR_KM: s->km = v; return 1;
    case VR_CM: s->cm = v; return 1;
    case VR_KS: s->ks = v; return 1;
    case VR_CS: s->cs = v; return 1;
    default: return 0;
    }
}
#endif
