//! Criterion benchmarks of whole adaptive explorations of the grid world (issue 2's goals:
//! 3x4 with 6 objects at H0 = 2 under 1 ms; 5x5 with 12 objects at H0 = 2 under 1 s).
#![allow(clippy::expect_used)] // fixed, valid inputs

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use rand::seq::index::sample;
use rummage_service::planner::grid::{Board, GridWorld};
use rummage_service::planner::{ExploreConfig, Strategy, explore};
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

criterion_group!(benches, whole_exploration);
criterion_main!(benches);
