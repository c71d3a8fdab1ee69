/* cmd_render.c: `droprig render`: one trial rendered headless (EGL) to PNG frames, a filmstrip
 * contact sheet and optionally an MP4 (ffmpeg). */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include "campaign.h"
#include "cli.h"
#include "config.h"
#include "render.h"
#include "render_scene.h"
#include "result.h"
#include "rig.h"
#include "trial.h"

extern char **environ;

#define R_MAX_FRAMES 10000   /* frame_0000 .. frame_9999 */
#define R_NKEY 12            /* filmstrip tiles */
#define R_NKEY_PRE 3         /* of which at least this many before first contact */
#define R_FILMSTRIP_COLS 4
#define R_MIN_SIZE 16
#define R_MAX_SIZE 8192
#define R_MAX_FPS 1000.0

static void render_help(void) {
  printf(
      "usage: droprig render (-c FILE.yaml [--set key=value ...] | OUT.h5 --trial I) -o DIR\n"
      "                      [--fps 30] [--size 640x480] [--mp4] [--force] [--seed S] [--index I]\n\n"
      "Runs one drop and renders it headless (EGL, no window system; Mesa llvmpipe is enough).\n"
      "A frame is captured every 1/fps s of simulated time from release (t = 0) to the end of the\n"
      "run (sim.after_contact after first contact), plus one extra frame at the exact physics\n"
      "(sub-)step of first contact, inserted in time order.\n\n"
      "  -c, --config FILE   scenario file (default: built-in defaults = config/rig/quad7.yaml)\n"
      "  -s, --set KEY=VAL   override a key (repeatable); `droprig config --keys` lists them\n"
      "  OUT.h5 --trial I    render trial I (0-based index) of a campaign file instead: its stored\n"
      "                      scenario (config_resolved), that trial's sampled dispersions (and\n"
      "                      device half when paired) and the campaign seed, as `droprig campaign`\n"
      "                      ran it; the original YAML files are not needed\n"
      "  -o, --output DIR    output directory, created if missing (required)\n"
      "  --fps F             frames per second of simulated time (default 30; at most 1/sim.dt and %g)\n"
      "  --size WxH          image size in pixels (default 640x480; %d..%d each)\n"
      "  --mp4               also write DIR/drop.mp4 with ffmpeg (must be on PATH):\n"
      "                      ffmpeg -y -framerate F -i frame_%%04d.png -pix_fmt yuv420p drop.mp4\n"
      "  --force             replace an earlier render in DIR (its frame_NNNN.png, filmstrip.png\n"
      "                      and drop.mp4 are deleted first); without it an earlier render is an error\n"
      "  --seed S, --index I random streams of the trial (noise, gusts), as for `droprig trial`\n"
      "                      (with -c only; a campaign trial uses the campaign's)\n\n"
      "Output in DIR:\n"
      "  frame_NNNN.png      4-digit sequence from 0000. Parts coloured by class: hub teal, arms\n"
      "                      black, motors red-orange, landing gear magenta, stage guide and\n"
      "                      carriages blue, battery yellow. Ground grid (0.5 m) at the ground\n"
      "                      height with the vehicle's vertical shadow. Contact points as spheres\n"
      "                      coloured by force (|impulse| / physics step): blue 0 N .. green ..\n"
      "                      yellow %.0f N .. red >= %.0f N. Overlay: t (s since release), h (m,\n"
      "                      lowest point above the ground), tilt (deg), contacts and peak force;\n"
      "                      the first-contact frame also names the part class that hit first.\n"
      "                      The camera follows the vehicle (kept above the ground so the impact\n"
      "                      is framed) and looks along the axis of the release tilt or spin, so\n"
      "                      the tumble is seen side-on.\n"
      "  filmstrip.png       contact sheet of %d key frames in %d columns: release, the fall (3\n"
      "                      frames, up to 7 when the vehicle tumbles in the air), the first-\n"
      "                      contact frame (always), and the frames after it (denser just\n"
      "                      after the impact); captions: frame number, t, tilt, and HIT with the\n"
      "                      part class on the first-contact frame.\n"
      "  drop.mp4            with --mp4 only.\n\n"
      "Exit status: 0 ok; 1 the run or rendering failed (no EGL device: the renderer's message),\n"
      "or --mp4 was asked for and could not be made (ffmpeg missing or failed; the frames and the\n"
      "filmstrip are written all the same); 2 bad options, config or DIR (including an earlier\n"
      "render in DIR without --force), detected before anything is written.\n",
      R_MAX_FPS, R_MIN_SIZE, R_MAX_SIZE, (double)DR_RENDER_FORCE_MAX / 2, (double)DR_RENDER_FORCE_MAX, R_NKEY,
      R_FILMSTRIP_COLS);
}

/* ---------- capture observer ---------- */

typedef struct frame_info {
  double t, tilt_deg;
  int contact; /* the first-contact frame */
} frame_info;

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
  int n, cap;
  frame_info *info;
  unsigned char *rgb;
  const char *dir;
  int failed, truncated, nonfinite;
  char err[1024];
} capture;

static void frame_path(char *buf, size_t n, const char *dir, int k) { snprintf(buf, n, "%s/frame_%04d.png", dir, k); }

static void capture_frame(capture *c, const dr_state *s, double t, double h, int is_contact) {
  if (c->failed || c->truncated) return;
  for (int b = 0; b < DR_NBODY; b++)
    for (int i = 0; i < 4; i++)
      if (!isfinite(s->quat[b][i]) || (i < 3 && !isfinite(s->pos[b][i]))) {
        c->nonfinite++; /* numerical blow-up (status nan): nothing to draw */
        return;
      }
  if (c->n >= R_MAX_FRAMES) {
    c->truncated = 1;
    return;
  }
  dr_render_frame f;
  dr_render_frame_from_state(c->m, s, t, h, &f);
  dr_render_camera cam;
  if (isfinite(s->ground_z)) {
    cam = dr_render_follow_camera(&c->scene, &f, c->distance);
  } else {
    /* vacuum: no ground to frame; the grid (a visual reference only) stays 20 m below */
    double zlow = f.body_pos[0][2] - 20.0;
    c->scene.ground_z = (float)(zlow < 0.0 ? zlow : 0.0);
    cam = dr_render_follow_camera(&c->scene, &f, c->distance);
    for (int i = 0; i < 3; i++) cam.target[i] = (float)f.body_pos[0][i];
  }
  cam.azimuth_deg = c->azimuth;
  if (dr_render_draw(c->r, &c->scene, &f, &cam, c->rgb, c->err, sizeof c->err) != 0) {
    c->failed = 1;
    return;
  }
  if (is_contact && c->first_class >= 0 && c->first_class < DR_NCLASS) {
    /* name the part that hit, under the renderer's overlay (4 lines) */
    static const unsigned char ink[3] = {150, 0, 0}, paper[3] = {255, 255, 255};
    char text[64];
    int scale = c->h / 240 > 1 ? c->h / 240 : 1, tw, th, pad = 2 * scale;
    int y = 4 * DR_OVERLAY_CELL_H * scale + 3 * pad;
    snprintf(text, sizeof text, "FIRST CONTACT: %s", dr_class_names[c->first_class]);
    dr_overlay_text_size(text, scale, &tw, &th);
    dr_overlay_box(c->rgb, c->w, c->h, 0, y, tw + 2 * pad, th + 2 * pad, paper, 0.75f);
    dr_overlay_text(c->rgb, c->w, c->h, pad, y + pad, scale, ink, text);
  }
  char path[4200];
  frame_path(path, sizeof path, c->dir, c->n);
  if (dr_png_write(path, c->w, c->h, c->rgb, c->err, sizeof c->err) != 0) {
    c->failed = 1;
    return;
  }
  if (c->n >= c->cap) {
    int nc = c->cap ? 2 * c->cap : 256;
    frame_info *ni = realloc(c->info, (size_t)nc * sizeof *ni);
    if (!ni) {
      snprintf(c->err, sizeof c->err, "out of memory");
      c->failed = 1;
      return;
    }
    c->info = ni;
    c->cap = nc;
  }
  c->info[c->n].t = t;
  c->info[c->n].tilt_deg = f.tilt_deg;
  c->info[c->n].contact = is_contact;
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
  if (s->contact_seen && !c->contact_taken) {
    c->first_class = s->first_class;
    c->contact_taken = 1; /* once, even if the capture fails or is truncated */
    capture_frame(c, s, s->t + h, h, 1); /* s->t is advanced after this hook */
  }
}

/* ---------- filmstrip ---------- */

/* indices of the key frames, increasing; returns their count. Before first contact: the
   release, the last frame before it and frames between, more of them (up to 7) when the
   vehicle tumbles in the fall (one per 45 deg of tilt change); the rest after it. */
static int pick_keys(const frame_info *info, int n, int contact, int *keys) {
  int k = 0, want_pre = R_NKEY_PRE;
  if (contact > 0) {
    double var = 0;
    for (int i = 1; i < contact; i++) var += fabs(info[i].tilt_deg - info[i - 1].tilt_deg);
    want_pre += (int)fmin(4.0, floor(var / 45.0));
  }
  if (n <= R_NKEY) {
    for (int i = 0; i < n; i++) keys[k++] = i;
    return k;
  }
  if (contact < 0) {
    for (int j = 0; j < R_NKEY; j++) keys[k++] = (int)floor((double)j * (n - 1) / (R_NKEY - 1) + 0.5);
    return k;
  }
  int pre_avail = contact, post_avail = n - 1 - contact;
  int npre = pre_avail < want_pre ? pre_avail : want_pre;
  int npost = R_NKEY - 1 - npre;
  if (npost > post_avail) npost = post_avail;
  npre = R_NKEY - 1 - npost;
  if (npre > pre_avail) npre = pre_avail;
  if (npre == 1) keys[k++] = 0;
  else
    for (int j = 0; j < npre; j++) keys[k++] = (int)floor((double)j * (contact - 1) / (npre - 1) + 0.5);
  keys[k++] = contact;
  int prev = contact;
  for (int j = 1; j <= npost; j++) {
    /* denser just after the impact, ending at the last frame */
    int idx = contact + (int)floor(post_avail * pow((double)j / npost, 1.5) + 0.5);
    if (idx <= prev) idx = prev + 1;
    keys[k++] = idx;
    prev = idx;
  }
  return k;
}

static int write_filmstrip(const capture *c, const char *path, char *err, size_t errlen) {
  int keys[R_NKEY], nk = pick_keys(c->info, c->n, c->contact_frame, keys), rc = 0;
  unsigned char *img[R_NKEY] = {0};
  char cap_text[R_NKEY][96];
  const char *caps[R_NKEY];
  for (int i = 0; i < nk && !rc; i++) {
    char fp[4200];
    int w, h;
    frame_path(fp, sizeof fp, c->dir, keys[i]);
    if (dr_png_read(fp, &w, &h, &img[i], err, errlen) != 0) rc = -1;
    else if (w != c->w || h != c->h) {
      snprintf(err, errlen, "%s: %dx%d, expected %dx%d", fp, w, h, c->w, c->h);
      rc = -1;
    }
    const frame_info *fi = &c->info[keys[i]];
    if (fi->contact)
      snprintf(cap_text[i], sizeof cap_text[i], "#%d %.3fs %.0fdeg HIT %s", keys[i], fi->t, fi->tilt_deg,
               c->first_class >= 0 && c->first_class < DR_NCLASS ? dr_class_names[c->first_class] : "");
    else snprintf(cap_text[i], sizeof cap_text[i], "#%d %.3fs %.0fdeg", keys[i], fi->t, fi->tilt_deg);
    caps[i] = cap_text[i];
  }
  if (!rc)
    rc = dr_filmstrip_write(path, c->w, c->h, nk, (const unsigned char *const *)img, caps, R_FILMSTRIP_COLS, err,
                            errlen);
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

/* ---------- ffmpeg ---------- */

/* 0 ok; -1 with err (ffmpeg missing or failed) */
static int make_mp4(const char *dir, double fps, int w, int h, char *err, size_t errlen) {
  char rate[32], in[4200], out[4200];
  snprintf(rate, sizeof rate, "%.6g", fps);
  snprintf(in, sizeof in, "%s/frame_%%04d.png", dir);
  snprintf(out, sizeof out, "%s/drop.mp4", dir);
  /* yuv420p needs even dimensions: pad odd sizes by one pixel */
  const char *pad = "pad=ceil(iw/2)*2:ceil(ih/2)*2";
  char *argv[20];
  int a = 0;
  argv[a++] = "ffmpeg";
  argv[a++] = "-nostdin";
  argv[a++] = "-loglevel";
  argv[a++] = "error";
  argv[a++] = "-y";
  argv[a++] = "-framerate";
  argv[a++] = rate;
  argv[a++] = "-i";
  argv[a++] = in;
  if ((w | h) & 1) {
    argv[a++] = "-vf";
    argv[a++] = (char *)pad;
  }
  argv[a++] = "-pix_fmt";
  argv[a++] = "yuv420p";
  argv[a++] = out;
  argv[a] = NULL;
  pid_t pid;
  fflush(stdout);
  fflush(stderr);
  int rc = posix_spawnp(&pid, "ffmpeg", NULL, NULL, argv, environ);
  if (rc != 0) {
    if (rc == ENOENT) snprintf(err, errlen, "--mp4: ffmpeg is not on PATH; install ffmpeg or leave out --mp4");
    else snprintf(err, errlen, "--mp4: cannot run ffmpeg: %s", strerror(rc));
    return -1;
  }
  int status;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) {
      snprintf(err, errlen, "--mp4: waiting for ffmpeg: %s", strerror(errno));
      return -1;
    }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 127) {
    snprintf(err, errlen, "--mp4: ffmpeg is not on PATH; install ffmpeg or leave out --mp4");
    return -1;
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    snprintf(err, errlen, "--mp4: ffmpeg failed (%s %d); %s not written", WIFEXITED(status) ? "exit status" : "signal",
             WIFEXITED(status) ? WEXITSTATUS(status) : WTERMSIG(status), out);
    return -1;
  }
  struct stat st;
  if (stat(out, &st) != 0) {
    snprintf(err, errlen, "--mp4: ffmpeg ran but %s is missing", out);
    return -1;
  }
  return 0;
}

/* ---------- option parsing ---------- */

static int parse_size(const char *v, int *w, int *h) {
  char *end;
  errno = 0;
  long a = strtol(v, &end, 10);
  if (end == v || (*end != 'x' && *end != 'X') || errno) return -1;
  const char *p = end + 1;
  long b = strtol(p, &end, 10);
  if (end == p || *end || errno) return -1;
  if (a < R_MIN_SIZE || a > R_MAX_SIZE || b < R_MIN_SIZE || b > R_MAX_SIZE) return -1;
  *w = (int)a;
  *h = (int)b;
  return 0;
}

static int parse_u64(const char *opt, const char *v, unsigned long long *out) {
  char *end;
  errno = 0;
  if (!v) return -1;
  unsigned long long x = strtoull(v, &end, 10);
  if (*end || end == v || errno || v[0] == '-') {
    fprintf(stderr, "droprig render: option '%s': value '%s' is not a non-negative integer\n", opt, v);
    return -1;
  }
  *out = x;
  return 0;
}

int dr_cmd_render(int argc, char **argv) {
  dr_cli_scenario sc = {0};
  const char *outdir = NULL, *h5 = NULL;
  double fps = 30.0;
  int w = 640, h = 480, mp4 = 0, force = 0, have_trial = 0, have_seed = 0, have_index = 0;
  unsigned long long seed = 1, index = 0, trial = 0;
  for (int i = 1; i < argc; i++) {
    int rc = dr_cli_scenario_arg(&sc, argc, argv, &i);
    if (rc < 0) return DR_EXIT_USAGE;
    if (rc) continue;
    const char *a = argv[i];
    if (dr_cli_is_help(a)) {
      render_help();
      return DR_EXIT_OK;
    } else if (!strcmp(a, "-o") || !strcmp(a, "--output")) {
      if (!(outdir = dr_cli_value(argc, argv, &i))) return DR_EXIT_USAGE;
    } else if (!strcmp(a, "--fps")) {
      const char *v = dr_cli_value(argc, argv, &i);
      char *end;
      if (!v) return DR_EXIT_USAGE;
      fps = strtod(v, &end);
      if (end == v || *end || !(fps > 0) || fps > R_MAX_FPS) {
        fprintf(stderr, "droprig render: option '--fps': value '%s' is not a number in (0, %g]\n", v, R_MAX_FPS);
        return DR_EXIT_USAGE;
      }
    } else if (!strcmp(a, "--size")) {
      const char *v = dr_cli_value(argc, argv, &i);
      if (!v) return DR_EXIT_USAGE;
      if (parse_size(v, &w, &h) != 0) {
        fprintf(stderr, "droprig render: option '--size': value '%s' is not WIDTHxHEIGHT with each in %d..%d (e.g. 640x480)\n",
                v, R_MIN_SIZE, R_MAX_SIZE);
        return DR_EXIT_USAGE;
      }
    } else if (!strcmp(a, "--mp4")) mp4 = 1;
    else if (!strcmp(a, "--force")) force = 1;
    else if (!strcmp(a, "--seed")) {
      if (parse_u64(a, dr_cli_value(argc, argv, &i), &seed)) return DR_EXIT_USAGE;
      have_seed = 1;
    } else if (!strcmp(a, "--index")) {
      if (parse_u64(a, dr_cli_value(argc, argv, &i), &index)) return DR_EXIT_USAGE;
      have_index = 1;
    } else if (!strcmp(a, "--trial")) {
      if (parse_u64(a, dr_cli_value(argc, argv, &i), &trial)) return DR_EXIT_USAGE;
      have_trial = 1;
    } else if (a[0] == '-' && a[1]) {
      fprintf(stderr, "droprig render: unknown option '%s' (droprig render --help)\n", a);
      return DR_EXIT_USAGE;
    } else if (!h5) h5 = a;
    else {
      fprintf(stderr, "droprig render: unexpected argument '%s' (one campaign file at most)\n", a);
      return DR_EXIT_USAGE;
    }
  }
  if (!outdir) {
    fprintf(stderr, "droprig render: -o DIR is required (droprig render --help)\n");
    return DR_EXIT_USAGE;
  }
  if (h5 && (sc.config || sc.nsets)) {
    fprintf(stderr, "droprig render: give either a campaign file (OUT.h5 --trial I) or -c/--set, not both\n");
    return DR_EXIT_USAGE;
  }
  if (have_trial && !h5) {
    fprintf(stderr, "droprig render: --trial needs a campaign file (droprig render OUT.h5 --trial I -o DIR)\n");
    return DR_EXIT_USAGE;
  }
  if (h5 && !have_trial) {
    fprintf(stderr, "droprig render: %s: which trial? add --trial I\n", h5);
    return DR_EXIT_USAGE;
  }

  dr_spec spec;
  char src_buf[1200];
  if (h5) {
    if (have_seed || have_index) {
      fprintf(stderr, "droprig render: --seed/--index come from the campaign file with OUT.h5 --trial I\n");
      return DR_EXIT_USAGE;
    }
    if (access(h5, R_OK) != 0) {
      fprintf(stderr, "droprig render: %s: cannot read: %s\n", h5, strerror(errno));
      return DR_EXIT_USAGE;
    }
    /* trial I as the campaign ran it: the stored base scenario (config_resolved), the
       dispersions and seed (campaign_resolved), draw and device half of index I */
    char cerr[2048];
    dr_campaign *camp = NULL;
    if (dr_campaign_load_stored(h5, &camp, cerr, sizeof cerr) != 0) {
      fprintf(stderr, "droprig render: %s\n", cerr);
      return DR_EXIT_USAGE;
    }
    if (trial >= (unsigned long long)camp->n_trials) {
      fprintf(stderr, "droprig render: %s: --trial %llu is out of range (the campaign has trials 0..%d)\n", h5,
              trial, camp->n_trials - 1);
      dr_campaign_free(camp);
      return DR_EXIT_USAGE;
    }
    if (dr_campaign_trial_spec(camp, (int)trial, &spec, NULL, cerr, sizeof cerr) != 0) {
      fprintf(stderr, "droprig render: %s: %s\n", h5, cerr);
      dr_campaign_free(camp);
      return DR_EXIT_USAGE;
    }
    seed = camp->seed;
    index = trial;
    dr_campaign_free(camp);
    snprintf(src_buf, sizeof src_buf, "%s trial %llu", h5, trial);
  } else {
    int rc = dr_cli_load_spec(&sc, &spec);
    if (rc) return rc;
  }
  const char *src = h5 ? src_buf : sc.config ? sc.config : "(defaults)";
  char err[9000];
  dr_model *model = malloc(sizeof *model);
  capture *cap = calloc(1, sizeof *cap);
  if (!model || !cap) {
    fprintf(stderr, "droprig render: out of memory\n");
    free(model);
    free(cap);
    return DR_EXIT_FAIL;
  }
  int status = DR_EXIT_OK;
  if (dr_model_build(&spec, model, err, sizeof err) != 0) {
    fprintf(stderr, "droprig render: %s: %s\n", src, err);
    status = DR_EXIT_USAGE;
    goto done;
  }
  if (fps > 1.0 / model->dt * (1 + 1e-9)) {
    fprintf(stderr, "droprig render: --fps %g is faster than the simulation steps (1/sim.dt = %g per s)\n", fps,
            1.0 / model->dt);
    status = DR_EXIT_USAGE;
    goto done;
  }
  /* the output directory: an earlier render is not replaced without --force */
  struct stat st;
  int dir_exists = stat(outdir, &st) == 0;
  if (dir_exists && !S_ISDIR(st.st_mode)) {
    fprintf(stderr, "droprig render: -o %s: exists and is not a directory\n", outdir);
    status = DR_EXIT_USAGE;
    goto done;
  }
  if (dir_exists) {
    char found[300];
    int has = dir_has_render(outdir, found, sizeof found, err, sizeof err);
    if (has < 0) {
      fprintf(stderr, "droprig render: %s\n", err);
      status = DR_EXIT_USAGE;
      goto done;
    }
    if (has && !force) {
      fprintf(stderr,
              "droprig render: -o %s already holds a render (%s); use --force to replace it, or another DIR\n",
              outdir, found);
      status = DR_EXIT_USAGE;
      goto done;
    }
  }
  /* the renderer before anything is written: no EGL device is a failure, not bad input */
  if (dr_render_open(w, h, &cap->r, err, sizeof err) != 0) {
    fprintf(stderr, "droprig render: cannot open the headless renderer: %s\n", err);
    status = DR_EXIT_FAIL;
    goto done;
  }
  if (make_dirs(outdir, err, sizeof err) != 0) {
    fprintf(stderr, "droprig render: -o %s\n", err);
    status = DR_EXIT_USAGE;
    goto done;
  }
  if (force && dir_clear_render(outdir, err, sizeof err) != 0) {
    fprintf(stderr, "droprig render: --force: %s\n", err);
    status = DR_EXIT_FAIL;
    goto done;
  }

  cap->m = model;
  cap->w = w;
  cap->h = h;
  cap->fps = fps;
  cap->dir = outdir;
  cap->contact_frame = -1;
  cap->first_class = -1;
  cap->azimuth = dr_render_release_azimuth(model);
  /* about 4 vehicle radii: the vehicle fills about 40 % of the view height */
  cap->distance = (float)fmax(0.5, 4.0 * model->reach);
  cap->rgb = malloc((size_t)w * (size_t)h * 3);
  if (!cap->rgb) {
    fprintf(stderr, "droprig render: out of memory for %dx%d images\n", w, h);
    status = DR_EXIT_FAIL;
    goto done;
  }
  if (dr_render_scene_from_model(model, 0.0, &cap->scene, err, sizeof err) != 0) {
    fprintf(stderr, "droprig render: %s\n", err);
    status = DR_EXIT_FAIL;
    goto done;
  }
  dr_observer obs = {cap, cap_step, cap_substep};
  dr_result res;
  if (dr_trial_run(model, seed, index, &res, &obs, err, sizeof err) != 0) {
    fprintf(stderr, "droprig render: %s\n", err);
    status = DR_EXIT_FAIL;
    goto done;
  }
  if (cap->failed) {
    fprintf(stderr, "droprig render: frame %d: %s\n", cap->n, cap->err);
    status = DR_EXIT_FAIL;
    goto done;
  }
  if (cap->nonfinite)
    fprintf(stderr, "droprig render: %d frame(s) left out: the state was not finite (status %s)\n", cap->nonfinite,
            dr_status_names[res.status]);
  if (cap->truncated)
    fprintf(stderr, "droprig render: stopped at %d frames (frame_9999.png): lower --fps or sim.duration\n",
            R_MAX_FRAMES);
  if (cap->n == 0) {
    fprintf(stderr, "droprig render: no frame captured\n");
    status = DR_EXIT_FAIL;
    goto done;
  }
  char path[4200];
  snprintf(path, sizeof path, "%s/filmstrip.png", outdir);
  if (write_filmstrip(cap, path, err, sizeof err) != 0) {
    fprintf(stderr, "droprig render: filmstrip: %s\n", err);
    status = DR_EXIT_FAIL;
    goto done;
  }
  printf("droprig render: %d frames %dx%d at %g fps, t 0 .. %.3f s, status %s -> %s/frame_0000.png .. frame_%04d.png\n",
         cap->n, w, h, fps, res.sim_time, dr_status_names[res.status], outdir, cap->n - 1);
  printf("  scenario          %s: release %.3f m, roll %.3f pitch %.3f yaw %.3f deg, seed %llu index %llu\n", src,
         spec.release_height, spec.release_roll, spec.release_pitch, spec.release_yaw, seed, index);
  if (cap->contact_frame >= 0)
    printf("  first contact     t %.4f s (%s, tilt %.1f deg) -> frame_%04d.png\n", res.fall_time,
           dr_contact_part_names[res.first_contact_part], res.tilt_at_impact, cap->contact_frame);
  else printf("  first contact     none\n");
  printf("  filmstrip         %s\n", path);
  printf("  renderer          %s\n", dr_render_backend(cap->r));
  if (cap->truncated) status = DR_EXIT_FAIL;
  if (mp4) {
    if (make_mp4(outdir, fps, w, h, err, sizeof err) != 0) {
      fprintf(stderr, "droprig render: %s (frames and filmstrip are written)\n", err);
      status = DR_EXIT_FAIL;
    } else printf("  video             %s/drop.mp4\n", outdir);
  }

done:
  dr_render_close(cap->r);
  free(cap->rgb);
  free(cap->info);
  free(cap);
  free(model);
  return status;
}
