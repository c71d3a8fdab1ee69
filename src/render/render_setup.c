/* render_setup.c: creating and destroying a renderer: EGL context, shader program,
 * offscreen framebuffer (supersampled, see render_draw.c) and static meshes. */
#include "../dr_assert.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "render_internal.h" /* brings GLES2/gl2.h, which gl2ext.h needs first */
#include <GLES2/gl2ext.h>

#define DR_MAX_SIZE 8192 /* px, largest accepted image side */

static const char *vs_src =
    "attribute vec3 a_pos;\n"
    "attribute vec3 a_nrm;\n"
    "uniform mat4 u_mvp;\n"
    "uniform mat4 u_model;\n"
    "uniform mat3 u_nrm;\n"
    "varying vec3 v_nrm;\n"
    "varying vec3 v_world;\n"
    "void main() {\n"
    "  v_nrm = u_nrm * a_nrm;\n"
    "  v_world = (u_model * vec4(a_pos, 1.0)).xyz;\n"
    "  gl_Position = u_mvp * vec4(a_pos, 1.0);\n"
    "}\n";

static const char *fs_src =
    "#ifdef GL_FRAGMENT_PRECISION_HIGH\n"
    "precision highp float;\n"
    "#else\n"
    "precision mediump float;\n"
    "#endif\n"
    "uniform vec3 u_color;\n"
    "uniform vec3 u_light;\n"
    "uniform vec3 u_eye;\n"
    "uniform vec3 u_sky;\n"
    "uniform float u_ambient;\n"
    "uniform float u_alpha;\n"
    "uniform float u_lit;\n"
    "uniform vec2 u_fog;\n"
    "varying vec3 v_nrm;\n"
    "varying vec3 v_world;\n"
    "void main() {\n"
    "  vec3 c = u_color;\n"
    "  if (u_lit > 0.5) {\n"
    "    float d = max(dot(normalize(v_nrm), u_light), 0.0);\n"
    "    c *= u_ambient + (1.0 - u_ambient) * d;\n"
    "    float f = clamp((distance(v_world, u_eye) - u_fog.x) / (u_fog.y - u_fog.x), 0.0, 1.0);\n"
    "    c = mix(c, u_sky, f);\n"
    "  }\n"
    "  gl_FragColor = vec4(c, u_alpha);\n"
    "}\n";

static GLuint shader_compile(GLenum type, const char *src, char *err, size_t errlen) {
  GLuint s = glCreateShader(type);
  GLint ok = 0;
  glShaderSource(s, 1, &src, NULL);
  glCompileShader(s);
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[512] = "";
    glGetShaderInfoLog(s, sizeof log, NULL, log);
    dr_err_set(err, errlen, "%s shader does not compile: %s", type == GL_VERTEX_SHADER ? "vertex" : "fragment", log);
    glDeleteShader(s);
    return 0;
  }
  return s;
}

static int program_create(dr_render *r, char *err, size_t errlen) {
  GLuint vs = shader_compile(GL_VERTEX_SHADER, vs_src, err, errlen), fs;
  GLint ok = 0;
  if (!vs) return 1;
  fs = shader_compile(GL_FRAGMENT_SHADER, fs_src, err, errlen);
  if (!fs) {
    glDeleteShader(vs);
    return 1;
  }
  r->prog = glCreateProgram();
  glAttachShader(r->prog, vs);
  glAttachShader(r->prog, fs);
  glBindAttribLocation(r->prog, 0, "a_pos");
  glBindAttribLocation(r->prog, 1, "a_nrm");
  glLinkProgram(r->prog);
  glDeleteShader(vs); /* flagged; freed with the program */
  glDeleteShader(fs);
  glGetProgramiv(r->prog, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[512] = "";
    glGetProgramInfoLog(r->prog, sizeof log, NULL, log);
    return dr_err_set(err, errlen, "shader program does not link: %s", log);
  }
  r->a_pos = 0;
  r->a_nrm = 1;
  r->u_mvp = glGetUniformLocation(r->prog, "u_mvp");
  r->u_model = glGetUniformLocation(r->prog, "u_model");
  r->u_nrm = glGetUniformLocation(r->prog, "u_nrm");
  r->u_color = glGetUniformLocation(r->prog, "u_color");
  r->u_alpha = glGetUniformLocation(r->prog, "u_alpha");
  r->u_light = glGetUniformLocation(r->prog, "u_light");
  r->u_eye = glGetUniformLocation(r->prog, "u_eye");
  r->u_sky = glGetUniformLocation(r->prog, "u_sky");
  r->u_ambient = glGetUniformLocation(r->prog, "u_ambient");
  r->u_lit = glGetUniformLocation(r->prog, "u_lit");
  r->u_fog = glGetUniformLocation(r->prog, "u_fog");
  return 0;
}

static int has_gl_ext(const char *name) {
  const char *list = (const char *)glGetString(GL_EXTENSIONS);
  size_t n = strlen(name);
  const char *p = list;
  if (!list) return 0;
  while ((p = strstr(p, name)) != NULL) {
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return 1;
    p += n;
  }
  return 0;
}

static int fbo_create(dr_render *r, char *err, size_t errlen) {
  GLint max_rb = 0, max_vp[2] = {0, 0};
  GLenum depth_fmt = GL_DEPTH_COMPONENT16, status;
  int w, h;
  glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_rb);
  glGetIntegerv(GL_MAX_VIEWPORT_DIMS, max_vp);
  r->ss = DR_SSAA;
  if (r->width * r->ss > max_rb || r->height * r->ss > max_rb || r->width * r->ss > max_vp[0] ||
      r->height * r->ss > max_vp[1])
    r->ss = 1;
  w = r->width * r->ss;
  h = r->height * r->ss;
  if (w > max_rb || h > max_rb || w > max_vp[0] || h > max_vp[1])
    return dr_err_set(err, errlen, "image %dx%d exceeds the GL limit (renderbuffer %d, viewport %dx%d)", r->width,
                      r->height, (int)max_rb, (int)max_vp[0], (int)max_vp[1]);
  /* 16-bit depth cannot separate the ground from its grid and shadow tens of metres away */
  if (has_gl_ext("GL_OES_depth24")) depth_fmt = GL_DEPTH_COMPONENT24_OES;
  glGenFramebuffers(1, &r->fbo);
  glGenRenderbuffers(1, &r->color_rb);
  glGenRenderbuffers(1, &r->depth_rb);
  glBindRenderbuffer(GL_RENDERBUFFER, r->color_rb);
  glRenderbufferStorage(GL_RENDERBUFFER, has_gl_ext("GL_OES_rgb8_rgba8") ? GL_RGBA8_OES : GL_RGB565, w, h);
  glBindRenderbuffer(GL_RENDERBUFFER, r->depth_rb);
  glRenderbufferStorage(GL_RENDERBUFFER, depth_fmt, w, h);
  glBindFramebuffer(GL_FRAMEBUFFER, r->fbo);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, r->color_rb);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, r->depth_rb);
  status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE)
    return dr_err_set(err, errlen, "offscreen framebuffer %dx%d incomplete (0x%x)", w, h, (unsigned)status);
  r->readback = malloc((size_t)w * (size_t)h * 4);
  if (!r->readback) return dr_err_set(err, errlen, "out of memory for a %dx%d readback buffer", w, h);
  return 0;
}

int dr_render_open(int width, int height, dr_render **out, char *err, size_t errlen) {
  dr_render *r;
  int k;
  DR_ASSERT(out);
  *out = NULL;
  if (width < 1 || height < 1 || width > DR_MAX_SIZE || height > DR_MAX_SIZE)
    return dr_err_set(err, errlen, "image size %dx%d out of range 1..%d", width, height, DR_MAX_SIZE);
  r = calloc(1, sizeof *r);
  if (!r) return dr_err_set(err, errlen, "out of memory for the renderer");
  r->width = width;
  r->height = height;
  if (dr_egl_open(&r->egl, err, errlen)) {
    free(r);
    return 1;
  }
  if (program_create(r, err, errlen) || fbo_create(r, err, errlen)) {
    dr_render_close(r);
    return 1;
  }
  for (k = 0; k < 3; k++)
    if (dr_mesh_create(&r->mesh[k], k)) {
      dr_render_close(r);
      return dr_err_set(err, errlen, "cannot create the primitive meshes");
    }
  r->scratch_cap = 4 + 4 * (2 * DR_GRID_MAX_LINES + 1);
  r->scratch_v = malloc(sizeof(float) * 6 * (size_t)r->scratch_cap);
  if (!r->scratch_v) {
    dr_render_close(r);
    return dr_err_set(err, errlen, "out of memory for the grid");
  }
  glGenBuffers(1, &r->scratch);
  glBindBuffer(GL_ARRAY_BUFFER, r->scratch);
  glBufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(sizeof(float) * 6 * (size_t)r->scratch_cap), NULL, GL_DYNAMIC_DRAW);
  snprintf(r->backend, sizeof r->backend, "%s / %s / %s", r->egl.path, (const char *)glGetString(GL_VERSION),
           (const char *)glGetString(GL_RENDERER));
  if (glGetError() != GL_NO_ERROR) {
    dr_render_close(r);
    return dr_err_set(err, errlen, "GL error while setting up the renderer");
  }
  dr_egl_release(&r->egl);
  *out = r;
  return 0;
}

void dr_render_close(dr_render *r) {
  int k;
  if (!r) return;
  if (r->egl.dpy != EGL_NO_DISPLAY && !dr_egl_make_current(&r->egl, NULL, 0)) {
    for (k = 0; k < 3; k++) dr_mesh_destroy(&r->mesh[k]);
    if (r->scratch) glDeleteBuffers(1, &r->scratch);
    if (r->prog) glDeleteProgram(r->prog);
    if (r->fbo) glDeleteFramebuffers(1, &r->fbo);
    if (r->color_rb) glDeleteRenderbuffers(1, &r->color_rb);
    if (r->depth_rb) glDeleteRenderbuffers(1, &r->depth_rb);
  }
  dr_egl_close(&r->egl);
  free(r->scratch_v);
  free(r->readback);
  free(r);
}

const char *dr_render_backend(const dr_render *r) { return r ? r->backend : "none"; }

void dr_render_size(const dr_render *r, int *width, int *height) {
  DR_ASSERT(r);
  if (width) *width = r->width;
  if (height) *height = r->height;
}

