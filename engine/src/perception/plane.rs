//! Step 2: planes by RANSAC (seeded) with a least-squares refinement; `support.rs` chooses
//! the support and the walls among them.

use nalgebra::SymmetricEigen;
use rand::Rng;
use rand::seq::index::sample;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::passes::{filter_items, partition_items};
use crate::math::{Point3, Vector3};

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

    /// Its point nearest the camera (the origin).
    pub fn point(&self) -> Point3 {
        Point3::from(self.normal * -self.offset)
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
    /// Share of the RANSAC sample within the threshold of it (0 to 1).
    pub share: f32,
    /// Whether it was refined from an earlier cloud's plane ([`PlaneTrack`]) rather than
    /// found by RANSAC.
    pub tracked: bool,
}

/// A plane of an earlier cloud of the same camera (camera frame), and the share of the
/// RANSAC sample that lay on it then. A fixed camera sees its support and walls where they
/// were: the next cloud checks the plane on its own sample and, when it still holds,
/// refines it instead of drawing hypotheses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneTrack {
    /// The plane.
    pub plane: Plane,
    /// Share of its sample within the threshold when it was found (0 to 1).
    pub share: f32,
}

/// The planes of one cloud that the next cloud of the same camera checks first: the
/// support and the walls.
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneTracks {
    /// The support.
    pub support: PlaneTrack,
    /// The walls.
    pub walls: Vec<PlaneTrack>,
}

/// A tracked plane holds when at least this share of what lay on it then lies on it now
/// (an object moved changes a few percent; a camera moved, most).
pub const TRACK_HOLDS: f32 = 0.9;

/// Share of `scored` within `threshold` of `plane`.
fn share_on(plane: &Plane, scored: &[Point3], threshold: f32) -> f32 {
    let on = scored
        .iter()
        .filter(|p| plane.distance(p).abs() < threshold)
        .count();
    on as f32 / scored.len().max(1) as f32
}

/// The candidates within `threshold` of `plane`, in order (tested in parallel); with
/// `rest`, the others too, in order, written there (in the same pass).
fn inliers_of(
    plane: &Plane,
    points: &[Point3],
    candidates: &[u32],
    threshold: f32,
    rest: Option<&mut Vec<u32>>,
) -> Vec<u32> {
    let on = |i: u32| plane.distance(&points[i as usize]).abs() < threshold;
    match rest {
        Some(rest) => {
            let (inliers, off) = partition_items(candidates, on);
            *rest = off;
            inliers
        }
        None => filter_items(candidates, on),
    }
}

/// Best plane by RANSAC over `candidates` (indices into `points`) whose normal passes
/// `accept`, refined twice by least squares over all of `candidates`. With `track`, the
/// earlier plane is checked on the sample first and, when it holds ([`TRACK_HOLDS`]),
/// refined the same way in place of the hypotheses. With `rest`, the candidates that are
/// not inliers are written there, in order (what removing the inliers from `candidates`
/// leaves), when a plane is found.
#[allow(clippy::too_many_arguments)] // the points, the choice of plane, its search and its rest
pub(super) fn ransac(
    points: &[Point3],
    candidates: &[u32],
    accept: &dyn Fn(&Vector3) -> bool,
    config: &super::config::PlaneConfig,
    rng: &mut ChaCha8Rng,
    level: Option<&Vector3>,
    track: Option<&PlaneTrack>,
    rest: Option<&mut Vec<u32>>,
) -> Option<FoundPlane> {
    if candidates.len() < 3 {
        return None;
    }
    let scored: Vec<Point3> = sample(rng, candidates.len(), config.sample_points.min(candidates.len()))
        .into_iter()
        .map(|i| points[candidates[i] as usize])
        .collect();
    let held = track
        .filter(|t| {
            accept(&t.plane.normal) && share_on(&t.plane, &scored, config.threshold) >= TRACK_HOLDS * t.share
        })
        .map(|t| t.plane);
    let found = match level {
        Some(up) => level_plane(points, candidates, &scored, up, config, rng, held, rest),
        None => general_plane(points, candidates, &scored, accept, config, rng, held, rest),
    };
    found.map(|(plane, inliers)| FoundPlane {
        plane,
        inliers,
        share: share_on(&plane, &scored, config.threshold),
        tracked: held.is_some(),
    })
}

impl FoundPlane {
    /// The plane as the next cloud of the same camera checks it.
    pub fn track(&self) -> PlaneTrack {
        PlaneTrack {
            plane: self.plane,
            share: self.share,
        }
    }
}

/// A plane of any orientation `accept` takes: `held`, or the best of the hypotheses, then
/// refined; with its inliers among `candidates`.
#[allow(clippy::too_many_arguments)] // ransac's own, less its level
fn general_plane(
    points: &[Point3],
    candidates: &[u32],
    scored: &[Point3],
    accept: &dyn Fn(&Vector3) -> bool,
    config: &super::config::PlaneConfig,
    rng: &mut ChaCha8Rng,
    held: Option<Plane>,
    rest: Option<&mut Vec<u32>>,
) -> Option<(Plane, Vec<u32>)> {
    let mut plane = match held {
        Some(plane) => plane,
        None => most_supported(scored, config, || {
            let pick = |rng: &mut ChaCha8Rng| scored[rng.random_range(0..scored.len())];
            let (a, b, c) = (pick(rng), pick(rng), pick(rng));
            Plane::through(&a, &b, &c).filter(|plane| accept(&plane.normal))
        })?,
    };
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
    let inliers = inliers_of(&plane, points, candidates, config.threshold, rest);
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
    Some((plane, inliers))
}

/// Of `config.iterations` hypotheses (`None`: a draw that makes none), the first plane with
/// the most of `scored` within the threshold.
fn most_supported(
    scored: &[Point3],
    config: &super::config::PlaneConfig,
    mut hypothesis: impl FnMut() -> Option<Plane>,
) -> Option<Plane> {
    // The hypotheses are drawn in order (one random stream), then scored in parallel.
    let hypotheses: Vec<Plane> = (0..config.iterations).filter_map(|_| hypothesis()).collect();
    let counts: Vec<usize> = hypotheses
        .par_iter()
        .map(|plane| {
            scored
                .iter()
                .filter(|p| plane.distance(p).abs() < config.threshold)
                .count()
        })
        .collect();
    let mut best: Option<(Plane, usize)> = None;
    for (plane, count) in hypotheses.into_iter().zip(counts) {
        if best.is_none_or(|(_, n)| count > n) {
            best = Some((plane, count));
        }
    }
    best.map(|(plane, _)| plane)
}

/// [`ransac`] for a plane whose normal is known (`up`, from the camera pose): `held` (at
/// its height, with that normal) or one point per hypothesis, and only the height refined
/// (the mean of the inliers', twice).
#[allow(clippy::too_many_arguments)] // ransac's own, less its acceptance
fn level_plane(
    points: &[Point3],
    candidates: &[u32],
    scored: &[Point3],
    up: &Vector3,
    config: &super::config::PlaneConfig,
    rng: &mut ChaCha8Rng,
    held: Option<Plane>,
    rest: Option<&mut Vec<u32>>,
) -> Option<(Plane, Vec<u32>)> {
    let mut plane = match held {
        Some(plane) => Plane::oriented(*up, &plane.point()),
        None => most_supported(scored, config, || {
            Some(Plane::oriented(*up, &scored[rng.random_range(0..scored.len())]))
        })?,
    };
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
    let inliers = inliers_of(&plane, points, candidates, config.threshold, rest);
    Some((plane, inliers))
}
