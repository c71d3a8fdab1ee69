/* droprig/model.h: the vehicle model, built once from a validated scenario and shared,
 * read-only, by every trial and thread.
 *
 * Public header (C11, standard headers only). The path from a file to a model:
 *   dr_spec spec;  dr_config_load_spec("config/freefall-15m.yaml", sets, nsets, &spec, err, n);
 *   dr_model m;    dr_model_build(&spec, &m, err, n);
 * then dr_trial_run (droprig/trial.h) with &m. A dr_model is a plain value: it holds no
 * pointers and nothing to free; copy it, or drop it when done. The key table (what a scenario
 * can set, range, unit, doc) is droprig/spec.h, included here.
 *
 * Body reference point O_B is the hub centre; body axes are FLU (x forward, y left, z up).
 * The frame is one rigid body made of tagged parts (hub, arm_0..3, motor_0..3,
 * gear_0..3, stage guide, prop_0..3 discs). The lower carriage slides along body x on the frame; the
 * upper carriage with the battery slides along body y on the lower carriage. Masses and
 * inertias are computed from part geometry (parallel-axis theorem), not by the physics engine. */
#ifndef DROPRIG_MODEL_H
#define DROPRIG_MODEL_H
#include <stddef.h>
#include <stdio.h>

#include "errors.h"
#include "spec.h"

#ifdef __cplusplus
extern "C" {
#endif

/* drag coefficient a part's projected area takes (aero.c): aero.cd_box, aero.cd_arm,
 * aero.cd_cylinder, or none (prop discs: their drag is the aero.prop_area disc model) */
enum { DR_DRAG_BOX, DR_DRAG_ARM, DR_DRAG_CYLINDER, DR_DRAG_NONE };
/* the part classes, listed once: X(pass, ID, name, drag, r, g, b, label). From this list come
 * the enum, dr_part_classes[], the per-class result fields (loads.<name>.impulse and
 * .peak_force), the HDF5 columns, the report's part names and the film's colours.
 * New classes go at the end: first_contact_part stores the class number. */
#define DR_PART_CLASSES(X, pass)                                                      \
  X(pass, HUB, hub, DR_DRAG_BOX, 0.12f, 0.55f, 0.48f, "hub")         /* teal */        \
  X(pass, ARM, arm, DR_DRAG_ARM, 0.16f, 0.16f, 0.18f, "four arms")   /* carbon */      \
  X(pass, MOTOR, motor, DR_DRAG_CYLINDER, 0.88f, 0.24f, 0.08f, "four motors")         \
  X(pass, GEAR, gear, DR_DRAG_CYLINDER, 0.80f, 0.14f, 0.78f, "landing gear")          \
  X(pass, STAGE, stage, DR_DRAG_BOX, 0.16f, 0.34f, 0.88f, "stage, carriages, battery") \
  X(pass, PROP, prop, DR_DRAG_NONE, 0.62f, 0.64f, 0.66f, "four prop discs")

#define DR_CLASS_ENUM_(pass, ID, name, drag, r, g, b, label) DR_CLASS_##ID,
typedef enum { DR_PART_CLASSES(DR_CLASS_ENUM_, 0) DR_NCLASS } dr_part_class;
#undef DR_CLASS_ENUM_
typedef struct dr_part_class_info {
  const char *name;   /* "hub", ... (result paths loads.<name>.*) */
  int drag;           /* DR_DRAG_* */
  float rgb[3];       /* film colour, linear 0..1 */
  const char *label;  /* what the report calls the class */
} dr_part_class_info;
extern const dr_part_class_info dr_part_classes[DR_NCLASS];
typedef enum { DR_SHAPE_BOX, DR_SHAPE_CYLINDER, DR_SHAPE_CAPSULE } dr_shape;
enum { DR_BODY_FRAME = 0, DR_BODY_CARRIAGE_X = 1, DR_BODY_CARRIAGE_Y = 2, DR_NBODY = 3 };
#define DR_MAX_PARTS 24
#define DR_NARM 4

extern const char *const dr_class_names[DR_NCLASS]; /* dr_part_classes[c].name */

typedef struct dr_part {
  char name[16];   /* e.g. "arm_2" */
  int cls;         /* dr_part_class; carriages and battery count as stage */
  int arm;         /* arm number 0..3 for arm/motor/gear parts, else -1 */
  int body;        /* DR_BODY_* */
  int shape;       /* dr_shape; cylinder and capsule axes along part z */
  double half[3];  /* m: box half extents; cylinder/capsule: radius, radius, half length (capsule: of its cylinder) */
  double pos[3];   /* m, part centre relative to O_B, stage centred */
  double rot[9];   /* part axes in body axes */
  double mass;     /* kg */
  int inertia_given;  /* 1: inertia below instead of the shape's (a vehicle file or URDF gave it) */
  double inertia[9];  /* kg m^2, about the part centre, part axes (when inertia_given) */
} dr_part;

typedef struct dr_body_model {
  char name[16];
  double mass;        /* kg */
  double com[3];      /* m, relative to O_B, stage centred */
  double inertia[3];  /* kg m^2, principal moments about com along body axes */
} dr_body_model;

/* a part with drag, prepared for src/aero.c (dr_aero_table): force on it
 * F = -k area(v_part) v_part with the part's velocity v_part through the air (body axes) */
typedef struct dr_drag_part {
  int body;          /* DR_BODY_* */
  int shape;         /* dr_shape */
  int rotated;       /* 1: part axes differ from body axes (rot applies) */
  double rel[3];     /* m, part centre from its body's CoM, body axes */
  double rot[9];     /* part axes in body axes */
  double cd;         /* -, drag coefficient of its area */
  double k;          /* kg/m^3, rho Cd / 2 */
  double area[3];    /* box: areas across part x, y, z (m^2); cylinder/capsule: side 2 r L, end pi r^2 */
} dr_drag_part;

typedef struct dr_model {
  dr_spec spec;                       /* the validated spec the model was built from (user units) */
  dr_spec_si si;                      /* the same in SI (rad, rad/s, m/s^2): what the simulation reads */
  int n_parts;
  dr_part parts[DR_MAX_PARTS];        /* frame parts first, then carriage_x, carriage_y, battery */
  int n_frame_parts;                  /* children of the frame compound */
  dr_body_model body[DR_NBODY];
  double total_mass;                  /* kg */
  double com[3];                      /* m, system CoM relative to O_B, stage centred */
  double inertia[9];                  /* kg m^2, system inertia about com, body axes, stage centred */
  double arm_root[DR_NARM][3];        /* m, arm root points relative to O_B */
  double arm_dir[DR_NARM][3];         /* unit arm axes (body) */
  double reach;                       /* m, largest distance of any part point from the frame CoM */
  double part_rel[DR_MAX_PARTS][3];   /* m, part centre relative to its body's CoM (body axes) */
  double part_reach[DR_NBODY];        /* m, per body: bound on any of its parts' points' distance from its CoM
                                         (|part_rel| + the part's sum of half extents, sim.c want_substeps) */
  double prop_rel[DR_NARM][3];        /* m, propeller disc centres relative to the frame CoM */
  int gear_part[DR_NARM];             /* part index of leg i (gear_i) */
  int gear_child[DR_NARM];            /* its child index in the frame compound */
  int battery_part;                   /* part index of the battery */
  int prop_child[DR_NARM];            /* child index of prop disc i in the frame compound (-1: no discs) */
  int child_part[DR_NBODY][DR_MAX_PARTS]; /* part index of child c of body b's compound (-1: none; dr_part_of_child) */
  int n_drag;                         /* parts with drag (src/aero.c) */
  dr_drag_part drag[DR_MAX_PARTS];
  /* derived simulation constants */
  double g;                           /* m/s^2 */
  double dt;                          /* s */
  double omega0[3];                   /* rad/s body rates at release */
  double roll0, pitch0, yaw0;         /* rad */
} dr_model;

/* build the model; returns DR_OK, or DR_BAD_INPUT with a message for geometry that cannot
 * work (DR_FAIL: an internal inconsistency) */
dr_rc dr_model_build(const dr_spec *spec, dr_model *m, char *err, size_t errlen);

/* a scenario file into *spec: defaults, then path (a YAML file; may be NULL), then the nsets
 * `key=value` overrides of sets, then dr_spec_validate. DR_OK; DR_BAD_INPUT with a message
 * naming file:line, key, value, range and unit; DR_FAIL when out of memory. */
dr_rc dr_config_load_spec(const char *path, const char *const *sets, int nsets, dr_spec *spec,
                          char *err, size_t errlen);
/* the same, then dr_spec_check_runnable (what a trial needs beyond validation), its message put
 * to the key the user gave like a validation error's */
dr_rc dr_config_load_trial_spec(const char *path, const char *const *sets, int nsets, dr_spec *spec,
                                char *err, size_t errlen);

#ifdef __cplusplus
}
#endif
#endif
