//! Bad physical input end to end through the `metrovib predict track` binary (the model's
//! part of the CLI): a site with one invalid key exits non-zero with an error naming the key,
//! never a panic or a NaN.

// Helpers of this test binary are not #[test] fns, so allow-unwrap-in-tests does not reach them.
#![allow(clippy::unwrap_used)]

use std::path::Path;
use std::process::{Command, Output};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_metrovib"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .output()
        .expect("run metrovib")
}

/// Bad physical input end to end: `predict track` on a copy of the default site with one key
/// made invalid exits non-zero with an error naming the key, never a panic or a NaN.
#[test]
fn predict_track_rejects_invalid_site_keys_by_name() {
    let base = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("calibration/tianjin-line3/site.toml"),
    )
    .unwrap();
    let cases: [(&str, &str, &str, &[&str]); 4] = [
        (
            "fastener_stiffness_n_m = 65.0e6",
            "fastener_stiffness_n_m = -65.0e6",
            "non-positive stiffness",
            &["model.track.fastener_stiffness_n_m"],
        ),
        ("speed_km_h = 54.0", "speed_km_h = 4000.0", "above critical speed", &["critical", "1111"]),
        (
            "slab_length_m = 25.0",
            "slab_length_m = 25.1",
            "slab length vs spacing",
            &["slab.length_m", "spacing"],
        ),
        (
            "rail_mass_kg_m = 60.64",
            "rail_mass_kg_m = 7850.0",
            "density for mass per metre",
            &["model.track.rail_mass_kg_m", "density"],
        ),
    ];
    for (from, to, what, needles) in cases {
        assert!(base.contains(from), "{what}: {from:?} not in the default site");
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("site.toml"), base.replacen(from, to, 1)).unwrap();
        let json = dir.path().join("out.json");
        let out = run(&[
            "predict",
            "track",
            "--site",
            dir.path().to_str().unwrap(),
            "--band-lo",
            "10",
            "--band-hi",
            "10",
            "--window-half-length",
            "8",
            "--json",
            json.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{what}: accepted\n{err}");
        assert_ne!(out.status.code(), Some(101), "{what}: panicked\n{err}");
        assert!(!err.contains("panicked") && !err.contains("NaN"), "{what}: {err}");
        for n in needles {
            assert!(err.contains(n), "{what}: error does not name {n:?}:\n{err}");
        }
        assert!(!json.exists(), "{what}: wrote a document");
    }
}
