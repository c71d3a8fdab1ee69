/* cmd_render.c: `droprig render`: one trial rendered headless (EGL) to PNG frames, a filmstrip
 * contact sheet (src/film/render_trial.c) and optionally an MP4 (ffmpeg). */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>

#include <droprig/trial.h>

#include "cli.h"
#include "render.h"
#include "render_campaign.h"
#include "render_trial.h"

extern char **environ;

#define R_MIN_SIZE 16
#define R_MAX_SIZE 8192
#define R_MAX_FPS_INT 1000
#define R_MAX_FPS ((double)R_MAX_FPS_INT)

#define STR_(x) #x
#define STR(x) STR_(x)
enum { O_FPS = 256, O_SIZE, O_CAMERA, O_MP4, O_FORCE, O_SEED, O_INDEX, O_TRIAL };

static const dr_cli_opt render_opts[] = {
    DR_CLI_OPT_CONFIG_F("scenario file (default: built-in defaults = config/rig/quad7.yaml)", DR_OPT_INARGS),
    {DR_O_SET, 's', "set", "KEY=VAL", "override a key (repeatable); `droprig config --keys` lists them", DR_OPT_MANY | DR_OPT_INARGS},
    {O_TRIAL, 0, "trial", "I",
     "with OUT.h5: render trial I (0-based index) of a campaign file instead:\nits stored scenario (config_resolved), "
     "that trial's sampled dispersions\n(and device half when paired) and the campaign seed, as `droprig\ncampaign` ran it; "
     "the original YAML files are not needed", DR_OPT_INARGS},
    {'o', 'o', "output", "DIR", "output directory, created if missing (required)", DR_OPT_INARGS},
    {O_FPS, 0, "fps", "F", "frames per second of simulated time (default 30; at most 1/sim.dt and " STR(R_MAX_FPS_INT) ")", 0},
    {O_SIZE, 0, "size", "WxH", "image size in pixels (default 640x480; " STR(R_MIN_SIZE) ".." STR(R_MAX_SIZE) " each)", 0},
    {O_CAMERA, 0, "camera", "follow|side|fixed",
     "follow (default): follows the vehicle; side: fixed, the whole fall\nfrom the ground to the release height in view with a "
     "height scale\non the left; fixed: at the impact point, looking at where it lands", 0},
    {O_MP4, 0, "mp4", NULL,
     "also write DIR/drop.mp4 with ffmpeg (must be on PATH):\nffmpeg -y -framerate F -i frame_%04d.png -pix_fmt yuv420p drop.mp4", 0},
    {O_FORCE, 0, "force", NULL,
     "replace an earlier render in DIR (its frame_NNNN.png, filmstrip.png\nand drop.mp4 are deleted first); without it an "
     "earlier render is an error", 0},
    {O_SEED, 0, "seed", "S", "random streams of the trial (noise, gusts), as for `droprig trial`\n(with -c only; a campaign trial uses the campaign's)", 0},
    {O_INDEX, 0, "index", "I", "random streams of the trial, with --seed (-c only)", 0},
    {0, 0, NULL, NULL, NULL, 0}};

const dr_cli_cmd dr_cli_render_cmd = {
    "render", "render a trial headless (EGL) to PNG frames",
    "(-c FILE.yaml [--set KEY=VAL ...] | OUT.h5 --trial I) -o DIR",
    "Runs one drop and renders it headless (EGL, no window system; Mesa llvmpipe is enough).\n"
    "A frame is captured every 1/fps s of simulated time from release (t = 0) to the end of the\n"
    "run (sim.after_contact after first contact), plus one extra frame at the exact physics\n"
    "(sub-)step of first contact, inserted in time order.\n",
    render_opts,
    "Output in DIR:\n"
    "  frame_NNNN.png      4-digit sequence from 0000. Parts coloured by class: hub teal, arms\n"
    "                      black, motors red-orange, landing gear magenta, stage guide and\n"
    "                      carriages blue, battery yellow. Ground grid (0.5 m) at the ground\n"
    "                      height with the vehicle's vertical shadow. Contact points as spheres\n"
    "                      coloured by force (|impulse| / physics step): blue 0 N .. green ..\n"
    "                      yellow .. red at the trial's peak contact force (found by a first,\n"
    "                      unrendered run; the colour bar shows it). Overlay: t (s since release), h (m,\n"
    "                      lowest point above the ground), tilt (deg), contacts and peak force;\n"
    "                      the first-contact frame also names the part class that hit first.\n"
    "                      The camera follows the vehicle (kept above the ground so the impact\n"
    "                      is framed) and looks along the axis of the release tilt or spin, so\n"
    "                      the tumble is seen side-on.\n"
    "  filmstrip.png       contact sheet of " STR(DR_RTRIAL_NKEY) " key frames in " STR(DR_RTRIAL_COLS)
    " columns chosen by event: release,\n"
    "                      mid-fall, first contact (HIT with the part class), the peak contact\n"
    "                      force, the top of the bounce and the rest (last frame); the other\n"
    "                      tiles split the largest gaps between them. Captions: frame number,\n"
    "                      t, tilt or the event's value.\n"
    "  drop.mp4            with --mp4 only.\n\n"
    "Exit status: 0 ok; 1 the run or rendering failed (no EGL device: the renderer's message),\n"
    "or --mp4 was asked for and could not be made (ffmpeg missing or failed; the frames and the\n"
    "filmstrip are written all the same); 2 bad options, config or DIR (including an earlier\n"
    "render in DIR without --force), detected before anything is written.\n",
    "droprig render -c config/tumble.yaml -o frames --mp4\n"
    "droprig render smoke.h5 --trial 3 -o frames3 --camera side --fps 60"};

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

int dr_cmd_render(int argc, char **argv) {
  dr_cli_scenario sc = {0};
  const char *outdir = NULL, *h5 = NULL;
  double fps = 30.0;
  int w = 640, h = 480, mp4 = 0, force = 0, have_trial = 0, have_seed = 0, have_index = 0, camera = DR_RTRIAL_CAM_FOLLOW;
  unsigned long long seed = 1, index = 0, trial = 0;
  dr_cli_parser p;
  dr_cli_parser_init(&p, &dr_cli_render_cmd, argc, argv);
  for (int id; (id = dr_cli_next(&p)) != DR_CLI_END;) {
    const char *v = p.val;
    int sr = dr_cli_scenario_opt(&sc, "render", id, v);
    if (sr < 0) return DR_EXIT_USAGE;
    if (sr) continue;
    switch (id) {
      case DR_CLI_HELP: return DR_EXIT_OK;
      case DR_CLI_BAD: return DR_EXIT_USAGE;
      case DR_CLI_ARG:
        if (h5) {
          fprintf(stderr, "droprig render: unexpected argument '%s' (one campaign file at most)\n", v);
          return DR_EXIT_USAGE;
        }
        h5 = v;
        break;
      case 'o': outdir = v; break;
      case O_FPS: {
        char *end;
        fps = strtod(v, &end);
        if (end == v || *end || !(fps > 0) || fps > R_MAX_FPS) {
          fprintf(stderr, "droprig render: option '--fps': value '%s' is not a number in (0, %g]\n", v, R_MAX_FPS);
          return DR_EXIT_USAGE;
        }
        break;
      }
      case O_SIZE:
        if (parse_size(v, &w, &h) != 0) {
          fprintf(stderr, "droprig render: option '--size': value '%s' is not WIDTHxHEIGHT with each in %d..%d (e.g. 640x480)\n",
                  v, R_MIN_SIZE, R_MAX_SIZE);
          return DR_EXIT_USAGE;
        }
        break;
      case O_CAMERA:
        if ((camera = dr_render_camera_parse(v)) < 0) {
          fprintf(stderr, "droprig render: option '--camera': value '%s' is not follow, side or fixed\n", v);
          return DR_EXIT_USAGE;
        }
        break;
      case O_MP4: mp4 = 1; break;
      case O_FORCE: force = 1; break;
      case O_SEED:
        if (dr_cli_parse_u64("render", "--seed", v, &seed)) return DR_EXIT_USAGE;
        have_seed = 1;
        break;
      case O_INDEX:
        if (dr_cli_parse_u64("render", "--index", v, &index)) return DR_EXIT_USAGE;
        have_index = 1;
        break;
      case O_TRIAL:
        if (dr_cli_parse_u64("render", "--trial", v, &trial)) return DR_EXIT_USAGE;
        have_trial = 1;
        break;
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
  char src_buf[1200], err[9000];
  if (h5) {
    if (have_seed || have_index) {
      fprintf(stderr, "droprig render: --seed/--index come from the campaign file with OUT.h5 --trial I\n");
      return DR_EXIT_USAGE;
    }
    /* trial I as the campaign ran it: the stored base scenario (config_resolved), the
       dispersions and seed (campaign_resolved), draw and device half of index I */
    if (dr_cli_load_campaign_trial(h5, trial, &spec, &seed, &index, err, sizeof err) != 0) {
      fprintf(stderr, "droprig render: %s\n", err);
      return DR_EXIT_USAGE;
    }
    snprintf(src_buf, sizeof src_buf, "%s trial %llu", h5, trial);
  } else {
    int rc = dr_cli_refuse_campaign_file("render", sc.config);
    if (!rc) rc = dr_cli_load_trial_spec(&sc, &spec);
    if (rc) return rc;
  }
  const char *src = h5 ? src_buf : sc.config ? sc.config : "(defaults)";
  dr_render_trial_opts ro = {.width = w, .height = h, .fps = fps, .dir = outdir, .keep_frames = 1, .force = force,
                             .camera = camera};
  dr_render_trial_info *info = malloc(sizeof *info);
  if (!info) {
    fprintf(stderr, "droprig render: out of memory\n");
    return DR_EXIT_FAIL;
  }
  int status = dr_render_trial(&spec, seed, index, src, &ro, info, err, sizeof err);
  if (info->nonfinite)
    fprintf(stderr, "droprig render: %d frame(s) left out: the state was not finite (status %s)\n", info->nonfinite,
            dr_status_names[info->res.status]);
  if (info->truncated)
    fprintf(stderr, "droprig render: stopped at %d frames (frame_9999.png): lower --fps or sim.duration\n",
            DR_RTRIAL_MAX_FRAMES);
  if (status != DR_EXIT_OK) {
    fprintf(stderr, "droprig render: %s\n", err);
    free(info);
    return status;
  }
  const dr_result *res = &info->res;
  printf("droprig render: %d frames %dx%d at %g fps, t 0 .. %.3f s, status %s -> %s/frame_0000.png .. frame_%04d.png\n",
         info->nframes, w, h, fps, res->sim_time, dr_status_names[res->status], outdir, info->nframes - 1);
  printf("  scenario          %s: release %.3f m, roll %.3f pitch %.3f yaw %.3f deg, seed %llu index %llu\n", src,
         spec.release_height, spec.release_roll, spec.release_pitch, spec.release_yaw, seed, index);
  if (info->contact_frame >= 0)
    printf("  first contact     t %.4f s (%s, tilt %.1f deg) -> frame_%04d.png\n", res->fall_time,
           dr_contact_part_names[res->first_contact_part], res->tilt_at_impact, info->contact_frame);
  else printf("  first contact     none\n");
  printf("  filmstrip         %s (events: %s)\n", info->filmstrip, info->events);
  printf("  camera            %s; contact colour bar 0 .. %.0f N (the trial's peak contact force)\n",
         dr_render_camera_names[camera], info->force_max > 0 ? info->force_max : (double)DR_RENDER_FORCE_MAX);
  printf("  renderer          %s\n", info->backend);
  if (info->truncated) status = DR_EXIT_FAIL;
  if (mp4) {
    if (make_mp4(outdir, fps, w, h, err, sizeof err) != 0) {
      fprintf(stderr, "droprig render: %s (frames and filmstrip are written)\n", err);
      status = DR_EXIT_FAIL;
    } else printf("  video             %s/drop.mp4\n", outdir);
  }
  free(info);
  return status;
}
