//! A 3-D picture of the robot from its URDF's own collision shapes (boxes,
//! cylinders, spheres, capsules), placed at the link poses Bullet reports,
//! in perspective over a checkered ground, flat-shaded under one light and
//! drawn far to near (painter's algorithm; the shapes are convex, so back
//! faces are culled and what remains sorts well enough at this scale).

use crate::experiment::error::{ExperimentError, Result};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::sim::{BodyId, RobotModel, ShapeDesc, ShapeKind, World};

/// World poses of every model link's URDF frame (index 0: the base).
pub type Poses = Vec<Isometry3<f64>>;

fn iso(xyz: [f64; 3], q: UnitQuaternion<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::new(xyz[0], xyz[1], xyz[2]), q)
}

/// URDF origin: translation, then roll-pitch-yaw about fixed axes.
fn urdf_origin(xyz: [f64; 3], rpy: [f64; 3]) -> Isometry3<f64> {
    iso(
        xyz,
        UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}

fn quat(q: [f64; 4]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[3], q[0], q[1], q[2]))
}

/// The link frames of `body` now. Bullet reports the base's centre-of-mass
/// frame; the URDF frame is that times the inverse inertial origin.
pub fn link_poses(model: &RobotModel, world: &World, body: BodyId) -> Result<Poses> {
    let base = world.base_state(body)?;
    let inertial = urdf_origin(
        model.links[0].desc.inertial_xyz,
        model.links[0].desc.inertial_rpy,
    );
    let mut poses = vec![iso(base.position, quat(base.orientation)) * inertial.inverse()];
    for link in world.link_states(body)? {
        poses.push(iso(link.position, quat(link.orientation)));
    }
    if poses.len() != model.links.len() {
        return Err(ExperimentError::Invalid(format!(
            "{} link poses for a model of {} links",
            poses.len(),
            model.links.len()
        )));
    }
    Ok(poses)
}

/// Polygons of one shape in its own frame (centred at the origin).
fn shape_polygons(shape: &ShapeDesc) -> Vec<Vec<Point3<f64>>> {
    match shape.kind {
        ShapeKind::Box => box_faces(shape.size),
        ShapeKind::Sphere => sphere_faces(shape.size[0], 0.0),
        ShapeKind::Cylinder => cylinder_faces(shape.size[0], shape.size[1]),
        ShapeKind::Capsule => {
            let (r, len) = (shape.size[0], shape.size[1]);
            let mut faces = cylinder_faces(r, len);
            faces.truncate(16);
            faces.extend(sphere_faces(r, len / 2.0));
            faces.extend(sphere_faces(r, -len / 2.0));
            faces
        }
        _ => Vec::new(),
    }
}

/// `n` points on a circle of radius `r` at height `z`.
fn ring(r: f64, z: f64, n: usize) -> Vec<Point3<f64>> {
    (0..n)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            Point3::new(r * a.cos(), r * a.sin(), z)
        })
        .collect()
}

/// A 16-sided cylinder along z: its sides, then its two caps.
fn cylinder_faces(r: f64, len: f64) -> Vec<Vec<Point3<f64>>> {
    let n = 16;
    let (lo, hi) = (ring(r, -len / 2.0, n), ring(r, len / 2.0, n));
    let mut faces: Vec<Vec<Point3<f64>>> = (0..n)
        .map(|k| {
            let j = (k + 1) % n;
            vec![lo[k], lo[j], hi[j], hi[k]]
        })
        .collect();
    faces.push(lo);
    faces.push(hi);
    faces
}

/// A sphere of 6 rings of 12 quads, centred at height `z0`.
fn sphere_faces(r: f64, z0: f64) -> Vec<Vec<Point3<f64>>> {
    let (rings, n) = (6, 12);
    let mut faces = Vec::new();
    for i in 0..rings {
        let (t0, t1) = (
            std::f64::consts::PI * i as f64 / rings as f64,
            std::f64::consts::PI * (i + 1) as f64 / rings as f64,
        );
        let a = ring(r * t0.sin(), z0 + r * t0.cos(), n);
        let b = ring(r * t1.sin(), z0 + r * t1.cos(), n);
        for k in 0..n {
            let j = (k + 1) % n;
            faces.push(vec![a[k], a[j], b[j], b[k]]);
        }
    }
    faces
}

/// A box's six faces from its full extents.
fn box_faces(size: [f64; 3]) -> Vec<Vec<Point3<f64>>> {
    let h = [size[0] / 2.0, size[1] / 2.0, size[2] / 2.0];
    let c = |sx: f64, sy: f64, sz: f64| Point3::new(sx * h[0], sy * h[1], sz * h[2]);
    vec![
        vec![
            c(1., -1., -1.),
            c(1., 1., -1.),
            c(1., 1., 1.),
            c(1., -1., 1.),
        ],
        vec![
            c(-1., -1., -1.),
            c(-1., 1., -1.),
            c(-1., 1., 1.),
            c(-1., -1., 1.),
        ],
        vec![
            c(-1., 1., -1.),
            c(1., 1., -1.),
            c(1., 1., 1.),
            c(-1., 1., 1.),
        ],
        vec![
            c(-1., -1., -1.),
            c(1., -1., -1.),
            c(1., -1., 1.),
            c(-1., -1., 1.),
        ],
        vec![
            c(-1., -1., 1.),
            c(1., -1., 1.),
            c(1., 1., 1.),
            c(-1., 1., 1.),
        ],
        vec![
            c(-1., -1., -1.),
            c(1., -1., -1.),
            c(1., 1., -1.),
            c(-1., 1., -1.),
        ],
    ]
}

/// Colour of a link by its name: the trunk, the four legs (front blue,
/// hind red, left lighter), the feet dark.
fn link_colour(name: &str) -> RGBColor {
    let has = |s: &str| name.contains(s);
    if has("toe") || has("foot") {
        RGBColor(60, 60, 60)
    } else if has("FR") {
        RGBColor(31, 119, 180)
    } else if has("FL") {
        RGBColor(110, 170, 225)
    } else if has("RR") {
        RGBColor(200, 40, 40)
    } else if has("RL") {
        RGBColor(240, 125, 110)
    } else {
        RGBColor(245, 150, 60)
    }
}

/// A shape's polygons with their colour, in the link frame.
struct Part {
    link: usize,
    colour: RGBColor,
    origin: Isometry3<f64>,
    polygons: Vec<Vec<Point3<f64>>>,
}

/// The robot's collision shapes, built once per render.
pub struct RobotMesh {
    parts: Vec<Part>,
}

impl RobotMesh {
    pub fn new(model: &RobotModel) -> Self {
        let mut parts = Vec::new();
        for (k, link) in model.links.iter().enumerate() {
            let first = link.desc.first_shape as usize;
            for shape in model
                .shapes
                .iter()
                .skip(first)
                .take(link.desc.num_shapes as usize)
            {
                // Placeholder shapes (the A1's 1 mm IMU box) are not drawn.
                if shape.size.iter().take(2).all(|&s| s < 0.005) {
                    continue;
                }
                parts.push(Part {
                    link: k,
                    colour: link_colour(&link.name),
                    origin: urdf_origin(shape.xyz, shape.rpy),
                    polygons: shape_polygons(shape),
                });
            }
        }
        Self { parts }
    }
}

/// A pinhole camera: where it is, what it looks at, which way is up, and
/// the focal length in pixels.
#[derive(Debug, Clone, Copy)]
pub struct Camera {
    pub eye: Point3<f64>,
    pub target: Point3<f64>,
    pub up: Vector3<f64>,
    pub focal: f64,
}

/// The named views, following `target` (the robot's base).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum View {
    Side,
    Rear,
    Top,
    ThreeQuarter,
}

impl View {
    /// The camera for this view of a robot at `target` heading `yaw` (rad,
    /// about z): "side" is the robot's right side, "rear" behind it, "top"
    /// from above with its front up; `scale` moves it back for a larger
    /// robot (1: the A1's framing).
    pub fn camera(self, target: Point3<f64>, yaw: f64, height_px: u32, scale: f64) -> Camera {
        let (offset, up, fov) = match self {
            View::Side => (Vector3::new(0.0, -1.5, 0.2), Vector3::z(), 0.55),
            View::Rear => (Vector3::new(-1.5, 0.0, 0.25), Vector3::z(), 0.55),
            View::Top => (Vector3::new(0.0, 0.0, 1.6), Vector3::x(), 0.6),
            View::ThreeQuarter => (Vector3::new(0.9, -1.3, 0.6), Vector3::z(), 0.7),
        };
        let turn = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw);
        Camera {
            eye: target + turn * (offset * scale),
            target,
            up: turn * up,
            focal: height_px as f64 / 2.0 / (fov / 2.0f64).tan(),
        }
    }

    pub fn label(self) -> &'static str {
        match self {
            View::Side => "side",
            View::Rear => "rear",
            View::Top => "top",
            View::ThreeQuarter => "three-quarter",
        }
    }
}

struct Projector {
    eye: Point3<f64>,
    right: Vector3<f64>,
    up: Vector3<f64>,
    forward: Vector3<f64>,
    focal: f64,
    centre: (f64, f64),
}

impl Projector {
    fn new(c: &Camera, size: (u32, u32)) -> Self {
        let forward = (c.target - c.eye).normalize();
        let right = forward.cross(&c.up).normalize();
        let up = right.cross(&forward);
        Self {
            eye: c.eye,
            right,
            up,
            forward,
            focal: c.focal,
            centre: (size.0 as f64 / 2.0, size.1 as f64 / 2.0),
        }
    }

    /// Pixel coordinates and depth, or `None` behind the camera.
    fn project(&self, p: &Point3<f64>) -> Option<(i32, i32, f64)> {
        let d = p - self.eye;
        let z = d.dot(&self.forward);
        if z < 0.05 {
            return None;
        }
        let x = self.centre.0 + self.focal * d.dot(&self.right) / z;
        let y = self.centre.1 - self.focal * d.dot(&self.up) / z;
        if !(x.abs() < 1e5 && y.abs() < 1e5) {
            return None;
        }
        Some((x.round() as i32, y.round() as i32, z))
    }

    fn polygon(&self, pts: &[Point3<f64>]) -> Option<(Vec<(i32, i32)>, f64)> {
        let mut out = Vec::with_capacity(pts.len());
        let mut depth = 0.0;
        for p in pts {
            let (x, y, z) = self.project(p)?;
            out.push((x, y));
            depth += z;
        }
        Some((out, depth / pts.len() as f64))
    }
}

fn shade(c: RGBColor, k: f64) -> RGBColor {
    let f = |v: u8| (v as f64 * k).clamp(0.0, 255.0) as u8;
    RGBColor(f(c.0), f(c.1), f(c.2))
}

/// Draws the robot at `poses` seen by `camera` on `area` (its pixel size
/// is taken from the area), with a title in the corner.
pub fn draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    mesh: &RobotMesh,
    poses: &Poses,
    camera: &Camera,
    title: &str,
) -> Result<()> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| crate::plot::PlotError(x.to_string());
    let (w, h) = area.dim_in_pixel();
    let proj = Projector::new(camera, (w, h));
    area.fill(&RGBColor(236, 242, 248)).map_err(e)?;
    let mut tiles = ground_tiles(&proj, camera);
    tiles.sort_by(|a, b| b.0.total_cmp(&a.0));
    for (_, pts, colour) in tiles {
        area.draw(&Polygon::new(pts, colour.filled())).map_err(e)?;
    }
    let (shadows, mut faces) = robot_faces(&proj, camera, mesh, poses);
    // Opaque, so that where shadows meet no seam shows.
    for pts in shadows {
        area.draw(&Polygon::new(pts, RGBColor(172, 176, 182).filled()))
            .map_err(e)?;
    }
    faces.sort_by(|a, b| b.0.total_cmp(&a.0));
    for (_, pts, colour) in faces {
        area.draw(&Polygon::new(pts, colour.filled())).map_err(e)?;
    }
    area.draw(&Text::new(
        title.to_string(),
        (8, 6),
        ("sans-serif", 15).into_font().color(&RGBColor(40, 40, 40)),
    ))
    .map_err(e)?;
    Ok(())
}

/// Polygons in pixels with their depth and colour, drawn far to near.
type Faces = Vec<(f64, Vec<(i32, i32)>, RGBColor)>;

/// The ground: 0.25 m tiles around the camera's target, each with its depth
/// and its shade (a checkerboard fading into the sky with distance).
fn ground_tiles(proj: &Projector, camera: &Camera) -> Faces {
    let tile = 0.25;
    let (cx, cy) = (
        (camera.target.x / tile).floor() as i64,
        (camera.target.y / tile).floor() as i64,
    );
    let mut tiles = Vec::new();
    for i in -14..=14 {
        for j in -14..=14 {
            let (x0, y0) = ((cx + i) as f64 * tile, (cy + j) as f64 * tile);
            let quad = [
                Point3::new(x0, y0, 0.0),
                Point3::new(x0 + tile, y0, 0.0),
                Point3::new(x0 + tile, y0 + tile, 0.0),
                Point3::new(x0, y0 + tile, 0.0),
            ];
            if let Some((pts, depth)) = proj.polygon(&quad) {
                let dark = (cx + i + cy + j).rem_euclid(2) == 0;
                // Fades into the sky with distance.
                let fade = (depth / 8.0).min(1.0);
                let base = if dark { 196.0 } else { 222.0 };
                let v = (base + (236.0 - base) * fade) as u8;
                tiles.push((
                    depth,
                    pts,
                    RGBColor(v, v, (v as f64 * 1.02).min(255.0) as u8),
                ));
            }
        }
    }
    tiles
}

/// The robot's visible faces (depth, polygon, shade), lit from above and
/// behind the camera, and its shadow straight down on the ground (noon):
/// the down-facing faces of each convex shape, flattened.
fn robot_faces(
    proj: &Projector,
    camera: &Camera,
    mesh: &RobotMesh,
    poses: &Poses,
) -> (Vec<Vec<(i32, i32)>>, Faces) {
    let light = (proj.up * 1.2 - proj.forward - proj.right * 0.4).normalize();
    let mut faces = Vec::new();
    let mut shadows = Vec::new();
    for part in &mesh.parts {
        let pose = poses[part.link] * part.origin;
        let centre = pose * Point3::origin();
        for poly in &part.polygons {
            let world: Vec<Point3<f64>> = poly.iter().map(|p| pose * p).collect();
            let centroid = Point3::from(
                world.iter().map(|p| p.coords).sum::<Vector3<f64>>() / world.len() as f64,
            );
            // Newell's normal, turned outward (the shapes are convex).
            let mut n = Vector3::zeros();
            for (a, b) in world.iter().zip(world.iter().cycle().skip(1)) {
                n += Vector3::new(
                    (a.y - b.y) * (a.z + b.z),
                    (a.z - b.z) * (a.x + b.x),
                    (a.x - b.x) * (a.y + b.y),
                );
            }
            let Some(n) = n.try_normalize(1e-12) else {
                continue;
            };
            let n = if n.dot(&(centroid - centre)) < 0.0 {
                -n
            } else {
                n
            };
            // The down-facing faces of a convex shape cover its shadow once.
            if n.z < 0.0 {
                let flat: Vec<Point3<f64>> =
                    world.iter().map(|p| Point3::new(p.x, p.y, 0.0)).collect();
                if let Some((pts, _)) = proj.polygon(&flat) {
                    shadows.push(pts);
                }
            }
            if n.dot(&(centroid - camera.eye)) >= 0.0 {
                continue; // faces away
            }
            if let Some((pts, depth)) = proj.polygon(&world) {
                let k = 0.45 + 0.6 * n.dot(&light).max(0.0);
                faces.push((depth, pts, shade(part.colour, k)));
            }
        }
    }
    (shadows, faces)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_box_has_six_outward_faces_and_a_cylinder_caps() {
        let b = ShapeDesc {
            kind: ShapeKind::Box,
            size: [0.2, 0.1, 0.05],
            xyz: [0.0; 3],
            rpy: [0.0; 3],
        };
        let faces = shape_polygons(&b);
        assert_eq!(faces.len(), 6);
        for f in &faces {
            for p in f {
                assert!((p.x.abs() - 0.1).abs() < 1e-12);
                assert!((p.y.abs() - 0.05).abs() < 1e-12);
            }
        }
        let c = ShapeDesc {
            kind: ShapeKind::Cylinder,
            size: [0.04, 0.1, 0.0],
            ..b
        };
        assert_eq!(shape_polygons(&c).len(), 16 + 2);
    }

    #[test]
    fn the_camera_projects_its_target_to_the_centre_and_hides_what_is_behind() {
        let target = Point3::new(1.0, 2.0, 0.3);
        for view in [View::Side, View::Rear, View::Top, View::ThreeQuarter] {
            let cam = view.camera(target, 0.7, 300, 1.0);
            let p = Projector::new(&cam, (400, 300));
            assert_eq!(
                p.project(&target).map(|(x, y, _)| (x, y)),
                Some((200, 150)),
                "{view:?}"
            );
            let behind = cam.eye + (cam.eye - cam.target);
            assert!(p.project(&behind).is_none());
        }
        // Up is up in the side view: a point above the target is drawn higher.
        let cam = View::Side.camera(target, 0.0, 300, 1.0);
        let p = Projector::new(&cam, (400, 300));
        let above = p.project(&(target + Vector3::new(0.0, 0.0, 0.1))).unwrap();
        assert!(above.1 < 150);
        // Forward (+x) is to the right seen from the side (-y).
        let ahead = p.project(&(target + Vector3::new(0.1, 0.0, 0.0))).unwrap();
        assert!(ahead.0 > 200);
        // Turned with the robot: heading +y, "ahead" is +y, still to the right.
        let cam = View::Side.camera(target, std::f64::consts::FRAC_PI_2, 300, 1.0);
        let p = Projector::new(&cam, (400, 300));
        let ahead = p.project(&(target + Vector3::new(0.0, 0.1, 0.0))).unwrap();
        assert!(ahead.0 > 200 && (ahead.1 - 150).abs() <= 1, "{ahead:?}");
    }
}
