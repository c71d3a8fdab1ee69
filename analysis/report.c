/* report.c: dr_report_write: checks the output folder, reads the campaign, renders the
 * filmstrips (through the caller's renderer), writes the figures, report.md / report.html
 * and trials.csv (each to a temporary name, then renamed), and with --force removes files
 * of an older report that this one lacks. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>

#include "report_impl.h"
#include "report_study.h"
#include "report_reduced.h"

/* every file a report may consist of; a folder holding one of the first N_REFUSE "already
 * contains a report" */
static const char *const report_files[] = {
    "report.md", "report.html", "trials.csv", "filmstrip_off.png", "filmstrip_on.png", "retention.png", "loads_impulse.png",
    "loads_peak_force.png", "gear_share.png", "arm_moment.png", "tilt_at_impact.png",
    "orientation.png", "attitude_off.png", "attitude_on.png", "stage_off.png", "stage_on.png",
    "scatter_tilt_arm.png", "loads_speed.png", "arm_moment_speed.png", "final_tilt.png"};
#define N_REPORT_FILES (sizeof report_files / sizeof report_files[0])
#define N_REFUSE 5

dr_report_opts dr_default_report_opts(void) {
  dr_report_opts o;
  memset(&o, 0, sizeof o);
  o.formats = DR_REPORT_HTML | DR_REPORT_MD;
  return o;
}

int dr_report_parse_formats(const char *s, int *formats) {
  int f = 0;
  const char *p = s;
  while (*p) {
    size_t n = strcspn(p, ",");
    if (n == 2 && !strncmp(p, "md", 2)) f |= DR_REPORT_MD;
    else if (n == 8 && !strncmp(p, "markdown", 8)) f |= DR_REPORT_MD;
    else if (n == 4 && !strncmp(p, "html", 4)) f |= DR_REPORT_HTML;
    else if (n != 0) return -1;
    p += n;
    if (*p == ',') p++;
  }
  if (!f) return -1;
  *formats = f;
  return 0;
}

static int is_dir(const char *p) {
  struct stat st;
  return stat(p, &st) == 0 && S_ISDIR(st.st_mode);
}

static int exists(const char *p) {
  struct stat st;
  return stat(p, &st) == 0;
}

static int mkdir_p(const char *path, char *err, size_t errlen) {
  char buf[4096];
  size_t n = strlen(path);
  if (n == 0 || n >= sizeof buf) {
    snprintf(err, errlen, "%s: invalid output folder name", path);
    return -1;
  }
  memcpy(buf, path, n + 1);
  for (size_t i = 1; i <= n; i++) {
    if (buf[i] != '/' && buf[i] != '\0') continue;
    char saved = buf[i];
    buf[i] = '\0';
    if (!is_dir(buf) && mkdir(buf, 0777) != 0 && errno != EEXIST) {
      snprintf(err, errlen, "%s: cannot create folder: %s", buf, strerror(errno));
      return -1;
    }
    buf[i] = saved;
  }
  return is_dir(path) ? 0 : -1;
}

static int write_text(const char *dir, const char *name, const dr_sbuf *b, FILE *log, char *err,
                      size_t errlen) {
  char tmp[4096], dst[4096];
  snprintf(tmp, sizeof tmp, "%s/.%s.tmp", dir, name);
  snprintf(dst, sizeof dst, "%s/%s", dir, name);
  if (b->oom) {
    snprintf(err, errlen, "%s: out of memory", dst);
    return -1;
  }
  FILE *f = fopen(tmp, "wb");
  if (!f) {
    snprintf(err, errlen, "%s: cannot write: %s", dst, strerror(errno));
    return -1;
  }
  size_t w = fwrite(dr_sb_str(b), 1, b->n, f);
  if (fclose(f) != 0 || w != b->n) {
    remove(tmp);
    snprintf(err, errlen, "%s: write failed", dst);
    return -1;
  }
  if (rename(tmp, dst) != 0) {
    remove(tmp);
    snprintf(err, errlen, "%s: cannot rename into place: %s", dst, strerror(errno));
    return -1;
  }
  if (log) fprintf(log, "wrote %s\n", dst);
  return 0;
}

int dr_report_write(const dr_report_opts *o, char *err, size_t errlen) {
  if (!o || !o->input || !o->input[0] || !o->out_dir || !o->out_dir[0]) {
    snprintf(err, errlen, "report: need an input campaign file and an output folder");
    return DR_REPORT_BAD_INPUT;
  }
  if (!(o->formats & (DR_REPORT_HTML | DR_REPORT_MD))) {
    snprintf(err, errlen, "report: no output format (html, md)");
    return DR_REPORT_BAD_INPUT;
  }
  /* the folder first: refusing must not depend on the input and must touch nothing */
  if (exists(o->out_dir) && !is_dir(o->out_dir)) {
    snprintf(err, errlen, "%s: exists and is not a folder", o->out_dir);
    return DR_REPORT_BAD_INPUT;
  }
  if (!o->force)
    for (int k = 0; k < N_REFUSE; k++) {
      char p[4096];
      snprintf(p, sizeof p, "%s/%s", o->out_dir, report_files[k]);
      if (exists(p)) {
        snprintf(err, errlen, "%s: the folder already contains a report (%s); use --force to overwrite it",
                 o->out_dir, report_files[k]);
        return DR_REPORT_BAD_INPUT;
      }
    }

  dr_rcampaign c;
  int rc = dr_rcampaign_read(o->input, &c, err, errlen);
  if (rc != DR_REPORT_OK) return rc;
  if (dr_rcampaign_derive(&c) != 0) {
    snprintf(err, errlen, "%s: out of memory aggregating the trials", o->input);
    dr_rcampaign_free(&c);
    return DR_REPORT_FAIL;
  }
  if (mkdir_p(o->out_dir, err, errlen) != 0) {
    dr_rcampaign_free(&c);
    return DR_REPORT_FAIL;
  }
  dr_paper_table paper;
  dr_paper_table3_load(o->exe_path, o->data_dir, &paper);

  dr_rout out;
  memset(&out, 0, sizeof out);
  out.dir = o->out_dir;
  out.log = o->log;
  out.vector = o->vector;
  dr_doc doc = {0};
  dr_sbuf md = {0}, html = {0};
  rc = DR_REPORT_FAIL;
  dr_rfilm film[2];
  if (dr_report_render_films(o, &c, &out, film) != 0) {
    snprintf(err, errlen, "%s", out.err);
    goto done;
  }
  if (dr_report_build(&c, &paper, film, &out, &doc) != 0) {
    snprintf(err, errlen, "%s", out.err);
    goto done;
  }
  if (dr_report_study_section(o->input, &out, &doc) != 0 && snprintf(err, errlen, "%s", out.err) >= 0) goto done;
  dr_report_sec_config(&doc, &c); /* last: after the design study of a sweep file */
  dr_report_reduced_note(&c, &doc); /* model: paper_reduced is labelled after the title */
  if (o->formats & DR_REPORT_MD) {
    dr_doc_render_md(&doc, &md);
    if (write_text(o->out_dir, "report.md", &md, o->log, err, errlen) != 0) goto done;
  }
  if (o->formats & DR_REPORT_HTML) {
    dr_doc_render_html(&doc, doc.n && doc.b[0].text ? doc.b[0].text : "droprig report", o->out_dir, &html);
    if (write_text(o->out_dir, "report.html", &html, o->log, err, errlen) != 0) goto done;
  }
  {
    char tmp[4096], dst[4096];
    size_t lines = 0;
    snprintf(tmp, sizeof tmp, "%s/.trials.csv.tmp", o->out_dir);
    snprintf(dst, sizeof dst, "%s/trials.csv", o->out_dir);
    int crc = dr_report_write_csv(o->input, tmp, &lines, err, errlen);
    if (crc != DR_REPORT_OK) {
      remove(tmp);
      rc = crc;
      goto done;
    }
    if (rename(tmp, dst) != 0) {
      remove(tmp);
      snprintf(err, errlen, "%s: cannot rename into place: %s", dst, strerror(errno));
      goto done;
    }
    if (o->log) fprintf(o->log, "wrote %s (%zu trials)\n", dst, lines);
  }
  /* --force over an older report: drop its files that this report did not write */
  for (size_t k = 0; k < N_REPORT_FILES; k++) {
    const char *name = report_files[k];
    int mine = (!strcmp(name, "report.md") && (o->formats & DR_REPORT_MD)) ||
               (!strcmp(name, "report.html") && (o->formats & DR_REPORT_HTML)) ||
               !strcmp(name, "trials.csv");
    for (size_t i = 0; i < out.nfiles && !mine; i++) mine = !strcmp(out.files[i], name);
    if (mine) continue;
    char p[4096];
    snprintf(p, sizeof p, "%s/%s", o->out_dir, name);
    if (exists(p) && remove(p) == 0 && o->log) fprintf(o->log, "removed stale %s\n", p);
  }
  rc = DR_REPORT_OK;
done:
  dr_sb_free(&md);
  dr_sb_free(&html);
  dr_doc_free(&doc);
  dr_rout_free(&out);
  dr_rcampaign_free(&c);
  return rc;
}
