/* urdf.h: a URDF file read through liburdfdom (src/urdf_shim.cpp), the only door to it.
 *
 * The shim walks urdfdom's link tree from its root and hands back plain data: each link's
 * frame, inertial and collision geometries in the root link's frame (joint origins composed,
 * at joint position zero). Deciding what the links mean (part classes, which joints may move)
 * is src/vehicle.c's business. urdfdom's own messages (a second root link, a joint naming a
 * missing link, bad XML) are caught and returned in err, never printed. */
#ifndef DR_URDF_H
#define DR_URDF_H
#include <stddef.h>

#include "dr_rc.h"

#ifdef __cplusplus
extern "C" {
#endif

#define DR_URDF_MAX_LINKS 64
#define DR_URDF_MAX_GEOMS 4
#define DR_URDF_NAME 64
enum { DR_URDF_BOX, DR_URDF_CYLINDER, DR_URDF_SPHERE, DR_URDF_MESH };
/* the joint to a link's parent: urdfdom's types, in its order */
enum { DR_URDF_JOINT_NONE, DR_URDF_JOINT_REVOLUTE, DR_URDF_JOINT_CONTINUOUS, DR_URDF_JOINT_PRISMATIC,
       DR_URDF_JOINT_FLOATING, DR_URDF_JOINT_PLANAR, DR_URDF_JOINT_FIXED };

typedef struct dr_urdf_geom {
  int type;          /* DR_URDF_BOX, ... */
  double size[3];    /* m: box full size x y z; cylinder radius, length (along its z); sphere radius */
  double pos[3];     /* m, centre in the root frame */
  double rot[9];     /* geometry axes in root axes */
  char mesh[512];    /* DR_URDF_MESH: the filename as written */
} dr_urdf_geom;

typedef struct dr_urdf_link {
  char name[DR_URDF_NAME];
  char joint[DR_URDF_NAME]; /* joint to its parent ("" for the root) */
  int joint_type;           /* DR_URDF_JOINT_* (NONE for the root) */
  int parent;               /* index of the parent link, -1 for the root */
  double pos[3], rot[9];    /* m, link frame in the root frame */
  int has_inertial;
  double mass;              /* kg (as written: may be zero or negative) */
  double com[3];            /* m, centre of mass in the root frame */
  double inertia[9];        /* kg m^2 about com, root axes */
  int n_geom;               /* collision geometries (the first DR_URDF_MAX_GEOMS) */
  int n_geom_file;          /* how many the file gives */
  dr_urdf_geom geom[DR_URDF_MAX_GEOMS];
} dr_urdf_link;

typedef struct dr_urdf {
  int n_links;              /* links reached from the root, root first (depth first) */
  dr_urdf_link link[DR_URDF_MAX_LINKS];
} dr_urdf;

/* read path (a regular file of at most 1 MiB); DR_OK, or DR_BAD_INPUT with "PATH: what is
 * wrong" in err (DR_FAIL: out of memory) */
dr_rc dr_urdf_read(const char *path, dr_urdf *u, char *err, size_t errlen);

#ifdef __cplusplus
}
#endif
#endif
