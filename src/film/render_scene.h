/* render_scene.h: droprig's vehicle and trial state as input to the scene-agnostic renderer
 * (src/render/render.h): the part list of a dr_model becomes primitives attached to the three
 * rigid bodies, a dr_state becomes a frame (body poses, contact markers, overlay values), and a
 * follow camera is aimed so that the release tilt / tumble is seen side-on.
 *
 * Colours are by part class; the battery (class stage) has its own colour. Capsules (the
 * landing-gear legs) are drawn as a cylinder with a sphere at each end, and each leg also has
 * a broken form shown once it breaks; the prop discs are drawn translucent. */
#ifndef DR_RENDER_SCENE_H
#define DR_RENDER_SCENE_H
#include <stddef.h>

#include "dr_rc.h"
#include "render.h"
#include "rig.h"
#include "sim.h"

/* colour groups: the part classes plus the battery */
/* colour groups: the part classes (same numbers), then the battery */
enum { DR_RCOL_HUB = DR_CLASS_HUB, DR_RCOL_ARM = DR_CLASS_ARM, DR_RCOL_MOTOR = DR_CLASS_MOTOR, DR_RCOL_GEAR = DR_CLASS_GEAR,
       DR_RCOL_STAGE = DR_CLASS_STAGE, DR_RCOL_PROP = DR_CLASS_PROP, DR_RCOL_BATTERY = DR_NCLASS, DR_NRCOL };
extern const char *const dr_render_group_names[DR_NRCOL]; /* "hub" ... "stage", "battery" */
/* 0..1 RGB of each group: hub teal, arms carbon black, motors red-orange, gear magenta,
   stage guide and carriages blue, battery yellow (distinct hues; contact markers use the
   renderer's blue..red force ramp on top) */
extern const float dr_render_group_rgb[DR_NRCOL][3];

/* colour group of a part */
int dr_render_part_group(const dr_part *p);

/* primitives of every part, attached to its body (prim positions relative to the body CoM).
   ground_z is the world height of the ground grid. Returns DR_OK, or DR_FAIL with err when the
   model needs more primitives than the renderer holds. */
dr_rc dr_render_scene_from_model(const dr_model *m, double ground_z, dr_render_scene *scene, char *err, size_t errlen);

/* the prims a frame leaves out (dr_render_frame.hidden) for the gear legs broken so far
   (bit i: leg i, dr_state.gear_broken): a broken leg is drawn snapped (its root half, a dark
   knob, the outer half swung out), an intact one whole */
unsigned long long dr_render_frame_hidden(const dr_render_scene *scene, int broken_legs);

/* frame from the state after a physics step of length h (s): body poses, contacts with an
   impulse (force = |impulse| / h, world points = physics points + s->origin), tilt (deg) and
   height (m, the vehicle's lowest point above the ground). t is the time shown. h <= 0: no
   contact markers. */
void dr_render_frame_from_state(const dr_model *m, const dr_state *s, double t, double h, dr_render_frame *f);

/* azimuth (deg) of a camera that looks along the horizontal axis the vehicle is tilted or
   spinning about at release (so the fall and tumble are seen side-on), turned by 25 deg for
   depth; the renderer's default 30 deg when the release is level and not spinning. */
float dr_render_release_azimuth(const dr_model *m);

#endif
