// Thin shim over MuJoCo (Debian's libmujoco 2.2.2): compiles an MJCF text
// that Rust writes, steps it, and copies MuJoCo's arrays into Rust slices.
// No robot, frame or contact logic lives here; Rust owns the types, the model
// text and the errors.
#pragma once

#include <memory>

#include "rust/cxx.h"

struct mjModel_;
struct mjData_;

namespace gaitlab {

class MujocoWorld {
 public:
  MujocoWorld(mjModel_* model, mjData_* data);
  ~MujocoWorld();
  MujocoWorld(const MujocoWorld&) = delete;
  MujocoWorld& operator=(const MujocoWorld&) = delete;

  // nq, nv, nu, nbody, ngeom (mjModel sizes).
  void sizes(rust::Slice<int32_t> out5) const;
  // mj_name2id; -1 when absent. kind: 1 body, 3 joint, 5 geom, 18 actuator
  // (mjtObj).
  int32_t name_id(int32_t kind, rust::Str name) const;
  // jnt_qposadr and jnt_dofadr of a joint.
  void joint_address(int32_t joint, rust::Slice<int32_t> out2) const;
  // geom_bodyid of every geom.
  void geom_bodies(rust::Slice<int32_t> out) const;

  void set_ctrl(rust::Slice<const double> ctrl);
  // mj_step.
  void step();
  void qpos(rust::Slice<double> out) const;
  void qvel(rust::Slice<double> out) const;
  // Writes qpos and qvel; qacc_warmstart is zeroed when `clear_warmstart`.
  void set_state(rust::Slice<const double> qpos, rust::Slice<const double> qvel,
                 bool clear_warmstart);
  // After mj_kinematics, mj_comPos and mj_comVel at the current state (qpos
  // restored after them: mj_kinematics renormalizes it in place), per
  // body (world included): xpos(3), xquat wxyz(4), xipos(3), ximat as a
  // quaternion wxyz (mju_mat2Quat, 4), and mj_objectVelocity of the body's
  // inertial frame in the world frame: angular(3), linear(3). 20 per body.
  void body_states(rust::Slice<double> out20n) const;
  // The contacts of the last mj_step: per contact geom1, geom2, dist and the
  // normal force (mj_contactForce's first value).
  rust::Vec<double> contacts() const;

 private:
  mjModel_* m_;
  mjData_* d_;
};

// Compiles MJCF text (held in a MuJoCo virtual file system) into a model and
// its data; the compiler's message is the error.
std::unique_ptr<MujocoWorld> new_mujoco_world(rust::Str mjcf);
// mj_versionString().
rust::String mujoco_version();

}  // namespace gaitlab
