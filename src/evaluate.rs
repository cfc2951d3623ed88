//! Frozen tests of a trained run on other worlds (docs/DECISIONS.md W4): the run's phase C
//! replayed, learners frozen, in its own world, in a given layout or in a generated one, with
//! the measures a livelock cannot fool beside global: the loop share ([`crate::progress`]) and
//! the deliveries relative to the planner oracle's in the same world (the all-oracle controller
//! under the geodesic judge, started from the same state, so it meets the same object draws
//! until the two robots part ways).

use serde::{Deserialize, Serialize};
use sim2d::{GeneratorConfig, Layout};

use crate::error::Error;
use crate::experiment::Experiment;
use crate::hierarchy::LcsId;
use crate::metrics::Metric;
use crate::progress::run_metering_phase_c;
use crate::schedule::Phase;
use crate::slots::TestKind;
use crate::task::Judge;

/// Where a frozen test runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum TestWorld {
    /// The world of the run's own phase C, `world.layout` (its phase C, bit for bit).
    Own,
    /// A given layout (`name` labels the rows: a file's stem).
    Layout { name: String, layout: Layout },
    /// The layout [`sim2d::generate`] draws for `seed` (the generator's bodies set to the
    /// run's robot and object).
    Generated { seed: u64 },
}

impl TestWorld {
    /// The label of this world in tables: `own`, the layout's name, `generated-<seed>`.
    pub fn name(&self) -> String {
        match self {
            TestWorld::Own => "own".to_owned(),
            TestWorld::Layout { name, .. } => name.clone(),
            TestWorld::Generated { seed } => format!("generated-{seed}"),
        }
    }

    /// A world named on a command line or from Python: `own`, `generated:<seed>`, or the
    /// path of a layout TOML file (its stem names the rows).
    pub fn from_spec(spec: &str) -> Result<TestWorld, Error> {
        if spec == "own" {
            return Ok(TestWorld::Own);
        }
        if let Some(seed) = spec.strip_prefix("generated:") {
            return seed
                .parse()
                .map(|seed| TestWorld::Generated { seed })
                .map_err(|_| {
                    Error::config(
                        "worlds",
                        format!("'{spec}': expected generated:<seed>, a seed 0..=2^64-1"),
                    )
                });
        }
        let path = std::path::Path::new(spec);
        let layout = Layout::from_toml_file(path).map_err(|e| {
            Error::config(
                "worlds",
                format!("'{spec}': expected 'own', 'generated:<seed>' or a layout TOML file: {e}"),
            )
        })?;
        let name = path
            .file_stem()
            .map_or_else(|| spec.to_owned(), |s| s.to_string_lossy().into_owned());
        Ok(TestWorld::Layout { name, layout })
    }

    /// The layout to test in (`None`: the run's own).
    pub fn layout(
        &self,
        run: &Experiment,
        generator: &GeneratorConfig,
    ) -> Result<Option<Layout>, Error> {
        match self {
            TestWorld::Own => Ok(None),
            TestWorld::Layout { layout, .. } => Ok(Some(layout.clone())),
            TestWorld::Generated { seed } => {
                let world = &run.config().world;
                let generator = GeneratorConfig {
                    robot_radius: world.robot_radius,
                    object_radius: world.object_radius,
                    ..generator.clone()
                };
                sim2d::generate(&generator, *seed)
                    .map(Some)
                    .map_err(|e| Error::config("generator", e.to_string()))
            }
        }
    }
}

/// One frozen test: what the trained system did, and what the planner oracle did in the same
/// world.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TestOutcome {
    pub world: String,
    pub iterations: u64,
    /// Phase-C global performance under the run's own judge.
    pub global: f64,
    /// Deliveries and captures per 1,000 iterations.
    pub deliveries: f64,
    pub captures: f64,
    /// Collisions per iteration; share of iterations repeating the last one's state.
    pub collisions: f64,
    pub stuck: f64,
    /// Share of the judged iterations spent in a loop without progress ([`crate::progress`]).
    pub loop_share: f64,
    /// The planner oracle's deliveries per 1,000 iterations in the same world (NaN if not run).
    pub oracle_deliveries: f64,
    /// `deliveries / oracle_deliveries` (NaN without an oracle delivery).
    pub relative_deliveries: f64,
}

/// Test `run` frozen in `world` for `iterations` (`None`: phase C's length); with `oracle`,
/// also run the planner oracle there.
pub fn frozen_test(
    run: &Experiment,
    world: &TestWorld,
    generator: &GeneratorConfig,
    iterations: Option<u64>,
    oracle: bool,
) -> Result<TestOutcome, Error> {
    let layout = world.layout(run, generator)?;
    let mut test = run.test_phase(layout.as_ref(), iterations)?;
    let mut planner = oracle.then(|| test.clone());
    let meter = run_metering_phase_c(&mut test);
    let summary = test.summary();
    let c = summary.phase(Phase::C).expect("the test phase ran");
    let n = c.iterations as f64;
    let per_1000 = |k: u64| 1000.0 * k as f64 / n;
    let oracle_deliveries = match planner.as_mut() {
        Some(p) => {
            p.set_judge(Judge::Geodesic);
            for id in LcsId::ALL {
                p.set_test_kind(id, TestKind::Oracle);
            }
            p.run_to_end();
            let s = p.summary();
            per_1000(s.phase(Phase::C).expect("ran").events.deliveries)
        }
        None => f64::NAN,
    };
    let deliveries = per_1000(c.events.deliveries);
    Ok(TestOutcome {
        world: world.name(),
        iterations: c.iterations,
        global: summary.get(Phase::C, Metric::Global).unwrap_or(f64::NAN),
        deliveries,
        captures: per_1000(c.events.captures),
        collisions: c.events.collisions as f64 / n,
        stuck: c.events.stuck as f64 / n,
        loop_share: meter.share(),
        oracle_deliveries,
        relative_deliveries: if oracle_deliveries > 0.0 {
            deliveries / oracle_deliveries
        } else {
            f64::NAN
        },
    })
}
