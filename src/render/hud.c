/* hud.c: the per-frame text (time, height, tilt, contacts) and force legend. */
#include <stdio.h>
#include "render_internal.h"

void dr_hud_draw(unsigned char *rgb, int width, int height, const dr_render_frame *frame) {
  static const unsigned char ink[3] = {20, 20, 24}, paper[3] = {255, 255, 255};
  int scale = height / 240 > 1 ? height / 240 : 1; /* about 30 text lines per image at any size */
  int pad = 2 * scale, tw, th, i;
  float fmax = 0.0f;
  char text[160];
  for (i = 0; i < frame->n_contacts; i++)
    if (frame->contact_force[i] > fmax) fmax = frame->contact_force[i];
  if (frame->n_contacts > 0)
    snprintf(text, sizeof text, "t %7.3f s\nh %7.3f m\ntilt %5.1f deg\ncontacts %d  Fmax %.0f N", frame->t,
             frame->height, frame->tilt_deg, frame->n_contacts, (double)fmax);
  else
    snprintf(text, sizeof text, "t %7.3f s\nh %7.3f m\ntilt %5.1f deg", frame->t, frame->height, frame->tilt_deg);
  dr_overlay_text_size(text, scale, &tw, &th);
  dr_overlay_box(rgb, width, height, 0, 0, tw + 2 * pad, th + 2 * pad, paper, 0.6f);
  dr_overlay_text(rgb, width, height, pad, pad, scale, ink, text);

  /* force legend bottom-right, only when markers are shown and there is room */
  if (frame->n_contacts > 0 && width >= 200) {
    int bw = 64 * scale, bh = 5 * scale, x0 = width - bw - 12 * scale;
    int y0 = height - bh - DR_OVERLAY_CELL_H * scale - 3 * pad, x, lw;
    snprintf(text, sizeof text, "%.0fkN", (double)DR_RENDER_FORCE_MAX / 1000.0);
    dr_overlay_text_size(text, scale, &lw, NULL);
    dr_overlay_box(rgb, width, height, x0 - pad, y0 - pad, bw + lw / 2 + 2 * pad, bh + DR_OVERLAY_CELL_H * scale + 3 * pad,
                   paper, 0.6f);
    for (x = 0; x < bw; x++) {
      float c[3];
      unsigned char c8[3];
      dr_render_force_color(DR_RENDER_FORCE_MAX * (float)x / (float)(bw - 1), c);
      c8[0] = (unsigned char)(c[0] * 255.0f + 0.5f);
      c8[1] = (unsigned char)(c[1] * 255.0f + 0.5f);
      c8[2] = (unsigned char)(c[2] * 255.0f + 0.5f);
      dr_overlay_box(rgb, width, height, x0 + x, y0, 1, bh, c8, 1.0f);
    }
    dr_overlay_text(rgb, width, height, x0, y0 + bh + pad, scale, ink, "0");
    dr_overlay_text(rgb, width, height, x0 + bw - lw / 2, y0 + bh + pad, scale, ink, text);
  }
}
