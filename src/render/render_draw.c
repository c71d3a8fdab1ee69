/* render_draw.c: drawing a droprig frame with GLES2 into the renderer's framebuffer.
 * Rendered at DR_SSAA x DR_SSAA supersampling (plain GLES2 has no multisampled
 * renderbuffers) and box-filtered on the CPU while flipping to top-row-first RGB. */
#include "../dr_assert.h"
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "render_internal.h"

#include "../mathx.h" /* DR_PI */
#define DR_GROUND_HALF 400.0f    /* m, half size of the ground quad */
#define DR_GRID_REACH 80.0f      /* m, grid lines are drawn this far from the target */
#define DR_GRID_MAJOR 5          /* every 5th grid line is darker */
#define DR_FOG_START 12.0f       /* m, eye distance where fog begins: distant ground reads as far */
#define DR_FOG_END 150.0f        /* m, eye distance of full sky colour */
#define DR_ZFAR 1000.0f          /* m, far clip plane */
#define DR_AMBIENT 0.38f         /* ambient share of the lighting */
#define DR_CONTACT_RADIUS 0.015f /* marker radius as a fraction of the view height at its distance */

static const float sky_rgb[3] = {0.86f, 0.89f, 0.92f};
static const float ground_rgb[3] = {0.66f, 0.66f, 0.63f};
static const float grid_rgb[3] = {0.52f, 0.52f, 0.50f};
static const float grid_major_rgb[3] = {0.40f, 0.40f, 0.39f};
static const float shadow_rgb[3] = {0.42f, 0.42f, 0.41f};
static const float light_dir[3] = {-0.40f, -0.55f, 0.73f}; /* towards the light, normalised in draw */

typedef struct draw_state {
  float viewproj[16]; /* world (m) to clip space */
  float eye[3];       /* m, camera position in the world */
} draw_state;

static void set_color(const dr_render *r, const float rgb[3], float ambient) {
  glUniform3f(r->u_color, rgb[0], rgb[1], rgb[2]);
  glUniform1f(r->u_ambient, ambient);
  glUniform1f(r->u_alpha, 1.0f);
}

static int translucent(const dr_render_prim *p) { return p->alpha > 0.0f && p->alpha < 1.0f; }

static void set_model(const dr_render *r, const draw_state *ds, const float model[16], const float nrm[9]) {
  float mvp[16];
  dr_mat4_mul(mvp, ds->viewproj, model);
  glUniformMatrix4fv(r->u_mvp, 1, GL_FALSE, mvp);
  glUniformMatrix4fv(r->u_model, 1, GL_FALSE, model);
  glUniformMatrix3fv(r->u_nrm, 1, GL_FALSE, nrm);
}

static void bind_vertices(const dr_render *r, GLuint vbo) {
  glBindBuffer(GL_ARRAY_BUFFER, vbo);
  glVertexAttribPointer((GLuint)r->a_pos, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), (const void *)0);
  glVertexAttribPointer((GLuint)r->a_nrm, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), (const void *)(3 * sizeof(float)));
}

static void mesh_draw(const dr_render *r, const dr_mesh *m) {
  bind_vertices(r, m->vbo);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, m->ibo);
  glDrawElements(GL_TRIANGLES, m->n_index, GL_UNSIGNED_SHORT, (const void *)0);
}

static void put_vertex(float *v, float x, float y, float z) {
  v[0] = x; v[1] = y; v[2] = z;
  v[3] = 0.0f; v[4] = 0.0f; v[5] = 1.0f;
}

/* ground quad and grid around the camera target; lines snap to the world grid */
static void ground_draw(dr_render *r, const draw_state *ds, const dr_render_scene *scene, const float target[3]) {
  static const float ident3[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  float ident[16], sp = scene->grid_spacing > 0.0f ? scene->grid_spacing : 1.0f, z = scene->ground_z;
  float *v = r->scratch_v, cx = target[0], cy = target[1];
  long n = (long)ceil(DR_GRID_REACH / sp), i0x, i0y, k;
  int nv = 0, n_minor = 4, pass;
  if (n > DR_GRID_MAX_LINES) n = DR_GRID_MAX_LINES;
  i0x = (long)floor(cx / sp);
  i0y = (long)floor(cy / sp);
  put_vertex(v + 6 * nv++, cx - DR_GROUND_HALF, cy - DR_GROUND_HALF, z);
  put_vertex(v + 6 * nv++, cx + DR_GROUND_HALF, cy - DR_GROUND_HALF, z);
  put_vertex(v + 6 * nv++, cx + DR_GROUND_HALF, cy + DR_GROUND_HALF, z);
  put_vertex(v + 6 * nv++, cx - DR_GROUND_HALF, cy + DR_GROUND_HALF, z);
  /* minor lines first, then major ones, so each colour is one contiguous draw */
  for (pass = 0; pass < 2; pass++) {
    if (pass == 1) n_minor = nv;
    for (k = -n; k <= n; k++) {
      long ix = i0x + k, iy = i0y + k;
      float lo = -(float)n * sp, hi = (float)n * sp;
      if (((ix % DR_GRID_MAJOR) == 0) == (pass == 1)) {
        put_vertex(v + 6 * nv++, (float)ix * sp, (float)i0y * sp + lo, z);
        put_vertex(v + 6 * nv++, (float)ix * sp, (float)i0y * sp + hi, z);
      }
      if (((iy % DR_GRID_MAJOR) == 0) == (pass == 1)) {
        put_vertex(v + 6 * nv++, (float)i0x * sp + lo, (float)iy * sp, z);
        put_vertex(v + 6 * nv++, (float)i0x * sp + hi, (float)iy * sp, z);
      }
    }
  }
  DR_ASSERT(nv <= r->scratch_cap);
  glBindBuffer(GL_ARRAY_BUFFER, r->scratch);
  glBufferSubData(GL_ARRAY_BUFFER, 0, (GLsizeiptr)(sizeof(float) * 6 * (size_t)nv), v);
  bind_vertices(r, r->scratch);
  dr_mat4_identity(ident);
  set_model(r, ds, ident, ident3);
  /* ground pushed back furthest, shadow (drawn later) a little less, lines not at all */
  glEnable(GL_POLYGON_OFFSET_FILL);
  glPolygonOffset(2.0f, 4.0f);
  set_color(r, ground_rgb, DR_AMBIENT);
  glDrawArrays(GL_TRIANGLE_FAN, 0, 4);
  glDisable(GL_POLYGON_OFFSET_FILL);
  set_color(r, grid_rgb, 1.0f);
  glDrawArrays(GL_LINES, 4, n_minor - 4);
  set_color(r, grid_major_rgb, 1.0f);
  glDrawArrays(GL_LINES, n_minor, nv - n_minor);
}

/* model and normal matrices of prim p given its body's pose */
static void prim_matrices(const dr_render_prim *p, const float body[16], float model[16], float nrm[9]) {
  double pq[4], pp[3];
  float local[16], s[3];
  int c;
  pq[0] = p->quat[0]; pq[1] = p->quat[1]; pq[2] = p->quat[2]; pq[3] = p->quat[3];
  pp[0] = p->pos[0]; pp[1] = p->pos[1]; pp[2] = p->pos[2];
  dr_mat4_from_quat_pos(local, pq, pp);
  dr_mat4_mul(model, body, local);
  switch (p->shape) {
    case DR_PRIM_BOX: s[0] = p->half[0]; s[1] = p->half[1]; s[2] = p->half[2]; break;
    case DR_PRIM_CYLINDER: s[0] = s[1] = p->half[0]; s[2] = p->half[2]; break;
    default: s[0] = s[1] = s[2] = p->half[0]; break;
  }
  for (c = 0; c < 3; c++) {
    float sc = (float)fabs(s[c]) > 1e-6f ? (float)fabs(s[c]) : 1e-6f;
    /* normal matrix of R*S is R*S^-1 */
    nrm[c * 3 + 0] = model[c * 4 + 0] / sc;
    nrm[c * 3 + 1] = model[c * 4 + 1] / sc;
    nrm[c * 3 + 2] = model[c * 4 + 2] / sc;
    model[c * 4 + 0] *= sc;
    model[c * 4 + 1] *= sc;
    model[c * 4 + 2] *= sc;
  }
}

/* the vehicle's prims but those hidden in this frame: shadow (opaque prims flattened onto the
   ground), else the opaque prims, then the translucent ones blended without writing depth */
static void vehicle_draw(dr_render *r, const draw_state *ds, const dr_render_scene *scene, const float body_m[][16],
                         unsigned long long hidden, int shadow) {
  static const float ident3[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  float flatten[16];
  int i, pass;
  dr_mat4_identity(flatten);
  flatten[10] = 0.0f; /* vertical projection onto the ground: noon sun, shows where it will land */
  flatten[14] = scene->ground_z;
  for (pass = 0; pass < (shadow ? 1 : 2); pass++) {
    if (pass == 1) {
      glEnable(GL_BLEND);
      glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
      glDepthMask(GL_FALSE);
    }
    for (i = 0; i < scene->n_prims; i++) {
      const dr_render_prim *p = &scene->prims[i];
      float model[16], nrm[9];
      if ((i < 64 && ((hidden >> i) & 1ull)) || translucent(p) != pass) continue;
      prim_matrices(p, body_m[p->body], model, nrm);
      if (shadow) {
        dr_mat4_mul(model, flatten, model);
        set_model(r, ds, model, ident3);
        set_color(r, shadow_rgb, 1.0f);
      } else {
        set_model(r, ds, model, nrm);
        set_color(r, p->rgb, DR_AMBIENT);
        if (pass == 1) glUniform1f(r->u_alpha, p->alpha);
      }
      mesh_draw(r, &r->mesh[p->shape]);
    }
    if (pass == 1) {
      glDepthMask(GL_TRUE);
      glDisable(GL_BLEND);
    }
  }
}

static void contacts_draw(dr_render *r, const draw_state *ds, const dr_render_frame *frame, float fov_deg,
                          float force_max) {
  float half_view = (float)tan(fov_deg * DR_PI / 360.0);
  int i;
  for (i = 0; i < frame->n_contacts; i++) {
    const float *c = frame->contact_pos[i];
    float dx = c[0] - ds->eye[0], dy = c[1] - ds->eye[1], dz = c[2] - ds->eye[2];
    float rad = DR_CONTACT_RADIUS * 2.0f * half_view * (float)sqrt(dx * dx + dy * dy + dz * dz);
    float model[16], nrm[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, rgb[3];
    dr_mat4_identity(model);
    model[0] = model[5] = model[10] = rad;
    model[12] = c[0]; model[13] = c[1]; model[14] = c[2];
    dr_render_force_color_max(frame->contact_force[i], force_max, rgb);
    set_model(r, ds, model, nrm);
    set_color(r, rgb, 0.6f);
    mesh_draw(r, &r->mesh[DR_PRIM_SPHERE]);
  }
}

static int input_check(const dr_render_scene *scene, const dr_render_frame *frame, const dr_render_camera *cam,
                       char *err, size_t errlen) {
  int i, k;
  if (scene->n_prims < 0 || scene->n_prims > DR_RENDER_MAX_PRIMS)
    return dr_err_set(err, errlen, "scene n_prims %d out of range 0..%d", scene->n_prims, DR_RENDER_MAX_PRIMS);
  if (scene->n_bodies < 0 || scene->n_bodies > DR_RENDER_MAX_BODIES)
    return dr_err_set(err, errlen, "scene n_bodies %d out of range 0..%d", scene->n_bodies, DR_RENDER_MAX_BODIES);
  if (frame->n_contacts < 0 || frame->n_contacts > DR_RENDER_MAX_CONTACTS)
    return dr_err_set(err, errlen, "frame n_contacts %d out of range 0..%d", frame->n_contacts,
                      DR_RENDER_MAX_CONTACTS);
  for (i = 0; i < scene->n_prims; i++) {
    const dr_render_prim *p = &scene->prims[i];
    if (p->shape < DR_PRIM_BOX || p->shape > DR_PRIM_SPHERE)
      return dr_err_set(err, errlen, "prim %d: unknown shape %d", i, p->shape);
    if (p->body < 0 || p->body >= scene->n_bodies)
      return dr_err_set(err, errlen, "prim %d: body %d out of range 0..%d", i, p->body, scene->n_bodies - 1);
  }
  for (i = 0; i < scene->n_bodies; i++)
    for (k = 0; k < 3; k++)
      if (!isfinite(frame->body_pos[i][k]) || !isfinite(frame->body_quat[i][k]) || !isfinite(frame->body_quat[i][3]))
        return dr_err_set(err, errlen, "frame at t=%g s: body %d pose is not finite", frame->t, i);
  if (!(cam->distance > 0.0f) || !(cam->fov_deg > 0.0f && cam->fov_deg < 179.0f) || !isfinite(cam->target[0]) ||
      !isfinite(cam->target[1]) || !isfinite(cam->target[2]))
    return dr_err_set(err, errlen, "camera invalid: distance %g m must be > 0, fov %g deg in (0, 179)",
                      (double)cam->distance, (double)cam->fov_deg);
  return 0;
}

/* box filter ss x ss and flip GL's bottom-up RGBA to top-row-first RGB */
static void readback_resolve(const dr_render *r, unsigned char *rgb) {
  int ss = r->ss, sw = r->width * ss, x, y, i, j, c;
  for (y = 0; y < r->height; y++) {
    int row0 = (r->height - 1 - y) * ss;
    for (x = 0; x < r->width; x++)
      for (c = 0; c < 3; c++) {
        unsigned sum = 0;
        for (j = 0; j < ss; j++)
          for (i = 0; i < ss; i++) sum += r->readback[((size_t)(row0 + j) * (size_t)sw + (size_t)(x * ss + i)) * 4 + c];
        rgb[((size_t)y * (size_t)r->width + (size_t)x) * 3 + c] = (unsigned char)((sum + (unsigned)(ss * ss) / 2) / (unsigned)(ss * ss));
      }
  }
}

int dr_render_draw(dr_render *r, const dr_render_scene *scene, const dr_render_frame *frame,
                   const dr_render_camera *cam, unsigned char *rgb, char *err, size_t errlen) {
  dr_render_camera follow;
  float view[16], proj[16], body_m[DR_RENDER_MAX_BODIES][16], up[3] = {0, 0, 1}, light[3], ln, znear, line_range[2];
  draw_state ds;
  GLenum gl_err;
  int i;
  DR_ASSERT(r && scene && frame && rgb);
  if (!cam) {
    follow = dr_render_follow_camera(scene, frame, 0.0f);
    cam = &follow;
  }
  if (input_check(scene, frame, cam, err, errlen)) return 1;
  if (dr_egl_make_current(&r->egl, err, errlen)) return 1;

  for (i = 0; i < scene->n_bodies; i++) dr_mat4_from_quat_pos(body_m[i], frame->body_quat[i], frame->body_pos[i]);
  dr_camera_eye(cam, ds.eye);
  dr_mat4_look_at(view, ds.eye, cam->target, up);
  znear = cam->distance * 0.02f;
  if (znear < 0.01f) znear = 0.01f;
  if (znear > 0.5f) znear = 0.5f;
  dr_mat4_perspective(proj, cam->fov_deg, (float)r->width / (float)r->height, znear, DR_ZFAR);
  dr_mat4_mul(ds.viewproj, proj, view);
  ln = (float)sqrt(light_dir[0] * light_dir[0] + light_dir[1] * light_dir[1] + light_dir[2] * light_dir[2]);
  light[0] = light_dir[0] / ln; light[1] = light_dir[1] / ln; light[2] = light_dir[2] / ln;

  glBindFramebuffer(GL_FRAMEBUFFER, r->fbo);
  glViewport(0, 0, r->width * r->ss, r->height * r->ss);
  glClearColor(sky_rgb[0], sky_rgb[1], sky_rgb[2], 1.0f);
  glClearDepthf(1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  glGetFloatv(GL_ALIASED_LINE_WIDTH_RANGE, line_range);
  glLineWidth((float)r->ss < line_range[1] ? (float)r->ss : line_range[1]); /* about 1 px after downsampling */
  glUseProgram(r->prog);
  glEnableVertexAttribArray((GLuint)r->a_pos);
  glEnableVertexAttribArray((GLuint)r->a_nrm);
  glUniform3f(r->u_light, light[0], light[1], light[2]);
  glUniform3f(r->u_eye, ds.eye[0], ds.eye[1], ds.eye[2]);
  glUniform3f(r->u_sky, sky_rgb[0], sky_rgb[1], sky_rgb[2]);
  glUniform2f(r->u_fog, DR_FOG_START, DR_FOG_END);
  glUniform1f(r->u_lit, scene->unlit ? 0.0f : 1.0f);

  ground_draw(r, &ds, scene, cam->target);
  if (!scene->no_shadow) {
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(1.0f, 2.0f);
    vehicle_draw(r, &ds, scene, (const float(*)[16])body_m, frame->hidden, 1);
    glDisable(GL_POLYGON_OFFSET_FILL);
  }
  glEnable(GL_CULL_FACE);
  vehicle_draw(r, &ds, scene, (const float(*)[16])body_m, frame->hidden, 0);
  glDisable(GL_DEPTH_TEST); /* markers are annotations: always visible */
  contacts_draw(r, &ds, frame, cam->fov_deg, dr_render_scene_force_max(scene));
  glDisable(GL_CULL_FACE);

  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, r->width * r->ss, r->height * r->ss, GL_RGBA, GL_UNSIGNED_BYTE, r->readback);
  gl_err = glGetError();
  dr_egl_release(&r->egl);
  if (gl_err != GL_NO_ERROR) return dr_err_set(err, errlen, "GL error 0x%x while drawing t=%g s", (unsigned)gl_err, frame->t);
  readback_resolve(r, rgb);
  if (!scene->no_overlay) dr_hud_draw(rgb, r->width, r->height, frame, dr_render_scene_force_max(scene));
  return 0;
}
