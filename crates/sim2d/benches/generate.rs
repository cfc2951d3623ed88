//! Layout generation (docs/DECISIONS.md W1, W8): the solvable layouts of the fixed seeds
//! 0..100 from the default ranges, including their redraws, the solvability checks and the
//! layouts' validation (throughput in layouts: the time per layout is the mean over these
//! seeds); the robot grid and the distance field towards one point of the default layout.
//!
//! `cargo bench -p sim2d --bench generate`

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use sim2d::navigation::{DistanceField, Grid};
use sim2d::{GeneratorConfig, Layout, Vector, generate};

const SEEDS: u64 = 100;

fn generation(c: &mut Criterion) {
    let cfg = GeneratorConfig::default();
    let mut group = c.benchmark_group("generate");
    group.throughput(Throughput::Elements(SEEDS));
    group.bench_function("layouts_of_seeds_0_to_100", |b| {
        b.iter(|| {
            for seed in 0..SEEDS {
                black_box(generate(&cfg, black_box(seed)).unwrap());
            }
        })
    });
    group.finish();
    let layout = Layout::default();
    c.bench_function("robot_grid_default_layout", |b| {
        b.iter(|| black_box(Grid::for_robot(black_box(&layout), true, 0.35)))
    });
    let grid = Grid::for_robot(&layout, true, 0.35);
    let mut field = DistanceField::new(&grid, Vector::new(35.5, 35.5));
    c.bench_function("distance_field_default_layout", |b| {
        b.iter(|| field.compute(&grid, black_box(Vector::new(20.0, 20.0))))
    });
    // The geodesic judge's object field: searched from the object until the cells around the
    // robot, 12 away across the arena's middle, are final (src/task/geodesic.rs `field_for`).
    c.bench_function("distance_field_object_window", |b| {
        let robot = Vector::new(14.0, 26.0);
        b.iter(|| field.compute_around(&grid, black_box(Vector::new(26.0, 26.0)), Some((robot, 5))))
    });
}

criterion_group!(benches, generation);
criterion_main!(benches);
