//! The ZCS stub in a robot slot (docs/DECISIONS.md R8): the thesis preset with
//! `lcs.<slot>.algorithm = {kind = "zcs"}` runs and gives the same results, bit for bit, as with
//! `kind = "strength"` (the stub delegates to the strength-based system); the strength-only
//! sections apply to it, as to `strength`.

use dlcs::{Experiment, ExperimentConfig, LcsId};

fn run(extra: &str) -> Experiment {
    let text = format!(r#"{{"preset": "thesis", "schedule": {{"phase_length": 2500}}{extra}}}"#);
    let config = ExperimentConfig::from_json_str(&text).unwrap();
    let mut e = Experiment::new(config, 1001).unwrap();
    e.run_to_end();
    e
}

#[test]
fn a_zcs_slot_runs_the_thesis_preset_as_the_strength_based_system() {
    let strength = run("");
    for slots in [&["l1"][..], &["l1", "l2", "l3", "c1", "c2"]] {
        let lcs: Vec<String> = slots
            .iter()
            .map(|s| {
                format!(r#""{s}": {{"algorithm": {{"kind": "zcs"}}, "tax": {{"bid_tax": 0.01}}}}"#)
            })
            .collect();
        let zcs = run(&format!(r#", "lcs": {{{}}}"#, lcs.join(", ")));
        for id in LcsId::ALL {
            let kind = zcs.controller().lcs(id).unwrap().kind();
            let want = if slots.contains(&id.name()) {
                "zcs"
            } else {
                "strength"
            };
            assert_eq!(kind, want, "{}", id.name());
            assert_eq!(zcs.rules(id), strength.rules(id), "{} rules", id.name());
        }
        assert!(zcs.summary().phases.len() > 1);
        // As text: a window with no events is NaN, which `==` never equals.
        let text = |e: &Experiment| format!("{:?} {:?}", e.summary(), e.curves());
        assert!(text(&zcs) == text(&strength), "{slots:?}: results differ");
        assert_eq!(zcs.trajectory().robot_x, strength.trajectory().robot_x);
    }
}
