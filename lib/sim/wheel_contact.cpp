// Wheels on box faces: the contacts of a cylinder with the one face of a box it can reach.
#include "sim/wheel_contact.hpp"

#include <cmath>

namespace wh::sim {

namespace {

void put(dContactGeom& g, const double p[3], double depth, dGeomID cyl, dGeomID box) {
  g.pos[0] = p[0], g.pos[1] = p[1], g.pos[2] = p[2], g.pos[3] = 0;
  g.normal[0] = 0, g.normal[1] = 0, g.normal[2] = 1, g.normal[3] = 0;
  g.depth = depth;
  g.g1 = cyl, g.g2 = box, g.side1 = -1, g.side2 = -1;
}

}  // namespace

int collide_cylinder_box_top(dGeomID cyl, dGeomID box, int max_contacts, dContactGeom* out) {
  const dReal* R = dGeomGetRotation(box);
  if (R[0] != 1 || R[5] != 1 || R[10] != 1) return -1;
  dReal radius, length;
  dGeomCylinderGetParams(cyl, &radius, &length);
  dVector3 lengths;
  dGeomBoxGetLengths(box, lengths);
  const dReal* b = dGeomGetPosition(box);
  const dReal* c = dGeomGetPosition(cyl);
  const double h = 0.5 * length, reach = std::sqrt(radius * radius + h * h);
  const double top = b[2] + 0.5 * lengths[2];
  if (c[2] < top) return -1;  // the centre is not above the face
  if (c[0] - reach < b[0] - 0.5 * lengths[0] || c[0] + reach > b[0] + 0.5 * lengths[0] ||
      c[1] - reach < b[1] - 0.5 * lengths[1] || c[1] + reach > b[1] + 0.5 * lengths[1])
    return -1;  // it could reach a side or an edge
  if (c[2] - reach >= top) return 0;
  const dReal* Rc = dGeomGetRotation(cyl);
  const double a[3] = {Rc[2], Rc[6], Rc[10]};  // the cylinder's axis: its local z
  // Lying more on its side than on an end (a wheel always is): its contacts are the lowest point of each end
  // circle, centre ± h a, then radius along the part of -z across the axis.
  if (std::abs(a[2]) > 0.5) return -1;
  double u[3] = {a[2] * a[0], a[2] * a[1], a[2] * a[2] - 1.0};
  const double ul = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
  int n = 0;
  for (int i = 0; i < 3; ++i) u[i] /= ul;
  // The cylinder's lowest line runs between the two end points; as ODE's collider clips that line to the face, an
  // end above the face is replaced by the point where the line crosses it (depth 0).
  double p[2][3], depth[2];
  for (int e = 0; e < 2; ++e) {
    const double s = e == 0 ? -1.0 : 1.0;
    for (int i = 0; i < 3; ++i) p[e][i] = c[i] + s * h * a[i] + radius * u[i];
    depth[e] = top - p[e][2];
  }
  for (int e = 0; e < 2 && n < max_contacts; ++e) {
    const int o = 1 - e;
    if (depth[e] > 0) {
      put(out[n++], p[e], depth[e], cyl, box);
    } else if (depth[o] > 0) {
      const double t = depth[o] / (depth[o] - depth[e]);
      double x[3];
      for (int i = 0; i < 3; ++i) x[i] = p[o][i] + t * (p[e][i] - p[o][i]);
      put(out[n++], x, 0.0, cyl, box);
    }
  }
  return n;
}

}  // namespace wh::sim
