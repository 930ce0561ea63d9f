//! Steps 5 and 6: one box per cluster in the support frame (with the paper's two
//! corrections) and what the robot may do with each: grasp it or only push it, whether
//! other objects hide part of it, and whether it can be reached from the front.

use super::config::PerceptionConfig;
use super::footprint::{Rectangle, min_area_rectangle};
use super::frame::SupportFrame;
use crate::math::{Point2, Point3, Vector2, Vector3};

/// An object on the support, as a box in the support frame.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectBox {
    /// Index in the perception result (left to right).
    pub id: u32,
    /// Box centre in the support frame.
    pub center: Point3,
    /// Extent along the box's first axis (at `yaw`), its second axis, and height.
    pub size: Vector3,
    /// Rotation of the first axis about the support normal, from support x, radians.
    pub yaw: f32,
    /// Points of the cluster, at the camera's full resolution: when perception looks at
    /// every N-th pixel of every N-th row ([`super::PerceptionConfig::pixel_stride`]), each
    /// pixel it saw counts N squared.
    pub points: usize,
    /// Mean colour of its points, when the cloud has colour.
    pub colour: Option<[u8; 3]>,
    /// How its points' colours spread (empty when the cloud has no colour, or for a box
    /// restored from its record).
    pub colours: super::ColourHistogram,
    /// Seen depth was below the threshold: the box was extended backwards.
    pub depth_extended: bool,
    /// The cluster did not touch the support: the box was extended down to it.
    pub extended_to_support: bool,
    /// The gripper can close around it: its narrowest seen footprint side is within the
    /// gripper opening and it is low enough to lift.
    pub graspable: bool,
    /// Objects in front of it in the image (partially hiding it).
    pub occluded_by: Vec<u32>,
    /// Not partially occluded, with a clear straight path from the camera side.
    pub movable: bool,
}

impl ObjectBox {
    /// The footprint on the support.
    pub fn footprint(&self) -> Rectangle {
        Rectangle {
            center: self.center.xy(),
            size: self.size.xy(),
            yaw: self.yaw,
        }
    }

    /// The eight corners in the support frame.
    pub fn corners(&self) -> [Point3; 8] {
        let f = self.footprint().corners();
        let (lo, hi) = (
            self.center.z - self.size.z / 2.0,
            self.center.z + self.size.z / 2.0,
        );
        [
            Point3::new(f[0].x, f[0].y, lo),
            Point3::new(f[1].x, f[1].y, lo),
            Point3::new(f[2].x, f[2].y, lo),
            Point3::new(f[3].x, f[3].y, lo),
            Point3::new(f[0].x, f[0].y, hi),
            Point3::new(f[1].x, f[1].y, hi),
            Point3::new(f[2].x, f[2].y, hi),
            Point3::new(f[3].x, f[3].y, hi),
        ]
    }

    /// Axis-aligned bounds of the footprint: (min, max).
    pub fn footprint_bounds(&self) -> (Point2, Point2) {
        let c = self.footprint().corners();
        let min = c.iter().fold(Point2::new(f32::INFINITY, f32::INFINITY), |m, p| {
            Point2::new(m.x.min(p.x), m.y.min(p.y))
        });
        let max = c
            .iter()
            .fold(Point2::new(f32::NEG_INFINITY, f32::NEG_INFINITY), |m, p| {
                Point2::new(m.x.max(p.x), m.y.max(p.y))
            });
        (min, max)
    }
}

/// What one cluster contributes to its box.
#[derive(Debug, Clone, PartialEq)]
pub struct ClusterShape {
    /// Footprint sample points (voxel centroids), support x, y.
    pub footprint: Vec<Point2>,
    /// Highest point above the support.
    pub top: f32,
    /// Lowest point above the support.
    pub bottom: f32,
    /// Points in the cluster.
    pub points: usize,
    /// Mean colour.
    pub colour: Option<[u8; 3]>,
    /// How the colours spread.
    pub colours: super::ColourHistogram,
}

/// The narrowest footprint side that was seen: a depth that was only guessed (extended to
/// the default) does not make an object graspable.
fn narrowest_known_side(size: &Vector2, depth_axis: usize, depth_extended: bool) -> f32 {
    if depth_extended {
        size[1 - depth_axis]
    } else {
        size.x.min(size.y)
    }
}

/// The box of one cluster, with the depth and support corrections; `None` if degenerate.
pub fn fit_box(shape: &ClusterShape, config: &PerceptionConfig) -> Option<ObjectBox> {
    let mut rect = min_area_rectangle(&shape.footprint)?;
    // Points are voxel centroids: pad by half a voxel on each side.
    rect.size += Vector2::new(config.voxel, config.voxel);
    // The axis closest to the viewing direction (support y) measures the seen depth.
    let (u, v) = rect.axes();
    let (depth_axis, depth_dir) = if u.y.abs() > v.y.abs() { (0, u) } else { (1, v) };
    let away = if depth_dir.y < 0.0 { -depth_dir } else { depth_dir };
    let mut depth_extended = false;
    if rect.size[depth_axis] < config.min_seen_depth {
        let grow = config.default_depth - rect.size[depth_axis];
        rect.size[depth_axis] = config.default_depth;
        rect.center += away * grow / 2.0;
        depth_extended = true;
    }
    let extended_to_support = shape.bottom > config.touch_tolerance;
    let height = shape.top.max(config.voxel);
    Some(ObjectBox {
        id: 0,
        center: Point3::new(rect.center.x, rect.center.y, height / 2.0),
        size: Vector3::new(rect.size.x, rect.size.y, height),
        yaw: rect.yaw,
        points: shape.points,
        colour: shape.colour,
        colours: shape.colours.clone(),
        depth_extended,
        extended_to_support,
        graspable: narrowest_known_side(&rect.size, depth_axis, depth_extended) <= config.gripper_opening
            && height <= config.max_grasp_height,
        occluded_by: Vec::new(),
        movable: false,
    })
}

/// Image-plane bounds (normalised x/z, y/z) of a box seen from the camera.
fn image_bounds(object: &ObjectBox, frame: &SupportFrame) -> Option<(Point2, Point2)> {
    let mut min = Point2::new(f32::INFINITY, f32::INFINITY);
    let mut max = Point2::new(f32::NEG_INFINITY, f32::NEG_INFINITY);
    for corner in object.corners() {
        let c = frame.to_camera(&corner);
        if c.z <= 1e-3 {
            return None;
        }
        let (x, y) = (c.x / c.z, c.y / c.z);
        min = Point2::new(min.x.min(x), min.y.min(y));
        max = Point2::new(max.x.max(x), max.y.max(y));
    }
    Some((min, max))
}

fn overlap_fraction(a: &(Point2, Point2), b: &(Point2, Point2)) -> f32 {
    let w = (a.1.x.min(b.1.x) - a.0.x.max(b.0.x)).max(0.0);
    let h = (a.1.y.min(b.1.y) - a.0.y.max(b.0.y)).max(0.0);
    let area_b = (b.1.x - b.0.x) * (b.1.y - b.0.y);
    if area_b <= 0.0 { 0.0 } else { w * h / area_b }
}

/// Fills `occluded_by` and `movable`. B is occluded by A when `seen` (front, back) pairs
/// say so (organized clouds: seen in the image), or else when their boxes overlap in the
/// image by at least 5% of B and A is nearer the camera. An object is movable when nothing
/// occludes it and no other footprint stands in the corridor between it and the front edge
/// of the support (`front_y`), widened by the path margin.
pub fn relate(
    objects: &mut [ObjectBox],
    frame: &SupportFrame,
    front_y: f32,
    config: &PerceptionConfig,
    seen: Option<&[(u32, u32)]>,
) {
    let camera = frame.camera_in_support();
    let bounds: Vec<Option<(Point2, Point2)>> = objects.iter().map(|o| image_bounds(o, frame)).collect();
    let distance: Vec<f32> = objects.iter().map(|o| (o.center - camera).norm()).collect();
    let footprints: Vec<(Point2, Point2)> = objects.iter().map(ObjectBox::footprint_bounds).collect();
    for b in 0..objects.len() {
        let mut occluders = Vec::new();
        for a in 0..objects.len() {
            if a == b {
                continue;
            }
            let occludes = match seen {
                Some(pairs) => pairs.contains(&(objects[a].id, objects[b].id)),
                None => match (&bounds[a], &bounds[b]) {
                    (Some(ba), Some(bb)) => distance[a] < distance[b] && overlap_fraction(ba, bb) >= 0.05,
                    _ => false,
                },
            };
            if occludes {
                occluders.push(objects[a].id);
            }
        }
        let (lo, hi) = footprints[b];
        let (x0, x1) = (lo.x - config.path_margin, hi.x + config.path_margin);
        let blocked = footprints
            .iter()
            .enumerate()
            .any(|(a, (alo, ahi))| a != b && ahi.x > x0 && alo.x < x1 && alo.y < lo.y && ahi.y > front_y);
        objects[b].movable = occluders.is_empty() && !blocked;
        objects[b].occluded_by = occluders;
    }
}
