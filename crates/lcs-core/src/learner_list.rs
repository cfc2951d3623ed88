//! The one list of lcs-core's classifier systems: what `LcsConfig.algorithm` may name
//! ([`crate::Algorithm`]), what [`crate::Lcs`] holds, and each one's checkpoint tag. Adding a
//! learner is its own folder (a config type and a type implementing
//! [`crate::learner::ClassifierLearner`]) and one line here (docs/DECISIONS.md R7).
//!
//! A macro, so that `config.rs` (the enum of configs) and `lcs.rs` (the enum of learners, its
//! delegating match arms) are each generated from the same lines without either module
//! importing the other: the list names the types by path and those paths resolve where it is
//! expanded.

/// Calls `$then! { .. }` with every learner, one line each:
/// `"kind" Variant {config} => Learner, rows RulesVariant, tag N, strength_sections bool;`
/// - `"kind"`: the config's `kind` and the learner's name (`lcs.<slot>.algorithm.kind`);
/// - `{config}`: the variant's fields, `{}` (none) or `(ConfigType)`;
/// - `rows`: the [`crate::Rules`] variant its rules listing fills;
/// - `tag`: the first byte of its [`crate::Lcs::to_bytes`] (never reuse one: old checkpoints
///   name learners by it);
/// - `strength_sections`: whether it reads `LcsConfig`'s strength-based sections (`auction`,
///   `tax`, ...; the R3 check refuses them over a learner that does not).
macro_rules! learners {
    ($then:ident) => {
        $then! {
            "strength" Strength {} => crate::system::ClassifierSystem, rows Strength, tag 0, strength_sections true;
            "xcs" Xcs (crate::xcs::config::XcsConfig) => crate::xcs::Xcs, rows Xcs, tag 1, strength_sections false;
            "zcs" Zcs (crate::zcs::config::ZcsConfig) => crate::zcs::Zcs, rows Strength, tag 2, strength_sections true;
        }
    };
}
