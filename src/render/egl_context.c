/* egl_context.c: a GLES2 context with no window system. Tries, in order, the Mesa
 * surfaceless platform, each EGL device (EGL_EXT_platform_device), then the default
 * display with a pbuffer. We render into an FBO, so the surface is only a formality. */
#include <stdio.h>
#include <string.h>
#include "render_internal.h" /* brings EGL/egl.h, which eglext.h needs first */
#include <EGL/eglext.h>

#ifndef EGL_PLATFORM_SURFACELESS_MESA
#define EGL_PLATFORM_SURFACELESS_MESA 0x31DD
#endif
#ifndef EGL_PLATFORM_DEVICE_EXT
#define EGL_PLATFORM_DEVICE_EXT 0x313F
#endif

#define DR_EGL_MAX_DEVICES 16

/* whole-word match in a space-separated extension list */
static int has_ext(const char *list, const char *name) {
  size_t n = strlen(name);
  const char *p = list;
  if (!list) return 0;
  while ((p = strstr(p, name)) != NULL) {
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return 1;
    p += n;
  }
  return 0;
}

/* initialise dpy and create + make current a GLES2 context on it; 0 on success */
static int egl_try_display(dr_egl *e, EGLDisplay dpy, const char *path, char *why, size_t whylen) {
  static const EGLint cfg_pbuffer[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_ES2_BIT, EGL_SURFACE_TYPE, EGL_PBUFFER_BIT,
                                       EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8, EGL_NONE};
  /* surface type 0 = any: the surfaceless platform may offer configs without pbuffers */
  static const EGLint cfg_any[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_ES2_BIT, EGL_SURFACE_TYPE, 0,
                                   EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8, EGL_NONE};
  static const EGLint ctx_attr[] = {EGL_CONTEXT_CLIENT_VERSION, 2, EGL_NONE};
  static const EGLint pb_attr[] = {EGL_WIDTH, 16, EGL_HEIGHT, 16, EGL_NONE};
  EGLint major = 0, minor = 0, n = 0;
  EGLConfig cfg;
  int surfaceless;

  if (dpy == EGL_NO_DISPLAY) return dr_err_set(why, whylen, "%s: no display", path);
  if (!eglInitialize(dpy, &major, &minor))
    return dr_err_set(why, whylen, "%s: eglInitialize failed (0x%x)", path, (unsigned)eglGetError());
  if (!eglBindAPI(EGL_OPENGL_ES_API))
    return dr_err_set(why, whylen, "%s: OpenGL ES API not supported (0x%x)", path, (unsigned)eglGetError());
  surfaceless = has_ext(eglQueryString(dpy, EGL_EXTENSIONS), "EGL_KHR_surfaceless_context");
  if (!eglChooseConfig(dpy, cfg_pbuffer, &cfg, 1, &n) || n < 1) {
    n = 0;
    if (!surfaceless || !eglChooseConfig(dpy, cfg_any, &cfg, 1, &n) || n < 1)
      return dr_err_set(why, whylen, "%s: no RGB8 GLES2 config", path);
    surfaceless = 2; /* config cannot make pbuffers: must go surfaceless */
  }
  e->ctx = eglCreateContext(dpy, cfg, EGL_NO_CONTEXT, ctx_attr);
  if (e->ctx == EGL_NO_CONTEXT)
    return dr_err_set(why, whylen, "%s: eglCreateContext(GLES2) failed (0x%x)", path, (unsigned)eglGetError());
  e->surf = EGL_NO_SURFACE;
  if (!surfaceless) {
    e->surf = eglCreatePbufferSurface(dpy, cfg, pb_attr);
    if (e->surf == EGL_NO_SURFACE) {
      eglDestroyContext(dpy, e->ctx);
      e->ctx = EGL_NO_CONTEXT;
      return dr_err_set(why, whylen, "%s: eglCreatePbufferSurface failed (0x%x)", path, (unsigned)eglGetError());
    }
  }
  e->dpy = dpy;
  if (dr_egl_make_current(e, why, whylen)) {
    if (e->surf != EGL_NO_SURFACE) eglDestroySurface(dpy, e->surf);
    eglDestroyContext(dpy, e->ctx);
    e->ctx = EGL_NO_CONTEXT;
    e->surf = EGL_NO_SURFACE;
    e->dpy = EGL_NO_DISPLAY;
    return 1;
  }
  snprintf(e->path, sizeof e->path, "%s (EGL %d.%d)", path, (int)major, (int)minor);
  return 0;
}

int dr_egl_open(dr_egl *e, char *err, size_t errlen) {
  const char *cext = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS); /* NULL without client extensions */
  PFNEGLGETPLATFORMDISPLAYEXTPROC get_platform_display = NULL;
  char why[3][160] = {"surfaceless: EGL_MESA_platform_surfaceless not offered",
                      "device: EGL_EXT_platform_device not offered", "default display: not tried"};
  memset(e, 0, sizeof *e);
  e->dpy = EGL_NO_DISPLAY;
  e->ctx = EGL_NO_CONTEXT;
  e->surf = EGL_NO_SURFACE;
  if (has_ext(cext, "EGL_EXT_platform_base"))
    get_platform_display = (PFNEGLGETPLATFORMDISPLAYEXTPROC)eglGetProcAddress("eglGetPlatformDisplayEXT");

  if (get_platform_display && has_ext(cext, "EGL_MESA_platform_surfaceless")) {
    EGLDisplay d = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, NULL);
    if (!egl_try_display(e, d, "EGL surfaceless (Mesa)", why[0], sizeof why[0])) return 0;
  }

  if (get_platform_display && has_ext(cext, "EGL_EXT_platform_device")) {
    PFNEGLQUERYDEVICESEXTPROC query_devices = (PFNEGLQUERYDEVICESEXTPROC)eglGetProcAddress("eglQueryDevicesEXT");
    EGLDeviceEXT devs[DR_EGL_MAX_DEVICES];
    EGLint n = 0, i;
    snprintf(why[1], sizeof why[1], "device: no EGL devices");
    if (query_devices && query_devices(DR_EGL_MAX_DEVICES, devs, &n)) {
      for (i = 0; i < n; i++) {
        char path[40];
        EGLDisplay d = get_platform_display(EGL_PLATFORM_DEVICE_EXT, devs[i], NULL);
        snprintf(path, sizeof path, "EGL device %d", (int)i);
        if (!egl_try_display(e, d, path, why[1], sizeof why[1])) return 0;
      }
    }
  }

  if (!egl_try_display(e, eglGetDisplay(EGL_DEFAULT_DISPLAY), "EGL default display + pbuffer", why[2], sizeof why[2]))
    return 0;

  return dr_err_set(err, errlen,
                    "no EGL display: surfaceless and device platforms unavailable; install libgl1-mesa-dri "
                    "(Mesa llvmpipe) or run on a machine with a GPU [%s; %s; %s]",
                    why[0], why[1], why[2]);
}

int dr_egl_make_current(dr_egl *e, char *err, size_t errlen) {
  if (!eglMakeCurrent(e->dpy, e->surf, e->surf, e->ctx))
    return dr_err_set(err, errlen, "eglMakeCurrent failed (0x%x)", (unsigned)eglGetError());
  return 0;
}

void dr_egl_release(dr_egl *e) {
  if (e->dpy != EGL_NO_DISPLAY) eglMakeCurrent(e->dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
}

/* no eglTerminate: the display is process-wide and shared with other renderers */
void dr_egl_close(dr_egl *e) {
  if (e->dpy == EGL_NO_DISPLAY) return;
  eglMakeCurrent(e->dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  if (e->surf != EGL_NO_SURFACE) eglDestroySurface(e->dpy, e->surf);
  if (e->ctx != EGL_NO_CONTEXT) eglDestroyContext(e->dpy, e->ctx);
  eglReleaseThread();
  e->dpy = EGL_NO_DISPLAY;
  e->ctx = EGL_NO_CONTEXT;
  e->surf = EGL_NO_SURFACE;
}
