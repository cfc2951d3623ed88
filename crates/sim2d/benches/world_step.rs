//! One full world step on the default layout: sense (messages, oracle, correct sets, gains),
//! execute and update_objects. The policy follows the oracle four steps in five and wanders on
//! the fifth, so the robot chases, delivers, escapes and meets obstacles like a learning robot.
//! Then phase A2's avoid-trial set-ups.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use sim2d::{Sensing, World, WorldConfig};

fn policy(s: &Sensing, t: u64) -> u8 {
    let set = s.correct_set(s.appropriate);
    if t % 5 == 4 || set == 0 {
        (t.wrapping_mul(0x9E37_79B9) >> 7 & 7) as u8
    } else {
        set.trailing_zeros() as u8
    }
}

fn world_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("world_step");
    g.throughput(Throughput::Elements(1));
    for (name, obstacles) in [("default_layout", true), ("no_obstacles", false)] {
        let cfg = WorldConfig {
            obstacles_enabled: obstacles,
            ..Default::default()
        };
        let mut w = World::new(cfg, 1).unwrap();
        let mut t = 0u64;
        g.bench_function(name, |b| {
            b.iter(|| {
                let s = w.sense();
                let d = policy(black_box(&s), t);
                t += 1;
                let out = w.execute(d);
                black_box((out, w.update_objects()))
            })
        });
    }
    // The slow path alone: the robot pressed against O2, every test queries parry.
    let mut w = World::new(WorldConfig::default(), 1).unwrap();
    w.place(
        sim2d::Vector::new(23.5, 11.0),
        sim2d::Vector::new(23.5, 20.0),
    )
    .unwrap();
    g.bench_function("sense_near_obstacle", |b| b.iter(|| black_box(w.sense())));
    // Phase A2's one-step avoid trials (rejection sampling), alone and with the sensing that
    // follows each.
    let mut w = World::new(WorldConfig::default(), 1).unwrap();
    for blocked in [true, false] {
        let name = if blocked {
            "avoid_trial_blocked"
        } else {
            "avoid_trial_unblocked"
        };
        g.bench_function(name, |b| b.iter(|| black_box(w.setup_avoid_trial(blocked))));
    }
    let mut t = 0u64;
    g.bench_function("avoid_trial_and_sense", |b| {
        b.iter(|| {
            t += 1;
            w.setup_avoid_trial(t.is_multiple_of(2)).unwrap();
            black_box(w.sense())
        })
    });
    g.finish();
}

criterion_group!(benches, world_step);
criterion_main!(benches);
