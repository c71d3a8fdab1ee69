/* render_trial.c: one trial run and rendered headless: frame capture during the run (an
 * observer of dr_trial_run), the key-frame choice and the filmstrip, the output folder guard. */
#define _POSIX_C_SOURCE 200809L
#include "render_trial.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>

#include "render.h"
#include "render_scene.h"
#include "rig.h"
#include "trial.h"

/* ---------- capture observer ---------- */

typedef struct frame_info {
  double t, tilt_deg;
  double height;   /* m, lowest point above the ground */
  double force;    /* N, largest contact-point force in the frame */
  int contact;     /* the first-contact frame */
  int peak;        /* the frame of the (sub-)step with the trial's peak contact force */
} frame_info;

const char *const dr_render_camera_names[DR_RTRIAL_NCAM] = {"follow", "side", "fixed"};

int dr_render_camera_parse(const char *name) {
  for (int i = 0; i < DR_RTRIAL_NCAM; i++)
    if (!strcmp(name, dr_render_camera_names[i])) return i;
  return -1;
}

typedef struct capture {
  const dr_model *m;
  dr_render *r;
  dr_render_scene scene;
  int w, h;
  double fps;
  long next_k;        /* next frame time index: t_k = k / fps */
  double last_h;      /* s, length of the last physics (sub-)step */
  float azimuth, distance;
  int contact_frame;  /* index of the first-contact frame, -1 = none */
  int contact_taken;  /* the first-contact (sub-)step has been seen */
  int first_class;    /* part class of first contact */
  long peak_nsub;     /* physics step (dr_state.nsub) of the peak contact force, -1 = none */
  int peak_taken;
  int rested;         /* the run ended at rest (the last tile says "rest", else "end") */
  int n, cap, max_frames;
  frame_info *info;
  unsigned char **mem; /* frames held in memory (no dir), else NULL */
  unsigned char *rgb;
  const char *dir;     /* frame files, or NULL */
  const char *label;   /* top-right label, or NULL */
  int camera;          /* DR_RTRIAL_CAM_* */
  float release[3];    /* m, body 0 at release (side camera) */
  float top;           /* m, highest point of the vehicle at release */
  float impact[3];     /* m, body 0 at first contact (fixed camera) */
  int failed, truncated, nonfinite;
  char err[1024];
} capture;

static void frame_path(char *buf, size_t n, const char *dir, int k) { snprintf(buf, n, "%s/frame_%04d.png", dir, k); }

/* room for frame c->n; 0 or -1 (out of memory, c->err) */
static int grow(capture *c) {
  if (c->n < c->cap) return 0;
  int nc = c->cap ? 2 * c->cap : 256;
  frame_info *ni = realloc(c->info, (size_t)nc * sizeof *ni);
  if (ni) c->info = ni;
  unsigned char **nm = NULL;
  if (ni && !c->dir && (nm = realloc(c->mem, (size_t)nc * sizeof *nm))) c->mem = nm;
  if (!ni || (!c->dir && !nm)) {
    snprintf(c->err, sizeof c->err, "out of memory");
    return -1;
  }
  c->cap = nc;
  return 0;
}

/* the caller's label at the top right: twice the overlay text size when that fits in 45 % of
   the width, black on a light box */
static void draw_label(capture *c) {
  static const unsigned char ink[3] = {0, 0, 0}, paper[3] = {255, 255, 255};
  double px = 1.3 * dr_overlay_px(c->h);
  int tw, th;
  dr_overlay_label_size(c->label, px, 1, &tw, &th);
  if (tw > c->w * 45 / 100) {
    px = dr_overlay_px(c->h);
    dr_overlay_label_size(c->label, px, 1, &tw, &th);
  }
  int pad = (int)ceil(px / 4), x = c->w - tw - 2 * pad;
  dr_overlay_box(c->rgb, c->w, c->h, x, 0, tw + 2 * pad, th + 2 * pad, paper, 0.8f);
  dr_overlay_label(c->rgb, c->w, c->h, x + pad, pad, px, 1, ink, c->label);
}

/* side camera: height above the ground, ticks in 1-2-5 steps (about five in view) along the left
   edge at their projected heights */
static void draw_height_scale(capture *c, const dr_render_camera *cam, float ground_z) {
  static const unsigned char ink[3] = {20, 20, 24}, paper[3] = {255, 255, 255};
  double view = 2.0 * cam->distance * tan(cam->fov_deg * 3.14159265358979 / 360.0); /* m in view, vertically */
  double step = pow(10.0, floor(log10(view / 5.0)));
  if (view / step > 25) step *= 5;
  else if (view / step > 10) step *= 2;
  double lo = fmax(0.0, floor((cam->target[2] - ground_z - 0.6 * view) / step) * step);
  double hi = cam->target[2] - ground_z + 0.6 * view;
  double px = 0.9 * dr_overlay_px(c->h);
  for (double z = lo; z <= hi + 1e-9; z += step) {
    float p[3] = {cam->target[0], cam->target[1], ground_z + (float)z}, x, y;
    if (dr_render_project(cam, c->w, c->h, p, &x, &y) != 0 || y < 0 || y >= c->h) continue;
    char t[32];
    int tw, th;
    snprintf(t, sizeof t, "%g m", z);
    dr_overlay_label_size(t, px, 0, &tw, &th);
    if (y - th - 1 > 4.5 * dr_overlay_px(c->h)) { /* below the HUD text */
      dr_overlay_box(c->rgb, c->w, c->h, 0, (int)y, 12, 1, ink, 1.0f);
      dr_overlay_box(c->rgb, c->w, c->h, 0, (int)y - th - 1, tw + 2, th, paper, 0.6f);
      dr_overlay_label(c->rgb, c->w, c->h, 1, (int)y - th - 1, px, 0, ink, t);
    }
  }
}

/* the camera of frame f for the capture's mode */
static dr_render_camera frame_camera(const capture *c, const dr_render_frame *f, const dr_render_scene *scene) {
  dr_render_camera cam = dr_render_follow_camera(scene, f, c->distance);
  cam.azimuth_deg = c->azimuth;
  if (c->camera == DR_RTRIAL_CAM_SIDE) {
    /* from the side, about level with the vehicle, which fills most of the view height: follows
       its height down (the ground enters the view near impact), the height scale at the left */
    double reach = c->m->reach > 0 ? c->m->reach : 0.3;
    cam.target[0] = (float)f->body_pos[0][0];
    cam.target[1] = (float)f->body_pos[0][1];
    cam.target[2] = (float)fmax(f->body_pos[0][2], scene->ground_z + 0.6 * reach);
    cam.elevation_deg = 8.0f; /* a little above: a level vehicle seen exactly edge-on is a line */
    cam.distance = (float)(1.5 * reach / tan(cam.fov_deg * 3.14159265358979 / 360.0));
  } else if (c->camera == DR_RTRIAL_CAM_FIXED) {
    /* at the impact point, the ground and the last metres of the fall in view */
    cam.target[0] = c->impact[0];
    cam.target[1] = c->impact[1];
    cam.target[2] = scene->ground_z + 0.4f;
    cam.elevation_deg = 12.0f;
    cam.distance = (float)fmax(2.5, 10.0 * c->m->reach);
  }
  return cam;
}

/* kind: 0 a frame time, 1 the first-contact step, 2 the peak-force step, 3 both */
static void capture_frame(capture *c, const dr_state *s, double t, double h, int kind) {
  int is_contact = kind & 1;
  if (c->failed || c->truncated) return;
  for (int b = 0; b < DR_NBODY; b++)
    for (int i = 0; i < 4; i++)
      if (!isfinite(s->quat[b][i]) || (i < 3 && !isfinite(s->pos[b][i]))) {
        c->nonfinite++; /* numerical blow-up (status nan): nothing to draw */
        return;
      }
  if (c->n >= c->max_frames) {
    c->truncated = 1;
    return;
  }
  dr_render_frame f;
  dr_render_frame_from_state(c->m, s, t, h, &f);
  f.hidden = dr_render_frame_hidden(&c->scene, s->gear_broken);
  dr_render_camera cam;
  if (isfinite(s->ground_z)) {
    cam = frame_camera(c, &f, &c->scene);
  } else {
    /* vacuum: no ground to frame; the grid (a visual reference only) stays 20 m below */
    double zlow = f.body_pos[0][2] - 20.0;
    c->scene.ground_z = (float)(zlow < 0.0 ? zlow : 0.0);
    cam = dr_render_follow_camera(&c->scene, &f, c->distance);
    for (int i = 0; i < 3; i++) cam.target[i] = (float)f.body_pos[0][i];
  }
  if (!isfinite(s->ground_z)) cam.azimuth_deg = c->azimuth;
  if (dr_render_draw(c->r, &c->scene, &f, &cam, c->rgb, c->err, sizeof c->err) != 0) {
    c->failed = 1;
    return;
  }
  if (c->camera == DR_RTRIAL_CAM_SIDE && isfinite(s->ground_z)) {
    draw_height_scale(c, &cam, c->scene.ground_z);
  }
  if (is_contact && c->first_class >= 0 && c->first_class < DR_NCLASS) {
    /* name the part that hit, under the renderer's overlay (4 lines) */
    static const unsigned char ink[3] = {150, 0, 0}, paper[3] = {255, 255, 255};
    char text[64];
    double px = dr_overlay_px(c->h);
    int tw, th, hud_h, pad = (int)ceil(px / 4);
    dr_overlay_label_size("t\nh\ntilt\ncontacts", px, 0, NULL, &hud_h); /* the renderer's 4 HUD lines */
    int y = hud_h + 3 * pad;
    snprintf(text, sizeof text, "FIRST CONTACT: %s", dr_class_names[c->first_class]);
    dr_overlay_label_size(text, px, 1, &tw, &th);
    dr_overlay_box(c->rgb, c->w, c->h, 0, y, tw + 2 * pad, th + 2 * pad, paper, 0.75f);
    dr_overlay_label(c->rgb, c->w, c->h, pad, y + pad, px, 1, ink, text);
  }
  if (c->label && c->label[0]) draw_label(c);
  if (c->dir) {
    char path[4200];
    frame_path(path, sizeof path, c->dir, c->n);
    if (dr_png_write(path, c->w, c->h, c->rgb, c->err, sizeof c->err) != 0) {
      c->failed = 1;
      return;
    }
  }
  if (grow(c) != 0) {
    c->failed = 1;
    return;
  }
  if (!c->dir) {
    size_t bytes = (size_t)c->w * (size_t)c->h * 3;
    if (!(c->mem[c->n] = malloc(bytes))) {
      snprintf(c->err, sizeof c->err, "out of memory for frame %d", c->n);
      c->failed = 1;
      return;
    }
    memcpy(c->mem[c->n], c->rgb, bytes);
  }
  c->info[c->n].t = t;
  c->info[c->n].tilt_deg = f.tilt_deg;
  c->info[c->n].height = f.height;
  c->info[c->n].force = 0.0;
  for (int i = 0; i < f.n_contacts; i++) c->info[c->n].force = fmax(c->info[c->n].force, f.contact_force[i]);
  c->info[c->n].contact = is_contact;
  c->info[c->n].peak = (kind & 2) != 0;
  if (is_contact) c->contact_frame = c->n;
  c->n++;
}

static void cap_step(void *user, const dr_model *m, const dr_state *s) {
  capture *c = user;
  /* the step nearest a frame time (steps are at most 1/fps long) */
  if (s->t >= (double)c->next_k / c->fps - 0.5 * m->dt) {
    capture_frame(c, s, s->t, s->nsub > 0 ? c->last_h : 0.0, 0);
    c->next_k = (long)floor(s->t * c->fps + 0.5) + 1;
  } else if (s->done && c->n > 0 && s->t > c->info[c->n - 1].t + 0.5 * m->dt) {
    /* the end of the run (at rest) when it falls between two frame times */
    capture_frame(c, s, s->t, s->nsub > 0 ? c->last_h : 0.0, 0);
  }
}

static void cap_substep(void *user, const dr_model *m, const dr_state *s, double h) {
  capture *c = user;
  (void)m;
  c->last_h = h;
  int peak = c->peak_nsub >= 0 && s->nsub == c->peak_nsub && !c->peak_taken;
  if (s->contact_seen && !c->contact_taken) {
    c->first_class = s->first_class;
    c->contact_taken = 1; /* once, even if the capture fails or is truncated */
    c->peak_taken |= peak;
    capture_frame(c, s, s->t + h, h, 1 | (peak ? 2 : 0)); /* s->t is advanced after this hook */
  } else if (peak) {
    /* the instant of the peak contact force, which falls between frame times */
    c->peak_taken = 1;
    capture_frame(c, s, s->t + h, h, 2);
  }
}

static void capture_free(capture *c) {
  if (c->mem)
    for (int i = 0; i < c->n; i++) free(c->mem[i]);
  free(c->mem);
  free(c->info);
  free(c->rgb);
  dr_render_close(c->r);
}

/* ---------- first, unrendered run: peak contact force, release and impact points ---------- */

typedef struct prepass {
  int started, contact;
  float release[3], top, impact[3];
  double force_max; /* N */
  long peak_nsub;   /* dr_state.nsub of the step with force_max */
} prepass;

static void pre_step(void *user, const dr_model *m, const dr_state *s) {
  prepass *p = user;
  if (p->started) return;
  dr_render_frame f;
  dr_render_frame_from_state(m, s, s->t, 0.0, &f);
  for (int i = 0; i < 3; i++) p->release[i] = (float)f.body_pos[0][i];
  p->top = (float)(f.body_pos[0][2] + m->reach);
  p->started = 1;
}

static void pre_substep(void *user, const dr_model *m, const dr_state *s, double h) {
  prepass *p = user;
  if (!s->contact_seen) return;
  dr_render_frame f;
  dr_render_frame_from_state(m, s, s->t + h, h, &f);
  for (int i = 0; i < f.n_contacts; i++)
    if (f.contact_force[i] > p->force_max) {
      p->force_max = f.contact_force[i];
      p->peak_nsub = s->nsub;
    }
  if (!p->contact) {
    for (int i = 0; i < 3; i++) p->impact[i] = (float)f.body_pos[0][i];
    p->contact = 1;
  }
}

/* ---------- filmstrip ---------- */

enum { EV_NONE, EV_RELEASE, EV_MIDFALL, EV_CONTACT, EV_PEAK, EV_BOUNCE, EV_REST, EV_END };
static const char *const event_names[] = {"", "release", "mid-fall", "HIT", "peak", "bounce", "rest", "end"};

/* key frames by event: release, mid-fall, first contact, the peak contact force, the top of
   the bounce, the rest (last frame); then the remaining tiles split the largest gaps (in
   frames) between chosen ones. keys increasing, ev[k] the event of keys[k] (EV_NONE for a
   filler). Returns the count. */
static int pick_keys_events(const frame_info *info, int n, int contact, int rested, int *keys, int *ev) {
  int k = 0;
  if (n <= DR_RTRIAL_NKEY) {
    for (int i = 0; i < n; i++) keys[k++] = i;
  }
  int cand[6] = {-1, -1, -1, -1, -1, -1};
  cand[0] = 0;
  cand[5] = n - 1;
  if (contact > 0) {
    double tm = 0.5 * info[contact].t, best = 1e300;
    for (int i = 1; i < contact; i++)
      if (fabs(info[i].t - tm) < best) {
        best = fabs(info[i].t - tm);
        cand[1] = i;
      }
  }
  if (contact >= 0) {
    cand[2] = contact;
    double fm = 0.0, hm = 0.0;
    for (int i = contact; i < n; i++)
      if (info[i].peak) cand[3] = i; /* the frame rendered at the peak instant */
    for (int i = contact; i < n && cand[3] < 0; i++)
      if (info[i].force > fm) {
        fm = info[i].force;
        cand[3] = i;
      }
    /* the bounce: the highest point after the vehicle has touched and left the ground */
    int left = -1;
    for (int i = contact + 1; i < n && left < 0; i++)
      if (info[i].height > 0.005) left = i;
    for (int i = left > 0 ? left : n; i < n; i++)
      if (info[i].height > hm) {
        hm = info[i].height;
        cand[4] = i;
      }
  }
  const int evs[6] = {EV_RELEASE, EV_MIDFALL, EV_CONTACT, EV_PEAK, EV_BOUNCE, rested ? EV_REST : EV_END};
  if (n > DR_RTRIAL_NKEY) {
    for (int j = 0; j < 6; j++) {
      if (cand[j] < 0) continue;
      int dup = 0;
      for (int i = 0; i < k; i++) dup |= keys[i] == cand[j];
      if (!dup) keys[k++] = cand[j];
    }
    for (int i = 1; i < k; i++) /* sort */
      for (int j = i; j > 0 && keys[j - 1] > keys[j]; j--) {
        int x = keys[j];
        keys[j] = keys[j - 1];
        keys[j - 1] = x;
      }
    while (k < DR_RTRIAL_NKEY) { /* split the largest gap */
      int gi = -1, gap = 1;
      for (int i = 0; i + 1 < k; i++)
        if (keys[i + 1] - keys[i] > gap) {
          gap = keys[i + 1] - keys[i];
          gi = i;
        }
      if (gi < 0) break;
      int mid = keys[gi] + gap / 2;
      for (int j = k; j > gi + 1; j--) keys[j] = keys[j - 1];
      keys[gi + 1] = mid;
      k++;
    }
  }
  for (int i = 0; i < k; i++) {
    ev[i] = EV_NONE;
    for (int j = 0; j < 6; j++)
      if (cand[j] == keys[i] && ev[i] == EV_NONE) ev[i] = evs[j];
  }
  return k;
}

static int write_filmstrip(const capture *c, const char *path, char *events, size_t evlen, char *err, size_t errlen) {
  int keys[DR_RTRIAL_NKEY], ev[DR_RTRIAL_NKEY], rc = 0;
  int nk = pick_keys_events(c->info, c->n, c->contact_frame, c->rested, keys, ev);
  size_t used = 0;
  events[0] = '\0';
  for (int i = 0; i < nk; i++)
    if (ev[i] != EV_NONE && used < evlen) {
      int w = snprintf(events + used, evlen - used, "%s%s %d", used ? ", " : "", event_names[ev[i]], keys[i]);
      if (w > 0) used += (size_t)w;
    }
  unsigned char *img[DR_RTRIAL_NKEY] = {0};
  const unsigned char *tiles[DR_RTRIAL_NKEY] = {0};
  char cap_text[DR_RTRIAL_NKEY][96];
  const char *caps[DR_RTRIAL_NKEY];
  for (int i = 0; i < nk && !rc; i++) {
    if (c->mem) tiles[i] = c->mem[keys[i]];
    else {
      char fp[4200];
      int w, h;
      frame_path(fp, sizeof fp, c->dir, keys[i]);
      if (dr_png_read(fp, &w, &h, &img[i], err, errlen) != 0) rc = -1;
      else if (w != c->w || h != c->h) {
        snprintf(err, errlen, "%s: %dx%d, expected %dx%d", fp, w, h, c->w, c->h);
        rc = -1;
      }
      tiles[i] = img[i];
    }
    const frame_info *fi = &c->info[keys[i]];
    if (fi->contact)
      snprintf(cap_text[i], sizeof cap_text[i], "#%d %.3fs %.0fdeg HIT %s%s", keys[i], fi->t, fi->tilt_deg,
               c->first_class >= 0 && c->first_class < DR_NCLASS ? dr_class_names[c->first_class] : "",
               fi->peak ? " (peak)" : "");
    else if (ev[i] == EV_PEAK)
      snprintf(cap_text[i], sizeof cap_text[i], "#%d %.3fs peak %.1f kN", keys[i], fi->t, fi->force / 1000.0);
    else if (ev[i] == EV_BOUNCE)
      snprintf(cap_text[i], sizeof cap_text[i], "#%d %.3fs bounce %.0f mm", keys[i], fi->t, 1000.0 * fi->height);
    else if (ev[i] != EV_NONE)
      snprintf(cap_text[i], sizeof cap_text[i], "#%d %.3fs %.0fdeg %s", keys[i], fi->t, fi->tilt_deg, event_names[ev[i]]);
    else snprintf(cap_text[i], sizeof cap_text[i], "#%d %.3fs %.0fdeg", keys[i], fi->t, fi->tilt_deg);
    caps[i] = cap_text[i];
  }
  if (!rc) rc = dr_filmstrip_write(path, c->w, c->h, nk, tiles, caps, DR_RTRIAL_COLS, err, errlen);
  for (int i = 0; i < nk; i++) free(img[i]);
  return rc;
}

/* ---------- output directory ---------- */

static int is_frame_name(const char *n) {
  /* frame_DDDD.png */
  if (strlen(n) != 14 || strncmp(n, "frame_", 6) || strcmp(n + 10, ".png")) return 0;
  for (int i = 6; i < 10; i++)
    if (n[i] < '0' || n[i] > '9') return 0;
  return 1;
}

static int is_render_output(const char *n) {
  return is_frame_name(n) || !strcmp(n, "filmstrip.png") || !strcmp(n, "drop.mp4");
}

/* 1 when dir holds render output (first such name in found), 0 none, -1 error */
static int dir_has_render(const char *dir, char *found, size_t n, char *err, size_t errlen) {
  DIR *d = opendir(dir);
  if (!d) {
    snprintf(err, errlen, "%s: cannot list: %s", dir, strerror(errno));
    return -1;
  }
  struct dirent *e;
  int any = 0;
  while ((e = readdir(d)))
    if (is_render_output(e->d_name)) {
      if (!any) snprintf(found, n, "%s", e->d_name);
      any = 1;
    }
  closedir(d);
  return any;
}

static int dir_clear_render(const char *dir, char *err, size_t errlen) {
  DIR *d = opendir(dir);
  if (!d) {
    snprintf(err, errlen, "%s: cannot list: %s", dir, strerror(errno));
    return -1;
  }
  struct dirent *e;
  int rc = 0;
  while ((e = readdir(d)))
    if (is_render_output(e->d_name)) {
      char p[4200];
      snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
      if (remove(p) != 0 && !rc) {
        snprintf(err, errlen, "%s: cannot remove: %s", p, strerror(errno));
        rc = -1;
      }
    }
  closedir(d);
  return rc;
}

/* mkdir -p */
static int make_dirs(const char *dir, char *err, size_t errlen) {
  char p[4096];
  size_t n = strlen(dir);
  if (n == 0 || n >= sizeof p) {
    snprintf(err, errlen, "output directory name is empty or too long");
    return -1;
  }
  memcpy(p, dir, n + 1);
  for (size_t i = 1; i <= n; i++) {
    if (p[i] != '/' && p[i] != '\0') continue;
    char keep = p[i];
    p[i] = '\0';
    if (mkdir(p, 0777) != 0 && errno != EEXIST) {
      snprintf(err, errlen, "%s: cannot create directory: %s", p, strerror(errno));
      return -1;
    }
    p[i] = keep;
  }
  struct stat st;
  if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode)) {
    snprintf(err, errlen, "%s: not a directory", dir);
    return -1;
  }
  return 0;
}

/* the output directory before the renderer is opened: an earlier render is not replaced
   without force. 0 or DR_FILM_BAD_INPUT with err. */
static int check_dir(const dr_render_trial_opts *o, char *err, size_t errlen) {
  struct stat st;
  if (stat(o->dir, &st) != 0) return 0;
  if (!S_ISDIR(st.st_mode)) {
    snprintf(err, errlen, "-o %s: exists and is not a directory", o->dir);
    return DR_FILM_BAD_INPUT;
  }
  char found[300], e2[8500];
  int has = dir_has_render(o->dir, found, sizeof found, e2, sizeof e2);
  if (has < 0) {
    snprintf(err, errlen, "%s", e2);
    return DR_FILM_BAD_INPUT;
  }
  if (has && !o->force) {
    snprintf(err, errlen, "-o %s already holds a render (%s); use --force to replace it, or another DIR", o->dir,
             found);
    return DR_FILM_BAD_INPUT;
  }
  return 0;
}

/* ---------- the run ---------- */

static dr_rc render_model(const dr_model *model, unsigned long long seed, unsigned long long index,
                          const dr_render_trial_opts *o, capture *cap, dr_render_trial_info *info, char *err,
                          size_t errlen) {
  int w = o->width, h = o->height;
  if (o->fps > 1.0 / model->dt * (1 + 1e-9)) {
    snprintf(err, errlen, "--fps %g is faster than the simulation steps (1/sim.dt = %g per s)", o->fps,
             1.0 / model->dt);
    return DR_FILM_BAD_INPUT;
  }
  if (o->keep_frames) {
    int rc = check_dir(o, err, errlen);
    if (rc) return rc;
  }
  /* the renderer before anything is written: no EGL device is a failure, not bad input */
  char e2[8500];
  if (dr_render_open(w, h, &cap->r, e2, sizeof e2) != 0) {
    snprintf(err, errlen, "cannot open the headless renderer: %s", e2);
    info->no_renderer = 1;
    return DR_FILM_FAIL;
  }
  snprintf(info->backend, sizeof info->backend, "%s", dr_render_backend(cap->r));
  if (o->keep_frames) {
    if (make_dirs(o->dir, e2, sizeof e2) != 0) {
      snprintf(err, errlen, "-o %s", e2);
      return DR_FILM_BAD_INPUT;
    }
    if (o->force && dir_clear_render(o->dir, e2, sizeof e2) != 0) {
      snprintf(err, errlen, "--force: %s", e2);
      return DR_FILM_FAIL;
    }
  }
  size_t frame_bytes = (size_t)w * (size_t)h * 3;
  cap->m = model;
  cap->w = w;
  cap->h = h;
  cap->fps = o->fps;
  cap->dir = o->keep_frames ? o->dir : NULL;
  cap->label = o->label;
  cap->max_frames = DR_RTRIAL_MAX_FRAMES;
  if (!o->keep_frames && DR_RTRIAL_MEM_LIMIT / frame_bytes < (size_t)cap->max_frames)
    cap->max_frames = (int)(DR_RTRIAL_MEM_LIMIT / frame_bytes);
  cap->contact_frame = -1;
  cap->first_class = -1;
  cap->azimuth = dr_render_release_azimuth(model);
  /* about 4 vehicle radii: the vehicle fills about 40 % of the view height */
  cap->distance = (float)fmax(0.5, 4.0 * model->reach);
  if (!(cap->rgb = malloc(frame_bytes))) {
    snprintf(err, errlen, "out of memory for %dx%d images", w, h);
    return DR_FILM_FAIL;
  }
  if (dr_render_scene_from_model(model, 0.0, &cap->scene, err, errlen) != 0) return DR_FILM_FAIL;
  /* a first run without frames (deterministic: the same trial): the colour bar's top and the
     points the side and fixed cameras frame */
  prepass pre = {0};
  pre.peak_nsub = -1;
  dr_observer pobs = {&pre, pre_step, pre_substep};
  if (dr_trial_run(model, seed, index, &info->res, &pobs, err, errlen) != 0) return DR_FILM_FAIL;
  info->force_max = pre.force_max;
  if (pre.force_max > 0) cap->scene.force_max = (float)pre.force_max;
  cap->peak_nsub = pre.force_max > 0 ? pre.peak_nsub : -1;
  cap->rested = info->res.rested == 1;
  cap->camera = o->camera;
  memcpy(cap->release, pre.release, sizeof cap->release);
  cap->top = pre.top;
  memcpy(cap->impact, pre.contact ? pre.impact : pre.release, sizeof cap->impact);
  if (!pre.contact) cap->impact[2] = 0.0f;
  dr_observer obs = {cap, cap_step, cap_substep};
  if (dr_trial_run(model, seed, index, &info->res, &obs, err, errlen) != 0) return DR_FILM_FAIL;
  info->nframes = cap->n;
  info->contact_frame = cap->contact_frame;
  info->nonfinite = cap->nonfinite;
  info->truncated = cap->truncated;
  if (cap->failed) {
    snprintf(err, errlen, "frame %d: %s", cap->n, cap->err);
    return DR_FILM_FAIL;
  }
  if (cap->n == 0) {
    snprintf(err, errlen, "no frame captured");
    return DR_FILM_FAIL;
  }
  if (o->filmstrip) snprintf(info->filmstrip, sizeof info->filmstrip, "%s", o->filmstrip);
  else snprintf(info->filmstrip, sizeof info->filmstrip, "%s/filmstrip.png", o->dir);
  if (write_filmstrip(cap, info->filmstrip, info->events, sizeof info->events, e2, sizeof e2) != 0) {
    snprintf(err, errlen, "filmstrip: %s", e2);
    return DR_FILM_FAIL;
  }
  return DR_FILM_OK;
}

dr_rc dr_render_trial(const dr_spec *spec, unsigned long long seed, unsigned long long index, const char *src,
                      const dr_render_trial_opts *o, dr_render_trial_info *info, char *err, size_t errlen) {
  memset(info, 0, sizeof *info);
  info->contact_frame = -1;
  if (o->keep_frames ? !o->dir || !o->dir[0] : !o->filmstrip || !o->filmstrip[0]) {
    snprintf(err, errlen, "%s: no output %s given", src, o->keep_frames ? "directory" : "filmstrip path");
    return DR_FILM_BAD_INPUT;
  }
  dr_model *model = malloc(sizeof *model);
  capture *cap = calloc(1, sizeof *cap);
  dr_rc status;
  if (!model || !cap) {
    snprintf(err, errlen, "out of memory");
    status = DR_FILM_FAIL;
  } else if (dr_model_build(spec, model, err, errlen) != 0) {
    char inner[4096];
    snprintf(inner, sizeof inner, "%s", err);
    snprintf(err, errlen, "%s: %s", src, inner);
    status = DR_FILM_BAD_INPUT;
  } else {
    status = render_model(model, seed, index, o, cap, info, err, errlen);
  }
  if (cap) capture_free(cap);
  free(cap);
  free(model);
  return status;
}
