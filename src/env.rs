//! The robot's task as a step-by-step environment (Gymnasium's `reset` / `step` seam): an
//! agent outside the controller chooses each move, the world and the reinforcement programmes
//! are the project's own.
//!
//! Four tasks, each the world of one phase of the schedule (DESIGN B19) set up as that phase
//! sets it up, so that an env episode and the phase see the same situations:
//!
//! | task | phase | the agent plays | what a step is |
//! |---|---|---|---|
//! | `chase` | A1 (no obstacles, no danger) | L1 | one move of the chase / catch / approach / deliver cycle |
//! | `avoid` | A2 (obstacles, one-step trials) | L2 | one trial: judged, nothing moves, the next trial is set up |
//! | `escape` | A3 (no obstacles, danger episodes) | L3 | one danger iteration (episodes of `a3_episode` iterations; the calm iterations between them, where nothing moves, are skipped) |
//! | `robot` | C (the full world) | the whole controller | one move of the full task |
//!
//! The agent answers a move 0 N .. 7 NW. The behaviour flag a basic slot also answers is the
//! coordinators' plumbing, not part of the move: the env states the true one (the oracle's),
//! so a step is judged and rewarded on its move alone by the slot's reinforcement programme
//! ([`crate::task::judge`], constant or enhanced): L1 in `chase`, L2 in `avoid`, L3 in
//! `escape`, and in `robot` the slot of the appropriate behaviour β*(t) (DESIGN B3), whose
//! correct set is B7's. `correct_moves` is the set of moves that programme judges correct on
//! the pre-move state, so the reward is R+ exactly for the moves in it.
//!
//! Observations: the slot's message as the controller reads it, from the one encoder of the
//! task module (`config.task`: its sensor profile and `l1_mask`; [`TaskConfig::basic_message`]),
//! in `robot` L1's, L2's and L3's messages side by side (docs/DECISIONS.md R4); or the raw
//! percepts ([`PERCEPT_NAMES`]).
//!
//! Seeds: `reset(Some(seed))` builds the world from `derive_seed(seed, WORLD_STREAM)` and the
//! trial draws from `derive_seed(seed, SCHEDULE_STREAM)`, the streams an `Experiment` of that
//! seed uses, so the env's first `chase` episode is phase A1's world. `reset(None)` goes on
//! with the streams as they are.

use lcs_core::rng::{Rng, derive_seed, seeded};
use rand::RngExt;
use serde::{Deserialize, Serialize};
use sim2d::geometry::bearing_deg;
use sim2d::trajectory::COLLISION;
use sim2d::{Behaviour, EscapeTarget, Sensing, Vector, World, WorldConfig};

use crate::config::{ExperimentConfig, RewardConfig, world_setup_error};
use crate::controller::{SCHEDULE_STREAM, WORLD_STREAM};
use crate::error::Error;
use crate::hierarchy::LcsId;
use crate::schedule::Phase;
use crate::task::judge::{correct_outputs, reward, truth};
use crate::task::{TaskConfig, basic_output};

/// Which part of the robot's task the env poses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EnvTask {
    Chase,
    Avoid,
    Escape,
    Robot,
}

impl EnvTask {
    pub const ALL: [EnvTask; 4] = [
        EnvTask::Chase,
        EnvTask::Avoid,
        EnvTask::Escape,
        EnvTask::Robot,
    ];

    pub const fn name(self) -> &'static str {
        match self {
            EnvTask::Chase => "chase",
            EnvTask::Avoid => "avoid",
            EnvTask::Escape => "escape",
            EnvTask::Robot => "robot",
        }
    }

    pub fn parse(name: &str) -> Option<EnvTask> {
        Self::ALL
            .into_iter()
            .find(|t| t.name().eq_ignore_ascii_case(name))
    }

    /// The phase whose world the task is.
    pub const fn phase(self) -> Phase {
        match self {
            EnvTask::Chase => Phase::A1,
            EnvTask::Avoid => Phase::A2,
            EnvTask::Escape => Phase::A3,
            EnvTask::Robot => Phase::C,
        }
    }
}

/// The env's own settings beside the experiment config it reads the world, the reward and
/// the schedule's episode lengths from.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct EnvConfig {
    pub task: EnvTask,
    /// Steps per episode (truncation); `None`: the config's phase length.
    pub max_steps: Option<u64>,
    /// `avoid`: probability that a trial is a blocked situation. A2 draws 0.5 (its unblocked
    /// trials test the flag only); the env's default 1 poses the trials A2's avoid measure
    /// counts, since on an unblocked trial every move is correct.
    pub p_blocked: f64,
}

impl EnvConfig {
    pub fn new(task: EnvTask) -> EnvConfig {
        EnvConfig {
            task,
            max_steps: None,
            p_blocked: 1.0,
        }
    }
}

/// Names of the raw percepts ([`RobotEnv::percepts`]), in order. Bearings are radians
/// clockwise from north in [0, 2π), distances world units; the threat is the predator (or,
/// with `escape_target = to_lair`, the lair's centre), all three 0 without danger;
/// `obstacle_direction` is the direction of the nearest wall or obstacle within sensor range
/// (-1: none); `infeasible_<d>` is 1 when the move d would collide.
pub const PERCEPT_NAMES: [&str; PERCEPTS] = [
    "target_sector",
    "target_bearing",
    "target_distance",
    "carrying",
    "blocked",
    "obstacle_direction",
    "danger",
    "threat_sector",
    "threat_bearing",
    "threat_distance",
    "infeasible_n",
    "infeasible_ne",
    "infeasible_e",
    "infeasible_se",
    "infeasible_s",
    "infeasible_sw",
    "infeasible_w",
    "infeasible_nw",
];
/// Number of raw percepts.
pub const PERCEPTS: usize = 18;

/// What one step did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnvStep {
    /// The reinforcement programme's reward for the move.
    pub reward: f64,
    /// The episode reached its step limit with this step.
    pub truncated: bool,
    /// The moves the programme judges correct on the pre-move state (bit d = move d).
    pub correct_moves: u8,
    /// The world's events ([`sim2d::Events::bits`]) and [`COLLISION`] for an infeasible move.
    pub events: u16,
}

/// One env: the world of its task's phase, the trial draws, the episode's step count and the
/// pre-move state the next move will be judged on.
#[derive(Clone, Debug)]
pub struct RobotEnv {
    env: EnvConfig,
    /// The config's task: the messages are its encoder's ([`RobotEnv::message`]).
    encoder: TaskConfig,
    world_config: WorldConfig,
    reward: RewardConfig,
    l1_flag_required: bool,
    episode: u64,
    max_steps: u64,
    world: World,
    trials: Rng,
    t: u64,
    s: Sensing,
    /// The distance fields of the path profile and the geodesic judge ([`crate::task::sense`]).
    paths: Option<crate::task::Paths>,
}

impl RobotEnv {
    /// An env of `env.task` over `config`'s world, reward and schedule, seeded `seed` and reset.
    pub fn new(config: &ExperimentConfig, env: EnvConfig, seed: u64) -> Result<RobotEnv, Error> {
        config.validate()?;
        if env.max_steps == Some(0) {
            return Err(Error::config(
                "env.max_steps",
                "0: expected at least 1 step",
            ));
        }
        if !(0.0..=1.0).contains(&env.p_blocked) {
            return Err(Error::config(
                "env.p_blocked",
                format!("{}: expected a probability in [0, 1]", env.p_blocked),
            ));
        }
        let world = World::new(config.world.clone(), derive_seed(seed, WORLD_STREAM))
            .map_err(world_setup_error)?;
        let s = world.sense();
        let mut me = RobotEnv {
            env,
            encoder: config.task,
            world_config: config.world.clone(),
            reward: config.reward,
            l1_flag_required: config.l1_flag_required,
            episode: config.schedule.a3_episode,
            max_steps: env
                .max_steps
                .unwrap_or_else(|| config.schedule.phase_length()),
            world,
            trials: seeded(derive_seed(seed, SCHEDULE_STREAM)),
            t: 0,
            s,
            paths: None,
        };
        if env.task == EnvTask::Avoid {
            // Fail now, not mid-episode, on a layout that cannot pose the trials.
            let mut probe = me.world.clone();
            probe.set_obstacles_enabled(config.world.obstacles_enabled);
            for blocked in [true, false] {
                probe
                    .setup_avoid_trial(blocked)
                    .map_err(world_setup_error)?;
            }
        }
        me.begin_episode();
        Ok(me)
    }

    /// Start an episode: with `Some(seed)` from fresh streams of that seed, else from the
    /// streams as they are. Set up as the task's phase begins (DESIGN B19).
    pub fn reset(&mut self, seed: Option<u64>) {
        if let Some(seed) = seed {
            self.world = World::new(self.world_config.clone(), derive_seed(seed, WORLD_STREAM))
                .expect("the world config was validated");
            self.trials = seeded(derive_seed(seed, SCHEDULE_STREAM));
        }
        self.begin_episode();
    }

    fn begin_episode(&mut self) {
        let plan = self.env.task.phase().plan(self.max_steps);
        plan.prepare_world(&mut self.world, &self.world_config);
        self.t = 0;
        self.prepare();
    }

    /// Set up the situation of the next step and sense it.
    fn prepare(&mut self) {
        match self.env.task {
            EnvTask::Avoid => {
                let blocked = self.trials.random_bool(self.env.p_blocked);
                // Probed at construction; should a rare draw still fail, the trial runs on the
                // current state, as in A2.
                let _ = self.world.setup_avoid_trial(blocked);
            }
            EnvTask::Escape => {
                let danger = self.world.state().danger();
                // A3's episodes: danger for `a3_episode` iterations, re-armed after a capture
                // or a hide ended it early; the calm iterations between episodes move nothing,
                // so ending one episode and starting the next is what they amount to.
                if danger && self.t > 0 && self.t.is_multiple_of(self.episode) {
                    self.world.set_danger(false);
                }
                if !self.world.state().danger() {
                    self.world.set_danger(true);
                }
            }
            EnvTask::Chase | EnvTask::Robot => {}
        }
        self.s = crate::task::sense(&self.world, &mut self.paths, &self.encoder);
    }

    /// The slot whose reinforcement programme judges a move on `s`.
    fn judge_slot(&self, s: &Sensing) -> LcsId {
        match self.env.task {
            EnvTask::Chase => LcsId::L1,
            EnvTask::Avoid => LcsId::L2,
            EnvTask::Escape => LcsId::L3,
            EnvTask::Robot => match s.appropriate {
                Behaviour::Chase | Behaviour::Approach => LcsId::L1,
                Behaviour::Avoid => LcsId::L2,
                Behaviour::Escape => LcsId::L3,
            },
        }
    }

    /// The moves judged correct on the current pre-move state (bit d = move d).
    pub fn correct_moves(&self) -> u8 {
        let slot = self.judge_slot(&self.s);
        // Outputs are flag << 3 | move: the byte of the true flag holds the moves.
        (correct_outputs(slot, &self.s, self.l1_flag_required) >> (8 * truth(slot, &self.s) as u16))
            as u8
    }

    /// Move `dir` (0 N .. 7 NW) in the current state: judge it, let the world go on, set up and
    /// sense the next state. Panics if `dir >= 8`.
    pub fn step(&mut self, dir: u8) -> EnvStep {
        assert!(dir < 8, "move {dir} out of range 0..8");
        let s = self.s;
        let slot = self.judge_slot(&s);
        let correct_moves = self.correct_moves();
        let output = basic_output(truth(slot, &s), dir);
        let reward = reward(&self.reward, self.l1_flag_required, slot, &s, output);
        let mut events = 0;
        if self.env.task != EnvTask::Avoid {
            let outcome = self.world.execute(dir);
            let ev = self.world.update_objects();
            events = ev.bits() | if outcome.feasible { 0 } else { COLLISION };
            if self.env.task == EnvTask::Escape && ev.captured() {
                self.world.place_robot_random();
            }
        }
        self.t += 1;
        let truncated = self.t >= self.max_steps;
        self.prepare();
        EnvStep {
            reward,
            truncated,
            correct_moves,
            events,
        }
    }

    /// The slots whose messages the observation is, in order.
    fn observed(&self) -> &'static [LcsId] {
        match self.env.task {
            EnvTask::Chase => &[LcsId::L1],
            EnvTask::Avoid => &[LcsId::L2],
            EnvTask::Escape => &[LcsId::L3],
            EnvTask::Robot => &[LcsId::L1, LcsId::L2, LcsId::L3],
        }
    }

    /// The observation bits of the current state: the observed slots' messages as the
    /// controller encodes them under the config's task, the first slot's leftmost (position 1
    /// = the integer's most significant of [`RobotEnv::message_len`] bits).
    pub fn message(&self) -> u64 {
        self.observed().iter().fold(0, |bits, &id| {
            bits << self.encoder.message_len(id) | self.encoder.basic_message(id, &self.s)
        })
    }

    /// Width of [`RobotEnv::message`] (at most 3 × 12 bits).
    pub fn message_len(&self) -> usize {
        self.observed()
            .iter()
            .map(|&id| self.encoder.message_len(id))
            .sum()
    }

    /// The raw percepts of the current state, in [`PERCEPT_NAMES`] order.
    pub fn percepts(&self) -> [f64; PERCEPTS] {
        let s = &self.s;
        let r = self.world.state().robot;
        let polar = |q: Vector| (bearing_deg(r, q).to_radians(), (q - r).length());
        let (tb, td) = polar(self.world.target());
        let (hb, hd) = if s.danger {
            polar(match self.world_config.escape_target {
                EscapeTarget::AwayFromPredator => self.world.state().object,
                EscapeTarget::ToLair => self.world.lair_centre(),
            })
        } else {
            (0.0, 0.0)
        };
        let flag = |b: bool| b as u8 as f64;
        let mut p = [0.0; PERCEPTS];
        p[..10].copy_from_slice(&[
            s.target_sector as f64,
            tb,
            td,
            flag(s.carrying),
            flag(s.blocked),
            s.nearest_obstacle.map_or(-1.0, f64::from),
            flag(s.danger),
            s.threat_sector as f64,
            hb,
            hd,
        ]);
        for d in 0..8 {
            p[10 + d] = flag(s.infeasible() >> d & 1 == 1);
        }
        p
    }

    /// Lower and upper bounds of every percept.
    pub fn percept_bounds(&self) -> ([f64; PERCEPTS], [f64; PERCEPTS]) {
        let [w, h] = self.world_config.layout.arena;
        let far = w.hypot(h);
        let tau = std::f64::consts::TAU;
        let mut lo = [0.0; PERCEPTS];
        let mut hi = [1.0; PERCEPTS];
        for (k, top) in [
            (0, 7.0),
            (1, tau),
            (2, far),
            (5, 7.0),
            (7, 7.0),
            (8, tau),
            (9, far),
        ] {
            hi[k] = top;
        }
        lo[5] = -1.0;
        (lo, hi)
    }

    /// The pre-move state the next move is judged on.
    pub fn sensing(&self) -> &Sensing {
        &self.s
    }

    pub fn world(&self) -> &World {
        &self.world
    }

    pub fn config(&self) -> &EnvConfig {
        &self.env
    }

    /// Steps taken in this episode.
    pub fn t(&self) -> u64 {
        self.t
    }

    pub fn max_steps(&self) -> u64 {
        self.max_steps
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The env under the `xcs` preset's straight-line sensors (`feasible`): an avoid trial is
    /// blocked by construction there, where under the default's `path` sensors d* follows the
    /// planner's move around what blocks the straight line.
    fn env(task: EnvTask, seed: u64) -> RobotEnv {
        RobotEnv::new(&ExperimentConfig::xcs(), EnvConfig::new(task), seed).unwrap()
    }

    #[test]
    fn the_reward_is_r_plus_exactly_for_the_correct_moves() {
        for task in EnvTask::ALL {
            let mut e = env(task, 3);
            let mut rng = seeded(1);
            for _ in 0..2_000 {
                let dir = rng.random_range(0..8u8);
                let mask = e.correct_moves();
                let st = e.step(dir);
                assert_eq!(st.correct_moves, mask);
                assert_eq!(st.reward == 1.0, mask >> dir & 1 == 1, "{task:?}");
            }
        }
    }

    #[test]
    fn the_robot_task_judges_by_the_appropriate_behaviour() {
        let mut e = env(EnvTask::Robot, 5);
        let mut rng = seeded(2);
        for _ in 0..3_000 {
            let s = *e.sensing();
            assert_eq!(e.correct_moves(), s.correct_set(s.appropriate));
            e.step(rng.random_range(0..8u8));
        }
    }

    #[test]
    fn avoid_trials_are_blocked_and_escape_steps_in_danger() {
        let mut a = env(EnvTask::Avoid, 7);
        let mut e = env(EnvTask::Escape, 7);
        for k in 0..500u32 {
            assert!(a.sensing().blocked && !a.sensing().danger);
            assert!(e.sensing().danger);
            let before = a.world().state().robot;
            assert_eq!(a.step((k % 8) as u8).events, 0, "nothing moves in a trial");
            assert_ne!(a.world().state().robot, before, "a new trial each step");
            e.step((k % 8) as u8);
        }
    }

    /// For every sensor profile (and `l1_mask`) and every task, the env's observation is the
    /// controller's messages of the same world state, at the widths the slots' learners are
    /// built with, and honours `task.sensors` (docs/DECISIONS.md R4).
    #[test]
    fn observations_are_the_controllers_messages_under_every_profile() {
        use crate::task::SensorProfile;
        for (sensors, l1_mask) in [
            (SensorProfile::Thesis, false),
            (SensorProfile::Feasible, false),
            (SensorProfile::Feasible, true),
            (SensorProfile::Path, false),
        ] {
            let mut cfg = ExperimentConfig::default();
            cfg.task.sensors = sensors;
            cfg.task.l1_mask = l1_mask;
            cfg.lcs.fit_to(&cfg.task);
            let controller = crate::Experiment::new(cfg.clone(), 3).unwrap();
            let controller = controller.controller();
            for task in EnvTask::ALL {
                let mut e = RobotEnv::new(&cfg, EnvConfig::new(task), 3).unwrap();
                let ids: &[LcsId] = match task {
                    EnvTask::Chase => &[LcsId::L1],
                    EnvTask::Avoid => &[LcsId::L2],
                    EnvTask::Escape => &[LcsId::L3],
                    EnvTask::Robot => &[LcsId::L1, LcsId::L2, LcsId::L3],
                };
                let widths: Vec<usize> = ids
                    .iter()
                    .map(|&id| cfg.lcs.get(id).condition_len)
                    .collect();
                assert_eq!(
                    e.message_len(),
                    widths.iter().sum::<usize>(),
                    "{sensors:?} {task:?}"
                );
                let mut rng = seeded(9);
                let mut seen = std::collections::HashSet::new();
                for _ in 0..400 {
                    let s = *e.sensing();
                    let mut want = 0u64;
                    for (&id, &w) in ids.iter().zip(&widths) {
                        let m = controller.basic_message(id, &s);
                        assert!(w == 64 || m >> w == 0, "{id:?}: {m:b} wider than {w}");
                        want = want << w | m;
                    }
                    assert_eq!(e.message(), want, "{sensors:?} {l1_mask} {task:?}");
                    seen.insert(want);
                    e.step(rng.random_range(0..8u8));
                }
                assert!(seen.len() > 1, "{task:?}: the observation changes");
            }
        }
        // The product's default profile is the env's default: 12-bit L2 messages with the mask.
        let e = RobotEnv::new(
            &ExperimentConfig::default(),
            EnvConfig::new(EnvTask::Avoid),
            11,
        )
        .unwrap();
        assert_eq!(e.message_len(), 12);
        let e = RobotEnv::new(
            &ExperimentConfig::thesis(),
            EnvConfig::new(EnvTask::Robot),
            11,
        )
        .unwrap();
        assert_eq!(e.message_len(), 12);
    }

    #[test]
    fn seeded_resets_repeat_and_chase_is_phase_a1s_world() {
        let mut a = env(EnvTask::Chase, 1000);
        let mut b = env(EnvTask::Chase, 1);
        b.reset(Some(1000));
        for k in 0..300u32 {
            assert_eq!(a.message(), b.message());
            assert_eq!(a.step((k % 8) as u8), b.step((k % 8) as u8));
        }
        // The experiment of seed 1000 starts phase A1 in the same place.
        let exp = crate::Experiment::new(ExperimentConfig::xcs(), 1000).unwrap();
        let fresh = env(EnvTask::Chase, 1000);
        assert_eq!(exp.world().state(), fresh.world().state());
        // A reset without a seed goes on with the streams: a new prey position.
        a.reset(None);
        let again = a.world().state().object;
        a.reset(None);
        assert_ne!(a.world().state().object, again);
    }

    #[test]
    fn episodes_truncate_at_max_steps_and_percepts_stay_in_bounds() {
        let cfg = EnvConfig {
            max_steps: Some(50),
            ..EnvConfig::new(EnvTask::Robot)
        };
        let mut e = RobotEnv::new(&ExperimentConfig::default(), cfg, 2).unwrap();
        let (lo, hi) = e.percept_bounds();
        for k in 1..=50u64 {
            let p = e.percepts();
            assert!(
                p.iter()
                    .zip(lo.iter().zip(&hi))
                    .all(|(v, (l, h))| l <= v && v <= h),
                "{p:?}"
            );
            assert_eq!(p[0] as u8, e.sensing().target_sector);
            assert_eq!(e.step((k % 8) as u8).truncated, k == 50);
        }
        let bad = EnvConfig {
            p_blocked: 2.0,
            ..EnvConfig::new(EnvTask::Avoid)
        };
        let err = RobotEnv::new(&ExperimentConfig::default(), bad, 0).unwrap_err();
        assert!(err.to_string().contains("env.p_blocked"), "{err}");
    }
}
