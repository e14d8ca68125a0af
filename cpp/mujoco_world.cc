// MuJoCo world: MuJoCo calls only (see mujoco_world.h).
#include "gaitlab/cpp/mujoco_world.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "gaitlab/src/sim/mujoco/bridge.rs.h"

namespace gaitlab {

namespace {
void need(size_t got, size_t want, const char* what) {
  if (got != want) {
    throw std::invalid_argument(std::string(what) + ": slice has length " +
                                std::to_string(got) + ", MuJoCo's array " +
                                std::to_string(want));
  }
}
}  // namespace

MujocoWorld::MujocoWorld(mjModel* model, mjData* data) : m_(model), d_(data) {}

MujocoWorld::~MujocoWorld() {
  mj_deleteData(d_);
  mj_deleteModel(m_);
}

std::unique_ptr<MujocoWorld> new_mujoco_world(rust::Str mjcf) {
  // mjVFS holds thousands of file slots: on the heap.
  std::unique_ptr<mjVFS> vfs(new mjVFS);
  mj_defaultVFS(vfs.get());
  const char* name = "gaitlab.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(mjcf.size())) != 0) {
    throw std::runtime_error("MuJoCo's virtual file system refused the model");
  }
  const int slot = mj_findFileVFS(vfs.get(), name);
  std::memcpy(vfs->filedata[slot], mjcf.data(), mjcf.size());
  char error[1000] = "";
  mjModel* m = mj_loadXML(name, vfs.get(), error, sizeof(error));
  mj_deleteVFS(vfs.get());
  if (m == nullptr) throw std::runtime_error(std::string("MuJoCo: ") + error);
  mjData* d = mj_makeData(m);
  if (d == nullptr) {
    mj_deleteModel(m);
    throw std::runtime_error("MuJoCo: mj_makeData failed");
  }
  return std::unique_ptr<MujocoWorld>(new MujocoWorld(m, d));
}

rust::String mujoco_version() { return rust::String(mj_versionString()); }

void MujocoWorld::sizes(rust::Slice<int32_t> out) const {
  need(out.size(), 5, "sizes");
  out[0] = m_->nq;
  out[1] = m_->nv;
  out[2] = m_->nu;
  out[3] = m_->nbody;
  out[4] = m_->ngeom;
}

int32_t MujocoWorld::name_id(int32_t kind, rust::Str name) const {
  return mj_name2id(m_, kind, std::string(name).c_str());
}

void MujocoWorld::joint_address(int32_t joint, rust::Slice<int32_t> out) const {
  need(out.size(), 2, "joint address");
  if (joint < 0 || joint >= m_->njnt) throw std::out_of_range("no such joint");
  out[0] = m_->jnt_qposadr[joint];
  out[1] = m_->jnt_dofadr[joint];
}

void MujocoWorld::geom_bodies(rust::Slice<int32_t> out) const {
  need(out.size(), m_->ngeom, "geom bodies");
  for (int g = 0; g < m_->ngeom; g++) out[g] = m_->geom_bodyid[g];
}

void MujocoWorld::set_ctrl(rust::Slice<const double> ctrl) {
  need(ctrl.size(), m_->nu, "ctrl");
  for (int i = 0; i < m_->nu; i++) d_->ctrl[i] = ctrl[i];
}

void MujocoWorld::step() { mj_step(m_, d_); }

void MujocoWorld::qpos(rust::Slice<double> out) const {
  need(out.size(), m_->nq, "qpos");
  for (int i = 0; i < m_->nq; i++) out[i] = d_->qpos[i];
}

void MujocoWorld::qvel(rust::Slice<double> out) const {
  need(out.size(), m_->nv, "qvel");
  for (int i = 0; i < m_->nv; i++) out[i] = d_->qvel[i];
}

void MujocoWorld::set_state(rust::Slice<const double> qpos,
                            rust::Slice<const double> qvel, bool clear_warmstart) {
  need(qpos.size(), m_->nq, "qpos");
  need(qvel.size(), m_->nv, "qvel");
  for (int i = 0; i < m_->nq; i++) d_->qpos[i] = qpos[i];
  for (int i = 0; i < m_->nv; i++) d_->qvel[i] = qvel[i];
  if (clear_warmstart) {
    for (int i = 0; i < m_->nv; i++) d_->qacc_warmstart[i] = 0;
  }
}

void MujocoWorld::body_states(rust::Slice<double> out) const {
  need(out.size(), 20 * static_cast<size_t>(m_->nbody), "body states");
  // mj_kinematics normalizes the free joint's quaternion in qpos in place
  // (MuJoCo 2.2.2), and normalizing a unit quaternion again can move its
  // last bit: a readout must not change the state, so qpos is restored.
  std::vector<mjtNum> qpos(d_->qpos, d_->qpos + m_->nq);
  mj_kinematics(m_, d_);
  mj_comPos(m_, d_);
  mj_comVel(m_, d_);
  std::copy(qpos.begin(), qpos.end(), d_->qpos);
  for (int b = 0; b < m_->nbody; b++) {
    double* o = &out[20 * b];
    for (int k = 0; k < 3; k++) o[k] = d_->xpos[3 * b + k];
    for (int k = 0; k < 4; k++) o[3 + k] = d_->xquat[4 * b + k];
    for (int k = 0; k < 3; k++) o[7 + k] = d_->xipos[3 * b + k];
    mju_mat2Quat(o + 10, d_->ximat + 9 * b);
    mj_objectVelocity(m_, d_, mjOBJ_BODY, b, o + 14, 0);
  }
}

rust::Vec<double> MujocoWorld::contacts() const {
  rust::Vec<double> out;
  out.reserve(4 * static_cast<size_t>(d_->ncon));
  for (int i = 0; i < d_->ncon; i++) {
    mjtNum force[6];
    mj_contactForce(m_, d_, i, force);
    out.push_back(d_->contact[i].geom1);
    out.push_back(d_->contact[i].geom2);
    out.push_back(d_->contact[i].dist);
    out.push_back(force[0]);
  }
  return out;
}

}  // namespace gaitlab
