/* sweep.h: design studies (`droprig sweep -c STUDY.yaml -o OUT.h5`).
 *
 * A study file is a campaign file (scenario, `campaign:`, `dispersions:`) plus a `design:`
 * mapping of spec keys to their levels:
 *   design:
 *     battery.mass: [0.1, 0.2, 0.3]     a list of values (enum keys take names:
 *     stage.mount: [under, over]         [under, over]; booleans true|false)
 *     controller.kp: linspace(0.1, 1, 5) n evenly spaced values from a to b (n >= 1)
 *     sim.dt: 0.001                      a single value (one level)
 * Design points are the full factorial, the first variable varying slowest: point k has
 * levels (k / (n2 n3 ...)) % n1, ... A design key may not also be dispersed, nor be
 * controller.mode in a paired study (the pairing sets it).
 *
 * Each design point runs as an ordinary campaign (campaign_run.c) of the study's scenario with
 * the design keys set to the point's levels, with the same seed: point k's trial i uses the
 * same dispersion draw and random streams for every k (common random numbers), so design
 * points compare pairwise. The points run one after another into OUT.h5.parts/point_K.h5
 * (with the generated point_K.yaml beside it); an interrupted or killed sweep continues
 * with --resume (finished points are kept, the unfinished one resumes as a campaign does).
 * When every point is done the parts are combined into OUT.h5 (written to a temporary name,
 * then renamed) and the parts folder is removed.
 *
 * OUT.h5 is a campaign file (h5log.h layout, readable by `droprig report`) with:
 *   /trials        every point's rows, index = K * n_trials_per_point + i, plus a last
 *                  column `design` (= K); `draw` stays the point's draw. `droprig replay OUT.h5
 *                  --trial I` (and render, the report's worst cases) re-run any of them:
 *                  dr_campaign_load_stored reads /designs, and trial I runs as point K's trial i
 *   /timeseries    the stored series of every point under the global index
 *   /summary/{retention,orientation,loads,paired}   pooled over the design points
 *   /summary/design_retention  per (design, device): n, retained, rate, wilson_lo/hi (95 %),
 *                  tipped (-1 without a tipped_over column), tip_rate (over tip_n), tip_lo,
 *                  tip_hi, arm_moment_p95, arm_moment_max (largest arm root moment of a trial,
 *                  N m), arm_force_p95 (N), n_failed, tip_n (trials with a tip-over verdict),
 *                  tip_undetermined (did not rest: outcomes.h)
 *   /summary/design_paired     paired studies, per design: n_pairs, both, off_only (b),
 *                  on_only (c), neither, mcnemar_chi2, mcnemar_p (exact), delta_rate (on - off)
 *   /designs       one row per point: design, then one F64 column per variable (its key
 *                  with '.' -> '_'; enum and bool keys hold their index / 0-1), n_trials;
 *                  attributes `variables` (keys, one per line), `labels` (one line per
 *                  point, "battery.mass=0.2, stage.mount=under"), `levels` (per variable,
 *                  "key: l1, l2, ...")
 *   root attributes as a campaign's, `study_yaml` (the study file's text), `config_resolved`
 *   and `campaign_resolved` of point 0, `n_designs`. */
#ifndef DR_SWEEP_H
#define DR_SWEEP_H
#include "dr_rc.h"
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "campaign.h"

#define DR_STUDY_MAX_VARS DR_CAMPAIGN_MAX_DESIGN_VARS /* 4: a stored sweep holds as many (campaign.h) */
#define DR_STUDY_MAX_LEVELS 64
#define DR_STUDY_MAX_POINTS 1024

typedef struct dr_study_var {
  char key[128];                /* spec key */
  char source[300];             /* FILE:LINE of its design entry */
  char text[512];               /* levels as written */
  int nlevels;
  char level[DR_STUDY_MAX_LEVELS][64];   /* level texts as put into the point's YAML */
  double value[DR_STUDY_MAX_LEVELS];     /* field values (enum index, 0/1, number) */
} dr_study_var;

typedef struct dr_study_entry {
  char key[128];
  char value[512];
} dr_study_entry;

typedef struct dr_study {
  char source[1024];
  char *study_yaml;             /* the study file's text */
  int nvars;
  dr_study_var v[DR_STUDY_MAX_VARS];
  int npoints;
  int nentries;                 /* every non-design key (includes resolved, last value wins) */
  dr_study_entry *e;
  dr_campaign_overrides ov;
  int n_per_point;              /* trials of one design point */
  int paired;
} dr_study;

/* 1 if the config file has `design:` keys */
int dr_study_is_study_file(const char *path);

/* reads and validates a study file: the design levels (FILE:LINE, key, value) and the
 * campaign of every design point (as dr_campaign_load). DR_OK, or (*out NULL) DR_BAD_INPUT
 * (the file, a key or a value) / DR_FAIL (out of memory) with err. */
dr_rc dr_study_load(const char *path, const dr_campaign_overrides *ov, dr_study **out, char *err, size_t errlen);
void dr_study_free(dr_study *s);

/* levels lv[nvars] of point k; label "battery.mass=0.2, stage.mount=under" */
void dr_study_point_levels(const dr_study *s, int k, int *lv);
void dr_study_point_label(const dr_study *s, int k, char *buf, size_t len);
/* the campaign of point k, from a YAML file written at yaml_path (NULL: a temporary file,
 * removed again): DR_OK, or with err the dr_campaign_load code, DR_FAIL when the file cannot
 * be written or out of memory */
dr_rc dr_study_point_campaign(const dr_study *s, int k, const char *yaml_path, dr_campaign **out, char *err,
                              size_t errlen);

typedef struct dr_study_run_opts {
  const char *out_path;
  int threads;                  /* <= 0: all processors */
  int resume, force, quiet;
} dr_study_run_opts;

/* runs every design point and combines them into out_path (see above). Returns a
 * DR_CAMPAIGN_* code; err holds the message for anything but OK. */
dr_rc dr_study_execute(const dr_study *s, const dr_study_run_opts *o, FILE *log, char *err, size_t errlen);

#endif
