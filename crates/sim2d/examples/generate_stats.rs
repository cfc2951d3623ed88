//! Figures of the layout generator (docs/DECISIONS.md W1, W8): for seeds 0..N (default 1,000),
//! the draws per solvable layout, the obstacle mix, the CPU time per layout (this thread's time
//! on the CPU from /proc/self/schedstat where it exists, so a loaded machine does not inflate
//! it; else wall time), and the distribution over seeds of each seed's generation time (wall,
//! the least of 3 repeats, so that a preemption does not count as generation).
//!
//! `cargo run --release -p sim2d --example generate_stats [N]`

use std::time::Instant;

use sim2d::{GeneratorConfig, generate_counting};

fn cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

fn main() {
    let n: u64 = std::env::args()
        .nth(1)
        .map_or(1_000, |a| a.parse().expect("N: a number of seeds"));
    let cfg = GeneratorConfig::default();
    let (c0, t0) = (cpu_ns(), Instant::now());
    let (mut draws, mut max_draws, mut kinds) = (0u64, 0u32, [0usize; 3]);
    for seed in 0..n {
        let (layout, k) = generate_counting(&cfg, seed).expect("a solvable layout");
        draws += u64::from(k);
        max_draws = max_draws.max(k);
        for o in &layout.obstacles {
            kinds[match o.kind() {
                "rect" => 0,
                "disc" => 1,
                _ => 2,
            }] += 1;
        }
    }
    let wall = t0.elapsed().as_secs_f64();
    let cpu = c0.zip(cpu_ns()).map(|(a, b)| (b - a) as f64 * 1e-9);
    let mut times: Vec<f64> = (0..n)
        .map(|seed| {
            (0..3)
                .map(|_| {
                    let t = Instant::now();
                    std::hint::black_box(generate_counting(&cfg, seed).expect("solvable"));
                    t.elapsed().as_secs_f64()
                })
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    times.sort_by(f64::total_cmp);
    let at = |q: f64| 1e3 * times[((q * n as f64).ceil() as usize).clamp(1, times.len()) - 1];
    println!("{n} seeds: all solvable");
    println!(
        "draws per layout: mean {:.2}, max {max_draws}",
        draws as f64 / n as f64
    );
    println!(
        "obstacles per layout: rect {:.2}, disc {:.2}, polygon {:.2}",
        kinds[0] as f64 / n as f64,
        kinds[1] as f64 / n as f64,
        kinds[2] as f64 / n as f64
    );
    if let Some(cpu) = cpu {
        println!("CPU time per layout: {:.3} ms", cpu * 1e3 / n as f64);
    }
    println!("wall time per layout: {:.3} ms", wall * 1e3 / n as f64);
    println!(
        "per seed (least of 3): mean {:.3} ms, median {:.3} ms, p99 {:.3} ms, max {:.3} ms",
        1e3 * times.iter().sum::<f64>() / n as f64,
        at(0.5),
        at(0.99),
        at(1.0)
    );
}
