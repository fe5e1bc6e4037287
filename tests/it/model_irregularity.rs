//! Tests of `model::irregularity` through its public API: FRA/German tables against the
//! formula and the reference (track-model §2.1, §2.3, §11.11), the temporal mapping, band
//! levels, the SBB Niederwangen roughness (bundled CC0 copy), the combined spectrum, and the
//! Eq. 8–9 synthesis (variance Σ S ΔΩ, determinism, phase models), and the error values.

use metrovib::dsp::Band;
use metrovib::model::irregularity::*;
use metrovib::model::site::irregularity::{Irregularity, PhaseModel as ConfigPhaseModel};
use std::f64::consts::TAU;

const SRNI: &str = include_str!("../data/sbb-niederwangen-roughness/SRni.csv");

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

fn class6() -> FraVertical {
    FraVertical::class(6).expect("class 6")
}

fn sbb_mean() -> MeasuredRoughness {
    let records = parse_srni_csv(SRNI).expect("parse SRni.csv");
    MeasuredRoughness::energetic_mean(records.iter().map(|r| r.levels.as_slice())).expect("mean")
}

/// Class 6 by hand from S = k·A_v·Ω_c²/(Ω²(Ω²+Ω_c²)) cm²/(rad/m), ×1e-4:
/// k·A_v·Ω_c² = 0.25 · 0.0339 · 0.8245² = 0.25 · 0.0339 · 0.67980025 = 0.0057613071.
/// Ω = 1:   denominator 1 · (1 + 0.67980025) = 1.67980025 → 0.0034297573 cm² → 3.4297573e-7 m².
/// Ω = 0.5: denominator 0.25 · (0.25 + 0.67980025) = 0.23245006 → 0.024785139 cm² → 2.4785139e-6 m².
/// Ω = 10:  denominator 100 · (100 + 0.67980025) = 10067.980 → 5.7224062e-7 cm² → 5.7224062e-11 m².
#[test]
fn fra_class6_hand_computed() {
    let s = class6();
    assert!(rel(s.psd(1.0), 3.429_757_3e-7) < 1e-7, "{}", s.psd(1.0));
    assert!(rel(s.psd(0.5), 2.478_513_9e-6) < 1e-7, "{}", s.psd(0.5));
    assert!(rel(s.psd(10.0), 5.722_406_2e-11) < 1e-7, "{}", s.psd(10.0));
    // The table unit is cm²/(rad/m): 1e4 × the SI value.
    assert!(rel(s.psd_cm2_rad_m(1.0), 3.429_757_3e-3) < 1e-7);
    assert_eq!(s.psd(0.0), 0.0);
    assert_eq!(s.psd(-1.0), 0.0);
}

/// track-model §2.1 table, S_v in m²/(rad/m), classes 6 and 5.
#[test]
fn fra_reference_table() {
    let table = [
        (0.1, 8.3521e-05, 5.1616e-04),
        (0.5, 2.4785e-06, 1.5317e-05),
        (1.0, 3.4298e-07, 2.1196e-06),
        (2.0, 3.0778e-08, 1.9020e-07),
        (5.0, 8.9741e-10, 5.5459e-09),
        (10.0, 5.7224e-11, 3.5364e-10),
        (40.0, 2.2496e-13, 1.3902e-12),
    ];
    let c5 = FraVertical::class(5).expect("class 5");
    for (w, s6, s5) in table {
        assert!(rel(class6().psd(w), s6) < 1e-4, "class 6 at {w}: {}", class6().psd(w));
        assert!(rel(c5.psd(w), s5) < 1e-4, "class 5 at {w}: {}", c5.psd(w));
    }
    // Classes are ordered by roughness: A_v falls from class 1 to 6.
    for c in 1..6 {
        let a = FraVertical::class(c).expect("class").psd(1.0);
        let b = FraVertical::class(c + 1).expect("class").psd(1.0);
        assert!(a > b, "class {c} {a} vs class {} {b}", c + 1);
    }
    // k scales linearly.
    let k1 = class6().with_k(1.0).expect("k");
    assert!(rel(k1.psd(1.0), 4.0 * class6().psd(1.0)) < 1e-12);
}

/// track-model §2.1: RMS over wavelength bands, classes 6 and 5 (mm).
#[test]
fn fra_rms_over_wavelength_bands() {
    let c5 = FraVertical::class(5).expect("class 5");
    let cases =
        [(1.524, 304.8, 6.287, 15.63), (0.5, 50.0, 2.299, 5.715), (0.15, 15.0, 0.944, 2.348)];
    for (lo, hi, r6, r5) in cases {
        let m6 = 1e3 * rms_over_wavelengths_m(&class6(), lo, hi).expect("rms");
        let m5 = 1e3 * rms_over_wavelengths_m(&c5, lo, hi).expect("rms");
        assert!(rel(m6, r6) < 1e-3, "class 6 {lo}–{hi} m: {m6} mm");
        assert!(rel(m5, r5) < 1e-3, "class 5 {lo}–{hi} m: {m5} mm");
    }
}

/// track-model §2.3: German low at Ω = 1 is 1.6313e-7; high/low = A_high/A_low.
#[test]
fn german_spectra() {
    let low = GermanVertical::new(GermanLevel::Low);
    let high = GermanVertical::new(GermanLevel::High);
    // 4.032e-7 · 0.8246² / ((1 + 0.0206²)(1 + 0.8246²)) = 2.74161e-7 / 1.680674 = 1.63126e-7
    assert!(rel(low.psd(1.0), 1.6313e-7) < 1e-4, "{}", low.psd(1.0));
    assert!(rel(high.psd(2.0) / low.psd(2.0), 1.080e-6 / 4.032e-7) < 1e-12);
    // Against FRA class 6 at Ω = 1 (3.43e-7): the German low spectrum is smoother.
    assert!(low.psd(1.0) < class6().psd(1.0));
}

/// track-model §2.1: class 6 temporal PSD at 15 m/s, m²/Hz; and S_t(ω) = S_t(f)/2π.
#[test]
fn temporal_psd_class6_at_15_m_s() {
    let s = class6();
    let t = TemporalPsd::new(&s, 15.0).expect("speed");
    let table = [
        (1.0, 1.6082e-06),
        (2.0, 2.4887e-07),
        (5.0, 1.0859e-08),
        (10.0, 7.5465e-10),
        (20.0, 4.8523e-11),
        (50.0, 1.2523e-12),
        (100.0, 7.8359e-14),
    ];
    for (f, st) in table {
        assert!(rel(t.psd_hz(f), st) < 1e-4, "{f} Hz: {}", t.psd_hz(f));
        assert!(rel(t.psd_rad_s(TAU * f), t.psd_hz(f) / TAU) < 1e-12);
    }
}

/// ∫ S_t(f) df over [f1, f2] (independent Simpson quadrature in ln f) equals ∫ S dΩ over
/// [2πf1/v, 2πf2/v].
#[test]
fn temporal_psd_preserves_variance() {
    let specs: [(&dyn Spectrum, &str); 2] = [
        (&FraVertical::class(6).expect("c6"), "fra6"),
        (&GermanVertical::new(GermanLevel::High), "german"),
    ];
    for (s, name) in specs {
        for v in [5.0, 15.0, 30.0] {
            let t = TemporalPsd::new(s, v).expect("speed");
            let (f1, f2) = (1.0_f64, 100.0_f64);
            let n = 4000;
            let (u1, u2) = (f1.ln(), f2.ln());
            let h = (u2 - u1) / n as f64;
            let mut sum = 0.0;
            for i in 0..=n {
                let u = u1 + i as f64 * h;
                let w = if i == 0 || i == n {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                sum += w * t.psd_hz(u.exp()) * u.exp();
            }
            let temporal = sum * h / 3.0;
            let spatial = mean_square_m2(s, TAU * f1 / v, TAU * f2 / v).expect("ms");
            assert!(rel(temporal, spatial) < 1e-8, "{name} v={v}: {temporal} vs {spatial}");
        }
    }
}

/// 1–100 Hz at 15 m/s is 0.15–15 m: 0.944 mm for class 6, also via the per-band helper.
#[test]
fn frequency_band_rms_sums_to_total() {
    let s = class6();
    let bands = frequency_band_rms(&s, 15.0, 0, 20).expect("bands");
    assert_eq!(bands.len(), 21);
    let total: f64 = bands.iter().map(|(_, r)| r * r).sum();
    let lo = Band::new(0).lower_hz;
    let hi = Band::new(20).upper_hz;
    let direct = rms_over_wavelengths_m(&s, 15.0 / hi, 15.0 / lo).expect("rms");
    assert!(rel(total.sqrt(), direct) < 1e-9, "{} vs {direct}", total.sqrt());
    // The 1 Hz band (0.891–1.122 Hz) at 15 m/s, by the ∫S dΩ of that wavenumber band.
    let b0 = Band::new(0);
    let r = frequency_band_rms_m(&s, 15.0, &b0).expect("rms");
    let m = mean_square_m2(&s, TAU * b0.lower_hz / 15.0, TAU * b0.upper_hz / 15.0).expect("ms");
    assert!(rel(r * r, m) < 1e-12);
    let exact_one_to_hundred = 1e3 * rms_over_wavelengths_m(&s, 0.15, 15.0).expect("rms");
    assert!(rel(exact_one_to_hundred, 0.944) < 1e-3);
}

#[test]
fn wavelength_band_definitions() {
    let b = WavelengthBand::nearest(0.316228).expect("31.6 cm");
    assert_eq!(b.n, -5);
    assert!(rel(b.centre_m(), 0.316_227_766) < 1e-9);
    assert!(rel(b.upper_m() / b.lower_m(), 10f64.powf(0.1)) < 1e-12);
    // Nominal labels snap: 16 mm is the 15.85 mm band, 31.5 mm the 31.62 mm band.
    assert_eq!(WavelengthBand::nearest(0.016).expect("16 mm").n, -18);
    assert_eq!(WavelengthBand::nearest(0.0315).expect("31.5 mm").n, -15);
    assert!(matches!(
        WavelengthBand::nearest(0.0355),
        Err(IrregularityError::NotThirdOctaveBand { .. })
    ));
    assert!(matches!(WavelengthBand::nearest(-1.0), Err(IrregularityError::NonPositive { .. })));
    assert!(rel(level_to_rms_m(0.0), 1e-6) < 1e-15);
    assert!(rel(level_to_rms_m(20.0), 1e-5) < 1e-12);
    assert!((rms_to_level_db(level_to_rms_m(-13.7)) + 13.7).abs() < 1e-12);
}

/// data README: at 15 m/s the 31.6 cm band maps to 47 Hz (15/0.3162 = 47.43 Hz), inside the
/// 50 Hz one-third-octave frequency band; the frequency range of the band carries the band's
/// mean square.
#[test]
fn band_31_6_cm_is_47_hz_at_15_m_s() {
    let b = WavelengthBand::nearest(0.316228).expect("band");
    let f = b.centre_frequency_hz(15.0).expect("f");
    assert!((f - 47.434).abs() < 1e-3, "{f}");
    let fb = Band::from_nominal(50.0).expect("50 Hz band");
    assert!(f > fb.lower_hz && f < fb.upper_hz);
    let (f1, f2) = b.frequency_range_hz(15.0).expect("range");
    assert!((f1 - 42.28).abs() < 0.01 && (f2 - 53.22).abs() < 0.01, "{f1} {f2}");
    let m = sbb_mean();
    let via_f = mean_square_m2(&m, TAU * f1 / 15.0, TAU * f2 / 15.0).expect("ms").sqrt();
    let level = rms_to_level_db(via_f);
    let csv = m.levels().iter().find(|l| l.band == b).expect("31.6 cm in data").level_db;
    assert!((level - csv).abs() < 0.01, "{level} vs {csv}");
    assert!(matches!(b.centre_frequency_hz(0.0), Err(IrregularityError::NonPositiveSpeed { .. })));
}

#[test]
fn sbb_csv_parses_into_records() {
    let records = parse_srni_csv(SRNI).expect("parse");
    assert_eq!(records.len(), 36);
    assert_eq!(records.iter().map(|r| r.levels.len()).sum::<usize>(), 888);
    let first = &records[0];
    assert_eq!(
        (first.record_id.as_str(), first.section.as_str(), first.rail.as_str()),
        ("1.0", "B5", "L")
    );
    assert!(!first.damped);
    assert_eq!(first.author, "ACCON");
    assert_eq!(first.levels[0].band.n, -5);
    assert!((first.levels[0].level_db - 4.2).abs() < 1e-12);
    // Both rails, four sections.
    assert_eq!(records.iter().filter(|r| r.rail == "L").count(), 18);
    let mut sections: Vec<&str> = records.iter().map(|r| r.section.as_str()).collect();
    sections.sort_unstable();
    sections.dedup();
    assert_eq!(sections, ["B2", "B3", "B4", "B5"]);
    // Errors name the column / line.
    let bad = "sec,damp,r_id,Author,messdatum,rail,wl,R\nB5,False,1.0,A,2014,L,31.6228,x\n";
    match parse_srni_csv(bad) {
        Err(IrregularityError::Csv { line, column, .. }) => {
            assert_eq!((line, column.as_str()), (2, "R"))
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        parse_srni_csv("sec,damp,r_id,Author,messdatum,rail,R\n"),
        Err(IrregularityError::MissingColumn { column: "wl" })
    ));
}

/// Energetic mean over all 36 records (rails L/R, sections B2–B5, all campaigns), compared with
/// an independent Python computation 10·lg(mean 10^(L/10)) over the records having the band
/// (the ACCON records lack the three shortest bands).
#[test]
fn sbb_energetic_mean_levels() {
    let m = sbb_mean();
    let levels = m.levels();
    assert_eq!(levels.len(), 25);
    let expected = [
        (0.316228, 10.194),
        (0.199526, 0.239),
        (0.1, -4.357),
        (0.031623, -8.041),
        (0.001259, -27.623),
    ];
    for (wl, db) in expected {
        let b = WavelengthBand::nearest(wl).expect("band");
        let l = levels.iter().find(|l| l.band == b).expect("band present").level_db;
        assert!((l - db).abs() < 1e-3, "{wl} m: {l} vs {db}");
    }
    let (lo, hi) = m.wavelength_range_m();
    assert!(
        rel(lo, 0.001259 * 10f64.powf(-0.05)) < 1e-3 && rel(hi, 0.316228 * 10f64.powf(0.05)) < 1e-3
    );
}

/// PSD → band levels equals the CSV within 0.01 dB, for every record and for the mean.
#[test]
fn sbb_band_levels_round_trip() {
    let records = parse_srni_csv(SRNI).expect("parse");
    for r in &records {
        let m = MeasuredRoughness::from_band_levels(&r.levels).expect("record");
        for l in &r.levels {
            let back = wavelength_band_level_db(&m, l.band);
            assert!(
                (back - l.level_db).abs() < 0.01,
                "record {} band {}: {back} vs {}",
                r.record_id,
                l.band.n,
                l.level_db
            );
        }
    }
    let m = sbb_mean();
    let bands: Vec<WavelengthBand> = m.levels().iter().map(|l| l.band).collect();
    for (a, b) in wavelength_band_levels(&m, &bands).iter().zip(m.levels()) {
        assert!((a.level_db - b.level_db).abs() < 0.01);
    }
    // Density = r²/ΔΩ inside the 31.6 cm band.
    let b = WavelengthBand::nearest(0.316228).expect("band");
    let r = level_to_rms_m(m.levels()[0].level_db);
    let mid = 0.5 * (b.omega_lo_rad_m() + b.omega_hi_rad_m());
    assert!(rel(m.psd(mid), r * r / b.width_rad_m()) < 1e-12);
    assert_eq!(m.psd(1.0), 0.0, "outside the measured bands");
}

#[test]
fn measured_roughness_rejects_bad_input() {
    assert!(matches!(
        MeasuredRoughness::from_band_levels(&[]),
        Err(IrregularityError::EmptyRoughness)
    ));
    assert!(matches!(
        MeasuredRoughness::from_wavelengths_m(&[(0.1, 0.0), (0.1, 1.0)]),
        Err(IrregularityError::DuplicateBand { .. })
    ));
    assert!(matches!(
        MeasuredRoughness::from_wavelengths_m(&[(0.1, 0.0), (0.05, 1.0)]),
        Err(IrregularityError::BandGap { .. })
    ));
    assert!(matches!(
        MeasuredRoughness::from_wavelengths_m(&[(0.1, f64::NAN)]),
        Err(IrregularityError::NonFiniteLevel { .. })
    ));
}

/// FRA class 6 above the switch, SBB below; switch at the long edge of the 31.6 cm band.
#[test]
fn combined_fra_and_measured() {
    let m = sbb_mean();
    let b = WavelengthBand::nearest(0.316228).expect("band");
    let c = Combined::new(class6().into(), m.clone().into(), b.upper_m()).expect("combined");
    let ws = c.switch_omega_rad_m();
    assert_eq!(c.psd(0.5 * ws), class6().psd(0.5 * ws));
    assert_eq!(c.psd(1.5 * ws), m.psd(1.5 * ws));
    // Band levels: measured bands unchanged, long waves from FRA.
    assert!((wavelength_band_level_db(&c, b) - m.levels()[0].level_db).abs() < 0.01);
    let long = WavelengthBand::nearest(1.0).expect("1 m");
    assert!(
        (wavelength_band_level_db(&c, long) - wavelength_band_level_db(&class6(), long)).abs()
            < 1e-9
    );
    // Variance adds up across the switch.
    let total = mean_square_m2(&c, 0.1, 100.0).expect("ms");
    let parts = mean_square_m2(&class6(), 0.1, ws).expect("ms")
        + mean_square_m2(&m, ws, 100.0).expect("ms");
    assert!(rel(total, parts) < 1e-9);
    // A switch beyond the measured range leaves a hole: error naming it.
    match Combined::new(class6().into(), m.into(), 1.0) {
        Err(e @ IrregularityError::SwitchOutsideCoverage { part: "short", .. }) => {
            assert!(e.to_string().contains("switch_wavelength_m"))
        }
        other => panic!("{other:?}"),
    }
}

fn sample_variance(p: &Profile, length_m: f64, n: usize) -> f64 {
    let x = p.sample(0.0, length_m / n as f64, n);
    let mean = x.iter().sum::<f64>() / n as f64;
    x.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n as f64
}

/// Variance of a long realisation equals Σ S ΔΩ (class 6, 0.15–304.8 m, N_R = 2000) to 1 % for
/// several seeds. Σ S ΔΩ is the midpoint rule for ∫ S dΩ: with N_R = 2000 it is 7 % low
/// (the longest-wavelength bins, where S ~ 1/Ω²), with N_R = 20000 within 1 %.
#[test]
fn synthesis_variance_equals_sum_s_delta_omega() {
    let band = SynthesisBand::new(0.15, 304.8, 2000).expect("band");
    let comp = Components::new(&class6(), &band);
    let target = comp.variance_m2();
    let quad = mean_square_m2(&class6(), band.omega_lo_rad_m(), band.omega_hi_rad_m()).expect("ms");
    let ratio = target / quad;
    eprintln!("Σ S ΔΩ = {target:.5e} m², ∫ S dΩ = {quad:.5e} m², ratio {ratio:.5}");
    assert!(ratio > 0.90 && ratio < 1.0, "Σ S ΔΩ / ∫ S dΩ = {ratio} for N_R = 2000");
    let fine = Components::new(&class6(), &SynthesisBand::new(0.15, 304.8, 20000).expect("band"));
    assert!(rel(fine.variance_m2(), quad) < 0.01, "N_R = 20000: {}", fine.variance_m2() / quad);
    // Above 1 Hz at 15 m/s (λ ≤ 15 m) the discretisation error is small.
    let short = SynthesisBand::new(0.15, 15.0, 2000).expect("band");
    let q = mean_square_m2(&class6(), short.omega_lo_rad_m(), short.omega_hi_rad_m()).expect("ms");
    assert!(rel(Components::new(&class6(), &short).variance_m2(), q) < 0.01);
    // Four periods 2π/ΔΩ, 0.03 m spacing (5 samples per shortest wavelength).
    let length = 4.0 * TAU / band.delta_omega_rad_m();
    let n = (length / 0.03) as usize;
    for seed in [1_u64, 2, 20231129] {
        let v = sample_variance(&comp.profile(seed, 0), length, n);
        eprintln!("seed {seed}: sample variance / Σ S ΔΩ = {:.5}", v / target);
        assert!(rel(v, target) < 0.01, "seed {seed}: {v} vs {target} (ratio {})", v / target);
    }
    // Frequency-domain form: Σ_F 2|ū_F|² is the variance exactly.
    let wp = comp.wheel_profiles(
        &[Wheel { rail: Rail::Left, y0_m: 0.0 }],
        PhaseModel::IndependentPerWheel,
        7,
    );
    let fd: f64 = (0..comp.len()).map(|f| 2.0 * wp.amplitudes(f).expect("f")[0].norm_sqr()).sum();
    assert!(rel(fd, target) < 1e-12);
    // sample() matches at().
    let p = comp.profile(3, 0);
    let s = p.sample(1.0, 0.37, 600);
    for i in [0, 255, 256, 599] {
        assert!((s[i] - p.at(1.0 + 0.37 * i as f64)).abs() < 1e-12, "sample {i}");
    }
}

#[test]
fn synthesis_is_deterministic() {
    let band = SynthesisBand::new(0.15, 304.8, 500).expect("band");
    let comp = Components::new(&class6(), &band);
    let wheels: Vec<Wheel> =
        (0..4).map(|k| Wheel { rail: Rail::Left, y0_m: -2.2 * k as f64 }).collect();
    for pm in [PhaseModel::IndependentPerWheel, PhaseModel::PerRail] {
        let a = comp.wheel_profiles(&wheels, pm, 42);
        let b = comp.wheel_profiles(&wheels, pm, 42);
        assert_eq!(a, b);
        let c = comp.wheel_profiles(&wheels, pm, 43);
        assert_ne!(a.phases_rad(0).expect("0"), c.phases_rad(0).expect("0"));
    }
    // A wheel's phases do not depend on the number of wheels.
    let two = comp.wheel_profiles(&wheels[..2], PhaseModel::IndependentPerWheel, 42);
    let four = comp.wheel_profiles(&wheels, PhaseModel::IndependentPerWheel, 42);
    assert_eq!(two.phases_rad(1).expect("1"), four.phases_rad(1).expect("1"));
    // Phases are in [0, 2π) and independent wheels differ.
    let p0 = four.phases_rad(0).expect("0");
    assert!(p0.iter().all(|t| (0.0..TAU).contains(t)));
    assert_ne!(p0, four.phases_rad(1).expect("1"));
    assert!(matches!(
        four.phases_rad(4),
        Err(IrregularityError::IndexOutOfRange { name: "wheel", .. })
    ));
    assert!(matches!(
        four.amplitudes(500),
        Err(IrregularityError::IndexOutOfRange { name: "component", .. })
    ));
}

/// Independent wheels are uncorrelated; PerRail wheels see the same profile delayed, with
/// amplitude ratio e^{−iω_F a/v}; left and right rails differ.
#[test]
fn phase_models() {
    let band = SynthesisBand::new(0.5, 50.0, 400).expect("band");
    let comp = Components::new(&class6(), &band);
    let a = 2.2; // wheel 1 trails wheel 0 by 2.2 m
    let wheels = [
        Wheel { rail: Rail::Left, y0_m: 10.0 },
        Wheel { rail: Rail::Left, y0_m: 10.0 - a },
        Wheel { rail: Rail::Right, y0_m: 10.0 },
    ];
    let v = 15.0;
    let pr = comp.wheel_profiles(&wheels, PhaseModel::PerRail, 5);
    let (p0, p1) = (pr.wheel_profile(0).expect("0"), pr.wheel_profile(1).expect("1"));
    let rail = pr.rail_profile(Rail::Left).expect("per rail");
    for s in [0.0, 3.3, 17.9, 120.0] {
        assert!((p1.at(s) - p0.at(s - a)).abs() < 1e-12, "s = {s}");
        assert!((p0.at(s) - rail.at(10.0 + s)).abs() < 1e-12);
        // In time: r_1(t) = r_0(t − a/v).
        let t = s / v;
        let r1 = pr.displacement_at_time_m(1, t, v).expect("t");
        let r0 = pr.displacement_at_time_m(0, t - a / v, v).expect("t");
        assert!((r1 - r0).abs() < 1e-12);
    }
    for f in [0, 17, 399] {
        let u = pr.amplitudes(f).expect("f");
        let w = pr.excitation_rad_s(f, v).expect("w");
        let delay = metrovib::model::C64::from_polar(1.0, -w * a / v);
        assert!((u[1] - u[0] * delay).norm() < 1e-12 * u[0].norm(), "component {f}");
    }
    assert_ne!(pr.wheel_profile(2).expect("2").at(0.0), p0.at(0.0));
    assert!(comp
        .wheel_profiles(&wheels, PhaseModel::IndependentPerWheel, 5)
        .rail_profile(Rail::Left)
        .is_none());

    // Independent: the phase differences of wheels 0 and 1 are spread over the circle (mean
    // resultant length ≈ 1/√N_R = 0.05 for independent uniform phases; 1 if they were locked).
    let ind = comp.wheel_profiles(&wheels, PhaseModel::IndependentPerWheel, 5);
    let (t0, t1) = (ind.phases_rad(0).expect("0"), ind.phases_rad(1).expect("1"));
    let resultant = t0
        .iter()
        .zip(t1)
        .map(|(p, q)| metrovib::model::C64::from_polar(1.0, q - p))
        .sum::<metrovib::model::C64>()
        .norm()
        / t0.len() as f64;
    assert!(resultant < 0.15, "independent wheels' phases locked: {resultant}");
    let length = 4.0 * TAU / band.delta_omega_rad_m();
    let n = 20000;
    let dx = length / n as f64;
    // The same pair under PerRail, aligned by the delay, is perfectly correlated.
    let y0 = pr.wheel_profile(0).expect("0").sample(0.0, dx, n);
    let y1 = pr.wheel_profile(1).expect("1").sample(a, dx, n);
    let d: f64 = y0.iter().zip(&y1).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
    assert!(d < 1e-10);
}

#[test]
fn errors_name_the_parameter() {
    let s = class6();
    for bad in [0.0, -15.0, f64::NAN] {
        let e = TemporalPsd::new(&s, bad).expect_err("bad speed");
        assert!(matches!(e, IrregularityError::NonPositiveSpeed { .. }));
        assert!(e.to_string().contains("speed_m_s"));
        assert!(frequency_band_rms(&s, bad, 0, 3).is_err());
    }
    let e = SynthesisBand::new(50.0, 0.5, 10).expect_err("inverted");
    assert_eq!(e, IrregularityError::InvertedWavelengthRange { min_m: 50.0, max_m: 0.5 });
    assert!(e.to_string().contains("wavelength_min_m"));
    let e = SynthesisBand::new(0.0, 0.5, 10).expect_err("zero");
    assert!(e.to_string().contains("wavelength_min_m"));
    let e = SynthesisBand::new(0.5, 50.0, 0).expect_err("no components");
    assert!(e.to_string().contains("n_components"));
    for c in [0, 7] {
        let e = FraVertical::class(c).expect_err("class");
        assert_eq!(e, IrregularityError::UnknownFraClass { class: c });
        assert!(e.to_string().contains("fra_class"));
    }
    assert!(class6().with_k(0.0).expect_err("k").to_string().contains('k'));
    assert!(rms_over_wavelengths_m(&s, 10.0, 1.0).is_err());
    // The speed-based band: 1–100 Hz at 15 m/s is 0.15–15 m.
    let b = SynthesisBand::for_frequencies(1.0, 100.0, 15.0, 10).expect("band");
    assert!(rel(b.wavelength_min_m(), 0.15) < 1e-12 && rel(b.wavelength_max_m(), 15.0) < 1e-12);
    assert!(SynthesisBand::for_frequencies(1.0, 100.0, 0.0, 10).is_err());
}

fn config(class: u32, a_v: f64) -> Irregularity {
    Irregularity {
        spectrum: "fra_vertical".into(),
        fra_class: class,
        k: 0.25,
        a_v_m2_rad_m: a_v,
        omega_c_rad_m: 0.8245,
        wavelength_min_m: 0.15,
        wavelength_max_m: 304.8,
        n_components: 2000,
        phase_model: ConfigPhaseModel::SameRail,
        seed: 20231129,
        long_wave: None,
        switch_wavelength_m: None,
        measured_roughness: Vec::new(),
    }
}

#[test]
fn from_site() {
    let s = SynthesisSettings::try_from(&config(6, 3.39e-6)).expect("settings");
    assert_eq!(s.spectrum, SpectrumModel::Fra(class6()));
    assert_eq!(s.band, SynthesisBand::new(0.15, 304.8, 2000).expect("band"));
    assert_eq!(s.phase_model, PhaseModel::PerRail);
    assert_eq!(s.seed, 20231129);
    assert_eq!(PhaseModel::from(ConfigPhaseModel::Independent), PhaseModel::IndependentPerWheel);
    match SynthesisSettings::try_from(&config(5, 3.39e-6)) {
        Err(IrregularityError::ConfigMismatch { key, class: 5, .. }) => {
            assert_eq!(key, "model.irregularity.a_v_m2_rad_m")
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        SynthesisSettings::try_from(&config(9, 3.39e-6)),
        Err(IrregularityError::UnknownFraClass { class: 9 })
    ));
    let mut c = config(6, 3.39e-6);
    c.spectrum = "german".into();
    assert!(matches!(
        SynthesisSettings::try_from(&c),
        Err(IrregularityError::UnknownSpectrum { .. })
    ));
    c = config(6, 3.39e-6);
    c.wavelength_min_m = 400.0;
    assert!(matches!(
        SynthesisSettings::try_from(&c),
        Err(IrregularityError::InvertedWavelengthRange { .. })
    ));
}

/// End to end at 15 m/s: FRA class 6 with the SBB short-wave roughness below 35.5 cm. Per
/// one-third-octave frequency band the combined RMS equals FRA 6 below 42 Hz and the measured
/// value above 53 Hz (where the SBB rail is smoother than the extrapolated FRA fit); a
/// synthesis of the combined spectrum keeps the variance Σ S ΔΩ.
#[test]
fn combined_spectrum_per_frequency_band_and_synthesis() {
    let m = sbb_mean();
    let switch = WavelengthBand::nearest(0.316228).expect("band").upper_m();
    let c = Combined::new(class6().into(), m.clone().into(), switch).expect("combined");
    let fra = frequency_band_rms(&class6(), 15.0, 0, 20).expect("fra");
    let comb = frequency_band_rms(&c, 15.0, 0, 20).expect("combined");
    for ((b, rf), (_, rc)) in fra.iter().zip(&comb) {
        eprintln!(
            "{:>5} Hz: FRA6 {:8.3} dB, FRA6+SBB {:8.3} dB re 1 µm",
            b.label(),
            rms_to_level_db(*rf),
            rms_to_level_db(*rc)
        );
        if b.upper_hz < 15.0 / switch {
            assert!(rel(*rc, *rf) < 1e-9, "{} Hz", b.label());
        }
        if b.lower_hz > 15.0 / switch {
            let direct = frequency_band_rms_m(&m, 15.0, b).expect("m");
            assert!(rel(*rc, direct) < 1e-9 && rc < rf, "{} Hz", b.label());
        }
    }
    let band = SynthesisBand::for_frequencies(1.0, 100.0, 15.0, 4000).expect("band");
    let comp = Components::new(&c, &band);
    let length = 2.0 * TAU / band.delta_omega_rad_m();
    let v = sample_variance(&comp.profile(11, 0), length, (length / 0.03) as usize);
    eprintln!("combined 1–100 Hz: variance ratio {:.5}", v / comp.variance_m2());
    assert!(rel(v, comp.variance_m2()) < 0.01);
}

/// Contiguous measured bands 0.5 m … 0.1 m (centres snapped to the exact 1/3-octave centres).
fn measured_bands() -> Vec<metrovib::model::site::irregularity::RoughnessBand> {
    [0.5, 0.4, 0.315, 0.25, 0.2, 0.16, 0.125, 0.1]
        .iter()
        .enumerate()
        .map(|(i, &w)| metrovib::model::site::irregularity::RoughnessBand {
            wavelength_m: w,
            level_db: 5.0 - i as f64,
        })
        .collect()
}

/// `[model.irregularity].spectrum` selects each spectrum; bad values are errors naming the key.
#[test]
fn config_selects_each_spectrum() {
    let sel = |c: &Irregularity| SynthesisSettings::try_from(c).map(|s| s.spectrum);
    let mut c = config(6, 3.39e-6);
    assert_eq!(sel(&c).expect("fra"), SpectrumModel::Fra(class6()));
    c.spectrum = "german_low".into();
    assert_eq!(sel(&c).expect("low"), GermanVertical::new(GermanLevel::Low).into());
    c.spectrum = "german_high".into();
    assert_eq!(sel(&c).expect("high"), GermanVertical::new(GermanLevel::High).into());
    // measured: the band levels reproduce (0.5 m band: 5 dB re 1 µm)
    c.spectrum = "measured".into();
    c.measured_roughness = measured_bands();
    let SpectrumModel::Measured(m) = sel(&c).expect("measured") else { panic!("not measured") };
    assert_eq!(m.levels().len(), 8);
    let l05 =
        m.levels().into_iter().find(|l| (l.band.centre_m() - 0.5).abs() < 0.02).expect("0.5 m");
    assert!((l05.level_db - 5.0).abs() < 1e-12);
    // combined: class-6 PSD above the switch wavelength, measured density below
    c.spectrum = "combined".into();
    c.switch_wavelength_m = Some(0.3);
    let s = sel(&c).expect("combined");
    let SpectrumModel::Combined(cb) = &s else { panic!("not combined") };
    assert_eq!(cb.switch_wavelength_m(), 0.3);
    let long = TAU / 1.0;
    assert!(rel(s.psd(long), class6().psd(long)) < 1e-12);
    let short = TAU / 0.2;
    assert!(rel(s.psd(short), m.psd(short)) < 1e-12 && s.psd(short) != class6().psd(short));
    c.long_wave = Some("german_high".into());
    assert!(
        rel(
            sel(&c).expect("combined german").psd(long),
            GermanVertical::new(GermanLevel::High).psd(long)
        ) < 1e-12
    );
    // bad values name the key
    let key_of = |c: &Irregularity| sel(c).expect_err("bad").to_string();
    c.long_wave = Some("german_medium".into());
    assert!(key_of(&c).starts_with("model.irregularity.long_wave"), "{}", key_of(&c));
    c.long_wave = None;
    c.switch_wavelength_m = Some(5.0); // beyond the measured bands (≤ 0.56 m)
    assert!(key_of(&c).starts_with("model.irregularity.switch_wavelength_m"), "{}", key_of(&c));
    c.switch_wavelength_m = None;
    assert!(key_of(&c).starts_with("model.irregularity.switch_wavelength_m"), "{}", key_of(&c));
    c.spectrum = "measured".into();
    c.measured_roughness.remove(3); // a gap
    assert!(key_of(&c).starts_with("model.irregularity.measured_roughness"), "{}", key_of(&c));
    c.spectrum = "sato".into();
    assert!(key_of(&c).starts_with("model.irregularity.spectrum"), "{}", key_of(&c));
}

/// The site loader reports a bad `spectrum` or a missing measured roughness by key.
#[test]
fn site_config_rejects_bad_irregularity_selection_by_key() {
    use metrovib::config::Site;
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("calibration/tianjin-line3");
    let text = std::fs::read_to_string(dir.join("site.toml")).expect("site");
    let file = dir.join("site.toml");
    assert!(Site::from_toml_str(&text, &file, &dir).is_ok());
    for (to, key) in [
        ("spectrum = \"german_medium\"", "model.irregularity.spectrum"),
        ("spectrum = \"measured\"", "model.irregularity.measured_roughness"),
        ("spectrum = \"combined\"", "model.irregularity.switch_wavelength_m"),
    ] {
        let bad = text.replacen("spectrum = \"fra_vertical\"", to, 1);
        let e = Site::from_toml_str(&bad, &file, &dir).expect_err(to).to_string();
        assert!(e.contains(key), "{to}: {e}");
    }
    let german = text.replacen("spectrum = \"fra_vertical\"", "spectrum = \"german_low\"", 1);
    let site = Site::from_toml_str(&german, &file, &dir).expect("german_low site");
    let s = SynthesisSettings::try_from(&site.model().unwrap().irregularity)
        .expect("settings")
        .spectrum;
    assert_eq!(s, GermanVertical::new(GermanLevel::Low).into());
}
