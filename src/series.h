/* series.h: the telemetry time series of one trial (attitude, rates, stage), sampled at
 * telemetry.rate, as an observer; written as CSV or handed to the HDF5 log. */
#ifndef DR_SERIES_H
#define DR_SERIES_H
#include <stdio.h>

#include "trial.h"

#define DR_SERIES_NCHAN 14
extern const char *const dr_series_names[DR_SERIES_NCHAN];
extern const char *const dr_series_units[DR_SERIES_NCHAN];

typedef struct dr_series {
  int n, cap;
  double *data;       /* n rows of DR_SERIES_NCHAN */
  double next_t;      /* s, time of the next sample */
} dr_series;

void dr_series_init(dr_series *s);
void dr_series_free(dr_series *s);
/* an observer that appends samples to s */
dr_observer dr_series_observer(dr_series *s);
int dr_series_write_csv(const dr_series *s, FILE *f);

#endif
