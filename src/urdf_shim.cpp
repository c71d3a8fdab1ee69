// urdf_shim.cpp: liburdfdom behind src/urdf.h. No urdfdom type leaves this file.
#include "urdf.h"

#include <sys/stat.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <mutex>
#include <new>
#include <sstream>
#include <string>
#include <vector>

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

namespace {

// urdfdom reports through console_bridge's process-wide handler: catch its errors instead of
// printing them (one parse at a time: campaign threads build models concurrently)
class CaptureHandler : public console_bridge::OutputHandler {
 public:
  std::string first;
  void log(const std::string &text, console_bridge::LogLevel level, const char *, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first.empty()) first = text;
  }
};
std::mutex parse_mutex;

void quat_m3(const urdf::Rotation &q, double m[9]) {
  double x = q.x, y = q.y, z = q.z, w = q.w;
  m[0] = 1 - 2 * (y * y + z * z); m[1] = 2 * (x * y - z * w); m[2] = 2 * (x * z + y * w);
  m[3] = 2 * (x * y + z * w); m[4] = 1 - 2 * (x * x + z * z); m[5] = 2 * (y * z - x * w);
  m[6] = 2 * (x * z - y * w); m[7] = 2 * (y * z + x * w); m[8] = 1 - 2 * (x * x + y * y);
}
void mul(double o[9], const double a[9], const double b[9]) {
  double t[9];
  for (int r = 0; r < 3; r++)
    for (int c = 0; c < 3; c++) t[r * 3 + c] = a[r * 3] * b[c] + a[r * 3 + 1] * b[3 + c] + a[r * 3 + 2] * b[6 + c];
  std::memcpy(o, t, sizeof t);
}
// frame (p, R) composed with a pose given in it
void compose(const double p[3], const double R[9], const urdf::Pose &pose, double po[3], double Ro[9]) {
  double v[3] = {pose.position.x, pose.position.y, pose.position.z}, Rl[9];
  for (int i = 0; i < 3; i++) po[i] = p[i] + R[i * 3] * v[0] + R[i * 3 + 1] * v[1] + R[i * 3 + 2] * v[2];
  quat_m3(pose.rotation, Rl);
  mul(Ro, R, Rl);
}
void copy_name(char *dst, const std::string &s) { std::snprintf(dst, DR_URDF_NAME, "%s", s.c_str()); }

struct Walk {
  dr_urdf *u;
  const char *path;
  char *err;
  size_t errlen;
  bool failed = false;
  void link(const urdf::LinkConstSharedPtr &l, int parent, const double p[3], const double R[9], int depth) {
    if (failed) return;
    if (u->n_links >= DR_URDF_MAX_LINKS || depth > DR_URDF_MAX_LINKS) {
      std::snprintf(err, errlen, "%s: more than %d links", path, DR_URDF_MAX_LINKS);
      failed = true;
      return;
    }
    int idx = u->n_links++;
    dr_urdf_link *k = &u->link[idx];
    std::memset(k, 0, sizeof *k);
    copy_name(k->name, l->name);
    k->parent = parent;
    std::memcpy(k->pos, p, sizeof k->pos);
    std::memcpy(k->rot, R, sizeof k->rot);
    if (l->parent_joint) {
      copy_name(k->joint, l->parent_joint->name);
      k->joint_type = (int)l->parent_joint->type;
    }
    if (l->inertial) {
      const urdf::Inertial &in = *l->inertial;
      double Ri[9], I[9] = {in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz}, t[9], Rt[9];
      k->has_inertial = 1;
      k->mass = in.mass;
      compose(p, R, in.origin, k->com, Ri);
      // about the CoM in root axes: Ri I Ri^T
      for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) Rt[r * 3 + c] = Ri[c * 3 + r];
      mul(t, Ri, I);
      mul(k->inertia, t, Rt);
    }
    k->n_geom_file = (int)l->collision_array.size();
    if (k->n_geom_file == 0 && l->collision) k->n_geom_file = 1;
    for (int g = 0; g < k->n_geom_file && k->n_geom < DR_URDF_MAX_GEOMS; g++) {
      const urdf::CollisionSharedPtr c = l->collision_array.empty() ? l->collision : l->collision_array[(size_t)g];
      if (!c || !c->geometry) continue;
      dr_urdf_geom *ge = &k->geom[k->n_geom++];
      compose(p, R, c->origin, ge->pos, ge->rot);
      switch (c->geometry->type) {
        case urdf::Geometry::BOX: {
          const urdf::Box &b = static_cast<const urdf::Box &>(*c->geometry);
          ge->type = DR_URDF_BOX;
          ge->size[0] = b.dim.x; ge->size[1] = b.dim.y; ge->size[2] = b.dim.z;
          break;
        }
        case urdf::Geometry::CYLINDER: {
          const urdf::Cylinder &y = static_cast<const urdf::Cylinder &>(*c->geometry);
          ge->type = DR_URDF_CYLINDER;
          ge->size[0] = y.radius; ge->size[1] = y.length;
          break;
        }
        case urdf::Geometry::SPHERE:
          ge->type = DR_URDF_SPHERE;
          ge->size[0] = static_cast<const urdf::Sphere &>(*c->geometry).radius;
          break;
        default:
          ge->type = DR_URDF_MESH;
          std::snprintf(ge->mesh, sizeof ge->mesh, "%s", static_cast<const urdf::Mesh &>(*c->geometry).filename.c_str());
          break;
      }
    }
    for (const urdf::LinkSharedPtr &child : l->child_links) {
      double pc[3], Rc[9];
      compose(p, R, child->parent_joint->parent_to_joint_origin_transform, pc, Rc);
      link(child, idx, pc, Rc, depth + 1);
    }
  }
};

dr_rc read_text(const char *path, std::string &text, char *err, size_t errlen) {
  struct stat st;
  if (stat(path, &st) != 0) {
    std::snprintf(err, errlen, "%s: cannot read: %s", path, std::strerror(errno));
    return DR_BAD_INPUT;
  }
  if (!S_ISREG(st.st_mode) || st.st_size > (1 << 20)) {
    std::snprintf(err, errlen, "%s: not a regular file of at most 1 MiB", path);
    return DR_BAD_INPUT;
  }
  std::ifstream f(path, std::ios::binary);
  std::ostringstream ss;
  ss << f.rdbuf();
  if (!f) {
    std::snprintf(err, errlen, "%s: cannot read", path);
    return DR_BAD_INPUT;
  }
  text = ss.str();
  if (text.find('\0') != std::string::npos) {
    std::snprintf(err, errlen, "%s: holds a NUL byte: not a URDF (XML) file", path);
    return DR_BAD_INPUT;
  }
  return DR_OK;
}

}  // namespace

extern "C" dr_rc dr_urdf_read(const char *path, dr_urdf *u, char *err, size_t errlen) {
  try {
    std::memset(u, 0, sizeof *u);
    std::string text;
    dr_rc rc = read_text(path, text, err, errlen);
    if (rc != DR_OK) return rc;
    urdf::ModelInterfaceSharedPtr model;
    std::string why;
    {
      std::lock_guard<std::mutex> lock(parse_mutex);
      CaptureHandler h;
      console_bridge::useOutputHandler(&h);
      model = urdf::parseURDF(text);
      console_bridge::restorePreviousOutputHandler();
      why = h.first;
    }
    if (!model || !model->getRoot()) {
      std::snprintf(err, errlen, "%s: not a valid URDF: %s", path, why.empty() ? "liburdfdom refused it" : why.c_str());
      return DR_BAD_INPUT;
    }
    std::vector<urdf::LinkSharedPtr> all;
    model->getLinks(all);
    double p[3] = {0, 0, 0}, R[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    Walk w{u, path, err, errlen};
    w.link(model->getRoot(), -1, p, R, 0);
    if (w.failed) return DR_BAD_INPUT;
    if ((size_t)u->n_links != all.size()) {
      std::snprintf(err, errlen, "%s: %zu links, %d of them connected to the root link '%s'", path, all.size(), u->n_links,
                    u->link[0].name);
      return DR_BAD_INPUT;
    }
    return DR_OK;
  } catch (const std::bad_alloc &) {
    std::snprintf(err, errlen, "%s: out of memory", path);
    return DR_FAIL;
  } catch (const std::exception &e) {
    std::snprintf(err, errlen, "%s: not a valid URDF: %s", path, e.what());
    return DR_BAD_INPUT;
  }
}
