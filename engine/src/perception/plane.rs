//! Step 2: planes by RANSAC (seeded) with a least-squares refinement, and the choice of the
//! support among them: the largest plane roughly facing up with objects standing on it.
//! Vertical planes spanning the support (a shelf's back and side walls) are found the same
//! way so that they are not taken for objects.

use nalgebra::SymmetricEigen;
use rand::seq::index::sample;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::config::PerceptionConfig;
use super::error::PerceptionError;
use super::frame::SupportFrame;
use crate::math::{Point2, Point3, Vector3};

/// The plane `normal · p + offset = 0`, its normal pointing to the camera's side.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    /// Unit normal, towards the camera.
    pub normal: Vector3,
    /// Signed distance of the camera centre from the plane (positive).
    pub offset: f32,
}

impl Plane {
    /// Signed distance of `p` (positive on the camera's side).
    pub fn distance(&self, p: &Point3) -> f32 {
        self.normal.dot(&p.coords) + self.offset
    }

    /// The plane through three points, oriented towards the camera at the origin.
    fn through(a: &Point3, b: &Point3, c: &Point3) -> Option<Self> {
        let n = (b - a).cross(&(c - a));
        let norm = n.norm();
        if norm < 1e-9 {
            return None;
        }
        Some(Self::oriented(n / norm, a))
    }

    fn oriented(normal: Vector3, on: &Point3) -> Self {
        let offset = -normal.dot(&on.coords);
        if offset < 0.0 {
            Self {
                normal: -normal,
                offset: -offset,
            }
        } else {
            Self { normal, offset }
        }
    }
}

/// The least-squares plane through `points` (smallest eigenvector of their covariance).
pub fn fit_least_squares(points: impl Iterator<Item = Point3>) -> Option<Plane> {
    let (mut n, mut sum, mut outer) = (
        0usize,
        nalgebra::Vector3::<f64>::zeros(),
        nalgebra::Matrix3::<f64>::zeros(),
    );
    for p in points {
        let q = p.coords.cast::<f64>();
        n += 1;
        sum += q;
        outer += q * q.transpose();
    }
    if n < 3 {
        return None;
    }
    let mean = sum / n as f64;
    let covariance = outer / n as f64 - mean * mean.transpose();
    let eigen = SymmetricEigen::new(covariance);
    let smallest = eigen.eigenvalues.imin();
    let normal: nalgebra::Vector3<f64> = eigen.eigenvectors.column(smallest).into_owned();
    Some(Plane::oriented(
        normal.cast::<f32>().normalize(),
        &Point3::from(mean.cast::<f32>()),
    ))
}

/// Refines `plane` by regressing each point's height over it on its position along it
/// (h = a u + b v + c). Unlike the eigenvector fit this is not tilted by depth noise,
/// which runs along the camera rays and so mostly within a plane seen at a grazing angle.
pub fn fit_height_regression(plane: &Plane, points: impl Iterator<Item = Point3>) -> Option<Plane> {
    let n = plane.normal;
    let helper = if n.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let e1 = n.cross(&helper).normalize();
    let e2 = n.cross(&e1);
    let (mut ata, mut atb, mut count) = (
        nalgebra::Matrix3::<f64>::zeros(),
        nalgebra::Vector3::<f64>::zeros(),
        0usize,
    );
    for p in points {
        let (u, v, h) = (
            f64::from(e1.dot(&p.coords)),
            f64::from(e2.dot(&p.coords)),
            f64::from(n.dot(&p.coords)),
        );
        let row = nalgebra::Vector3::new(u, v, 1.0);
        ata += row * row.transpose();
        atb += row * h;
        count += 1;
    }
    if count < 3 {
        return None;
    }
    let x = ata.lu().solve(&atb)?;
    let (a, b, c) = (x[0] as f32, x[1] as f32, x[2] as f32);
    let normal = n - e1 * a - e2 * b;
    let norm = normal.norm();
    if !norm.is_finite() || norm < 1e-6 {
        return None;
    }
    let plane = Plane {
        normal: normal / norm,
        offset: -c / norm,
    };
    Some(if plane.offset < 0.0 {
        Plane {
            normal: -plane.normal,
            offset: -plane.offset,
        }
    } else {
        plane
    })
}

/// A plane found in the cloud, with every point within the threshold of it.
#[derive(Debug, Clone, PartialEq)]
pub struct FoundPlane {
    /// The refined plane.
    pub plane: Plane,
    /// Indices of its inliers.
    pub inliers: Vec<u32>,
}

/// Best plane by RANSAC over `candidates` (indices into `points`) whose normal passes
/// `accept`, refined twice by least squares over all of `candidates`.
fn ransac(
    points: &[Point3],
    candidates: &[u32],
    accept: &dyn Fn(&Vector3) -> bool,
    config: &super::config::PlaneConfig,
    rng: &mut ChaCha8Rng,
    level: Option<&Vector3>,
) -> Option<FoundPlane> {
    if candidates.len() < 3 {
        return None;
    }
    let scored: Vec<Point3> = sample(rng, candidates.len(), config.sample_points.min(candidates.len()))
        .into_iter()
        .map(|i| points[candidates[i] as usize])
        .collect();
    if let Some(up) = level {
        return level_plane(points, candidates, &scored, up, config, rng);
    }
    let mut plane = most_supported(&scored, config, || {
        let pick = |rng: &mut ChaCha8Rng| scored[rng.random_range(0..scored.len())];
        let (a, b, c) = (pick(rng), pick(rng), pick(rng));
        Plane::through(&a, &b, &c).filter(|plane| accept(&plane.normal))
    })?;
    // Refine on the scored sample (thousands of points fix a plane well), then take every
    // inlier of the whole candidate set once, and fit those (strided) for the final plane.
    for _ in 0..2 {
        let near = scored
            .iter()
            .copied()
            .filter(|p| plane.distance(p).abs() < config.threshold);
        match fit_least_squares(near) {
            Some(refined) if accept(&refined.normal) => plane = refined,
            _ => break,
        }
    }
    let inliers: Vec<u32> = candidates
        .iter()
        .copied()
        .filter(|&i| plane.distance(&points[i as usize]).abs() < config.threshold)
        .collect();
    // Then regress heights, tightening the band to the residuals each round (on the
    // sample), and once more over a strided third of all inliers: points just inside the
    // threshold but off the plane (a shelf's front edge, an object's foot) would otherwise
    // tilt it.
    let mut band = config.threshold;
    for round in 0..3 {
        let near: Vec<Point3> = if round < 2 {
            scored
                .iter()
                .copied()
                .filter(|p| plane.distance(p).abs() < band)
                .collect()
        } else {
            inliers
                .iter()
                .step_by(3)
                .map(|&i| points[i as usize])
                .filter(|p| plane.distance(p).abs() < band)
                .collect()
        };
        let Some(refined) = fit_height_regression(&plane, near.iter().copied()) else {
            break;
        };
        if !accept(&refined.normal) {
            break;
        }
        let sum: f64 = near.iter().map(|p| f64::from(refined.distance(p)).powi(2)).sum();
        let rms = (sum / near.len().max(1) as f64).sqrt() as f32;
        band = (2.5 * rms).clamp(0.002, config.threshold);
        plane = refined;
    }
    Some(FoundPlane { plane, inliers })
}

/// Of `config.iterations` hypotheses (`None`: a draw that makes none), the first plane with
/// the most of `scored` within the threshold.
fn most_supported(
    scored: &[Point3],
    config: &super::config::PlaneConfig,
    mut hypothesis: impl FnMut() -> Option<Plane>,
) -> Option<Plane> {
    let mut best: Option<(Plane, usize)> = None;
    for _ in 0..config.iterations {
        let Some(plane) = hypothesis() else {
            continue;
        };
        let count = scored
            .iter()
            .filter(|p| plane.distance(p).abs() < config.threshold)
            .count();
        if best.is_none_or(|(_, n)| count > n) {
            best = Some((plane, count));
        }
    }
    best.map(|(plane, _)| plane)
}

/// [`ransac`] for a plane whose normal is known (`up`, from the camera pose): one point per
/// hypothesis, and only the height refined (the mean of the inliers', twice).
fn level_plane(
    points: &[Point3],
    candidates: &[u32],
    scored: &[Point3],
    up: &Vector3,
    config: &super::config::PlaneConfig,
    rng: &mut ChaCha8Rng,
) -> Option<FoundPlane> {
    let mut plane = most_supported(scored, config, || {
        Some(Plane::oriented(*up, &scored[rng.random_range(0..scored.len())]))
    })?;
    let mut band = config.threshold;
    for _ in 0..2 {
        let near: Vec<f32> = scored
            .iter()
            .map(|p| plane.distance(p))
            .filter(|d| d.abs() < band)
            .collect();
        if near.is_empty() {
            break;
        }
        let mean = near.iter().sum::<f32>() / near.len() as f32;
        plane.offset -= mean;
        let rms = (near.iter().map(|d| (d - mean).powi(2)).sum::<f32>() / near.len() as f32).sqrt();
        band = (2.5 * rms).clamp(0.002, config.threshold);
    }
    let inliers = candidates
        .iter()
        .copied()
        .filter(|&i| plane.distance(&points[i as usize]).abs() < config.threshold)
        .collect();
    Some(FoundPlane { plane, inliers })
}

/// The support plane, its frame, and the points standing on it.
#[derive(Debug, Clone, PartialEq)]
pub struct Support {
    /// The plane and its inliers.
    pub found: FoundPlane,
    /// The support frame.
    pub frame: SupportFrame,
    /// The inliers' bounds in the support frame (min, max of x and y).
    pub extent: (Point2, Point2),
    /// Points above the support, between the object heights, over its extent.
    pub above: Vec<u32>,
}

/// The frame, extent and standing points of `found`.
fn support_of(
    points: &[Point3],
    candidates: &[u32],
    found: FoundPlane,
    config: &PerceptionConfig,
) -> Support {
    let frame = SupportFrame::new(&found.plane);
    // Every other inlier bounds the support as well as all of them (they are dense).
    let extent = found.inliers.iter().step_by(2).fold(
        (
            Point2::new(f32::INFINITY, f32::INFINITY),
            Point2::new(f32::NEG_INFINITY, f32::NEG_INFINITY),
        ),
        |(lo, hi), &i| {
            let p = frame.to_support(&points[i as usize]);
            (
                Point2::new(lo.x.min(p.x), lo.y.min(p.y)),
                Point2::new(hi.x.max(p.x), hi.y.max(p.y)),
            )
        },
    );
    let above = candidates
        .iter()
        .copied()
        .filter(|&i| {
            // The height first (one dot product): most points lie on the support.
            let h = found.plane.distance(&points[i as usize]);
            if h <= config.min_object_height || h >= config.max_object_height {
                return false;
            }
            let p = frame.to_support(&points[i as usize]);
            p.z > config.min_object_height
                && p.z < config.max_object_height
                && (extent.0.x..=extent.1.x).contains(&p.x)
                && (extent.0.y..=extent.1.y).contains(&p.y)
        })
        .collect();
    Support {
        found,
        frame,
        extent,
        above,
    }
}

/// Finds the support: the largest up-facing plane that has objects standing on it, trying
/// up to `candidates` planes (each found after removing the previous one's inliers, which
/// then count as objects on none); the largest plane if none has.
pub fn find_support(
    points: &[Point3],
    candidates: &[u32],
    up: &Vector3,
    config: &PerceptionConfig,
) -> Result<Support, PerceptionError> {
    let plane_config = &config.plane;
    let max_tilt_deg = if config.world_from_camera.is_some() {
        plane_config.max_tilt_known_up_deg.min(plane_config.max_tilt_deg)
    } else {
        plane_config.max_tilt_deg
    };
    let cos_tilt = max_tilt_deg.to_radians().cos();
    // With the camera pose, up is known: the support is level, only its height is sought.
    let level = config.world_from_camera.is_some().then_some(up);
    let accept = |n: &Vector3| n.dot(up) >= cos_tilt;
    let mut rng = ChaCha8Rng::seed_from_u64(plane_config.seed);
    let mut remaining = candidates.to_vec();
    let mut largest: Option<Support> = None;
    // Planes come largest first, so the first one with objects on it is the support.
    for _ in 0..plane_config.candidates.max(1) {
        let Some(plane) = ransac(points, &remaining, &accept, plane_config, &mut rng, level) else {
            break;
        };
        if plane.inliers.len() < plane_config.min_inliers {
            break;
        }
        // Points of larger planes found before are not objects standing on this one.
        let support = support_of(points, &remaining, plane, config);
        if support.above.len() >= config.min_cluster_points {
            return Ok(support);
        }
        let mut taken = support.found.inliers.clone();
        taken.sort_unstable();
        remaining.retain(|i| taken.binary_search(i).is_err());
        if largest
            .as_ref()
            .is_none_or(|l| support.found.inliers.len() > l.found.inliers.len())
        {
            largest = Some(support);
        }
    }
    largest.ok_or(PerceptionError::NoSupportPlane {
        max_tilt_deg,
        min_inliers: plane_config.min_inliers,
    })
}

/// Finds up to three walls: vertical planes (within 20°) standing on the edges of the
/// support. Only the points over the support within `wall_band` of its left, right or back
/// edge are searched, so objects in the middle never look like walls; a plane there is a
/// wall when it has at least `wall_min_points` inliers and under 5% of the support lies
/// behind it. Each wall takes every point of `above` within twice the inlier threshold.
pub fn find_walls(
    points: &[Point3],
    above: &[u32],
    support: &Support,
    config: &PerceptionConfig,
) -> Vec<FoundPlane> {
    let (lo, hi) = support.extent;
    let band = config.wall_band;
    let near_edge: Vec<u32> = above
        .iter()
        .copied()
        .filter(|&i| {
            let p = support.frame.to_support(&points[i as usize]);
            p.x < lo.x + band || p.x > hi.x - band || p.y > hi.y - band
        })
        .collect();
    let up = support.found.plane.normal;
    let accept = |n: &Vector3| n.dot(&up).abs() < 20f32.to_radians().sin();
    let mut rng = ChaCha8Rng::seed_from_u64(config.plane.seed ^ 0x5741_4C4C);
    let mut remaining = near_edge;
    let mut walls = Vec::new();
    for _ in 0..6 {
        if remaining.len() < config.wall_min_points || walls.len() == 3 {
            break;
        }
        let Some(wall) = ransac(points, &remaining, &accept, &config.plane, &mut rng, None) else {
            break;
        };
        let behind = support
            .found
            .inliers
            .iter()
            .filter(|&&i| wall.plane.distance(&points[i as usize]) < -config.plane.threshold)
            .count();
        let mut taken = wall.inliers.clone();
        taken.sort_unstable();
        remaining.retain(|i| taken.binary_search(i).is_err());
        if wall.inliers.len() >= config.wall_min_points && behind * 20 <= support.found.inliers.len() {
            walls.push(wall.plane);
        }
    }
    let reach = 2.0 * config.plane.threshold;
    walls
        .into_iter()
        .map(|plane| FoundPlane {
            plane,
            inliers: above
                .iter()
                .copied()
                .filter(|&i| plane.distance(&points[i as usize]).abs() < reach)
                .collect(),
        })
        .collect()
}
