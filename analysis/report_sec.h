/* report_sec.h: what the report's section files share (report_sections.c holds the helpers
 * and assembles the sections in order; each report_sec_*.c writes one or a few sections):
 *   report_sec_summary.c    executive summary and worst cases (before section 1)
 *   report_sec_retention.c  1. campaign metadata, 2. stability retention
 *   report_sec_flight.c     flight after the failure (thrust scenarios only)
 *   report_sec_loads.c      3. impact loads per part class
 *   report_worst.c          3.5 worst cases over time (re-run), 3.6 exceedance of the loads
 *   report_sec_attitude.c   4. tilt and orientation, 5. time series, 6. tilt vs arm load
 *   report_gear.c           6.1 where the gear stops protecting the arms
 *   report_sec_paper.c      7. comparison with the paper's Table 3
 *   report_sec_films.c      8. filmstrips, and the configuration dump (the report's end) */
#ifndef DR_REPORT_SEC_H
#define DR_REPORT_SEC_H
#include <stddef.h>

#include "report_impl.h"

#define Z95 1.959963984540054
#define SCATTER_MAX_POINTS 5000

extern const char *const dr_rsec_titles[DR_REPORT_NSECTIONS];

/* one column of a /summary table as printed */
typedef struct {
  const char *col;    /* table column */
  const char *header;
  char kind;          /* g general, i integer, p percent, m mode label, c part class, h height */
  int optional;       /* left out when the table lacks the column (else printed as n/a) */
} col_spec;

/* a /summary table with the columns sp (mode labels, part names, percentages as kind says) */
void dr_rsec_table(dr_doc *d, const dr_rcampaign *c, const dr_rtable *t, const col_spec *sp, int ns);
/* "from `/summary/NAME`" / "computed from `/trials` (...)" / "not in this file" */
const char *dr_rsec_source(const dr_rtable *t, const char *name, char *buf, size_t len);
/* the image of a figure helper's rc: 0 the image, 1 the nodata sentence, < 0 nothing (o->failed) */
void dr_rsec_figure(dr_doc *d, int rc, const char *name, const char *caption, const char *nodata);
/* "12.50 % (8.1 % - 18.8 %)"; "n/a" when n <= 0 */
const char *dr_rsec_pct_ci(char *buf, size_t len, long k, long n, double lo, double hi);
/* 1 when column rc has a finite non-zero value in some ok trial */
int dr_rsec_any_load(const dr_rcampaign *c, int rc);
/* room for one double per trial (malloc; NULL when out of memory) */
double *dr_rsec_values(const dr_rcampaign *c);
/* p50 / p95 / max of columns rcs per group, as a table */
void dr_rsec_group_stats(dr_doc *d, const dr_rcampaign *c, double *buf, const int *rcs, const char *const *names,
                         int nrc, const char *unit);
/* `key: value` of a campaign file's own (nested YAML) text, by its last path component */
void dr_rsec_yaml_value(const char *text, const char *key, char *buf, size_t len);

/* the measured side of the paper comparison, pooled over heights (also the summary's) */
typedef struct {
  dr_rstat ang[2][2]; /* [roll, pitch][off, on]: per-trial maxima */
  long ocnt[2][DR_NORIENT], otot[2];
  long rn[2], rk[2];
  int have_ret[2];
  double rate[2], rlo[2], rhi[2];
  long pairs, b, c;   /* pooled paired counts ((design, draw) pairs); pairs = 0 when absent */
  double p;
} dr_rsec_paper_cmp;
void dr_rsec_measure(const dr_rcampaign *c, double *buf, dr_rsec_paper_cmp *m);

/* the sections, in the report's order */
void dr_rsec_summary(dr_doc *d, const dr_rcampaign *c, double *buf);
void dr_rsec_metadata(dr_doc *d, const dr_rcampaign *c);
void dr_rsec_retention(dr_doc *d, const dr_rcampaign *c, dr_rout *o);
void dr_rsec_flight(dr_doc *d, const dr_rcampaign *c, dr_rout *o, double *buf); /* thrust scenarios */
void dr_rsec_flight_summary(dr_doc *d, const dr_rcampaign *c, double *buf);     /* its summary sentence */
void dr_rsec_loads(dr_doc *d, const dr_rcampaign *c, dr_rout *o, double *buf);
void dr_rsec_worst(dr_doc *d, const dr_rcampaign *c, dr_rout *o); /* 3.5 worst cases re-run, 3.6 exceedance */
void dr_rsec_tilt(dr_doc *d, const dr_rcampaign *c, dr_rout *o, double *buf);
void dr_rsec_orientation_bins(dr_doc *d, const dr_rcampaign *c);
void dr_rsec_timeseries(dr_doc *d, const dr_rcampaign *c, dr_rout *o);
void dr_rsec_scatter(dr_doc *d, const dr_rcampaign *c, dr_rout *o);
void dr_rsec_paper(dr_doc *d, const dr_rcampaign *c, const dr_paper_table *paper, double *buf);
void dr_rsec_films(dr_doc *d, const dr_rcampaign *c, const dr_rfilm film[2]);

#endif
