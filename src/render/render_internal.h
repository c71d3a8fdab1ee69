/* render_internal.h: private pieces shared by the droprig_render sources. */
#ifndef DR_RENDER_INTERNAL_H
#define DR_RENDER_INTERNAL_H
#include <EGL/egl.h>
#include <GLES2/gl2.h>
#include <stdarg.h>
#include <stddef.h>
#include "render.h"

/* ---- error messages ---- */
/* printf into the caller's buffer (err may be NULL); returns 1 so callers can `return dr_err_set(..)` */
int dr_err_set(char *err, size_t errlen, const char *fmt, ...);

/* ---- EGL (egl_context.c) ---- */
typedef struct dr_egl {
  EGLDisplay dpy;    /* process-wide, never terminated by us */
  EGLContext ctx;    /* GLES2 (Mesa hands out a compatible ES 3.x) */
  EGLSurface surf;   /* EGL_NO_SURFACE when surfaceless contexts are supported */
  char path[64];     /* which EGL path succeeded, for dr_render_backend */
} dr_egl;
int dr_egl_open(dr_egl *e, char *err, size_t errlen);
int dr_egl_make_current(dr_egl *e, char *err, size_t errlen);
void dr_egl_release(dr_egl *e);
void dr_egl_close(dr_egl *e);

/* ---- matrices (render_math.c): column-major float[16] as GL expects ---- */
void dr_mat4_identity(float m[16]);
void dr_mat4_mul(float out[16], const float a[16], const float b[16]); /* out = a*b, out may alias */
/* rotation from quaternion x,y,z,w (normalised here; all-zero = identity) + translation */
void dr_mat4_from_quat_pos(float m[16], const double q[4], const double p[3]);
void dr_mat4_perspective(float m[16], float fovy_deg, float aspect, float znear, float zfar);
void dr_mat4_look_at(float m[16], const float eye[3], const float target[3], const float up[3]);
/* eye position of a camera (see dr_render_camera) */
void dr_camera_eye(const dr_render_camera *cam, float eye[3]);

/* ---- unit meshes (render_mesh.c): interleaved position(3)+normal(3), 16-bit indices ---- */
typedef struct dr_mesh {
  GLuint vbo, ibo;  /* vertices (unit-size shape, m) and triangle indices */
  GLsizei n_index;  /* indices to draw */
} dr_mesh;
/* box: half extents 1; cylinder: radius 1, half-height 1 along z; sphere: radius 1 */
int dr_mesh_create(dr_mesh *m, int shape);
void dr_mesh_destroy(dr_mesh *m);

/* ---- the renderer (render_setup.c creates it, render_draw.c uses it) ---- */
#define DR_SSAA 2            /* supersampling factor per axis */
#define DR_GRID_MAX_LINES 160 /* grid lines each side of the target (sizes the scratch buffer) */
struct dr_render {
  int width, height;          /* px, output image size */
  int ss;                     /* supersampling factor per axis actually used (1 if DR_SSAA exceeds GL limits) */
  dr_egl egl;                 /* display, context, surface */
  GLuint fbo, color_rb, depth_rb; /* offscreen target, width*ss x height*ss px */
  GLuint prog;                /* the one shader program */
  GLint a_pos, a_nrm;         /* attribute locations: position (m), normal (unit) */
  GLint u_mvp, u_model, u_nrm, u_color, u_light, u_eye, u_sky, u_ambient, u_lit, u_fog, u_alpha; /* uniform locations */
  dr_mesh mesh[3];            /* unit meshes, indexed by dr_prim_shape */
  GLuint scratch;             /* per-frame ground quad and grid lines (world m) */
  float *scratch_v;           /* CPU staging for scratch, 6 floats per vertex */
  int scratch_cap;            /* vertices scratch can hold */
  unsigned char *readback;    /* RGBA8 at supersampled size, bottom row first */
  char backend[256];          /* EGL path / GL version / renderer, for dr_render_backend */
};

/* ---- heads-up display drawn on the CPU after readback (hud.c) ---- */
/* force_max: N, top of the contact colour bar */
void dr_hud_draw(unsigned char *rgb, int width, int height, const dr_render_frame *frame, float force_max);

#endif
