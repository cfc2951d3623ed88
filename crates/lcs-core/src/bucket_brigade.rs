//! The clearinghouse (SPEC B10 step 3, SCS `clearinghouse`): the winner pays its bid B_w; with
//! the bucket brigade on, the previous winner receives it, otherwise it leaves the system.

use serde::{Deserialize, Serialize};

use crate::ledger::Ledger;

/// Payment rule; the gated payment of B12 becomes a further variant.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum PaymentRule {
    #[default]
    Standard,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PaymentConfig {
    pub rule: PaymentRule,
    /// Pass the winner's bid to the previous winner (Holland's bucket brigade).
    pub bucket_brigade: bool,
}

impl Default for PaymentConfig {
    fn default() -> Self {
        PaymentConfig {
            rule: PaymentRule::Standard,
            bucket_brigade: true,
        }
    }
}

impl PaymentConfig {
    /// Winner `w` pays `payment`; `old_winner` may receive it. Strengths end at or above `s_min`.
    pub fn clear(
        &self,
        strength: &mut [f64],
        winner: usize,
        old_winner: usize,
        payment: f64,
        s_min: f64,
        ledger: &mut Ledger,
    ) {
        match self.rule {
            PaymentRule::Standard => {
                strength[winner] -= payment;
                ledger.floor(&mut strength[winner], s_min);
                if self.bucket_brigade {
                    strength[old_winner] += payment;
                    ledger.floor(&mut strength[old_winner], s_min);
                } else {
                    ledger.payments_out += payment;
                }
            }
        }
    }
}
