/* phys.h: the only door to Bullet. A small C API over one btDiscreteDynamicsWorld; no
 * Bullet type crosses it. Doubles in, Bullet's single-precision floats inside.
 *
 * Contact model: the ground is a static plane, in the world only while active. The law
 * belongs to a part (compound child): its stiffness k and damping c are shared among the
 * part's contact points by depth (w_i = x_i / sum x_j), so the force does not depend on how
 * many points Bullet reports; each point is Bullet's implicit spring-damper with
 * ERP = h k_i / (h k_i + c_i) and CFM = 1 / (h k_i + c_i); split impulse is off so the
 * spring acts on velocity. Hunt-Crossley: c_i = lambda x_i w_i (x_i the depth at the start
 * of the step). Friction is Coulomb with two directions; restitution is Bullet's
 * (product of the pair; vehicle bodies are set to 1 so the ground's value is used). */
#ifndef DR_PHYS_H
#define DR_PHYS_H
#include <stddef.h>
#include <stdint.h>
#ifdef __cplusplus
extern "C" {
#endif

typedef struct dr_phys dr_phys;

/* m: in the per-part contact law a point's share is max(x_i, eps) / sum max(x_j, eps), so points
 * at (or short of) zero depth share equally (the energy audit in sim.c weighs them the same way) */
#define DR_PHYS_SHARE_EPS 1e-6

#define DR_PHYS_MAX_SHAPES 24

typedef struct dr_phys_shape {
  int shape;        /* 0 box, 1 cylinder (axis z), 2 capsule (axis z) */
  double half[3];   /* m, box half extents; cylinder/capsule: radius, radius, half length */
  double pos[3];    /* m, relative to the body's centre of mass, body axes */
  double rot[9];    /* shape axes in body axes (row-major) */
} dr_phys_shape;

typedef struct dr_phys_body_def {
  double mass;        /* kg */
  double inertia[3];  /* kg m^2, principal, body axes */
  int n_shapes;
  dr_phys_shape shapes[DR_PHYS_MAX_SHAPES];
  double pos[3];      /* m, world position of the CoM */
  double quat[4];     /* body-to-world x, y, z, w */
  double vel[3];      /* m/s, world */
  double omega[3];    /* rad/s, world */
} dr_phys_body_def;

typedef struct dr_phys_world_def {
  double gravity;           /* m/s^2, acting along -z */
  int ground;               /* 1 = ground box present */
  double ground_z;          /* m, world height of the ground surface */
  double friction;          /* - */
  double restitution;       /* - */
  double stiffness;         /* N/m per part (compound child), shared among its points by depth */
  double damping;           /* N s/m per part (Kelvin-Voigt) */
  int hunt_crossley;        /* 1: damping lambda x (depth) instead of a constant */
  double hc_lambda;         /* N s/m^2, Hunt-Crossley damping per part */
  int solver_iterations;
} dr_phys_world_def;

typedef struct dr_phys_contact {
  int body;            /* vehicle body index (as returned by dr_phys_add_body) */
  int child;           /* child shape index in that body's compound */
  double point[3];     /* m, world, on the vehicle */
  double impulse[3];   /* N s, world, on the vehicle during the last step (normal + friction) */
  double normal_impulse; /* N s */
  double distance;     /* m, signed separation (negative = penetration) */
} dr_phys_contact;

/* a part's own spring in series with the ground's (a landing-gear leg that strokes): with
 * ground stiffness kg and the part's kl, depth x (the rigid shape's penetration) splits into
 * the leg's compression d and the ground's x - d with kl d = kg (x - d) until d reaches the
 * stroke s, so F = ks x, ks = kg kl / (kg + kl), up to x* = s (1 + kl / kg); beyond, the leg
 * sits on its hard stop and F = kg (x - s) (dr_phys_part_law_eval: the static law). In the
 * solve both dampers act through the leg's massless node, solved exactly each step with its
 * compression as state (phys_leg.cpp, dr_phys_part_stroke). A broken
 * part carries nothing: its ground points are dropped before the solve. */
typedef struct dr_phys_part_law {
  double stiffness;   /* N/m, the part's own spring along the contact normal (0: rigid part) */
  double damping;     /* N s/m, its damper, parallel to its spring */
  double stroke;      /* m, the part's travel to its hard stop */
  int broken;         /* 1: the part carries no load */
} dr_phys_part_law;
/* the law above for depth x (m) of one part: stiffness k (N/m) and depth xe (m) of the
 * equivalent spring F = k xe the solver sees, the leg's compression d (m) and the energy
 * stored in both springs (J); ground_k: the ground's stiffness of the part */
void dr_phys_part_law_eval(const dr_phys_part_law *law, double ground_k, double x, double *k, double *xe,
                           double *d, double *energy);

/* a stroking part's leg compression along its axis (m) after the last step and before it, and
 * the node's travel along the contact normal before it (m; the leg's compression is that times
 * |cos| of its axis to the normal): its massless node between the part's and the ground's
 * spring-dampers, solved exactly each step (phys_leg.cpp; the quasi-static split of
 * dr_phys_part_law_eval no longer drives the solve) */
void dr_phys_part_stroke(const dr_phys *p, int body, int child, double *now, double *before, double *normal_before);
/* t seconds of flight without physics steps (the coasted flight, src/coast.h): every stroking
 * part's leg extends on its own damper, d exp(-k t / c) */
void dr_phys_part_relax(dr_phys *p, double t);

dr_phys *dr_phys_create(const dr_phys_world_def *def);
void dr_phys_destroy(dr_phys *p);
/* empties p and sets it up as dr_phys_create(def) would: a per-thread world reused across
 * trials, stepping bit-identically to a new one (the broadphase and solver are reset to their
 * constructed state; only allocations are kept) */
void dr_phys_reset(dr_phys *p, const dr_phys_world_def *def);
int dr_phys_add_body(dr_phys *p, const dr_phys_body_def *def);
/* give child `child` of body `body` its own law (the default is rigid: the ground's alone) */
void dr_phys_set_part_law(dr_phys *p, int body, int child, const dr_phys_part_law *law);
/* end stops of a slider: beyond lo or hi a unilateral, implicit spring-damper pushes the
 * carriage back, F = stiffness x + damping dx/dt (x the depth beyond the stop; pushes only) */
typedef struct dr_phys_stop_def {
  double lo, hi;        /* m, slider coordinate of the stops */
  double stiffness;     /* N/m */
  double damping;       /* N s/m */
  double mass;          /* kg, reduced mass of the two sides along the axis (0: the row's own) */
} dr_phys_stop_def;

/* prismatic joint: axis = x axis of frame_a (in body a), with compliant end stops */
int dr_phys_add_slider(dr_phys *p, int body_a, int body_b, const double pos_a[3], const double rot_a[9],
                       const double pos_b[3], const double rot_b[9], const dr_phys_stop_def *stop);
/* N, force the end stops applied to body B along the slider axis in the last step */
double dr_phys_slider_stop_force(dr_phys *p, int joint);
/* hinge between a body and the fixed world, at pivot (body coordinates) about axis (body);
 * locked: a motor holds the hinge angle (for static torque measurements) */
int dr_phys_add_world_hinge(dr_phys *p, int body, const double pivot[3], const double axis[3], int locked);
/* torque (N m) the hinge applied to its body during the last step, about the world axis
 * through the pivot point (world), from Bullet's joint feedback */
double dr_phys_hinge_torque(dr_phys *p, int joint, const double pivot_world[3], const double axis_world[3]);
/* velocity motor on a slider: the solver drives the joint rate to `velocity` (m/s) with at
 * most `max_force` (N), i.e. impulse max_force * h per step */
void dr_phys_slider_drive(dr_phys *p, int joint, double velocity, double max_force);
/* N, force the slider's drive applied to its body B along the slider axis in the last step
 * (the motor only; the end stops: dr_phys_slider_stop_force), from joint feedback */
double dr_phys_slider_force(dr_phys *p, int joint);
/* external force (N, through the CoM) and torque (N m) for the next step only */
void dr_phys_apply_force_torque(dr_phys *p, int body, const double f[3], const double torque[3]);
void dr_phys_step(dr_phys *p, double h);
/* the joints' position correction for the following steps: Bullet's ERP (0.2) times scale (<= 1).
 * Bullet corrects a joint's position error e at the speed ERP e / h, so a step much shorter than
 * the ones around it (a located touchdown, src/sim_policy.c) turns the slider rows' error into a
 * transient of metres per second; scale = h / h_nominal keeps the correction speed of h_nominal */
void dr_phys_set_joint_erp_scale(dr_phys *p, double scale);
/* sequential-impulse iterations of the following steps (free flight needs fewer than an impact) */
void dr_phys_set_solver_iterations(dr_phys *p, int iterations);
/* solver iterations for the slider rows only (not the end stops, not a hinge), at most the
 * world's; <= 0: the world's */
void dr_phys_set_joint_iterations(dr_phys *p, int iterations);
/* droprig bench's reference: a bare Bullet world of the given bodies (body 0 the frame, then
 * the carriages) on two plain btSliderConstraints (body 0-1 along x, 1-2 along y of the given
 * joint frames, Bullet's own +-travel limits), the ground plane with Bullet's default contact,
 * fixed steps of h for t_total seconds, def's gravity, friction and solver iterations and
 * nothing else (no drag, drive, contact law or gyroscopic correction); returns the thread CPU
 * time (s) of the stepping, -1 on failure */
double dr_phys_bench_bare(const dr_phys_world_def *def, const dr_phys_body_def bodies[3],
                          const double pos_x[3], const double pos_y[3], double travel, double h,
                          double t_total);
/* measure the time spent inside Bullet's stepSimulation (for droprig bench) */
void dr_phys_set_timing(dr_phys *p, int on);
double dr_phys_bullet_seconds(const dr_phys *p);
void dr_phys_get_body(dr_phys *p, int body, double pos[3], double quat[4], double vel[3], double omega[3]);
/* set a body's state (physics-world position, attitude (x, y, z, w), velocity, angular
 * velocity), as the reduced flight integrator hands it over (src/coast.h) */
void dr_phys_set_body(dr_phys *p, int body, const double pos[3], const double quat[4], const double vel[3],
                      const double omega[3]);
/* Stage lock. on: the vehicle's bodies become one rigid body for the following steps: their
 * joints and bodies leave the world, one body with all their shapes, the total mass and the
 * inertia about the common CoM (in its principal axes) joins it with the same momentum and
 * angular momentum (the bodies' relative motion is projected out). off: the bodies and joints
 * come back, moving with the locked body's rigid motion. While locked, dr_phys_get_body,
 * _apply_force_torque, _contacts and _min_z work per body as before, dr_phys_slider_force
 * gives the axial force the slider carried over the last step (from the momentum balance of
 * its side), dr_phys_slider_stop_force 0, and dr_phys_set_body must not be called (the caller
 * locks only where the slider motors hold their carriages within their force limits, away
 * from the stops, sim.c). Returns 0, -1 when there is nothing to lock (one body). */
int dr_phys_lock_bodies(dr_phys *p, int on);
/* builds the locked body and which bodies ride on each slider (once, after the bodies and
 * joints are added; dr_phys_lock_bodies does it at its first call otherwise) so that no step
 * allocates or derives them */
void dr_phys_lock_prepare(dr_phys *p);
/* A locked step stands only if no slider carried more than its motor's force limit; otherwise
 * dr_phys_step takes it again from the same state unlocked (and the bodies stay unlocked).
 * dr_phys_locked: 1 while locked; dr_phys_lock_counts: locked steps taken, and of them redone. */
int dr_phys_locked(const dr_phys *p);
/* m/s: while locked, the solver stops iterating once no row's velocity changes by more than
 * this in an iteration (Bullet's least-squares residual threshold, squared); 0: always the set
 * iterations */
void dr_phys_set_lock_tolerance(dr_phys *p, double tolerance);
void dr_phys_lock_counts(const dr_phys *p, long *steps, long *redone);
/* translate every body and the ground by -d (keeps the vehicle near the origin) */
void dr_phys_shift(dr_phys *p, const double d[3]);
double dr_phys_ground_z(const dr_phys *p);
/* Bullet's memory (src/physics/phys_alloc.cpp, docs/bullet-hooks.md): every Bullet allocation
 * comes from an arena of the calling thread, reserved when a world is made there. The calling
 * thread's figures: */
typedef struct dr_phys_alloc_info {
  double reserved;            /* bytes in the thread's arena chunks */
  double in_use;              /* bytes in its live blocks */
  long heap_blocks;           /* Bullet blocks this thread took from malloc instead (arena used up) */
  long heap_blocks_unowned;   /* the same on threads with no arena (all threads) */
} dr_phys_alloc_info;
void dr_phys_alloc_stats(dr_phys_alloc_info *info);
/* the solver's convergence diagnostic (droprig bench; read-only: results are bit-identical
 * with it on). For every step with contacts, after its last iteration: how far one more
 * iteration would still move a row (m/s, the largest per kind of row), in decade bins
 * [0, 1e-5), [1e-5, 1e-4), [1e-4, 1e-3), [1e-3, inf) */
#define DR_PHYS_CONV_BINS 4
void dr_phys_set_diagnostics(dr_phys *p, int on);
/* the bins so far for the steps taken with the stage locked (locked = 1) or not (0), per kind
 * of row: counts[0] the joint rows (sliders, end stops), [1] friction, [2] contact normals;
 * returns that number of steps */
long dr_phys_convergence(const dr_phys *p, int locked, long counts[3][DR_PHYS_CONV_BINS]);
/* put the ground plane into the world (on) or take it out; it starts out */
void dr_phys_ground_active(dr_phys *p, int on);
/* body b's compound bounding box in its own frame (what dr_phys_min_z transforms): centre and
 * half extents, margin included (m) */
void dr_phys_body_box(const dr_phys *p, int body, double center[3], double half[3]);
/* lowest z of all dynamic bodies' bounding boxes (conservative) */
double dr_phys_min_z(dr_phys *p);
/* contacts between vehicle bodies and the ground after the last step; returns the count
 * (at most max are written) */
int dr_phys_contacts(dr_phys *p, dr_phys_contact *out, int max);

#ifdef __cplusplus
}
#endif
#endif
