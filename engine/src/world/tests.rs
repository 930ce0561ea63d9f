//! Known-answer tests of the world model on rendered scenes (issue 4).

use crate::math::{Isometry3, Point3, Vector3};
use crate::perception::{Intrinsics, decode, estimate_intrinsics};
use crate::testing::scene::{Solid, block, board, camera, render};
use crate::world::{
    SensorModel, Silhouettes, TileMask, UprightBox, VisibilityMap, VoxelState, WorldModel, integrate,
    integrate_tiles, read_octomap_counts, write_octomap,
};

/// A 1 x 1 x 0.4 m model over a board, world frame = model frame (z up).
fn model(res: f32) -> WorldModel {
    WorldModel::new(Point3::new(-0.5, 0.0, -0.02), Point3::new(0.5, 1.0, 0.4), res).unwrap()
}

fn observe(model: &mut WorldModel, scene: &[Solid], pose: &Isometry3) -> crate::world::Changes {
    let cloud = decode(&render(scene, pose, 320, 240, false, 1), 1_000_000).unwrap();
    integrate(model, &cloud, pose, None, &SensorModel::default())
}

fn eye() -> Isometry3 {
    camera(Point3::new(0.0, -0.4, 0.3), 25.0, 0.0)
}

#[test]
fn states_bricks_and_counts() {
    let mut m = model(0.01);
    let total = m.counts().total();
    assert_eq!(m.counts().unknown(), total);
    assert_eq!(m.dims().map(|d| d % 8), [0, 0, 0]);
    assert_eq!(m.set([3, 4, 5], VoxelState::Occupied), VoxelState::Unknown);
    assert_eq!(m.state([3, 4, 5]), VoxelState::Occupied);
    assert_eq!(m.counts().occupied(), 1);
    assert_eq!(m.state_at(&m.center([3, 4, 5])), VoxelState::Occupied);
    assert_eq!(
        m.state_at(&Point3::new(5.0, 5.0, 5.0)),
        VoxelState::Unknown,
        "outside"
    );
    assert!(WorldModel::new(Point3::origin(), Point3::origin(), 0.01).is_err());
    assert!(WorldModel::new(Point3::origin(), Point3::new(1.0, 1.0, 1.0), 0.0).is_err());
    assert!(WorldModel::new(Point3::origin(), Point3::new(100.0, 100.0, 100.0), 0.001).is_err());
}

#[test]
fn memory_is_two_bits_a_voxel_plus_under_ten_percent_when_dense() {
    let mut m = model(0.01);
    let dims = m.dims();
    // A checkerboard of free and occupied: nothing collapses.
    for z in 0..dims[2] {
        for y in 0..dims[1] {
            for x in 0..dims[0] {
                let s = if (x + y + z) % 2 == 0 {
                    VoxelState::Free
                } else {
                    VoxelState::Occupied
                };
                m.set([x, y, z], s);
            }
        }
    }
    let voxels = m.counts().total() as f64;
    let bytes = m.memory_bytes() as f64;
    assert!(
        bytes <= voxels * 2.0 / 8.0 * 1.1,
        "{bytes} bytes for {voxels} voxels"
    );
    assert!(bytes >= voxels * 2.0 / 8.0);
}

#[test]
fn projective_integration_sees_free_surface_and_leaves_the_shadow_unknown() {
    let scene = [board(1.2, 1.2), block(0.0, 0.5, 0.1, 0.1, 0.2, [255, 0, 0])];
    let mut m = model(0.01);
    let changes = observe(&mut m, &scene, &eye());
    assert!(
        changes.newly_free > 10_000 && changes.newly_occupied > 500,
        "{changes:?}"
    );
    // In front of the block, in the air: free.
    assert_eq!(m.state_at(&Point3::new(0.0, 0.3, 0.1)), VoxelState::Free);
    // The block's front face (y = 0.45): occupied.
    assert_eq!(m.state_at(&Point3::new(0.0, 0.452, 0.1)), VoxelState::Occupied);
    // Right behind the block, low: hidden, unknown.
    assert_eq!(m.state_at(&Point3::new(0.0, 0.62, 0.05)), VoxelState::Unknown);
    // Just above the board: free; inside the board, under its top: never seen.
    assert_eq!(m.state_at(&Point3::new(0.2, 0.3, 0.015)), VoxelState::Free);
    assert_eq!(m.state_at(&Point3::new(0.2, 0.3, -0.015)), VoxelState::Unknown);
    assert_eq!(
        m.counts().total(),
        m.counts().free() + m.counts().occupied() + m.counts().unknown()
    );
}

#[test]
fn knowledge_survives_occlusion_and_observations_override_it() {
    let empty = [board(1.2, 1.2)];
    let mut m = model(0.01);
    observe(&mut m, &empty, &eye());
    let behind = Point3::new(0.0, 0.6, 0.05);
    assert_eq!(
        m.state_at(&behind),
        VoxelState::Free,
        "seen free with nothing in the way"
    );
    // A box appears in front: the space behind it is hidden now, but stays known free
    // (paper Fig. 8l).
    let with_box = [board(1.2, 1.2), block(0.0, 0.45, 0.1, 0.1, 0.2, [255, 0, 0])];
    observe(&mut m, &with_box, &eye());
    assert_eq!(m.state_at(&behind), VoxelState::Free);
    assert_eq!(m.state_at(&Point3::new(0.0, 0.402, 0.1)), VoxelState::Occupied);
    // Someone moves the box away behind our back: the next cloud frees its old place.
    let moved = [board(1.2, 1.2), block(0.3, 0.3, 0.1, 0.1, 0.2, [255, 0, 0])];
    observe(&mut m, &moved, &eye());
    assert_eq!(
        m.state_at(&Point3::new(0.0, 0.402, 0.1)),
        VoxelState::Free,
        "observed empty now"
    );
    assert_eq!(m.state_at(&Point3::new(0.3, 0.252, 0.1)), VoxelState::Occupied);
}

#[test]
fn an_executed_move_clears_the_old_box_and_occupies_the_new_one() {
    let scene = [board(1.2, 1.2), block(0.0, 0.5, 0.1, 0.1, 0.2, [255, 0, 0])];
    let mut m = model(0.01);
    observe(&mut m, &scene, &eye());
    let from = UprightBox {
        center: Point3::new(0.0, 0.5, 0.1),
        size: Vector3::new(0.1, 0.1, 0.2),
        yaw: 0.0,
    };
    m.stamp_object(&from);
    assert_eq!(m.counts_in(&from).occupied(), m.voxels_in(&from).len() as u64);
    let to = UprightBox {
        center: Point3::new(0.3, 0.3, 0.1),
        yaw: 0.5,
        ..from
    };
    let (freed, occupied) = m.apply_move(&from, &to);
    assert!(freed > 0 && occupied > 0);
    assert_eq!(m.counts_in(&from).occupied(), 0);
    assert!(m.all_unknown_in(&UprightBox {
        center: Point3::new(0.0, 0.63, 0.05),
        size: Vector3::new(0.06, 0.04, 0.06),
        yaw: 0.0,
    }));
    assert!(m.any_free_in(&from));
    assert_eq!(m.counts_in(&to).occupied(), m.voxels_in(&to).len() as u64);
}

#[test]
fn two_views_fuse_into_one_model() {
    let scene = [board(1.2, 1.2), block(0.0, 0.5, 0.1, 0.1, 0.2, [255, 0, 0])];
    let mut one = model(0.01);
    observe(&mut one, &scene, &eye());
    let mut two = one.clone();
    // A second camera from the right, looking left across the scene.
    let side = Isometry3::from_parts(
        nalgebra::Translation3::new(0.55, 0.5, 0.3),
        nalgebra::UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f32::consts::FRAC_PI_2),
    ) * camera(Point3::origin(), 25.0, 0.0);
    observe(&mut two, &scene, &side);
    assert!(two.counts().unknown() < one.counts().unknown());
    // Behind the block from the first view, seen from the side.
    let hidden = Point3::new(0.0, 0.6, 0.15);
    assert_eq!(one.state_at(&hidden), VoxelState::Unknown);
    assert_ne!(two.state_at(&hidden), VoxelState::Unknown);
}

/// A full integration works its bricks out in parallel and writes them in order: the model
/// (its bricks' layout too) and the changes are the same on any number of threads, and the
/// same as the one-brick-at-a-time integration of a cloud's tiles gives with every tile.
#[test]
fn issue_19_a_full_integration_is_the_same_on_any_number_of_threads() {
    let scene = [board(1.2, 1.2), block(0.0, 0.5, 0.1, 0.1, 0.2, [255, 0, 0])];
    let side = Isometry3::from_parts(
        nalgebra::Translation3::new(0.55, 0.5, 0.3),
        nalgebra::UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f32::consts::FRAC_PI_2),
    ) * camera(Point3::origin(), 25.0, 0.0);
    let clouds: Vec<_> = [eye(), side]
        .iter()
        .map(|pose| decode(&render(&scene, pose, 320, 240, false, 1), 1_000_000).unwrap())
        .collect();
    let sensor = SensorModel::default();
    let full = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut m = model(0.01);
            let changes: Vec<_> = clouds
                .iter()
                .zip([eye(), side])
                .map(|(cloud, pose)| integrate(&mut m, cloud, &pose, None, &sensor))
                .collect();
            (m, changes)
        })
    };
    let one = full(1);
    assert!(one.1.iter().all(|c| c.changed() > 10_000), "{:?}", one.1);
    for threads in [2, 3, 8] {
        assert!(full(threads) == one, "{threads} threads");
    }
    let mut by_tiles = model(0.01);
    let mut kept = Silhouettes::new();
    for (cloud, pose) in clouds.iter().zip([eye(), side]) {
        let k = estimate_intrinsics(cloud).unwrap();
        let all = TileMask::all(k.width, k.height);
        integrate_tiles(&mut by_tiles, cloud, &pose, &k, &sensor, &all, &mut kept);
    }
    assert!(by_tiles == one.0, "every tile, one brick at a time");
}

#[test]
fn unorganized_clouds_are_ray_cast() {
    let scene = [board(1.2, 1.2), block(0.0, 0.5, 0.1, 0.1, 0.2, [255, 0, 0])];
    let mut cloud = render(&scene, &eye(), 160, 120, false, 1);
    cloud.width *= cloud.height;
    cloud.height = 1;
    let cloud = decode(&cloud, 1_000_000).unwrap();
    let mut m = model(0.01);
    let changes = integrate(&mut m, &cloud, &eye(), None, &SensorModel::default());
    assert!(changes.newly_occupied > 100);
    assert_eq!(m.state_at(&Point3::new(0.0, 0.3, 0.1)), VoxelState::Free);
    assert_eq!(m.state_at(&Point3::new(0.0, 0.62, 0.05)), VoxelState::Unknown);
}

#[test]
fn octomap_export_counts_match_the_model() {
    let scene = [board(1.2, 1.2), block(0.0, 0.5, 0.1, 0.1, 0.2, [255, 0, 0])];
    let mut m = model(0.01);
    observe(&mut m, &scene, &eye());
    let counts = read_octomap_counts(&write_octomap(&m).unwrap()).unwrap();
    assert_eq!(counts.free, m.counts().free());
    assert_eq!(counts.occupied, m.counts().occupied());
    assert!(read_octomap_counts(b"# Octomap OcTree binary file\nid OcTree\nsize 3\ndata\n\x01").is_err());
}

#[test]
fn visibility_follows_the_occupied_voxels() {
    let scene = [board(1.2, 1.2), block(0.0, 0.5, 0.1, 0.1, 0.2, [255, 0, 0])];
    let mut m = model(0.01);
    let cloud = decode(&render(&scene, &eye(), 320, 240, false, 1), 1_000_000).unwrap();
    let k: Intrinsics = estimate_intrinsics(&cloud).unwrap();
    integrate(&mut m, &cloud, &eye(), Some(&k), &SensorModel::default());
    let view = VisibilityMap::new(&m, &eye(), &k);
    assert!(
        view.visible(&Point3::new(0.0, 0.3, 0.05)),
        "in front of the block"
    );
    assert!(!view.visible(&Point3::new(0.0, 0.62, 0.05)), "behind the block");
    assert!(view.visible(&Point3::new(0.3, 0.62, 0.05)), "beside it");
    assert!(!view.visible(&Point3::new(3.0, 0.5, 0.05)), "outside the image");
}

/// Issue 19: a sample's points tested at once, with their bounds, are visible exactly when
/// each one is: inside the image, across its edges, behind the camera and behind the block.
#[test]
fn issue_19_all_visible_normalised_agrees_with_each_points_test() {
    use rand::{Rng, SeedableRng};
    let mut m = model(0.01);
    let scene = [board(1.0, 1.0), block(0.0, 0.5, 0.2, 0.1, 0.15, [200, 0, 0])];
    let cloud = decode(&render(&scene, &eye(), 320, 240, false, 1), 1_000_000).unwrap();
    let k: Intrinsics = estimate_intrinsics(&cloud).unwrap();
    integrate(&mut m, &cloud, &eye(), Some(&k), &SensorModel::default());
    let view = VisibilityMap::new(&m, &eye(), &k);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(19);
    let (mut seen, mut hidden, mut outside) = (0, 0, 0);
    for _ in 0..20_000 {
        // Eight points around a centre, as a sample's are.
        let centre = [
            rng.random_range(-0.9f32..0.9),
            rng.random_range(-0.7f32..0.7),
            rng.random_range(-0.05f32..1.2),
        ];
        let spread = rng.random_range(0.001f32..0.08);
        let points: Vec<[f32; 3]> = (0..8)
            .map(|_| {
                [
                    centre[0] + rng.random_range(-spread..spread),
                    centre[1] + rng.random_range(-spread..spread),
                    centre[2] + rng.random_range(-spread..spread),
                ]
            })
            .collect();
        let fold = |k: usize, f: fn(f32, f32) -> f32, start: f32| points.iter().map(|p| p[k]).fold(start, f);
        let bounds = [
            fold(0, f32::min, f32::INFINITY),
            fold(0, f32::max, f32::NEG_INFINITY),
            fold(1, f32::min, f32::INFINITY),
            fold(1, f32::max, f32::NEG_INFINITY),
            fold(2, f32::min, f32::INFINITY),
        ];
        let each = points.iter().all(|p| view.visible_normalised(p[0], p[1], p[2]));
        assert_eq!(view.all_visible_normalised(&points, &bounds), each, "{points:?}");
        let in_image = |x: f32, y: f32| {
            let (u, v) = (k.fx * x + k.cx + 0.5, k.fy * y + k.cy + 0.5);
            u >= 0.0 && v >= 0.0 && u < k.width as f32 && v < k.height as f32
        };
        // The groups the bounds put inside the image, in front of the camera, take the
        // shortcut: both answers must be among them.
        if bounds[4] > 1e-4 && in_image(bounds[0], bounds[2]) && in_image(bounds[1], bounds[3]) {
            if each {
                seen += 1;
            } else {
                hidden += 1;
            }
        } else {
            outside += 1;
        }
    }
    assert!(
        seen > 1_000 && hidden > 1_000 && outside > 1_000,
        "inside: {seen} seen, {hidden} not; {outside} not inside"
    );
}

/// A snapshot restores whatever its origin: the grid is taken as stored, not recomputed
/// from bounds, which float rounding moved by a voxel for some origins (issue 15: an engine
/// panic's recovery found a scene whose stored record would not load).
#[test]
fn issue_15_every_snapshot_origin_restores() {
    let mut moved_by_recomputing = 0;
    for i in 0..400 {
        let min = Point3::new(-0.4 - i as f32 * 0.0037, -0.02 - i as f32 * 0.0011, -0.03);
        let m = WorldModel::new(min, Point3::new(0.6, 1.0, 0.4), 0.01).unwrap();
        let parts = m.to_parts();
        let back =
            WorldModel::from_parts(&parts).unwrap_or_else(|e| panic!("origin {:?}: {e}", parts.origin));
        assert_eq!(back.to_parts(), parts);
        let origin = Point3::from(parts.origin);
        let size = nalgebra::Vector3::from(parts.dims.map(|d| d as f32)) * parts.resolution;
        let again = WorldModel::new(origin, origin + size, parts.resolution).unwrap();
        if again.dims() != parts.dims || again.origin() != origin {
            moved_by_recomputing += 1;
        }
    }
    assert!(
        moved_by_recomputing > 0,
        "the sweep has origins that recomputing the grid moves"
    );
}
