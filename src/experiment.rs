//! `Experiment`: one run of the training schedule on one seed — world, controller, schedule,
//! metrics and recordings, advanced iteration by iteration (DESIGN B0, B19, B20).
//!
//! Seeds: LCS k uses `derive_seed(seed, k)`, the world `derive_seed(seed, 5)` and the schedule's
//! own draws `derive_seed(seed, 6)`, so that two configurations run with the same seed share the
//! world's randomness. All state derives serde, so a run can be checkpointed (postcard) and
//! resumed bit-identically.

use lcs_core::Counters;
use lcs_core::rng::{Rng, derive_seed, seeded};
use rand::RngExt;
use serde::{Deserialize, Serialize};
use sim2d::{Behaviour, Events, MoveOutcome, Sensing, Trajectory, World};

use crate::acted::ActedRules;
use crate::ceilings::{CeilingRow, Ceilings};
use crate::config::{ExperimentConfig, world_setup_error};
use crate::controller::{Controller, Outputs, SCHEDULE_STREAM, WORLD_STREAM};
use crate::error::Error;
use crate::hierarchy::{self, LcsId};
use crate::metrics::{
    Curves, Metric, POOLED_BASIC, POOLED_COORD, PhaseEvents, PhaseSummary, Summary, Tally, Tracker,
};
use crate::schedule::{Drive, Phase, PhasePlan, ScheduleState};
use crate::task::{Judge, Paths, TaskConfig, direction, flag_bit};

/// One run: `new`, then `run(n)` / `run_to_end()`, then read curves, summary and trajectory.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Experiment {
    #[serde(with = "lcs_core::config::as_json")]
    config: ExperimentConfig,
    seed: u64,
    schedule: ScheduleState,
    controller: Controller,
    world: World,
    rng: Rng,
    tracker: Tracker,
    curves: Curves,
    completed: Vec<PhaseSummary>,
    events: PhaseEvents,
    counters_at_phase_start: [Counters; 5],
    trajectory: Trajectory,
    /// The rule each slot acted on, beside each trajectory row.
    acted: ActedRules,
    iterations: u64,
    ceilings: Ceilings,
    /// Phase iteration of the last catch (for the catch-to-delivery steps).
    caught_at: u64,
    /// Last iteration's robot position and messages (for the stuck count).
    last_state: StateKey,
    /// The distance fields of the geodesic judge, built on first use for the world's current
    /// geometry; not in checkpoints (rebuilt from the world, the same fields).
    #[serde(skip)]
    paths: Option<Paths>,
    /// The run as it stood when its test phase C was about to begin (trained, before C's world
    /// reset): frozen tests on other worlds start from here ([`Experiment::test_phase`]), so
    /// that a test in the run's own world is its phase C bit for bit.
    test_start: Option<Box<Experiment>>,
    /// The layout of each training phase when `schedule.worlds` generates them (empty: every
    /// phase in `world.layout`, as is phase C always).
    training_layouts: Vec<(Phase, sim2d::Layout)>,
}

/// What a stuck robot repeats: its pre-move position (bits) and every slot's message. The
/// default (all zero bits) is no real position's key: the robot's disc never sits at (0, 0).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
struct StateKey {
    x: u64,
    y: u64,
    messages: [u64; 5],
}

impl StateKey {
    fn of(world: &World, messages: [u64; 5]) -> StateKey {
        let r = world.state().robot;
        StateKey {
            x: r.x.to_bits(),
            y: r.y.to_bits(),
            messages,
        }
    }
}

impl Experiment {
    /// Validate the config and set up phase 1 (fresh world, learning switches).
    pub fn new(config: ExperimentConfig, seed: u64) -> Result<Experiment, Error> {
        config.validate()?;
        if !config.environment.is_robot() {
            return Err(Error::config(
                "environment.kind",
                format!(
                    "{}: an Experiment runs the robot; run this environment as a \
                     dlcs::Run (or dlcs::TrialRun)",
                    config.environment.kind.name()
                ),
            ));
        }
        let controller = Controller::new(&config, seed)?;
        let world = World::new(config.world.clone(), derive_seed(seed, WORLD_STREAM))
            .map_err(world_setup_error)?;
        let mut exp = Experiment {
            schedule: ScheduleState::new(&config.schedule),
            tracker: Tracker::new(config.recording.window),
            controller,
            world,
            rng: seeded(derive_seed(seed, SCHEDULE_STREAM)),
            curves: Curves::default(),
            completed: Vec::new(),
            events: PhaseEvents::default(),
            counters_at_phase_start: [Counters::default(); 5],
            trajectory: Trajectory::disabled(),
            acted: ActedRules::default(),
            iterations: 0,
            ceilings: Ceilings::default(),
            caught_at: 0,
            last_state: StateKey::default(),
            paths: None,
            test_start: None,
            training_layouts: config.schedule.worlds.layouts(
                &config.schedule.plans(),
                &config.world,
                seed,
            )?,
            seed,
            config,
        };
        exp.check_avoid_trials()?;
        // Episodes draw their layouts as they begin: fail now, not mid-run, on a generator
        // that cannot draw the first one.
        if let Some(plan) = exp.plans().iter().find(|p| p.phase != Phase::C)
            && exp.config.schedule.worlds.episode_length().is_some()
        {
            exp.config
                .schedule
                .worlds
                .episode_layout(plan, &exp.config.world, seed, 0)?;
        }
        exp.begin_phase();
        Ok(exp)
    }

    /// A2 needs blocked and unblocked trial set-ups; fail early (not mid-run) on a layout that
    /// cannot provide them.
    fn check_avoid_trials(&self) -> Result<(), Error> {
        let needs = self
            .schedule
            .plans()
            .iter()
            .any(|p| p.drive == Drive::AvoidTrials);
        if needs {
            let mut probe = self.world.clone();
            probe.set_obstacles_enabled(self.config.world.obstacles_enabled);
            for blocked in [true, false] {
                probe
                    .setup_avoid_trial(blocked)
                    .map_err(world_setup_error)?;
            }
        }
        Ok(())
    }

    pub fn config(&self) -> &ExperimentConfig {
        &self.config
    }

    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Run up to `iterations` iterations, across phase boundaries; returns how many ran (fewer
    /// only when the schedule ends).
    pub fn run(&mut self, iterations: u64) -> u64 {
        let mut done = 0;
        while done < iterations {
            let Some(&plan) = self.schedule.current() else {
                break;
            };
            let chunk = (iterations - done).min(self.schedule.remaining_in_phase());
            let t0 = self.schedule.t();
            let stride = self.config.recording.effective_stride(plan.length);
            for t in t0 + 1..=t0 + chunk {
                self.iterate(&plan, t, stride);
            }
            done += chunk;
            self.iterations += chunk;
            if self.schedule.advance(chunk) {
                self.finish_phase(&plan);
                if !self.schedule.finished() {
                    if self.phase() == Some(Phase::C) && self.test_start.is_none() {
                        self.test_start = Some(Box::new(self.clone()));
                    }
                    self.begin_phase();
                }
            }
        }
        done
    }

    /// Set what a checkpoint does not hold from the run's config (`learners.<slot>.
    /// test_p_random`).
    pub(crate) fn restore_unsaved(&mut self) {
        let learners = self.config.learners;
        for id in LcsId::ALL {
            self.controller
                .slot_mut(id)
                .set_test_p_random(learners.get(id).test_p_random);
        }
    }

    /// Run the rest of the schedule.
    pub fn run_to_end(&mut self) -> u64 {
        self.run(u64::MAX)
    }

    pub fn finished(&self) -> bool {
        self.schedule.finished()
    }

    /// The current phase (`None` once finished).
    pub fn phase(&self) -> Option<Phase> {
        self.schedule.current().map(|p| p.phase)
    }

    /// Iterations completed in the current phase.
    pub fn phase_t(&self) -> u64 {
        self.schedule.t()
    }

    /// Iterations run so far in total.
    pub fn iterations(&self) -> u64 {
        self.iterations
    }

    /// Iterations of the whole schedule.
    pub fn total_iterations(&self) -> u64 {
        self.schedule.plans().iter().map(|p| p.length).sum()
    }

    /// The phases of the schedule with their plans.
    pub fn plans(&self) -> &[PhasePlan] {
        self.schedule.plans()
    }

    pub fn curves(&self) -> &Curves {
        &self.curves
    }

    /// The phase-C trajectory (empty until phase C runs, or when recording is off).
    pub fn trajectory(&self) -> &Trajectory {
        &self.trajectory
    }

    /// The rule each slot acted on in each trajectory row (same rows as [`Self::trajectory`]).
    pub fn acted_rules(&self) -> &ActedRules {
        &self.acted
    }

    /// Event counts of the current phase so far.
    pub fn events(&self) -> PhaseEvents {
        let mut ev = self.events;
        self.add_lcs_events(&mut ev);
        ev
    }

    pub fn world(&self) -> &World {
        &self.world
    }

    pub fn controller(&self) -> &Controller {
        &self.controller
    }

    /// The population of `lcs` as readable rows (rule, strength, counters).
    pub fn rules(&self, lcs: LcsId) -> lcs_core::lcs::Rules {
        self.controller.rules(lcs)
    }

    /// Per phase and slot that ran: visits, distinct messages, the slot's own score and the
    /// ceiling of its message (see [`crate::ceilings`]).
    pub fn ceilings(&self) -> Vec<CeilingRow> {
        self.ceilings.rows()
    }

    /// The raw ceiling counts.
    pub fn ceiling_counts(&self) -> &Ceilings {
        &self.ceilings
    }

    /// Override what acts in slot `id` in the test phase (for the loss breakdown: run to the
    /// start of phase C, clone, set oracles, run on).
    pub fn set_test_kind(&mut self, id: LcsId, test: crate::slots::TestKind) {
        self.controller.set_test_kind(id, test);
    }

    /// A copy of this run with the XCS of each slot in `slots` compacted over the messages
    /// `phase` met (docs/DECISIONS.md G5, [`crate::compaction`]), in its start of phase C too,
    /// so that a frozen test ([`Experiment::test_phase`]) runs the compacted rules. A slot
    /// that is not XCS, or a phase that recorded none of its messages, is an error naming the
    /// field.
    pub fn compacted(
        &self,
        slots: &[LcsId],
        phase: Phase,
    ) -> Result<(Experiment, Vec<crate::compaction::SlotCompaction>), Error> {
        use crate::compaction::{compact, phase_visits, slot_xcs};
        let mut out = self.clone();
        let mut found = Vec::with_capacity(slots.len());
        for &id in slots {
            let x = slot_xcs(self, id)?;
            let visits = phase_visits(self, id, phase)?;
            let (small, c) = compact(x, id, phase, &visits);
            if let Some(start) = out.test_start.as_deref_mut() {
                // The start of phase C has its own RNG state: compact its own population.
                let (start_small, _) = compact(slot_xcs(start, id)?, id, phase, &visits);
                start.controller.slot_mut(id).set_xcs(start_small);
            }
            out.controller.slot_mut(id).set_xcs(small);
            found.push(c);
        }
        Ok((out, found))
    }

    /// A frozen test phase C of this run, set up and not yet run: from the run as it stood when
    /// its phase C began (or, before that, as it stands now), in `layout` (`None`: the run's
    /// own), for `iterations` (`None`: phase C's length). Run it with `run_to_end` (or
    /// [`crate::progress::run_metering_phase_c`]) and read its summary. In its own world and
    /// length it is the run's phase C bit for bit.
    pub fn test_phase(
        &self,
        layout: Option<&sim2d::Layout>,
        iterations: Option<u64>,
    ) -> Result<Experiment, Error> {
        let mut e = match &self.test_start {
            Some(start) => (**start).clone(),
            None => self.clone(),
        };
        e.test_start = None;
        let Some(mut plan) = e.plans().iter().find(|p| p.phase == Phase::C).copied() else {
            return Err(Error::config(
                "schedule",
                "no test phase C: a frozen test runs the schedule's phase C",
            ));
        };
        if let Some(n) = iterations {
            crate::limits::bounded_count(
                "iterations",
                n,
                1,
                crate::limits::MAX_ITERATIONS,
                " iterations",
            )?;
            plan.length = n;
        }
        if let Some(layout) = layout {
            // Checked here; `begin_phase` swaps it in (phase C runs in `world.layout`).
            let mut world = e.world.to_state();
            world.config.layout = layout.clone();
            World::from_state(world).map_err(world_setup_error)?;
            e.config.world.layout = layout.clone();
        }
        e.schedule = ScheduleState::single(plan);
        e.completed.clear();
        e.curves = Curves::default();
        e.trajectory = Trajectory::disabled();
        e.acted = ActedRules::default();
        e.begin_phase();
        Ok(e)
    }

    /// The layout phase `phase` runs in: a generated one for a training phase when
    /// `schedule.worlds` generates them per run or per phase, else `world.layout` (with `per =
    /// "episode"` a training phase's layout changes every episode: [`Self::episode_layout`]).
    pub fn layout_of(&self, phase: Phase) -> &sim2d::Layout {
        self.training_layouts
            .iter()
            .find(|(p, _)| *p == phase)
            .map_or(&self.config.world.layout, |(_, layout)| layout)
    }

    /// The layout of episode `episode` of training phase `phase` with `schedule.worlds = {kind
    /// = "generated", per = "episode"}` (docs/DECISIONS.md W9); `None` for phase C, a phase
    /// not in the schedule, or other training worlds.
    pub fn episode_layout(&self, phase: Phase, episode: u64) -> Option<sim2d::Layout> {
        let worlds = &self.config.schedule.worlds;
        worlds.episode_length()?;
        let plan = self
            .plans()
            .iter()
            .find(|p| p.phase == phase && p.phase != Phase::C)?;
        Some(
            worlds
                .episode_layout(plan, &self.config.world, self.seed, episode)
                .expect("the generator drew the first episode's layout at Experiment::new"),
        )
    }

    /// Swap `layout` into the world (same random stream) when it is not already there; the
    /// caller resets the world for the phase.
    fn enter_layout(&mut self, layout: sim2d::Layout) {
        if self.world.config().layout != layout {
            self.world
                .set_layout(layout)
                .expect("a validated, solvable layout");
            self.paths = None;
        }
    }

    /// Switch the judge (the planner oracle of a frozen test is the all-oracle controller under
    /// the geodesic judge).
    pub fn set_judge(&mut self, judge: Judge) {
        self.controller.set_judge(judge);
        self.config.task.judge = judge;
    }

    /// Final values per phase and metric (the running phase included, marked incomplete),
    /// event counts, and the pooled P_basic / P_coord once their phases are complete.
    pub fn summary(&self) -> Summary {
        let mut phases = self.completed.clone();
        if let Some(plan) = self.schedule.current()
            && self.schedule.t() > 0
        {
            phases.push(PhaseSummary::from_tracker(
                plan.phase,
                self.schedule.t(),
                false,
                &self.tracker,
                self.events(),
            ));
        }
        let pooled = |sources: &[Phase], metric: Metric| {
            let rows: Vec<_> = sources
                .iter()
                .filter_map(|&p| self.completed.iter().find(|s| s.phase == p))
                .collect();
            (rows.len() == sources.len()).then(|| {
                let (c, n) = rows
                    .iter()
                    .filter_map(|s| s.metric(metric))
                    .fold((0, 0), |(c, n), m| (c + m.correct, n + m.total));
                if n == 0 {
                    f64::NAN
                } else {
                    c as f64 / n as f64
                }
            })
        };
        let (p_basic, p_coord) = match self.completed.first().map(|s| s.phase) {
            Some(Phase::Holistic) => (
                pooled(&[Phase::Holistic], Metric::Basic),
                pooled(&[Phase::Holistic], Metric::Coord),
            ),
            _ => (
                pooled(&[Phase::A1, Phase::A2, Phase::A3], Metric::Basic),
                pooled(&[Phase::B1, Phase::B2], Metric::Coord),
            ),
        };
        Summary {
            phases,
            p_basic,
            p_coord,
        }
    }

    /// Phase start (DESIGN B19): fresh world set up for the phase, learning switches, counts zero.
    fn begin_phase(&mut self) {
        let plan = *self.schedule.current().expect("a phase to begin");
        let layout = self
            .episode_layout(plan.phase, 0)
            .unwrap_or_else(|| self.layout_of(plan.phase).clone());
        self.enter_layout(layout);
        plan.prepare_world(&mut self.world, &self.config.world);
        self.controller
            .set_phase(plan.learning, plan.phase == Phase::C);
        self.tracker.clear();
        self.events = PhaseEvents::default();
        self.ceilings.begin_phase(plan.phase);
        self.caught_at = 0;
        self.last_state = StateKey::default();
        self.counters_at_phase_start = self.controller.counters();
        let rec = &self.config.recording;
        if plan.phase == Phase::C && rec.trajectory {
            self.trajectory = Trajectory::enabled(rec.trajectory_iterations);
            self.acted = ActedRules::enabled(rec.trajectory_iterations);
        }
    }

    /// A new world within a training phase (docs/DECISIONS.md W9): episode `episode`'s layout
    /// swapped in and the world reset as at a phase start (robot at the new start, object
    /// respawned); the learners, the phase's tallies and counts carry on.
    #[cold]
    fn begin_episode(&mut self, plan: &PhasePlan, episode: u64) {
        let layout = self
            .episode_layout(plan.phase, episode)
            .expect("a training phase with episodes");
        self.enter_layout(layout);
        plan.prepare_world(&mut self.world, &self.config.world);
        self.caught_at = 0;
        self.last_state = StateKey::default();
    }

    fn finish_phase(&mut self, plan: &PhasePlan) {
        let events = self.events();
        self.completed.push(PhaseSummary::from_tracker(
            plan.phase,
            plan.length,
            true,
            &self.tracker,
            events,
        ));
        match plan.phase {
            Phase::A3 => self.curves.append_pooled(
                POOLED_BASIC,
                &[Phase::A1, Phase::A2, Phase::A3],
                Metric::Basic,
            ),
            Phase::B2 => {
                self.curves
                    .append_pooled(POOLED_COORD, &[Phase::B1, Phase::B2], Metric::Coord)
            }
            _ => {}
        }
    }

    fn add_lcs_events(&self, ev: &mut PhaseEvents) {
        let now = self.controller.counters();
        for (k, (now, start)) in now.iter().zip(&self.counters_at_phase_start).enumerate() {
            ev.ga_calls[k] = now.ga_calls - start.ga_calls;
            ev.cover_events[k] = now.cover_events - start.cover_events;
            ev.fallbacks[k] = now.fallback_events - start.fallback_events;
        }
    }

    /// One iteration `t` (1-based within the phase) of `plan`; curve rows every `stride`
    /// iterations ([`crate::config::RecordingConfig::effective_stride`]) and at the last one.
    #[inline]
    fn iterate(&mut self, plan: &PhasePlan, t: u64, stride: u64) {
        if let Some(n) = self.config.schedule.worlds.episode_length()
            && t > 1
            && (t - 1).is_multiple_of(n)
            && plan.phase != Phase::C
        {
            self.begin_episode(plan, (t - 1) / n);
        }
        let tally = match plan.drive {
            Drive::Chase => self.chase_iteration(t),
            Drive::AvoidTrials => self.avoid_trial(),
            Drive::EscapeEpisodes => self.escape_iteration(t),
            Drive::Coordinated { c2 } => self.coordinated_iteration(plan, c2, t),
        };
        self.tracker.record(&tally);
        if t.is_multiple_of(stride) || t == plan.length {
            self.curves.record(plan.phase, t, &self.tracker);
        }
    }

    /// The pre-move state every judgement of this iteration uses: the world's sensing, its
    /// correct sets and gains made path-aware under the geodesic judge.
    #[inline]
    fn sense(&mut self) -> Sensing {
        crate::task::sense(&self.world, &mut self.paths, self.controller.task())
    }

    /// Execute the move and let the objects move; count the events (`t`: the phase
    /// iteration).
    #[inline]
    fn act(&mut self, dir: u8, t: u64) -> (MoveOutcome, Events) {
        let outcome = self.world.execute(dir);
        let ev = self.world.update_objects();
        if ev.caught {
            self.caught_at = t;
        }
        if ev.delivered {
            self.events.delivery_steps += t - self.caught_at;
        }
        let e = &mut self.events;
        e.collisions += !outcome.feasible as u64;
        e.catches += ev.caught as u64;
        e.deliveries += ev.delivered as u64;
        e.captures += ev.captured() as u64;
        e.danger_onsets += ev.danger_started as u64;
        (outcome, ev)
    }

    /// One decision of basic slot `id` on the pre-move state, with its ceiling counts.
    #[inline]
    fn basic_act(&mut self, id: LcsId, s: &Sensing) -> (u64, u8) {
        let m = self.controller.basic_message(id, s);
        let o = self.controller.act(id, s, m);
        self.count(id, s, m, o);
        (m, o)
    }

    /// Ceiling counts of slot `id`'s decision `o` on message `m`. L2 counts in blocked states
    /// and L3 in danger only: elsewhere their answer is the flag their message already states.
    #[inline]
    fn count(&mut self, id: LcsId, s: &Sensing, m: u64, o: u8) {
        let judged = match id {
            LcsId::L2 => s.blocked,
            LcsId::L3 => s.danger,
            _ => true,
        };
        if judged && self.config.recording.ceilings {
            let mask = self.controller.correct_outputs(id, s);
            let task = self.controller.task();
            self.ceilings.record(
                id,
                task.message_len(id),
                TaskConfig::action_len(id),
                m,
                mask,
                mask >> o & 1 == 1,
            );
        }
    }

    /// Count an iteration that repeats the last one's position and messages: the robot
    /// pushes into a wall under an unchanged message, an absorbing state for a deterministic
    /// answer. (Oscillations without progress show in the deliveries, not here.)
    #[inline]
    fn note_state(&mut self, messages: [u64; 5]) {
        let key = StateKey::of(&self.world, messages);
        self.events.stuck += (key == self.last_state) as u64;
        self.last_state = key;
    }

    /// A1: L1 drives through chase / catch / approach / deliver cycles.
    fn chase_iteration(&mut self, t: u64) -> Tally {
        let s = self.sense();
        let (m1, o1) = self.basic_act(LcsId::L1, &s);
        self.note_state([m1, 0, 0, 0, 0]);
        let dir = direction(o1);
        self.act(dir, t);
        self.controller.reinforce(LcsId::L1, &s, o1);
        self.controller.end_cycle(LcsId::L1);
        let mut tally = Tally::default();
        tally.add_move(l1_behaviour(&s), s.move_correct(dir));
        tally.add(Metric::Basic, dir_in(s.correct_target, dir));
        tally.add(Metric::Flag, flag_bit(o1) == s.carrying);
        tally
    }

    /// A2: one one-step trial; nothing moves.
    fn avoid_trial(&mut self) -> Tally {
        let blocked = self.rng.random_bool(self.config.schedule.a2_p_blocked);
        // The set-up was probed at construction; should a rare draw still fail, the trial runs
        // on the current state, which sensing judges as it is.
        let _ = self.world.setup_avoid_trial(blocked);
        let s = self.sense();
        let (_, o2) = self.basic_act(LcsId::L2, &s);
        self.controller.reinforce(LcsId::L2, &s, o2);
        self.controller.end_cycle(LcsId::L2);
        let dir = direction(o2);
        let mut tally = Tally::default();
        if s.blocked {
            tally.add_move(Metric::Avoid, s.move_correct(dir));
            tally.add(Metric::Basic, dir_in(s.correct_avoid, dir));
        }
        tally.add(Metric::Flag, flag_bit(o2) == s.blocked);
        tally
    }

    /// A3: danger episodes (L3 drives, the predator pursues) alternate with calm ones (nothing
    /// moves, L3 judged on its flag).
    fn escape_iteration(&mut self, t: u64) -> Tally {
        let sc = &self.config.schedule;
        let danger_episode = (t - 1) % (sc.a3_episode + sc.a3_calm) < sc.a3_episode;
        let in_danger = self.world.state().danger();
        if danger_episode && !in_danger {
            // Episode start, or re-armed after a capture / hide ended the last one.
            self.world.set_danger(true);
            self.events.danger_onsets += 1;
        } else if !danger_episode && in_danger {
            self.world.set_danger(false);
        }
        let s = self.sense();
        let (m3, o3) = self.basic_act(LcsId::L3, &s);
        let dir = direction(o3);
        if danger_episode {
            self.note_state([0, 0, m3, 0, 0]);
            let (_, ev) = self.act(dir, t);
            if ev.captured() {
                self.world.place_robot_random();
            }
        }
        self.controller.reinforce(LcsId::L3, &s, o3);
        self.controller.end_cycle(LcsId::L3);
        let mut tally = Tally::default();
        if s.danger {
            tally.add_move(Metric::Escape, s.move_correct(dir));
            tally.add(Metric::Basic, dir_in(s.correct_escape, dir));
        }
        tally.add(Metric::Flag, flag_bit(o3) == s.danger);
        tally
    }

    /// B1, B2, C, holistic: the full top-level iteration of DESIGN B0 (C2 bypassed when `!c2`).
    fn coordinated_iteration(&mut self, plan: &PhasePlan, c2: bool, t: u64) -> Tally {
        let s = self.sense();
        let mut out = Outputs::default();
        let mut msg = [0u64; 5];
        (msg[0], out.out[0]) = self.basic_act(LcsId::L1, &s);
        (msg[1], out.out[1]) = self.basic_act(LcsId::L2, &s);
        if c2 {
            (msg[2], out.out[2]) = self.basic_act(LcsId::L3, &s);
        }
        let (o1, o2, o3) = (out.out[0], out.out[1], out.out[2]);
        msg[3] = self.controller.c1_message(&s, o1, o2);
        out.out[3] = self.controller.act(LcsId::C1, &s, msg[3]);
        self.count(LcsId::C1, &s, msg[3], out.out[3]);
        let o_c1 = out.out[3] != 0;
        if c2 {
            msg[4] = self.controller.c2_message(&s, o3, o_c1);
            out.out[4] = self.controller.act(LcsId::C2, &s, msg[4]);
            self.count(LcsId::C2, &s, msg[4], out.out[4]);
        }
        let o_c2 = out.out[4] != 0;
        // The acted rules, read before the learners' end of cycle (XCS moves [A] away).
        if self.acted.is_enabled() {
            self.acted.record(&self.controller, plan.running);
        }
        self.note_state(msg);
        let active = hierarchy::selected(o_c1, o_c2);
        let dir = direction(out.get(active));
        let (outcome, ev) = self.act(dir, t);

        let c = &mut self.controller;
        for id in plan.learning.iter() {
            c.reinforce(id, &s, out.get(id));
        }
        for id in plan.running.iter() {
            c.end_cycle(id);
        }

        let behaviour = match active {
            LcsId::L2 => Metric::Avoid,
            LcsId::L3 => Metric::Escape,
            _ => l1_behaviour(&s),
        };
        let mut tally = Tally::default();
        tally.add_move(behaviour, s.move_correct(dir));
        tally.add(Metric::Basic, dir_in(s.correct_target, direction(o1)));
        if s.blocked {
            tally.add(Metric::Basic, dir_in(s.correct_avoid, direction(o2)));
        }
        tally.add(Metric::Flag, flag_bit(o2) == s.blocked);
        tally.add(Metric::Coord, o_c1 == s.blocked);
        if c2 {
            if s.danger {
                tally.add(Metric::Basic, dir_in(s.correct_escape, direction(o3)));
            }
            tally.add(Metric::Flag, flag_bit(o3) == s.danger);
            tally.add(Metric::Coord, o_c2 == s.danger);
        }

        if self.trajectory.is_enabled() {
            let b = match behaviour {
                Metric::Avoid => Behaviour::Avoid,
                Metric::Escape => Behaviour::Escape,
                Metric::Approach => Behaviour::Approach,
                _ => Behaviour::Chase,
            };
            self.trajectory.record(
                &self.world,
                Some(b),
                Some(active.index() as u8),
                outcome,
                ev,
            );
        }
        tally
    }
}

/// β(t) of an executed L1 move: approach while carrying, else chase (DESIGN B3).
#[inline]
fn l1_behaviour(s: &Sensing) -> Metric {
    if s.carrying {
        Metric::Approach
    } else {
        Metric::Chase
    }
}

#[inline]
fn dir_in(mask: u8, dir: u8) -> bool {
    mask & (1 << dir) != 0
}
