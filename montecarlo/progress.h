/* progress.h: what a campaign tells a person or a CI log while and after it runs:
 * plain progress lines every few seconds when stderr is not a terminal (a terminal gets
 * the one-line \r display of campaign_run.c), and a final line with the retention per
 * controller mode and the `droprig report` command that comes next. */
#ifndef DR_PROGRESS_H
#define DR_PROGRESS_H
#include "dr_rc.h"
#include <stddef.h>
#include <stdio.h>

#define DR_PROGRESS_INTERVAL_S 5.0 /* s between two plain lines */

typedef struct dr_progress {
  FILE *f;
  int plain;          /* 1: f is not a terminal, plain lines are printed */
  double interval_s;  /* s between lines */
  double t_start;     /* s, clock value at the start */
  double t_last;      /* s, clock value of the last line */
  int total;          /* trials of this run (shard) */
  int lines;          /* lines printed so far */
} dr_progress;

/* plain lines when f is not a terminal (isatty), every DR_PROGRESS_INTERVAL_S; now_s: any
 * monotonic clock in seconds (omp_get_wtime) */
void dr_progress_start(dr_progress *p, FILE *f, int total, double now_s);
/* prints "droprig campaign: 120/400 trials (30 %), 24.1 trials/s, ETA 0m11s, retained
 * 95.0 % of 118 ok" when plain and interval_s passed since the last line (or when final);
 * done: rows in the file, run: rows run by this process (for the rate), ok / retained:
 * status-ok rows and those retained (retained < 0: not known). Returns 1 when printed. */
int dr_progress_line(dr_progress *p, double now_s, int done, int run, int ok, int retained, int final);

/* the final line, from the finished file: "droprig campaign: retention off 86.0 % (172 of
 * 200), roll_pitch 98.0 % (196 of 200); next: droprig report OUT.h5 -o report" (ok trials;
 * per cfg_controller_mode, or per device when the file has no mode column). DR_OK printed,
 * or the dr_h5_read_trials code (DR_BAD_INPUT: missing or not a campaign file; DR_FAIL) with
 * err when the file cannot be read. */
dr_rc dr_progress_summary(FILE *f, const char *h5path, char *err, size_t errlen);

#endif
