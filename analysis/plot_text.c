/* plot_text.c: colour setting and the toy-API text helpers of the house style. */
#include "plot_canvas.h"

int dr_has_text(const char *s) { return s && s[0] != '\0'; }

void dr_canvas_rgb(cairo_t *cr, uint32_t rgb, double alpha) {
  cairo_set_source_rgba(cr, ((rgb >> 16) & 0xFF) / 255.0, ((rgb >> 8) & 0xFF) / 255.0,
                        (rgb & 0xFF) / 255.0, alpha);
}

void dr_canvas_color(const dr_canvas *c, int color, double alpha) {
  dr_canvas_rgb(c->cr, dr_palette_rgb(color), alpha);
}

void dr_canvas_font(const dr_canvas *c, double size, int bold) {
  cairo_select_font_face(c->cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(c->cr, size);
}

double dr_canvas_text_w(const dr_canvas *c, const char *t) {
  cairo_text_extents_t e;
  cairo_text_extents(c->cr, t, &e);
  return e.x_advance;
}

/* height of digits and capitals in the current font: centres labels on tick marks */
double dr_canvas_cap_h(const dr_canvas *c) {
  cairo_text_extents_t e;
  cairo_text_extents(c->cr, "0", &e);
  return -e.y_bearing;
}

/* text with its baseline at y; ax = 0 left, 0.5 centred, 1 right aligned at x */
void dr_canvas_text_at(const dr_canvas *c, double x, double y, const char *t, double ax) {
  cairo_move_to(c->cr, x - ax * dr_canvas_text_w(c, t), y);
  cairo_show_text(c->cr, t);
}
