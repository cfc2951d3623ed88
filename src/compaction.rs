//! An XCS slot's population compacted over the messages a phase met (docs/DECISIONS.md G5, G7):
//! what `dlcs rules --compact` lists. The compacted rules keep p, ε, F and num, and answer every
//! message of the phase as the whole population does (greedy argmax, ties to the lowest action).

use lcs_core::Lcs;
use lcs_core::xcs::Compaction;

use crate::error::Error;
use crate::experiment::Experiment;
use crate::hierarchy::LcsId;
use crate::schedule::Phase;
use crate::slots::SlotLearner;

/// What compacting one slot did.
#[derive(Clone, Debug, PartialEq)]
pub struct SlotCompaction {
    pub slot: LcsId,
    pub phase: Phase,
    /// Macro-classifiers before and after.
    pub before: usize,
    pub after: usize,
    /// Visits of the phase's messages (the agreement's weights).
    pub visits: u64,
    /// The lcs-core result: kept rows, each compacted row's original row (`origin`), the
    /// messages, the visit-weighted agreement with the whole population (1.0 by construction).
    pub compaction: Compaction,
}

/// The XCS of slot `id` in `exp`, or an error naming the field: a slot that is not XCS.
pub fn slot_xcs(exp: &Experiment, id: LcsId) -> Result<&lcs_core::Xcs, Error> {
    match exp.controller().slot(id).learner() {
        SlotLearner::Lcs(Lcs::Xcs(x)) => Ok(x),
        SlotLearner::Lcs(l) if l.as_strength().is_some() => Err(Error::config(
            format!("lcs.{id}.algorithm"),
            format!(
                "{}: slot {id} is a strength-based classifier system, and compaction keeps \
                 the rules that carry XCS's prediction array (docs/DECISIONS.md G5); list it \
                 without --compact (compact=False)",
                l.kind()
            ),
        )),
        other => {
            let kind = match other {
                SlotLearner::Table(_) => "table",
                SlotLearner::Oracle => "oracle",
                _ => "random",
            };
            Err(Error::config(
                format!("learners.{id}.kind"),
                format!("{kind}: slot {id} is not a classifier system, it has no rules to compact"),
            ))
        }
    }
}

/// The messages phase `phase` met in slot `id` with their visits (the ceilings' counts), or an
/// error if it recorded none.
pub fn phase_visits(
    exp: &Experiment,
    id: LcsId,
    phase: Phase,
) -> Result<Vec<(Vec<u64>, u64)>, Error> {
    if !exp.config().recording.ceilings {
        return Err(Error::config(
            "recording.ceilings",
            "false: the run counted no messages per slot, so there is nothing to compact over",
        ));
    }
    let counts = exp
        .ceiling_counts()
        .counts(phase, id)
        .filter(|c| c.states() > 0)
        .ok_or_else(|| {
            Error::config(
                "phase",
                format!("{phase}: it recorded no messages of slot {id} (it did not run the slot)"),
            )
        })?;
    Ok(counts.messages().map(|(m, v, _)| (vec![m], v)).collect())
}

/// `x` (slot `id`'s XCS) compacted over `visits` (phase `phase`'s messages).
pub fn compact(
    x: &lcs_core::Xcs,
    id: LcsId,
    phase: Phase,
    visits: &[(Vec<u64>, u64)],
) -> (lcs_core::Xcs, SlotCompaction) {
    let (small, compaction) = x.compacted(visits);
    let found = SlotCompaction {
        slot: id,
        phase,
        before: x.population().len(),
        after: small.population().len(),
        visits: visits.iter().map(|v| v.1).sum(),
        compaction,
    };
    (small, found)
}
