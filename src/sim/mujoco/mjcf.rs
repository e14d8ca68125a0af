//! The MJCF text of a scene, written from gaitlab's own parsed model: the
//! ground, then the robot as nested bodies, one per URDF link (fixed joints
//! become welded bodies, so that every link keeps its frame), with the
//! masses and principal inertias that Bullet's import gives the same model
//! (`MassProperties`), the URDF's joint origins, axes and limits, its
//! collision primitives, and one torque motor per movable joint.
//!
//! Every number is written in Rust's shortest round-trip form, so that
//! MuJoCo's parser reads back exactly the f64 gaitlab holds.

use std::fmt::Write as _;

use super::settings::{Cone, FrictionCombination, Integrator, MujocoSettings, Solver};
use crate::sim::bridge::ffi::{JointKind, ShapeKind};
use crate::sim::RobotModel;

/// Bullet's lateral friction of a collider without a `<contact>` (btCollisionObject).
pub const BULLET_DEFAULT_FRICTION: f64 = 0.5;
/// Bullet's clamp of a combined friction (btManifoldResult, MAX_FRICTION).
pub const BULLET_MAX_FRICTION: f64 = 10.0;

/// One link's mass and principal inertia in its inertial frame, and that
/// frame in the URDF link frame (quaternion x y z w), as Bullet built them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassProperties {
    pub mass: f64,
    pub inertia: [f64; 3],
    pub frame_xyz: [f64; 3],
    pub frame_quat: [f64; 4],
}

/// A URDF rpy as a quaternion x y z w: pybullet's UrdfParser formula
/// (the one the Bullet shim uses), normalized.
pub fn rpy_to_quat(rpy: [f64; 3]) -> [f64; 4] {
    let (phi, the, psi) = (rpy[0] / 2.0, rpy[1] / 2.0, rpy[2] / 2.0);
    let (sp, cp, st, ct, ss, cs) = (
        phi.sin(),
        phi.cos(),
        the.sin(),
        the.cos(),
        psi.sin(),
        psi.cos(),
    );
    let q = [
        sp * ct * cs - cp * st * ss,
        cp * st * cs + sp * ct * ss,
        cp * ct * ss - sp * st * cs,
        cp * ct * cs + sp * st * ss,
    ];
    let n = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    q.map(|v| v / n)
}

/// "x y z" of numbers.
fn list(values: &[f64]) -> String {
    values
        .iter()
        .map(|v| format!("{v}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// MJCF's w x y z of a quaternion x y z w.
fn wxyz(q: [f64; 4]) -> String {
    list(&[q[3], q[0], q[1], q[2]])
}

/// The name of a model link's collision geom `k`.
pub fn geom_name(link: &str, k: usize) -> String {
    format!("{link}/geom{k}")
}

/// The name of the motor of a joint.
pub fn motor_name(joint: &str) -> String {
    format!("{joint}/motor")
}

/// What the scene is: the world settings, the ground and the robot at its
/// base pose (URDF base frame, quaternion x y z w).
pub struct Scene<'a> {
    pub time_step: f64,
    pub gravity: [f64; 3],
    pub settings: &'a MujocoSettings,
    pub ground: &'a RobotModel,
    pub robot: &'a RobotModel,
    /// One per robot link, model order.
    pub mass: &'a [MassProperties],
    pub base_xyz: [f64; 3],
    pub base_quat: [f64; 4],
}

fn friction_of(model: &RobotModel, link: usize) -> f64 {
    let c = &model.links[link].desc.contact;
    if c.has_lateral_friction {
        c.lateral_friction
    } else {
        BULLET_DEFAULT_FRICTION
    }
}

fn geom(out: &mut String, indent: &str, name: &str, s: &crate::sim::ShapeDesc, attrs: &str) {
    let (kind, size) = match s.kind {
        ShapeKind::Box => ("box", list(&s.size.map(|v| 0.5 * v))),
        ShapeKind::Sphere => ("sphere", list(&s.size[..1])),
        ShapeKind::Cylinder => ("cylinder", list(&[s.size[0], 0.5 * s.size[1]])),
        ShapeKind::Capsule => ("capsule", list(&[s.size[0], 0.5 * s.size[1]])),
        ShapeKind::Plane => ("plane", "0 0 1".to_string()),
        _ => ("box", list(&s.size.map(|v| 0.5 * v))),
    };
    let _ = writeln!(
        out,
        r#"{indent}<geom name="{name}" type="{kind}" size="{size}" pos="{}" quat="{}" {attrs}/>"#,
        list(&s.xyz),
        wxyz(rpy_to_quat(s.rpy)),
    );
}

impl Scene<'_> {
    /// The MJCF document.
    pub fn mjcf(&self) -> String {
        let s = self.settings;
        let mut out = String::new();
        let _ = writeln!(out, r#"<mujoco model="{} (gaitlab)">"#, self.robot.name);
        // Inertias are given, never computed from geoms; limits are stated
        // per joint.
        let _ = writeln!(
            out,
            r#"  <compiler angle="radian" inertiafromgeom="false"/>"#
        );
        let _ = writeln!(out, "  {}", self.option());
        let pairs = s.friction_combination == FrictionCombination::Product;
        // With explicit pairs no geom collides by itself (contype 0); else
        // robot geoms (contype 1, conaffinity 0) meet only the ground
        // (conaffinity 1): no self-collision, as Bullet's import without
        // URDF_USE_SELF_COLLISION.
        let contact = format!(
            r#"condim="{}" solref="{}" solimp="{}" margin="{}""#,
            s.condim,
            list(&s.contact_solref),
            list(&s.contact_solimp),
            s.margin
        );
        let _ = writeln!(out, "  <worldbody>");
        let ground_friction = friction_of(self.ground, 0);
        for (k, shape) in self.ground.shapes.iter().enumerate() {
            let attrs = if pairs {
                r#"contype="0" conaffinity="0""#.to_string()
            } else {
                format!(r#"contype="0" conaffinity="1" friction="{ground_friction} 0 0" {contact}"#)
            };
            geom(&mut out, "    ", &geom_name("ground", k), shape, &attrs);
        }
        self.body(&mut out, 0, 2, pairs, &contact);
        let _ = writeln!(out, "  </worldbody>");
        if pairs {
            self.contact_pairs(&mut out, ground_friction, &contact);
        }
        self.actuators(&mut out);
        let _ = writeln!(out, "</mujoco>");
        out
    }

    /// The `<option>` element: time step, gravity and the solver.
    fn option(&self) -> String {
        let s = self.settings;
        let integrator = match s.integrator {
            Integrator::Euler => "Euler",
            Integrator::Rk4 => "RK4",
            Integrator::Implicit => "implicit",
        };
        let cone = match s.cone {
            Cone::Pyramidal => "pyramidal",
            Cone::Elliptic => "elliptic",
        };
        let solver = match s.solver {
            Solver::Pgs => "PGS",
            Solver::Cg => "CG",
            Solver::Newton => "Newton",
        };
        format!(
            r#"<option timestep="{}" gravity="{}" integrator="{integrator}" cone="{cone}" solver="{solver}" iterations="{}" tolerance="{}" noslip_iterations="{}" impratio="{}"/>"#,
            self.time_step,
            list(&self.gravity),
            s.iterations,
            s.tolerance,
            s.noslip_iterations,
            s.impratio,
        )
    }

    /// One `<pair>` per robot geom and ground geom, with Bullet's
    /// combined friction.
    fn contact_pairs(&self, out: &mut String, ground_friction: f64, contact: &str) {
        let _ = writeln!(out, "  <contact>");
        for (l, link) in self.robot.links.iter().enumerate() {
            let mu = (friction_of(self.robot, l) * ground_friction).min(BULLET_MAX_FRICTION);
            for k in 0..link.desc.num_shapes as usize {
                for g in 0..self.ground.shapes.len() {
                    let _ = writeln!(
                        out,
                        r#"    <pair geom1="{}" geom2="{}" friction="{mu} {mu} 0 0 0" {contact}/>"#,
                        geom_name(&link.name, k),
                        geom_name("ground", g),
                    );
                }
            }
        }
        let _ = writeln!(out, "  </contact>");
    }

    /// One motor per movable joint, gear 1, no control limit.
    fn actuators(&self, out: &mut String) {
        let _ = writeln!(out, "  <actuator>");
        for link in &self.robot.links {
            if let (Some(joint), true) = (&link.joint_name, link.desc.joint != JointKind::Fixed) {
                let _ = writeln!(
                    out,
                    r#"    <motor name="{}" joint="{joint}" gear="1" ctrllimited="false"/>"#,
                    motor_name(joint)
                );
            }
        }
        let _ = writeln!(out, "  </actuator>");
    }

    /// Link `l` and its subtree, nested.
    fn body(&self, out: &mut String, l: usize, depth: usize, pairs: bool, contact: &str) {
        let pad = "  ".repeat(depth);
        let link = &self.robot.links[l];
        let d = &link.desc;
        let (pos, quat) = if l == 0 {
            (self.base_xyz, self.base_quat)
        } else {
            (d.joint_xyz, rpy_to_quat(d.joint_rpy))
        };
        let _ = writeln!(
            out,
            r#"{pad}<body name="{}" pos="{}" quat="{}">"#,
            link.name,
            list(&pos),
            wxyz(quat)
        );
        let inner = format!("{pad}  ");
        if l == 0 {
            let _ = writeln!(out, r#"{inner}<freejoint name="{}/free"/>"#, link.name);
        } else if d.joint != JointKind::Fixed {
            let name = link.joint_name.as_deref().unwrap_or(&link.name);
            let limited = d.joint == JointKind::Revolute && d.lower <= d.upper;
            let range = if limited {
                format!(r#" limited="true" range="{} {}""#, d.lower, d.upper)
            } else {
                r#" limited="false""#.to_string()
            };
            let s = self.settings;
            let _ = writeln!(
                out,
                r#"{inner}<joint name="{name}" type="hinge" axis="{}"{range} damping="{}" armature="{}" frictionloss="0" solreflimit="{}" solimplimit="{}"/>"#,
                list(&d.axis),
                d.damping,
                s.armature,
                list(&s.limit_solref),
                list(&s.limit_solimp),
            );
        }
        let m = &self.mass[l];
        if m.mass > 0.0 {
            let _ = writeln!(
                out,
                r#"{inner}<inertial pos="{}" quat="{}" mass="{}" diaginertia="{}"/>"#,
                list(&m.frame_xyz),
                wxyz(m.frame_quat),
                m.mass,
                list(&m.inertia)
            );
        }
        let friction = friction_of(self.robot, l);
        for k in 0..d.num_shapes as usize {
            let shape = &self.robot.shapes[d.first_shape as usize + k];
            let attrs = if pairs {
                r#"contype="0" conaffinity="0""#.to_string()
            } else {
                format!(r#"contype="1" conaffinity="0" friction="{friction} 0 0" {contact}"#)
            };
            geom(out, &inner, &geom_name(&link.name, k), shape, &attrs);
        }
        for (c, child) in self.robot.links.iter().enumerate() {
            if child.desc.parent + 1 == l as i32 && c != 0 {
                self.body(out, c, depth + 1, pairs, contact);
            }
        }
        let _ = writeln!(out, "{pad}</body>");
    }
}
