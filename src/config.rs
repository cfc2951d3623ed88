//! `ExperimentConfig`: everything one run needs — the task (sensor profile, coordinator
//! inputs), a learner per slot, the five LCS configs, the world, the schedule, the
//! reinforcement programme's reward rule, recording options and the controller kind.
//!
//! JSON and TOML texts give only what they change: [`ExperimentConfig::from_json_str`] and
//! [`ExperimentConfig::from_toml_str`] merge the text over the defaults of a [`Preset`] *per
//! LCS*, so that `{"lcs": {"c1": {"population": 20}}}` keeps C1's 2-bit conditions and 1-bit
//! actions (plain `serde(default)` would fill a partly given `c1` from `LcsConfig::default()`,
//! which is L1's shape). A top-level `preset = "thesis"` picks the base; the slots' condition
//! and action lengths are set from the task's message widths (derived, not chosen: a width of
//! another sensor profile is refitted, any other value is an error). A misspelt key is an
//! error.

use lcs_core::LcsConfig;
use lcs_core::auction::Selection;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use sim2d::WorldConfig;

use crate::error::Error;
use crate::hierarchy::LcsId;
use crate::schedule::ScheduleConfig;
use crate::slots::LearnerConfigs;
use crate::task::TaskConfig;

/// The five classifier systems' configs, keyed `l1 l2 l3 c1 c2`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct LcsConfigs {
    pub l1: LcsConfig,
    pub l2: LcsConfig,
    pub l3: LcsConfig,
    pub c1: LcsConfig,
    pub c2: LcsConfig,
}

crate::hierarchy::slot_fields!(LcsConfigs, LcsConfig);

impl LcsConfigs {
    /// Condition and action lengths of slot `id` under `task`: its message width and 4 bits
    /// (flag + move) for L1-L3, 2/1 for C1, C2 (DESIGN B4; 12-bit messages with the `feasible`
    /// sensors).
    pub const fn shape(task: &TaskConfig, id: LcsId) -> (usize, usize) {
        (task.message_len(id), TaskConfig::action_len(id))
    }

    /// Set every slot's condition and action lengths to the task's.
    pub fn fit_to(&mut self, task: &TaskConfig) {
        for id in LcsId::ALL {
            let (len, alen) = Self::shape(task, id);
            let c = self.get_mut(id);
            c.condition_len = len;
            c.action_len = alen;
        }
    }

    /// Default population sizes: 300, 90, 180, 10, 10 (docs/DECISIONS.md D1: DESIGN B8's 100, 30,
    /// 60 calibrated on i.i.d. messages leave the robot's rarer messages without a correct rule).
    pub const fn default_population(id: LcsId) -> usize {
        match id {
            LcsId::L1 => 300,
            LcsId::L2 => 90,
            LcsId::L3 => 180,
            LcsId::C1 | LcsId::C2 => 10,
        }
    }

    /// Default GA period of the constant trigger, in learning iterations (docs/DECISIONS.md D2:
    /// DESIGN B14's 100 renews the population ten times per 5,000-iteration phase and lets a few
    /// rules take it over; 1,000 renews it about once, near SCS's own gaperiod of 5,000).
    pub const DEFAULT_GA_PERIOD: u64 = 1_000;

    /// Winner selection of the robot's LCSs, learning and frozen alike (docs/DECISIONS.md D8):
    /// bid-proportional roulette, P(i) ∝ max(EB_i, 0)^2 (Holland et al. 1986; CFS-C BidPow).
    /// DESIGN B9's argmax, deterministic when frozen, traps a frozen controller in absorbing
    /// states (a wrong move into a wall repeats while the message stays the same, D5).
    pub const DEFAULT_SELECTION: Selection = Selection::Roulette { power: 2.0 };

    /// Defaults of one LCS of the hierarchy: SCS with DESIGN B22's values
    /// ([`LcsConfig::scs`], pinned whatever lcs-core's own defaults become) except the
    /// population (D1), the GA period (D2) and the winner selection (D8).
    pub fn default_for(id: LcsId) -> LcsConfig {
        let (condition_len, action_len) = Self::shape(&TaskConfig::THESIS, id);
        let base = LcsConfig::scs();
        LcsConfig {
            condition_len,
            action_len,
            population: Self::default_population(id),
            auction: lcs_core::auction::AuctionConfig {
                selection: Self::DEFAULT_SELECTION,
                frozen_selection: Self::DEFAULT_SELECTION,
                ..base.auction
            },
            ga: lcs_core::ga::GaConfig {
                trigger: lcs_core::ga::GaTrigger::Period {
                    period: Self::DEFAULT_GA_PERIOD,
                },
                ..base.ga
            },
            ..base
        }
    }
}

impl Default for LcsConfigs {
    fn default() -> Self {
        LcsConfigs {
            l1: Self::default_for(LcsId::L1),
            l2: Self::default_for(LcsId::L2),
            l3: Self::default_for(LcsId::L3),
            c1: Self::default_for(LcsId::C1),
            c2: Self::default_for(LcsId::C2),
        }
    }
}

/// Which reward rule the reinforcement programs use (DESIGN B6, B13).
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum RewardKind {
    /// The thesis's "constant values of R_i": R+ if correct, else R-.
    #[default]
    Constant,
    /// Graded punishment of B13 for basic LCSs whose flag is right but direction wrong:
    /// r = R- + (R+ - R-) * q / 2 with q the move's normalised gain; coordinators binary.
    Enhanced,
}

/// The reinforcement program's reward rule.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct RewardConfig {
    pub kind: RewardKind,
    /// R+, paid for a correct output (DESIGN B22: +1).
    pub r_plus: f64,
    /// R-, paid for a wrong one (DESIGN B22: -1).
    pub r_minus: f64,
}

impl Default for RewardConfig {
    fn default() -> Self {
        RewardConfig {
            kind: RewardKind::Constant,
            r_plus: 1.0,
            r_minus: -1.0,
        }
    }
}

/// What is recorded besides the summary.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct RecordingConfig {
    /// Curve rows every `curve_stride` iterations of a phase (and at its last iteration).
    pub curve_stride: u64,
    /// Moving window of the window curves, in iterations (DESIGN B20: 500).
    pub window: usize,
    /// Record the robot's trajectory in the test phase C.
    pub trajectory: bool,
    /// How many phase-C iterations the trajectory covers (DESIGN B21: 300; at most
    /// [`MAX_TRAJECTORY`], so that it never grows with the horizon).
    pub trajectory_iterations: usize,
    /// Cap on the curve points of one phase (per metric): a phase of length L records every
    /// `max(curve_stride, ceil(L / max_points_per_phase))`-th iteration (and its last one), so
    /// the curves' memory is bounded whatever the horizon: at most
    /// `max_points_per_phase + 1` rows per metric and phase. Default 1,000.
    pub max_points_per_phase: u64,
    /// Count, per phase and slot, which outputs were correct for each message visited (the
    /// information ceilings, [`crate::ceilings`]).
    pub ceilings: bool,
}

impl RecordingConfig {
    /// The stride a phase of `phase_length` iterations records its curves at (see
    /// `max_points_per_phase`).
    pub fn effective_stride(&self, phase_length: u64) -> u64 {
        self.curve_stride
            .max(phase_length.div_ceil(self.max_points_per_phase.max(1)))
    }
}

impl Default for RecordingConfig {
    fn default() -> Self {
        RecordingConfig {
            curve_stride: 10,
            window: 500,
            trajectory: true,
            trajectory_iterations: 300,
            max_points_per_phase: 1_000,
            ceilings: true,
        }
    }
}

/// The controller that drives the robot.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum ControllerKind {
    /// The five-slot hierarchy with the learners of `learners`.
    #[default]
    Dlcs,
    /// Baseline: every slot's output uniformly random (own RNG stream per slot), same worlds.
    Random,
    /// Reference: every slot the oracle (true flags, moves from the correct sets, routing by
    /// the appropriate behaviour), same worlds.
    Oracle,
}

/// A named base configuration that a config text is merged over (`preset = "..."`).
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Preset {
    /// The project's defaults: the best measured configuration with classifier systems in
    /// every slot (today the `worlds` preset; docs/DECISIONS.md T3, W13).
    #[default]
    Default,
    /// The thesis's protocol as dlcs first reproduced it: 4-bit messages, coordinators reading
    /// the flags, strength-based SCS learners in every slot with the calibration of
    /// docs/DECISIONS.md D1-D3 and D8, 5,000-iteration staged phases. Bit-identical to the runs
    /// pinned by `tests/golden.rs`.
    Thesis,
    /// The strength-based system as issue 12 fixed it (docs/DECISIONS.md S1-S10), in every
    /// slot, with the `feasible` sensors and coordinators reading the sensors: lcs-core's
    /// measured defaults (S8) with the bucket brigade off (the robot's reward is immediate) and
    /// roulette winners when frozen (D8); L2 and L3 of 4,000 (L2 8,000) fully specific rules
    /// covered with every output and no GA (S10: the GA's generalisations over the mask bits
    /// are wrong at walls), C1 and C2 of 30; since S12 L1 a table-like system of 2,000 fully
    /// specific rules with optimistic strengths, frozen low levels choosing on their record
    /// of rewarded wins with 2% random answers, frozen coordinators by roulette 6. The base of
    /// the thesis's experiments on the fixed system.
    Strength,
    /// XCS (accuracy-based, Butz & Wilson 2001) in every slot, with the `feasible` sensors and
    /// coordinators reading the sensors (docs/DECISIONS.md X7): single-step updates (γ = 0, the
    /// robot's rewards are immediate), no subsumption (on runs of one message an over-general
    /// rule looks accurate), half the learning cycles explore (random actions) and half exploit;
    /// L1-L3 fully specific covering without the GA (the GA's generalisations are wrong on these
    /// correlated streams within a 5,000-iteration phase); the coordinators with the GA; frozen:
    /// among the actions predicted within 0.2 of the best, 1% random.
    Xcs,
    /// The `xcs` preset trained on a distribution of worlds (docs/DECISIONS.md W13): the `path`
    /// sensors (d* along the planner's move, W11), the geodesic judge (W2), and a new generated
    /// layout every 500 iterations of each training phase (W9); phase C in the default layout,
    /// which it never trained in.
    Worlds,
}

impl Preset {
    pub const ALL: [Preset; 5] = [
        Preset::Default,
        Preset::Thesis,
        Preset::Strength,
        Preset::Xcs,
        Preset::Worlds,
    ];

    pub const fn name(self) -> &'static str {
        match self {
            Preset::Default => "default",
            Preset::Thesis => "thesis",
            Preset::Strength => "strength",
            Preset::Xcs => "xcs",
            Preset::Worlds => "worlds",
        }
    }

    pub fn from_name(name: &str) -> Option<Preset> {
        Preset::ALL.into_iter().find(|p| p.name() == name)
    }

    /// The preset's data file (`presets/<name>.toml`, read like any config text: merged over
    /// the preset it names, `thesis` at the root; docs/DECISIONS.md R6).
    pub const fn text(self) -> &'static str {
        match self {
            Preset::Default => include_str!("../presets/default.toml"),
            Preset::Thesis => include_str!("../presets/thesis.toml"),
            Preset::Strength => include_str!("../presets/strength.toml"),
            Preset::Xcs => include_str!("../presets/xcs.toml"),
            Preset::Worlds => include_str!("../presets/worlds.toml"),
        }
    }

    /// The preset's configuration: `thesis` is the Rust types' defaults
    /// ([`ExperimentConfig::thesis`]); every other preset is its data file ([`Preset::text`])
    /// merged over the preset that file names. Read once per process.
    pub fn config(self) -> ExperimentConfig {
        static CONFIGS: [std::sync::OnceLock<ExperimentConfig>; Preset::ALL.len()] =
            [const { std::sync::OnceLock::new() }; Preset::ALL.len()];
        CONFIGS[self as usize]
            .get_or_init(|| match self {
                Preset::Thesis => ExperimentConfig::thesis(),
                _ => ExperimentConfig::from_preset_text(self.text())
                    .unwrap_or_else(|e| panic!("presets/{}.toml (built in): {e}", self.name())),
            })
            .clone()
    }
}

/// Where a config text comes from, which decides what [`ExperimentConfig::from_value`] checks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Source {
    /// A user's text (a file, Python, `dlcs-rs`): a strength-only field set over an XCS slot is
    /// refused (docs/DECISIONS.md R3).
    User,
    /// A built-in preset's data file: the base that check compares with, so not checked (RP1).
    Preset,
}

/// One experiment run's configuration.
// A field a text leaves out is its preset's (`from_value` merges every text over one); serde's
// own default, for a field missing from a stored complete config, is the root's, `thesis`: the
// default preset is itself read through serde, so it cannot be its own fallback.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default = "ExperimentConfig::thesis", deny_unknown_fields)]
pub struct ExperimentConfig {
    /// What each slot senses and how the coordinators are fed.
    pub task: TaskConfig,
    /// What learns (or acts) in each slot, in training and in the test phase.
    pub learners: LearnerConfigs,
    /// The classifier system of each slot (used where `learners.<slot>.kind = "lcs"`).
    pub lcs: LcsConfigs,
    pub world: WorldConfig,
    pub schedule: ScheduleConfig,
    pub reward: RewardConfig,
    /// L1 is also judged on its flag (bit 1 = target type), DESIGN B6; off by default.
    pub l1_flag_required: bool,
    pub recording: RecordingConfig,
    pub controller: ControllerKind,
    /// The environment the run drives: the robot (default; every section above) or one of
    /// lcs-core's benchmark tasks (a maze, the multiplexer) with its own learner
    /// ([`crate::trials`]).
    pub environment: crate::trials::EnvironmentConfig,
}

impl Default for ExperimentConfig {
    fn default() -> Self {
        Preset::Default.config()
    }
}

/// Largest moving window (the ring holds one byte per metric and iteration).
pub const MAX_WINDOW: usize = 1 << 20;

/// Largest trajectory, in iterations (about 50 bytes each).
pub const MAX_TRAJECTORY: usize = 1_000_000;

impl ExperimentConfig {
    /// The `thesis` preset (see [`Preset::Thesis`]).
    pub fn thesis() -> ExperimentConfig {
        ExperimentConfig {
            task: TaskConfig::THESIS,
            learners: LearnerConfigs::default(),
            lcs: LcsConfigs::default(),
            world: WorldConfig::default(),
            schedule: ScheduleConfig::default(),
            reward: RewardConfig::default(),
            l1_flag_required: false,
            recording: RecordingConfig::default(),
            controller: ControllerKind::Dlcs,
            environment: crate::trials::EnvironmentConfig::default(),
        }
    }

    /// The `strength` preset (see [`Preset::Strength`]; `presets/strength.toml`).
    pub fn strength() -> ExperimentConfig {
        Preset::Strength.config()
    }

    /// The `xcs` preset (see [`Preset::Xcs`]; `presets/xcs.toml`; docs/DECISIONS.md X7 has what
    /// was measured).
    pub fn xcs() -> ExperimentConfig {
        Preset::Xcs.config()
    }

    /// A built-in preset's data file: its `preset` (the base it names) merged with the rest, read
    /// as a user's text is but for the strength-only check (docs/DECISIONS.md R3), which a
    /// preset, being the base that check compares with, does not need.
    fn from_preset_text(text: &str) -> Result<Self, Error> {
        Self::from_value(toml_value(text)?, "TOML", Source::Preset)
    }

    /// Parse JSON given over the defaults (see the module docs), then validate.
    pub fn from_json_str(text: &str) -> Result<Self, Error> {
        let value: Value = serde_json::from_str(text).map_err(|e| Error::Parse {
            format: "JSON",
            message: e.to_string(),
        })?;
        Self::from_value(value, "JSON", Source::User)
    }

    /// Parse TOML given over the defaults, then validate.
    pub fn from_toml_str(text: &str) -> Result<Self, Error> {
        Self::from_value(toml_value(text)?, "TOML", Source::User)
    }

    /// Read a `.json` or `.toml` file (by extension; anything else is read as TOML).
    pub fn from_path(path: impl AsRef<std::path::Path>) -> Result<Self, Error> {
        let path = path.as_ref();
        // The error names the file: a directory, a binary (not UTF-8) or a missing file.
        let text = std::fs::read_to_string(path).map_err(|e| {
            Error::Io(std::io::Error::new(
                e.kind(),
                format!("config file {}: {e}", path.display()),
            ))
        })?;
        if path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("json"))
        {
            Self::from_json_str(&text)
        } else {
            Self::from_toml_str(&text)
        }
    }

    /// `value` merged over the preset it names, read as `source` says.
    fn from_value(mut value: Value, format: &'static str, source: Source) -> Result<Self, Error> {
        let preset = take_preset(&mut value)?;
        let mut merged = serde_json::to_value(preset.config()).expect("the preset serialises");
        let given = value.clone();
        let preset_value = merged.clone();
        merge(&mut merged, value);
        // `environment` is replaced wholesale when its kind changes (`merge`), so a partial
        // `environment.lcs` would meet lcs-core's defaults instead of the environment's XCS:
        // merge it over those explicitly.
        if let Some(lcs) = merged.pointer_mut("/environment/lcs") {
            let mut base = serde_json::to_value(crate::trials::EnvironmentConfig::default().lcs)
                .expect("the default learner serialises");
            merge(&mut base, lcs.take());
            *lcs = base;
        }
        // The path names the field of a wrong type or an unknown key (`lcs.l1.population`).
        // Every kind-tagged section refuses keys its kind does not have, the parameterless
        // kinds too (`{kind = "standard", kapa_b = 3}`; docs/DECISIONS.md R2).
        let base = merged.clone();
        let mut config: ExperimentConfig =
            lcs_core::field_path::deserialize(merged).map_err(|(path, e)| Error::Parse {
                format,
                message: format!(
                    "field '{path}': {e}{}",
                    kept_kind_hint(&given, &base, &path, &e)
                ),
            })?;
        // A strength-only field the text sets over an XCS slot is read by nothing: refused by
        // name (docs/DECISIONS.md R3). The base is what the text was merged over.
        if source == Source::User {
            let null = Value::Null;
            for id in LcsId::ALL {
                let pointer = format!("/lcs/{}", id.name());
                if let Some(over) = given.pointer(&pointer) {
                    let base = preset_value.pointer(&pointer).unwrap_or(&null);
                    config
                        .lcs
                        .get(id)
                        .refuse_strength_only(over, base, "the slot's")
                        .map_err(|e| lcs_error(&format!("lcs.{}", id.name()), e))?;
                }
            }
            if let Some(over) = given.pointer("/environment/lcs") {
                let base = serde_json::to_value(crate::trials::EnvironmentConfig::default().lcs)
                    .expect("the default learner serialises");
                config
                    .environment
                    .lcs
                    .refuse_strength_only(over, &base, "the environment's")
                    .map_err(|e| lcs_error("environment.lcs", e))?;
            }
        }
        // The slots' shapes are the task's message and output widths. A width some sensor
        // profile gives the slot is refitted (a complete config written under one profile stays
        // loadable under another); any other value is an error.
        for id in LcsId::ALL {
            let c = config.lcs.get(id);
            let lens = TaskConfig::message_lens(id);
            if !lens.contains(&c.condition_len) {
                let (len, _) = LcsConfigs::shape(&config.task, id);
                return Err(Error::config(
                    format!("lcs.{id}.condition_len"),
                    format!(
                        "{}: expected {len} (the width of its message under the task's sensors)",
                        c.condition_len
                    ),
                ));
            }
            if c.action_len != TaskConfig::action_len(id) {
                return Err(Error::config(
                    format!("lcs.{id}.action_len"),
                    format!(
                        "{}: expected {} (the length of its output)",
                        c.action_len,
                        TaskConfig::action_len(id)
                    ),
                ));
            }
        }
        config.lcs.fit_to(&config.task);
        config.environment.check_widths()?;
        config.environment.fit();
        config.validate()?;
        Ok(config)
    }

    /// The config as JSON (complete: every field).
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("config serialises")
    }

    /// Check every field; errors name the full path, e.g. `lcs.l1.ga.p_mut`.
    pub fn validate(&self) -> Result<(), Error> {
        for id in LcsId::ALL {
            let cfg = self.lcs.get(id);
            let prefix = format!("lcs.{}", id.name());
            cfg.validate().map_err(|e| lcs_error(&prefix, e))?;
            let (len, alen) = LcsConfigs::shape(&self.task, id);
            if cfg.condition_len != len {
                return Err(Error::config(
                    format!("{prefix}.condition_len"),
                    format!(
                        "{}: expected {len} (the width of its message under the task's sensors; \
                         `lcs.fit_to(&task)` sets it)",
                        cfg.condition_len
                    ),
                ));
            }
            if cfg.action_len != alen {
                return Err(Error::config(
                    format!("{prefix}.action_len"),
                    format!(
                        "{}: expected {alen} (the length of its output message)",
                        cfg.action_len
                    ),
                ));
            }
        }
        self.learners.validate()?;
        self.environment.validate()?;
        self.world.validate().map_err(world_error)?;
        self.schedule.validate()?;
        for (field, v) in [
            ("reward.r_plus", self.reward.r_plus),
            ("reward.r_minus", self.reward.r_minus),
        ] {
            if !v.is_finite() {
                return Err(Error::config(
                    field,
                    format!("{v}: expected a finite number"),
                ));
            }
        }
        if self.reward.r_plus <= self.reward.r_minus {
            return Err(Error::config(
                "reward.r_plus",
                format!(
                    "{}: expected more than reward.r_minus = {}",
                    self.reward.r_plus, self.reward.r_minus
                ),
            ));
        }
        let rec = &self.recording;
        if rec.curve_stride == 0 {
            return Err(Error::config(
                "recording.curve_stride",
                "0: expected at least 1 iteration",
            ));
        }
        if rec.max_points_per_phase == 0 {
            return Err(Error::config(
                "recording.max_points_per_phase",
                "0: expected at least 1 curve point per phase",
            ));
        }
        if rec.trajectory_iterations == 0 || rec.trajectory_iterations > MAX_TRAJECTORY {
            return Err(Error::config(
                "recording.trajectory_iterations",
                format!(
                    "{}: expected 1..={MAX_TRAJECTORY} iterations (the trajectory is kept in memory)",
                    rec.trajectory_iterations
                ),
            ));
        }
        if rec.window == 0 || rec.window > MAX_WINDOW {
            return Err(Error::config(
                "recording.window",
                format!("{}: expected 1..={MAX_WINDOW} iterations", rec.window),
            ));
        }
        Ok(())
    }
}

/// A TOML text as the JSON value the config readers merge.
fn toml_value(text: &str) -> Result<Value, Error> {
    let table: toml::Table = toml::from_str(text).map_err(|e| Error::Parse {
        format: "TOML",
        message: e.to_string(),
    })?;
    serde_json::to_value(table).map_err(|e| Error::Parse {
        format: "TOML",
        message: e.to_string(),
    })
}

/// Remove and parse the top-level `preset` key (absent = the default preset).
fn take_preset(value: &mut Value) -> Result<Preset, Error> {
    let Some(v) = value.as_object_mut().and_then(|o| o.remove("preset")) else {
        return Ok(Preset::Default);
    };
    v.as_str().and_then(Preset::from_name).ok_or_else(|| {
        let names: Vec<_> = Preset::ALL
            .iter()
            .map(|p| format!("\"{}\"", p.name()))
            .collect();
        Error::config(
            "preset",
            format!("{v}: expected one of {}", names.join(", ")),
        )
    })
}

/// For a key refused in a kind-tagged section whose `kind` the text did not give (a TOML
/// `[lcs.l1.tax.rule]` holding only `kapa_b = 3.0`): which kind the section kept from the base,
/// so that the error says why the key does not belong there. Empty otherwise.
fn kept_kind_hint(given: &Value, base: &Value, path: &str, message: &str) -> String {
    if !message.contains("unknown field") {
        return String::new();
    }
    // The path names the refused key (`lcs.l1.tax.rule.kapa_b`) or its section; the deepest
    // section on it that has a `kind` in the base but none in the text is the one meant.
    let (mut g, mut b) = (Some(given), Some(base));
    let mut kept = None;
    for key in path.split('.') {
        if let (Some(Value::Object(go)), Some(Value::String(kind))) =
            (g, b.and_then(|b| b.get("kind")))
        {
            kept = (!go.contains_key("kind")).then(|| kind.clone());
        }
        (g, b) = (g.and_then(|v| v.get(key)), b.and_then(|v| v.get(key)));
    }
    if let (Some(Value::Object(go)), Some(Value::String(kind))) = (g, b.and_then(|b| b.get("kind")))
    {
        kept = (!go.contains_key("kind")).then(|| kind.clone());
    }
    match kept {
        Some(kind) => format!(
            " (the text gives no `kind` here, so the section keeps the base config's \
             kind \"{kind}\"; name the kind the field belongs to)"
        ),
        None => String::new(),
    }
}

/// Deep-merge `over` into `base` (kind-tagged objects whose kind changes are replaced
/// wholesale): lcs-core's, the one merge of config texts.
pub use lcs_core::config::merge;

/// Prefix an lcs-core error with the path of its sub-config.
fn lcs_error(prefix: &str, e: lcs_core::Error) -> Error {
    match e {
        lcs_core::Error::Config { field, message } => Error::Config {
            field: format!("{prefix}.{field}"),
            message,
        },
        other => Error::Config {
            field: prefix.to_owned(),
            message: other.to_string(),
        },
    }
}

/// Prefix a sim2d error with `world`.
fn world_error(e: sim2d::Error) -> Error {
    match e {
        sim2d::Error::Config { field, message } => Error::Config {
            field: format!("world.{field}"),
            message,
        },
        sim2d::Error::Layout { item, message } => Error::Config {
            field: format!("world.layout.{item}"),
            message,
        },
        other => Error::Config {
            field: "world".to_owned(),
            message: other.to_string(),
        },
    }
}

/// A sim2d error at run set-up, prefixed like a config error.
pub(crate) fn world_setup_error(e: sim2d::Error) -> Error {
    world_error(e)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thesis_defaults_follow_spec_b22() {
        let c = ExperimentConfig::thesis();
        c.validate().unwrap();
        let sizes: Vec<_> = LcsId::ALL.map(|id| c.lcs.get(id).population).to_vec();
        assert_eq!(sizes, vec![300, 90, 180, 10, 10]);
        for id in LcsId::ALL {
            assert_eq!(
                c.lcs.get(id).ga.trigger,
                lcs_core::ga::GaTrigger::Period { period: 1_000 },
                "{id}"
            );
        }
        assert_eq!((c.lcs.c1.condition_len, c.lcs.c1.action_len), (2, 1));
        assert_eq!((c.lcs.l3.condition_len, c.lcs.l3.action_len), (4, 4));
        assert_eq!(c.schedule.phase_length(), 5_000);
        assert_eq!((c.reward.r_plus, c.reward.r_minus), (1.0, -1.0));
        assert_eq!(c.recording.curve_stride, 10);
        assert_eq!(c.recording.window, 500);
        assert!(!c.l1_flag_required);
        assert_eq!(c.controller, ControllerKind::Dlcs);
    }

    #[test]
    fn xcs_preset_puts_xcs_in_every_slot() {
        let c = ExperimentConfig::from_json_str(r#"{"preset": "xcs"}"#).unwrap();
        assert_eq!(c, ExperimentConfig::xcs());
        assert_eq!(
            c.task,
            TaskConfig {
                sensors: crate::task::SensorProfile::Feasible,
                coordinator_inputs: crate::task::CoordinatorInputs::Sensors,
                ..TaskConfig::THESIS
            }
        );
        for id in LcsId::ALL {
            let lcs_core::Algorithm::Xcs(x) = c.lcs.get(id).algorithm else {
                panic!("{id} is not XCS")
            };
            assert_eq!(x.gamma, 0.0, "{id}");
            assert_eq!(c.learners.get(id).explore_rate, 0.5, "{id}");
            assert_eq!(x.do_ga, id.is_coordinator(), "{id}");
        }
        assert_eq!((c.lcs.l2.condition_len, c.lcs.c1.population), (12, 200));
    }

    #[test]
    fn partial_lcs_config_keeps_its_shape() {
        let c = ExperimentConfig::from_json_str(r#"{"lcs": {"c1": {"population": 20}}}"#).unwrap();
        assert_eq!(c.lcs.c1.population, 20);
        assert_eq!((c.lcs.c1.condition_len, c.lcs.c1.action_len), (2, 1));
        assert_eq!(
            c.lcs.l2.population,
            ExperimentConfig::default().lcs.l2.population
        );
    }

    #[test]
    fn toml_and_json_agree() {
        // The thesis's strength-based slots: `ga` is read there (an XCS slot refuses it, R3).
        let toml = r#"
            preset = "thesis"
            l1_flag_required = true
            controller = "random"
            [schedule]
            profile = "thesis"
            [reward]
            kind = "enhanced"
            [world]
            p_danger = 0.05
            [lcs.l2.ga]
            p_mut = 0.05
        "#;
        let json = r#"{"preset": "thesis", "l1_flag_required": true, "controller": "random",
            "schedule": {"profile": "thesis"}, "reward": {"kind": "enhanced"},
            "world": {"p_danger": 0.05}, "lcs": {"l2": {"ga": {"p_mut": 0.05}}}}"#;
        let a = ExperimentConfig::from_toml_str(toml).unwrap();
        let b = ExperimentConfig::from_json_str(json).unwrap();
        assert_eq!(a, b);
        assert_eq!(a.schedule.phase_length(), 1_500);
        assert_eq!(a.reward.kind, RewardKind::Enhanced);
        assert_eq!(a.lcs.l2.ga.p_mut, 0.05);
        assert_eq!(a.lcs.l1.ga.p_mut, LcsConfig::default().ga.p_mut);
    }

    #[test]
    fn misspelt_keys_are_rejected() {
        let e = ExperimentConfig::from_json_str(r#"{"world": {"p_dagner": 0.1}}"#).unwrap_err();
        assert!(e.to_string().contains("p_dagner"), "{e}");
        let e = ExperimentConfig::from_toml_str("[recordin]\nwindow = 3").unwrap_err();
        assert!(e.to_string().contains("recordin"), "{e}");
    }

    /// A key beside a parameterless kind, with and without `kind` in the text, is refused by
    /// name in JSON and TOML (issue 21; docs/DECISIONS.md R2).
    #[test]
    fn keys_beside_a_parameterless_kind_are_refused() {
        for text in [
            r#"{"lcs": {"l1": {"tax": {"rule": {"kind": "standard", "kapa_b": 3.0}}}}}"#,
            r#"{"preset": "thesis", "lcs": {"l1": {"tax": {"rule": {"kapa_b": 3.0}}}}}"#,
        ] {
            let e = ExperimentConfig::from_json_str(text)
                .unwrap_err()
                .to_string();
            assert!(e.contains("field 'lcs.l1.tax.rule.kapa_b'"), "{e}");
            assert!(e.contains("unknown field `kapa_b`"), "{e}");
        }
        let e = ExperimentConfig::from_toml_str("[lcs.l1.tax.rule]\nkapa_b = 3.0\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("field 'lcs.l1.tax.rule.kapa_b': unknown field `kapa_b`")
                && e.contains("keeps the base config's kind \"standard\""),
            "{e}"
        );
        let e = ExperimentConfig::from_toml_str(
            "[lcs.l1.tax.rule]\nkind = \"standard\"\nkapa_b = 3.0\n",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("unknown field `kapa_b`"), "{e}");
        assert!(!e.contains("keeps the base"), "kind given: {e}");
        // Every parameterless kind of every tagged section, and the kinds with parameters.
        for (section, kind) in [
            ("auction.rule", "standard"),
            ("auction.rule", "specificity"),
            ("auction.rule", "necessity"),
            ("auction.selection", "max"),
            ("payment.rule", "gated"),
            ("covering", "none"),
            ("covering", "cover_effector"),
            ("ga.trigger", "never"),
            ("ga.scope", "match_set"),
            ("ga.crossover", "uniform"),
            ("ga.child_strength", "population_mean"),
            ("oscillation", "off"),
            ("tax.rule", "enhanced"),
            ("ga.trigger", "period"),
        ] {
            let mut v = serde_json::json!({"kind": kind, "typo": 1});
            for key in section.rsplit('.') {
                v = serde_json::json!({ key: v });
            }
            let text = serde_json::json!({"preset": "thesis", "lcs": {"l2": v}}).to_string();
            let e = ExperimentConfig::from_json_str(&text)
                .unwrap_err()
                .to_string();
            assert!(
                e.contains(&format!("field 'lcs.l2.{section}.typo'")) && e.contains("`typo`"),
                "{section} {kind}: {e}"
            );
        }
        let e = ExperimentConfig::from_json_str(
            r#"{"schedule": {"worlds": {"kind": "fixed", "per": "run"}}}"#,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("schedule.worlds") && e.contains("`per`"), "{e}");
        for (algorithm, fields) in [
            (r#"{"kind": "strength", "beta": 0.2}"#, "beta"),
            (r#"{"kind": "xcs", "bid_tax": 0.5}"#, "bid_tax"),
            (
                r#"{"kind": "xcs", "selection": {"kind": "roulette", "tau": 0.4}}"#,
                "tau",
            ),
        ] {
            let text = format!(r#"{{"lcs": {{"c1": {{"algorithm": {algorithm}}}}}}}"#);
            let e = ExperimentConfig::from_json_str(&text)
                .unwrap_err()
                .to_string();
            assert!(
                e.contains("field 'lcs.c1.algorithm") && e.contains(&format!("`{fields}`")),
                "{e}"
            );
        }
    }

    /// A strength-only field the text sets over an XCS slot is refused with its path and why;
    /// the same over a strength slot, a complete config (which repeats the preset's values)
    /// and XCS's own fields are accepted (docs/DECISIONS.md R3).
    #[test]
    fn strength_only_fields_over_an_xcs_slot_are_refused() {
        let default = ExperimentConfig::default();
        assert!(matches!(
            default.lcs.l1.algorithm,
            lcs_core::Algorithm::Xcs(_)
        ));
        for (text, field) in [
            (
                r#"{"lcs": {"l1": {"tax": {"bid_tax": 0.5}}}}"#,
                "lcs.l1.tax.bid_tax",
            ),
            (
                r#"{"lcs": {"l1": {"strength_min": -1.0}}}"#,
                "lcs.l1.strength_min",
            ),
            (
                r#"{"lcs": {"l1": {"auction": {"bid_sigma": 0.2}}}}"#,
                "lcs.l1.auction.bid_sigma",
            ),
            (
                r#"{"lcs": {"l1": {"payment": {"across_problems": true}}}}"#,
                "lcs.l1.payment.across_problems",
            ),
            (
                r#"{"lcs": {"l1": {"covering": {"kind": "none"}}}}"#,
                "lcs.l1.covering.kind",
            ),
            (
                r#"{"lcs": {"l1": {"oscillation": {"kind": "mutespec"}}}}"#,
                "lcs.l1.oscillation.kind",
            ),
            // A slot made XCS by the text itself.
            (
                r#"{"preset": "thesis", "lcs": {"l2": {"algorithm": {"kind": "xcs"}, "ga": {"p_mut": 0.5}}}}"#,
                "lcs.l2.ga.p_mut",
            ),
            (
                r#"{"environment": {"kind": "multiplexer", "lcs": {"tax": {"bid_tax": 0.5}}}}"#,
                "environment.lcs.tax.bid_tax",
            ),
        ] {
            let e = ExperimentConfig::from_json_str(text)
                .unwrap_err()
                .to_string();
            assert!(
                e.contains(&format!("config field '{field}'"))
                    && e.contains("algorithm is xcs")
                    && e.contains("kind = \"strength\""),
                "{text}: {e}"
            );
        }
        let e = ExperimentConfig::from_toml_str("[lcs.l1.tax]\nbid_tax = 0.5\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("'lcs.l1.tax.bid_tax' = 0.5: the slot's algorithm is xcs, which has no bid or life tax"),
            "{e}"
        );
        // Over a strength slot the same field is read, and accepted.
        let c = ExperimentConfig::from_json_str(
            r#"{"preset": "thesis", "lcs": {"l1": {"tax": {"bid_tax": 0.5}}}}"#,
        )
        .unwrap();
        assert_eq!(c.lcs.l1.tax.bid_tax, 0.5);
        // A complete config of every preset reads back (its strength-only values are the
        // preset's own), and the XCS slot's own fields are still set freely.
        for preset in Preset::ALL {
            let c = preset.config();
            let mut v: Value = serde_json::from_str(&c.to_json()).unwrap();
            v["preset"] = serde_json::to_value(preset).unwrap();
            assert_eq!(ExperimentConfig::from_json_str(&v.to_string()).unwrap(), c);
        }
        let c = ExperimentConfig::from_json_str(
            r#"{"lcs": {"l1": {"population": 200, "p_general": 0.4, "algorithm": {"kind": "xcs", "beta": 0.1}}}}"#,
        )
        .unwrap();
        assert_eq!(c.lcs.l1.population, 200);
    }

    /// The parameterless kinds still read and write as `{"kind": "..."}` alone.
    #[test]
    fn parameterless_kinds_keep_their_text() {
        let c = ExperimentConfig::thesis();
        let v: Value = serde_json::from_str(&c.to_json()).unwrap();
        assert_eq!(
            v["lcs"]["l1"]["tax"]["rule"],
            serde_json::json!({"kind": "standard"})
        );
        assert_eq!(
            v["lcs"]["l1"]["covering"],
            serde_json::json!({"kind": "none"})
        );
        assert_eq!(
            v["lcs"]["l1"]["algorithm"],
            serde_json::json!({"kind": "strength"})
        );
    }

    #[test]
    fn sub_config_errors_carry_their_path() {
        let e = ExperimentConfig::from_json_str(
            r#"{"preset": "thesis", "lcs": {"l1": {"ga": {"p_mut": 1.5}}}}"#,
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "config field 'lcs.l1.ga.p_mut' = 1.5: expected a probability in [0, 1]"
        );
        let e = ExperimentConfig::from_json_str(r#"{"world": {"p_danger": 2}}"#).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("config field 'world.p_danger' = 2"),
            "{e}"
        );
        let e = ExperimentConfig::from_json_str(r#"{"lcs": {"c2": {"condition_len": 3}}}"#)
            .unwrap_err();
        assert!(
            e.to_string()
                .contains("'lcs.c2.condition_len' = 3: expected 2 (the width of its message"),
            "{e}"
        );
        let e =
            ExperimentConfig::from_json_str(r#"{"recording": {"curve_stride": 0}}"#).unwrap_err();
        assert!(e.to_string().contains("recording.curve_stride"), "{e}");
        let e = ExperimentConfig::from_json_str(r#"{"reward": {"r_plus": -2}}"#).unwrap_err();
        assert!(e.to_string().contains("reward.r_plus"), "{e}");
    }

    #[test]
    fn changing_a_tagged_kind_drops_the_old_variant_fields() {
        let mut base = serde_json::json!({"t": {"kind": "period", "period": 100}, "x": 1});
        merge(&mut base, serde_json::json!({"t": {"kind": "never"}}));
        assert_eq!(base, serde_json::json!({"t": {"kind": "never"}, "x": 1}));
        merge(
            &mut base,
            serde_json::json!({"t": {"kind": "never", "y": 2}}),
        );
        assert_eq!(base["t"]["y"], 2);
    }

    #[test]
    fn json_round_trip_is_lossless() {
        let c = ExperimentConfig::from_json_str(r#"{"schedule": {"phase_length": 123}}"#).unwrap();
        assert_eq!(ExperimentConfig::from_json_str(&c.to_json()).unwrap(), c);
    }
}
