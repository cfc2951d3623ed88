//! The no-match path (SPEC B9, B16): what happens when no classifier matches the message or no
//! effective bid is positive.

use serde::{Deserialize, Serialize};

/// The covering approaches A-D of B16 become further variants.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Covering {
    /// SCS fallback: "if no match, oldwinner wins again" — the previous winner re-emits its
    /// action and pays its stored bid.
    #[default]
    None,
}
