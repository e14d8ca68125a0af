//! URDF to robot description, in the link order pybullet builds.
//!
//! `urdf-rs` parses the standard elements; pybullet's `<contact>` tag (which
//! urdf-rs drops) and the presence of `<inertial>` are read with roxmltree.
//! Link order follows bullet3's UrdfParser and URDF2Bullet: links and joints
//! in file order, children in joint order, depth first from the root.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use super::bridge::ffi::{BodyDesc, ContactDesc, JointKind, LinkDesc, ShapeDesc, ShapeKind};
use super::engine::{GroundSettings, GroundShape, ImportOptions};
use super::error::SimError;

/// One link of the model, in Bullet order (index 0 is the base).
#[derive(Debug, Clone)]
pub struct ModelLink {
    pub name: String,
    /// Name of the joint to the parent; `None` for the base.
    pub joint_name: Option<String>,
    pub desc: LinkDesc,
}

/// A robot description built once from URDF: what the robot is. Worlds
/// (`World`) instantiate it and hold the state that steps.
#[derive(Debug, Clone)]
pub struct RobotModel {
    pub source: PathBuf,
    pub name: String,
    pub links: Vec<ModelLink>,
    pub shapes: Vec<ShapeDesc>,
}

fn element_err(path: &Path, element: impl Into<String>, message: impl Into<String>) -> SimError {
    SimError::UrdfElement {
        path: path.to_path_buf(),
        element: element.into(),
        message: message.into(),
    }
}

fn parse_contact(path: &Path, link: roxmltree::Node) -> Result<ContactDesc, SimError> {
    let mut c = ContactDesc::default();
    let Some(contact) = link.children().find(|n| n.has_tag_name("contact")) else {
        return Ok(c);
    };
    for item in contact.children().filter(|n| n.is_element()) {
        let tag = item.tag_name().name();
        let Some(raw) = item.attribute("value") else {
            continue;
        };
        let value: f64 = raw.trim().parse().map_err(|_| {
            element_err(
                path,
                format!(
                    "link '{}' <contact><{tag}>",
                    link.attribute("name").unwrap_or("?")
                ),
                format!("value '{raw}' is not a number"),
            )
        })?;
        match tag {
            "lateral_friction" => (c.has_lateral_friction, c.lateral_friction) = (true, value),
            "rolling_friction" => (c.has_rolling_friction, c.rolling_friction) = (true, value),
            "spinning_friction" => (c.has_spinning_friction, c.spinning_friction) = (true, value),
            "restitution" => (c.has_restitution, c.restitution) = (true, value),
            "inertia_scaling" => (c.has_inertia_scaling, c.inertia_scaling) = (true, value),
            _ => {} // stiffness, damping, friction_anchor: not used by gaitlab's assets
        }
    }
    Ok(c)
}

fn shape_of(path: &Path, link: &str, c: &urdf_rs::Collision) -> Result<ShapeDesc, SimError> {
    let (kind, size) = match &c.geometry {
        urdf_rs::Geometry::Box { size } => (ShapeKind::Box, size.0),
        urdf_rs::Geometry::Sphere { radius } => (ShapeKind::Sphere, [*radius, 0.0, 0.0]),
        urdf_rs::Geometry::Cylinder { radius, length } => {
            (ShapeKind::Cylinder, [*radius, *length, 0.0])
        }
        urdf_rs::Geometry::Capsule { radius, length } => {
            (ShapeKind::Capsule, [*radius, *length, 0.0])
        }
        urdf_rs::Geometry::Mesh { filename, .. } => {
            return Err(element_err(
                path,
                format!("link '{link}' <collision>"),
                format!(
                    "mesh '{}' is not supported; use box, sphere, cylinder or capsule",
                    crate::check::shorten(filename, 120)
                ),
            ))
        }
    };
    let used = if kind == ShapeKind::Box {
        3
    } else if kind == ShapeKind::Sphere {
        1
    } else {
        2
    };
    if size[..used].iter().any(|v| !(v.is_finite() && *v > 0.0)) {
        return Err(element_err(
            path,
            format!("link '{link}' <collision><geometry>"),
            format!("sizes must be finite and > 0, got {:?}", &size[..used]),
        ));
    }
    let (xyz, rpy) = (c.origin.xyz.0, c.origin.rpy.0);
    if xyz.iter().chain(&rpy).any(|v| !v.is_finite()) {
        return Err(element_err(
            path,
            format!("link '{link}' <collision><origin>"),
            format!("xyz and rpy must be finite, got {xyz:?} {rpy:?}"),
        ));
    }
    Ok(ShapeDesc {
        kind,
        size,
        xyz,
        rpy,
    })
}

/// The robots under `assets/`, embedded: a relative path that names one
/// and does not exist from the working directory (gaitlab run from
/// elsewhere, or installed) reads the embedded copy. A file that exists is
/// always read from disk, so an edited asset takes effect.
pub const BUNDLED_URDFS: [(&str, &str); 2] = [
    ("assets/a1/a1.urdf", include_str!("../../assets/a1/a1.urdf")),
    (
        "assets/aliengo/aliengo.urdf",
        include_str!("../../assets/aliengo/aliengo.urdf"),
    ),
];

/// The URDF's link tree: each link's children in joint (file) order, as
/// bullet3's UrdfParser::initTreeAndRoot, its parent joint, the root.
struct LinkTree {
    children: Vec<Vec<usize>>,
    parent_joint: Vec<Option<usize>>,
    root: usize,
}

impl LinkTree {
    fn of(robot: &urdf_rs::Robot, path: &Path) -> Result<Self, SimError> {
        let malformed = |message: String| SimError::UrdfMalformed {
            path: path.to_path_buf(),
            message,
        };
        let index_of: HashMap<&str, usize> = robot
            .links
            .iter()
            .enumerate()
            .map(|(i, l)| (l.name.as_str(), i))
            .collect();
        if index_of.len() != robot.links.len() {
            return Err(malformed("two links share a name".into()));
        }
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
        let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
        for (j, joint) in robot.joints.iter().enumerate() {
            let find = |role: &str, name: &str| {
                index_of.get(name).copied().ok_or_else(|| {
                    element_err(
                        path,
                        format!("joint '{}'", joint.name),
                        format!("{role} link '{name}' is not there"),
                    )
                })
            };
            let parent = find("parent", &joint.parent.link)?;
            let child = find("child", &joint.child.link)?;
            if parent_joint[child].is_some() {
                return Err(element_err(
                    path,
                    format!("joint '{}'", joint.name),
                    format!("link '{}' has two parent joints", joint.child.link),
                ));
            }
            parent_joint[child] = Some(j);
            children[parent].push(child);
        }
        let roots: Vec<usize> = (0..robot.links.len())
            .filter(|&i| parent_joint[i].is_none())
            .collect();
        let root = match roots.as_slice() {
            [r] => *r,
            [] => return Err(malformed("no root link (the joints form a loop)".into())),
            many => {
                let names: Vec<&str> = many.iter().map(|&i| robot.links[i].name.as_str()).collect();
                return Err(malformed(format!(
                    "several root links: {}",
                    names.join(", ")
                )));
            }
        };
        Ok(Self {
            children,
            parent_joint,
            root,
        })
    }

    /// Depth-first order from the root (URDF2Bullet's
    /// ComputeParentIndices): (URDF link index, Bullet parent index).
    fn bullet_order(&self) -> Vec<(usize, i32)> {
        let mut order: Vec<(usize, i32)> = Vec::new();
        let mut stack = vec![(self.root, -2i32)];
        while let Some((link, parent)) = stack.pop() {
            let bullet_index = order.len() as i32 - 1;
            order.push((link, parent));
            for &c in self.children[link].iter().rev() {
                stack.push((c, bullet_index));
            }
        }
        order
    }
}

/// A link's mass, inertial origin (xyz, rpy) and inertia tensor (ixx ixy
/// ixz iyy iyz izz).
type Inertial = (f64, [f64; 3], [f64; 3], [f64; 6]);

/// A link's inertial; pybullet gives a link without `<inertial>` mass 1 and
/// unit inertia.
fn inertial_of(
    link: &urdf_rs::Link,
    xml: Option<&roxmltree::Node>,
    path: &Path,
) -> Result<Inertial, SimError> {
    let has_inertial = xml
        .map(|n| n.children().any(|c| c.has_tag_name("inertial")))
        .unwrap_or(false);
    let (mass, xyz, rpy, inertia) = if has_inertial {
        let i = &link.inertial;
        let t = &i.inertia;
        (
            i.mass.value,
            i.origin.xyz.0,
            i.origin.rpy.0,
            [t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz],
        )
    } else {
        (1.0, [0.0; 3], [0.0; 3], [1.0, 0.0, 0.0, 1.0, 0.0, 1.0])
    };
    // Bullet makes a link of mass 0 static: a quadruped with a massless
    // base or leg link floats, frozen, instead of failing.
    if !(mass.is_finite() && mass > 0.0) {
        return Err(element_err(
            path,
            format!("link '{}' <inertial><mass>", link.name),
            format!(
                "mass must be finite and > 0 (Bullet makes a link of mass 0 static), got {mass}"
            ),
        ));
    }
    let diagonal = [inertia[0], inertia[3], inertia[5]];
    if inertia.iter().any(|v| !v.is_finite()) || diagonal.iter().any(|v| *v < 0.0) {
        return Err(element_err(
            path,
            format!("link '{}' <inertial><inertia>", link.name),
            format!(
                "the inertia must be finite with ixx, iyy, izz >= 0, got ixx {} ixy {} ixz {} iyy {} iyz {} izz {}",
                inertia[0], inertia[1], inertia[2], inertia[3], inertia[4], inertia[5]
            ),
        ));
    }
    if xyz.iter().chain(&rpy).any(|v| !v.is_finite()) {
        return Err(element_err(
            path,
            format!("link '{}' <inertial><origin>", link.name),
            format!("xyz and rpy must be finite, got {xyz:?} {rpy:?}"),
        ));
    }
    Ok((mass, xyz, rpy, inertia))
}

/// The parent joint's kind, origin, axis, limits and dynamics into `desc`.
fn set_joint(desc: &mut LinkDesc, joint: &urdf_rs::Joint, path: &Path) -> Result<(), SimError> {
    desc.joint = match joint.joint_type {
        urdf_rs::JointType::Fixed => JointKind::Fixed,
        urdf_rs::JointType::Revolute => JointKind::Revolute,
        urdf_rs::JointType::Continuous => JointKind::Continuous,
        ref other => {
            return Err(element_err(
                path,
                format!("joint '{}'", joint.name),
                format!("type {other:?} is not supported (revolute, continuous, fixed)"),
            ))
        }
    };
    desc.joint_xyz = joint.origin.xyz.0;
    desc.joint_rpy = joint.origin.rpy.0;
    desc.axis = joint.axis.xyz.0;
    if desc.joint != JointKind::Fixed && desc.axis.iter().all(|a| *a == 0.0) {
        return Err(element_err(
            path,
            format!("joint '{}' <axis>", joint.name),
            "axis is zero",
        ));
    }
    desc.lower = joint.limit.lower;
    desc.upper = joint.limit.upper;
    desc.max_force = joint.limit.effort;
    desc.max_velocity = joint.limit.velocity;
    if let Some(d) = &joint.dynamics {
        desc.damping = d.damping;
        desc.friction = d.friction;
    }
    Ok(())
}

impl RobotModel {
    /// Parses a URDF file (or the bundled copy of a missing `assets/` path,
    /// `BUNDLED_URDFS`). Errors name the file and the element.
    pub fn from_urdf(path: impl AsRef<Path>) -> Result<Self, SimError> {
        let path = path.as_ref();
        let text = crate::io::read_or_bundled(path, &BUNDLED_URDFS, crate::io::MAX_URDF_BYTES)
            .map_err(|source| SimError::UrdfRead {
                path: path.to_path_buf(),
                source,
            })?;
        Self::from_urdf_str(&text, path)
    }

    /// Parses URDF text; `path` is used in messages only. Links come in
    /// Bullet's order (`bullet_order`), each with its inertial
    /// (`inertial_of`), collision shapes and parent joint (`set_joint`).
    pub fn from_urdf_str(text: &str, path: &Path) -> Result<Self, SimError> {
        let malformed = |message: String| SimError::UrdfMalformed {
            path: path.to_path_buf(),
            message,
        };
        let doc = roxmltree::Document::parse(text).map_err(|e| malformed(e.to_string()))?;
        let robot = urdf_rs::read_from_string(text).map_err(|e| malformed(e.to_string()))?;
        let xml_links: HashMap<&str, roxmltree::Node> = doc
            .root_element()
            .children()
            .filter(|n| n.has_tag_name("link"))
            .filter_map(|n| n.attribute("name").map(|name| (name, n)))
            .collect();
        let tree = LinkTree::of(&robot, path)?;
        let mut links = Vec::with_capacity(robot.links.len());
        let mut shapes = Vec::new();
        for (li, parent) in tree.bullet_order() {
            let link = &robot.links[li];
            let xml = xml_links.get(link.name.as_str());
            let contact = match xml {
                Some(node) => parse_contact(path, *node)?,
                None => ContactDesc::default(),
            };
            let (mass, inertial_xyz, inertial_rpy, inertia) = inertial_of(link, xml, path)?;
            let first_shape = shapes.len() as u32;
            for c in &link.collision {
                shapes.push(shape_of(path, &link.name, c)?);
            }
            let num_shapes = shapes.len() as u32 - first_shape;
            let mut desc = LinkDesc {
                parent: parent.max(-1),
                joint: JointKind::Fixed,
                joint_xyz: [0.0; 3],
                joint_rpy: [0.0; 3],
                axis: [1.0, 0.0, 0.0],
                lower: 0.0,
                upper: 0.0,
                damping: 0.0,
                friction: 0.0,
                max_force: 0.0,
                max_velocity: 0.0,
                mass,
                inertial_xyz,
                inertial_rpy,
                inertia,
                mass_scale: 1.0,
                inertia_scale: [1.0; 3],
                first_shape,
                num_shapes,
                contact,
            };
            let mut joint_name = None;
            if let Some(j) = tree.parent_joint[li] {
                let joint = &robot.joints[j];
                joint_name = Some(joint.name.clone());
                set_joint(&mut desc, joint, path)?;
            }
            links.push(ModelLink {
                name: link.name.clone(),
                joint_name,
                desc,
            });
        }
        Ok(Self {
            source: path.to_path_buf(),
            name: robot.name,
            links,
            shapes,
        })
    }

    /// pybullet_data's ground as a model: one static link, either
    /// plane.urdf's box whose top face is z = 0 or plane_implicit.urdf's
    /// static plane z = 0.
    pub fn ground(settings: &GroundSettings) -> Self {
        let contact = ContactDesc {
            has_lateral_friction: true,
            lateral_friction: settings.lateral_friction,
            ..Default::default()
        };
        let desc = LinkDesc {
            parent: -1,
            joint: JointKind::Fixed,
            joint_xyz: [0.0; 3],
            joint_rpy: [0.0; 3],
            axis: [1.0, 0.0, 0.0],
            lower: 0.0,
            upper: 0.0,
            damping: 0.0,
            friction: 0.0,
            max_force: 0.0,
            max_velocity: 0.0,
            mass: 0.0,
            inertial_xyz: [0.0; 3],
            inertial_rpy: [0.0; 3],
            inertia: [0.0; 6],
            mass_scale: 1.0,
            inertia_scale: [1.0; 3],
            first_shape: 0,
            num_shapes: 1,
            contact,
        };
        Self {
            source: PathBuf::from("<ground>"),
            name: "plane".into(),
            links: vec![ModelLink {
                name: "planeLink".into(),
                joint_name: None,
                desc,
            }],
            shapes: vec![match settings.shape {
                GroundShape::Box => ShapeDesc {
                    kind: ShapeKind::Box,
                    size: settings.size,
                    xyz: [0.0, 0.0, -0.5 * settings.size[2]],
                    rpy: [0.0; 3],
                },
                GroundShape::Plane => ShapeDesc {
                    kind: ShapeKind::Plane,
                    size: [0.0, 0.0, 1.0],
                    xyz: [0.0; 3],
                    rpy: [0.0; 3],
                },
            }],
        }
    }

    /// Scales a link's mass and principal inertia as pybullet's
    /// changeDynamics(mass=m * s, localInertiaDiagonal=I * k) does after
    /// loading: the inertia factor applies to the inertia at the URDF mass.
    pub fn scale_dynamics(&mut self, link: usize, mass_scale: f64, inertia_scale: [f64; 3]) {
        let d = &mut self.links[link].desc;
        d.mass_scale *= mass_scale;
        for (k, s) in d.inertia_scale.iter_mut().zip(inertia_scale) {
            *k *= s;
        }
    }

    /// Overrides a link's lateral friction (pybullet's changeDynamics).
    pub fn set_lateral_friction(&mut self, link: usize, friction: f64) {
        let c = &mut self.links[link].desc.contact;
        c.has_lateral_friction = true;
        c.lateral_friction = friction;
    }

    /// Model link index (0 = base) of a link name.
    pub fn link_index(&self, name: &str) -> Result<usize, SimError> {
        self.links
            .iter()
            .position(|l| l.name == name)
            .ok_or_else(|| SimError::MissingLink {
                path: self.source.clone(),
                link: name.into(),
            })
    }

    /// Joint names of the degrees of freedom, in Bullet's dof order.
    pub fn dof_names(&self) -> Vec<&str> {
        self.links
            .iter()
            .filter(|l| l.desc.joint != JointKind::Fixed)
            .filter_map(|l| l.joint_name.as_deref())
            .collect()
    }

    /// Dof index of a named joint; the error lists the joints that exist.
    pub fn dof_index(&self, joint: &str) -> Result<usize, SimError> {
        let names = self.dof_names();
        names
            .iter()
            .position(|n| *n == joint)
            .ok_or_else(|| SimError::MissingJoint {
                path: self.source.clone(),
                joint: joint.into(),
                available: names.join(", "),
            })
    }

    /// The description the shim builds, at a base pose (quat x y z w).
    pub fn body_desc(
        &self,
        options: &ImportOptions,
        base_xyz: [f64; 3],
        base_quat: [f64; 4],
    ) -> BodyDesc {
        BodyDesc {
            links: self.links.iter().map(|l| l.desc).collect(),
            shapes: self.shapes.clone(),
            base_xyz,
            base_quat,
            self_collision: options.self_collision,
            inertia_from_file: options.inertia_from_file,
            implicit_cylinder: options.implicit_cylinder,
            cylinder_hull_segments: options.cylinder_hull_segments,
            collision_margin: options.collision_margin,
            linear_damping: options.linear_damping,
            angular_damping: options.angular_damping,
            max_applied_impulse: options.max_applied_impulse,
            max_coordinate_velocity: options.max_coordinate_velocity,
            disabled_motor_rows: options.disabled_motor_rows,
            broadphase_self_pairs: options.broadphase_self_pairs,
        }
    }
}
