//! End-to-end tests of the `metrovib` binary as a user runs it: replay of the bundled recording
//! (JSON schema, events, HTML report), analyze JSON fields, CSV import, site validation errors,
//! help texts, and the handling of gaps, NaN samples and truncated files.

// Helpers of this test binary are not #[test] fns, so allow-unwrap-in-tests does not reach them.
#![allow(clippy::unwrap_used)]

use metrovib::sample::{SampleBlock, FLAG_CLIPPING};
use metrovib::source::mcap_write::{RecordingWriter, SensorConstants, WriterOptions};
use metrovib::units::TimestampNs;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_metrovib"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

fn run(args: &[&str]) -> Output {
    let out = bin().args(args).output().expect("run metrovib");
    out
}

fn ok(args: &[&str]) -> String {
    let out = run(args);
    assert!(
        out.status.success(),
        "metrovib {args:?} failed: {}\n{}",
        String::from_utf8_lossy(&out.stderr),
        String::from_utf8_lossy(&out.stdout)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn bundled() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("recordings/munich-bridge.mcap")
}

#[test]
fn replay_of_the_bundled_recording_writes_json_and_report() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("replay.json");
    let html = dir.path().join("report.html");
    let table = ok(&[
        "replay",
        bundled().to_str().unwrap(),
        "--json",
        json.to_str().unwrap(),
        "--report",
        html.to_str().unwrap(),
    ]);
    assert!(table.contains("sensor munich-bridge/acc01"), "{table}");
    assert!(!table.contains("SYNTHETIC"), "measured data labelled synthetic: {table}");
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(doc["schema"], "metrovib.replay/1");
    assert_eq!(doc["synthetic"], false);
    assert_eq!(doc["site_id"], "tianjin-line3");
    assert!((doc["duration_s"].as_f64().unwrap() - 720.0).abs() < 0.1);
    let s = &doc["sensors"][0];
    assert_eq!(s["axis"], "z");
    assert_eq!(s["sample_rate_hz"], 100.0);
    assert_eq!(s["profile"], "default profile");
    let events = s["events"].as_array().unwrap();
    // The load test has seven load steps, each a transient well above the background (the
    // 30 s RMS rises 3–5× over it); every one must be found.
    assert_eq!(events.len(), 7, "{}", serde_json::to_string_pretty(events).unwrap());
    for e in events {
        assert_eq!(e["class"], "normal");
        assert!(e["end_s"].as_f64().unwrap() > e["start_s"].as_f64().unwrap());
        assert!(e["max_level_db"].as_f64().unwrap() > e["background_db"].as_f64().unwrap() + 10.0);
        // Bands 1–40 Hz at fs = 100 Hz (50 Hz and up are above Nyquist).
        let bands = e["bands"].as_array().unwrap();
        assert_eq!(bands.len(), 17);
        assert_eq!(bands[0]["nominal_hz"], 1.0);
        assert_eq!(bands[16]["nominal_hz"], 40.0);
        let ids: Vec<&str> = e["assessments"]
            .as_array()
            .unwrap()
            .iter()
            .map(|a| a["criterion_id"].as_str().unwrap())
            .collect();
        assert_eq!(ids, ["gb10070-residential-day", "gb10070-residential-night", "vc-d"]);
        assert!(e["overall"]["vlz_db"].as_f64().is_some());
        assert_eq!(e["overall"]["vlz_weighting"], "iso2631_1985");
        assert!(e["jgj_vlmax_db"].as_f64().is_some() && e["vdb_max"].as_f64().is_some());
    }
    // The events lie where the record's 30 s RMS shows the load steps (10, 60, 100, 220, 360, 490,
    // 530 s windows of the raw data).
    let starts: Vec<f64> = events.iter().map(|e| e["trigger_s"].as_f64().unwrap()).collect();
    for (t, want) in starts.iter().zip([13.0, 63.0, 105.0, 226.0, 362.0, 495.0, 535.0]) {
        assert!((t - want).abs() < 8.0, "trigger {t} vs {want}: {starts:?}");
    }
    let h = std::fs::read_to_string(&html).unwrap();
    assert!(h.starts_with("<!DOCTYPE html>"));
    // One time history plus one spectrum per event, inline; nothing external.
    assert_eq!(h.matches("<svg").count(), 1 + events.len());
    // No scripts, no external resources (the SVG namespace URI is not a fetch).
    assert!(!h.contains("<script") && !h.contains("src=\"http") && !h.contains("href=\"http"));
    assert!(h.contains("VC-D") || h.contains("vc-d"));
}

/// The README's first command: the bundled simulated recording is labelled synthetic in the
/// table, the JSON and the report, and its near-tube passages are found.
#[test]
fn replay_of_the_synthetic_default_is_labelled_synthetic() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("replay.json");
    let html = dir.path().join("report.html");
    let rec = Path::new(env!("CARGO_MANIFEST_DIR")).join("recordings/tianjin-line3-synthetic.mcap");
    let table = ok(&[
        "replay",
        rec.to_str().unwrap(),
        "--json",
        json.to_str().unwrap(),
        "--report",
        html.to_str().unwrap(),
    ]);
    assert!(table.contains("SYNTHETIC recording"), "{table}");
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(doc["synthetic"], true);
    let events: usize = doc["sensors"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["events"].as_array().unwrap().len())
        .sum();
    assert_eq!(events, 16, "the 16 simulated near-tube passages");
    let h = std::fs::read_to_string(&html).unwrap();
    assert!(h.contains("SYNTHETIC recording"));
}

#[test]
fn analyze_json_has_the_documented_fields() {
    let out = ok(&["analyze", bundled().to_str().unwrap(), "--json"]);
    let doc: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(doc["schema"], "metrovib.analyze/1");
    let ch = &doc["channels"][0];
    assert_eq!(ch["topic"], "/vib/munich-bridge/acc01/accel");
    let ax = &ch["axes"][0];
    assert_eq!(ax["axis"], "z");
    assert_eq!(ax["sample_rate_hz"], 100.0);
    assert!((ax["duration_s"].as_f64().unwrap() - 720.0).abs() < 1e-6);
    for b in ax["bands"].as_array().unwrap() {
        for k in [
            "nominal_hz",
            "center_hz",
            "lower_hz",
            "upper_hz",
            "accel_rms",
            "accel_db",
            "velocity_rms",
            "velocity_db",
            "resolved",
        ] {
            assert!(!b[k].is_null(), "band field {k} missing: {b}");
        }
        let a = b["accel_rms"].as_f64().unwrap();
        let db = b["accel_db"].as_f64().unwrap();
        assert!((20.0 * (a / 1e-6).log10() - db).abs() < 1e-9);
    }
    for k in ["accel_rms", "val_db", "vlz_db", "vlz_weighting", "aw_wk", "mtvv"] {
        assert!(!ax["overall"][k].is_null(), "overall field {k} missing");
    }
    // Whole-record RMS of the real data (computed independently in Python from the CSV: the
    // mean-removed RMS of ACC01_z × 9.80665 is 1.48e-3 m/s²).
    let rms = ax["overall"]["accel_rms"].as_f64().unwrap();
    assert!((rms - 1.48e-3).abs() < 0.02e-3, "rms {rms}");
    // Band energy adds up to (at most) the total: Σ band ms ≤ total ms (bands cover 0.9–45 Hz).
    let sum: f64 = ax["bands"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| b["accel_rms"].as_f64().unwrap().powi(2))
        .sum();
    assert!(sum <= rms * rms * 1.05 && sum > rms * rms * 0.5, "Σ {sum} vs {}", rms * rms);
}

#[test]
fn csv_import_then_analyze_reads_a_known_tone() {
    // 60 s at 256 Hz: a 10 Hz sine of amplitude 1000 mm/s² on y, 5 mm/s² white-ish on z.
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("daq.csv");
    let mut s = String::from("time [s];AY [mm/s^2];AZ [mm/s^2]\n");
    for i in 0..(60 * 256) {
        let t = i as f64 / 256.0;
        let y = 1000.0 * (2.0 * std::f64::consts::PI * 10.0 * t).sin();
        let z = 5.0 * ((i * 7919 % 1000) as f64 / 500.0 - 1.0);
        s += &format!("{t:.6};{y:.6};{z:.6}\n");
    }
    std::fs::write(&csv, s).unwrap();
    let mcap = dir.path().join("daq.mcap");
    let out = ok(&[
        "import",
        "csv",
        csv.to_str().unwrap(),
        "--out",
        mcap.to_str().unwrap(),
        "--columns",
        "y=AY,z=AZ",
        "--sensor",
        "daq1",
    ]);
    // The rate comes from the time column (printed with 6 decimals, so the median interval is
    // rounded: 256.016 Hz, 0.006 % off; the rate option would give it exactly).
    assert!(out.contains("imported 15360 rows at 256.0"), "{out}");
    let doc: Value =
        serde_json::from_str(&ok(&["analyze", mcap.to_str().unwrap(), "--json"])).unwrap();
    let axes = doc["channels"][0]["axes"].as_array().unwrap();
    let y = axes.iter().find(|a| a["axis"] == "y").unwrap();
    let b10 = y["bands"].as_array().unwrap().iter().find(|b| b["nominal_hz"] == 10.0).unwrap();
    // 1 m/s² amplitude → RMS 0.7071 m/s² → 116.99 dB re 1e-6 m/s²; velocity 0.7071/(2π·10).
    assert!((b10["accel_db"].as_f64().unwrap() - 116.99).abs() < 0.05, "{b10}");
    let v = b10["velocity_rms"].as_f64().unwrap();
    assert!(
        (v / (std::f64::consts::FRAC_1_SQRT_2 / (2.0 * std::f64::consts::PI * 10.0)) - 1.0).abs()
            < 0.01,
        "{v}"
    );
}

#[test]
fn bad_site_reports_every_problem_with_key_paths() {
    let dir = tempfile::tempdir().unwrap();
    let good = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("calibration/tianjin-line3/site.toml"),
    )
    .unwrap();
    let bad = good
        .replacen("threshold_db = 10.0", "threshold_db = -4.0\nthreshold_dbb = 1.0", 1)
        .replacen("overlap = 0.75", "overlap = 1.5", 1);
    std::fs::write(dir.path().join("site.toml"), bad).unwrap();
    let out = run(&["check-site", dir.path().to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("site.toml"), "{err}");
    assert!(err.contains("detection.threshold_dbb"), "{err}");
    assert!(err.contains("analysis.overlap"), "{err}");
    assert!(err.contains("detection.threshold_db"), "{err}");
    // The shipped site is valid.
    let ok_out = ok(&["check-site"]);
    assert!(ok_out.contains("site tianjin-line3") && ok_out.contains("p36"), "{ok_out}");
}

#[test]
fn help_lists_subcommands_with_examples() {
    let h = ok(&["--help"]);
    for sub in ["replay", "analyze", "import", "check-site", "criteria", "Examples:"] {
        assert!(h.contains(sub), "--help lacks {sub}: {h}");
    }
    for sub in ["replay", "analyze", "check-site"] {
        assert!(ok(&[sub, "--help"]).contains("Example"), "{sub} --help has no example");
    }
    assert!(ok(&["import", "csv", "--help"]).contains("Examples:"));
    assert!(ok(&["criteria"]).contains("vc-e"));
}

/// Writes 120 s at 200 Hz of noise with one pass-by, a 2 s gap at 40 s, NaN samples in the
/// block at 70 s and a clipping flag on the block at 90 s.
fn write_damaged(path: &Path) {
    let fs = 200.0;
    let mut w = RecordingWriter::create(path, &WriterOptions::default()).unwrap();
    let ch = w.add_sensor("test", "s1", &SensorConstants::default()).unwrap();
    let mut idx = 0u64;
    for sec in 0..120u64 {
        if (40..42).contains(&sec) {
            idx += 200; // samples never written: a gap
            continue;
        }
        let z: Vec<f32> = (0..200)
            .map(|i| {
                let n = idx + i as u64;
                let t = n as f64 / fs;
                let noise = ((n * 7919 % 1000) as f64 / 500.0 - 1.0) * 1e-3;
                let burst = if (20.0..28.0).contains(&t) {
                    0.05 * (2.0 * std::f64::consts::PI * 12.5 * t).sin()
                } else {
                    0.0
                };
                let v = noise + burst;
                if sec == 70 && i == 17 {
                    f32::NAN
                } else {
                    v as f32
                }
            })
            .collect();
        let b = SampleBlock {
            sensor_id: "test/s1".into(),
            channel: String::new(),
            t0: TimestampNs(1_700_000_000_000_000_000 + (idx as f64 / fs * 1e9) as i64),
            sample_rate_hz: fs,
            first_sample_index: idx,
            x: vec![],
            y: vec![],
            z,
            flags: if sec == 90 { FLAG_CLIPPING } else { 0 },
        };
        w.write_sample_block(ch, &b).unwrap();
        idx += 200;
    }
    w.finish().unwrap();
}

#[test]
fn gaps_nan_and_clipping_are_reported_and_excluded() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("damaged.mcap");
    write_damaged(&f);
    let json = dir.path().join("r.json");
    ok(&["replay", f.to_str().unwrap(), "--json", json.to_str().unwrap()]);
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let s = &doc["sensors"][0];
    let kinds: Vec<&str> =
        s["quality"].as_array().unwrap().iter().map(|q| q["kind"].as_str().unwrap()).collect();
    assert!(
        kinds.contains(&"gap") && kinds.contains(&"non_finite") && kinds.contains(&"clipping"),
        "{kinds:?}"
    );
    // The NaN block and the clipped block (1 s each) are excluded; the gap holds no samples.
    assert!((s["excluded_s"].as_f64().unwrap() - 2.0).abs() < 1e-9, "{}", s["excluded_s"]);
    assert!((s["duration_s"].as_f64().unwrap() - 116.0).abs() < 1e-9);
    // The pass-by at 20–28 s is found and analysed; nothing NaN reaches the analysis.
    let ev = s["events"].as_array().unwrap();
    assert!(ev.iter().any(|e| (e["trigger_s"].as_f64().unwrap() - 20.0).abs() < 1.0), "{ev:?}");
    for e in ev {
        for b in e["bands"].as_array().unwrap() {
            assert!(b["accel_rms"].as_f64().is_some_and(f64::is_finite), "{b}");
        }
    }
    assert!(s["overall"]["accel_rms"].as_f64().unwrap().is_finite());
}

#[test]
fn truncated_recording_yields_what_is_readable_plus_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let bytes = std::fs::read(bundled()).unwrap();
    let cut = bytes.len() / 2;
    let f = dir.path().join("cut.mcap");
    std::fs::write(&f, &bytes[..cut]).unwrap();
    let json = dir.path().join("r.json");
    ok(&["replay", f.to_str().unwrap(), "--json", json.to_str().unwrap()]);
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let errors = doc["errors"].as_array().unwrap();
    assert!(!errors.is_empty());
    assert!(errors.iter().any(|e| e.as_str().unwrap().contains("offset")), "{errors:?}");
    let dur = doc["sensors"][0]["duration_s"].as_f64().unwrap();
    assert!(dur > 200.0 && dur < 720.0, "read {dur} s of a half file");
    assert!(!doc["sensors"][0]["events"].as_array().unwrap().is_empty());
}

#[test]
fn missing_file_is_a_clear_error() {
    let out = run(&["replay", "no/such/file.mcap"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no/such/file.mcap"), "{err}");
}

#[test]
fn predict_track_json_has_the_documented_fields() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("track.json");
    let html = dir.path().join("track.html");
    let out = ok(&[
        "predict",
        "track",
        "--track",
        "sfst",
        "--band-lo",
        "8",
        "--band-hi",
        "10",
        "--window-half-length",
        "8",
        "--receptance-freqs",
        "10,50",
        "--json",
        json.to_str().unwrap(),
        "--report",
        html.to_str().unwrap(),
    ]);
    assert!(out.contains("track sfst"), "{out}");
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(doc["schema"], "metrovib.predict-track/1");
    let f0 = doc["natural_frequency_hz"].as_f64().unwrap();
    assert!((f0 / 7.57 - 1.0).abs() < 0.02, "{f0}");
    let rec = doc["receptance"].as_array().unwrap();
    assert_eq!(rec.len(), 4);
    for r in rec {
        for k in ["freq_hz", "kind", "offset_m", "re", "im"] {
            assert!(!r[k].is_null(), "{k} missing in {r}");
        }
        // A passive track: the imaginary part of a point or moving receptance at the load is
        // negative under e^{+iωt} (energy flows into the track).
        assert!(r["im"].as_f64().unwrap() < 0.0, "{r}");
    }
    assert_eq!(rec[0]["kind"], "point");
    assert_eq!(rec[1]["kind"], "moving");
    let bands = doc["support_force_bands"].as_array().unwrap();
    assert_eq!(bands.len(), 2);
    assert!(bands
        .iter()
        .all(|b| b["nominal_hz"].is_f64() && b["level_db"].as_f64().unwrap().is_finite()));
    let il = doc["insertion_loss_bands"].as_array().unwrap();
    assert_eq!(il.len(), 2);
    assert!(il.iter().all(|b| b["cfst_db"].is_f64() && b["sfst_db"].is_f64()));
    assert!(doc["time_history"]["force_n"].as_array().unwrap().len() > 100);
    let h = std::fs::read_to_string(&html).unwrap();
    assert_eq!(h.matches("<svg").count(), 4);
}

#[test]
fn predict_track_rejects_a_speed_above_the_critical_speed() {
    let out = run(&["predict", "track", "--speed", "400", "--band-lo", "10", "--band-hi", "10"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("critical") && err.contains("400"), "{err}");
}
