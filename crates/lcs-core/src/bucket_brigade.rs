//! The clearinghouse (DESIGN B10 step 3, SCS `clearinghouse`): the winner pays its bid B_w; with
//! the bucket brigade on, the previous winner receives it, otherwise it leaves the system.
//!
//! Gated payment (B12): the previous winner receives B_w only if its own last reinforcement was
//! positive (r_oldwinner(t−1) > 0); otherwise the payment is withheld and leaves the system. In a
//! reactive task successive moves are not causally chained, so a wrong move must not be paid
//! for by the next winner.
//!
//! Problems (`across_problems = false`): the bucket brigade passes credit along the chain of
//! winners of one problem only; after `end_problem` the next winner's bid leaves the system, as
//! ZCS empties the previous action set at the end of a trial (Wilson 1994). In a single-step
//! task (every trial a problem: the multiplexer) this is the SCS multiplexer files' "bucket
//! brigade off"; `across_problems = true` is SCS, which knows no problems.

use serde::{Deserialize, Serialize};

use crate::ledger::Ledger;

/// Payment rule.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum PaymentRule {
    /// SCS / Holland: pass the bid on whenever `bucket_brigade` is on.
    Standard {},
    /// B12: pass it on only to an old winner whose last reinforcement was > 0.
    Gated {},
}

impl Default for PaymentRule {
    fn default() -> Self {
        PaymentRule::Standard {}
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct PaymentConfig {
    pub rule: PaymentRule,
    /// Pass the winner's bid to the previous winner (Holland's bucket brigade).
    pub bucket_brigade: bool,
    /// Also pass it to the last winner of the previous problem, i.e. ignore `end_problem`
    /// (SCS: true; lcs-core's default: false).
    pub across_problems: bool,
}

impl Default for PaymentConfig {
    fn default() -> Self {
        PaymentConfig {
            rule: PaymentRule::Standard {},
            bucket_brigade: true,
            across_problems: true,
        }
    }
}

impl PaymentConfig {
    /// Winner `w` pays `payment`; `old_winner` may receive it (`None`: the first cycle of a
    /// problem, nobody does; `last_sign` = sign of each classifier's last reinforcement, read by
    /// the gate). Strengths end at or above `s_min`. Returns what the old winner received.
    #[allow(clippy::too_many_arguments)]
    pub fn clear(
        &self,
        strength: &mut [f64],
        last_sign: &[i8],
        winner: usize,
        old_winner: Option<usize>,
        payment: f64,
        s_min: f64,
        ledger: &mut Ledger,
    ) -> f64 {
        strength[winner] -= payment;
        ledger.floor(&mut strength[winner], s_min);
        let paid = old_winner.filter(|&o| {
            self.bucket_brigade
                && match self.rule {
                    PaymentRule::Standard {} => true,
                    PaymentRule::Gated {} => last_sign[o] > 0,
                }
        });
        if let Some(o) = paid {
            strength[o] += payment;
            ledger.floor(&mut strength[o], s_min);
            payment
        } else {
            ledger.payments_out += payment;
            0.0
        }
    }
}
