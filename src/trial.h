/* trial.h: one drop, from model to result. A trial is a pure function of
 * (model, campaign seed, trial index); an observer sees every step (series, render). */
#ifndef DR_TRIAL_H
#define DR_TRIAL_H
#include <stdint.h>

#include "dr_rc.h"
#include "result.h"
#include "sim.h"

typedef struct dr_observer {
  void *user;
  /* called once after initialisation (t = 0) and after every sim.dt */
  void (*on_step)(void *user, const dr_model *m, const dr_state *s);
  /* optional: called after every physics (sub-)step of length h, for contact histories */
  void (*on_substep)(void *user, const dr_model *m, const dr_state *s, double h);
} dr_observer;

/* runs the trial to its end; returns DR_OK, or DR_FAIL with err for set-up failures (the
 * physics world could not be created: bad input was refused by dr_spec_validate and
 * dr_model_build). Numerical trouble is not an error: it ends the run with result->status =
 * nan (DR_STATUS_*, data, not a dr_rc). */
dr_rc dr_trial_run(const dr_model *m, uint64_t seed, uint64_t index, dr_result *r,
                   const dr_observer *obs, char *err, size_t errlen);

/* what one thread keeps from trial to trial: the physics world, built by its first trial and
 * reset for each next one (dr_state_init_reuse; results bit-identical to a new world's). A
 * workspace is one thread's: never shared by trials that run at the same time. */
typedef struct dr_workspace {
  dr_phys *phys; /* NULL until the first trial */
} dr_workspace;
/* as dr_trial_run, in ws's world (ws NULL: a new world, as dr_trial_run) */
dr_rc dr_trial_run_ws(const dr_model *m, uint64_t seed, uint64_t index, dr_result *r, const dr_observer *obs,
                      dr_workspace *ws, char *err, size_t errlen);
/* frees what ws holds (ws itself is the caller's) */
void dr_workspace_free(dr_workspace *ws);
/* fill r from a finished state */
void dr_trial_collect(const dr_model *m, const dr_state *s, dr_result *r);

#endif
