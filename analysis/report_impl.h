/* report_impl.h: internals shared by the report*.c files (not a public API):
 * the campaign as the report sees it, a small document model rendered to Markdown and
 * HTML, and the figure/section builders. */
#ifndef DR_REPORT_IMPL_H
#define DR_REPORT_IMPL_H
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>

#include "h5log.h"
#include "outcomes.h"
#include "plot.h"
#include "report.h"
#include "result.h"
#include "stats.h"

/* ------------------------------------------------------------ strings */

typedef struct dr_sbuf {
  char *s; /* NUL-terminated once anything was added; NULL before */
  size_t n, cap;
  int oom;
} dr_sbuf;

void dr_sb_put(dr_sbuf *b, const char *s, size_t n);
void dr_sb_puts(dr_sbuf *b, const char *s);
#if defined(__GNUC__)
__attribute__((format(printf, 2, 3)))
#endif
void dr_sb_printf(dr_sbuf *b, const char *fmt, ...);
void dr_sb_vprintf(dr_sbuf *b, const char *fmt, va_list ap);
const char *dr_sb_str(const dr_sbuf *b); /* "" when empty */
void dr_sb_free(dr_sbuf *b);
char *dr_strdup(const char *s); /* NULL on out of memory */

/* number formats used everywhere in the report (so md, html and tests agree):
 * general %.4g ("n/a" for non-finite), percent with 2 decimals of a fraction ("85.00 %") */
const char *dr_fmt_g(char *buf, size_t len, double v);
const char *dr_fmt_pct(char *buf, size_t len, double fraction);
const char *dr_fmt_fixed(char *buf, size_t len, double v, int decimals);

/* ------------------------------------------------------------ the campaign */

/* /trials columns the report reads (a member subset of the stored compound type). Arrays
 * are reduced on reading: loads_arm_root_moment_max -> the max over the arms.
 * R(ID, field): the result field `field` of src/result.h's DR_RESULT_FIELDS (its /trials
 * name; report_read.c checks that dr_result has it, so renaming a field fails to compile);
 * E(ID, field, k): element k of array field `field` (its split column field_k);
 * C(ID, "name"): a column the campaign adds (index, draw, device, cfg_*, p_*).
 * The per-class load columns come from src/rig.h's DR_PART_CLASSES, in its order. */
#define DR_RC_IMP_(R, ID, nm, drag, r, g, b, label) R(IMP_##ID, loads_##nm##_impulse)
#define DR_RC_PEAK_(R, ID, nm, drag, r, g, b, label) R(PEAK_##ID, loads_##nm##_peak_force)
#define DR_RC_LIST(R, E, C)                                                \
  C(INDEX, "index")                                                        \
  R(STATUS, status)                                                        \
  C(DRAW, "draw")                                                          \
  C(DEVICE, "device")                                                      \
  C(HEIGHT, "cfg_release_height")                                          \
  C(MODE, "cfg_controller_mode")                                           \
  C(DESIGN, "design")                                                      \
  R(FALL_TIME, fall_time)                                                  \
  R(IMPACT_SPEED, impact_speed)                                            \
  R(TILT, tilt_at_impact)                                                  \
  R(MAX_TILT, max_tilt)                                                    \
  R(MAX_ROLL, max_roll)                                                    \
  R(MAX_PITCH, max_pitch)                                                  \
  R(FINAL_TILT, final_tilt)                                                \
  R(FIRST_PART, first_contact_part)                                        \
  R(ORIENT, orientation_at_impact)                                         \
  DR_PART_CLASSES(DR_RC_IMP_, R)                                           \
  DR_PART_CLASSES(DR_RC_PEAK_, R)                                          \
  R(ARM_MOMENT, loads_arm_root_moment_max)                                 \
  R(ARMS_DAMAGED, loads_arms_damaged)                                      \
  R(GEAR_SHARE, loads_gear_share)                                          \
  R(RETAINED, retained)                                                    \
  R(SETTLING, settling_time)                                               \
  R(STAGE_ENERGY, stage_energy)                                            \
  R(TIPPED, tipped_over)                                                   \
  R(RESTED, rested)                                                        \
  C(GEAR_MODEL, "p_gear_model")                                            \
  R(PER_ARM_PEAK, loads_per_arm_peak_force)                                \
  R(FLIGHT_RECOVERY, flight_recovery_time)                                 \
  R(FLIGHT_MAX_TILT, flight_max_tilt_after_failure)                        \
  R(FLIGHT_ROTOR_E, flight_rotor_energy)                                   \
  R(FLIGHT_STAGE_E, flight_stage_energy)                                   \
  R(FLIGHT_TIME, flight_time_after_failure)                                \
  R(GEAR_FAILED, gear_failed)                                              \
  R(GEAR_BOTTOMED, gear_bottomed)                                          \
  E(LEG0_PEAK, loads_gear_leg_peak_force, 0)                               \
  E(LEG1_PEAK, loads_gear_leg_peak_force, 1)                               \
  E(LEG2_PEAK, loads_gear_leg_peak_force, 2)                               \
  E(LEG3_PEAK, loads_gear_leg_peak_force, 3)                               \
  E(ARMSET0_PEAK, loads_per_arm_peak_force, 0)                             \
  E(ARMSET1_PEAK, loads_per_arm_peak_force, 1)                             \
  E(ARMSET2_PEAK, loads_per_arm_peak_force, 2)                             \
  E(ARMSET3_PEAK, loads_per_arm_peak_force, 3)

#define DR_RC_ENUM_R(id, field) DR_RC_##id,
#define DR_RC_ENUM_E(id, field, k) DR_RC_##id,
#define DR_RC_ENUM_C(id, name) DR_RC_##id,
enum { DR_RC_LIST(DR_RC_ENUM_R, DR_RC_ENUM_E, DR_RC_ENUM_C) DR_RC_N };
#undef DR_RC_ENUM_R
#undef DR_RC_ENUM_E
#undef DR_RC_ENUM_C
/* the per-class columns run in the class order of src/rig.h (read as base + class) */
_Static_assert(DR_RC_IMP_PROP - DR_RC_IMP_HUB == DR_CLASS_PROP && DR_RC_PEAK_PROP - DR_RC_PEAK_HUB == DR_CLASS_PROP,
               "report columns out of the part-class order");
const char *dr_rc_name(int rc); /* the /trials member name */
const char *dr_path_base(const char *path); /* the part after the last '/' */
enum { DR_NPART = DR_NCLASS }; /* the part classes of first_contact_part (src/rig.h's list) */
enum { DR_NORIENT = 4 }; /* none, upright, side, inverted */
extern const char *const *const dr_report_part_names; /* DR_NPART + 1 names: classes, "none" */
extern const char *const dr_report_orient_names[DR_NORIENT];
extern const char *const dr_report_status_names[4];
extern const char *const dr_report_mode_names[4];

typedef struct dr_rtrials {
  size_t n;              /* unique trials (sorted by index, first row of a repeat kept) */
  size_t nrows_file;     /* rows stored in /trials */
  int ncols_file;        /* members of /trials */
  int was_sorted;        /* 1: file rows were already sorted and unique */
  double *c[DR_RC_N];    /* column arrays of n values; NULL = not in this file */
  int count[DR_RC_N];    /* stored array length (1 for scalars) */
} dr_rtrials;

/* a /summary table (or a table recomputed from /trials), every value as a double */
typedef struct dr_rtable {
  int present;           /* read from the file */
  int computed;          /* recomputed from /trials because the file lacks it */
  size_t nrows;
  int ncols;
  char (*names)[64];
  double *v;             /* column c, row r: v[c * nrows + r] */
} dr_rtable;
int dr_rtable_col(const dr_rtable *t, const char *name); /* -1 when absent */
double dr_rtable_get(const dr_rtable *t, size_t row, int col); /* NAN when col < 0 */
/* allocates an empty table with the given columns (names copied); 0 ok */
int dr_rtable_alloc(dr_rtable *t, size_t nrows, int ncols, const char *const *names);
void dr_rtable_free(dr_rtable *t);

typedef struct dr_rsample { /* one plotted time series */
  int present;
  int index, device, mode, draw;
  double height;
  dr_h5_timeseries ts;
} dr_rsample;

/* release-height classes of the report: the distinct heights when there are at most
 * DR_HBIN_DISCRETE of them, else DR_HBIN_QUANTILE quantile bins of the heights of all
 * trials (edges shown; a continuous design never groups by exact float values) */
enum { DR_HBIN_DISCRETE = 8, DR_HBIN_QUANTILE = 5, DR_HBIN_MAX = 8 };
typedef struct dr_hbins {
  int n;                    /* classes; 0 = no height column (one class, "all") */
  int continuous;           /* 1: quantile bins */
  size_t ndistinct;         /* distinct heights in the file */
  double lo[DR_HBIN_MAX], hi[DR_HBIN_MAX]; /* m; discrete: lo = hi = the height */
  char label[DR_HBIN_MAX][48];             /* "15 m", "[5.02, 10.1) m" */
} dr_hbins;

/* counts of one (height class, device group) cell, ok trials only */
typedef struct dr_hcell {
  long n, retained, rested;
  long n_tip, tipped, tip_undet;           /* outcomes.h: determined (upright + tipped), tipped, undetermined */
  double ret_lo, ret_hi, tip_lo, tip_hi;   /* Wilson 95 % */
} dr_hcell;

/* device-off / device-on pairs per (design point, draw), report_pairs.c */
typedef struct dr_rpair_cell {
  long n, both, off_only, on_only, neither; /* pairs; retained in both, off only (b), on only (c), neither */
  double p;                                 /* McNemar exact two-sided p (NAN: no pairs) */
  double delta;                             /* retention on - off over the pairs */
} dr_rpair_cell;
typedef struct dr_rpairs {
  dr_rpair_cell bin[DR_HBIN_MAX]; /* per release-height class of the device-off trial */
  dr_rpair_cell all;
  long unpaired;                  /* ok trials with a draw but no twin */
  int by_design;                  /* the file has a `design` column (a sweep): pairs never cross points */
} dr_rpairs;

/* the value of `key` (the whole dotted key at the start of a line) in a resolved
 * configuration text (config_resolved, campaign_resolved: `key: value  # doc` lines):
 * 0 and the value without its comment, or -1 and "" when absent (text NULL included) */
int dr_rconfig_str(const char *text, const char *key, char *buf, size_t len);
double dr_rconfig_num(const char *text, const char *key); /* NAN when absent or not a number */

typedef struct dr_rcampaign {
  const char *path;
  const char *name;          /* the file name without its folder (what the text shows) */
  dr_h5_meta_read meta;
  char *config_resolved;     /* NULL when absent */
  double run_time_s;         /* NAN when absent */
  char *retention_criterion; /* NULL when absent */
  char *campaign_resolved;   /* root attribute, NULL when absent */
  char *summary_counted;     /* /summary attribute `counted`, NULL when absent */
  double confidence;         /* /summary attribute `confidence`, NAN when absent */
  dr_rtrials tr;
  dr_rtable retention, orientation, loads, paired;
  int n_timeseries;          /* datasets under /timeseries */
  dr_rsample sample[2];      /* [device off, device on] */
  long film_row[2];          /* rows of the filmstrip trials [off, on] (section 8), -1 = none */
  int film_from_samples;     /* they are the trials of sample[] */
  /* groups of the trial-based figures: device off (0) / on (1), ok trials only */
  signed char *grp;          /* per trial: 0, 1, or -1 (failed status) */
  size_t gcount[2];          /* ok trials per group */
  int grouped;               /* 0: no device/mode column, every ok trial is in group 0 */
  char glabel[2][64];        /* "device off (center)" */
  int summary_mode_is_device;/* /summary `mode` holds the device flag, not the mode enum */
  size_t status_count[5];    /* ok, nan, no_contact, error, other */
  dr_hbins hb;               /* release-height classes */
  signed char *hbin;         /* per trial: its class, -1 when the height is not finite */
  dr_hcell cell[DR_HBIN_MAX][2]; /* [class][device group] */
  double allow_arm_moment;   /* N m, loads.allowable_arm_moment of the file, NAN if absent */
  double upright_tilt;       /* deg, metrics.upright_tilt of the file, NAN if absent */
  int flight;                /* a thrust scenario: flight.enabled true (config_resolved) */
  int no_ground;             /* no trial can touch the ground (ground.enabled false) or none did:
                                the impact sections and the paper's Table 3 do not apply */
  int gear_model_cfg;        /* gear.model of config_resolved: 0 rigid, 1 compliant, -1 absent
                                (the model of every trial unless p_gear_model disperses it) */
} dr_rcampaign;

/* reads everything the report needs. Returns DR_REPORT_OK, or DR_REPORT_BAD_INPUT with
 * a message naming the file (not HDF5, no /trials, unreadable), DR_REPORT_FAIL when out
 * of memory. */
int dr_rcampaign_read(const char *path, dr_rcampaign *c, char *err, size_t errlen);
void dr_rcampaign_free(dr_rcampaign *c);

/* streams every scalar column of /trials (arrays as name_0..) to csv_path, one line per
 * unique trial index in file order (a repeated index keeps its first row, fill rows with
 * index < 0 are skipped); *nlines = data lines written */
int dr_report_write_csv(const char *h5path, const char *csv_path, size_t *nlines, char *err,
                        size_t errlen);

/* ---- aggregation (report_agg.c) ---- */

/* finite values of column rc over the ok trials of group g (0/1; -1 = both) into out
 * (room for tr.n values); returns the count */
size_t dr_rgather(const dr_rcampaign *c, int rc, int g, double *out);
/* "center (device off)" for a /summary `mode` value */
void dr_rmode_label(const dr_rcampaign *c, double mode, char *buf, size_t len);
/* 0/1: the device state of a /summary `mode` value */
int dr_rmode_device(const dr_rcampaign *c, double mode);
/* fills the groups, mode interpretation and the recomputed tables for what /summary
 * lacks; 0 ok, -1 out of memory */
int dr_rcampaign_derive(dr_rcampaign *c);

/* n, mean, p50, p95, max of v[0..n) (sorted in place): dr_sample_stats_of (stats.h) */
typedef dr_sample_stats dr_rstat;
dr_rstat dr_rstat_of(double *v, size_t n);

/* retention of one device group pooled over release heights from the retention table:
 * sums n and retained of its rows; -1 when there is no such row */
int dr_rpooled_retention(const dr_rcampaign *c, int device, long *n, long *retained);
/* orientation counts of a device group pooled over heights (table or trials);
 * counts[DR_NORIENT]; returns the total */
long dr_rpooled_orientation(const dr_rcampaign *c, int device, long counts[DR_NORIENT]);

/* the pairs of the file (report_pairs.c): 0 with pairs, 1 none (unpaired or no draw /
 * device / retained column), -1 out of memory */
int dr_rpairs_compute(const dr_rcampaign *c, dr_rpairs *p);
/* the same pairs for another 0/1 outcome column (DR_RC_TIPPED; DR_RC_ARMS_DAMAGED counts > 0) */
int dr_rpairs_compute_col(const dr_rcampaign *c, int col, dr_rpairs *p);

/* the arm set: an arm with its motor and prop, the unit every arm panel of the report shows
 * (loads_per_arm_peak_force is per arm set; src/rig.h). Its impulse in trial i: arm + motor +
 * prop impulse (N s) over the classes the file has, NAN when it has none or one is NaN */
int dr_rarmset_present(const dr_rcampaign *c);
double dr_rarmset_impulse(const dr_rcampaign *c, size_t i);
int dr_rarmset_any_load(const dr_rcampaign *c); /* a non-zero arm-set impulse in some ok trial */

/* largest peak force of trial i over the part classes (N) and its class (-1: none) */
double dr_rpeak_total(const dr_rcampaign *c, size_t i, int *part);

/* ---- paper table 3 (report_paper.c) ---- */

typedef struct dr_paper_row {
  char key[32], parameter[96], unit[16];
  char text[2][32];            /* [off, on] as printed */
  double value[2], lo[2], hi[2]; /* NAN when empty */
} dr_paper_row;

typedef struct dr_paper_table {
  int found;
  char path[1024];   /* the file read, or the places tried */
  char error[512];   /* why it was not usable */
  int nrows;
  dr_paper_row rows[8];
} dr_paper_table;

void dr_paper_table3_load(const char *exe_path, const char *data_dir, dr_paper_table *t);
const dr_paper_row *dr_paper_find(const dr_paper_table *t, const char *key);

/* ---- document model (report_doc.c) ---- */

enum { DR_DOC_HEADING, DR_DOC_PARA, DR_DOC_TABLE, DR_DOC_IMAGE, DR_DOC_CODE };

typedef struct dr_doc_block {
  int kind;
  int level;        /* heading: 1..3 */
  char *text;       /* heading, paragraph, code body, image caption; `x` spans = code */
  char *aux;        /* image: file name; code: title of the collapsible block */
  char *lang;       /* code: language tag (md fence) */
  int ncols;        /* table */
  size_t ncells;    /* header row first, row-major */
  char **cells;
  char *align;      /* table: ncols chars 'l' / 'r' */
  int width, height;/* image: px; 0 = DR_REPORT_FIG_W x DR_REPORT_FIG_H */
} dr_doc_block;

typedef struct dr_doc {
  dr_doc_block *b;
  size_t n, cap;
  int oom;
} dr_doc;
/* the numerical floor of /summary/floor (montecarlo/floor.h) beside the paired effect of each outcome
 * (retained, tipped over, arms over allowable), each called resolved only above it (report_pairs.c) */
void dr_rfloor_section(dr_doc *d, const dr_rcampaign *c);

void dr_doc_heading(dr_doc *d, int level, const char *text);
#if defined(__GNUC__)
__attribute__((format(printf, 2, 3)))
#endif
void dr_doc_para(dr_doc *d, const char *fmt, ...);
void dr_doc_code(dr_doc *d, const char *title, const char *lang, const char *text);
void dr_doc_image(dr_doc *d, const char *file, const char *caption);
/* an image of another size than the figures */
void dr_doc_image_sized(dr_doc *d, const char *file, const char *caption, int width, int height);
/* starts a table: ncols header cells from header[], align "lrrr" */
void dr_doc_table(dr_doc *d, int ncols, const char *const *header, const char *align);
/* appends one cell to the last table */
#if defined(__GNUC__)
__attribute__((format(printf, 2, 3)))
#endif
void dr_doc_cell(dr_doc *d, const char *fmt, ...);
void dr_doc_free(dr_doc *d);
void dr_doc_render_md(const dr_doc *d, dr_sbuf *out);
/* dir: the folder of the images, which are embedded as data: URIs (a page that needs no
 * other file); NULL = linked by name */
void dr_doc_render_html(const dr_doc *d, const char *title, const char *dir, dr_sbuf *out);

/* ---- figures and sections (report_fig.c, report_sections.c) ---- */

typedef struct dr_rout {
  const char *dir;
  FILE *log;
  char **files;     /* PNG names written (relative to dir) */
  size_t nfiles, cap;
  int failed;       /* a figure could not be written: message in err */
  char err[1024];
  int vector;       /* DR_PLOT_SVG / DR_PLOT_PDF: dr_rfig_write also writes NAME.svg / NAME.pdf
                       and the data behind the figure as NAME.csv; 0: PNG only */
} dr_rout;

/* renames dir/.name.tmp (dr_rout_tmp_path) to dir/name and records it; 0 written, -1
 * failed (o->err set) */
int dr_rout_record(dr_rout *o, const char *name);

/* the one ending of every report figure (report_fig.c): draws series (dr_plot_series, or
 * dr_box_group for DR_RFIG_BOX) as kind with def into dir/name through its temporary name and
 * records it; with o->vector also the same figure as NAME.svg / NAME.pdf (name's ".png"
 * replaced) and its data as NAME.csv (a `#` line with title and axes, then one row per
 * point: series,x,y[,ylo,yhi] / series,category,y,ylo,yhi / series,value /
 * group,category,value). 0 written, -1 failed (o->err set, o->failed) */
typedef enum { DR_RFIG_LINES, DR_RFIG_SCATTER, DR_RFIG_BARS, DR_RFIG_HIST, DR_RFIG_BOX } dr_rfig_kind;
int dr_rfig_write(dr_rout *o, const char *name, dr_rfig_kind kind, const dr_plot_def *def, const void *series,
                  size_t ns);
/* section 6.1 (report_gear.c): where the gear stops protecting the arms; nothing for files
   without loads_per_arm_peak_force */
void dr_report_sec_gear(dr_doc *d, const dr_rcampaign *c, dr_rout *o);
void dr_rout_tmp_path(const dr_rout *o, const char *name, char *buf, size_t len);
void dr_rout_free(dr_rout *o);
void dr_rout_path(const dr_rout *o, const char *name, char *buf, size_t len);

/* each writes its PNG and returns 0, 1 when there is no data to plot (nothing written),
 * or -1 on error (o->err) */
int dr_fig_retention(const dr_rcampaign *c, dr_rout *o, const char *name);
int dr_fig_loads_box(const dr_rcampaign *c, dr_rout *o, const char *name, int peak);
int dr_fig_hist(const dr_rcampaign *c, dr_rout *o, const char *name, int rc, const char *title,
                const char *xlabel, double xmin, double xmax);
/* as dr_fig_hist with a reference line (e.g. the allowable moment), NULL = none */
struct dr_refline;
int dr_fig_hist_ref(const dr_rcampaign *c, dr_rout *o, const char *name, int rc, const char *title,
                    const char *xlabel, double xmin, double xmax, const struct dr_refline *ref);
int dr_fig_orientation(const dr_rcampaign *c, dr_rout *o, const char *name);
int dr_fig_attitude(const dr_rcampaign *c, dr_rout *o, const char *name, int which);
int dr_fig_stage(const dr_rcampaign *c, dr_rout *o, const char *name, int which);
int dr_fig_scatter(const dr_rcampaign *c, dr_rout *o, const char *name, size_t max_points);
/* peak force (largest part class) and arm root moment against impact speed, with the
 * allowable moment as a line */
int dr_fig_loads_speed(const dr_rcampaign *c, dr_rout *o, const char *name, int arm);
/* final tilt (after the bounce) against tilt at impact, with metrics.upright_tilt */
int dr_fig_final_tilt(const dr_rcampaign *c, dr_rout *o, const char *name);

/* ---- filmstrips (report_film.c) ---- */

typedef struct dr_rfilm {
  int present;        /* a trial was picked (c->film_row) */
  int index;          /* its trial index */
  int rendered;       /* file written */
  char file[32];      /* "filmstrip_off.png" / "filmstrip_on.png" */
  int width, height;  /* px of the written PNG */
  char reason[1536];  /* why it was not rendered */
} dr_rfilm;

/* renders the picked trials through o->filmstrip into out->dir (each to a temporary name,
 * then recorded with dr_rout_record). A rendering that fails leaves its reason in film[k];
 * returns -1 only when a written file cannot be renamed into place (out->err). */
int dr_report_render_films(const dr_report_opts *o, const dr_rcampaign *c, dr_rout *out, dr_rfilm film[2]);

/* builds sections 1-8 into d (writing the figures into o); film: section 8's filmstrips.
 * The caller adds the design study (report_study.c) and then the configuration. */
int dr_report_build(const dr_rcampaign *c, const dr_paper_table *paper, const dr_rfilm film[2], dr_rout *o,
                    dr_doc *d);
/* the configuration dump (campaign file, resolved scenario, dispersions): the report's end */
void dr_report_sec_config(dr_doc *d, const dr_rcampaign *c);

#endif
