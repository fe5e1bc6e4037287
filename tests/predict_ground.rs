//! `metrovib predict ground` end to end on the committed transfer cache: the JSON document
//! (scenarios[].bands[] with nominal_hz/accel_db/velocity_rms, rms_accel, peak_accel,
//! natural_frequency_hz, VC class, insertion loss) and the HTML report; a receiver that is not
//! in the table and a missing cache (without --build) are refused with a clear message.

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

const BASE: [&str; 8] = [
    "predict",
    "ground",
    "--site",
    "calibration/tianjin-line3",
    "--band-hi",
    "50",
    "--lines-per-band",
    "1",
];

#[test]
fn predict_ground_writes_json_and_report() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("g.json");
    let html = dir.path().join("g.html");
    let mut args = BASE.to_vec();
    let (j, h) = (json.to_str().unwrap(), html.to_str().unwrap());
    args.extend(["--scenarios", "ordinary,cfst", "--json", j, "--report", h]);
    let out = run(&args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("receiver 36 m"), "{stdout}");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(doc["schema"], "metrovib.predict-ground/1");
    let sc = doc["scenarios"].as_array().unwrap();
    assert_eq!(sc.len(), 2);
    assert_eq!(sc[0]["name"], "ordinary");
    assert!(sc[0]["natural_frequency_hz"].is_null());
    let f0 = sc[1]["natural_frequency_hz"].as_f64().unwrap();
    assert!((f0 - 9.85).abs() < 0.3, "{f0}");
    for s in sc {
        let bands = s["bands"].as_array().unwrap();
        assert_eq!(bands.len(), 18);
        assert_eq!(bands[0]["nominal_hz"], 1.0);
        for b in bands {
            assert!(b["accel_db"].as_f64().unwrap().is_finite());
            assert!(b["velocity_rms"].as_f64().unwrap() > 0.0);
        }
        let (rms, peak) = (s["rms_accel"].as_f64().unwrap(), s["peak_accel"].as_f64().unwrap());
        assert!(rms > 0.0 && peak > rms, "rms {rms} peak {peak}");
    }
    let il = doc["insertion_loss"].as_array().unwrap();
    assert_eq!(il[0]["scenario"], "cfst");
    let page = std::fs::read_to_string(&html).unwrap();
    for needle in ["<svg", "VC-", "Insertion loss", "Vertical acceleration"] {
        assert!(page.contains(needle), "report lacks {needle}");
    }
}

#[test]
fn predict_ground_refuses_unknown_receiver_and_missing_cache() {
    let mut args = BASE.to_vec();
    args.extend(["--scenarios", "cfst", "--receiver", "37"]);
    let out = run(&args);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--receiver 37") && err.contains("not in the transfer table"), "{err}");

    let dir = tempfile::tempdir().unwrap();
    let toml = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("calibration/tianjin-line3/site.toml"),
    )
    .unwrap();
    std::fs::write(dir.path().join("site.toml"), toml).unwrap();
    let out = run(&[
        "predict",
        "ground",
        "--site",
        dir.path().to_str().unwrap(),
        "--band-hi",
        "50",
        "--scenarios",
        "cfst",
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("missing") && err.contains("rebuild"), "{err}");
}
