/* ball.c - a bouncing ball for the fmu block's model-exchange event tests (built by
 * tests/cosim/fmu/conftest.py with the generic wrappers of fmus/common):
 *
 *   der(h) = v, der(v) = -g         event indicator z = h
 *   at z crossing zero downwards:  h := 0, v := -e v, bounces += 1
 *   co-simulation: doStep integrates the same equations exactly (closed form per flight)
 */
#include <math.h>
#include <stdio.h>
#include "model.h"

enum { VR_H = 1, VR_V, VR_DER_H, VR_DER_V, VR_G, VR_E, VR_BOUNCES, VR_Z, VR_TIME = 100 };

const char MODEL_TOKEN[] = "{5b0c3d1e-ball-4a7e-8f21-000000000001}";
const size_t MODEL_NX = 2;
const size_t MODEL_NZ = 1;

struct Model {
    double time, h, v, g, e;
    int bounces;
    char message[256];
};

size_t model_size(void) { return sizeof(struct Model); }

void model_reset(Model *m) {
    m->time = 0; m->h = 1; m->v = 0; m->g = 9.81; m->e = 0.8; m->bounces = 0;
    m->message[0] = '\0';
}

const char *model_message(const Model *m) { return m->message; }

static ModelStatus unknown(Model *m, unsigned vr) {
    snprintf(m->message, sizeof m->message, "unknown value reference %u", vr);
    return MODEL_ERROR;
}

ModelStatus model_get_real(Model *m, unsigned vr, double *v) {
    switch (vr) {
    case VR_H: case VR_Z: *v = m->h; break;
    case VR_V: case VR_DER_H: *v = m->v; break;
    case VR_DER_V: *v = -m->g; break;
    case VR_G: *v = m->g; break;
    case VR_E: *v = m->e; break;
    case VR_TIME: *v = m->time; break;
    default: return unknown(m, vr);
    }
    return MODEL_OK;
}

ModelStatus model_set_real(Model *m, unsigned vr, double v) {
    switch (vr) {
    case VR_H: m->h = v; break;
    case VR_V: m->v = v; break;
    case VR_G: m->g = v; break;
    case VR_E: m->e = v; break;
    default: return unknown(m, vr);
    }
    return MODEL_OK;
}

ModelStatus model_get_int(Model *m, unsigned vr, int *v) {
    if (vr != VR_BOUNCES) return unknown(m, vr);
    *v = m->bounces;
    return MODEL_OK;
}

ModelStatus model_set_int(Model *m, unsigned vr, int v) { (void)v; return unknown(m, vr); }

size_t model_array_size(unsigned vr) { (void)vr; return 1; }

ModelStatus model_initialize(Model *m, double t) { m->time = t; return MODEL_OK; }

void model_set_time(Model *m, double t) { m->time = t; }
void model_get_states(const Model *m, double x[]) { x[0] = m->h; x[1] = m->v; }
void model_set_states(Model *m, const double x[]) { m->h = x[0]; m->v = x[1]; }

ModelStatus model_derivatives(Model *m, double dx[]) {
    dx[0] = m->v; dx[1] = -m->g;
    return MODEL_OK;
}

ModelStatus model_event_indicators(Model *m, double z[]) { z[0] = m->h; return MODEL_OK; }

static int bounce(Model *m) {
    if (m->h <= 0.0 && m->v < 0.0) {
        m->h = 0.0; m->v = -m->e * m->v; m->bounces += 1;
        return 1;
    }
    return 0;
}

ModelStatus model_event_update(Model *m, int *states_changed, int *terminate, double *next_time) {
    *terminate = 0; *next_time = -1.0;
    *states_changed = bounce(m);
    return MODEL_OK;
}

ModelStatus model_do_step(Model *m, double t, double h) {
    double left = h;
    for (int k = 0; k < 1000 && left > 0.0; ++k) {
        /* time to the ground: h + v s - g s^2 / 2 = 0, s > 0 */
        double disc = m->v * m->v + 2.0 * m->g * m->h;
        double s = (m->v + sqrt(disc > 0.0 ? disc : 0.0)) / m->g;
        if (s > left || s <= 0.0) {
            m->h += m->v * left - 0.5 * m->g * left * left; m->v -= m->g * left;
            left = 0.0;
        } else {
            m->v -= m->g * s; m->h = 0.0; left -= s;
            bounce(m);
        }
    }
    m->time = t + h;
    return MODEL_OK;
}
