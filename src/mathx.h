/* mathx.h: small 3-vector, 3x3 matrix and quaternion helpers (row-major matrices,
 * quaternions x, y, z, w; R maps body to world). */
#ifndef DR_MATHX_H
#define DR_MATHX_H
#include <math.h>

#define DR_PI 3.14159265358979323846
#define DR_DEG (DR_PI / 180.0)

static inline void v3_set(double o[3], double x, double y, double z) { o[0] = x; o[1] = y; o[2] = z; }
static inline void v3_copy(double o[3], const double a[3]) { o[0] = a[0]; o[1] = a[1]; o[2] = a[2]; }
static inline void v3_add(double o[3], const double a[3], const double b[3]) { for (int i = 0; i < 3; i++) o[i] = a[i] + b[i]; }
static inline void v3_sub(double o[3], const double a[3], const double b[3]) { for (int i = 0; i < 3; i++) o[i] = a[i] - b[i]; }
static inline void v3_scale(double o[3], const double a[3], double s) { for (int i = 0; i < 3; i++) o[i] = a[i] * s; }
static inline void v3_axpy(double o[3], double s, const double a[3]) { for (int i = 0; i < 3; i++) o[i] += s * a[i]; }
static inline double v3_dot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static inline double v3_norm(const double a[3]) { return sqrt(v3_dot(a, a)); }
static inline void v3_cross(double o[3], const double a[3], const double b[3]) {
  double x = a[1] * b[2] - a[2] * b[1], y = a[2] * b[0] - a[0] * b[2], z = a[0] * b[1] - a[1] * b[0];
  o[0] = x; o[1] = y; o[2] = z;
}
static inline void m3_identity(double m[9]) { for (int i = 0; i < 9; i++) m[i] = (i % 4 == 0) ? 1.0 : 0.0; }
static inline void m3_mul(double o[9], const double a[9], const double b[9]) {
  double t[9];
  for (int r = 0; r < 3; r++)
    for (int c = 0; c < 3; c++) t[r * 3 + c] = a[r * 3] * b[c] + a[r * 3 + 1] * b[3 + c] + a[r * 3 + 2] * b[6 + c];
  for (int i = 0; i < 9; i++) o[i] = t[i];
}
static inline void m3_transpose(double o[9], const double a[9]) {
  double t[9];
  for (int r = 0; r < 3; r++) for (int c = 0; c < 3; c++) t[c * 3 + r] = a[r * 3 + c];
  for (int i = 0; i < 9; i++) o[i] = t[i];
}
static inline void m3_apply(double o[3], const double m[9], const double v[3]) {
  double x = m[0] * v[0] + m[1] * v[1] + m[2] * v[2], y = m[3] * v[0] + m[4] * v[1] + m[5] * v[2],
         z = m[6] * v[0] + m[7] * v[1] + m[8] * v[2];
  o[0] = x; o[1] = y; o[2] = z;
}
static inline void m3_apply_t(double o[3], const double m[9], const double v[3]) {
  double x = m[0] * v[0] + m[3] * v[1] + m[6] * v[2], y = m[1] * v[0] + m[4] * v[1] + m[7] * v[2],
         z = m[2] * v[0] + m[5] * v[1] + m[8] * v[2];
  o[0] = x; o[1] = y; o[2] = z;
}
static inline void m3_rot_z(double m[9], double a) {
  double c = cos(a), s = sin(a);
  m[0] = c; m[1] = -s; m[2] = 0; m[3] = s; m[4] = c; m[5] = 0; m[6] = 0; m[7] = 0; m[8] = 1;
}
static inline void quat_to_m3(double m[9], const double q[4]) {
  double x = q[0], y = q[1], z = q[2], w = q[3];
  m[0] = 1 - 2 * (y * y + z * z); m[1] = 2 * (x * y - z * w); m[2] = 2 * (x * z + y * w);
  m[3] = 2 * (x * y + z * w); m[4] = 1 - 2 * (x * x + z * z); m[5] = 2 * (y * z - x * w);
  m[6] = 2 * (x * z - y * w); m[7] = 2 * (y * z + x * w); m[8] = 1 - 2 * (x * x + y * y);
}
/* body-to-world from Z-Y-X Euler angles (yaw about world z, then pitch about y, roll about x) */
static inline void quat_from_euler(double q[4], double roll, double pitch, double yaw) {
  double cr = cos(roll / 2), sr = sin(roll / 2), cp = cos(pitch / 2), sp = sin(pitch / 2),
         cy = cos(yaw / 2), sy = sin(yaw / 2);
  q[3] = cr * cp * cy + sr * sp * sy;
  q[0] = sr * cp * cy - cr * sp * sy;
  q[1] = cr * sp * cy + sr * cp * sy;
  q[2] = cr * cp * sy - sr * sp * cy;
}
/* roll and pitch (rad) of R, Z-Y-X convention */
static inline void m3_roll_pitch(const double m[9], double *roll, double *pitch) {
  *roll = atan2(m[7], m[8]);
  double s = -m[6];
  *pitch = asin(s > 1 ? 1 : (s < -1 ? -1 : s));
}
/* yaw (rad) of R, Z-Y-X convention */
static inline double m3_yaw(const double m[9]) { return atan2(m[3], m[0]); }
/* roll, pitch, yaw (rad) of R, Z-Y-X convention */
static inline void m3_to_euler(const double m[9], double *roll, double *pitch, double *yaw) {
  m3_roll_pitch(m, roll, pitch);
  *yaw = m3_yaw(m);
}
/* angle between body z and world z */
static inline double m3_tilt(const double m[9]) {
  double c = m[8];
  return acos(c > 1 ? 1 : (c < -1 ? -1 : c));
}
#endif
