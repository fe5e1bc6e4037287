//! Acceptance tests for the criteria catalogue and `assess` (signal-and-criteria §4–§5).

use metrovib::criteria::{
    self, assess, catalog, strictest_vc_class, CriterionKind, Measured, Status,
};
use metrovib::dsp::{octave, BandMethod, BandSpectrum};
use metrovib::units::{Decibel, LevelRef};

fn flat_velocity_spectrum(n_lo: i32, n_hi: i32, v: f64) -> BandSpectrum {
    let bands = octave::bands(n_lo, n_hi);
    let accel_rms = bands.iter().map(|b| v * 2.0 * std::f64::consts::PI * b.center_hz).collect();
    let n = bands.len();
    BandSpectrum {
        bands,
        accel_rms,
        velocity_rms: vec![v; n],
        resolved: vec![true; n],
        method: vec![BandMethod::Fft; n],
    }
}

fn measured(s: &BandSpectrum) -> Measured<'_> {
    Measured {
        spectrum: s,
        vlz_max_db: None,
        vlz_weighting: None,
        jgj_vlmax_db: None,
        vdb_max: None,
        z_level_db: None,
    }
}

fn limits(id: &str) -> Vec<(i32, f64)> {
    let c = criteria::find(id).unwrap_or_else(|| panic!("{id} missing"));
    c.kind.band_limits().expect("band criterion").iter().map(|l| (l.band_n, l.limit)).collect()
}

#[test]
fn vc_a_at_1_hz_and_acceleration_equivalent() {
    let l = limits("vc-a");
    assert_eq!(l.len(), 20);
    assert_eq!(l[0], (0, 50e-6));
    let a = l[0].1 * 2.0 * std::f64::consts::PI * 1.0;
    assert!((a * 1e6 - 314.159).abs() < 0.01, "{a}");
    // halving per letter down to VC-M
    let m = limits("vc-m");
    assert!((m[5].1 - 50e-6 / 4096.0).abs() < 1e-18);
    assert!((limits("vc-e")[19].1 - 3.125e-6).abs() < 1e-15);
}

#[test]
fn vdb_conversions() {
    let vc_a = Decibel::from_rms(50e-6, LevelRef::VelocityMicroInch).value;
    assert!((vc_a - 65.88).abs() < 0.01, "{vc_a}");
    let imperial = Decibel::from_rms(2000.0 * 2.54e-8, LevelRef::VelocityMicroInch).value;
    assert!((imperial - 66.02).abs() < 0.01, "{imperial}");
    let vc_d = Decibel::from_rms(6.25e-6, LevelRef::VelocityMicroInch).value;
    assert!((vc_d - 47.82).abs() < 0.01, "{vc_d}");
}

#[test]
fn at_vc_d_level_passes_vc_d_and_fails_vc_e_by_6_02_db() {
    let s = flat_velocity_spectrum(-2, 24, 6.25e-6);
    let vcd = criteria::find("vc-d").unwrap();
    let r = assess(&vcd, &measured(&s), 0.0);
    assert_eq!(r.status, Status::Pass, "{r:?}");
    assert!(r.worst_margin_db.unwrap().abs() < 1e-9);
    assert_eq!(r.bands.len(), 20, "only the 1–80 Hz bands are assessed");
    // With a 3 dB warning margin, being at the limit is a warning.
    assert_eq!(assess(&vcd, &measured(&s), 3.0).status, Status::Warning);
    let vce = criteria::find("vc-e").unwrap();
    let r = assess(&vce, &measured(&s), 3.0);
    assert_eq!(r.status, Status::Fail);
    assert!((r.worst_margin_db.unwrap() + 6.0206).abs() < 1e-3, "{:?}", r.worst_margin_db);
    let vcc = criteria::find("vc-c").unwrap();
    let r = assess(&vcc, &measured(&s), 3.0);
    assert_eq!(r.status, Status::Pass, "6.02 dB ≥ 3 dB margin");
}

#[test]
fn worst_band_identified_and_unresolved_reported() {
    let mut s = flat_velocity_spectrum(0, 19, 1e-6);
    let i8 = s.bands.iter().position(|b| b.n == 9).unwrap();
    s.velocity_rms[i8] = 5e-6;
    s.resolved[0] = false;
    let r = assess(&criteria::find("vc-d").unwrap(), &measured(&s), 3.0);
    assert_eq!(r.worst_band_nominal_hz, Some(8.0));
    assert!((r.worst_margin_db.unwrap() - 20.0 * (6.25f64 / 5.0).log10()).abs() < 1e-9);
    assert_eq!(r.status, Status::Warning);
    assert!(r.any_unresolved);
    assert_eq!(r.unresolved_bands_nominal_hz, vec![1.0]);
}

#[test]
fn partial_spectrum_assesses_overlap_only() {
    let s = flat_velocity_spectrum(10, 30, 1e-7);
    let r = assess(&criteria::find("vc-a").unwrap(), &measured(&s), 3.0);
    assert_eq!(r.bands.len(), 10);
    assert_eq!(r.bands_not_in_spectrum.len(), 10);
    assert_eq!(r.bands_not_in_spectrum[0], 1.0);
}

#[test]
fn iso_1989_residential_day_at_10_hz() {
    let c = criteria::find("iso2631-2-1989-residential-day").unwrap();
    assert!(c.withdrawn && c.title.contains("withdrawn"));
    let l = limits("iso2631-2-1989-residential-day");
    let (_, at10) = l.iter().copied().find(|&(n, _)| n == 10).unwrap();
    // 2 × 5 mm/s² × 10/8
    assert!((at10 - 12.5e-3).abs() < 1e-12, "{at10}");
    let (_, at1) = l[0];
    assert!((at1 - 20e-3).abs() < 1e-12);
    // the 4–8 Hz plateau: nominal 5 and 6.3 Hz
    let op = limits("iso2631-2-1989-operating-theatre");
    assert!((op[7].1 - 5e-3).abs() < 1e-15 && (op[8].1 - 5e-3).abs() < 1e-15);
    // above 8 Hz the operating-theatre curve is ≈ 99.5 µm/s velocity
    let v = op[15].1 / (2.0 * std::f64::consts::PI * 31.622_776_6);
    assert!((v * 1e6 - 99.47).abs() < 0.01, "{v}");
}

#[test]
fn gb50355_table_values() {
    let day = limits("gb50355-bedroom-day-l1");
    let want = [
        76., 76., 76., 75., 74., 72., 70., 70., 70., 70., 70., 71., 72., 74., 76., 78., 80., 82.,
        85., 88.,
    ];
    assert_eq!(day.iter().map(|x| x.1).collect::<Vec<_>>(), want);
    assert_eq!(limits("gb50355-bedroom-night-l1")[6].1, 67.0);
    assert_eq!(limits("gb50355-bedroom-day-l2")[19].1, 93.0);
    assert_eq!(limits("gb50355-living-l1"), day);
    let c = criteria::find("gb50355-bedroom-day-l1").unwrap();
    assert!(matches!(
        c.kind,
        CriterionKind::BandAccelerationDb { reference: LevelRef::Accel1um, .. }
    ));
    // an acceleration of exactly 70 dB re 1e-6 at 10 Hz meets the 4–10 Hz plateau
    let mut s = flat_velocity_spectrum(0, 19, 0.0);
    s.accel_rms = vec![10f64.powf(60.0 / 20.0) * 1e-6; 20];
    s.accel_rms[10] = 10f64.powf(70.0 / 20.0) * 1e-6;
    let r = assess(&c, &measured(&s), 0.0);
    assert_eq!(r.worst_band_nominal_hz, Some(10.0));
    assert!(r.worst_margin_db.unwrap().abs() < 1e-9);
    let z = criteria::find("gb50355-z-bedroom-night-l1").unwrap();
    assert!(matches!(z.kind, CriterionKind::SingleLevel { limit_db, .. } if limit_db == 70.0));
}

#[test]
fn single_number_criteria_and_missing_quantities() {
    let s = flat_velocity_spectrum(0, 19, 1e-6);
    let gb = criteria::find("gb10070-residential-night").unwrap();
    let r = assess(&gb, &measured(&s), 3.0);
    assert_eq!(r.status, Status::NotAssessed);
    assert!(r.missing.as_deref().unwrap().contains("VLz"));
    let mut m = measured(&s);
    m.vlz_max_db = Some(65.5);
    m.vlz_weighting = Some("iso2631_1985");
    let r = assess(&gb, &m, 3.0);
    assert_eq!(r.status, Status::Warning);
    assert_eq!(r.vlz_weighting.as_deref(), Some("iso2631_1985"));
    assert!((r.worst_margin_db.unwrap() - 1.5).abs() < 1e-12);
    m.vlz_max_db = Some(70.1);
    assert_eq!(
        assess(&criteria::find("gb10070-residential-day").unwrap(), &m, 3.0).status,
        Status::Fail
    );
    m.jgj_vlmax_db = Some(58.0);
    assert_eq!(
        assess(&criteria::find("jgjt170-residential-night").unwrap(), &m, 3.0).status,
        Status::Pass
    );
    m.vdb_max = Some(73.0);
    let fta = criteria::find("fta-cat2-frequent").unwrap();
    let r = assess(&fta, &m, 3.0);
    assert_eq!(r.status, Status::Fail);
    assert_eq!(r.unit, "VdB re 1 µin/s");
    assert_eq!(
        assess(&criteria::find("fta-cat3-infrequent").unwrap(), &m, 3.0).status,
        Status::Pass
    );
}

#[test]
fn strictest_class() {
    assert_eq!(
        strictest_vc_class(&flat_velocity_spectrum(0, 19, 6.25e-6)).as_deref(),
        Some("vc-d")
    );
    assert_eq!(strictest_vc_class(&flat_velocity_spectrum(0, 19, 6.3e-6)).as_deref(), Some("vc-c"));
    assert_eq!(strictest_vc_class(&flat_velocity_spectrum(0, 19, 1e-9)).as_deref(), Some("vc-m"));
    assert_eq!(strictest_vc_class(&flat_velocity_spectrum(0, 19, 51e-6)), None);
    // a single hot band decides the class
    let mut s = flat_velocity_spectrum(0, 19, 1e-9);
    s.velocity_rms[9] = 2e-6;
    assert_eq!(strictest_vc_class(&s).as_deref(), Some("vc-e"));
    // missing 1–80 Hz bands: no class can be claimed
    assert_eq!(strictest_vc_class(&flat_velocity_spectrum(5, 19, 1e-9)), None);
}

#[test]
fn catalog_ids_unique_sorted_and_serializable() {
    let c = catalog();
    let ids: Vec<_> = c.iter().map(|c| c.id.clone()).collect();
    let mut sorted = ids.clone();
    sorted.sort();
    sorted.dedup();
    assert_eq!(ids, sorted);
    for id in [
        "vc-a",
        "vc-m",
        "iso2631-2-1989-workshop",
        "gb10070-residential-day",
        "jgjt170-residential-night",
        "gb50355-bedroom-day-l1",
        "fta-cat2-frequent",
        "fta-cat1",
    ] {
        assert!(ids.iter().any(|i| i == id), "{id}");
    }
    let json = serde_json::to_string(&c).unwrap();
    assert!(json.contains("\"type\":\"band_velocity\""));
    let s = flat_velocity_spectrum(0, 19, 1e-6);
    let a = serde_json::to_string(&assess(&c[0], &measured(&s), 3.0)).unwrap();
    assert!(a.contains("\"status\""));
}

#[test]
fn vc_class_with_partial_band_coverage_is_labelled() {
    // A 100 Hz recording holds bands up to 40 Hz (n = 16): the strict class is None, the
    // coverage-aware class is reported with its range.
    let s = flat_velocity_spectrum(0, 16, 5e-6);
    assert_eq!(metrovib::criteria::strictest_vc_class(&s), None);
    let (class, cov) = metrovib::criteria::vc_class_coverage(&s).unwrap();
    assert_eq!(class, "vc-d");
    assert_eq!(cov, metrovib::criteria::VcCoverage::Partial { lo_hz: 1.0, hi_hz: 40.0 });
    let full = flat_velocity_spectrum(0, 19, 5e-6);
    assert_eq!(
        metrovib::criteria::vc_class_coverage(&full),
        Some(("vc-d".to_string(), metrovib::criteria::VcCoverage::Complete))
    );
    // Above VC-A everywhere: no class at all.
    assert_eq!(metrovib::criteria::vc_class_coverage(&flat_velocity_spectrum(0, 19, 60e-6)), None);
}
