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

/// The four curves of the paper's Figs. 16–17 (ordinary, SFST, SFST + local-resonance row
/// piles, SFST + hollow pipe piles) at 36 m: the JSON document, the barrier sections and the
/// report with the band diagrams beside the VC plot.
#[test]
fn predict_ground_writes_json_and_report() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("g.json");
    let html = dir.path().join("g.html");
    let mut args = BASE.to_vec();
    let (j, h) = (json.to_str().unwrap(), html.to_str().unwrap());
    let scenarios = "ordinary,sfst,sfst+piles,sfst+hollow-piles";
    args.extend(["--scenarios", scenarios, "--json", j, "--report", h]);
    let out = run(&args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("receiver 36 m"), "{stdout}");
    eprintln!("{stdout}");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(doc["schema"], "metrovib.predict-ground/1");
    assert_eq!(doc["solver"], "reduced", "the default track solver");
    let sc = doc["scenarios"].as_array().unwrap();
    let names: Vec<&str> = sc.iter().map(|s| s["name"].as_str().unwrap()).collect();
    assert_eq!(names.join(","), scenarios);
    assert!(sc[0]["natural_frequency_hz"].is_null());
    let f0 = sc[1]["natural_frequency_hz"].as_f64().unwrap();
    assert!((f0 - 7.57).abs() < 0.3, "{f0}");
    assert_eq!(sc[2]["piles"], "local-resonance");
    let nominal: Vec<(f64, f64)> = sc[0]["bands"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| (b["nominal_hz"].as_f64().unwrap(), b["accel_db"].as_f64().unwrap()))
        .collect();
    predict_ground_with_a_snapshot_applies_the_calibrated_parameters(&nominal);
    assert_eq!(sc[3]["piles"], "hollow-pipe");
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
    // The same passage: the pile scenarios keep the source (total support force) of SFST.
    let forces = |i: usize| -> Vec<f64> {
        sc[i]["bands"]
            .as_array()
            .unwrap()
            .iter()
            .map(|b| b["total_force_db"].as_f64().unwrap())
            .collect()
    };
    assert_eq!(forces(1), forces(2));
    assert_eq!(forces(1), forces(3));
    let il = doc["insertion_loss"].as_array().unwrap();
    let find = |s: &str, r: &str| {
        il.iter()
            .find(|d| d["scenario"] == s && d["reference"] == r)
            .unwrap_or_else(|| panic!("no IL {s} vs {r}"))["bands"]
            .as_array()
            .unwrap()
            .iter()
            .map(|b| (b["nominal_hz"].as_f64().unwrap(), b["receiver_db"].as_f64().unwrap()))
            .collect::<Vec<_>>()
    };
    assert_eq!(il[0]["scenario"], "sfst");
    assert_eq!(il[0]["reference"], "ordinary");
    // The local-resonance rows: their out-of-plane gap covers the SFST resonance, and the
    // receiver level in the 8 Hz band falls by several dB (the paper: 3–5 dB at 6–12 Hz);
    // waves far below the gap (1–4 Hz, ≥ 70 m long) pass.
    let lr = find("sfst+piles", "sfst");
    let at = |v: &[(f64, f64)], f: f64| v.iter().find(|b| b.0 == f).unwrap().1;
    let il8 = at(&lr, 8.0);
    eprintln!(
        "sfst+piles vs sfst: 6.3 Hz {:.1} dB, 8 Hz {il8:.1} dB, 10 Hz {:.1} dB",
        at(&lr, 6.3),
        at(&lr, 10.0)
    );
    assert!(il8 > 3.0 && il8 < 20.0, "8 Hz band IL {il8} dB");
    for (f, v) in lr.iter().filter(|b| b.0 <= 4.0) {
        assert!(v.abs() < 0.5, "{f} Hz: IL {v} dB below the gap");
    }
    let rms = |i: usize| sc[i]["rms_accel"].as_f64().unwrap();
    assert!(rms(2) < rms(1), "piles should lower the RMS: {} vs {}", rms(2), rms(1));
    // Hollow pipe piles: in the 2D model they have no out-of-plane gap and pass vertical motion
    // within 1 dB (documented against the paper's 3D result in the README).
    let hp = find("sfst+hollow-piles", "sfst");
    for (f, v) in &hp {
        assert!(v.abs() < 1.0, "{f} Hz: hollow-pile IL {v} dB");
    }
    let barriers = doc["barriers"].as_array().unwrap();
    assert_eq!(barriers.len(), 2);
    let lr_gaps = barriers[0]["gaps"].as_array().unwrap();
    assert!(
        lr_gaps.iter().any(|g| g["polarisation"] == "out-of-plane"
            && g["lower_hz"].as_f64().unwrap() < 8.0
            && g["upper_hz"].as_f64().unwrap() > 8.5),
        "{lr_gaps:?}"
    );
    for b in barriers {
        assert_eq!(b["rows"], 3);
        assert_eq!(b["bands"].as_array().unwrap().len(), 18);
    }
    let page = std::fs::read_to_string(&html).unwrap();
    for needle in [
        "<svg",
        "VC-",
        "Insertion loss",
        "Vertical acceleration",
        "Band diagram: local-resonance",
        "Band diagram: hollow-pipe",
        "approximation of a 3D pile–soil interaction",
    ] {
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

/// `--snapshot FILE`: a calibrated θ changes the prediction the way the forward model says.
/// The snapshot raises the irregularity by 6 dB at every wavelength and the soil loss factor
/// from η0 to η0 + 0.02: above the quasi-static bands the ordinary-track levels at 36 m move by
/// 6 − 27.29·f·0.02·r/c dB (r from the near tube's axis, c and η0 of the path), and the JSON
/// and the report name the snapshot.
/// Called by the four-scenario test with its nominal ordinary-track levels (the same passage:
/// one passage of test time less than a test of its own).
fn predict_ground_with_a_snapshot_applies_the_calibrated_parameters(nominal: &[(f64, f64)]) {
    use metrovib::calibrate::{DataWindow, ParamKind, SnapParam, Snapshot, Transform};
    let dir = tempfile::tempdir().unwrap();
    let site = metrovib::config::Site::load(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("calibration/tianjin-line3").as_path(),
    )
    .unwrap();
    let depth = site.model().unwrap().tunnel.axis_depth_m();
    let (c, eta0) =
        metrovib::app::calibration_model::tables::path_constants(site.model().unwrap(), depth);
    let eta = eta0 + 0.02;
    let snap = Snapshot {
        schema: metrovib::calibrate::SNAPSHOT_SCHEMA.into(),
        created_utc: "2026-12-14T00:00:00.000Z".into(),
        site_id: "tianjin-line3".into(),
        estimator: "batch".into(),
        code_version: "test".into(),
        inputs_hash: "test".into(),
        misfit_db: 1.0,
        condition_number: 1.0,
        window: DataWindow {
            first_utc: "a".into(),
            last_utc: "b".into(),
            passages: 1,
            rejected: 0,
            train_log_passages: 0,
        },
        parameters: vec![
            SnapParam {
                name: "roughness_level".into(),
                kind: ParamKind::RoughnessLevel,
                unit: "dB".into(),
                transform: Transform::Identity,
                value: 6.0,
                std: 0.5,
                internal: 6.0,
            },
            SnapParam {
                name: "soil_loss_factor".into(),
                kind: ParamKind::SoilLossFactor,
                unit: "1".into(),
                transform: Transform::Log,
                value: eta,
                std: 0.01,
                internal: eta.ln(),
            },
        ],
        covariance: vec![vec![0.25, 0.0], vec![0.0, 0.01]],
        variant: Some("ordinary".into()),
    };
    let file = dir.path().join("snap.toml");
    std::fs::write(&file, snap.to_toml().unwrap()).unwrap();
    let levels = |extra: &[&str], json: &Path| -> Vec<(f64, f64)> {
        let mut args = BASE.to_vec();
        let j = json.to_str().unwrap();
        args.extend(["--scenarios", "ordinary", "--json", j]);
        args.extend(extra);
        let out = run(&args);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let doc: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(json).unwrap()).unwrap();
        doc["scenarios"][0]["bands"]
            .as_array()
            .unwrap()
            .iter()
            .map(|b| (b["nominal_hz"].as_f64().unwrap(), b["accel_db"].as_f64().unwrap()))
            .collect()
    };
    let html = dir.path().join("c.html");
    let (f, h) = (file.to_str().unwrap(), html.to_str().unwrap());
    let cj = dir.path().join("c.json");
    let calibrated = levels(&["--snapshot", f, "--report", h], &cj);
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&cj).unwrap()).unwrap();
    assert_eq!(doc["snapshot"]["file"], f);
    assert_eq!(doc["snapshot"]["variant"], "ordinary");
    let r = doc["snapshot"]["r_m"].as_f64().unwrap();
    assert!((r - (30f64.powi(2) + depth * depth).sqrt()).abs() < 1e-9, "r = {r}");
    let page = std::fs::read_to_string(&html).unwrap();
    assert!(page.contains("Calibrated model") && page.contains(f), "the report names the snapshot");
    assert_eq!(nominal.len(), calibrated.len());
    for ((fb, a), (_, b)) in nominal.iter().zip(&calibrated) {
        let want = 6.0 - 27.29 * fb * 0.02 * r / c;
        let got = b - a;
        eprintln!("{fb} Hz: {got:+.2} dB (expected {want:+.2} above 5 Hz)");
        if *fb >= 6.3 {
            assert!((got - want).abs() < 0.2, "{fb} Hz: {got} vs {want}");
        }
    }
}
