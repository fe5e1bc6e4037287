//! Issue 6 end to end on the bundled synthetic recording (`recordings/tianjin-line3-synthetic.mcap`:
//! 16 near-tube passages, the irregularity rising 0.5 dB per passage from passage 7): the real
//! `metrovib serve` replays it with the bundled `[calibration]` settings, calibrates
//! continuously (the recursive filter, snapshots written atomically), and raises a
//! `calibration_drift` alarm through the alert engine after the simulated trend has crossed
//! the 3 dB threshold, and not before. The truth comes from the recording's `metrovib.truth`
//! metadata. The site is a temporary copy (site file, transfer cache and the committed forward
//! tables); the daemon writes its snapshots under its state directory, never into the site.

// Helpers of this test binary are not #[test] fns, so allow-unwrap-in-tests does not reach them.
#![allow(clippy::unwrap_used)]

use crate::serve_common;
use serve_common as sc;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// (pass time ns, roughness offset dB) of every simulated passage.
fn truth(recording: &Path) -> Vec<(i64, f64)> {
    let bytes = std::fs::read(recording).unwrap();
    let summary = mcap::read::Summary::read(&bytes).unwrap().unwrap();
    for idx in &summary.metadata_indexes {
        let m = mcap::read::metadata(&bytes, idx).unwrap();
        if m.name == "metrovib.truth" {
            let v: serde_json::Value = serde_json::from_str(&m.metadata["json"]).unwrap();
            return v["passages"]
                .as_array()
                .unwrap()
                .iter()
                .map(|p| {
                    (p["time_ns"].as_i64().unwrap(), p["roughness_offset_db"].as_f64().unwrap())
                })
                .collect();
        }
    }
    panic!("no metrovib.truth metadata in {}", recording.display());
}

/// The bundled recording and its truth.
fn bundled() -> (PathBuf, Vec<(i64, f64)>) {
    let recording = sc::root().join("recordings/tianjin-line3-synthetic.mcap");
    let passages = truth(&recording);
    (recording, passages)
}

/// Runs `metrovib calibrate ARGS… --no-snapshot --cached-tables-only --json <dir>/cal.json
/// RECORDING` from the crate root and returns the document (the committed forward tables must
/// match: a stale table fails at once instead of a 20-minute rebuild).
fn calibrate_json(dir: &Path, args: &[&str], recording: &Path) -> serde_json::Value {
    let json = dir.join("cal.json");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_metrovib"))
        .current_dir(sc::root())
        .arg("calibrate")
        .args(args)
        .args(["--no-snapshot", "--cached-tables-only", "--json", json.to_str().unwrap()])
        .arg(recording)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap()
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), target).unwrap();
        }
    }
}

/// Runs the real daemon on `recording` with the bundled `[calibration]` section (plus
/// `extra` lines in it) on a temporary copy of the site; returns (temp dir, site dir, log).
fn serve_calibrating(recording: &Path, extra: &str) -> (tempfile::TempDir, PathBuf, String) {
    let root = sc::root();
    let dir = tempfile::tempdir().unwrap();
    let site = dir.path().join("site");
    std::fs::create_dir_all(&site).unwrap();
    let src = root.join("calibration/tianjin-line3");
    std::fs::copy(src.join("site.toml"), site.join("site.toml")).unwrap();
    copy_dir(&src.join("transfer"), &site.join("transfer"));
    copy_dir(&src.join("calibration-cache"), &site.join("calibration-cache"));
    let bundled = std::fs::read_to_string(src.join("serve.toml")).unwrap();
    let cal = &bundled[bundled.find("[calibration]").expect("bundled [calibration]")..];
    let cal: String = cal
        .lines()
        .filter(|l| extra.lines().all(|e| e.split('=').next() != l.split('=').next()))
        .collect::<Vec<_>>()
        .join("\n");
    let cfg = dir.path().join("serve.toml");
    std::fs::write(
        &cfg,
        format!(
            "site = {site:?}\nstate_dir = {state:?}\ninterval_s = 10.0\n[http]\nlisten = \
             \"127.0.0.1:0\"\n[[sources.replay]]\npath = {rec:?}\npacing = \"fast\"\n{cal}\n{extra}\n",
            site = site.display().to_string(),
            state = dir.path().join("state").display().to_string(),
            rec = recording.display().to_string(),
        ),
    )
    .unwrap();
    let mut child = sc::spawn(&cfg, &["--exit-at-end"], &[]);
    let status = sc::wait(&mut child, Duration::from_secs(300));
    let log = sc::log(&cfg);
    assert!(status.success(), "serve failed: {log}");
    (dir, site, log)
}

/// Mean irregularity correction over the nodes the data inform (λ ≤ 2.6 m at 6.3–50 Hz and
/// 15 m/s), dB.
fn mean_nodes(s: &metrovib::calibrate::Snapshot) -> f64 {
    let v: Vec<f64> = s
        .parameters
        .iter()
        .filter(|p| {
            matches!(p.kind, metrovib::calibrate::ParamKind::RoughnessNode { wavelength_m }
                if wavelength_m <= 2.6)
        })
        .map(|p| p.value)
        .collect();
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

#[test]
fn serve_calibrates_the_bundled_recording_and_raises_drift_after_the_trend() {
    let (recording, passages) = bundled();
    let (dir, site, log) = serve_calibrating(&recording, "");
    assert!(!site.join("snapshots").exists(), "the daemon wrote into the site");

    // Continuous calibration: a snapshot every few passages and one at the end, recursive,
    // on ordinary track, covering the replayed passages.
    let snaps = metrovib::app::calibration_model::snapshot_files::list_in(
        &dir.path().join("state/snapshots"),
    )
    .unwrap();
    assert!(snaps.len() >= 3, "{} snapshots; log: {log}", snaps.len());
    let (_, last) = metrovib::app::calibration_model::snapshot_files::latest_in(&[dir
        .path()
        .join("state/snapshots")])
    .unwrap()
    .unwrap();
    assert_eq!(last.estimator, "recursive");
    assert_eq!(last.variant.as_deref(), Some("ordinary"));
    let accepted = last.window.passages;
    assert!(accepted + last.window.rejected >= 14, "{accepted} accepted: {log}");
    // every passage took its speed and tube from the replayed /trains topic
    assert_eq!(
        last.window.train_log_passages,
        accepted + last.window.rejected,
        "passages without a train-log match: {log}"
    );
    // The recovered irregularity rises with the truth (0 dB up to passage 6, +5 dB at 16):
    // mean over the nodes the data inform (λ ≤ 2.6 m at 6.3–50 Hz and 15 m/s), from the first
    // snapshot (after 4 passages) to the last. The random-walk filter lags a ramp, so the rise
    // is less than the truth's; it must be clearly positive and not overshoot.
    let first_snap = metrovib::app::calibration_model::snapshot_files::read(&snaps[0]).unwrap();
    let (m0, m1) = (mean_nodes(&first_snap), mean_nodes(&last));
    let truth_end = passages.last().unwrap().1;
    eprintln!(
        "snapshots: {}; first after {} passages: {m0:+.2} dB; last after {accepted} accepted, \
         {} rejected: {m1:+.2} dB (truth 0 → {truth_end:+.2} dB)",
        snaps.len(),
        first_snap.window.passages,
        last.window.rejected,
    );
    assert!(m1 - m0 > 1.5 && m1 < truth_end + 1.0, "recovered {m0:+.2} → {m1:+.2} dB");

    // Drift: the alarm comes after the truth crosses 3 dB, never before.
    let threshold = 3.0;
    let crossing = passages.iter().find(|p| p.1 >= threshold).expect("the trend crosses").0;
    let c = sc::db(&dir.path().join("state"));
    let mut stmt = c
        .prepare(
            "SELECT band, severity, value, starts_at_ns FROM alerts WHERE criterion = \
             'calibration_drift' AND status = 'raised' ORDER BY seq",
        )
        .unwrap();
    let raised: Vec<(String, String, f64, i64)> = stmt
        .query_map([], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?)))
        .unwrap()
        .map(Result::unwrap)
        .collect();
    for r in &raised {
        eprintln!("drift {} Hz {} at {:+.2} dB, {} ns", r.0, r.1, r.2, r.3);
    }
    let alarms: Vec<&(String, String, f64, i64)> =
        raised.iter().filter(|r| r.1 == "alarm").collect();
    assert!(!alarms.is_empty(), "no drift alarm; raised: {raised:?}");
    // An alarm is stamped with its passage's event start, a few seconds before the logged
    // pass time: it belongs to the passage nearest in time.
    let first = alarms.iter().map(|r| r.3).min().unwrap();
    let passage_of = |t: i64| {
        passages.iter().enumerate().min_by_key(|(_, p)| (p.0 - t).abs()).map(|(k, _)| k).unwrap()
    };
    let crossing_k = passage_of(crossing);
    let first_k = passage_of(first);
    assert!(
        first_k >= crossing_k,
        "alarm with passage {} before the truth crossed {threshold} dB at passage {}",
        first_k + 1,
        crossing_k + 1
    );
    eprintln!(
        "first drift alarm with passage {} ({} passage(s) after the truth crossed {threshold} dB \
         at passage {})",
        first_k + 1,
        first_k - crossing_k,
        crossing_k + 1
    );
}

/// The batch path of `metrovib calibrate` on the same recording (the committed forward tables,
/// so no table build): with the soil loss factor fixed (one receiver cannot separate it from
/// the short-wave irregularity, and the fit says so when it is free), the parametric
/// irregularity level recovers the truth's mean offset within 1 dB and its posterior
/// uncertainty (2.5σ), and the per-passage offsets follow the simulated trend.
#[test]
fn batch_fit_recovers_the_irregularity_level_of_the_bundled_recording() {
    let (recording, passages) = bundled();
    let dir = tempfile::tempdir().unwrap();
    let args = ["--variant", "ordinary", "--roughness", "parametric", "--fixed-soil"];
    let doc = calibrate_json(dir.path(), &args, &recording);
    let level = doc["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["name"] == "roughness_level")
        .unwrap()
        .clone();
    let (v, sd) = (level["value"].as_f64().unwrap(), level["std"].as_f64().unwrap());
    let truth_mean = passages.iter().map(|p| p.1).sum::<f64>() / passages.len() as f64;
    let offsets: Vec<f64> = doc["passages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["offset_db"].as_f64().unwrap())
        .collect();
    assert_eq!(offsets.len(), passages.len(), "every passage is used");
    let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
    let rise = mean(&offsets[12..]) - mean(&offsets[..6]);
    let truth: Vec<f64> = passages.iter().map(|p| p.1).collect();
    let truth_rise = mean(&truth[12..]) - mean(&truth[..6]);
    eprintln!(
        "level {v:+.2} ± {sd:.2} dB (truth mean {truth_mean:+.2}); offsets rise {rise:+.2} dB \
         (truth {truth_rise:+.2}); misfit {} → {} dB",
        doc["misfit_db_before"], doc["misfit_db_after"]
    );
    assert!((v - truth_mean).abs() < 1.0, "level {v} vs {truth_mean}");
    assert!((v - truth_mean).abs() < 2.5 * sd, "level {v} ± {sd} vs {truth_mean}");
    assert!((rise - truth_rise).abs() < 1.5, "offsets rise {rise} vs {truth_rise}");
}

/// The recursive filter tracks a roughness **step** in a simulated recording
/// (`tests/data/sim-step/step-synthetic.mcap`: 10 near-tube passages, seed 2, the irregularity
/// +4 dB from passage 5 on). With a snapshot after every passage: the recovered level stays
/// within 1.5 dB of 0 before the step, comes within 1.5 dB of the step within 5 passages after
/// it (measured: 4; within 1 dB after 6), and no drift alarm is raised before the step.
#[test]
fn serve_tracks_a_roughness_step_in_a_simulated_recording() {
    let recording = sc::root().join("tests/data/sim-step/step-synthetic.mcap");
    let passages = truth(&recording);
    let step_at = passages.iter().position(|p| p.1 > 0.0).expect("a step");
    let step = passages[step_at].1;
    let (dir, site, log) = serve_calibrating(&recording, "snapshot_every = 1");
    assert!(!site.join("snapshots").exists(), "the daemon wrote into the site");
    let snaps = metrovib::app::calibration_model::snapshot_files::list_in(
        &dir.path().join("state/snapshots"),
    )
    .unwrap();
    let mut track: Vec<(u64, f64)> = snaps
        .iter()
        .map(|p| {
            let s = metrovib::app::calibration_model::snapshot_files::read(p).unwrap();
            (s.window.passages + s.window.rejected, mean_nodes(&s))
        })
        .collect();
    track.dedup_by_key(|t| t.0);
    eprintln!("(passages seen, recovered dB): {track:?}; truth step {step:+.1} dB after passage {step_at}");
    assert!(track.len() >= passages.len() - 1, "{track:?}: {log}");
    let before = track.iter().filter(|t| (t.0 as usize) <= step_at).map(|t| t.1);
    for v in before {
        assert!(v.abs() < 1.5, "before the step: {v:+.2} dB");
    }
    let within = track
        .iter()
        .find(|t| (t.0 as usize) > step_at && (t.1 - step).abs() < 1.5)
        .map(|t| t.0 as usize - step_at)
        .unwrap_or_else(|| panic!("never within 1.5 dB of {step} dB: {track:?}"));
    eprintln!("within 1.5 dB of the step after {within} passage(s)");
    assert!(within <= 5, "{within} passages to track the step: {track:?}");
    let c = sc::db(&dir.path().join("state"));
    let early: i64 = c
        .query_row(
            "SELECT COUNT(*) FROM alerts WHERE criterion = 'calibration_drift' AND \
             status = 'raised' AND severity = 'alarm' AND starts_at_ns < ?1",
            [passages[step_at].0 - 30_000_000_000],
            |r| r.get(0),
        )
        .unwrap();
    assert_eq!(early, 0, "a drift alarm before the step");
}

/// A batch fit in which the soil loss factor is identifiable: three receivers (20, 36 and
/// 50 m; `tests/data/sim-multi/`, 48 passages, three irregularity lines per band, the site's
/// irregularity and η = 0.06). Sensors x20 and x50 are added to a copy of the site; its
/// forward tables (`--ensemble-seeds 16 --table-lines-per-band 3`: three lines per band like
/// the recording; 31.5 min to build in release while other work ran) are the committed
/// `tests/data/sim-multi/calibration-cache/`. The fit reports the setup identifiable and
/// recovers η within the issue's ±20 % and 2.5σ (2026-12-20: 0.0602 ± 0.0013). Irregularity,
/// truth 0 dB everywhere: in one-third-octave wavelength bands every node is within the issue's
/// ±1 dB (worst −0.80 ± 0.28 at 1.63 m, 2.8σ; every other node within 2.0σ), the mean
/// −0.26 dB; in octave bands (`--nodes-per-octave 1`) every node is within ±1 dB and 1.8σ.
/// The one-line tables (every table before) left nodes at −1.02 and +0.96 dB, 3.2–3.4σ
/// (README "Calibration").
#[test]
fn batch_fit_with_three_receivers_recovers_the_soil_loss_factor() {
    let root = sc::root();
    let recording = root.join("tests/data/sim-multi/multi-synthetic.mcap");
    let dir = tempfile::tempdir().unwrap();
    let site = dir.path().join("site");
    std::fs::create_dir_all(&site).unwrap();
    let src = root.join("calibration/tianjin-line3");
    copy_dir(&src.join("transfer"), &site.join("transfer"));
    // the forward tables of this site text and recording (24-realisation ensemble, ≈ 20 min to
    // build in the dev profile), built once with the same command and committed
    copy_dir(&root.join("tests/data/sim-multi/calibration-cache"), &site.join("calibration-cache"));
    let text = std::fs::read_to_string(src.join("site.toml")).unwrap();
    let a = text.find("[[sensors]]\nid = \"p36\"").unwrap();
    let b = a + text[a..].find("# ----").unwrap();
    let block = &text[a..b];
    let mut extra = String::new();
    for x in [20, 50] {
        extra += &block
            .replace("id = \"p36\"", &format!("id = \"x{x}\""))
            .replace("/p36/accel", &format!("/x{x}/accel"))
            .replace("position_m = [36.0, 0.0, 0.0]", &format!("position_m = [{x}.0, 0.0, 0.0]"))
            .replace(
                "distance_from_centreline_m = 36.0",
                &format!("distance_from_centreline_m = {x}.0"),
            );
    }
    std::fs::write(site.join("site.toml"), format!("{}{extra}{}", &text[..b], &text[b..])).unwrap();
    let fit = |extra: &[&str]| {
        let mut args = vec![
            "--site",
            site.to_str().unwrap(),
            "--variant",
            "ordinary",
            "--ensemble-seeds",
            "16",
            "--table-lines-per-band",
            "3",
        ];
        args.extend_from_slice(extra);
        let doc = calibrate_json(dir.path(), &args, &recording);
        assert_eq!(doc["identifiable"], true, "{}", doc["warnings"]);
        assert_eq!(doc["passages"].as_array().unwrap().len(), 48);
        let params = doc["parameters"].as_array().unwrap().clone();
        let eta = params.iter().find(|p| p["name"] == "soil_loss_factor").unwrap();
        let (e, sd) = (eta["value"].as_f64().unwrap(), eta["std"].as_f64().unwrap());
        assert!((e / 0.06 - 1.0).abs() < 0.2, "η = {e}");
        assert!((e - 0.06).abs() < 2.5 * sd, "η = {e} ± {sd}");
        let nodes: Vec<(String, f64, f64)> = params
            .iter()
            .filter(|p| p["name"].as_str().unwrap().starts_with("roughness["))
            .map(|p| {
                let name = p["name"].as_str().unwrap().to_string();
                (name, p["value"].as_f64().unwrap(), p["std"].as_f64().unwrap())
            })
            .collect();
        let mean = nodes.iter().map(|n| n.1).sum::<f64>() / nodes.len() as f64;
        let within = nodes.iter().filter(|n| n.1.abs() < 1.0).count();
        eprintln!(
            "{extra:?}: η = {e:.4} ± {sd:.4} (truth 0.06); nodes {:?}; mean {mean:+.2} dB, \
             {within} of {} within 1 dB",
            nodes.iter().map(|n| format!("{} {:+.2}±{:.2}", n.0, n.1, n.2)).collect::<Vec<_>>(),
            nodes.len()
        );
        // one one-third-octave node is at 2.8σ, every other node of both fits within 2σ
        for (name, v, s) in &nodes {
            assert!(v.abs() < 3.0 * s, "{name}: {v:+.2} dB against its posterior σ {s:.2}");
        }
        let beyond = nodes.iter().filter(|n| n.1.abs() > 2.5 * n.2).count();
        assert!(beyond <= 1, "{beyond} nodes beyond 2.5σ");
        (nodes, mean)
    };
    // one-third-octave wavelength bands (the default)
    let (nodes, mean) = fit(&[]);
    assert_eq!(nodes.len(), 11);
    assert!(mean.abs() < 0.3, "mean irregularity correction {mean:+.2} dB");
    for (name, v, _) in &nodes {
        assert!(v.abs() < 1.0, "{name}: {v:+.2} dB (issue: ±1 dB)");
    }
    // octave wavelength bands: the issue's ±1 dB per band
    let (nodes, _) = fit(&["--nodes-per-octave", "1"]);
    assert_eq!(nodes.len(), 4);
    for (name, v, s) in &nodes {
        assert!(v.abs() < 1.0, "{name}: {v:+.2} dB (issue: ±1 dB)");
        assert!(v.abs() < 2.5 * s, "{name}: {v:+.2} dB against its posterior σ {s:.2}");
    }
}
