//! A monitoring-only site: `site.toml` with sensors, criteria, analysis and detection but no
//! `[model]`. It loads; `replay` and `analyze` run on it; the commands that need the physical
//! model (`predict`, `bandgap`, `design`, `simulate`, `calibrate`, and `serve` with
//! `[calibration]`) fail with one message that names the missing sections.

#![allow(clippy::unwrap_used)]

use metrovib::config::Site;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The bundled site without its `[model]` part, written to `dir/site.toml`.
fn monitoring_site(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(root().join("calibration/tianjin-line3/site.toml")).unwrap();
    let cut = text.find("[[model.soil.layers]]").expect("the bundled site has a model");
    let site = dir.join("site");
    std::fs::create_dir_all(&site).unwrap();
    std::fs::write(site.join("site.toml"), &text[..cut]).unwrap();
    assert!(!text[..cut].contains("[model"), "the cut left a model section");
    site
}

fn metrovib(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_metrovib"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("run metrovib")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

/// What the `NoModel` error must name.
fn names_the_missing_sections(text: &str) {
    assert!(text.contains("has no [model]"), "{text}");
    for s in ["[model.soil]", "[model.tunnel]", "[model.fe]", "[model.train]", "[model.track]"] {
        assert!(text.contains(s), "{s} missing in: {text}");
    }
    assert!(text.contains("[model.irregularity]") && text.contains("[model.piles]"), "{text}");
}

#[test]
fn a_site_without_a_model_loads_and_runs_replay_and_analyze() {
    let dir = tempfile::tempdir().unwrap();
    let site = monitoring_site(dir.path());
    let s = Site::load(&site).unwrap_or_else(|e| panic!("{e}"));
    assert!(s.model_site.is_none());
    let full = Site::load(&root().join("calibration/tianjin-line3")).unwrap();
    assert_eq!(s.sensors, full.sensors, "the sensors are kept");
    names_the_missing_sections(&s.model().unwrap_err().to_string());

    // replay: the same events as with the full site (the model plays no part in monitoring).
    let json = dir.path().join("replay.json");
    let site_arg = site.to_str().unwrap();
    let rec = "recordings/tianjin-line3-synthetic.mcap";
    let o = metrovib(&["replay", rec, "--site", site_arg, "--json", json.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let doc: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let golden: serde_json::Value = serde_json::from_slice(
        &std::fs::read(root().join("tests/data/golden/replay.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(doc["schema"], "metrovib.replay/1");
    let events = doc["sensors"][0]["events"].as_array().unwrap();
    assert_eq!(events.len(), 16, "the bundled recording's 16 passages");
    assert_eq!(doc["sensors"], golden["sensors"], "monitoring does not depend on [model]");

    let o = metrovib(&["check-site", site_arg]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("model: none"));

    let o = metrovib(&["analyze", "recordings/munich-bridge.mcap", "--site", site_arg, "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let a: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(a["schema"], "metrovib.analyze/1");
}

#[test]
fn commands_that_need_the_model_name_the_missing_sections() {
    let dir = tempfile::tempdir().unwrap();
    let site = monitoring_site(dir.path());
    let s = site.to_str().unwrap();
    for args in [
        vec!["predict", "track", "--site", s],
        vec!["predict", "ground", "--site", s],
        vec!["bandgap", "--site", s],
        vec!["design", "piles", "--site", s],
        vec!["mesh", "--site", s],
        vec!["calibrate", "--site", s, "recordings/tianjin-line3-synthetic.mcap"],
        vec!["simulate", "--site", s, "--out", "/nonexistent/x-synthetic.mcap"],
    ] {
        let o = metrovib(&args);
        assert!(!o.status.success(), "{args:?} succeeded without a model");
        names_the_missing_sections(&stderr(&o));
    }

    // serve: [calibration] needs the model; without it the same site is a valid daemon site.
    let cfg = |calibration: bool| {
        let p = dir.path().join(format!("serve-{calibration}.toml"));
        std::fs::write(
            &p,
            format!(
                "site = {s:?}\nstate_dir = {:?}\n[calibration]\nenabled = {calibration}\n",
                dir.path().join("state").to_str().unwrap()
            ),
        )
        .unwrap();
        p
    };
    let o = metrovib(&["check-config", cfg(true).to_str().unwrap()]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(e.contains("[calibration] is enabled"), "{e}");
    names_the_missing_sections(&e);
    let o = metrovib(&["check-config", cfg(false).to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
}
