//! `dlcs-rs`: run one experiment from Rust alone (the robot, or a benchmark environment:
//! `environment.kind`) and print its results as JSON.
//!
//! ```text
//! cargo run --release --bin dlcs-rs -- [--config FILE.toml|FILE.json] [--seed N] [--iterations N]
//! ```
//! Prints `{"seed", "iterations", "summary", "curves": {column: [...]}}` (with `--timing` only
//! `{"iterations", "run_seconds"}`). The Python test suite uses it to check that a run gives the
//! same numbers from Rust as from Python; `benches/python_vs_rust.py` uses it for speed.

use std::process::ExitCode;

use dlcs::{ExperimentConfig, Run};

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(msg) => {
            eprintln!("dlcs-rs: {msg}");
            ExitCode::from(2)
        }
    }
}

fn run() -> Result<(), String> {
    let mut config = ExperimentConfig::default();
    let mut seed = 0u64;
    let mut iterations: Option<u64> = None;
    let mut timing_only = false;
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        let mut value = |name: &str| args.next().ok_or(format!("{name}: expected a value"));
        match arg.as_str() {
            "--config" => {
                let path = value("--config")?;
                config = ExperimentConfig::from_path(&path).map_err(|e| format!("{path}: {e}"))?;
            }
            "--seed" => {
                let v = value("--seed")?;
                seed = v
                    .parse()
                    .map_err(|_| format!("--seed {v}: expected an unsigned integer"))?;
            }
            "--iterations" => {
                let v = value("--iterations")?;
                iterations = Some(
                    v.parse()
                        .map_err(|_| format!("--iterations {v}: expected an unsigned integer"))?,
                );
            }
            "--timing" => timing_only = true,
            "-h" | "--help" => {
                println!(
                    "usage: dlcs-rs [--config FILE.toml|FILE.json] [--seed N] [--iterations N] [--timing]"
                );
                return Ok(());
            }
            other => return Err(format!("unknown argument '{other}' (see --help)")),
        }
    }
    let mut run = Run::new(config, seed).map_err(|e| e.to_string())?;
    let exp = run.runner_mut();
    let t0 = std::time::Instant::now();
    let ran = exp.run(iterations.unwrap_or(u64::MAX));
    let run_seconds = t0.elapsed().as_secs_f64();
    if timing_only {
        println!(
            "{}",
            serde_json::json!({ "iterations": ran, "run_seconds": run_seconds })
        );
        return Ok(());
    }
    let c = exp.curves();
    let out = serde_json::json!({
        "seed": seed,
        "iterations": ran,
        "summary": serde_json::from_str::<serde_json::Value>(&exp.summary_json()).map_err(|e| e.to_string())?,
        "curves": {
            "phase": c.phase, "t": c.t, "metric": c.metric,
            "cumulative": c.cumulative, "window": c.window,
        },
    });
    println!("{out}");
    Ok(())
}
