/* render_trial.h: one drop run and rendered headless (EGL) into PNG frames and a filmstrip
 * contact sheet: the work behind `droprig render` and the filmstrips of `droprig report`.
 *
 * A frame is captured every 1/fps s of simulated time from release to the end of the run, plus
 * one at the exact physics (sub-)step of first contact and one at the step of the peak contact
 * force (rendered at that instant, not the nearest frame). The filmstrip holds DR_RTRIAL_NKEY key
 * frames in DR_RTRIAL_COLS columns (cols*w x rows*h px) chosen by event: the release, mid-fall,
 * first contact, the peak contact force, the top of the bounce and the last frame ("rest" when
 * the trial came to rest, else "end"),
 * the other tiles filling the largest gaps between them. The contact colour bar is scaled to
 * the trial's peak contact force (found by a first, unrendered run of the same trial).
 * Messages (err) carry no "droprig render: " prefix.
 *
 * The film library (src/film/) knows the core and the renderer, not campaigns or exit codes. */
#ifndef DR_RENDER_TRIAL_H
#define DR_RENDER_TRIAL_H
#include <stddef.h>

#include "dr_rc.h"
#include "result.h"
#include "spec.h"

/* return values of dr_render_trial: the library's dr_rc (src/dr_rc.h) under their old names
 * (the CLI maps them to its exit status with dr_cli_exit) */
#define DR_FILM_OK DR_OK
#define DR_FILM_FAIL DR_FAIL
#define DR_FILM_BAD_INPUT DR_BAD_INPUT

#define DR_RTRIAL_MAX_FRAMES 10000 /* frame_0000 .. frame_9999 */
#define DR_RTRIAL_NKEY 12          /* filmstrip tiles */
#define DR_RTRIAL_COLS 4           /* filmstrip columns */
/* without keep_frames the frames are held in memory: at most this many bytes of them */
#define DR_RTRIAL_MEM_LIMIT ((size_t)512 << 20)

/* camera modes: follow the vehicle (default); side: level with the vehicle from the side,
   following its height so that it fills about half the view, with a height scale (m above the
   ground) at the left; fixed: at the impact point, looking at the ground where the vehicle
   lands */
enum { DR_RTRIAL_CAM_FOLLOW = 0, DR_RTRIAL_CAM_SIDE = 1, DR_RTRIAL_CAM_FIXED = 2, DR_RTRIAL_NCAM };
extern const char *const dr_render_camera_names[DR_RTRIAL_NCAM]; /* "follow", "side", "fixed" */
/* camera mode by name; -1 when unknown */
int dr_render_camera_parse(const char *name);

typedef struct dr_render_trial_opts {
  int width, height;     /* px per frame */
  double fps;            /* frames per second of simulated time, at most 1/sim.dt */
  const char *dir;       /* keep_frames: folder of frame_NNNN.png (created when missing) */
  const char *filmstrip; /* contact sheet path; NULL = dir/filmstrip.png */
  int keep_frames;       /* 0: no frame files, only the filmstrip (dir is not used) */
  int force;             /* keep_frames: an earlier render in dir (frame_NNNN.png, filmstrip.png,
                            drop.mp4) is deleted first; without it, it is an error */
  const char *label;     /* drawn at the top right of every frame ('\n' breaks lines); NULL = none */
  int camera;            /* DR_RTRIAL_CAM_*; 0 = follow */
} dr_render_trial_opts;

typedef struct dr_render_trial_info {
  dr_result res;       /* the run */
  int nframes;         /* frames captured */
  int contact_frame;   /* index of the first-contact frame, -1 = none */
  int nonfinite;       /* frames left out: the state was not finite */
  int truncated;       /* stopped at the frame limit (the filmstrip is written all the same) */
  int no_renderer;     /* the headless renderer could not be opened (no EGL display) */
  char filmstrip[4200];/* the contact sheet written */
  char backend[256];   /* dr_render_backend of the renderer used */
  double force_max;    /* N, the trial's peak contact-point force: top of the colour bar */
  char events[256];    /* the filmstrip's event frames, "release 0, mid-fall 9, HIT 19, ..." */
} dr_render_trial_info;

/* runs spec with the random streams (seed, index) and renders it. src names the scenario in
   messages. Returns DR_FILM_OK; DR_FILM_BAD_INPUT (bad spec, fps or dir, detected before anything
   is written); DR_FILM_FAIL when the renderer cannot be opened (info->no_renderer, nothing
   written), or the run, a frame or the filmstrip failed. A truncated run returns DR_FILM_OK with
   info->truncated set. info is filled as far as the work got. A campaign's trial is rendered by
   giving its spec, seed and index (the CLI reads them from the campaign file). */
dr_rc dr_render_trial(const dr_spec *spec, unsigned long long seed, unsigned long long index, const char *src,
                      const dr_render_trial_opts *o, dr_render_trial_info *info, char *err, size_t errlen);

#endif
