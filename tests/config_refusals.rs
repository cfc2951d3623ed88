//! The config texts of issue 21 that were once accepted with a key dropped, refused by name by
//! the `dlcs-rs` binary (the Rust reader of TOML and JSON files; the Python layer and its CLI
//! reach the same reader through `normalise_config_json`, tests/python/test_bad_inputs.py).

use std::process::Command;

/// Run `dlcs-rs --config FILE` on `text` written to a file named `name`; (exit code, stderr).
fn dlcs_rs(name: &str, text: &str) -> (Option<i32>, String) {
    let dir = std::env::temp_dir().join(format!("dlcs-config-refusals-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_dlcs-rs"))
        .args(["--config", path.to_str().unwrap(), "--iterations", "10"])
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn dlcs_rs_refuses_a_key_beside_a_parameterless_kind_by_name() {
    for (name, text) in [
        (
            "kind.toml",
            "[lcs.l1.tax.rule]\nkind = \"standard\"\nkapa_b = 3.0\n",
        ),
        (
            "nokind.toml",
            "preset = \"thesis\"\n[lcs.l1.tax.rule]\nkapa_b = 3.0\n",
        ),
        (
            "kind.json",
            r#"{"lcs": {"l1": {"tax": {"rule": {"kind": "standard", "kapa_b": 3}}}}}"#,
        ),
        (
            "covering.toml",
            "[lcs.l3.covering]\nkind = \"none\"\nk = 3\n",
        ),
        (
            "xcs.toml",
            "[lcs.l2.algorithm]\nkind = \"xcs\"\nbid_tax = 0.5\n",
        ),
    ] {
        let (code, err) = dlcs_rs(name, text);
        assert_eq!(code, Some(2), "{name}: {err}");
        assert!(err.contains(name), "the error names the file: {err}");
        assert!(err.contains("unknown field"), "{name}: {err}");
        let key = if name == "xcs.toml" {
            "`bid_tax`"
        } else if name == "covering.toml" {
            "`k`"
        } else {
            "`kapa_b`"
        };
        assert!(err.contains(key), "{name}: {err}");
    }
    // The same texts without the typo run.
    let (code, err) = dlcs_rs(
        "ok.toml",
        "preset = \"thesis\"\n[lcs.l1.tax.rule]\nkind = \"standard\"\n",
    );
    assert_eq!(code, Some(0), "{err}");
}

/// A strength-only field set over an XCS slot (the default preset's `l1`) is refused by
/// `dlcs-rs` with the field's path and why (docs/DECISIONS.md R3); over a strength slot it runs.
#[test]
fn dlcs_rs_refuses_a_strength_only_field_on_an_xcs_slot() {
    for (name, text, field) in [
        (
            "bid_tax.toml",
            "[lcs.l1.tax]\nbid_tax = 0.5\n",
            "lcs.l1.tax.bid_tax",
        ),
        (
            "ga.json",
            r#"{"lcs": {"l1": {"ga": {"trigger": {"kind": "never"}}}}}"#,
            "lcs.l1.ga.trigger.kind",
        ),
        (
            "initial_strength.toml",
            "[lcs.l1]\ninitial_strength = 3.0\n",
            "lcs.l1.initial_strength",
        ),
    ] {
        let (code, err) = dlcs_rs(name, text);
        assert_eq!(code, Some(2), "{name}: {err}");
        assert!(
            err.contains(&format!("'{field}'"))
                && err.contains("the slot's algorithm is xcs")
                && err.contains("kind = \"strength\""),
            "{name}: {err}"
        );
    }
    let (code, err) = dlcs_rs(
        "strength.toml",
        "preset = \"thesis\"\n[lcs.l1.tax]\nbid_tax = 0.5\n",
    );
    assert_eq!(code, Some(0), "{err}");
}
