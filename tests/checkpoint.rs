//! Checkpoint and resume (issue #6): bit-identical resume from bytes and from files at cuts
//! inside every phase and on every phase boundary (staged, holistic, random baseline, every
//! strategy kind the LCS config schema knows), typed errors for bad files, rotation, the golden
//! file of format version 1, and the long-horizon bounds (curves, trajectory, populations).

use std::path::Path;

use dlcs::checkpoint::{self, FORMAT_VERSION};
use dlcs::config::ControllerKind;
use dlcs::schedule::ScheduleKind;
use dlcs::{Error, Experiment, ExperimentConfig, LcsId, Metric, Phase};
use serde_json::{Value, json};

/// Every byte of the state: curves, summary, trajectory, rules, RNGs, ring buffers.
fn state(e: &Experiment) -> Vec<u8> {
    postcard::to_stdvec(e).unwrap()
}

fn enc<T: serde::Serialize>(v: &T) -> Vec<u8> {
    postcard::to_stdvec(v).unwrap()
}

/// What a user reads, compared bitwise (curves and summaries hold NaN), then the whole state.
fn assert_same_results(a: &Experiment, b: &Experiment, what: &str) {
    assert_eq!(enc(a.curves()), enc(b.curves()), "{what}: curves differ");
    assert_eq!(
        enc(&a.summary()),
        enc(&b.summary()),
        "{what}: summary differs"
    );
    assert_eq!(
        enc(a.trajectory()),
        enc(b.trajectory()),
        "{what}: trajectory differs"
    );
    for id in LcsId::ALL {
        assert_eq!(a.rules(id), b.rules(id), "{what}: rules of {id:?} differ");
    }
    assert!(state(a) == state(b), "{what}: the full states differ");
}

/// Run `2n` iterations in one go, and `n`, checkpoint, resume (from bytes and from a file), `n`
/// more; all three must agree on every byte, and again after running to the end.
fn check_resume(config: &ExperimentConfig, seed: u64, n: u64, dir: &Path) {
    let what = format!("cut at {n}");
    let mut whole = Experiment::new(config.clone(), seed).unwrap();
    whole.run(2 * n);

    let mut first = Experiment::new(config.clone(), seed).unwrap();
    assert_eq!(first.run(n), n, "{what}: the cut lies beyond the schedule");
    let bytes = first.to_checkpoint_bytes();
    let path = dir.join(format!("cut-{n}.dlcs"));
    first.save(&path).unwrap();

    let mut from_bytes = Experiment::from_checkpoint_bytes(&bytes).unwrap();
    let mut from_file = Experiment::load(&path).unwrap();
    assert!(
        state(&from_bytes) == state(&first),
        "{what}: bytes do not round-trip"
    );
    assert!(
        state(&from_file) == state(&first),
        "{what}: the file does not round-trip"
    );
    for resumed in [&mut from_bytes, &mut from_file] {
        resumed.run(n);
        assert_same_results(resumed, &whole, &what);
    }
    whole.run_to_end();
    for resumed in [&mut from_bytes, &mut from_file] {
        resumed.run_to_end();
        assert_same_results(resumed, &whole, &format!("{what}, at the end"));
    }
}

/// Cuts inside every phase (at a third of it) and exactly on every phase boundary.
fn cuts(exp: &Experiment) -> Vec<u64> {
    let mut cuts = Vec::new();
    let mut start = 0;
    for plan in exp.plans() {
        cuts.push(start + plan.length / 3 + 1);
        start += plan.length;
        cuts.push(start);
    }
    cuts.pop(); // the end of the schedule: nothing left to resume
    cuts
}

fn short(phase_length: u64) -> ExperimentConfig {
    let mut c = ExperimentConfig::default();
    c.schedule.phase_length = Some(phase_length);
    c.recording.trajectory_iterations = 40;
    c
}

fn check_every_cut(config: &ExperimentConfig, seed: u64) {
    let dir = tempfile::tempdir().unwrap();
    let probe = Experiment::new(config.clone(), seed).unwrap();
    let cuts = cuts(&probe);
    assert!(cuts.len() >= 3);
    for n in cuts {
        check_resume(config, seed, n, dir.path());
    }
}

#[test]
fn staged_resume_is_bit_identical_inside_and_between_every_phase() {
    let config = short(90);
    let probe = Experiment::new(config.clone(), 11).unwrap();
    // Six phases: a cut inside each and on each of the five inner boundaries.
    assert_eq!(cuts(&probe).len(), 11);
    check_every_cut(&config, 11);
}

#[test]
fn resume_with_a_new_world_per_episode_is_bit_identical() {
    // Episodes of 40 iterations in 90-iteration phases: cuts inside an episode, on an episode's
    // last iteration and on its first, and on every phase boundary (docs/DECISIONS.md W9).
    let mut config = short(90);
    config.schedule.worlds =
        serde_json::from_str(r#"{"kind": "generated", "per": "episode", "episode_length": 40}"#)
            .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let probe = Experiment::new(config.clone(), 13).unwrap();
    let mut cuts = cuts(&probe);
    cuts.extend([40, 41, 90 + 80, 90 + 81, 3 * 90 + 55]);
    for n in cuts {
        check_resume(&config, 13, n, dir.path());
    }
}

#[test]
fn holistic_resume_is_bit_identical() {
    let mut config = short(60);
    config.schedule.kind = ScheduleKind::Holistic;
    check_every_cut(&config, 12);
}

#[test]
fn random_baseline_resume_is_bit_identical() {
    let mut config = short(60);
    config.controller = ControllerKind::Random;
    check_every_cut(&config, 13);
}

// ---- every strategy kind -------------------------------------------------------------------

/// Per-LCS strategy keys (docs/INTERFACES.md, the enhancements table), as JSON paths.
const STRATEGY_KEYS: [&[&str]; 7] = [
    &["tax", "rule"],
    &["payment", "rule"],
    &["ga", "trigger"],
    &["ga", "scope"],
    &["covering"],
    &["oscillation"],
    &["auction", "rule"],
];

/// Parameters given with a kind (DESIGN defaults, a short GA period so that the GA runs in short
/// phases); a kind not listed is tried with its defaults alone.
fn params(kind: &str) -> Value {
    match kind {
        "period" => json!({"period": 25}),
        "steady_state" | "steady_state_analytic" => json!({"window": 20, "eps_strength": 0.01,
            "eps_bid": 0.05, "t_min": 20, "t_max": 60}),
        "enhanced" => json!({"kappa_b": 5.0, "lambda_rho": 0.2, "kappa_l": 9.0, "tau_idle": 100}),
        "random" => json!({"p_dont_care": 0.33}),
        "mutespec" => json!({"window": 10, "n_min": 6, "theta": 0.25, "repair": true}),
        "effective_bid_bias" => json!({"power": 2.0, "br_min": 0.05}),
        "variance_sensitive" => json!({"beta_v": 0.1, "beta_sigma": 1.35}),
        "subset_priority" => json!({"theta": 0.5, "w_min": 5, "recent": 100,
            "reward_ratio": 0.7}),
        _ => json!({}),
    }
}

/// Variants beyond one per kind, used when they parse (optional trigger fields).
fn extras(key: &[&str]) -> Vec<Value> {
    match key {
        ["covering"] => vec![json!({"kind": "random", "weak_match_phi": 0.5})],
        _ => Vec::new(),
    }
}

/// `{"lcs": {"l1": {key...: value}}}` with extra top-level fields.
fn lcs_json(id: LcsId, sets: &[(&[&str], Value)]) -> Value {
    let mut lcs = json!({});
    for (key, value) in sets {
        let mut slot = &mut lcs;
        for part in *key {
            slot = slot
                .as_object_mut()
                .unwrap()
                .entry(part.to_string())
                .or_insert(json!({}));
        }
        *slot = value.clone();
    }
    // The thesis's strength-based slots, which read these strategies (an XCS slot of the
    // default preset refuses them, docs/DECISIONS.md R3).
    json!({"preset": "thesis", "lcs": {id.name(): lcs}})
}

fn parse(v: &Value) -> Result<ExperimentConfig, Error> {
    ExperimentConfig::from_json_str(&v.to_string())
}

/// The backquoted names after "expected" in a serde "unknown variant" message.
fn expected_variants(message: &str) -> Option<Vec<String>> {
    let (_, rest) = message.split_once("unknown variant `__probe__`, expected")?;
    Some(
        rest.split('`')
            .skip(1)
            .step_by(2)
            .map(str::to_owned)
            .collect(),
    )
}

/// The values of `key` that parse: one per kind of the schema (found by probing with an unknown
/// kind), plus the extras that parse; `None` when the key does not exist yet.
fn strategy_values(key: &[&str]) -> Option<Vec<Value>> {
    for (probe, tagged) in [
        (json!({"kind": "__probe__"}), true),
        (json!("__probe__"), false),
    ] {
        let e = parse(&lcs_json(LcsId::L1, &[(key, probe)])).unwrap_err();
        let message = e.to_string();
        if message.contains("unknown field") {
            return None;
        }
        let Some(kinds) = expected_variants(&message) else {
            continue;
        };
        let mut values = Vec::new();
        for kind in kinds {
            let value = if tagged {
                let mut with = params(&kind);
                with["kind"] = json!(kind);
                let bare = json!({"kind": kind});
                [with, bare]
                    .into_iter()
                    .find(|v| parse(&lcs_json(LcsId::L1, &[(key, v.clone())])).is_ok())
            } else {
                Some(json!(kind))
                    .filter(|v| parse(&lcs_json(LcsId::L1, &[(key, v.clone())])).is_ok())
            };
            let value = value.unwrap_or_else(|| {
                panic!("{key:?} = {kind} parses neither bare nor with params(): extend params()")
            });
            values.push(value);
        }
        values.extend(
            extras(key)
                .into_iter()
                .filter(|v| parse(&lcs_json(LcsId::L1, &[(key, v.clone())])).is_ok()),
        );
        return Some(values);
    }
    panic!("{key:?}: neither a kind-tagged nor a plain enum (probe messages changed?)")
}

#[test]
fn resume_is_bit_identical_with_every_strategy_kind() {
    let keys: Vec<(&[&str], Vec<Value>)> = STRATEGY_KEYS
        .iter()
        .filter_map(|&k| strategy_values(k).map(|v| (k, v)))
        .collect();
    // The standard system's keys exist from the start.
    let present: Vec<_> = keys.iter().map(|(k, _)| k.join(".")).collect();
    for k in [
        "tax.rule",
        "payment.rule",
        "ga.trigger",
        "covering",
        "auction.rule",
    ] {
        assert!(present.iter().any(|p| p == k), "{k} missing: {present:?}");
    }
    let kinds: usize = keys.iter().map(|(_, v)| v.len()).sum();
    eprintln!("strategy kinds enabled: {kinds} over {present:?}");

    // Spread the values over the five LCSs of as many configs as the longest list needs, so
    // that every value runs in some LCS.
    let widest = keys.iter().map(|(_, v)| v.len()).max().unwrap();
    let n_configs = widest.div_ceil(LcsId::ALL.len());
    let mut ga_calls = 0;
    for j in 0..n_configs {
        let mut over = json!({
            "preset": "thesis",
            "schedule": {"phase_length": 120, "test_learning": true},
            "reward": {"kind": "enhanced"},
            "l1_flag_required": true,
            "recording": {"trajectory_iterations": 40},
            "lcs": {},
        });
        for (k, id) in LcsId::ALL.into_iter().enumerate() {
            let sets: Vec<(&[&str], Value)> = keys
                .iter()
                .map(|(key, values)| (*key, values[(j * 5 + k) % values.len()].clone()))
                .collect();
            let one = lcs_json(id, &sets);
            over["lcs"][id.name()] = one["lcs"][id.name()].clone();
        }
        let config = parse(&over).unwrap_or_else(|e| panic!("config {j}: {e}\n{over:#}"));
        check_every_cut(&config, 20 + j as u64);
        let mut e = Experiment::new(config, 20 + j as u64).unwrap();
        e.run_to_end();
        ga_calls += e
            .summary()
            .phases
            .iter()
            .map(|p| p.events.ga_calls.iter().sum::<u64>())
            .sum::<u64>();
    }
    assert!(
        ga_calls > 0,
        "the GA never ran: the test exercises too little"
    );
}

// ---- bad files -----------------------------------------------------------------------------

fn tiny() -> ExperimentConfig {
    ExperimentConfig::from_json_str(
        r#"{"preset": "thesis", "schedule": {"phase_length": 20},
            "recording": {"window": 5, "trajectory_iterations": 10},
            "lcs": {"l1": {"population": 8}, "l2": {"population": 6}, "l3": {"population": 6},
                    "c1": {"population": 4}, "c2": {"population": 4}}}"#,
    )
    .unwrap()
}

fn checkpoint_message(e: Error, path: &Path) -> String {
    match e {
        Error::Checkpoint {
            path: Some(p),
            message,
        } => {
            assert_eq!(p, path);
            message
        }
        other => panic!("expected a checkpoint error, got {other:?}"),
    }
}

/// Load `bytes` written to a file; the error message, and a check that the file is untouched.
fn load_bad(dir: &Path, name: &str, bytes: &[u8]) -> String {
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    let modified = std::fs::metadata(&path).unwrap().modified().unwrap();
    let e = Experiment::load(&path).unwrap_err();
    let display = e.to_string();
    let message = checkpoint_message(e, &path);
    assert_eq!(display, format!("checkpoint {}: {message}", path.display()));
    assert_eq!(
        std::fs::read(&path).unwrap(),
        bytes,
        "load changed the file"
    );
    assert_eq!(
        std::fs::metadata(&path).unwrap().modified().unwrap(),
        modified
    );
    let from_bytes = Experiment::from_checkpoint_bytes(bytes).unwrap_err();
    assert_eq!(
        from_bytes.to_string(),
        format!("checkpoint <bytes>: {message}")
    );
    message
}

#[test]
fn bad_files_give_typed_errors_and_stay_untouched() {
    let dir = tempfile::tempdir().unwrap();
    let mut e = Experiment::new(tiny(), 3).unwrap();
    e.run(30);
    let good = e.to_checkpoint_bytes();

    // Truncated anywhere: inside the header, inside the payload, empty.
    for n in [0, 3, 5, 9, 20, good.len() / 2, good.len() - 1] {
        let m = load_bad(dir.path(), "cut.dlcs", &good[..n]);
        assert!(m.starts_with("truncated"), "{n}: {m}");
    }
    // A flipped payload byte.
    let mut bad = good.clone();
    let i = good.len() - 40;
    bad[i] ^= 0x10;
    let m = load_bad(dir.path(), "flipped.dlcs", &bad);
    assert_eq!(m, "checksum mismatch: the file is corrupted");
    // Trailing garbage.
    let mut long = good.clone();
    long.extend_from_slice(b"xyz");
    let m = load_bad(dir.path(), "long.dlcs", &long);
    assert!(m.starts_with("3 unexpected bytes after the"), "{m}");
    // Another file type.
    let m = load_bad(dir.path(), "zip.dlcs", b"PK\x03\x04 not a checkpoint");
    assert!(m.starts_with("not a dlcs checkpoint"), "{m}");
    // A newer format.
    let mut newer = good.clone();
    let next = FORMAT_VERSION + 1;
    newer[4..6].copy_from_slice(&next.to_le_bytes());
    let v = checkpoint::CRATE_VERSION;
    let m = load_bad(dir.path(), "newer.dlcs", &newer);
    assert_eq!(
        m,
        format!(
            "written by format version {next} (dlcs {v}), this build reads up to \
             {FORMAT_VERSION} (dlcs {v})"
        )
    );
    // A missing file names the path too.
    let missing = dir.path().join("missing.dlcs");
    let m = checkpoint_message(Experiment::load(&missing).unwrap_err(), &missing);
    assert!(m.starts_with("cannot read"), "{m}");
    // The good bytes still load.
    let back = Experiment::from_checkpoint_bytes(&good).unwrap();
    assert_eq!(back.iterations(), 30);
}

#[test]
fn save_replaces_atomically_and_leaves_no_temporary_files() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.dlcs");
    let mut e = Experiment::new(tiny(), 4).unwrap();
    e.run(10);
    e.save(&path).unwrap();
    e.run(15);
    e.save(&path).unwrap();
    assert_eq!(Experiment::load(&path).unwrap().iterations(), 25);
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|d| d.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(names, ["run.dlcs"]);
    let header = checkpoint::inspect(&path).unwrap();
    assert_eq!(header.format_version, FORMAT_VERSION);
    assert_eq!(header.crate_version, checkpoint::CRATE_VERSION);
    // A directory that does not exist: a typed error naming the path, nothing written.
    let nowhere = dir.path().join("no/such/dir/run.dlcs");
    let m = checkpoint_message(e.save(&nowhere).unwrap_err(), &nowhere);
    assert!(m.starts_with("cannot create a temporary file"), "{m}");
}

#[test]
fn rotation_keeps_the_newest_checkpoints() {
    let dir = tempfile::tempdir().unwrap();
    let ckpts = dir.path().join("ckpts");
    assert_eq!(checkpoint::latest(&ckpts).unwrap(), None);
    let mut e = Experiment::new(tiny(), 5).unwrap();
    std::fs::create_dir_all(&ckpts).unwrap();
    std::fs::write(ckpts.join("notes.txt"), "not a checkpoint").unwrap();
    std::fs::write(ckpts.join("ckpt-x.dlcs"), "not rotated").unwrap();
    let mut written = Vec::new();
    for _ in 0..4 {
        e.run(7);
        written.push(checkpoint::save_rotating(&e, &ckpts, 2).unwrap());
    }
    let kept: Vec<u64> = checkpoint::list(&ckpts)
        .unwrap()
        .into_iter()
        .map(|(n, _)| n)
        .collect();
    assert_eq!(kept, [21, 28]);
    assert_eq!(written[3], ckpts.join("ckpt-000000000028.dlcs"));
    let latest = checkpoint::latest(&ckpts).unwrap().unwrap();
    assert_eq!(Experiment::load(latest).unwrap().iterations(), 28);
    assert!(ckpts.join("notes.txt").exists() && ckpts.join("ckpt-x.dlcs").exists());
    assert!(checkpoint::save_rotating(&e, &ckpts, 0).is_err());
}

// ---- golden file ---------------------------------------------------------------------------

const GOLDEN: &str = "tests/data/tiny-v4.dlcs";
/// A checkpoint of format version 3 (before the judge and `Experiment::test_start`).
const GOLDEN_V3: &str = "tests/data/tiny-v3.dlcs";
/// A checkpoint of format version 2 (the robot's `Experiment` without the `Run` wrapper of
/// version 3).
const GOLDEN_V2: &str = "tests/data/tiny-v2.dlcs";
/// A checkpoint of the first format, from before the task seam.
const GOLDEN_V1: &str = "tests/data/tiny-v1.dlcs";
const GOLDEN_SEED: u64 = 2024;
const GOLDEN_ITERATIONS: u64 = 50;

/// Checkpoints of the formats before 4 (1: before the task seam; 2: the robot's `Experiment`
/// alone; 3: before the judge and the test start) are refused with a message naming both
/// versions, and the files are left as they were.
#[test]
fn checkpoints_of_older_format_versions_are_refused_clearly() {
    for (file, version) in [(GOLDEN_V1, 1), (GOLDEN_V2, 2), (GOLDEN_V3, 3)] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(file);
        let before = std::fs::read(&path).unwrap();
        let e = Experiment::load(&path).unwrap_err().to_string();
        let name = Path::new(file).file_name().unwrap().to_str().unwrap();
        assert!(
            e.contains(name)
                && e.contains(&format!("format version {version}"))
                && e.contains(&format!("reads versions 4 to {FORMAT_VERSION}")),
            "{e}"
        );
        assert_eq!(std::fs::read(&path).unwrap(), before);
    }
}

/// A checkpoint of the current format version committed to the repository. If this fails after a change
/// to any serialised state (dlcs, lcs-core or sim2d), the format changed: bump
/// `checkpoint::FORMAT_VERSION` (and `MIN_FORMAT_VERSION` unless you write a migration), then
/// regenerate the file with `DLCS_BLESS=1 cargo test -p dlcs --test checkpoint golden` and
/// rename it after the new version.
#[test]
fn golden_checkpoint_of_the_current_format_version_loads() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(GOLDEN);
    if std::env::var_os("DLCS_BLESS").is_some() {
        let mut e = Experiment::new(tiny(), GOLDEN_SEED).unwrap();
        e.run(GOLDEN_ITERATIONS);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        e.save(&path).unwrap();
    }
    let header = checkpoint::inspect(&path).unwrap();
    assert_eq!(
        header.format_version, FORMAT_VERSION,
        "FORMAT_VERSION was bumped: regenerate the golden file (see this test's docs)"
    );
    let golden = std::fs::read(&path).unwrap();
    let mut e = Experiment::load(&path).unwrap_or_else(|e| {
        panic!("{e}\nthe checkpoint format changed without a version bump (see this test's docs)")
    });
    // The decoded state is the one that was saved: position, populations, recordings.
    assert_eq!(e.seed(), GOLDEN_SEED);
    assert_eq!(e.iterations(), GOLDEN_ITERATIONS);
    assert_eq!((e.phase(), e.phase_t()), (Some(Phase::A3), 10));
    let sizes: Vec<_> = LcsId::ALL.map(|id| e.rules(id).len()).to_vec();
    assert_eq!(sizes, [8, 6, 6, 4, 4]);
    for id in LcsId::ALL {
        let lcs_core::lcs::Rules::Strength(rows) = e.rules(id) else {
            panic!("the thesis slots are strength-based")
        };
        for row in rows {
            let (cond, act) = row.rule.split_once(':').unwrap();
            assert!(cond.bytes().all(|b| b"01#".contains(&b)), "{}", row.rule);
            assert!(act.bytes().all(|b| b"01".contains(&b)), "{}", row.rule);
            assert!(row.strength.is_finite() && row.strength > 0.0);
        }
    }
    let s = e.summary();
    let done: Vec<_> = s
        .phases
        .iter()
        .map(|p| (p.phase, p.iterations, p.complete))
        .collect();
    assert_eq!(
        done,
        [
            (Phase::A1, 20, true),
            (Phase::A2, 20, true),
            (Phase::A3, 10, false)
        ]
    );
    let a1 = e.curves().series(Phase::A1.code(), Metric::Global);
    assert_eq!(a1.iter().map(|&(t, _)| t).collect::<Vec<_>>(), [10, 20]);
    // Encoding the decoded state again gives a checkpoint that decodes to the same state.
    let again = Experiment::from_checkpoint_bytes(&e.to_checkpoint_bytes()).unwrap();
    assert!(state(&again) == state(&e));
    // The run goes on to the end.
    assert_eq!(e.run_to_end(), 120 - GOLDEN_ITERATIONS);
    assert!(e.finished());
    assert_eq!(e.trajectory().robot_x.len(), 10);
    assert!(golden.len() > 1_000);
}

// ---- long horizons -------------------------------------------------------------------------

fn capped(phase_length: u64, max_points: u64) -> ExperimentConfig {
    // The thesis's fixed-size populations: XCS's fill up to N as they meet new messages, which
    // is bounded but not the horizon-independence asserted here.
    let mut c = ExperimentConfig::thesis();
    c.schedule.phase_length = Some(phase_length);
    c.recording.curve_stride = 10;
    c.recording.max_points_per_phase = max_points;
    c
}

#[test]
fn curve_points_per_phase_are_capped() {
    let cfg = capped(20_000, 50);
    assert_eq!(cfg.recording.effective_stride(20_000), 400);
    assert_eq!(cfg.recording.effective_stride(300), 10);
    assert_eq!(cfg.recording.effective_stride(20_001), 401);
    let mut e = Experiment::new(cfg, 8).unwrap();
    e.run_to_end();
    let ts: Vec<_> = e
        .curves()
        .series(Phase::B2.code(), Metric::Coord)
        .iter()
        .map(|&(t, _)| t)
        .collect();
    assert_eq!(ts, (1..=50).map(|i| i * 400).collect::<Vec<_>>());
    // At most 50 points per metric in each of 6 phases plus 2 pooled curves.
    assert!(e.curves().len() <= 50 * (6 * 9 + 2), "{}", e.curves().len());
    // Nothing else grew with the horizon: populations, trajectory.
    for id in LcsId::ALL {
        let n = e.config().lcs.get(id).population;
        assert_eq!(e.rules(id).len(), n, "{id:?} population changed size");
    }
    assert_eq!(e.trajectory().robot_x.len(), 300);
}

#[test]
fn checkpoint_size_does_not_grow_with_the_horizon() {
    let size = |length| {
        let mut e = Experiment::new(capped(length, 50), 9).unwrap();
        e.run_to_end();
        e.to_checkpoint_bytes().len()
    };
    let (short, long) = (size(5_000), size(25_000));
    // Same number of curve rows; only varint widths and counter values differ: the per-classifier
    // counters and cycle stamps gain a byte each as t grows (measured: 117 kB at 5k-iteration
    // phases, 123 kB at 25k, 125 kB at 50k and 100k). Growth with the horizon would be 5x.
    assert!(
        long < short + short / 10,
        "5k-iteration phases: {short} bytes, 25k: {long} bytes"
    );
}

#[test]
fn recording_bounds_are_validated() {
    let e = ExperimentConfig::from_json_str(r#"{"recording": {"max_points_per_phase": 0}}"#)
        .unwrap_err();
    assert!(
        e.to_string()
            .contains("'recording.max_points_per_phase' = 0"),
        "{e}"
    );
    let e = ExperimentConfig::from_json_str(r#"{"recording": {"trajectory_iterations": 0}}"#)
        .unwrap_err();
    assert!(
        e.to_string()
            .contains("'recording.trajectory_iterations' = 0"),
        "{e}"
    );
    let c = ExperimentConfig::default();
    assert_eq!(c.recording.max_points_per_phase, 1_000);
    // The default 5,000-iteration phases keep the plain stride of 10.
    assert_eq!(c.recording.effective_stride(5_000), 10);
    assert_eq!(c.recording.effective_stride(10_000_000), 10_000);
}

// ---- the acted rules beside the trajectory ------------------------------------------------

/// One row of acted rules per trajectory row, five entries each; where a slot did not cover in
/// phase C (its population unchanged) each entry spells the rule the listing shows at that row.
#[test]
fn acted_rules_follow_the_trajectory_and_spell_the_listed_rules() {
    let mut e = Experiment::new(tiny(), 7).unwrap();
    e.run_to_end();
    let (tr, acted) = (e.trajectory(), e.acted_rules());
    assert_eq!((acted.len(), tr.len()), (10, 10));
    let c = e.summary().phases.last().unwrap().events;
    let mut checked = 0;
    for (k, id) in LcsId::ALL.into_iter().enumerate() {
        let lcs_core::lcs::Rules::Strength(rows) = e.rules(id) else {
            panic!("the thesis slots are strength-based")
        };
        let len = rows[0].rule.split_once(':').unwrap().0.len();
        let alen = rows[0].rule.len() - len - 1;
        for r in 0..acted.len() {
            let i = 5 * r + k;
            assert_ne!(
                acted.index[i],
                dlcs::acted::NO_RULE,
                "{id} acted through a rule"
            );
            if c.cover_events[k] == 0 {
                let mut s = String::new();
                lcs_core::condition::write_condition(
                    &mut s,
                    len,
                    &[acted.care[i]],
                    &[acted.value[i]],
                );
                s.push(':');
                lcs_core::condition::write_bits(&mut s, alen, u64::from(acted.action[i]));
                assert_eq!(s, rows[acted.index[i] as usize].rule, "{id} row {r}");
                checked += 1;
            }
        }
    }
    assert!(checked > 0);
    // A run that records nothing holds no acted rules.
    let mut cfg = tiny();
    cfg.recording.trajectory = false;
    let mut quiet = Experiment::new(cfg, 7).unwrap();
    quiet.run_to_end();
    assert!(quiet.acted_rules().is_empty() && !quiet.acted_rules().is_enabled());
}
