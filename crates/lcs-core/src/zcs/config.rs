//! `ZcsConfig`: the settings of the ZCS stub. Empty: the stub runs the strength-based system
//! with `LcsConfig`'s strength sections (docs/DECISIONS.md R8); a text that gives it a key is
//! refused (`deny_unknown_fields`, R2).

use serde::{Deserialize, Serialize};

/// `{ kind = "zcs" }`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ZcsConfig {}
