// Bullet multibody world, built the way pybullet builds its own.
//
// The construction below follows pybullet's engine set-up
// (PhysicsServerCommandProcessor::createEmptyDynamicsWorld) and its URDF
// import (URDF2Bullet / BulletUrdfImporter): the same Bullet classes, the same
// shape construction (compound of children placed relative to the inertial
// frame, cylinders as 32-segment convex hulls, margin 0.001), inertia from the
// collision shapes, the same link order and insertion order into the world.
// That is what makes the cross-check with pybullet agree to round-off.
#include "gaitlab/cpp/bullet_world.h"

#include <btBulletDynamicsCommon.h>

#include <BulletCollision/BroadphaseCollision/btDbvtBroadphase.h>
#include <BulletCollision/NarrowPhaseCollision/btPersistentManifold.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "gaitlab/src/sim/bridge.rs.h"

namespace gaitlab {

namespace {

// URDF rpy to quaternion, the formula of pybullet's UrdfParser::parseTransform.
btQuaternion rpy_to_quat(const std::array<double, 3>& rpy) {
  const double phi = rpy[0] / 2.0, the = rpy[1] / 2.0, psi = rpy[2] / 2.0;
  btQuaternion orn(
      sin(phi) * cos(the) * cos(psi) - cos(phi) * sin(the) * sin(psi),
      cos(phi) * sin(the) * cos(psi) + sin(phi) * cos(the) * sin(psi),
      cos(phi) * cos(the) * sin(psi) - sin(phi) * sin(the) * cos(psi),
      cos(phi) * cos(the) * cos(psi) + sin(phi) * sin(the) * sin(psi));
  orn.normalize();
  return orn;
}

btTransform make_transform(const std::array<double, 3>& xyz,
                           const std::array<double, 3>& rpy) {
  btTransform tr;
  tr.setIdentity();
  tr.setOrigin(btVector3(xyz[0], xyz[1], xyz[2]));
  tr.setRotation(rpy_to_quat(rpy));
  return tr;
}

btVector3 vec3(const std::array<double, 3>& v) {
  return btVector3(v[0], v[1], v[2]);
}

// Broadphase filter of pybullet (B3_FILTER_GROUPAMASKB_OR_GROUPBMASKA).
struct GroupOrMaskFilter : public btOverlapFilterCallback {
  bool needBroadphaseCollision(btBroadphaseProxy* p0,
                               btBroadphaseProxy* p1) const override {
    return (p0->m_collisionFilterGroup & p1->m_collisionFilterMask) != 0 ||
           (p1->m_collisionFilterGroup & p0->m_collisionFilterMask) != 0;
  }
};

// Broadphase group of bodies whose links skip pairing with each other.
constexpr int kNoSelfPairGroup = 1 << 6;

struct Body {
  btMultiBody* mb = nullptr;
  btTransform root_inertial_frame;
  std::vector<btTransform> inertial_frames;  // index 0: base, i+1: link i
  std::vector<btMultiBodyLinkCollider*> colliders;  // same indexing
  std::vector<btMultiBodyConstraint*> constraints;
  std::vector<int> dof_links;  // link index of each degree of freedom
};

}  // namespace

struct World::Impl {
  btDefaultCollisionConfiguration collision_config;
  btCollisionDispatcher dispatcher{&collision_config};
  GroupOrMaskFilter filter;
  std::unique_ptr<btHashedOverlappingPairCache> pair_cache{
      new btHashedOverlappingPairCache()};
  std::unique_ptr<btDbvtBroadphase> broadphase;
  btMultiBodyConstraintSolver solver;
  std::unique_ptr<btMultiBodyDynamicsWorld> world;
  std::vector<btCollisionShape*> shapes;
  std::vector<Body> bodies;
  double time_step = 0.0;

  ~Impl() {
    for (Body& b : bodies) {
      for (btMultiBodyConstraint* c : b.constraints) {
        world->removeMultiBodyConstraint(c);
        delete c;
      }
      world->removeMultiBody(b.mb);
      for (btMultiBodyLinkCollider* col : b.colliders) {
        world->removeCollisionObject(col);
        delete col;
      }
      delete b.mb;
    }
    world.reset();
    for (btCollisionShape* s : shapes) delete s;
  }

  const Body& body(int32_t index) const {
    if (index < 0 || index >= static_cast<int32_t>(bodies.size())) {
      throw std::out_of_range("no body with index " + std::to_string(index));
    }
    return bodies[index];
  }

  btCollisionShape* make_shape(const ShapeDesc& s, const BodyDesc& desc) {
    btCollisionShape* shape = nullptr;
    switch (s.kind) {
      case ShapeKind::Box:
        shape = new btBoxShape(vec3(s.size) * 0.5);
        break;
      case ShapeKind::Sphere:
        shape = new btSphereShape(s.size[0]);
        break;
      case ShapeKind::Capsule:
        shape = new btCapsuleShapeZ(s.size[0], s.size[1]);
        break;
      case ShapeKind::Plane:
        // pybullet's URDF <plane normal="..."/>: plane constant 0.
        shape = new btStaticPlaneShape(vec3(s.size), 0);
        break;
      case ShapeKind::Cylinder: {
        const double radius = s.size[0], half = 0.5 * s.size[1];
        if (desc.implicit_cylinder) {
          shape = new btCylinderShapeZ(btVector3(radius, radius, half));
        } else {
          // pybullet's default: a convex hull of two 32-gons.
          btAlignedObjectArray<btVector3> vertices;
          const int steps = desc.cylinder_hull_segments;
          for (int i = 0; i < steps; i++) {
            btVector3 v(radius * btSin(SIMD_2_PI * (float(i) / steps)),
                        radius * btCos(SIMD_2_PI * (float(i) / steps)), half);
            vertices.push_back(v);
            v[2] = -half;
            vertices.push_back(v);
          }
          auto* hull = new btConvexHullShape(&vertices[0].x(), vertices.size(),
                                             sizeof(btVector3));
          hull->setMargin(desc.collision_margin);
          hull->recalcLocalAabb();
          hull->optimizeConvexHull();
          shape = hull;
        }
        break;
      }
      default:
        throw std::invalid_argument("unknown shape kind");
    }
    shape->setMargin(desc.collision_margin);
    shapes.push_back(shape);
    return shape;
  }

  // Principal inertia and its frame from a full URDF tensor, as pybullet's
  // getMassAndInertia does with URDF_USE_INERTIA_FROM_FILE.
  static void diagonalize(const std::array<double, 6>& I, btVector3& diag,
                          btMatrix3x3& basis) {
    basis.setIdentity();
    if (I[1] == 0.0 && I[2] == 0.0 && I[4] == 0.0) {
      diag.setValue(I[0], I[3], I[5]);
    } else {
      btMatrix3x3 t(I[0], I[1], I[2], I[1], I[3], I[4], I[2], I[4], I[5]);
      t.diagonalize(basis, 1.0e-6, 30);
      diag.setValue(t[0][0], t[1][1], t[2][2]);
    }
    const double x = diag[0], y = diag[1], z = diag[2];
    if (x < 0 || x > y + z || y < 0 || y > x + z || z < 0 || z > x + y) {
      diag.setValue(0, 0, 0);  // pybullet zeroes a non-physical tensor
      basis.setIdentity();
    }
  }

  static void apply_contact(const ContactDesc& c, btCollisionObject* col) {
    if (c.has_lateral_friction) col->setFriction(c.lateral_friction);
    if (c.has_restitution) col->setRestitution(c.restitution);
    if (c.has_rolling_friction) col->setRollingFriction(c.rolling_friction);
    if (c.has_spinning_friction) col->setSpinningFriction(c.spinning_friction);
  }
};

World::World(const EngineSettings& s) : impl_(new Impl()) {
  Impl& m = *impl_;
  m.pair_cache->setOverlapFilterCallback(&m.filter);
  m.broadphase.reset(new btDbvtBroadphase(m.pair_cache.get()));
  m.broadphase->setVelocityPrediction(0);
  m.world.reset(new btMultiBodyDynamicsWorld(&m.dispatcher, m.broadphase.get(),
                                             &m.solver, &m.collision_config));
  m.world->setForceUpdateAllAabbs(false);
  m.world->setGravity(vec3(s.gravity));
  btContactSolverInfo& info = m.world->getSolverInfo();
  info.m_numIterations = s.solver_iterations;
  info.m_erp = s.erp;
  info.m_erp2 = s.contact_erp;
  info.m_frictionERP = s.friction_erp;
  info.m_globalCfm = s.global_cfm;
  info.m_splitImpulse = s.split_impulse;
  info.m_splitImpulsePenetrationThreshold = s.split_impulse_penetration_threshold;
  info.m_linearSlop = s.linear_slop;
  info.m_warmstartingFactor = s.warmstarting_factor;
  info.m_restitutionVelocityThreshold = s.restitution_velocity_threshold;
  info.m_leastSquaresResidualThreshold = s.least_squares_residual_threshold;
  info.m_minimumSolverBatchSize = 0;
  // pybullet's enableConeFriction (default 1); MetaGym sets 0 at every reset.
  if (s.cone_friction) {
    info.m_solverMode &= ~SOLVER_DISABLE_IMPLICIT_CONE_FRICTION;
  } else {
    info.m_solverMode |= SOLVER_DISABLE_IMPLICIT_CONE_FRICTION;
  }
  // Process-wide in Bullet, as in pybullet.
  gContactBreakingThreshold = s.contact_breaking_threshold;
  gDbvtMargin = s.broadphase_margin;
  m.time_step = s.time_step;
}

World::~World() = default;

int32_t World::add_body(const BodyDesc& desc) {
  Impl& m = *impl_;
  const size_t n = desc.links.size();
  if (n == 0) throw std::invalid_argument("body has no links");
  for (size_t i = 1; i < n; i++) {
    const int p = desc.links[i].parent;
    if (p < -1 || p >= static_cast<int>(i) - 1) {
      throw std::invalid_argument("link " + std::to_string(i) +
                                  " has a parent that is not built before it");
    }
  }
  Body body;
  btTransform root;
  root.setIdentity();
  root.setOrigin(vec3(desc.base_xyz));
  root.setRotation(btQuaternion(desc.base_quat[0], desc.base_quat[1],
                                desc.base_quat[2], desc.base_quat[3]));
  std::vector<btTransform> link_world(n);  // URDF link frames at zero angles
  btMultiBody* mb = nullptr;

  for (size_t i = 0; i < n; i++) {
    const LinkDesc& l = desc.links[i];
    const int mb_index = static_cast<int>(i) - 1;
    btTransform inertial = make_transform(l.inertial_xyz, l.inertial_rpy);
    btVector3 inertia(0, 0, 0);
    if (desc.inertia_from_file) {
      btMatrix3x3 basis;
      Impl::diagonalize(l.inertia, inertia, basis);
      inertial.setBasis(inertial.getBasis() * basis);
    }

    auto* compound = new btCompoundShape();
    compound->setMargin(desc.collision_margin);
    m.shapes.push_back(compound);
    for (uint32_t k = 0; k < l.num_shapes; k++) {
      const ShapeDesc& s = desc.shapes.at(l.first_shape + k);
      btCollisionShape* child = m.make_shape(s, desc);
      compound->addChildShape(inertial.inverse() * make_transform(s.xyz, s.rpy),
                              child);
    }
    btCollisionShape* shape = compound;
    if (compound->getNumChildShapes() == 1 &&
        compound->getChildTransform(0) == btTransform::getIdentity()) {
      shape = compound->getChildShape(0);
    }
    if (l.mass != 0.0) {
      if (!desc.inertia_from_file) shape->calculateLocalInertia(l.mass, inertia);
      if (l.contact.has_inertia_scaling) inertia *= l.contact.inertia_scaling;
    }
    // Mass and inertia changed after loading, as changeDynamics does it:
    // the inertia is the one computed at the URDF mass, times its factor.
    inertia = inertia * vec3(l.inertia_scale);
    const double mass = l.mass * l.mass_scale;

    const btTransform parent2joint = make_transform(l.joint_xyz, l.joint_rpy);
    if (i == 0) {
      link_world[0] = root;
      const bool fixed_base = (mass == 0.0);
      mb = new btMultiBody(static_cast<int>(n) - 1, mass, inertia, fixed_base,
                           /*canSleep=*/false);
      body.mb = mb;
      body.root_inertial_frame = inertial;
    } else {
      const int parent = l.parent;  // -1: the base
      link_world[i] = link_world[parent + 1] * parent2joint;
      const btTransform& parent_inertial = body.inertial_frames[parent + 1];
      const btTransform offset_a = parent_inertial.inverse() * parent2joint;
      const btTransform offset_b = inertial.inverse();
      const btQuaternion parent_rot_to_this =
          offset_b.getRotation() * offset_a.inverse().getRotation();
      btMultibodyLink& link = mb->getLink(mb_index);
      link.m_jointDamping = l.damping;
      link.m_jointFriction = l.friction;
      link.m_jointLowerLimit = l.lower;
      link.m_jointUpperLimit = l.upper;
      link.m_jointMaxForce = l.max_force;
      link.m_jointMaxVelocity = l.max_velocity;
      if (l.joint == JointKind::Fixed) {
        mb->setupFixed(mb_index, mass, inertia, parent, parent_rot_to_this,
                       offset_a.getOrigin(), -offset_b.getOrigin());
      } else {
        mb->setupRevolute(mb_index, mass, inertia, parent, parent_rot_to_this,
                          quatRotate(offset_b.getRotation(), vec3(l.axis)),
                          offset_a.getOrigin(), -offset_b.getOrigin(),
                          /*disableParentCollision=*/true);
        body.dof_links.push_back(mb_index);
        if (l.joint == JointKind::Revolute && l.lower <= l.upper) {
          auto* limit =
              new btMultiBodyJointLimitConstraint(mb, mb_index, l.lower, l.upper);
          m.world->addMultiBodyConstraint(limit);
          body.constraints.push_back(limit);
        }
      }
    }
    body.inertial_frames.push_back(inertial);

    auto* col = new btMultiBodyLinkCollider(mb, mb_index);
    col->setCollisionShape(shape);
    col->setWorldTransform(link_world[i]);
    const bool dynamic = !(mb_index < 0 && mb->hasFixedBase());
    int group = dynamic ? int(btBroadphaseProxy::DefaultFilter)
                        : int(btBroadphaseProxy::StaticFilter);
    int mask = dynamic ? int(btBroadphaseProxy::AllFilter)
                       : int(btBroadphaseProxy::AllFilter ^
                             btBroadphaseProxy::StaticFilter);
    if (dynamic && !desc.self_collision && !desc.broadphase_self_pairs) {
      // Links of this body never pair with each other in the broadphase
      // (pybullet pairs them and rejects them later, in the dispatcher).
      group = kNoSelfPairGroup;
      mask = int(btBroadphaseProxy::AllFilter) ^ kNoSelfPairGroup;
    }
    m.world->addCollisionObject(col, group, mask);
    Impl::apply_contact(l.contact, col);
    if (mb_index >= 0) {
      mb->getLink(mb_index).m_collider = col;
    } else {
      if (mb->getBaseMass() == 0) {
        col->setCollisionFlags(col->getCollisionFlags() |
                               btCollisionObject::CF_STATIC_OBJECT);
      }
      mb->setBaseCollider(col);
    }
    body.colliders.push_back(col);
  }

  mb->setHasSelfCollision(desc.self_collision);
  mb->finalizeMultiDof();
  mb->setBaseWorldTransform(root * body.root_inertial_frame);
  mb->setLinearDamping(desc.linear_damping);
  mb->setAngularDamping(desc.angular_damping);
  mb->setMaxAppliedImpulse(desc.max_applied_impulse);
  mb->setMaxCoordinateVelocity(desc.max_coordinate_velocity);
  btAlignedObjectArray<btQuaternion> scratch_q;
  btAlignedObjectArray<btVector3> scratch_m;
  mb->forwardKinematics(scratch_q, scratch_m);
  mb->updateCollisionObjectWorldTransforms(scratch_q, scratch_m);
  m.world->addMultiBody(mb);
  if (desc.disabled_motor_rows) {
    // pybullet's default velocity motors, created after the body and switched
    // off (max impulse 0) as the paper's code does. They add nothing, but
    // they are constraints: their presence changes the order in which the
    // solver visits the joint-limit rows, which shows once limits engage.
    for (int link : body.dof_links) {
      auto* motor = new btMultiBodyJointMotor(mb, link, 0, 0.0, 1.0);
      motor->setPositionTarget(0, 0);
      motor->setVelocityTarget(0, 1);
      m.world->addMultiBodyConstraint(motor);
      motor->finalizeMultiDof();
      motor->setMaxAppliedImpulse(0);
      body.constraints.push_back(motor);
    }
  }
  m.bodies.push_back(std::move(body));
  return static_cast<int32_t>(m.bodies.size()) - 1;
}

int32_t World::num_links(int32_t body) const {
  return impl_->body(body).mb->getNumLinks();
}

void World::mass_properties(int32_t body, rust::Slice<double> out) const {
  const Body& b = impl_->body(body);
  const int n = b.mb->getNumLinks() + 1;
  if (out.size() != static_cast<size_t>(11 * n)) {
    throw std::invalid_argument("mass properties need 11 values per link");
  }
  for (int i = 0; i < n; i++) {
    const double mass = i == 0 ? b.mb->getBaseMass() : b.mb->getLinkMass(i - 1);
    const btVector3 inertia =
        i == 0 ? b.mb->getBaseInertia() : b.mb->getLinkInertia(i - 1);
    const btVector3 p = b.inertial_frames[i].getOrigin();
    const btQuaternion q = b.inertial_frames[i].getRotation();
    const double vals[11] = {mass, inertia[0], inertia[1], inertia[2], p[0], p[1],
                             p[2], q.x(), q.y(), q.z(), q.w()};
    for (int k = 0; k < 11; k++) out[11 * i + k] = vals[k];
  }
}

int32_t World::num_dofs(int32_t body) const {
  return static_cast<int32_t>(impl_->body(body).dof_links.size());
}

void World::set_joint_torques(int32_t body, rust::Slice<const double> torques) {
  const Body& b = impl_->body(body);
  if (torques.size() != b.dof_links.size()) {
    throw std::invalid_argument("torque slice has the wrong length");
  }
  for (size_t d = 0; d < torques.size(); d++) {
    b.mb->addJointTorqueMultiDof(b.dof_links[d], 0, torques[d]);
  }
}

void World::step() {
  Impl& m = *impl_;
  // URDF joint damping, applied by hand each step as pybullet does.
  for (Body& b : m.bodies) {
    for (int l = 0; l < b.mb->getNumLinks(); l++) {
      const btMultibodyLink& link = b.mb->getLink(l);
      for (int d = 0; d < link.m_dofCount; d++) {
        const double damping = -link.m_jointDamping * b.mb->getJointVelMultiDof(l)[d];
        b.mb->addJointTorqueMultiDof(l, d, damping);
      }
    }
  }
  m.world->stepSimulation(m.time_step, 0);
}

void World::base_state(int32_t body, rust::Slice<double> out) const {
  const Body& b = impl_->body(body);
  if (out.size() != 13) throw std::invalid_argument("base state needs 13 values");
  // The base's centre-of-mass frame, as pybullet reports it: its
  // orientation goes through a btTransform (quaternion to matrix and back),
  // as in PhysicsServerCommandProcessor's actual-state command.
  const btVector3 p = b.mb->getBasePos();
  btTransform tr;
  tr.setOrigin(p);
  tr.setRotation(b.mb->getWorldToBaseRot().inverse());
  const btQuaternion q = tr.getRotation();
  const btVector3 v = b.mb->getBaseVel();
  const btVector3 w = b.mb->getBaseOmega();
  const double vals[13] = {p[0], p[1], p[2], q.x(), q.y(), q.z(), q.w(),
                           v[0], v[1], v[2], w[0], w[1], w[2]};
  for (int i = 0; i < 13; i++) out[i] = vals[i];
}

void World::joint_state(int32_t body, rust::Slice<double> q,
                        rust::Slice<double> qd) const {
  const Body& b = impl_->body(body);
  if (q.size() != b.dof_links.size() || qd.size() != b.dof_links.size()) {
    throw std::invalid_argument("joint state slices have the wrong length");
  }
  for (size_t d = 0; d < b.dof_links.size(); d++) {
    q[d] = b.mb->getJointPos(b.dof_links[d]);
    qd[d] = b.mb->getJointVel(b.dof_links[d]);
  }
}

void World::link_states(int32_t body, rust::Slice<double> out) const {
  const Body& b = impl_->body(body);
  const int n = b.mb->getNumLinks();
  if (out.size() != static_cast<size_t>(13 * n)) {
    throw std::invalid_argument("link states need 13 values per link");
  }
  // Link COM velocities in link frames, as pybullet's getLinkState does.
  btAlignedObjectArray<btVector3> omega, vel;
  omega.resize(n + 1);
  vel.resize(n + 1);
  b.mb->compTreeLinkVelocities(&omega[0], &vel[0]);
  for (int l = 0; l < n; l++) {
    // The collider holds the link's COM frame after the last step; the
    // link's m_cachedWorldTransform is one step old (Bullet refreshes it at
    // the start of a step; pybullet's getLinkState returns it unless asked
    // for computeForwardKinematics).
    const btTransform& com = b.colliders[l + 1]->getWorldTransform();
    const btTransform frame = com * b.inertial_frames[l + 1].inverse();
    const btVector3 p = frame.getOrigin();
    const btQuaternion q = frame.getRotation();
    const btVector3 v = com.getBasis() * vel[l + 1];
    const btVector3 w = com.getBasis() * omega[l + 1];
    const double vals[13] = {p[0], p[1], p[2], q.x(), q.y(), q.z(), q.w(),
                             v[0], v[1], v[2], w[0], w[1], w[2]};
    for (int k = 0; k < 13; k++) out[13 * l + k] = vals[k];
  }
}

void World::contacts(int32_t body, int32_t other, rust::Slice<int32_t> counts,
                     rust::Slice<double> normal_forces) const {
  const Impl& m = *impl_;
  const Body& b = m.body(body);
  const Body& o = m.body(other);
  const size_t n = b.mb->getNumLinks() + 1;  // index 0: base, l+1: link l
  if (counts.size() != n || normal_forces.size() != n) {
    throw std::invalid_argument("contact slices need one entry per link and base");
  }
  for (size_t i = 0; i < n; i++) {
    counts[i] = 0;
    normal_forces[i] = 0.0;
  }
  const btDispatcher* dispatcher = m.world->getDispatcher();
  for (int i = 0; i < dispatcher->getNumManifolds(); i++) {
    const btPersistentManifold* pm =
        const_cast<btDispatcher*>(dispatcher)->getManifoldByIndexInternal(i);
    const auto* c0 = btMultiBodyLinkCollider::upcast(pm->getBody0());
    const auto* c1 = btMultiBodyLinkCollider::upcast(pm->getBody1());
    if (!c0 || !c1) continue;
    const btMultiBodyLinkCollider* mine = nullptr;
    if (c0->m_multiBody == b.mb && c1->m_multiBody == o.mb) mine = c0;
    if (c1->m_multiBody == b.mb && c0->m_multiBody == o.mb) mine = c1;
    if (!mine) continue;
    const size_t slot = static_cast<size_t>(mine->m_link + 1);
    for (int p = 0; p < pm->getNumContacts(); p++) {
      counts[slot] += 1;
      normal_forces[slot] += pm->getContactPoint(p).getAppliedImpulse() / m.time_step;
    }
  }
}

void World::reset_base(int32_t body, rust::Slice<const double> pose,
                       rust::Slice<const double> velocity) {
  Body& b = impl_->bodies.at(body);
  if (pose.size() != 7 || velocity.size() != 6) {
    throw std::invalid_argument("base reset needs a 7-D pose and 6-D velocity");
  }
  // The centre-of-mass frame, as pybullet's resetBasePositionAndOrientation.
  b.mb->setBaseVel(btVector3(velocity[0], velocity[1], velocity[2]));
  b.mb->setBasePos(btVector3(pose[0], pose[1], pose[2]));
  b.mb->setBaseOmega(btVector3(velocity[3], velocity[4], velocity[5]));
  b.mb->setWorldToBaseRot(btQuaternion(pose[3], pose[4], pose[5], pose[6]).inverse());
  btAlignedObjectArray<btQuaternion> scratch_q;
  btAlignedObjectArray<btVector3> scratch_m;
  b.mb->forwardKinematics(scratch_q, scratch_m);
  b.mb->updateCollisionObjectWorldTransforms(scratch_q, scratch_m);
}

void World::reset_joints(int32_t body, rust::Slice<const double> q,
                         rust::Slice<const double> qd) {
  Body& b = impl_->bodies.at(body);
  if (q.size() != b.dof_links.size() || qd.size() != b.dof_links.size()) {
    throw std::invalid_argument("joint reset slices have the wrong length");
  }
  for (size_t d = 0; d < b.dof_links.size(); d++) {
    b.mb->setJointPos(b.dof_links[d], q[d]);
    b.mb->setJointVel(b.dof_links[d], qd[d]);
  }
  btAlignedObjectArray<btQuaternion> scratch_q;
  btAlignedObjectArray<btVector3> scratch_m;
  b.mb->forwardKinematics(scratch_q, scratch_m);
  b.mb->updateCollisionObjectWorldTransforms(scratch_q, scratch_m);
}

void World::clear_contacts(int32_t body) {
  Impl& m = *impl_;
  Body& b = m.bodies.at(body);
  for (btMultiBodyLinkCollider* col : b.colliders) {
    if (col->getBroadphaseHandle()) {
      m.pair_cache->cleanProxyFromPairs(col->getBroadphaseHandle(), &m.dispatcher);
    }
  }
}

std::unique_ptr<World> new_world(const EngineSettings& settings) {
  return std::make_unique<World>(settings);
}

}  // namespace gaitlab
