/* vehicle.h: the frame as data, a YAML part list (rig.vehicle) or a URDF file (rig.urdf).
 *
 * The file gives the frame's parts (shape, size, mass, pose, class, arm or leg index, and
 * optionally each part's inertia); the CoM device module (the stage guide, the two carriages,
 * the battery: rig.stage_*, rig.carriage_*, battery.*, stage.mount) is stacked at the
 * vehicle's mount point as in the parametric rig. dr_model_build (rig.c) calls
 * dr_vehicle_parts once when either key is set: nothing in the step loop reads files.
 * Format, class rules and limits: docs/vehicles.md.
 *
 * This slice still has the simulation's shape: DR_NARM = 4 arm sets (one arm and one motor
 * each, props optional), at most DR_NARM legs (all four with gear.model = compliant), the
 * device present, body axes principal. Anything else is refused with DR_BAD_INPUT naming
 * the file, the part or link and what is wrong. */
#ifndef DR_VEHICLE_H
#define DR_VEHICLE_H
#include <stdio.h>

#include "rig.h"

#define DR_VEHICLE_NAME 64
typedef struct dr_vehicle {
  char source[DR_SPEC_TEXT_MAX];         /* the file */
  int n_parts;                           /* frame parts in file order (the device guide not counted) */
  dr_part parts[DR_MAX_PARTS];           /* body DR_BODY_FRAME; arm: arm index (arm, motor, prop) or leg index (gear) */
  char origin[DR_MAX_PARTS][DR_VEHICLE_NAME]; /* where each part came from: "line N" or "link NAME" */
  int has_root[DR_MAX_PARTS];
  double root[DR_MAX_PARTS][3];          /* m, arm parts: where the root bending moment is taken (default: inner end) */
  int guide_at;                          /* the device guide goes before part guide_at (n_parts: after the last) */
  char guide_name[16];                   /* its part name ("stage" unless the list names it) */
  int has_mount[2];                      /* given for stage.mount under [0], over [1] */
  double mount[2][3];                    /* m, centre of the guide's face that meets the frame */
} dr_vehicle;

/* 1 when rig.vehicle or rig.urdf is set */
int dr_vehicle_wanted(const dr_spec *s);
/* the file rig.vehicle or rig.urdf names ("" when none) */
const char *dr_vehicle_source(const dr_spec *s);
/* a part class from its DR_PART_CLASSES name; -1 when there is none of that name */
int dr_vehicle_class(const char *name);

/* read a YAML part list; DR_OK, or DR_BAD_INPUT with "FILE:LINE: part 'NAME': key: what" */
dr_rc dr_vehicle_load(const char *path, dr_vehicle *v, char *err, size_t errlen);
/* read a URDF (src/urdf.h) with the class patterns of rig.urdf_classes ("[pat=class, ...]",
 * may be "" or NULL); DR_OK, or DR_BAD_INPUT with "FILE: link 'NAME': what" */
dr_rc dr_vehicle_load_urdf(const char *path, const char *classes, dr_vehicle *v, char *err, size_t errlen);
/* the rules of this slice (arm sets, legs, part count) for spec s; DR_OK or DR_BAD_INPUT */
dr_rc dr_vehicle_check(const dr_vehicle *v, const dr_spec *s, char *err, size_t errlen);
/* the model's parts (frame, then the device's carriage_x, carriage_y, battery), arm_root,
 * arm_dir, battery_part and n_frame_parts from the file spec names (gear_part, gear_child and
 * prop_child follow from the parts in dr_model_build, as for the parametric rig) */
dr_rc dr_vehicle_parts(const dr_spec *s, dr_model *m, char *err, size_t errlen);

/* the part table of `droprig rig`: class, index, shape, mass, centre, inertia (about the
 * part centre, body axes), then the bodies' and the system's totals */
void dr_vehicle_print(const dr_model *m, FILE *f);

#endif
