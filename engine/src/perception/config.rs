//! Every perception parameter, defaulted for a Kinect-class camera looking at a shelf.

use crate::math::{Isometry3, Point3};

/// Which points belong to the scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Workspace {
    /// Points within `max_range` metres of the camera centre.
    Auto {
        /// Range limit, metres (default 1.5).
        max_range: f32,
    },
    /// An axis-aligned box, in the camera frame, or in the world frame when the camera pose
    /// is given.
    Box {
        /// Lower corner.
        min: Point3,
        /// Upper corner.
        max: Point3,
    },
}

/// Support-plane detection (RANSAC, then least squares).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneConfig {
    /// Inlier distance, metres.
    pub threshold: f32,
    /// Largest angle between the plane normal and "up", degrees, when up is only the
    /// camera's -y (no camera pose given).
    pub max_tilt_deg: f32,
    /// The same when the camera pose gives up (world +z): a support is level, and a
    /// tilted plane through the board's front strip and the objects' feet must not win.
    pub max_tilt_known_up_deg: f32,
    /// RANSAC hypotheses per plane.
    pub iterations: usize,
    /// Points RANSAC scores hypotheses on (a seeded subsample).
    pub sample_points: usize,
    /// Fewest inliers (in the whole workspace) a support must have.
    pub min_inliers: usize,
    /// Up-facing planes compared when choosing the support.
    pub candidates: usize,
    /// Seed of RANSAC's choices.
    pub seed: u64,
}

/// Everything between a cloud and its object boxes.
#[derive(Debug, Clone, PartialEq)]
pub struct PerceptionConfig {
    /// Clouds with more points are refused (default 5 million).
    pub max_points: usize,
    /// The workspace crop.
    pub workspace: Workspace,
    /// The camera's pose in the world, if known; "up" is then the world's +z.
    pub world_from_camera: Option<Isometry3>,
    /// Support plane detection.
    pub plane: PlaneConfig,
    /// Points closer to the support than this belong to it, metres.
    pub min_object_height: f32,
    /// Points higher above the support than this are ignored, metres.
    pub max_object_height: f32,
    /// Vertical planes with at least this many points on the edges of the support are
    /// walls (a shelf's back and sides) and are not objects.
    pub wall_min_points: usize,
    /// Walls are searched among the points this close to the support's left, right and
    /// back edges, metres.
    pub wall_band: f32,
    /// Voxel edge of the downsampled object points, metres.
    pub voxel: f32,
    /// Largest gap between two points of one object, metres.
    pub cluster_tolerance: f32,
    /// Fewest points in an object (500: about what a 4 x 4 x 10 cm object shows a
    /// Kinect-class camera at 1.5 m).
    pub min_cluster_points: usize,
    /// Most points in an object.
    pub max_cluster_points: usize,
    /// Pixel radius searched for neighbours in an organized cloud.
    pub pixel_radius: usize,
    /// An organized cloud is perceived on every `pixel_stride`-th pixel of every
    /// `pixel_stride`-th row (1, the default: every pixel). The counts above and the pixel
    /// radius are at the camera's full resolution: perception scales them to the pixels it
    /// looks at ([`PerceptionConfig::at_stride`]). An unorganized cloud is perceived whole.
    pub pixel_stride: usize,
    /// Neighbouring pixels whose colours differ by more than this (sum over the channels,
    /// 0-765) are not joined; `None`: colour is not looked at.
    pub colour_break: Option<u16>,
    /// A cluster seen shallower than this (along the view) is only a front face, metres.
    pub min_seen_depth: f32,
    /// ... and its box is extended backwards to this depth, metres.
    pub default_depth: f32,
    /// A cluster whose lowest point is higher than this above the support rests on
    /// something hidden; its box is extended down to the support, metres.
    pub touch_tolerance: f32,
    /// Widest footprint side the gripper can close around (PR2: 0.09 m).
    pub gripper_opening: f32,
    /// Tallest object the gripper lifts, metres.
    pub max_grasp_height: f32,
    /// Clearance beside an object's front path for the gripper, metres.
    pub path_margin: f32,
}

impl Default for PlaneConfig {
    fn default() -> Self {
        Self {
            threshold: 0.012,
            max_tilt_deg: 60.0,
            max_tilt_known_up_deg: 15.0,
            iterations: 200,
            sample_points: 2000,
            min_inliers: 500,
            candidates: 3,
            seed: 1,
        }
    }
}

impl Default for PerceptionConfig {
    fn default() -> Self {
        Self {
            max_points: 5_000_000,
            workspace: Workspace::Auto { max_range: 1.5 },
            world_from_camera: None,
            plane: PlaneConfig::default(),
            min_object_height: 0.015,
            max_object_height: 0.6,
            wall_min_points: 2000,
            wall_band: 0.04,
            voxel: 0.01,
            cluster_tolerance: 0.02,
            min_cluster_points: 500,
            max_cluster_points: 1_000_000,
            pixel_radius: 2,
            pixel_stride: 1,
            colour_break: Some(300),
            min_seen_depth: 0.04,
            default_depth: 0.08,
            touch_tolerance: 0.025,
            gripper_opening: 0.09,
            max_grasp_height: 0.35,
            path_margin: 0.02,
        }
    }
}

impl PerceptionConfig {
    /// Largest [`PerceptionConfig::pixel_stride`]: every 8th pixel of every 8th row leaves
    /// a Kinect's 640 x 480 image 80 x 60 pixels.
    pub const MAX_PIXEL_STRIDE: usize = 8;

    /// [`PerceptionConfig::pixel_stride`] within 1 and [`PerceptionConfig::MAX_PIXEL_STRIDE`].
    pub fn stride(&self) -> usize {
        self.pixel_stride.clamp(1, Self::MAX_PIXEL_STRIDE)
    }

    /// This configuration for the strided pixels of an organized cloud: the point counts
    /// divided by the stride squared (a surface shows that many fewer pixels), the pixel
    /// radius by the stride (each at least 1), and a stride of 1 (the pixels are already
    /// strided). A stride of 1 leaves it as it is.
    pub fn at_stride(&self) -> PerceptionConfig {
        let stride = self.stride();
        if stride == 1 {
            return self.clone();
        }
        let area = stride * stride;
        let fewer = |n: usize| (n / area).max(1);
        let mut config = PerceptionConfig {
            wall_min_points: fewer(self.wall_min_points),
            min_cluster_points: fewer(self.min_cluster_points),
            max_cluster_points: fewer(self.max_cluster_points),
            pixel_radius: (self.pixel_radius / stride).max(1),
            pixel_stride: 1,
            ..self.clone()
        };
        config.plane.min_inliers = fewer(self.plane.min_inliers);
        config
    }
}
