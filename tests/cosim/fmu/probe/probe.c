/* probe.c - a small test model for the fmu block (built by tests/fmu/conftest.py with the
 * generic wrappers of fmus/dc_motor/sources). Not a physical model:
 *
 *   der(x) = u - a x           y = k u + x                 (state x, feedthrough u -> y)
 *   z = x - threshold          at z crossing zero upwards: x := reset, events += 1
 *   time event at t_event:     step_out 0 -> 1
 *   n_out = n_in + events      flag_out = !flag_in         (Integer / Boolean, discrete)
 *   fail_at >= 0:              doStep / derivatives return fail_status once t >= fail_at
 *   init_fail = 1:             exitInitializationMode returns an error
 *   init_fail = 2:             ... unless the input u is set (non-zero) at initialization
 *   stop_at >= 0:              at t >= stop_at the model asks to end the simulation
 *                              (doStep: MODEL_DISCARD; event update: terminate)
 *   fail_status 11 / 12:       at fail_at, crash (SIGSEGV) / loop forever instead
 */
#include <signal.h>
#include <math.h>
#include <stdio.h>
#include "model.h"

enum { VR_K = 1, VR_A, VR_THRESHOLD, VR_RESET, VR_T_EVENT, VR_FAIL_AT, VR_U, VR_Y, VR_X,
       VR_DER_X, VR_STEP_OUT, VR_FAIL_STATUS, VR_N_IN, VR_N_OUT, VR_EVENTS, VR_FLAG_IN,
       VR_FLAG_OUT, VR_INIT_FAIL, VR_Z, VR_STOP_AT, VR_TIME = 100 };

const char MODEL_TOKEN[] = "{0b5e7a52-probe-4c1d-9e0a-000000000001}";
const size_t MODEL_NX = 1;
const size_t MODEL_NZ = 1;

struct Model {
    double time, k, a, threshold, reset, t_event, fail_at, u, x, step_out, stop_at;
    int fail_status, n_in, events, flag_in, init_fail, step_done;
    char message[256];
};

size_t model_size(void) { return sizeof(struct Model); }

void model_reset(Model *m) {
    m->time = 0; m->k = 2; m->a = 1; m->threshold = 1e30; m->reset = 0; m->t_event = -1;
    m->fail_at = -1; m->stop_at = -1; m->u = 0; m->x = 0; m->step_out = 0;
    m->fail_status = 3; m->n_in = 0; m->events = 0; m->flag_in = 0; m->init_fail = 0;
    m->step_done = 0; m->message[0] = '\0';
}

const char *model_message(const Model *m) { return m->message; }

static ModelStatus unknown(Model *m, unsigned vr) {
    snprintf(m->message, sizeof m->message, "unknown value reference %u", vr);
    return MODEL_ERROR;
}

ModelStatus model_get_real(Model *m, unsigned vr, double *v) {
    switch (vr) {
    case VR_K: *v = m->k; break;
    case VR_A: *v = m->a; break;
    case VR_THRESHOLD: *v = m->threshold; break;
    case VR_RESET: *v = m->reset; break;
    case VR_T_EVENT: *v = m->t_event; break;
    case VR_FAIL_AT: *v = m->fail_at; break;
    case VR_STOP_AT: *v = m->stop_at; break;
    case VR_U: *v = m->u; break;
    case VR_Y: *v = m->k * m->u + m->x; break;
    case VR_X: *v = m->x; break;
    case VR_DER_X: *v = m->u - m->a * m->x; break;
    case VR_STEP_OUT: *v = m->step_out; break;
    case VR_Z: *v = m->x - m->threshold; break;
    case VR_TIME: *v = m->time; break;
    default: return unknown(m, vr);
    }
    return MODEL_OK;
}

ModelStatus model_set_real(Model *m, unsigned vr, double v) {
    switch (vr) {
    case VR_K: m->k = v; break;
    case VR_A: m->a = v; break;
    case VR_THRESHOLD: m->threshold = v; break;
    case VR_RESET: m->reset = v; break;
    case VR_T_EVENT: m->t_event = v; break;
    case VR_FAIL_AT: m->fail_at = v; break;
    case VR_STOP_AT: m->stop_at = v; break;
    case VR_U: m->u = v; break;
    case VR_X: m->x = v; break;
    default: return unknown(m, vr);
    }
    return MODEL_OK;
}

ModelStatus model_get_int(Model *m, unsigned vr, int *v) {
    switch (vr) {
    case VR_FAIL_STATUS: *v = m->fail_status; break;
    case VR_N_IN: *v = m->n_in; break;
    case VR_N_OUT: *v = m->n_in + m->events; break;
    case VR_EVENTS: *v = m->events; break;
    case VR_FLAG_IN: *v = m->flag_in; break;
    case VR_FLAG_OUT: *v = !m->flag_in; break;
    case VR_INIT_FAIL: *v = m->init_fail; break;
    default: return unknown(m, vr);
    }
    return MODEL_OK;
}

ModelStatus model_set_int(Model *m, unsigned vr, int v) {
    switch (vr) {
    case VR_FAIL_STATUS: m->fail_status = v; break;
    case VR_N_IN: m->n_in = v; break;
    case VR_FLAG_IN: m->flag_in = v; break;
    case VR_INIT_FAIL: m->init_fail = v; break;
    default: return unknown(m, vr);
    }
    return MODEL_OK;
}

size_t model_array_size(unsigned vr) { (void)vr; return 1; }

ModelStatus model_initialize(Model *m, double t) {
    m->time = t;
    if (m->init_fail == 2 && m->u != 0.0) return MODEL_OK;
    if (m->init_fail == 2) {
        snprintf(m->message, sizeof m->message, "probe: u=0 at initialization is not a legal value");
        return MODEL_ERROR;
    }
    if (m->init_fail) {
        snprintf(m->message, sizeof m->message, "probe: initialization failure requested");
        return MODEL_ERROR;
    }
    return MODEL_OK;
}

void model_set_time(Model *m, double t) { m->time = t; }
void model_get_states(const Model *m, double x[]) { x[0] = m->x; }
void model_set_states(Model *m, const double x[]) { m->x = x[0]; }

static ModelStatus failing(Model *m, double t) {
    if (m->fail_at >= 0 && t >= m->fail_at) {
        snprintf(m->message, sizeof m->message, "probe: failure requested at t=%g", t);
        if (m->fail_status == 11) raise(SIGSEGV);
        if (m->fail_status == 12) { volatile int spin = 1; while (spin) { } }
        return (ModelStatus)m->fail_status;
    }
    return MODEL_OK;
}

ModelStatus model_derivatives(Model *m, double dx[]) {
    dx[0] = m->u - m->a * m->x;
    return failing(m, m->time);
}

ModelStatus model_event_indicators(Model *m, double z[]) { z[0] = m->x - m->threshold; return MODEL_OK; }

static void discrete_update(Model *m, int *states_changed) {
    if (m->t_event >= 0 && !m->step_done && m->time >= m->t_event - 1e-9) {
        m->step_out = 1; m->step_done = 1;
    }
    if (m->x >= m->threshold) { m->x = m->reset; m->events += 1; *states_changed = 1; }
}

ModelStatus model_event_update(Model *m, int *states_changed, int *terminate, double *next_time) {
    *states_changed = 0; *terminate = 0;
    discrete_update(m, states_changed);
    *next_time = (m->t_event >= 0 && !m->step_done) ? m->t_event : -1.0;
    if (m->stop_at >= 0) {
        if (m->time >= m->stop_at - 1e-9) {
            *terminate = 1;
            snprintf(m->message, sizeof m->message, "probe: stop requested at t=%g", m->time);
        } else if (*next_time < 0 || m->stop_at < *next_time) {
            *next_time = m->stop_at;
        }
    }
    return MODEL_OK;
}

ModelStatus model_do_step(Model *m, double t, double h) {
    ModelStatus st = failing(m, t);
    if (st >= MODEL_ERROR) return st;
    double phi = (m->a != 0.0) ? expm1(-m->a * h) / -m->a : h;
    m->x += (m->u - m->a * m->x) * phi;
    m->time = t + h;
    int changed = 0;
    discrete_update(m, &changed);
    if (m->stop_at >= 0 && m->time >= m->stop_at - 1e-9) {
        snprintf(m->message, sizeof m->message, "probe: stop requested at t=%g", m->time);
        return MODEL_DISCARD;
    }
    return MODEL_OK;
}
