/* gear.c - a stateless test model with an enumeration input and small integer inputs
 * (built by tests/cosim/fmu/conftest.py with the generic wrappers of fmus/common):
 *
 *   inputs  gear (Enumeration Gear: low = 1, high = 3; 0 and 2 are not legal),
 *           i8 (Int8 in FMI 3.0, Integer in 2.0; min -100, max 100), u8 (UInt8 / Integer),
 *           w (Float64, min 0, max 10)
 *   param   k (min 0, max 5)
 *   outputs y = k w + 100 gear + i8 + u8, gear0 = gear when initialization ended
 *   exitInitializationMode refuses a gear that is not 1 or 3.
 */
#include <stdio.h>
#include "model.h"

enum { VR_GEAR = 1, VR_I8, VR_U8, VR_X, VR_K, VR_Y, VR_GEAR0, VR_TIME = 100 };

const char MODEL_TOKEN[] = "{7d2f4a90-gear-4b1c-a3e5-000000000001}";
const size_t MODEL_NX = 0;
const size_t MODEL_NZ = 0;

struct Model {
    double time, x, k;
    int gear, i8, u8, gear0;
    char message[256];
};

size_t model_size(void) { return sizeof(struct Model); }

void model_reset(Model *m) {
    m->time = 0; m->x = 0; m->k = 1; m->gear = 1; m->i8 = 0; m->u8 = 0; m->gear0 = 0;
    m->message[0] = '\0';
}

const char *model_message(const Model *m) { return m->message; }

static ModelStatus unknown(Model *m, unsigned vr) {
    snprintf(m->message, sizeof m->message, "unknown value reference %u", vr);
    return MODEL_ERROR;
}

/* the variables get and set reach by value reference (y and time are computed) */
static double *real_slot(Model *m, unsigned vr) {
    return vr == VR_X ? &m->x : vr == VR_K ? &m->k : NULL;
}

static int *int_slot(Model *m, unsigned vr) {
    return vr == VR_GEAR ? &m->gear : vr == VR_I8 ? &m->i8 : vr == VR_U8 ? &m->u8 :
           vr == VR_GEAR0 ? &m->gear0 : NULL;
}

ModelStatus model_get_real(Model *m, unsigned vr, double *v) {
    double *p = real_slot(m, vr);
    if (vr == VR_Y) *v = m->k * m->x + 100.0 * m->gear + m->i8 + m->u8;
    else if (vr == VR_TIME) *v = m->time;
    else if (p) *v = *p;
    else return unknown(m, vr);
    return MODEL_OK;
}

ModelStatus model_set_real(Model *m, unsigned vr, double v) {
    double *p = real_slot(m, vr);
    if (!p) return unknown(m, vr);
    *p = v;
    return MODEL_OK;
}

ModelStatus model_get_int(Model *m, unsigned vr, int *v) {
    int *p = int_slot(m, vr);
    if (!p) return unknown(m, vr);
    *v = *p;
    return MODEL_OK;
}

ModelStatus model_set_int(Model *m, unsigned vr, int v) {
    int *p = int_slot(m, vr);
    if (!p || vr == VR_GEAR0) return unknown(m, vr);
    *p = v;
    return MODEL_OK;
}

size_t model_array_size(unsigned vr) { (void)vr; return 1; }

ModelStatus model_initialize(Model *m, double t) {
    m->time = t;
    if (m->gear != 1 && m->gear != 3) {
        snprintf(m->message, sizeof m->message,
                 "gear=%d at initialization is not a legal value (1 = low, 3 = high)", m->gear);
        return MODEL_ERROR;
    }
    m->gear0 = m->gear;
    return MODEL_OK;
}

void model_set_time(Model *m, double t) { m->time = t; }
void model_get_states(const Model *m, double x[]) { (void)m; (void)x; }
void model_set_states(Model *m, const double x[]) { (void)m; (void)x; }
ModelStatus model_derivatives(Model *m, double dx[]) { (void)m; (void)dx; return MODEL_OK; }
ModelStatus model_event_indicators(Model *m, double z[]) { (void)m; (void)z; return MODEL_OK; }

ModelStatus model_event_update(Model *m, int *states_changed, int *terminate, double *next_time) {
    (void)m;
    *states_changed = 0; *terminate = 0; *next_time = -1.0;
    return MODEL_OK;
}

ModelStatus model_do_step(Model *m, double t, double h) { m->time = t + h; return MODEL_OK; }
