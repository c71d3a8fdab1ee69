/* render.h: public API of droprig_render, a scene-agnostic headless renderer.
 *
 * The caller describes the vehicle once as primitives attached to rigid bodies
 * (dr_render_scene) and then, per frame, the body poses and contacts
 * (dr_render_frame). Rendering goes through EGL without any window system
 * (Mesa surfaceless platform first, then EGL devices, then the default display)
 * into an offscreen framebuffer, read back as 8-bit RGB, top row first.
 *
 * World frame: ENU, z up, metres. Quaternions are x,y,z,w (Hamilton, active
 * rotation: v_world = q * v_body * q^-1). Images are width*height*3 bytes,
 * row-major, top row first.
 *
 * Threading: one dr_render per thread at a time (the context is made current
 * at the start of dr_render_draw and released at its end, so a renderer may
 * move between threads between calls). The PNG, overlay and filmstrip
 * functions need no GL and are reentrant. */
#ifndef DR_RENDER_H
#define DR_RENDER_H
#include <stddef.h>

#define DR_RENDER_MAX_PRIMS 64
#define DR_RENDER_MAX_BODIES 8
#define DR_RENDER_MAX_CONTACTS 64

/* contact marker colour ramp: 0 N blue -> cyan -> green -> DR_RENDER_FORCE_MAX/2 yellow -> DR_RENDER_FORCE_MAX red */
#define DR_RENDER_FORCE_MAX 2000.0f /* N, top of the contact force colour ramp (clamped above) */

typedef enum { DR_PRIM_BOX = 0, DR_PRIM_CYLINDER = 1 /* axis = local z */, DR_PRIM_SPHERE = 2 } dr_prim_shape;

typedef struct dr_render_prim {
  int shape;     /* dr_prim_shape */
  float half[3]; /* m, half extents (box); cylinder: radius=half[0], half-height=half[2]; sphere: radius=half[0] */
  float rgb[3];  /* colour 0..1, by part class */
  int body;      /* index of the rigid body it is attached to, 0 .. n_bodies-1 */
  float pos[3];  /* m, position in the body frame */
  float quat[4]; /* orientation in the body frame, x,y,z,w (all zero is taken as identity) */
  float alpha;   /* opacity 0..1 for a translucent prim (drawn after the opaque ones, no shadow);
                    0 (a zero-initialised prim) or >= 1: opaque */
  int tag;       /* the caller's (e.g. which leg a prim belongs to); the renderer ignores it */
} dr_render_prim;

typedef struct dr_render_scene {
  int n_prims;
  dr_render_prim prims[DR_RENDER_MAX_PRIMS];
  int n_bodies;       /* rigid bodies referenced by prims and posed by dr_render_frame */
  float ground_z;     /* m, world height of the ground plane (world frame ENU, z up) */
  float grid_spacing; /* m, ground grid spacing; <= 0 means 1 m */
  /* options; a zero-initialised scene gets the defaults */
  int unlit;          /* nonzero: flat colours, no lighting, no fog (for pixel tests / masks) */
  int no_overlay;     /* nonzero: do not draw the t / h / tilt text and force legend */
  int no_shadow;      /* nonzero: no vertical drop shadow of the vehicle on the ground */
  float force_max;    /* N, top of the contact colour ramp and its legend; <= 0 = DR_RENDER_FORCE_MAX
                         (droprig render sets the trial's peak contact force) */
} dr_render_scene;

typedef struct dr_render_frame {
  double t;                                     /* s since release */
  double body_pos[DR_RENDER_MAX_BODIES][3];     /* m, world (ENU) */
  double body_quat[DR_RENDER_MAX_BODIES][4];    /* body-to-world, x,y,z,w (all zero is taken as identity) */
  int n_contacts;
  float contact_pos[DR_RENDER_MAX_CONTACTS][3]; /* m, world */
  float contact_force[DR_RENDER_MAX_CONTACTS];  /* N, magnitude; colour ramp by force, see DR_RENDER_FORCE_MAX */
  double tilt_deg;                              /* deg, shown in overlay */
  double height;                                /* m, shown in overlay */
  unsigned long long hidden;                    /* bit i: prim i is not drawn in this frame (e.g. an
                                                   intact leg once it broke, or its broken form before) */
} dr_render_frame;

typedef struct dr_render_camera {
  float target[3];     /* m, world point looked at */
  float distance;      /* m, eye to target */
  float azimuth_deg;   /* deg, about world z (counter-clockwise seen from above), 0 = looking along +y from -y side */
  float elevation_deg; /* deg above the horizontal (eye above target when > 0), clamped to +-89 */
  float fov_deg;       /* deg, vertical field of view */
} dr_render_camera;

/* target at the origin, 2 m away, azimuth 30 deg, elevation 20 deg, 45 deg fov */
dr_render_camera dr_default_render_camera(void);

/* camera that follows the vehicle and frames the impact: target = body 0 position, but the
   target height is kept >= ground_z + 0.15 m so that near impact both vehicle and ground are
   in view. distance <= 0 means 1.5 m. Azimuth/elevation/fov as the default camera. */
dr_render_camera dr_render_follow_camera(const dr_render_scene *scene, const dr_render_frame *frame, float distance);

/* pixel position (x right, y down from the top row) of world point p seen by cam in a
   width x height image, as dr_render_draw projects it; 0, or -1 when p is behind the eye */
int dr_render_project(const dr_render_camera *cam, int width, int height, const float p[3], float *px, float *py);

typedef struct dr_render dr_render; /* opaque: EGL display, context, FBO, GL objects */

/* open a headless renderer for width x height images (1 .. 8192 px). Returns 0 and sets *out,
   or nonzero with a message in err (e.g. when no EGL platform/device can be initialised). */
int dr_render_open(int width, int height, dr_render **out, char *err, size_t errlen);

/* draw one frame into rgb (width*height*3 bytes, top row first). cam NULL means the follow
   camera at its default distance. The overlay (t, h, tilt, contact legend) is drawn unless
   scene->no_overlay. Contact markers are drawn on top of everything (they are annotations),
   with a radius of 1.5 % of the image height. Returns 0, or nonzero with a message in err
   for invalid input or a GL failure. */
int dr_render_draw(dr_render *r, const dr_render_scene *scene, const dr_render_frame *frame,
                   const dr_render_camera *cam, unsigned char *rgb /* width*height*3, top row first */,
                   char *err, size_t errlen);

/* NULL is fine. Leaves the process-wide EGL display initialised: EGL displays are shared by
   all renderers of the process and eglTerminate would destroy the others' contexts. */
void dr_render_close(dr_render *r);

/* human-readable description of the EGL path and GL renderer in use, e.g.
   "EGL surfaceless (Mesa) / OpenGL ES 3.2 Mesa 22.3.6 / llvmpipe (LLVM 15.0.6, 256 bits)" */
const char *dr_render_backend(const dr_render *r);

/* image size the renderer was opened with */
void dr_render_size(const dr_render *r, int *width, int *height);

/* contact marker colour for a force magnitude: a hue sweep blue (0 N) -> cyan -> green -> yellow
   (DR_RENDER_FORCE_MAX/2) -> orange -> red (>= DR_RENDER_FORCE_MAX); negative/NaN = blue */
void dr_render_force_color(float force /* N */, float rgb[3]);
/* the same ramp over 0 .. force_max (N; <= 0 = DR_RENDER_FORCE_MAX) */
void dr_render_force_color_max(float force /* N */, float force_max /* N */, float rgb[3]);
/* the ramp top of a scene: its force_max, or DR_RENDER_FORCE_MAX */
float dr_render_scene_force_max(const dr_render_scene *scene);

/* 8-bit RGB PNG, top row first */
int dr_png_write(const char *path, int width, int height, const unsigned char *rgb, char *err, size_t errlen);
/* any PNG, converted to 8-bit RGB (alpha composited on white); *rgb is malloc'd, caller frees */
int dr_png_read(const char *path, int *width, int *height, unsigned char **rgb /* malloc'd */, char *err, size_t errlen);

/* built-in 5x7 bitmap font in 6x8 cells (ASCII 32..126; others drawn as '?'; '\n' starts a new
   line). (x, y) is the top-left corner in pixels, scale >= 1 multiplies the cell size. Pixels
   outside the image are clipped. */
#define DR_OVERLAY_CELL_W 6 /* px per character at scale 1, including spacing */
#define DR_OVERLAY_CELL_H 8 /* px per line at scale 1, including spacing */
void dr_overlay_text(unsigned char *rgb, int width, int height, int x, int y, int scale, const unsigned char color[3], const char *text);
/* size in pixels of the text block dr_overlay_text would draw */
void dr_overlay_text_size(const char *text, int scale, int *w, int *h);
/* antialiased text in DejaVu Sans drawn with cairo (what the HUD, captions and labels use):
   px = font size in pixels ('\n' starts a new line), (x, y) the top-left corner of the
   block, clipped to the image. dr_overlay_px(h) is the HUD's size for an image h px tall. */
double dr_overlay_px(int image_height);
void dr_overlay_label(unsigned char *rgb, int width, int height, int x, int y, double px, int bold,
                      const unsigned char color[3], const char *text);
void dr_overlay_label_size(const char *text, double px, int bold, int *w, int *h);
/* blend a rectangle toward color: alpha 0 = untouched, 1 = opaque (clipped to the image) */
void dr_overlay_box(unsigned char *rgb, int width, int height, int x, int y, int w, int h, const unsigned char color[3], float alpha);

/* contact sheet: n images of w x h each, laid in `cols` columns (<= 0: about square), rows =
   ceil(n / cols); the PNG is cols*w by rows*h. Each tile gets its caption (captions may be NULL,
   or any entry NULL) drawn at its bottom-left on a light band; unused tiles are grey. */
int dr_filmstrip_write(const char *path, int w, int h, int n, const unsigned char *const *images, const char *const *captions, int cols, char *err, size_t errlen);

#endif
