// Contacts: the collision callbacks, the contact joints (wheel faces, friction directions) and their forces.
#include <algorithm>
#include <cmath>

#include <ode/ode.h>

#include "core/error.hpp"
#include "sim/ode_pose.hpp"
#include "sim/ode_runtime.hpp"
#include "sim/world.hpp"
#include "sim/world_internal.hpp"
#include "sim/wheel_contact.hpp"

namespace wh::sim {

using robot::Transform;
using robot::Vec3;

void World::near_callback(void* data, dGeomID a, dGeomID b) {
  World* w = static_cast<World*>(data);
  if (dGeomIsSpace(a) || dGeomIsSpace(b)) {
    dSpaceCollide2(a, b, data, &World::near_callback);
    return;
  }
  const bool ra = dGeomGetData(a) != nullptr, rb = dGeomGetData(b) != nullptr;
  if (ra && !rb) w->add_contacts(a, b, true);
  else if (rb && !ra) w->add_contacts(b, a, true);
}

void World::self_callback(void* data, dGeomID a, dGeomID b) {
  World* w = static_cast<World*>(data);
  const auto* ia = static_cast<const GeomInfo*>(dGeomGetData(a));
  const auto* ib = static_cast<const GeomInfo*>(dGeomGetData(b));
  if (!ia || !ib || ia->body == ib->body) return;
  const size_t nb = w->model_->bodies.size();
  if (w->adjacent_[ia->body * nb + ib->body]) return;
  w->add_contacts(a, b, false);
}

void World::add_contacts(dGeomID g1, dGeomID g2, bool with_terrain) {
  dContactGeom cg[8];
  int n = -1;
  if (with_terrain && cfg_.wheel_face_contacts && dGeomGetClass(g1) == dCylinderClass && dGeomGetClass(g2) == dBoxClass)
    n = collide_cylinder_box_top(g1, g2, cfg_.max_contacts_per_pair, cg);
  if (n < 0) n = dCollide(g1, g2, cfg_.max_contacts_per_pair, cg, sizeof(dContactGeom));
  if (n <= 0) return;
  // Colliders often report one touch as several points a few millimetres apart (a wheel's rim on a box):
  // keep the deepest of each such cluster. Every contact costs the exact solver three rows.
  if (cfg_.contact_merge_distance > 0 && n > 1) {
    const double d2 = cfg_.contact_merge_distance * cfg_.contact_merge_distance;
    int kept = 0;
    for (int i = 0; i < n; ++i) {
      int same = -1;
      for (int k = 0; k < kept && same < 0; ++k) {
        const dReal* a = cg[i].pos;
        const dReal* b = cg[k].pos;
        const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
        const double cosn = cg[i].normal[0] * cg[k].normal[0] + cg[i].normal[1] * cg[k].normal[1] +
                            cg[i].normal[2] * cg[k].normal[2];
        if (dx * dx + dy * dy + dz * dz < d2 && cosn > 0.95) same = k;
      }
      if (same < 0) cg[kept++] = cg[i];
      else if (cg[i].depth > cg[same].depth) cg[same] = cg[i];
    }
    n = kept;
  }
  const auto* info = static_cast<const GeomInfo*>(dGeomGetData(g1));
  dBodyID b1 = dGeomGetBody(g1), b2 = dGeomGetBody(g2);
  for (int i = 0; i < n; ++i) {
    if (contact_count_ + self_contact_count_ >= static_cast<int>(kContactCapacity)) return;
    dContact c;
    c.geom = cg[i];
    c.surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
    c.surface.mu = friction_;
    c.surface.mu2 = friction_;
    c.surface.bounce = 0;
    c.surface.bounce_vel = 0;
    c.surface.soft_erp = cfg_.contact_erp;
    c.surface.soft_cfm = cfg_.contact_cfm;
    c.surface.motion1 = c.surface.motion2 = c.surface.motionN = 0;
    c.surface.slip1 = c.surface.slip2 = 0;
    const dReal* nrm = cg[i].normal;
    bool dir_set = false;
    if (with_terrain && info->wheel_joint >= 0) {
      // Rolling direction = wheel axis x normal: the wheel rolls freely along it and grips across it.
      const auto& a = axis_[info->wheel_joint];
      double d[3] = {a[1] * nrm[2] - a[2] * nrm[1], a[2] * nrm[0] - a[0] * nrm[2], a[0] * nrm[1] - a[1] * nrm[0]};
      double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      if (len > 0.2) {
        for (int k = 0; k < 3; ++k) c.fdir1[k] = d[k] / len;
        c.surface.mode |= dContactFDir1 | dContactMu2;
        c.surface.mu = friction_ * cfg_.wheel_roll_friction;
        c.surface.mu2 = friction_ * cfg_.wheel_side_friction;
        dir_set = true;
      }
    }
    if (!dir_set) {
      // Align the friction pyramid with the sliding direction (or the downhill direction at rest), so that
      // Coulomb's limit mu N holds along the direction that matters instead of up to sqrt(2) mu N.
      dVector3 v1 = {0, 0, 0, 0}, v2 = {0, 0, 0, 0};
      if (b1) dBodyGetPointVel(b1, cg[i].pos[0], cg[i].pos[1], cg[i].pos[2], v1);
      if (b2) dBodyGetPointVel(b2, cg[i].pos[0], cg[i].pos[1], cg[i].pos[2], v2);
      double v[3] = {v1[0] - v2[0], v1[1] - v2[1], v1[2] - v2[2]};
      double vn = v[0] * nrm[0] + v[1] * nrm[1] + v[2] * nrm[2];
      double t[3] = {v[0] - vn * nrm[0], v[1] - vn * nrm[1], v[2] - vn * nrm[2]};
      double len = std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
      if (len < 1e-4) {
        // Downhill: gravity's direction (0, 0, -1) minus its normal part.
        t[0] = nrm[2] * nrm[0];
        t[1] = nrm[2] * nrm[1];
        t[2] = nrm[2] * nrm[2] - 1.0;
        len = std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
      }
      if (len > 1e-6) {
        for (int k = 0; k < 3; ++k) c.fdir1[k] = t[k] / len;
        c.surface.mode |= dContactFDir1;
      }
    }
    dJointID j = dJointCreateContact(world_, contact_group_, &c);
    dJointAttach(j, b1, b2);
    if (with_terrain) {
      dJointSetFeedback(j, as_feedback(feedback_[contact_count_]));
      contact_bodies_[contact_count_] = {info->body, info->wheel_joint >= 0};
      ++contact_count_;
    } else {
      ++self_contact_count_;
    }
  }
}

void World::accumulate_contacts() {
  // Net force per body: sum the contact forces first, then take the magnitude.
  for (auto& f : net_force_) f = {0, 0, 0};
  for (int i = 0; i < contact_count_; ++i) {
    const auto* fb = reinterpret_cast<const dJointFeedback*>(feedback_[i].data());
    auto& f = net_force_[contact_bodies_[i].body];
    for (int k = 0; k < 3; ++k) f[k] += fb->f1[k];
    tally_.touched[contact_bodies_[i].body] = 1;
  }
  state_.ground_force = {0, 0, 0};
  for (size_t b = 0; b < net_force_.size(); ++b) {
    const auto& f = net_force_[b];
    state_.contact_force[b] = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    for (int k = 0; k < 3; ++k) state_.ground_force[k] += f[k];
  }
  state_.contacts = contact_count_;
  state_.self_contacts = self_contact_count_;
}

}  // namespace wh::sim
