/* plot_png.c: PNG, SVG and PDF output through stdio, so that errors carry the path and errno. */
#include "dr_assert.h"
#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "plot_canvas.h"

typedef struct png_sink {
  FILE *f;
  int errnum; /* errno of the first failed write */
} png_sink;

static cairo_status_t sink_write(void *closure, const unsigned char *data, unsigned int len) {
  png_sink *k = closure;
  if (fwrite(data, 1, len, k->f) == len) return CAIRO_STATUS_SUCCESS;
  if (!k->errnum) k->errnum = errno ? errno : EIO;
  return CAIRO_STATUS_WRITE_ERROR;
}

static cairo_status_t vector_write(void *closure, const unsigned char *data, unsigned int len) {
  dr_canvas *c = closure;
  if (fwrite(data, 1, len, c->vfile) == len) return CAIRO_STATUS_SUCCESS;
  if (!c->verrno) c->verrno = errno ? errno : EIO;
  return CAIRO_STATUS_WRITE_ERROR;
}

dr_rc dr_canvas_vector_surface(dr_canvas *c, const char *path, char *err, size_t errlen) {
  snprintf(c->vtmp, sizeof c->vtmp, "%s.tmp.%ld", path, (long)getpid());
  errno = 0;
  if (!(c->vfile = fopen(c->vtmp, "wb"))) {
    dr_err(err, errlen, "cannot open %s for writing: %s", path, strerror(errno));
    return DR_FAIL;
  }
  c->surface = c->def->format == DR_PLOT_SVG
                   ? cairo_svg_surface_create_for_stream(vector_write, c, c->def->width, c->def->height)
                   : cairo_pdf_surface_create_for_stream(vector_write, c, c->def->width, c->def->height);
  return DR_OK;
}

/* the end of a write under tmp: the error of the drawing (st), the close or the writes (werr,
 * an errno), tmp removed (no truncated file left behind); else tmp renamed onto path */
static dr_rc commit_tmp(const char *tmp, const char *path, cairo_status_t st, int closed, int werr, char *err,
                        size_t errlen) {
  if (st != CAIRO_STATUS_SUCCESS || !closed) {
    if (werr) dr_err(err, errlen, "cannot write %s: %s", path, strerror(werr));
    else dr_err(err, errlen, "cannot write %s: %s", path, cairo_status_to_string(st));
    remove(tmp);
    return DR_FAIL;
  }
  if (rename(tmp, path) != 0) {
    dr_err(err, errlen, "cannot rename %s into place: %s", path, strerror(errno));
    remove(tmp);
    return DR_FAIL;
  }
  return DR_OK;
}

/* the vector page: finished (written through the stream), the file closed and renamed */
static dr_rc vector_finish(dr_canvas *c, const char *path, char *err, size_t errlen) {
  cairo_destroy(c->cr);
  c->cr = NULL;
  cairo_surface_finish(c->surface);
  cairo_status_t st = cairo_surface_status(c->surface);
  FILE *f = c->vfile;
  c->vfile = NULL;
  char tmp[4200];
  snprintf(tmp, sizeof tmp, "%s", c->vtmp);
  int werr = c->verrno;
  dr_canvas_close(c);
  errno = 0;
  int closed = fclose(f) == 0;
  if (!closed && !werr) werr = errno ? errno : EIO;
  return commit_tmp(tmp, path, st, closed, werr, err, errlen);
}

dr_rc dr_canvas_write(dr_canvas *c, const char *path, char *err, size_t errlen) {
  png_sink k = {NULL, 0};
  cairo_status_t st;
  int closed;
  DR_ASSERT(path);
  st = cairo_status(c->cr);
  if (st != CAIRO_STATUS_SUCCESS) {
    dr_err(err, errlen, "drawing %s failed: %s", path, cairo_status_to_string(st));
    dr_canvas_close(c);
    return DR_FAIL;
  }
  if (c->vfile) return vector_finish(c, path, err, errlen);
  cairo_surface_flush(c->surface);
  /* written under a temporary name and renamed into place: a kill leaves the old file or none,
     never a truncated PNG */
  char tmp[4096];
  snprintf(tmp, sizeof tmp, "%s.tmp.%ld", path, (long)getpid());
  errno = 0;
  k.f = fopen(tmp, "wb");
  if (!k.f) {
    dr_err(err, errlen, "cannot open %s for writing: %s", path, strerror(errno));
    dr_canvas_close(c);
    return DR_FAIL;
  }
  st = cairo_surface_write_to_png_stream(c->surface, sink_write, &k);
  dr_canvas_close(c);
  errno = 0;
  closed = fclose(k.f) == 0;
  if (!closed && !k.errnum) k.errnum = errno ? errno : EIO;
  return commit_tmp(tmp, path, st, closed, k.errnum, err, errlen);
}
