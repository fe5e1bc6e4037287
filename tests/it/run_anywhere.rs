//! Commands do not depend on the working directory: run from `/`, the default site is the
//! bundled one (found beside the executable, under /usr/share/metrovib, or in the checkout the
//! binary was built from), `$METROVIB_SITE` overrides it, `--site` overrides both, `analyze`
//! loads no site unless one is given, and the bundled serve configuration resolves its paths
//! against the bundled data, not the working directory.

#![allow(clippy::unwrap_used)]

use metrovib::app::serve::settings::ServeSettings;
use metrovib::app::site_path;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `metrovib args` run in `/`, with `$METROVIB_SITE` set to `env_site` (or removed).
fn from_slash(args: &[&str], env_site: Option<&Path>) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_metrovib"));
    c.args(args).current_dir("/");
    match env_site {
        Some(s) => c.env(site_path::SITE_ENV, s),
        None => c.env_remove(site_path::SITE_ENV),
    };
    c.output().expect("run metrovib")
}

fn stdout_ok(o: &Output) -> String {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).to_string()
}

/// A copy of the bundled site with another id (to tell which site a command used).
fn other_site(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(root().join("calibration/tianjin-line3/site.toml")).unwrap();
    let text = text.replacen("id = \"tianjin-line3\"", "id = \"elsewhere\"", 1);
    assert!(text.contains("id = \"elsewhere\""));
    let site = dir.join("elsewhere");
    std::fs::create_dir_all(&site).unwrap();
    std::fs::write(site.join("site.toml"), text).unwrap();
    site
}

#[test]
fn the_default_site_is_found_from_any_directory_and_the_environment_overrides_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = stdout_ok(&from_slash(&["check-site"], None));
    assert!(out.starts_with("site tianjin-line3 "), "{out}");
    assert!(out.contains(&root().join("calibration/tianjin-line3/site.toml").display().to_string()));

    let other = other_site(dir.path());
    let out = stdout_ok(&from_slash(&["check-site"], Some(&other)));
    assert!(out.starts_with("site elsewhere "), "{out}");
    // --site beats $METROVIB_SITE
    let bundled = root().join("calibration/tianjin-line3");
    let out = stdout_ok(&from_slash(&["check-site", bundled.to_str().unwrap()], Some(&other)));
    assert!(out.starts_with("site tianjin-line3 "), "{out}");

    // replay of the bundled recording from /, with the default site
    let json = dir.path().join("r.json");
    let rec = root().join("recordings/tianjin-line3-synthetic.mcap");
    let args = ["replay", rec.to_str().unwrap(), "--json", json.to_str().unwrap()];
    stdout_ok(&from_slash(&args, None));
    let doc: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    assert_eq!(doc["site_id"], "tianjin-line3");
    assert_eq!(doc["sensors"][0]["events"].as_array().unwrap().len(), 16);
}

#[test]
fn analyze_uses_a_site_only_when_asked() {
    let rec = root().join("recordings/munich-bridge.mcap");
    let rec = rec.to_str().unwrap();
    // No site: the built-in settings, nothing assessed; a site that does not exist is not read.
    let js = stdout_ok(&from_slash(&["analyze", rec, "--json"], None));
    let plain: serde_json::Value = serde_json::from_str(&js).unwrap();
    assert_eq!(plain["schema"], "metrovib.analyze/1");
    assert!(!plain["channels"].as_array().unwrap().is_empty());
    // With the bundled site asked for, the same band levels (same analysis settings).
    let bundled = root().join("calibration/tianjin-line3");
    let args = ["analyze", rec, "--json", "--site", bundled.to_str().unwrap()];
    let with: serde_json::Value =
        serde_json::from_str(&stdout_ok(&from_slash(&args, None))).unwrap();
    assert_eq!(plain["analysis"], with["analysis"]);
    assert_eq!(plain["channels"][0]["bands"], with["channels"][0]["bands"]);
    // $METROVIB_SITE is a request for a site: a missing one is an error naming it.
    let o = from_slash(&["analyze", rec, "--json"], Some(Path::new("/nonexistent-site")));
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("/nonexistent-site"));
}

#[test]
fn the_bundled_serve_configuration_resolves_against_the_bundled_data() {
    let c = ServeSettings::bundled().unwrap();
    assert!(c.site.is_absolute() && c.site.join("site.toml").is_file(), "{}", c.site.display());
    assert_eq!(c.replay.len(), 1);
    assert!(c.replay[0].path.is_absolute() && c.replay[0].path.is_file());
    assert_eq!(site_path::bundled_root().unwrap(), root());
}
