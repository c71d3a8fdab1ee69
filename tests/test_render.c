/* test_render.c: headless renderer on a synthetic quadcopter. Needs a working EGL
 * (Mesa llvmpipe is enough); without one the test fails rather than skips, because
 * every droprig report relies on these images. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "dr_test.h"
#include "render.h"

#define W 160
#define H 120
#define PI 3.14159265358979323846

/* part classes, each with a distinct saturated hue (deg) */
enum { C_HUB, C_ARM, C_MOTOR, C_GEAR, C_STAGE, C_BATTERY, N_CLASS };
static const char *class_name[N_CLASS] = {"hub", "arm", "motor", "gear", "stage", "battery"};
static const float class_rgb[N_CLASS][3] = {
    {0.90f, 0.10f, 0.10f}, /* hub: red, hue 0 */
    {0.10f, 0.80f, 0.10f}, /* arm: green, hue 120 */
    {0.10f, 0.20f, 0.90f}, /* motor: blue, hue ~232 */
    {0.90f, 0.85f, 0.10f}, /* gear: yellow, hue ~56 */
    {0.10f, 0.80f, 0.85f}, /* stage: cyan, hue ~184 */
    {0.85f, 0.10f, 0.85f}, /* battery: magenta, hue 300 */
};
static const float class_hue[N_CLASS] = {0.0f, 120.0f, 232.0f, 56.0f, 184.0f, 300.0f};

static void prim_add(dr_render_scene *s, int shape, int cls, int body, float hx, float hy, float hz, float px, float py,
                     float pz, float yaw_deg) {
  dr_render_prim *p = &s->prims[s->n_prims++];
  double a = yaw_deg * PI / 360.0;
  memset(p, 0, sizeof *p);
  p->shape = shape;
  p->half[0] = hx; p->half[1] = hy; p->half[2] = hz;
  memcpy(p->rgb, class_rgb[cls], sizeof p->rgb);
  p->body = body;
  p->pos[0] = px; p->pos[1] = py; p->pos[2] = pz;
  p->quat[2] = (float)sin(a);
  p->quat[3] = (float)cos(a);
}

/* 0.36 m X quad (body 0) and the release stage plate (body 1) */
static void scene_build(dr_render_scene *s) {
  int k;
  memset(s, 0, sizeof *s);
  s->n_bodies = 2;
  s->ground_z = 0.0f;
  s->grid_spacing = 0.5f;
  prim_add(s, DR_PRIM_BOX, C_HUB, 0, 0.045f, 0.045f, 0.018f, 0, 0, 0, 0);
  for (k = 0; k < 4; k++) {
    float ang = 45.0f + 90.0f * (float)k, c = (float)cos(ang * PI / 180.0), sn = (float)sin(ang * PI / 180.0);
    prim_add(s, DR_PRIM_BOX, C_ARM, 0, 0.075f, 0.011f, 0.008f, 0.10f * c, 0.10f * sn, 0, ang);
    prim_add(s, DR_PRIM_CYLINDER, C_MOTOR, 0, 0.02f, 0, 0.015f, 0.17f * c, 0.17f * sn, 0.018f, 0);
    prim_add(s, DR_PRIM_BOX, C_GEAR, 0, 0.01f, 0.01f, 0.045f, 0.05f * c, 0.05f * sn, -0.06f, 0);
  }
  prim_add(s, DR_PRIM_BOX, C_BATTERY, 0, 0.05f, 0.022f, 0.015f, 0, 0, 0.033f, 0);
  prim_add(s, DR_PRIM_BOX, C_STAGE, 1, 0.07f, 0.07f, 0.008f, 0, 0, 0, 0);
}

static void pose_set(dr_render_frame *f, int body, double x, double y, double z, double roll_deg) {
  double a = roll_deg * PI / 360.0;
  f->body_pos[body][0] = x; f->body_pos[body][1] = y; f->body_pos[body][2] = z;
  f->body_quat[body][0] = sin(a); f->body_quat[body][1] = 0; f->body_quat[body][2] = 0; f->body_quat[body][3] = cos(a);
}

/* released, 20 m up, stage still just above */
static void frame_high(dr_render_frame *f) {
  memset(f, 0, sizeof *f);
  f->t = 0.1;
  pose_set(f, 0, 0, 0, 20.0, 0);
  pose_set(f, 1, 0, 0, 20.2, 0);
  f->height = 20.0;
}

/* landing on one side, 25 deg roll, resting on the two low gear legs (contacts at their tips) */
static void frame_impact(dr_render_frame *f) {
  const double roll = 25.0 * PI / 180.0, x0 = 0.3, y0 = 0.2, leg_z = -0.105; /* m, leg tip in the body frame */
  int k;
  memset(f, 0, sizeof *f);
  f->t = 1.98;
  /* lowest tips are the legs at 225 and 315 deg (body y < 0); lift the body so they touch z = 0 */
  f->height = -(-0.05 * sin(PI / 4) * sin(roll) + leg_z * cos(roll));
  pose_set(f, 0, x0, y0, f->height, 25.0);
  pose_set(f, 1, 0, 0, 20.2, 0);
  f->n_contacts = 2;
  for (k = 0; k < 2; k++) {
    double ang = (225.0 + 90.0 * k) * PI / 180.0, bx = 0.05 * cos(ang), by = 0.05 * sin(ang);
    f->contact_pos[k][0] = (float)(x0 + bx);
    f->contact_pos[k][1] = (float)(y0 + by * cos(roll) - leg_z * sin(roll));
    f->contact_pos[k][2] = (float)(f->height + by * sin(roll) + leg_z * cos(roll));
  }
  f->contact_force[0] = 400.0f;
  f->contact_force[1] = 1600.0f;
  f->tilt_deg = 25.0;
}

static dr_render *open_or_fail(int w, int h) {
  char err[512] = "";
  dr_render *r = NULL;
  int rc = dr_render_open(w, h, &r, err, sizeof err);
  if (rc) fprintf(stderr, "dr_render_open: %s\n", err);
  ENSURE(rc == 0 && r != NULL);
  return r;
}

static int draw(dr_render *r, const dr_render_scene *s, const dr_render_frame *f, const dr_render_camera *cam,
                unsigned char *rgb) {
  char err[512] = "";
  int rc = dr_render_draw(r, s, f, cam, rgb, err, sizeof err);
  if (rc) fprintf(stderr, "dr_render_draw: %s\n", err);
  ENSURE(rc == 0);
  return rc;
}

/* hue (deg) and saturation of an 8-bit pixel */
static void hue_sat(const unsigned char *p, double *hue, double *sat, double *val) {
  double r = p[0] / 255.0, g = p[1] / 255.0, b = p[2] / 255.0;
  double mx = fmax(r, fmax(g, b)), mn = fmin(r, fmin(g, b)), d = mx - mn, h;
  *val = mx;
  *sat = mx > 0 ? d / mx : 0;
  if (d <= 0) h = 0;
  else if (mx == r) h = 60.0 * fmod((g - b) / d + 6.0, 6.0);
  else if (mx == g) h = 60.0 * ((b - r) / d + 2.0);
  else h = 60.0 * ((r - g) / d + 4.0);
  *hue = h;
}

/* pixels whose hue is within 12 deg of the class hue, saturated and not dark */
static int count_hue(const unsigned char *rgb, int w, int h, float hue) {
  int i, n = 0;
  for (i = 0; i < w * h; i++) {
    double hh, s, v, dh;
    hue_sat(rgb + 3 * i, &hh, &s, &v);
    dh = fabs(hh - hue);
    if (dh > 180) dh = 360 - dh;
    if (s > 0.6 && v > 0.2 && dh < 12.0) n++;
  }
  return n;
}

static int count_exact(const unsigned char *rgb, int w, int h, const float c[3], int tol) {
  int i, n = 0;
  for (i = 0; i < w * h; i++) {
    const unsigned char *p = rgb + 3 * i;
    if (abs(p[0] - (int)(c[0] * 255 + 0.5f)) <= tol && abs(p[1] - (int)(c[1] * 255 + 0.5f)) <= tol &&
        abs(p[2] - (int)(c[2] * 255 + 0.5f)) <= tol)
      n++;
  }
  return n;
}

static double mean_abs_diff(const unsigned char *a, const unsigned char *b, size_t n) {
  double s = 0;
  size_t i;
  for (i = 0; i < n; i++) s += abs((int)a[i] - (int)b[i]);
  return s / (double)n;
}

static void test_backend(void) {
  dr_render *r = open_or_fail(W, H);
  int w = 0, h = 0;
  if (!r) return;
  fprintf(stderr, "   backend: %s\n", dr_render_backend(r));
  ENSURE(strstr(dr_render_backend(r), "EGL") != NULL);
  dr_render_size(r, &w, &h);
  ENSURE(w == W && h == H);
  dr_render_close(r);
}

/* lit image: every part class shows up with its hue; PNG round trip is lossless */
static void test_classes_lit_and_png(void) {
  static dr_render_scene s;
  dr_render_frame f;
  dr_render_camera cam;
  unsigned char rgb[W * H * 3], *back = NULL;
  char err[512] = "";
  int k, w = 0, h = 0;
  dr_render *r = open_or_fail(W, H);
  if (!r) return;
  scene_build(&s);
  frame_high(&f);
  cam = dr_render_follow_camera(&s, &f, 1.0f);
  if (!draw(r, &s, &f, &cam, rgb)) {
    for (k = 0; k < N_CLASS; k++) {
      int n = count_hue(rgb, W, H, class_hue[k]);
      fprintf(stderr, "   lit %-8s %4d px\n", class_name[k], n);
      ENSURE(n >= 8);
    }
    ENSURE(dr_png_write("render_high.png", W, H, rgb, err, sizeof err) == 0);
    ENSURE(dr_png_read("render_high.png", &w, &h, &back, err, sizeof err) == 0);
    ENSURE(w == W && h == H);
    ENSURE(back && memcmp(back, rgb, sizeof rgb) == 0);
    free(back);
  }
  dr_render_close(r);
}

/* unlit image: the exact class colours are present (interior pixels are not shaded) */
static void test_classes_unlit(void) {
  static dr_render_scene s;
  dr_render_frame f;
  dr_render_camera cam;
  unsigned char rgb[W * H * 3];
  int k;
  dr_render *r = open_or_fail(W, H);
  if (!r) return;
  scene_build(&s);
  s.unlit = 1;
  s.no_overlay = 1;
  frame_high(&f);
  cam = dr_render_follow_camera(&s, &f, 1.0f);
  if (!draw(r, &s, &f, &cam, rgb))
    for (k = 0; k < N_CLASS; k++) {
      int n = count_exact(rgb, W, H, class_rgb[k], 2);
      fprintf(stderr, "   unlit %-8s %4d px\n", class_name[k], n);
      ENSURE(n >= 4);
    }
  dr_render_close(r);
}

/* frame.hidden leaves a prim out (a leg once broken); alpha < 1 draws it translucent (props):
   the hub's exact colour vanishes in both, and the translucent hub still changes the image */
static void test_hidden_and_translucent(void) {
  static dr_render_scene s;
  dr_render_frame f;
  dr_render_camera cam;
  static unsigned char a[W * H * 3], b[W * H * 3], c[W * H * 3];
  dr_render *r = open_or_fail(W, H);
  if (!r) return;
  scene_build(&s);
  s.unlit = 1;
  s.no_overlay = 1;
  s.no_shadow = 1;
  frame_high(&f);
  cam = dr_render_follow_camera(&s, &f, 1.0f);
  if (!draw(r, &s, &f, &cam, a)) {
    int n0 = count_exact(a, W, H, class_rgb[C_HUB], 2);
    f.hidden = 1ull; /* prim 0: the hub */
    int n1 = draw(r, &s, &f, &cam, b) ? -1 : count_exact(b, W, H, class_rgb[C_HUB], 2);
    f.hidden = 0;
    s.prims[0].alpha = 0.3f;
    int n2 = draw(r, &s, &f, &cam, c) ? -1 : count_exact(c, W, H, class_rgb[C_HUB], 2);
    fprintf(stderr, "   hub px: opaque %d, hidden %d, alpha 0.3 %d; |translucent - hidden| %.2f\n", n0, n1, n2,
            mean_abs_diff(c, b, sizeof b));
    ENSURE(n0 >= 20 && n1 == 0 && n2 == 0);
    ENSURE(mean_abs_diff(c, b, sizeof b) > 0.05 && mean_abs_diff(c, a, sizeof a) > 0.05);
  }
  dr_render_close(r);
}

/* high vs impact pose differ; impact shows the contact markers and is mostly ground */
static void test_poses_differ(void) {
  static dr_render_scene s;
  dr_render_frame fh, fi;
  unsigned char a[W * H * 3], b[W * H * 3];
  char err[512] = "";
  float c_hi[3];
  double mad;
  dr_render *r = open_or_fail(W, H);
  if (!r) return;
  scene_build(&s);
  frame_high(&fh);
  frame_impact(&fi);
  if (!draw(r, &s, &fh, NULL, a) && !draw(r, &s, &fi, NULL, b)) {
    mad = mean_abs_diff(a, b, sizeof a);
    fprintf(stderr, "   mean |high - impact| = %.1f / 255\n", mad);
    ENSURE(mad > 8.0);
    ENSURE(dr_png_write("render_impact.png", W, H, b, err, sizeof err) == 0);
    /* the 1600 N marker is orange-red on the ramp: its hue shows only in the impact image */
    dr_render_force_color(1600.0f, c_hi);
    {
      unsigned char c8[3] = {(unsigned char)(c_hi[0] * 255), (unsigned char)(c_hi[1] * 255),
                             (unsigned char)(c_hi[2] * 255)};
      double hh, ss, vv;
      hue_sat(c8, &hh, &ss, &vv);
      ENSURE(count_hue(b, W, H, (float)hh) > count_hue(a, W, H, (float)hh));
    }
  }
  dr_render_close(r);
}

static void test_force_ramp(void) {
  float c[3];
  dr_render_force_color(0.0f, c);
  ENSURE(c[2] > 0.9f && c[0] < 0.2f && c[1] < 0.2f); /* blue */
  dr_render_force_color(0.5f * DR_RENDER_FORCE_MAX, c);
  ENSURE(c[0] > 0.9f && c[1] > 0.8f && c[2] < 0.2f); /* yellow */
  dr_render_force_color(5.0f * DR_RENDER_FORCE_MAX, c);
  ENSURE(c[0] > 0.9f && c[1] < 0.15f && c[2] < 0.15f); /* red, clamped */
  dr_render_force_color(DR_RENDER_FORCE_MAX / 3.0f, c);
  ENSURE(c[1] > 0.9f && c[0] < 0.2f && c[2] < 0.2f); /* green between blue and yellow, not grey */
  dr_render_force_color(-10.0f, c);
  ENSURE(c[2] > 0.9f);
}

static void test_follow_camera(void) {
  static dr_render_scene s;
  dr_render_frame f;
  dr_render_camera c;
  scene_build(&s);
  s.ground_z = 1.0f;
  frame_high(&f);
  c = dr_render_follow_camera(&s, &f, 0.0f);
  ENSURE_NEAR(c.target[2], 20.0, 1e-5);
  ENSURE_NEAR(c.distance, 1.5, 1e-6);
  f.body_pos[0][2] = 0.95; /* slightly into the ground */
  c = dr_render_follow_camera(&s, &f, 2.0f);
  ENSURE_NEAR(c.target[2], 1.15, 1e-5);
  ENSURE_NEAR(c.target[0], 0.0, 1e-6);
  ENSURE_NEAR(c.distance, 2.0, 1e-6);
}

static void test_overlay(void) {
  static unsigned char img[64 * 32 * 3];
  const unsigned char ink[3] = {255, 0, 0};
  int i, changed = 0, outside = 0, tw, th;
  memset(img, 0, sizeof img);
  dr_overlay_text_size("t 1.5", 2, &tw, &th);
  ENSURE(tw == (5 * DR_OVERLAY_CELL_W - 1) * 2 && th == (DR_OVERLAY_CELL_H - 1) * 2);
  dr_overlay_text(img, 64, 32, 3, 4, 2, ink, "t 1.5");
  for (i = 0; i < 64 * 32; i++)
    if (img[3 * i]) {
      int x = i % 64, y = i / 64;
      changed++;
      if (x < 3 || x >= 3 + tw || y < 4 || y >= 4 + th) outside++;
    }
  ENSURE(changed > 40);
  ENSURE(outside == 0);
  /* clipping: text hanging off every edge must not crash or wrap */
  dr_overlay_text(img, 64, 32, -7, -5, 3, ink, "clip\nme");
  dr_overlay_text(img, 64, 32, 60, 28, 3, ink, "x");
}

static void test_overlay_on_render(void) {
  static dr_render_scene s;
  dr_render_frame f;
  unsigned char a[W * H * 3], b[W * H * 3];
  dr_render *r = open_or_fail(W, H);
  if (!r) return;
  scene_build(&s);
  frame_high(&f);
  s.no_overlay = 1;
  if (!draw(r, &s, &f, NULL, a)) {
    s.no_overlay = 0;
    if (!draw(r, &s, &f, NULL, b)) ENSURE(mean_abs_diff(a, b, sizeof a) > 0.5);
  }
  dr_render_close(r);
}

static void test_filmstrip(void) {
  static dr_render_scene s;
  dr_render_frame f[3];
  static unsigned char img[3][W * H * 3];
  const unsigned char *imgs[3] = {img[0], img[1], img[2]};
  const char *caps[3] = {"t 0.10 s", NULL, "impact t 1.98 s, a caption far too long for its tile"};
  unsigned char *back = NULL;
  char err[512] = "";
  int w = 0, h = 0;
  dr_render *r = open_or_fail(W, H);
  if (!r) return;
  scene_build(&s);
  frame_high(&f[0]);
  frame_high(&f[1]);
  f[1].t = 1.0;
  pose_set(&f[1], 0, 0, 0, 8.0, 10.0);
  frame_impact(&f[2]);
  if (!draw(r, &s, &f[0], NULL, img[0]) && !draw(r, &s, &f[1], NULL, img[1]) && !draw(r, &s, &f[2], NULL, img[2])) {
    ENSURE(dr_filmstrip_write("render_filmstrip.png", W, H, 3, imgs, caps, 2, err, sizeof err) == 0);
    ENSURE(dr_png_read("render_filmstrip.png", &w, &h, &back, err, sizeof err) == 0);
    ENSURE(w == 2 * W && h == 2 * H); /* 3 tiles in 2 columns: 2 rows */
    free(back);
    ENSURE(dr_filmstrip_write("render_filmstrip_row.png", W, H, 3, imgs, NULL, 3, err, sizeof err) == 0);
    ENSURE(dr_png_read("render_filmstrip_row.png", &w, &h, &back, err, sizeof err) == 0);
    ENSURE(w == 3 * W && h == H);
    free(back);
  }
  dr_render_close(r);
}

static void test_errors(void) {
  static dr_render_scene s;
  dr_render_frame f;
  unsigned char rgb[W * H * 3], *back = NULL;
  char err[512] = "";
  int w, h;
  dr_render *r = NULL;
  ENSURE(dr_render_open(0, 10, &r, err, sizeof err) != 0 && r == NULL && strstr(err, "size") != NULL);
  r = open_or_fail(W, H);
  if (r) {
    scene_build(&s);
    frame_high(&f);
    s.prims[3].body = 5;
    err[0] = '\0';
    ENSURE(dr_render_draw(r, &s, &f, NULL, rgb, err, sizeof err) != 0);
    ENSURE(strstr(err, "prim 3") != NULL);
    scene_build(&s);
    f.body_pos[0][2] = NAN;
    err[0] = '\0';
    ENSURE(dr_render_draw(r, &s, &f, NULL, rgb, err, sizeof err) != 0 && strstr(err, "not finite") != NULL);
    dr_render_close(r);
  }
  err[0] = '\0';
  ENSURE(dr_png_read("no/such/file.png", &w, &h, &back, err, sizeof err) != 0 && back == NULL && err[0] != '\0');
  ENSURE(dr_png_write("no/such/dir/x.png", W, H, rgb, err, sizeof err) != 0);
  dr_render_close(NULL);
}

/* two renderers alive at once; closing one must not break the other (shared EGL display) */
static void test_two_renderers(void) {
  static dr_render_scene s;
  dr_render_frame f;
  unsigned char small[64 * 48 * 3], big[W * H * 3];
  dr_render *a = open_or_fail(64, 48), *b = open_or_fail(W, H);
  scene_build(&s);
  frame_impact(&f);
  if (a && b) {
    draw(a, &s, &f, NULL, small);
    draw(b, &s, &f, NULL, big);
    dr_render_close(a);
    a = NULL;
    draw(b, &s, &f, NULL, big);
  }
  dr_render_close(a);
  dr_render_close(b);
}

int main(void) {
  RUN_TEST(test_backend);
  RUN_TEST(test_classes_lit_and_png);
  RUN_TEST(test_classes_unlit);
  RUN_TEST(test_poses_differ);
  RUN_TEST(test_hidden_and_translucent);
  RUN_TEST(test_force_ramp);
  RUN_TEST(test_follow_camera);
  RUN_TEST(test_overlay);
  RUN_TEST(test_overlay_on_render);
  RUN_TEST(test_filmstrip);
  RUN_TEST(test_errors);
  RUN_TEST(test_two_renderers);
  return TEST_SUMMARY();
}
