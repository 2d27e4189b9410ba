/* model.h - the interface between a model and the generic FMI wrappers.
 *
 * A model (dc_motor.c) implements these functions on its own `struct Model`;
 * fmi2_wrapper.c and fmi3_wrapper.c turn them into the FMI 2.0 / 3.0 API
 * (Co-Simulation and Model Exchange from one binary).
 *
 * Value references are scalar: an FMI 3.0 array variable with value reference vr
 * and n elements maps onto the scalars vr, vr+1, ..., vr+n-1 (model_array_size).
 */
#ifndef MODEL_H
#define MODEL_H

#include <stddef.h>

typedef enum { MODEL_OK = 0, MODEL_WARNING = 1, MODEL_DISCARD = 2,
               MODEL_ERROR = 3, MODEL_FATAL = 4 } ModelStatus;

/* struct Model is plain data (no pointers): the wrappers save the FMU state as its bytes
   (fmi2GetFMUstate / fmi3GetFMUState; declared in a model description that says so) */
typedef struct Model Model;

extern const char MODEL_TOKEN[];       /* FMI 2.0 guid / FMI 3.0 instantiationToken */
extern const size_t MODEL_NX;          /* number of continuous states */
extern const size_t MODEL_NZ;          /* number of event indicators */

size_t model_size(void);               /* bytes of one struct Model */
void model_reset(Model *m);            /* set all start values */
const char *model_message(const Model *m);   /* text of the last problem */

ModelStatus model_get_real(Model *m, unsigned vr, double *value);
ModelStatus model_set_real(Model *m, unsigned vr, double value);
ModelStatus model_get_int(Model *m, unsigned vr, int *value);
ModelStatus model_set_int(Model *m, unsigned vr, int value);
size_t model_array_size(unsigned vr);  /* FMI 3.0: scalars of the variable at vr (1 = scalar) */

/* after the parameters are set (exit initialization mode): check them, compute initial values */
ModelStatus model_initialize(Model *m, double start_time);

void model_set_time(Model *m, double t);
void model_get_states(const Model *m, double x[]);
void model_set_states(Model *m, const double x[]);
ModelStatus model_derivatives(Model *m, double dx[]);
ModelStatus model_event_indicators(Model *m, double z[]);
/* event mode: update discrete states; report whether the continuous states changed,
   whether to terminate, and the next time event (next_time < 0: none) */
ModelStatus model_event_update(Model *m, int *states_changed, int *terminate, double *next_time);
/* co-simulation: advance from t to t + h with the inputs held; MODEL_DISCARD after a
   completed step = the model asks to end the simulation (FMI 2.0: fmi2Discard and
   fmi2Terminated; FMI 3.0: terminateSimulation) */
ModelStatus model_do_step(Model *m, double t, double h);

#endif
