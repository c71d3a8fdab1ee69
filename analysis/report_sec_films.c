/* report_sec_films.c: section 8 (filmstrips of one device-off and one device-on trial,
 * rendered by report_film.c) and the configuration dump that ends the report. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plot.h"
#include "report_sec.h"
#include "stats.h"

/* ------------------------------------------------------------ 8 filmstrips */

/* a /trials column at row (NaN when absent) */
static double film_col(const dr_rcampaign *c, int rc, long row) {
  return c->tr.c[rc] && row >= 0 ? c->tr.c[rc][row] : NAN;
}

/* "Trial 1, device on (controller mode roll_pitch), draw 0: release 15 m, tilt at impact
 * 2.4°, first contact: gear." */
static void film_caption(const dr_rcampaign *c, int k, const dr_rfilm *f, char *buf, size_t len) {
  long row = c->film_row[k];
  double mode = film_col(c, DR_RC_MODE, row), draw = film_col(c, DR_RC_DRAW, row), hgt = film_col(c, DR_RC_HEIGHT, row);
  double tilt = film_col(c, DR_RC_TILT, row), part = film_col(c, DR_RC_FIRST_PART, row);
  char m[64] = "", dr[32] = "", h[48] = "", t[48] = "", p[48] = "", g[32];
  if (isfinite(mode) && mode == (int)mode && mode >= 0 && mode < 4)
    snprintf(m, sizeof m, " (controller mode %s)", dr_report_mode_names[(int)mode]);
  if (isfinite(draw)) snprintf(dr, sizeof dr, ", draw %.0f", draw);
  if (isfinite(hgt)) snprintf(h, sizeof h, "release %s m", dr_fmt_g(g, sizeof g, hgt));
  if (isfinite(tilt)) snprintf(t, sizeof t, "%stilt at impact %s°", h[0] ? ", " : "", dr_fmt_fixed(g, sizeof g, tilt, 1));
  if (isfinite(part) && part == (int)part && part >= 0 && part <= DR_NPART)
    snprintf(p, sizeof p, "%sfirst contact: %s", h[0] || t[0] ? ", " : "", dr_report_part_names[(int)part]);
  snprintf(buf, len, "Trial %d, device %s%s%s%s%s%s%s.", f->index, k ? "on" : "off", m, dr, h[0] || t[0] || p[0] ? ": " : "",
           h, t, p);
}

void dr_rsec_films(dr_doc *d, const dr_rcampaign *c, const dr_rfilm film[2]) {
  dr_doc_heading(d, 2, dr_report_section_title(7));
  if (!film[0].present && !film[1].present) {
    dr_doc_para(d, "No trial with status ok in this file: there is no trial to render.");
    return;
  }
  double d0 = film_col(c, DR_RC_DRAW, c->film_row[0]), d1 = film_col(c, DR_RC_DRAW, c->film_row[1]);
  int twins = film[0].present && film[1].present && isfinite(d0) && d0 == d1;
  char which[256];
  if (c->film_from_samples) snprintf(which, sizeof which, "They are the trials of section 5%s.",
                                     twins ? " (one dispersion draw with the device off and on)" : "");
  else if (twins) snprintf(which, sizeof which, "They are the first device-off trial with status ok and its paired "
                                                "twin (the same dispersion draw with the device on).");
  else snprintf(which, sizeof which, "They are the first device-off and the first device-on trial with status ok.");
  dr_doc_para(d, "This section shows contact sheets of key frames of one device-off and one device-on trial, each re-run from the "
              "scenario stored in this file and rendered headless: the release, the fall, the first-contact "
              "frame (captioned HIT with the part class that touched first) and the frames after it; each tile "
              "gives its frame number, the time since release and the tilt. %s "
              "`droprig render %s --trial I -o DIR` writes every frame of trial I.", which, c->name);
  int same = !film[0].rendered && !film[1].rendered &&
             (!film[0].present || !film[1].present || !strcmp(film[0].reason, film[1].reason));
  if (same) {
    dr_doc_para(d, "The filmstrips were not rendered: %s.", film[film[0].present ? 0 : 1].reason);
    return;
  }
  for (int k = 0; k < 2; k++) {
    const dr_rfilm *f = &film[k];
    char head[64], cap[512];
    snprintf(head, sizeof head, "8.%d Device %s", k + 1, k ? "on" : "off");
    dr_doc_heading(d, 3, head);
    if (!f->present) {
      dr_doc_para(d, "No device-%s trial with status ok in this file.", k ? "on" : "off");
      continue;
    }
    if (!f->rendered) {
      dr_doc_para(d, "Trial %d was not rendered: %s.", f->index, f->reason);
      continue;
    }
    film_caption(c, k, f, cap, sizeof cap);
    dr_doc_image_sized(d, f->file, cap, f->width, f->height);
  }
}

/* ------------------------------------------------------------ configuration (last) */

void dr_report_sec_config(dr_doc *d, const dr_rcampaign *c) {
  dr_doc_heading(d, 2, "Configuration");
  dr_doc_code(d, "Campaign configuration (`config_yaml`)", "yaml",
              c->meta.config_yaml[0] ? c->meta.config_yaml : "# not in this file\n");
  dr_doc_code(d, "Resolved configuration (`config_resolved`)", "yaml",
              c->config_resolved ? c->config_resolved : "# not in this file\n");
  if (c->campaign_resolved)
    dr_doc_code(d, "Campaign settings and dispersions (`campaign_resolved`)", "yaml", c->campaign_resolved);
}
