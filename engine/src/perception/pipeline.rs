//! The whole of perception, stage by stage and timed: cloud → workspace → support frame →
//! object points → voxels → clusters → boxes and their relations.

use std::borrow::Cow;
use std::time::{Duration, Instant};

use rayon::prelude::*;

use super::cloud::{CameraCloud, decode_strided};
use super::cluster::{cluster_organized, cluster_voxels, contacts, pixel_slots};
use super::config::PerceptionConfig;
use super::crop::crop;
use super::error::PerceptionError;
use super::frame::SupportFrame;
use super::objects::{ClusterShape, ObjectBox, fit_box, relate};
use super::parts::{Part, join_parts};
use super::passes::PER_TASK;
use super::plane::{FoundPlane, Plane, PlaneTracks};
use super::raw::RawCloud;
use super::support::{Support, find_support, find_walls};
use super::voxel::voxel_grid;
use crate::math::{Point2, Point3, Vector3};

/// Pixels searched past an object's edge for a nearer object (Kinect shadows are a few
/// pixels wide).
const OCCLUSION_REACH: usize = 6;
/// Boundary pixels that make one object an occluder of another.
const MIN_OCCLUSION_PIXELS: u32 = 10;

/// How long each stage took.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StageTimings {
    /// Decoding the PointCloud2 and cropping to the workspace.
    pub crop: Duration,
    /// Support plane, support frame, object points and walls.
    pub plane: Duration,
    /// Voxel grid of the object points.
    pub downsample: Duration,
    /// Euclidean clustering.
    pub cluster: Duration,
    /// Boxes, corrections, graspable, occlusion and movability.
    pub boxes: Duration,
    /// Everything.
    pub total: Duration,
}

/// What perception saw.
#[derive(Debug, Clone, PartialEq)]
pub struct Perception {
    /// Points in the cloud.
    pub total_points: usize,
    /// The pixels perceived: every `pixel_stride`-th of every `pixel_stride`-th row of an
    /// organized cloud ([`PerceptionConfig::pixel_stride`]); 1 for every pixel, as for
    /// every unorganized cloud.
    pub pixel_stride: usize,
    /// Finite points, of the pixels perceived ([`PerceptionConfig::pixel_stride`]).
    pub valid_points: usize,
    /// Finite points inside the workspace, of the pixels perceived.
    pub workspace_points: usize,
    /// The support plane, in the camera frame.
    pub support: Plane,
    /// Its inliers, of the pixels perceived.
    pub support_inliers: usize,
    /// The support frame.
    pub frame: SupportFrame,
    /// The support's extent in its own frame (its inliers' bounds): min and max x, y.
    pub extent: (Point2, Point2),
    /// Walls found (vertical planes spanning the support).
    pub walls: Vec<Plane>,
    /// The objects, left to right.
    pub objects: Vec<ObjectBox>,
    /// The support and the walls, for the same camera's next cloud.
    pub tracks: PlaneTracks,
    /// Whether the support and the walls are the tracked ones refined (no RANSAC search).
    pub tracked: bool,
    /// Per-stage times.
    pub timings: StageTimings,
}

/// Runs perception on a raw cloud.
pub fn perceive<'a>(
    cloud: impl Into<RawCloud<'a>>,
    config: &PerceptionConfig,
) -> Result<Perception, PerceptionError> {
    let started = Instant::now();
    let cloud: RawCloud<'a> = cloud.into();
    // An organized cloud's strided pixels are all that is decoded.
    let stride = pixel_stride(cloud.height > 1, config);
    let total_points = cloud.width as usize * cloud.height as usize;
    let decoded = decode_strided(cloud, config.max_points, stride)?;
    let mut result = support_of(Cow::Borrowed(&decoded), config, stride, total_points, None)?.finish();
    let decode_time = started.elapsed() - result.timings.total;
    result.timings.crop += decode_time;
    result.timings.total += decode_time;
    Ok(result)
}

/// "Up" in the camera frame: the camera's -y, or the world's +z when the pose is known.
fn up_in_camera(config: &PerceptionConfig) -> Vector3 {
    match &config.world_from_camera {
        Some(pose) => pose.inverse_transform_vector(&Vector3::z()),
        None => -Vector3::y(),
    }
}

/// Runs perception on decoded camera-frame points.
pub fn perceive_decoded(
    cloud: &CameraCloud,
    config: &PerceptionConfig,
) -> Result<Perception, PerceptionError> {
    perceive_tracked(cloud, config, None)
}

/// Runs perception on decoded camera-frame points; with `last` (the planes of the same
/// camera's previous cloud), the support and the walls are checked and refined from those
/// (RANSAC runs only when one no longer holds).
pub fn perceive_tracked(
    cloud: &CameraCloud,
    config: &PerceptionConfig,
    last: Option<&PlaneTracks>,
) -> Result<Perception, PerceptionError> {
    Ok(perceive_support(cloud, config, last)?.finish())
}

/// Perception up to the support, [`perceive_tracked`]'s first half: the crop and the
/// support plane are all that can refuse a cloud, so what [`Supported::finish`] does
/// cannot fail (and may run beside other work on the same cloud).
pub fn perceive_support<'a>(
    cloud: &'a CameraCloud,
    config: &'a PerceptionConfig,
    last: Option<&'a PlaneTracks>,
) -> Result<Supported<'a>, PerceptionError> {
    let stride = pixel_stride(cloud.is_organized(), config);
    support_of(cloud.strided(stride), config, stride, cloud.len(), last)
}

/// [`perceive_support`] of the pixels `cloud` kept at `stride` (of a cloud of
/// `total_points`), with `config` at full resolution.
fn support_of<'a>(
    cloud: Cow<'a, CameraCloud>,
    config: &'a PerceptionConfig,
    stride: usize,
    total_points: usize,
    last: Option<&'a PlaneTracks>,
) -> Result<Supported<'a>, PerceptionError> {
    let started = Instant::now();
    let config = if stride > 1 {
        Cow::Owned(config.at_stride())
    } else {
        Cow::Borrowed(config)
    };
    let cropped = crop(&cloud, &config.workspace, config.world_from_camera.as_ref())?;
    let t_crop = started.elapsed();

    let t1 = Instant::now();
    // The workspace points, contiguous: every later pass reads them in order. Indices
    // below are into `points` unless named pixels.
    let points: Vec<Point3> = cropped
        .par_iter()
        .with_min_len(PER_TASK)
        .map(|&p| cloud.points[p as usize])
        .collect();
    let all: Vec<u32> = (0..points.len() as u32).collect();
    let support = find_support(
        &points,
        &all,
        &up_in_camera(&config),
        &config,
        last.map(|l| &l.support),
    )?;
    Ok(Supported {
        cloud,
        config,
        stride,
        total_points,
        last,
        cropped,
        points,
        support,
        started,
        t_crop,
        t_support: t1.elapsed(),
    })
}

/// The stride perception looks at a cloud's pixels with: `config`'s for an organized cloud
/// (within 1 and [`PerceptionConfig::MAX_PIXEL_STRIDE`]), 1 for an unorganized one.
fn pixel_stride(organized: bool, config: &PerceptionConfig) -> usize {
    if organized { config.stride() } else { 1 }
}

/// A cloud perceived up to its support ([`perceive_support`]).
pub struct Supported<'a> {
    /// The pixels perceived: the cloud's, or every `stride`-th of them.
    cloud: Cow<'a, CameraCloud>,
    /// The configuration for those pixels ([`PerceptionConfig::at_stride`]).
    config: Cow<'a, PerceptionConfig>,
    /// The pixel stride.
    stride: usize,
    /// The whole cloud's points.
    total_points: usize,
    last: Option<&'a PlaneTracks>,
    /// The workspace's pixels.
    cropped: Vec<u32>,
    /// Their points.
    points: Vec<Point3>,
    support: Support,
    /// When perception started.
    started: Instant,
    t_crop: Duration,
    t_support: Duration,
}

impl Supported<'_> {
    /// The rest of perception: walls, object points, clusters, boxes and their relations.
    /// Its time is perception's total less the wait between the two halves.
    pub fn finish(self) -> Perception {
        let waited = self.elapsed().saturating_sub(self.t_crop + self.t_support);
        let mut perception = self.rest();
        perception.timings.total = perception.timings.total.saturating_sub(waited);
        perception
    }

    /// Time since perception started.
    pub fn elapsed(&self) -> Duration {
        self.started.elapsed()
    }

    fn rest(self) -> Perception {
        let Self {
            cloud,
            config,
            stride,
            total_points,
            last,
            cropped,
            points,
            mut support,
            started,
            t_crop,
            t_support,
        } = self;
        let (cloud, config) = (&*cloud, &*config);
        let t1 = Instant::now();
        let (frame, extent) = (support.frame, support.extent);
        // Walls are tracked only on a tracked support (the frame they were found in).
        let wall_tracks = last.filter(|_| support.found.tracked).map(|l| l.walls.as_slice());
        // The walls' points leave the support's points above it.
        let (walls, walls_tracked) = find_walls(&points, &mut support, config, wall_tracks);
        let tracked = support.found.tracked && walls_tracked;
        let tracks = PlaneTracks {
            support: support.found.track(),
            walls: walls.iter().map(FoundPlane::track).collect(),
        };
        let above = std::mem::take(&mut support.above);
        let above_in_support = std::mem::take(&mut support.above_in_support);
        let t_plane = t_support + t1.elapsed();

        let t2 = Instant::now();
        // Pixels of an organized cloud are millimetres apart, a voxel is a centimetre: every
        // other object point fills the same voxels (clustering still sees them all), unless
        // the pixels are strided already.
        let every = if cloud.is_organized() && stride == 1 { 2 } else { 1 };
        let object_points: Vec<Point3> = above_in_support.iter().step_by(every).copied().collect();
        let grid = voxel_grid(&object_points, config.voxel);
        let t_downsample = t2.elapsed();

        let t3 = Instant::now();
        let pixels: Vec<u32> = above.iter().map(|&i| cropped[i as usize]).collect();
        let slot = if cloud.is_organized() {
            pixel_slots(cloud.len(), &pixels)
        } else {
            Vec::new()
        };
        let (labels, clusters) = if cloud.is_organized() {
            cluster_organized(
                &cloud.points,
                cloud.width,
                &pixels,
                &slot,
                config.pixel_radius,
                config.cluster_tolerance,
                cloud.colours.as_deref().zip(config.colour_break),
            )
        } else {
            // stride is 1 here: every object point has its voxel.
            let (voxel_labels, n) = cluster_voxels(&grid, config.cluster_tolerance);
            (
                grid.voxel_of.iter().map(|&v| voxel_labels[v as usize]).collect(),
                n,
            )
        };
        let t_cluster = t3.elapsed();

        let t4 = Instant::now();
        let mut members: Vec<Vec<u32>> = vec![Vec::new(); clusters];
        let mut seen = vec![false; grid.keys.len()];
        for (k, &label) in labels.iter().enumerate() {
            members[label as usize].push(k as u32);
        }
        let mut shape = |m: &[u32]| shape_of(m, &grid, every, &above, &cropped, cloud, &mut seen);
        let fitted = |s: ClusterShape| fit_box(&s, config).map(|o| (s, o));
        // The clusters of an object's size that make a box, with their boxes.
        let mut fits: Vec<Option<(ClusterShape, ObjectBox)>> = members
            .iter()
            .map(|m| {
                (config.min_cluster_points..=config.max_cluster_points)
                    .contains(&m.len())
                    .then(|| shape(m))
                    .and_then(fitted)
            })
            .collect();
        // Organized clouds show where clusters meet in the image: occlusion, and parts of one
        // object seen apart.
        let contacts = cloud.is_organized().then(|| {
            let kept: Vec<bool> = fits.iter().map(Option::is_some).collect();
            let mut c = contacts(
                &cloud.points,
                cloud.width,
                &pixels,
                &slot,
                &labels,
                &kept,
                (OCCLUSION_REACH / stride).max(1),
                config.cluster_tolerance,
            );
            // Strided, a boundary pixel stands for `stride` of the camera's: the counts
            // are the camera's, as the joins' and the occlusion's thresholds expect.
            if stride > 1 {
                for (_, _, n) in c.steps.iter_mut().chain(c.level.iter_mut()) {
                    *n = n.saturating_mul(stride as u32);
                }
            }
            c
        });
        let group: Vec<u32> = match &contacts {
            Some(c) => {
                let parts: Vec<Option<Part>> = fits
                    .iter()
                    .map(|f| {
                        f.as_ref().map(|(shape, object)| Part {
                            shape,
                            footprint: object.footprint(),
                        })
                    })
                    .collect();
                join_parts(c, &parts, config)
            }
            None => (0..clusters as u32).collect(),
        };
        // Each group's parts go to its first cluster, whose box is fitted again once.
        let mut grown = vec![false; clusters];
        for label in 0..clusters {
            let into = group[label] as usize;
            if into != label && fits[label].is_some() {
                fits[label] = None;
                let part = std::mem::take(&mut members[label]);
                members[into].extend(part);
                grown[into] = true;
            }
        }
        for label in (0..clusters).filter(|&label| grown[label]) {
            fits[label] = fitted(shape(&members[label]));
        }
        let mut labelled: Vec<(u32, ObjectBox)> = fits
            .into_iter()
            .enumerate()
            .filter_map(|(label, f)| Some((label as u32, f?.1)))
            .collect();
        labelled.sort_by(|a, b| a.1.center.x.total_cmp(&b.1.center.x));
        let mut id_of_label = vec![None; clusters];
        for (id, (label, o)) in labelled.iter_mut().enumerate() {
            o.id = id as u32;
            id_of_label[*label as usize] = Some(id as u32);
        }
        let id_of = |label: u32| id_of_label[group[label as usize] as usize];
        let seen_occlusion = contacts.map(|c| {
            let mut pairs: Vec<(u32, u32)> = c
                .steps
                .into_iter()
                .filter(|&(_, _, n)| n >= MIN_OCCLUSION_PIXELS)
                .filter_map(|(front, back, _)| Some((id_of(front)?, id_of(back)?)))
                .filter(|(front, back)| front != back)
                .collect();
            pairs.sort_unstable();
            pairs.dedup();
            pairs
        });
        let mut objects: Vec<ObjectBox> = labelled.into_iter().map(|(_, o)| o).collect();
        relate(
            &mut objects,
            &frame,
            extent.0.y,
            config,
            seen_occlusion.as_deref(),
        );
        // Strided, each pixel perceived stands for stride squared of the camera's: the
        // objects' counts are the camera's, as every later threshold expects.
        if stride > 1 {
            let area = stride * stride;
            for o in &mut objects {
                o.points = o.points.saturating_mul(area);
                o.colours = o.colours.scaled(area as u32);
            }
        }
        let t_boxes = t4.elapsed();

        Perception {
            total_points,
            pixel_stride: stride,
            valid_points: cloud.valid,
            workspace_points: cropped.len(),
            support: support.found.plane,
            support_inliers: support.found.inliers.len(),
            frame,
            extent,
            walls: walls.iter().map(|w| w.plane).collect(),
            objects,
            tracks,
            tracked,
            timings: StageTimings {
                crop: t_crop,
                plane: t_plane,
                downsample: t_downsample,
                cluster: t_cluster,
                boxes: t_boxes,
                total: started.elapsed(),
            },
        }
    }
}

/// The footprint samples, height range and colour of one cluster (`members` index the
/// object points, of which every `stride`-th is in `grid`; `above` maps them to workspace
/// points and `cropped` those to pixels; `seen` is a scratch flag per voxel, left false).
fn shape_of(
    members: &[u32],
    grid: &super::voxel::VoxelGrid,
    stride: usize,
    above: &[u32],
    cropped: &[u32],
    cloud: &CameraCloud,
    seen: &mut [bool],
) -> ClusterShape {
    let mut voxels: Vec<u32> = Vec::new();
    for &k in members.iter().filter(|&&k| (k as usize).is_multiple_of(stride)) {
        let v = grid.voxel_of[k as usize / stride];
        if !seen[v as usize] {
            seen[v as usize] = true;
            voxels.push(v);
        }
    }
    for &v in &voxels {
        seen[v as usize] = false;
    }
    // The mean colour and the histogram in one pass over the cluster's points.
    let (colour, colours) = match cloud.colours.as_ref() {
        Some(colours) => {
            let (mean, histogram) = super::ColourHistogram::with_mean(
                members
                    .iter()
                    .map(|&k| colours[cropped[above[k as usize] as usize] as usize]),
            );
            (Some(mean), histogram)
        }
        None => (None, Default::default()),
    };
    ClusterShape {
        footprint: voxels.iter().map(|&v| grid.centroids[v as usize].xy()).collect(),
        top: voxels
            .iter()
            .map(|&v| grid.top[v as usize])
            .fold(f32::NEG_INFINITY, f32::max),
        bottom: voxels
            .iter()
            .map(|&v| grid.bottom[v as usize])
            .fold(f32::INFINITY, f32::min),
        points: members.len(),
        colour,
        colours,
    }
}
