/* report.h: `droprig report`: turns a campaign HDF5 file into a report folder:
 *
 *   report.html   self-contained page (inline CSS, the figures embedded as data: URIs)
 *   report.md     the same content as Markdown
 *   trials.csv    every scalar /trials column, arrays expanded as name_0, name_1, ...
 *   *.png         figures (DR_REPORT_FIG_W x DR_REPORT_FIG_H px each)
 *   filmstrip_off.png, filmstrip_on.png
 *                 contact sheets of one device-off and one device-on trial, when a
 *                 renderer is given (dr_report_opts.filmstrip)
 *
 * First a summary (retention and tip-over per release-height class and device group with
 * Wilson intervals, the paired effect, the worst loads against the allowables, a conclusion
 * that follows the statistics, the worst trials with their replay commands); the
 * configuration comes last. Release heights: the distinct values, or quantile bins when
 * the design is continuous (dr_hbins). Sections (dr_report_section_title): campaign metadata, stability retention, impact
 * loads, tilt and orientation at impact, attitude time series, tilt vs arm load, the
 * paper's Table 3 beside the measured values, and the filmstrips. Every number that
 * /summary holds is printed from /summary (not recomputed); a table that the file lacks is recomputed
 * from /trials when possible and labelled so, otherwise the report says it is not in
 * the file.
 *
 * Memory: /trials is read once, only the ~35 columns the report uses (a member-subset
 * compound read, in row blocks); trials.csv streams the full table in row blocks; of
 * /timeseries only the one or two plotted trials are read. */
#ifndef DR_REPORT_H
#define DR_REPORT_H
#include <stddef.h>
#include <stdio.h>

#include "dr_rc.h"

/* return values of dr_report_write and the other report entry points: the library's dr_rc
 * (src/dr_rc.h) under their old names */
#define DR_REPORT_OK DR_OK
#define DR_REPORT_FAIL DR_FAIL
#define DR_REPORT_BAD_INPUT DR_BAD_INPUT

/* output formats (bit set) */
enum { DR_REPORT_HTML = 1, DR_REPORT_MD = 2 };

#define DR_REPORT_FIG_W 800
#define DR_REPORT_FIG_H 500
#define DR_REPORT_NSECTIONS 8

/* renders the filmstrip (contact sheet of key frames) of trial `index` of the campaign file
 * `input` into the PNG `png_path`, with `label` (e.g. "DEVICE OFF\ntrial 0") drawn on the
 * frames. Returns 0, or nonzero with a short reason in err, which the report prints as
 * "... not rendered: <reason>." */
typedef int (*dr_report_filmstrip_fn)(void *user, const char *input, int index, const char *label,
                                      const char *png_path, char *err, size_t errlen);

typedef struct dr_report_opts {
  const char *input;    /* campaign file (.h5) */
  const char *out_dir;  /* created when absent (parents too) */
  int formats;          /* DR_REPORT_HTML | DR_REPORT_MD; trials.csv and PNGs always */
  int force;            /* overwrite an existing report in out_dir */
  const char *data_dir; /* folder holding paper/table3.csv; NULL = search, see below */
  const char *exe_path; /* argv[0] (or NULL), for the executable-relative search */
  FILE *log;            /* one line per written file; NULL = quiet */
  /* section 8: the filmstrips of the trials the report picks (the device-off and device-on
   * trials of section 5 when both have status ok, else the first status-ok device-off trial,
   * its paired twin or else the first status-ok device-on trial), rendered by this function
   * into out_dir/filmstrip_off.png and filmstrip_on.png after the folder check and before
   * report.md / report.html are written. NULL: the section says they were not rendered,
   * because of no_filmstrip_reason (NULL = "no renderer was given"). A failed rendering
   * does not fail the report: the section gives the reason. */
  dr_report_filmstrip_fn filmstrip;
  void *filmstrip_user;
  const char *no_filmstrip_reason;
  int vector; /* DR_PLOT_SVG (1) or DR_PLOT_PDF (2): every figure also as NAME.svg / NAME.pdf
                 beside NAME.png, with the data behind it as NAME.csv; 0: PNG only */
} dr_report_opts;

/* formats html + md, no force, search the data folder, quiet */
dr_report_opts dr_default_report_opts(void);

/* writes the report. Returns DR_REPORT_OK; DR_REPORT_BAD_INPUT when the input is not a
 * droprig campaign file (not HDF5, no /trials, unreadable), the options are invalid, or
 * out_dir already holds a report (report.md, report.html, trials.csv, filmstrip_off.png or
 * filmstrip_on.png) and !force, in which case nothing in out_dir is touched; DR_REPORT_FAIL when writing fails. err gets
 * a message naming the file at fault. Each output file is written to a temporary name
 * and renamed into place. */
int dr_report_write(const dr_report_opts *o, char *err, size_t errlen);

/* `droprig export`: /trials of a campaign file as CSV for tools that do not read HDF5:
 * two `#` comment lines (what the file is; "# units:" and the unit of every column in
 * column order, "-" for none), then the column names, then one line per unique trial
 * (sorted as stored; a repeated index keeps its first row), so that
 * pd.read_csv(f, comment="#") gives numeric columns. Code columns (status, device, ...) are
 * written as their names, array members as their split scalar columns (com_x, ...; name_0,
 * name_1, ... for files without them); after tipped_over comes tip_outcome (upright /
 * tipped / undetermined, montecarlo/outcomes.h). Writes csv_path directly (the caller
 * renames a temporary file into place). Returns DR_REPORT_OK, DR_REPORT_BAD_INPUT (not a
 * campaign file) or DR_REPORT_FAIL; *nlines = data lines. */
int dr_export_csv(const char *h5path, const char *csv_path, size_t *nlines, char *err, size_t errlen);
/* the same to an open stream (`export -o -`: standard output), flushed, not closed */
int dr_export_csv_stream(const char *h5path, FILE *out, size_t *nlines, char *err, size_t errlen);

/* "html,md" / "md" / "html" -> DR_REPORT_* bits; 0 ok, -1 on an unknown name */
int dr_report_parse_formats(const char *s, int *formats);

/* heading text of section i (0-based, < DR_REPORT_NSECTIONS), e.g.
 * "2. Stability retention"; the same string heads the section in both formats */
const char *dr_report_section_title(int i);

/* folder with paper/table3.csv: $DROPRIG_DATA_DIR when set (used even if the file is
 * missing there, so a wrong setting shows), else the first of <exe dir>/../share/droprig/data
 * (an installed droprig), <exe dir>/../../data,
 * <exe dir>/../../../data and the source tree this file was compiled from (its
 * __FILE__ path) that has paper/table3.csv. Writes the folder to buf and returns 0, or
 * -1 (buf = the places tried) when none has it. */
int dr_report_find_data_dir(const char *exe_path, char *buf, size_t len);

#endif
