//! The shipped site loads; broken files report every problem with its key path and file name.

use metrovib::config::{Axis, ConfigError, Site, VlzWeighting};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn shipped() -> Site {
    Site::load(&root().join("calibration/tianjin-line3")).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn shipped_site_loads_from_dir_and_file() {
    let site = shipped();
    assert_eq!(site.id, "tianjin-line3");
    assert!(site.file.ends_with("calibration/tianjin-line3/site.toml"));
    let by_file = Site::load(&root().join("calibration/tianjin-line3/site.toml")).unwrap();
    assert_eq!(by_file, site);
    assert_eq!(site.sensors.len(), 1);
    let p36 = site.sensor("p36").unwrap();
    assert_eq!(p36.distance_from_centreline_m, 36.0);
    assert_eq!(p36.profile.sample_rate_hz, Some(1024.0));
    assert_eq!(p36.profile.range_g, Some(0.12));
    assert_eq!(p36.profile.axes, vec![Axis::Z, Axis::X]);
    let ids: Vec<_> = p36.profile.criteria.iter().map(|c| c.criterion_id.as_str()).collect();
    let mut sorted = ids.clone();
    sorted.sort();
    assert_eq!(ids, sorted, "criteria sorted by id");
    assert!(ids.contains(&"vc-d") && ids.contains(&"gb10070-residential-night"));
    assert!(p36.profile.criteria.iter().all(|c| c.warning_margin_db == 3.0));
    assert_eq!(site.analysis.vlz_weighting, VlzWeighting::Iso2631_1985);
    assert_eq!((site.analysis.band_lo_n, site.analysis.band_hi_n), (0, 23));
    assert_eq!(site.detection.threshold_db, 10.0);
    // model values reach the validated site in SI
    let m = site.model().unwrap();
    assert_eq!(m.soil.layers.len(), 3);
    assert_eq!(m.soil.layers[1].youngs_modulus_pa, 458.0e6);
    assert!((m.train.speed_m_s() - 15.0).abs() < 1e-12);
    assert_eq!(m.tunnel.invert_depth_m(), 21.0);
    let sfst = m.fst_variant("sfst").unwrap();
    assert!((sfst.natural_frequency_hz() - 7.572).abs() < 0.01);
    assert!((m.fe.rayleigh.damping_at(10.0) - 0.0059).abs() < 2e-4);
}

#[test]
fn shipped_site_known_warnings() {
    let site = shipped();
    let paths: Vec<_> = site.warnings.iter().map(|w| w.path.as_str()).collect();
    for want in [
        "model.soil.layers[2].shear_wave_velocity_m_s",
        "model.fe.height_m",
        "model.irregularity.wavelength_min_m",
        "model.piles.local_resonance.sleeve.shear_wave_velocity_m_s",
        "model.piles.local_resonance.core.p_wave_velocity_m_s",
    ] {
        assert!(paths.contains(&want), "missing warning {want}: {paths:#?}");
    }
    assert!(!paths.iter().any(|p| p.starts_with("model.soil.layers[1]")), "{paths:#?}");
    assert!(!paths.iter().any(|p| p.starts_with("model.fst")), "{paths:#?}");
}

#[test]
fn topic_lookup_falls_back_to_default_profile() {
    let site = shipped();
    let m = site.sensor_for_topic("/vib/tianjin-line3/p36/accel");
    assert_eq!(m.sensor.map(|s| s.id.as_str()), Some("p36"));
    let d = site.sensor_for_topic("/vib/elsewhere/accel");
    assert!(d.sensor.is_none());
    assert_eq!(d.profile, &site.default_sensor);
    assert_eq!(d.profile.axes, vec![Axis::Z]);
}

/// A broken copy of the shipped file, generated so that it cannot drift from the schema:
/// two unknown keys, two bad values, an unknown criterion and a negative thickness.
fn write_bad_site(dir: &Path) -> PathBuf {
    let good = std::fs::read_to_string(root().join("calibration/tianjin-line3/site.toml"))
        .expect("shipped site");
    let mut bad = good.clone();
    for (from, to) in [
        ("threshold_db = 10.0\n", "threshold_db = 10.0\nthreshhold_margin_db = 2.0\n"),
        ("thickness_m = 3.0\n", "thickness_m = -3.0\ncolour = \"brown\"\n"),
        ("poisson_ratio = 0.36\n", "poisson_ratio = 0.62\n"),
        ("{ id = \"vc-e\" },", "{ id = \"vc-z\" },"),
        ("overlap = 0.75", "overlap = 1.5"),
    ] {
        assert!(bad.contains(from), "shipped site.toml no longer contains {from:?}");
        bad = bad.replacen(from, to, 1);
    }
    let file = dir.join("site.toml");
    std::fs::write(&file, bad).expect("write bad site");
    file
}

#[test]
fn bad_file_reports_every_problem_with_paths_and_file_name() {
    let tmp = tempfile::tempdir().unwrap();
    let written = write_bad_site(tmp.path());
    let err = Site::load(tmp.path()).unwrap_err();
    let text = err.to_string();
    let ConfigError::Invalid { path: file, problems } = &err else { panic!("{text}") };
    assert_eq!(file, &written);
    assert!(text.contains(&written.display().to_string()), "{text}");
    let has = |path: &str, needle: &str| {
        problems.iter().any(|p| p.path == path && p.message.contains(needle))
    };
    assert!(has("detection.threshhold_margin_db", "unknown key"), "{text}");
    assert!(has("model.soil.layers[0].colour", "unknown key"), "{text}");
    assert!(has("model.soil.layers[0].thickness_m", "-3 must be positive"), "{text}");
    assert!(has("model.soil.layers[2].poisson_ratio", "0.62 is outside (0, 0.5)"), "{text}");
    assert!(has("sensors[0].criteria[1]", "unknown criterion \"vc-z\""), "{text}");
    assert!(has("analysis.overlap", "1.5 is outside [0, 1)"), "{text}");
    assert_eq!(problems.len(), 6, "{text}");
}

fn load_str(text: &str) -> Result<Site, ConfigError> {
    Site::from_toml_str(text, Path::new("mem/site.toml"), Path::new("mem"))
}

#[test]
fn syntax_and_type_errors_name_the_file() {
    let err = load_str("schema_version = = 1").unwrap_err();
    assert!(matches!(err, ConfigError::Syntax { .. }));
    assert!(err.to_string().contains("mem/site.toml"), "{err}");
    let good = std::fs::read_to_string(root().join("calibration/tianjin-line3/site.toml")).unwrap();
    let typed = good.replacen("range_g = 0.12", "range_g = \"0.12 g\"", 1);
    let err = load_str(&typed).unwrap_err().to_string();
    assert!(err.contains("sensors[0].range_g"), "{err}");
    let missing = good.replacen("hysteresis_db = 3.0\n", "", 1);
    let err = load_str(&missing).unwrap_err().to_string();
    assert!(err.contains("detection.hysteresis_db: required key is missing"), "{err}");
}

#[test]
fn cross_checks_nyquist_and_enums() {
    let good = std::fs::read_to_string(root().join("calibration/tianjin-line3/site.toml")).unwrap();
    let slow = good.replacen("sample_rate_hz = 1024.0", "sample_rate_hz = 256.0", 1);
    let err = load_str(&slow).unwrap_err().to_string();
    assert!(err.contains("sensors[0].sample_rate_hz") && err.contains("Nyquist"), "{err}");
    let bad_enum = good.replacen("vlz_weighting = \"iso2631_1985\"", "vlz_weighting = \"wk\"", 1);
    let err = load_str(&bad_enum).unwrap_err().to_string();
    assert!(err.contains("analysis.vlz_weighting: unknown value \"wk\""), "{err}");
    let dup = good.replacen("{ id = \"vc-e\" },", "{ id = \"vc-d\" },", 1);
    let err = load_str(&dup).unwrap_err().to_string();
    assert!(err.contains("assigned twice"), "{err}");
}

/// Materials given as (Vs, Vp, ρ) alone, in the site file: the rubber sleeve under its
/// printed speeds and a soil layer; (E, ν) follow from the speeds. Giving neither pair is one
/// problem naming both.
#[test]
fn site_materials_may_be_given_as_velocities_only() {
    let good = std::fs::read_to_string(root().join("calibration/tianjin-line3/site.toml")).unwrap();
    let sleeve = good.replacen("youngs_modulus_pa = 0.3e6\npoisson_ratio = 0.463\n", "", 1);
    assert_ne!(sleeve, good, "the sleeve's (E, ν) lines moved");
    let clay = sleeve.replacen(
        "youngs_modulus_pa = 458.0e6\npoisson_ratio = 0.45\nshear_wave_velocity_m_s = 290.0\n",
        "shear_wave_velocity_m_s = 290.0\np_wave_velocity_m_s = 956.0\n",
        1,
    );
    assert_ne!(clay, sleeve, "the silty clay's lines moved");
    let site = load_str(&clay).unwrap_or_else(|e| panic!("{e}"));
    let s = &site.model().unwrap().piles.local_resonance.sleeve;
    assert!((s.vs_m_s() - 39.0).abs() < 1e-9 && (s.vp_m_s() - 969.0).abs() < 1e-9);
    assert!((s.poisson_ratio - 0.4992).abs() < 1e-4, "{}", s.poisson_ratio);
    let l = &site.model().unwrap().soil.layers[1];
    assert!((l.material().vs_m_s() - 290.0).abs() < 1e-9, "{:?}", l);
    assert!((l.poisson_ratio - 0.4503).abs() < 1e-3, "{}", l.poisson_ratio);
    // Neither pair: the problem names both.
    let neither = clay.replacen("p_wave_velocity_m_s = 956.0\n", "", 1);
    let err = load_str(&neither).unwrap_err().to_string();
    assert!(
        err.contains("model.soil.layers[1]: give youngs_modulus_pa and poisson_ratio, or shear_wave_velocity_m_s and p_wave_velocity_m_s"),
        "{err}"
    );
}
