//! Criterion benchmarks of whole explorations of the grid world: adaptive (issue 2's goals:
//! 3x4 with 6 objects at H0 = 2 under 1 ms; 5x5 with 12 objects at H0 = 2 under 1 s) and
//! the belief planner (issue 16's goal: 3x4 with 6 objects under 50 ms).
#![allow(clippy::expect_used)] // fixed, valid inputs

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use rand::seq::index::sample;
use rummage_service::planner::grid::{Board, GridBeliefPlanner, GridWorld};
use rummage_service::planner::{ExploreConfig, SearchLimits, Strategy, explore, explore_with};
use rummage_service::study::stream;

fn placements(board: &Board, objects: usize, count: usize) -> Vec<Vec<usize>> {
    let mut rng = stream(7, &[objects as u64]);
    (0..count)
        .map(|_| sample(&mut rng, board.cells(), objects).into_vec())
        .collect()
}

fn whole_exploration(c: &mut Criterion) {
    let mut group = c.benchmark_group("grid_adaptive_h0_2");
    for (rows, cols, objects, samples) in [(3, 4, 6, 100), (5, 5, 12, 10)] {
        let board = Board::new(rows, cols).expect("valid board");
        let config = ExploreConfig::new(Strategy::Adaptive {
            initial: 2,
            cap: None,
        });
        let cases = placements(&board, objects, 8);
        group.sample_size(samples);
        // One iteration explores all 8 placements; the throughput line gives explorations/s.
        group.throughput(Throughput::Elements(cases.len() as u64));
        group.bench_with_input(
            BenchmarkId::from_parameter(format!("{rows}x{cols}_{objects}objects")),
            &cases,
            |b, cases| {
                b.iter(|| {
                    for placement in cases {
                        let mut world = GridWorld::new(board, placement).expect("valid placement");
                        let model = *world.model();
                        let mut rng = stream(1, &[]);
                        std::hint::black_box(explore(&model, &mut world, &config, &mut rng));
                    }
                })
            },
        );
    }
    group.finish();
}

fn whole_belief_exploration(c: &mut Criterion) {
    let mut group = c.benchmark_group("grid_belief");
    let board = Board::new(3, 4).expect("valid board");
    let cases = placements(&board, 6, 8);
    group.sample_size(20);
    // One iteration explores all 8 placements, each with a fresh planner (nothing cached).
    group.throughput(Throughput::Elements(cases.len() as u64));
    group.bench_with_input(BenchmarkId::from_parameter("3x4_6objects"), &cases, |b, cases| {
        b.iter(|| {
            for placement in cases {
                let mut world = GridWorld::new(board, placement).expect("valid placement");
                let model = *world.model();
                let mut planner = GridBeliefPlanner::new(model, placement.len());
                let mut rng = stream(1, &[]);
                std::hint::black_box(explore_with(
                    &model,
                    &mut world,
                    &mut planner,
                    SearchLimits::default(),
                    200,
                    &mut rng,
                ));
            }
        })
    });
    group.finish();
}

criterion_group!(benches, whole_exploration, whole_belief_exploration);
criterion_main!(benches);
