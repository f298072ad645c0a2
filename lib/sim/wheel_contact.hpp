// Wheels on box faces: a cylinder over an axis-aligned box's top face, away from its edges, can only touch that
// face, so its contacts are those of the cylinder on the face's plane (exact), at a fraction of the cost of ODE's
// general separating-axis cylinder-box collider (a sixth of a physics step on flat tiles and stair treads).
#pragma once
#include <ode/ode.h>

namespace wh::sim {

// The contacts of cylinder geom `cyl' with box geom `box' (ODE's convention: normal from the box into the
// cylinder, pos the deepest point, g1 = cyl), at most max_contacts: the lowest point of each end circle that is
// below the top face, or where the line between them crosses it (depth 0) for one that is above. -1 when the case does not apply: the box is rotated, the cylinder's centre is below the face,
// it could reach a side or an edge, or its axis is steeper than 30 degrees; then ODE's collider must run.
int collide_cylinder_box_top(dGeomID cyl, dGeomID box, int max_contacts, dContactGeom* out);

}  // namespace wh::sim
