// Thin shim over Bullet's multibody world. It builds and steps Bullet objects
// from descriptions that Rust passes in, and reads state back into Rust slices.
// No robot, policy or reward logic lives here; Rust owns the types and errors.
#pragma once

#include <memory>

#include "rust/cxx.h"

namespace gaitlab {

struct EngineSettings;
struct BodyDesc;

class World {
 public:
  explicit World(const EngineSettings& settings);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // Builds a multibody as pybullet's URDF importer does; returns its index.
  int32_t add_body(const BodyDesc& desc);

  int32_t num_links(int32_t body) const;
  // Per link (base first) the mass and principal inertia Bullet uses, and
  // the inertial frame in the URDF link frame: mass(1), inertia(3),
  // position(3), quat xyzw(4).
  void mass_properties(int32_t body, rust::Slice<double> out11n) const;
  int32_t num_dofs(int32_t body) const;

  // Adds one torque per degree of freedom (in link order) for the next step.
  void set_joint_torques(int32_t body, rust::Slice<const double> torques);
  // One simulation step of the configured time step.
  void step();

  // pos(3) quat xyzw(4) of the base's centre-of-mass frame; linear(3) and
  // angular(3) velocity in the world frame (as pybullet's
  // getBasePositionAndOrientation and getBaseVelocity).
  void base_state(int32_t body, rust::Slice<double> out13) const;
  void joint_state(int32_t body, rust::Slice<double> q,
                   rust::Slice<double> qd) const;
  // Per link: URDF link-frame position(3), quat xyzw(4), COM linear
  // velocity(3), angular velocity(3), all in the world frame.
  void link_states(int32_t body, rust::Slice<double> out13n) const;
  // Contacts of each link of `body` with any collider of `other`: number of
  // manifold points and summed normal force (applied impulse / dt).
  void contacts(int32_t body, int32_t other, rust::Slice<int32_t> counts,
                rust::Slice<double> normal_forces) const;

  // Base centre-of-mass pose (pos, quat xyzw) and velocities, as pybullet's
  // resetBasePositionAndOrientation and resetBaseVelocity.
  void reset_base(int32_t body, rust::Slice<const double> pose7,
                  rust::Slice<const double> velocity6);
  void reset_joints(int32_t body, rust::Slice<const double> q,
                    rust::Slice<const double> qd);
  // Drops cached contact manifolds of a body (fresh warm-start after reset).
  void clear_contacts(int32_t body);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

std::unique_ptr<World> new_world(const EngineSettings& settings);

}  // namespace gaitlab
