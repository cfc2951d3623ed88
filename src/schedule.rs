//! The training schedule (DESIGN B19): the staged shaping protocol A1 A2 A3 B1 B2 C, or the
//! holistic ablation (all five LCSs learn at once), followed by the frozen test phase C.
//!
//! Each phase has a [`PhasePlan`] that says which LCSs run, which learn, how the world is set up
//! and who drives the robot. [`ScheduleState`] is the position in the schedule (phase index and
//! iterations done in the phase); it is plain data so that a run can be checkpointed.

use serde::{Deserialize, Serialize};

use crate::error::Error;
use crate::hierarchy::{LcsId, LcsSet};

/// A phase of the schedule.
#[derive(
    Clone,
    Copy,
    Debug,
    PartialEq,
    Eq,
    PartialOrd,
    Ord,
    Hash,
    Serialize,
    Deserialize,
    schemars::JsonSchema,
)]
pub enum Phase {
    /// L1 learns chase/approach; no obstacles, no danger.
    A1,
    /// L2 learns to avoid on one-step trials.
    A2,
    /// L3 learns to escape on alternating danger / calm episodes; no obstacles.
    A3,
    /// C1 learns; L1, L2 frozen; no danger, C2 bypassed.
    B1,
    /// C2 learns; all others frozen; full world.
    B2,
    /// Test ("fixing the system"): all five frozen, full world.
    C,
    /// Holistic ablation: all five learn at once in the full world. Serialised (summaries) by
    /// its one name, [`Phase::name`]'s "H", like every other phase.
    #[serde(rename = "H")]
    Holistic,
}

impl Phase {
    pub const ALL: [Phase; 7] = [
        Phase::A1,
        Phase::A2,
        Phase::A3,
        Phase::B1,
        Phase::B2,
        Phase::C,
        Phase::Holistic,
    ];

    /// Stable numeric code (curve column `phase`), the index in [`Phase::ALL`].
    pub const fn code(self) -> u8 {
        self as u8
    }

    pub const fn name(self) -> &'static str {
        match self {
            Phase::A1 => "A1",
            Phase::A2 => "A2",
            Phase::A3 => "A3",
            Phase::B1 => "B1",
            Phase::B2 => "B2",
            Phase::C => "C",
            Phase::Holistic => "H",
        }
    }

    pub fn from_code(code: u8) -> Option<Phase> {
        Phase::ALL.get(code as usize).copied()
    }

    /// The phase's plan (DESIGN B19). `length` is the number of iterations of the phase.
    pub const fn plan(self, length: u64) -> PhasePlan {
        use LcsId::*;
        let (running, learning, drive) = match self {
            Phase::A1 => (LcsSet::of(&[L1]), LcsSet::of(&[L1]), Drive::Chase),
            Phase::A2 => (LcsSet::of(&[L2]), LcsSet::of(&[L2]), Drive::AvoidTrials),
            Phase::A3 => (LcsSet::of(&[L3]), LcsSet::of(&[L3]), Drive::EscapeEpisodes),
            Phase::B1 => (
                LcsSet::of(&[L1, L2, C1]),
                LcsSet::of(&[C1]),
                Drive::Coordinated { c2: false },
            ),
            Phase::B2 => (
                LcsSet::ALL,
                LcsSet::of(&[C2]),
                Drive::Coordinated { c2: true },
            ),
            Phase::C => (LcsSet::ALL, LcsSet::EMPTY, Drive::Coordinated { c2: true }),
            Phase::Holistic => (LcsSet::ALL, LcsSet::ALL, Drive::Coordinated { c2: true }),
        };
        let (obstacles, danger) = match self {
            Phase::A1 => (false, false),
            // One-step trials place robot and target themselves; danger is never on.
            Phase::A2 => (true, false),
            // Danger is switched by the episodes, not at random.
            Phase::A3 => (false, false),
            Phase::B1 => (true, false),
            Phase::B2 | Phase::C | Phase::Holistic => (true, true),
        };
        PhasePlan {
            phase: self,
            length,
            running,
            learning,
            drive,
            obstacles,
            random_danger: danger,
        }
    }
}

impl std::fmt::Display for Phase {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Who moves the robot in a phase, and how the world is driven.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Drive {
    /// L1 alone drives the robot through chase / catch / approach / deliver cycles.
    Chase,
    /// One-step avoid trials: each iteration the world sets up a fresh blocked (probability
    /// `a2_p_blocked`) or unblocked situation; L2 answers; nothing moves.
    AvoidTrials,
    /// Alternating episodes of `a3_episode` danger iterations (L3 drives, the predator pursues)
    /// and `a3_calm` calm ones (nothing moves; L3 is judged on its flag only).
    EscapeEpisodes,
    /// The coordinators route the move (suppression, DESIGN B0); `c2 = false` bypasses C2
    /// (routing as if oC2 = 0).
    Coordinated { c2: bool },
}

/// Everything a phase fixes about the iteration (DESIGN B19).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct PhasePlan {
    pub phase: Phase,
    pub length: u64,
    /// LCSs that perform a major cycle each iteration.
    pub running: LcsSet,
    /// Running LCSs that learn (the others are frozen, DESIGN B9).
    pub learning: LcsSet,
    pub drive: Drive,
    /// Obstacles present in the world.
    pub obstacles: bool,
    /// Danger starts at random with the world's `p_danger` (else `p_danger = 0`).
    pub random_danger: bool,
}

impl PhasePlan {
    /// Put `world` into this phase's world (DESIGN B19): obstacles and random danger as the
    /// plan says, within what `config` enables, then a fresh reset. `config` is the world's
    /// validated config, so its `p_danger` is a probability.
    pub fn prepare_world(&self, world: &mut sim2d::World, config: &sim2d::WorldConfig) {
        world.set_obstacles_enabled(self.obstacles && config.obstacles_enabled);
        let p_danger = if self.random_danger {
            config.p_danger
        } else {
            0.0
        };
        world
            .set_p_danger(p_danger)
            .expect("p_danger was validated");
        world.reset();
    }
}

/// Staged shaping or the holistic ablation.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum ScheduleKind {
    #[default]
    Staged,
    Holistic,
}

/// Named phase-length presets.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum Profile {
    /// 5,000 iterations per phase (DESIGN B19, calibrated).
    #[default]
    Standard,
    /// 1,500 iterations per phase, the length of the thesis's App. B figures.
    Thesis,
}

impl Profile {
    pub const fn phase_length(self) -> u64 {
        match self {
            Profile::Standard => 5_000,
            Profile::Thesis => 1_500,
        }
    }
}

/// How often a generated training world is drawn.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum WorldsPer {
    /// One layout for every training phase of the run.
    Run,
    /// A new layout for every training phase.
    #[default]
    Phase,
    /// A new layout for every episode of `episode_length` iterations of a training phase
    /// (docs/DECISIONS.md W9).
    Episode,
}

/// The layouts the training phases run in (docs/DECISIONS.md W5). The test phase C always runs
/// in `world.layout`, the world the config names; `dlcs test` adds held-out ones.
// `Fixed {}`, not `Fixed`: a struct variant, so that `deny_unknown_fields` refuses a key beside
// it (docs/DECISIONS.md R2).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum TrainingWorlds {
    /// `world.layout` in every phase (the thesis's).
    Fixed {},
    /// Layouts drawn by `sim2d::generate` from the run's seed (stream 7), for the run's robot
    /// and object bodies; each solvable, and with blocked and unblocked avoid trials where a
    /// phase needs them.
    Generated {
        #[serde(default)]
        per: WorldsPer,
        /// The generator's ranges (any subset; the rest its defaults).
        #[serde(default)]
        generator: sim2d::GeneratorConfig,
        /// Iterations per episode with `per = "episode"` (default 500,
        /// `DEFAULT_EPISODE_LENGTH`); refused with `run` or `phase`.
        #[serde(default)]
        episode_length: Option<u64>,
    },
}

/// Iterations of a training world's episode with `per = "episode"` when the config does not
/// say (docs/DECISIONS.md W9: 10 worlds in a phase of 5,000 iterations).
pub const DEFAULT_EPISODE_LENGTH: u64 = 500;

impl Default for TrainingWorlds {
    fn default() -> Self {
        TrainingWorlds::Fixed {}
    }
}

/// The seed stream of the generated training worlds (beside the LCSs' 0-4, the world's 5 and
/// the schedule's 6).
pub const TRAINING_WORLDS_STREAM: u64 = 7;

impl TrainingWorlds {
    /// Refuse what does not apply: an episode length without `per = "episode"`, or of 0.
    pub fn validate(&self) -> Result<(), Error> {
        let TrainingWorlds::Generated {
            per,
            episode_length: Some(n),
            ..
        } = self
        else {
            return Ok(());
        };
        if *per != WorldsPer::Episode {
            return Err(Error::config(
                "schedule.worlds.episode_length",
                format!(
                    "{n}: applies only to per = \"episode\" (per = \"{}\" draws a layout per {})",
                    per.name(),
                    per.name()
                ),
            ));
        }
        crate::limits::bounded_count(
            "schedule.worlds.episode_length",
            *n,
            1,
            crate::limits::MAX_ITERATIONS,
            " iterations",
        )
    }

    /// The episode length when a training phase changes worlds every episode.
    #[inline]
    pub fn episode_length(&self) -> Option<u64> {
        match self {
            TrainingWorlds::Generated {
                per: WorldsPer::Episode,
                episode_length,
                ..
            } => Some(episode_length.unwrap_or(DEFAULT_EPISODE_LENGTH)),
            _ => None,
        }
    }

    /// The generator's config for the run's bodies, validated (errors name the field).
    fn generator_for(&self, world: &sim2d::WorldConfig) -> Result<sim2d::GeneratorConfig, Error> {
        let TrainingWorlds::Generated { generator, .. } = self else {
            unreachable!("only generated worlds are drawn")
        };
        let generator = sim2d::GeneratorConfig {
            robot_radius: world.robot_radius,
            object_radius: world.object_radius,
            ..generator.clone()
        };
        generator
            .validate()
            .map_err(|e| Error::config("schedule.worlds.generator", e.to_string()))?;
        Ok(generator)
    }

    /// The first of the layouts of sub-seeds `derive_seed(key, attempt)`, attempt = 0, 1, ...
    /// that can set up avoid trials when `needs_avoid_trials`.
    fn draw(
        generator: &sim2d::GeneratorConfig,
        world: &sim2d::WorldConfig,
        needs_avoid_trials: bool,
        sub_seed: impl Fn(u64) -> u64,
    ) -> Result<sim2d::Layout, Error> {
        for attempt in 0..100u64 {
            let layout = sim2d::generate(generator, sub_seed(attempt))
                .map_err(|e| Error::config("schedule.worlds.generator", e.to_string()))?;
            if !needs_avoid_trials || avoid_trials_fit(world, &layout) {
                return Ok(layout);
            }
        }
        Err(Error::config(
            "schedule.worlds.generator",
            "100 generated layouts in a row had no blocked or no unblocked avoid-trial \
             spot: widen the generator's ranges",
        ))
    }

    /// The layout of each training phase of `plans` (none for `Fixed`, for `per = "episode"`
    /// or for phase C), drawn from `seed`; a draw whose avoid trials cannot be set up is
    /// redrawn from the next sub-seed.
    pub fn layouts(
        &self,
        plans: &[PhasePlan],
        world: &sim2d::WorldConfig,
        seed: u64,
    ) -> Result<Vec<(Phase, sim2d::Layout)>, Error> {
        let TrainingWorlds::Generated { per, .. } = self else {
            return Ok(Vec::new());
        };
        if *per == WorldsPer::Episode {
            return Ok(Vec::new());
        }
        let generator = self.generator_for(world)?;
        let base = lcs_core::rng::derive_seed(seed, TRAINING_WORLDS_STREAM);
        let needs_avoid_trials = plans.iter().any(|p| p.drive == Drive::AvoidTrials);
        let draw = |stream: u64| {
            Self::draw(&generator, world, needs_avoid_trials, |attempt| {
                lcs_core::rng::derive_seed(base, stream * 1_000 + attempt)
            })
        };
        let mut out = Vec::new();
        let mut run_layout = None;
        for plan in plans.iter().filter(|p| p.phase != Phase::C) {
            let layout = match per {
                WorldsPer::Run => run_layout.get_or_insert(draw(0)?).clone(),
                WorldsPer::Phase => draw(1 + u64::from(plan.phase.code()))?,
                WorldsPer::Episode => unreachable!("episodes draw their layouts as they begin"),
            };
            out.push((plan.phase, layout));
        }
        Ok(out)
    }

    /// The layout of episode `episode` (0, 1, ...) of the training phase `plan` with `per =
    /// "episode"`, from `seed` alone: `derive_seed(derive_seed(derive_seed(derive_seed(seed, 7),
    /// 100 + the phase's code), episode), attempt)`, the first whose avoid trials can be set up
    /// when the phase runs them. Nothing but the schedule's position is needed to redraw it.
    pub fn episode_layout(
        &self,
        plan: &PhasePlan,
        world: &sim2d::WorldConfig,
        seed: u64,
        episode: u64,
    ) -> Result<sim2d::Layout, Error> {
        use lcs_core::rng::derive_seed;
        let generator = self.generator_for(world)?;
        let key = derive_seed(
            derive_seed(
                derive_seed(seed, TRAINING_WORLDS_STREAM),
                100 + u64::from(plan.phase.code()),
            ),
            episode,
        );
        Self::draw(
            &generator,
            world,
            plan.drive == Drive::AvoidTrials,
            |attempt| derive_seed(key, attempt),
        )
    }
}

impl WorldsPer {
    pub const fn name(self) -> &'static str {
        match self {
            WorldsPer::Run => "run",
            WorldsPer::Phase => "phase",
            WorldsPer::Episode => "episode",
        }
    }
}

/// Can phase A2 set up blocked and unblocked avoid trials in `layout`?
fn avoid_trials_fit(world: &sim2d::WorldConfig, layout: &sim2d::Layout) -> bool {
    let config = sim2d::WorldConfig {
        layout: layout.clone(),
        ..world.clone()
    };
    let Ok(mut probe) = sim2d::World::new(config, 0) else {
        return false;
    };
    probe.set_obstacles_enabled(world.obstacles_enabled);
    [true, false]
        .into_iter()
        .all(|blocked| probe.setup_avoid_trial(blocked).is_ok())
}

/// Schedule configuration (`schedule` in the experiment config).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct ScheduleConfig {
    pub kind: ScheduleKind,
    pub profile: Profile,
    /// Iterations per phase; overrides the profile when set.
    pub phase_length: Option<u64>,
    /// Holistic phase length in phase lengths (DESIGN B19: 5, the length of A1..B2).
    pub holistic_phases: u64,
    /// Probability that an A2 trial is a blocked situation (DESIGN B19: 0.5).
    pub a2_p_blocked: f64,
    /// Length of the A3 danger episodes (DESIGN B19: 25).
    pub a3_episode: u64,
    /// Length of the A3 calm episodes between them (docs/DECISIONS.md D3: 5; DESIGN B19's 25,
    /// half of the phase, lets the always-rewarded calm rules take L3 over). A config or
    /// checkpoint that does not give it gets DESIGN B19's 25.
    #[serde(default = "ScheduleConfig::spec_a3_calm")]
    pub a3_calm: u64,
    /// A1's chase runs with the obstacles on (DESIGN B19: off). L1's message with
    /// `task.l1_mask` holds the infeasible moves, which an A1 without obstacles never sets.
    pub a1_obstacles: bool,
    /// A3's escape episodes run with the obstacles on (DESIGN B19: off). With the `feasible`
    /// sensors L3's message holds the infeasible moves, so an A3 without obstacles leaves the
    /// messages of phase C's danger near walls unseen (docs/DECISIONS.md S12).
    pub a3_obstacles: bool,
    /// The low levels running in B1 (L1, L2) and B2 (L1, L2, L3) keep learning there (DESIGN
    /// B19: frozen, so that the coordinator learns on fixed low levels).
    pub b_low_learning: bool,
    /// All five LCSs keep learning in the test phase C (DESIGN (e) open decision 6; default
    /// off, "fixing the system").
    pub test_learning: bool,
    /// Run only these phases of the schedule, in its order (empty = all): e.g. `["A2"]` trains
    /// L2 alone, as benches and micro-studies do.
    pub only: Vec<Phase>,
    /// The layouts the training phases run in: `fixed` (`world.layout`) or `generated`
    /// (docs/DECISIONS.md W5).
    pub worlds: TrainingWorlds,
}

impl Default for ScheduleConfig {
    fn default() -> Self {
        ScheduleConfig {
            kind: ScheduleKind::Staged,
            profile: Profile::Standard,
            phase_length: None,
            holistic_phases: 5,
            a2_p_blocked: 0.5,
            a3_episode: 25,
            a3_calm: 5,
            a1_obstacles: false,
            a3_obstacles: false,
            b_low_learning: false,
            test_learning: false,
            only: Vec::new(),
            worlds: TrainingWorlds::Fixed {},
        }
    }
}

impl ScheduleConfig {
    /// DESIGN B19's calm-episode length (as long as the danger episodes).
    pub const fn spec_a3_calm() -> u64 {
        25
    }

    /// Effective iterations per phase.
    pub fn phase_length(&self) -> u64 {
        self.phase_length
            .unwrap_or_else(|| self.profile.phase_length())
    }

    /// The phases in order, with their plans.
    pub fn plans(&self) -> Vec<PhasePlan> {
        let n = self.phase_length();
        let mut plans = match self.kind {
            // Every phase but the holistic ablation, in order.
            ScheduleKind::Staged => Phase::ALL[..6].iter().map(|p| p.plan(n)).collect(),
            ScheduleKind::Holistic => vec![
                Phase::Holistic.plan(n * self.holistic_phases),
                Phase::C.plan(n),
            ],
        };
        for p in plans.iter_mut() {
            match p.phase {
                Phase::A1 => p.obstacles |= self.a1_obstacles,
                Phase::A3 => p.obstacles |= self.a3_obstacles,
                Phase::B1 | Phase::B2 if self.b_low_learning => {
                    let low = LcsSet::of(&[LcsId::L1, LcsId::L2, LcsId::L3]);
                    p.learning = p.learning.union(p.running.intersection(low));
                }
                _ => {}
            }
        }
        if self.test_learning {
            for p in plans.iter_mut().filter(|p| p.phase == Phase::C) {
                p.learning = LcsSet::ALL;
            }
        }
        if !self.only.is_empty() {
            plans.retain(|p| self.only.contains(&p.phase));
        }
        plans
    }

    /// Total iterations of the whole schedule.
    pub fn total_iterations(&self) -> u64 {
        self.plans().iter().map(|p| p.length).sum()
    }

    pub fn validate(&self) -> Result<(), Error> {
        let at_least_one = |field: &str, value: u64, unit: &str| {
            if value == 0 {
                Err(Error::config(
                    field,
                    format!("0: expected at least 1{unit}"),
                ))
            } else {
                Ok(())
            }
        };
        at_least_one(
            "schedule.phase_length",
            self.phase_length.unwrap_or(1),
            " iteration",
        )?;
        at_least_one("schedule.holistic_phases", self.holistic_phases, "")?;
        at_least_one("schedule.a3_episode", self.a3_episode, " iteration")?;
        at_least_one("schedule.a3_calm", self.a3_calm, " iteration")?;
        // Bounded before any plan is built: the total must not wrap (2^63 x 6 phases).
        use crate::limits::{MAX_HOLISTIC_PHASES, MAX_ITERATIONS, bounded_count};
        let n = self.phase_length();
        bounded_count("schedule.phase_length", n, 1, MAX_ITERATIONS, " iterations")?;
        bounded_count(
            "schedule.holistic_phases",
            self.holistic_phases,
            1,
            MAX_HOLISTIC_PHASES,
            " phase lengths",
        )?;
        bounded_count(
            "schedule.a3_episode",
            self.a3_episode,
            1,
            MAX_ITERATIONS,
            " iterations",
        )?;
        bounded_count(
            "schedule.a3_calm",
            self.a3_calm,
            1,
            MAX_ITERATIONS,
            " iterations",
        )?;
        let phases = match self.kind {
            ScheduleKind::Staged => 6,
            ScheduleKind::Holistic => self.holistic_phases + 1,
        };
        let total = n.saturating_mul(phases);
        if total > MAX_ITERATIONS {
            return Err(Error::config(
                "schedule.phase_length",
                format!(
                    "{n}: {phases} phases of it are {total} iterations, more than the \
                     {MAX_ITERATIONS} a run may have (docs/DECISIONS.md F3)"
                ),
            ));
        }
        if !(0.0..=1.0).contains(&self.a2_p_blocked) {
            return Err(Error::config(
                "schedule.a2_p_blocked",
                format!("{}: expected a probability in [0, 1]", self.a2_p_blocked),
            ));
        }
        self.worlds.validate()?;
        if !self.only.is_empty() && self.plans().is_empty() {
            let names: Vec<_> = self.only.iter().map(|p| p.name()).collect();
            return Err(Error::config(
                "schedule.only",
                format!("{names:?}: expected phases of the {:?} schedule", self.kind),
            ));
        }
        Ok(())
    }
}

/// Position in the schedule: the current phase and the iterations done in it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ScheduleState {
    plans: Vec<PhasePlan>,
    index: usize,
    /// Iterations completed in the current phase.
    t: u64,
}

impl ScheduleState {
    /// A schedule of the one phase `plan` (a frozen test).
    pub fn single(plan: PhasePlan) -> ScheduleState {
        ScheduleState {
            plans: vec![plan],
            index: 0,
            t: 0,
        }
    }

    pub fn new(config: &ScheduleConfig) -> ScheduleState {
        ScheduleState {
            plans: config.plans(),
            index: 0,
            t: 0,
        }
    }

    pub fn plans(&self) -> &[PhasePlan] {
        &self.plans
    }

    /// The current phase's plan, `None` once the schedule is finished.
    pub fn current(&self) -> Option<&PhasePlan> {
        self.plans.get(self.index)
    }

    pub fn finished(&self) -> bool {
        self.index >= self.plans.len()
    }

    /// Iterations completed in the current phase.
    pub fn t(&self) -> u64 {
        self.t
    }

    /// Index of the current phase in [`Self::plans`].
    pub fn index(&self) -> usize {
        self.index
    }

    /// Iterations left in the current phase (0 when finished).
    pub fn remaining_in_phase(&self) -> u64 {
        self.current().map_or(0, |p| p.length - self.t)
    }

    /// Count `n` completed iterations of the current phase (`n <= remaining_in_phase()`).
    /// Returns true when that completes the phase, which moves the state to the next one.
    pub fn advance(&mut self, n: u64) -> bool {
        debug_assert!(n <= self.remaining_in_phase());
        self.t += n;
        if self.current().is_some_and(|p| self.t >= p.length) {
            self.index += 1;
            self.t = 0;
            true
        } else {
            false
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn staged_schedule_is_b19() {
        let cfg = ScheduleConfig::default();
        let plans = cfg.plans();
        let phases: Vec<_> = plans.iter().map(|p| p.phase).collect();
        assert_eq!(
            phases,
            vec![
                Phase::A1,
                Phase::A2,
                Phase::A3,
                Phase::B1,
                Phase::B2,
                Phase::C
            ]
        );
        assert!(plans.iter().all(|p| p.length == 5_000));
        let a1 = &plans[0];
        assert!(!a1.obstacles && !a1.random_danger);
        assert_eq!(a1.learning, LcsSet::of(&[LcsId::L1]));
        let b1 = &plans[3];
        assert_eq!(b1.learning, LcsSet::of(&[LcsId::C1]));
        assert!(b1.running.contains(LcsId::L2) && !b1.running.contains(LcsId::C2));
        assert_eq!(b1.drive, Drive::Coordinated { c2: false });
        assert!(!b1.random_danger);
        let b2 = &plans[4];
        assert_eq!(b2.learning, LcsSet::of(&[LcsId::C2]));
        assert!(b2.random_danger && b2.obstacles);
        let c = &plans[5];
        assert!(c.learning.is_empty() && c.running == LcsSet::ALL);
    }

    #[test]
    fn thesis_profile_and_explicit_length() {
        let cfg = ScheduleConfig {
            profile: Profile::Thesis,
            ..Default::default()
        };
        assert_eq!(cfg.phase_length(), 1_500);
        let cfg = ScheduleConfig {
            profile: Profile::Thesis,
            phase_length: Some(77),
            ..Default::default()
        };
        assert_eq!(cfg.total_iterations(), 6 * 77);
    }

    #[test]
    fn holistic_learns_everything_then_tests() {
        let cfg = ScheduleConfig {
            kind: ScheduleKind::Holistic,
            phase_length: Some(100),
            ..Default::default()
        };
        let plans = cfg.plans();
        assert_eq!(plans.len(), 2);
        assert_eq!(plans[0].phase, Phase::Holistic);
        assert_eq!(plans[0].length, 500);
        assert_eq!(plans[0].learning, LcsSet::ALL);
        assert_eq!(plans[1].phase, Phase::C);
        assert!(plans[1].learning.is_empty());
        let cfg = ScheduleConfig {
            test_learning: true,
            ..cfg
        };
        assert_eq!(cfg.plans()[1].learning, LcsSet::ALL);
    }

    #[test]
    fn state_walks_through_phases() {
        let cfg = ScheduleConfig {
            phase_length: Some(10),
            ..Default::default()
        };
        let mut s = ScheduleState::new(&cfg);
        assert_eq!(s.current().unwrap().phase, Phase::A1);
        assert!(!s.advance(4));
        assert_eq!(s.remaining_in_phase(), 6);
        assert!(s.advance(6));
        assert_eq!(s.current().unwrap().phase, Phase::A2);
        assert_eq!(s.t(), 0);
        for _ in 0..5 {
            assert!(s.advance(10));
        }
        assert!(s.finished());
        assert_eq!(s.remaining_in_phase(), 0);
    }

    #[test]
    fn validate_names_the_field() {
        let cfg = ScheduleConfig {
            a2_p_blocked: 1.5,
            ..Default::default()
        };
        let msg = cfg.validate().unwrap_err().to_string();
        assert!(msg.contains("schedule.a2_p_blocked"), "{msg}");
        let cfg = ScheduleConfig {
            phase_length: Some(0),
            ..Default::default()
        };
        assert!(
            cfg.validate()
                .unwrap_err()
                .to_string()
                .contains("schedule.phase_length")
        );
    }

    #[test]
    fn a3_calm_defaults_to_5_and_to_spec_when_absent() {
        assert_eq!(ScheduleConfig::default().a3_calm, 5);
        // A config (or checkpoint) written before the field existed keeps DESIGN B19's 25.
        let old: ScheduleConfig = serde_json::from_str(r#"{"a3_episode": 25}"#).unwrap();
        assert_eq!(old.a3_calm, 25);
        let cfg = ScheduleConfig {
            a3_calm: 0,
            ..Default::default()
        };
        let msg = cfg.validate().unwrap_err().to_string();
        assert!(msg.contains("schedule.a3_calm"), "{msg}");
    }

    #[test]
    fn obstacle_and_learning_options_change_only_their_phases() {
        let base = ScheduleConfig::default().plans();
        assert!(!base[0].obstacles && !base[2].obstacles);
        let cfg = ScheduleConfig {
            a1_obstacles: true,
            a3_obstacles: true,
            b_low_learning: true,
            ..Default::default()
        };
        let plans = cfg.plans();
        assert!(plans[0].obstacles && plans[2].obstacles);
        assert_eq!(plans[1], base[1]);
        use LcsId::*;
        assert_eq!(plans[3].learning, LcsSet::of(&[L1, L2, C1]));
        assert_eq!(plans[4].learning, LcsSet::of(&[L1, L2, L3, C2]));
        assert!(plans[5].learning.is_empty());
        // Absent from a config (or an older checkpoint): off.
        let old: ScheduleConfig = serde_json::from_str(r#"{"a3_episode": 25}"#).unwrap();
        assert!(!old.a1_obstacles && !old.a3_obstacles && !old.b_low_learning);
    }

    #[test]
    fn phase_codes_round_trip() {
        for p in Phase::ALL {
            assert_eq!(Phase::from_code(p.code()), Some(p));
        }
    }
}
