/* test_bench_fig.c: `droprig bench --figures` output (analysis/bench_fig.c) from a made-up
 * measurement: the four PNGs are written at their size and are not blank, bench.csv holds one
 * row per finite point of every series of campaign.h's list, named by its member, against its
 * x member with that one's unit, the values round-tripped to the bit (%.17g); NAN points (not
 * measured) are left out, and an unwritable folder is an error naming the file. */
#include <cairo.h>
#include <fontconfig/fontconfig.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "bench_fig.h"
#include "dr_test.h"

static dr_bench_data made_up(void) {
  dr_bench_data d;
  for (int i = 0; i < DR_BENCH_NHEIGHT; i++) {
    d.height[i] = 2.0 * (i + 1);
    d.height_ms[i] = 8.0 + 0.1 * i;
    d.height_fine[i] = 250 + i;
    d.height_steps[i] = 3000 + 100 * i;
  }
  for (int i = 0; i < DR_BENCH_NAFTER; i++) {
    d.after[i] = 0.05 * (i + 1);
    d.after_ms[i] = 2.5 + i / 3.0;
    d.after_fine[i] = 70 + i;
  }
  const double pt[DR_BENCH_NPAPER] = {10, 100, 1000, 20000};
  for (int i = 0; i < DR_BENCH_NPAPER; i++) {
    d.paper_trials[i] = pt[i];
    d.paper_ms[i] = 5.6 + 0.01 * i;
    d.paper_rss_mb[i] = 23.5 + i;
  }
  const double st[DR_BENCH_NSHORT] = {10, 100, 1000, 10000, 100000};
  for (int i = 0; i < DR_BENCH_NSHORT; i++) {
    d.short_trials[i] = st[i];
    d.short_ms[i] = 0.9 - 0.01 * i;
    d.short_rss_mb[i] = 24 + 5 * i;
  }
  d.height_ms[3] = NAN; /* not measured: no row, no point */
  d.ratio = 0.278;
  d.speedup = 1.95;
  d.paper_table3_s = 11.4;
  d.big_s = NAN;
  d.cores_free = 1.01;
  return d;
}

static void png_ok(const char *dir, const char *name) {
  char path[512];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  cairo_surface_t *s = cairo_image_surface_create_from_png(path);
  ENSURE(cairo_surface_status(s) == CAIRO_STATUS_SUCCESS);
  if (cairo_surface_status(s) == CAIRO_STATUS_SUCCESS) {
    int w = cairo_image_surface_get_width(s), h = cairo_image_surface_get_height(s), stride = cairo_image_surface_get_stride(s);
    const unsigned char *p = cairo_image_surface_get_data(s);
    long dark = 0;
    for (int y = 0; y < h; y++)
      for (int x = 0; x < w; x++) dark += p[y * stride + 4 * x] < 128;
    ENSURE(w == 800 && h == 500 && dark > 1000); /* the default size; axes, text and data drawn */
  }
  cairo_surface_destroy(s);
}

static void writes_figures_and_csv(void) {
  char dir[] = "bench_fig_out";
  mkdir(dir, 0777);
  dr_bench_data d = made_up();
  char err[512] = "";
  ENSURE(dr_bench_figures(&d, dir, err, sizeof err) == DR_OK);
  png_ok(dir, "bench_height.png");
  png_ok(dir, "bench_after_contact.png");
  png_ok(dir, "bench_trial_count.png");
  png_ok(dir, "bench_memory.png");
  FILE *f = fopen("bench_fig_out/bench.csv", "r");
  ENSURE(f != NULL);
  if (!f) return;
  char line[256];
  ENSURE(fgets(line, sizeof line, f) && !strcmp(line, "measure,x,x_unit,value,unit\n"));
  int rows = 0, height_rows = 0, found_after = 0, found_ratio = 0, found_big = 0;
  while (fgets(line, sizeof line, f)) {
    char measure[64], xu[16], vu[16];
    double x, v;
    ENSURE(sscanf(line, "%63[^,],%lf,%15[^,],%lf,%15[^\n]", measure, &x, xu, &v, vu) == 5);
    rows++;
    if (!strcmp(measure, "height_ms")) {
      height_rows++;
      ENSURE(x != 8.0); /* the NAN point is not written */
    }
    if (!strcmp(measure, "after_ms") && x == d.after[2] && !strcmp(xu, "s")) found_after = v == d.after_ms[2];
    if (!strcmp(measure, "ratio")) found_ratio = v == 0.278 && !strcmp(vu, "-");
    if (!strcmp(measure, "big_s")) found_big = 1;
  }
  fclose(f);
  /* 6 heights (one NAN) x 3 + 5 after x 2 + 4 paper x 2 + 5 short x 2 + 5 scalars (one NAN) */
  ENSURE(rows == 5 + 6 + 6 + 10 + 8 + 10 + 4);
  ENSURE(height_rows == 5 && found_after && found_ratio && !found_big);
}

static void unwritable_folder_is_an_error(void) {
  dr_bench_data d = made_up();
  char err[512] = "";
  ENSURE(dr_bench_figures(&d, "no_such_folder/deeper", err, sizeof err) != DR_OK);
  ENSURE(strstr(err, "no_such_folder/deeper/bench_height.png") != NULL);
}

int main(void) {
  RUN_TEST(writes_figures_and_csv);
  RUN_TEST(unwritable_folder_is_an_error);
  FcFini();
  return TEST_SUMMARY();
}
