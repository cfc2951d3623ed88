//! Rules per slot of finished runs before and after compaction (docs/DECISIONS.md G5, G7):
//! for each `dlcs run` folder given, every `final/seed-*.dlcs`, per low-level slot L1-L3 the
//! XCS's macro-classifiers before and after compaction over the messages phase C met (with the
//! agreement), or a table's entries (visited messages × outputs); then the mean and max over
//! the folder's runs.
//!   cargo run --release --example compaction_counts -- RUN_DIR...

use dlcs::slots::SlotLearner;
use dlcs::{LcsId, Phase};

fn main() {
    let dirs: Vec<String> = std::env::args().skip(1).collect();
    assert!(!dirs.is_empty(), "usage: compaction_counts RUN_DIR...");
    let low = [LcsId::L1, LcsId::L2, LcsId::L3];
    for dir in dirs {
        let mut files: Vec<_> = std::fs::read_dir(format!("{dir}/final"))
            .unwrap_or_else(|e| panic!("{dir}/final: {e}"))
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "dlcs"))
            .collect();
        files.sort();
        // Per slot: (before, after) per run, or the table's entries (after = before).
        let mut rows: Vec<Vec<(usize, usize, f64)>> = vec![Vec::new(); low.len()];
        // Per slot: runs whose phase C never ran it (nothing to compact over).
        let mut not_run = vec![0usize; low.len()];
        for f in &files {
            let exp = dlcs::Experiment::load(f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
            for (k, &id) in low.iter().enumerate() {
                match exp.controller().slot(id).learner() {
                    SlotLearner::Lcs(lcs_core::Lcs::Xcs(_)) => {
                        match exp.compacted(&[id], Phase::C) {
                            Ok((_, found)) => {
                                let c = &found[0];
                                rows[k].push((c.before, c.after, c.compaction.agreement));
                            }
                            Err(e) => {
                                eprintln!("{}: {id}: {e}", f.display());
                                not_run[k] += 1;
                            }
                        }
                    }
                    SlotLearner::Table(t) => {
                        let n = t.entries().count();
                        rows[k].push((n, n, 1.0));
                    }
                    _ => {}
                }
            }
        }
        print!("{dir} ({} runs):", files.len());
        for (k, &id) in low.iter().enumerate() {
            let r = &rows[k];
            if r.is_empty() {
                continue;
            }
            let n = r.len() as f64;
            let before = r.iter().map(|x| x.0 as f64).sum::<f64>() / n;
            let after = r.iter().map(|x| x.1 as f64).sum::<f64>() / n;
            let max_after = r.iter().map(|x| x.1).max().unwrap();
            let min_agreement = r.iter().map(|x| x.2).fold(1.0, f64::min);
            print!(
                "  {id} {before:.1} -> {after:.1} (max {max_after}, agreement min {min_agreement:.4}, {} runs{})",
                r.len(),
                match not_run[k] {
                    0 => String::new(),
                    m => format!(", {m} not run in C"),
                }
            );
        }
        println!();
    }
}
