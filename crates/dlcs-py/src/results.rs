//! Columns out of Rust: `Vec`s handed to numpy without copying (rust-numpy `into_pyarray`).

use lcs_core::ClassifierStore;
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The rule set of one classifier system as columns.
pub fn rules_dict<'py>(py: Python<'py>, store: &ClassifierStore) -> PyResult<Bound<'py, PyDict>> {
    let n = store.len();
    let d = PyDict::new(py);
    let mut condition = Vec::with_capacity(n);
    let mut action = Vec::with_capacity(n);
    for i in 0..n {
        let rule = store.rule_string(i);
        let (c, a) = rule.split_once(':').unwrap_or((rule.as_str(), ""));
        condition.push(c.to_owned());
        action.push(a.to_owned());
    }
    d.set_item("condition", condition)?;
    d.set_item("action", action)?;
    d.set_item("strength", store.strengths().to_vec().into_pyarray(py))?;
    d.set_item("bid", store.bids().to_vec().into_pyarray(py))?;
    d.set_item(
        "effective_bid",
        store.effective_bids().to_vec().into_pyarray(py),
    )?;
    d.set_item(
        "specificity",
        store.specificities().to_vec().into_pyarray(py),
    )?;
    d.set_item("matches", store.n_match().to_vec().into_pyarray(py))?;
    d.set_item("wins", store.n_win().to_vec().into_pyarray(py))?;
    d.set_item("rewarded", store.n_rew().to_vec().into_pyarray(py))?;
    d.set_item("punished", store.n_pun().to_vec().into_pyarray(py))?;
    d.set_item("birth", store.birth_t().to_vec().into_pyarray(py))?;
    let origin: Vec<String> = store
        .origins()
        .iter()
        .map(|o| format!("{o:?}").to_lowercase())
        .collect();
    d.set_item("origin", origin)?;
    Ok(d)
}

/// The macro-classifiers of an XCS as columns: condition, action, prediction, error, fitness,
/// accuracy, numerosity, experience, action set size, time stamp, specificity.
pub fn xcs_rules_dict<'py>(
    py: Python<'py>,
    rules: &[lcs_core::xcs::XcsRule],
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let (condition, action): (Vec<String>, Vec<String>) = rules
        .iter()
        .map(|r| {
            let (c, a) = r.rule.split_once(':').unwrap_or((r.rule.as_str(), ""));
            (c.to_owned(), a.to_owned())
        })
        .unzip();
    d.set_item("condition", condition)?;
    d.set_item("action", action)?;
    let col = |f: fn(&lcs_core::xcs::XcsRule) -> f64| rules.iter().map(f).collect::<Vec<_>>();
    d.set_item("prediction", col(|r| r.prediction).into_pyarray(py))?;
    d.set_item("error", col(|r| r.error).into_pyarray(py))?;
    d.set_item("fitness", col(|r| r.fitness).into_pyarray(py))?;
    d.set_item("accuracy", col(|r| r.accuracy).into_pyarray(py))?;
    let ucol = |f: fn(&lcs_core::xcs::XcsRule) -> u64| rules.iter().map(f).collect::<Vec<_>>();
    d.set_item("numerosity", ucol(|r| r.numerosity as u64).into_pyarray(py))?;
    d.set_item("experience", ucol(|r| r.experience).into_pyarray(py))?;
    d.set_item(
        "action_set_size",
        col(|r| r.action_set_size).into_pyarray(py),
    )?;
    d.set_item("time_stamp", ucol(|r| r.time_stamp).into_pyarray(py))?;
    d.set_item(
        "specificity",
        ucol(|r| r.specificity as u64).into_pyarray(py),
    )?;
    Ok(d)
}
