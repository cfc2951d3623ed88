//! Every strategy of B11-B18 and (g) as a config transform, for the tests that must hold for
//! all of them (strength ledger, checkpoints, determinism).

use lcs_core::LcsConfig;
use lcs_core::auction::AuctionRule;
use lcs_core::bucket_brigade::PaymentRule;
use lcs_core::covering::{Covering, WeakMatchOf};
use lcs_core::ga::{ChildStrength, Crossover, GaScope, GaTrigger};
use lcs_core::oscillation::Oscillation;
use lcs_core::taxation::TaxRule;

pub type Transform = fn(&mut LcsConfig);

/// (name, transform) for each strategy, plus two combinations.
pub fn strategies() -> Vec<(&'static str, Transform)> {
    vec![
        ("standard", |_| {}),
        ("tax.enhanced", |c| c.tax.rule = TaxRule::enhanced()),
        ("payment.gated", |c| c.payment.rule = PaymentRule::Gated {}),
        ("ga.steady_state", |c| {
            c.ga.trigger = GaTrigger::steady_state()
        }),
        ("ga.steady_state_analytic", |c| {
            c.ga.trigger = GaTrigger::steady_state_analytic()
        }),
        ("ga.scope.match_set", |c| c.ga.scope = GaScope::MatchSet {}),
        ("covering.random", |c| c.covering = Covering::random()),
        ("covering.random.weak", |c| {
            c.covering = Covering::Random {
                p_dont_care: 0.33,
                weak_match_phi: Some(0.5),
                weak_match_of: WeakMatchOf::PopulationMean,
            }
        }),
        ("covering.generalise_nearest", |c| {
            c.covering = Covering::GeneraliseNearest {
                weak_match_phi: None,
                weak_match_of: WeakMatchOf::PopulationMean,
            }
        }),
        ("covering.specialise", |c| {
            c.covering = Covering::Specialise {
                weak_match_phi: None,
                weak_match_of: WeakMatchOf::PopulationMean,
            }
        }),
        ("covering.multi_action", |c| {
            c.covering = Covering::multi_action()
        }),
        ("covering.cover_effector", |c| {
            c.covering = Covering::CoverEffector {}
        }),
        ("oscillation.mutespec", |c| {
            c.oscillation = Oscillation::Mutespec {
                window: 10,
                n_min: 4,
                theta: 0.25,
                repair: true,
            }
        }),
        ("auction.specificity", |c| {
            c.auction.rule = AuctionRule::Specificity {}
        }),
        ("auction.effective_bid_bias", |c| {
            c.auction.rule = AuctionRule::effective_bid_bias()
        }),
        ("auction.necessity", |c| {
            c.auction.rule = AuctionRule::Necessity {}
        }),
        ("auction.variance_sensitive", |c| {
            c.auction.rule = AuctionRule::variance_sensitive()
        }),
        ("auction.subset_priority", |c| {
            c.auction.rule = AuctionRule::SubsetPriority {
                theta: 0.5,
                w_min: 2,
                recent: 30,
                reward_ratio: 0.5,
            }
        }),
        ("full", |c| {
            c.tax.rule = TaxRule::enhanced();
            c.payment.rule = PaymentRule::Gated {};
            c.ga.trigger = GaTrigger::steady_state();
            c.covering = Covering::multi_action();
            c.oscillation = Oscillation::mutespec();
            c.auction.rule = AuctionRule::subset_priority();
        }),
        ("niche+specialise+necessity", |c| {
            c.ga.scope = GaScope::MatchSet {};
            c.ga.trigger = GaTrigger::Period { period: 7 };
            c.covering = Covering::Specialise {
                weak_match_phi: Some(0.8),
                weak_match_of: WeakMatchOf::PopulationMean,
            };
            c.auction.rule = AuctionRule::Necessity {};
            c.oscillation = Oscillation::mutespec();
        }),
        // The options of issue 12 and lcs-core's defaults, which combine them.
        ("ga.crossover.one_point", |c| {
            c.ga.crossover = Crossover::OnePoint {}
        }),
        ("ga.crossover.two_point", |c| {
            c.ga.crossover = Crossover::TwoPoint {}
        }),
        ("ga.crossover.uniform", |c| {
            c.ga.crossover = Crossover::Uniform {}
        }),
        ("ga.child_strength.fraction", |c| {
            c.ga.child_strength = ChildStrength::Fraction { fraction: 0.1 };
            c.ga.trigger = GaTrigger::Period { period: 7 };
        }),
        ("ga.child_strength.population_mean", |c| {
            c.ga.child_strength = ChildStrength::PopulationMean {};
            c.ga.trigger = GaTrigger::Period { period: 7 };
        }),
        ("ga.scope.match_set_parents", |c| {
            c.ga.scope = GaScope::MatchSetParents {};
            c.ga.trigger = GaTrigger::Period { period: 7 };
        }),
        ("payment.within_problems", |c| {
            c.payment.across_problems = false
        }),
        ("covering.weak_of_initial_strength", |c| {
            c.covering = Covering::MultiAction {
                k: None,
                p_dont_care: 0.33,
                weak_match_phi: Some(0.5),
                weak_match_of: WeakMatchOf::InitialStrength,
            }
        }),
        ("lcs-core defaults", |c| {
            let d = LcsConfig::default();
            (c.tax, c.payment, c.covering, c.ga) = (d.tax, d.payment, d.covering, d.ga);
            c.ga.trigger = GaTrigger::Period { period: 7 };
        }),
    ]
}
