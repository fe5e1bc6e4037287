//! Validation of the finite-row barrier (`model::bandgap::finite_rows`): homogeneous rows transmit
//! everything (PML, buffers and the analytic reference agree), a 1D layer matches the analytic
//! layer transmission, and the paper's cell attenuates inside its Bloch band gap, more with
//! more rows.

use metrovib::model::bandgap::finite_rows::{
    barrier_insertion_loss, barrier_transmission, Barrier, BarrierOptions, Incident,
};
use metrovib::model::bandgap::{self, BandOptions, Elastic, Mesh, Polarisation, UnitCell};
use std::f64::consts::PI;

fn soil() -> Elastic {
    Elastic::from_e_nu(458e6, 0.45, 1880.0)
}
fn paper_cell() -> UnitCell {
    UnitCell::coated(
        1.5,
        0.4,
        0.5,
        Elastic::from_e_nu(35e9, 0.25, 2500.0),
        Elastic::from_e_nu(0.3e6, 0.463, 1300.0),
        soil(),
    )
}

#[test]
fn homogeneous_rows_transmit_everything() {
    let cell = UnitCell::homogeneous(1.5, soil());
    let freqs: Vec<f64> = (0..10).map(|i| 2.0 + 4.0 * i as f64).collect();
    for (inc, opts) in [
        (Incident::Sh, BarrierOptions::default()),
        (
            Incident::Sh,
            BarrierOptions { incidence_deg: 30.0, loss_factor: 0.06, ..BarrierOptions::default() },
        ),
        (Incident::P, BarrierOptions::default()),
        (Incident::Sv, BarrierOptions { loss_factor: 0.06, ..BarrierOptions::default() }),
    ] {
        let pts = barrier_transmission(&cell, 3, inc, &freqs, &opts).expect("solve");
        let worst = pts.iter().map(|p| p.insertion_loss_db.abs()).fold(0.0, f64::max);
        eprintln!("{} {opts:?}: worst |IL| {worst:.4} dB", inc.name());
        assert!(worst < 0.01, "{}: |IL| up to {worst} dB", inc.name());
    }
}

/// |T| of a layer (impedance Z2, thickness d) in a medium Z1 at normal incidence:
/// 1/|cos k₂d + (i/2)(Z1/Z2 + Z2/Z1) sin k₂d|.
fn layer_transmission(f: f64, d: f64, m1: Elastic, m2: Elastic, c: fn(&Elastic) -> f64) -> f64 {
    let k2 = 2.0 * PI * f / c(&m2);
    let (z1, z2) = (m1.rho_kg_m3 * c(&m1), m2.rho_kg_m3 * c(&m2));
    let r = z1 / z2 + z2 / z1;
    1.0 / ((k2 * d).cos().powi(2) + 0.25 * r * r * (k2 * d).sin().powi(2)).sqrt()
}

#[test]
fn a_thin_layer_matches_the_analytic_transmission() {
    // A soft 0.5 m layer (Vs = 100 m/s, ρ = 1500) in the middle of a 1.5 m striped cell: one
    // "row" is one layer in soil. SH and P against the layer formula with Z = ρc.
    let soft = Elastic::from_velocities(100.0, 300.0, 1500.0);
    let d = 0.5;
    let layers = [(0.5, soil()), (d, soft), (0.5, soil())];
    let mesh = Mesh::striped(&layers, 2, 0.05).expect("mesh");
    let freqs = [5.0, 15.0, 30.0, 50.0, 80.0];
    let opts = BarrierOptions::default();
    for (inc, c) in [(Incident::Sh, Elastic::vs as fn(&Elastic) -> f64), (Incident::P, Elastic::vp)]
    {
        let b = Barrier::new(&mesh, soil(), 1, 80.0, &opts).expect("barrier");
        for &f in &freqs {
            let p = b.solve(inc, f, &opts).expect("solve");
            let want = layer_transmission(f, d, soil(), soft, c);
            let got = p.transmission.sqrt();
            eprintln!("{} {f} Hz: |T| FE {got:.5}, analytic {want:.5}", inc.name());
            assert!((got - want).abs() < 0.005 * want, "{} at {f} Hz: {got} vs {want}", inc.name());
        }
    }
}

#[test]
fn paper_cell_attenuates_inside_its_band_gap_more_with_more_rows() {
    let cell = paper_cell();
    let bs = bandgap::band_structure(
        &cell,
        &[Polarisation::OutOfPlane],
        &BandOptions { n_path: 16, n_scan: 3, n_bands: 4, ..BandOptions::default() },
    )
    .expect("bands");
    let gap = bs.out_of_plane.expect("oop").gaps[0];
    let freqs: Vec<f64> = (0..=60).map(|i| 4.0 + 0.2 * i as f64).collect();
    let mut peak_by_rows = Vec::new();
    for rows in [1, 3, 8] {
        let il = barrier_insertion_loss(&cell, rows, Polarisation::OutOfPlane, &freqs).expect("il");
        let (f_pk, il_pk) =
            il.iter().copied().fold((0.0, f64::NEG_INFINITY), |b, p| if p.1 > b.1 { p } else { b });
        let in_gap: Vec<f64> =
            il.iter().filter(|p| p.0 > gap.lower_hz && p.0 < gap.upper_hz).map(|p| p.1).collect();
        let mean_gap = in_gap.iter().sum::<f64>() / in_gap.len() as f64;
        eprintln!("{rows} rows: IL max {il_pk:.1} dB at {f_pk:.2} Hz, mean in gap {:.3}–{:.3} Hz {mean_gap:.1} dB", gap.lower_hz, gap.upper_hz);
        peak_by_rows.push((rows, f_pk, il_pk, mean_gap));
    }
    for w in peak_by_rows.windows(2) {
        assert!(w[1].3 > w[0].3 + 1.0, "in-gap IL does not grow with rows: {peak_by_rows:?}");
    }
    let (_, f_pk, il_pk, _) = peak_by_rows[2];
    assert!(
        f_pk > gap.lower_hz && f_pk < gap.upper_hz,
        "8-row IL peak at {f_pk} Hz outside {gap:?}"
    );
    assert!(il_pk > 10.0, "8-row IL peak only {il_pk} dB");
}

#[test]
fn cli_bandgap_rows_adds_the_insertion_loss() {
    let dir = tempfile::tempdir().expect("tmp");
    let json = dir.path().join("b.json");
    let svg = dir.path().join("b.svg");
    let (j, s) = (json.to_str().expect("utf8"), svg.to_str().expect("utf8"));
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_metrovib"))
        .args(["bandgap", "--pile", "local-resonance", "--polarisation", "out-of-plane"])
        .args(["--k-points", "10", "--bands", "4", "--rows", "3", "--il-hz", "6-10"])
        .args(["--il-step", "0.25", "--json", j, "--svg", s])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("3 rows, out-of-plane (SH)"), "{stdout}");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).expect("json")).expect("parse");
    let il = &doc["insertion_loss"][0];
    assert_eq!(il["rows"], 3);
    assert_eq!(il["frequency_hz"].as_array().expect("f").len(), 17);
    let gap = &doc["gaps"][0];
    let (lo, hi) = (gap["lower_hz"].as_f64().expect("lo"), gap["upper_hz"].as_f64().expect("hi"));
    // The IL maximum of the 3-row barrier lies inside the computed Bloch gap.
    let f = il["frequency_hz"].as_array().expect("f");
    let v = il["insertion_loss_db"].as_array().expect("il");
    let (i_pk, _) = v.iter().enumerate().fold((0, f64::NEG_INFINITY), |m, (i, x)| {
        let x = x.as_f64().expect("num");
        if x > m.1 {
            (i, x)
        } else {
            m
        }
    });
    let f_pk = f[i_pk].as_f64().expect("f");
    assert!(f_pk > lo && f_pk < hi, "IL peak {f_pk} Hz outside {lo}–{hi}");
    let il_svg = dir.path().join("b-local-resonance-il.svg");
    let text = std::fs::read_to_string(&il_svg).expect("il svg");
    assert!(text.contains("<svg") && text.contains("insertion loss"));
}

#[test]
fn in_plane_waves_are_stopped_in_the_in_plane_gap() {
    let cell = paper_cell();
    let bs = bandgap::band_structure(
        &cell,
        &[Polarisation::InPlane],
        &BandOptions { n_path: 12, n_scan: 0, n_bands: 8, ..BandOptions::default() },
    )
    .expect("bands");
    let gap = bs.in_plane.expect("in-plane").gaps[0];
    let freqs: Vec<f64> = (0..=36).map(|i| 12.0 + 0.5 * i as f64).collect();
    for inc in [Incident::P, Incident::Sv] {
        let pts =
            barrier_transmission(&cell, 3, inc, &freqs, &BarrierOptions::default()).expect("il");
        let pk = pts.iter().copied().fold(pts[0], |b, p| {
            if p.insertion_loss_db > b.insertion_loss_db {
                p
            } else {
                b
            }
        });
        eprintln!(
            "{}: IL max {:.1} dB at {} Hz, gap {:.2}–{:.2}",
            inc.name(),
            pk.insertion_loss_db,
            pk.frequency_hz,
            gap.lower_hz,
            gap.upper_hz
        );
        assert!(
            pk.frequency_hz >= gap.lower_hz && pk.frequency_hz <= gap.upper_hz,
            "{pk:?} vs {gap:?}"
        );
        assert!(pk.insertion_loss_db > 20.0, "{pk:?}");
    }
}

#[test]
fn oblique_sh_through_a_layer_matches_the_analytic_transmission() {
    // SH at 30° from the normal: the Bloch phase e^{i k_y a} carries k_y = k₁ sin θ; inside
    // the layer k₂ₓ = √(k₂² − k_y²), and the impedances are Zᵢ = μᵢ·kᵢₓ.
    let soft = Elastic::from_velocities(100.0, 300.0, 1500.0);
    let d = 0.5;
    let layers = [(0.5, soil()), (d, soft), (0.5, soil())];
    let mesh = Mesh::striped(&layers, 2, 0.05).expect("mesh");
    let opts = BarrierOptions { incidence_deg: 30.0, ..BarrierOptions::default() };
    let b = Barrier::new(&mesh, soil(), 1, 60.0, &opts).expect("barrier");
    for f in [10.0, 25.0, 40.0, 60.0] {
        let w = 2.0 * PI * f;
        let k1 = w / soil().vs();
        let ky = k1 * 0.5;
        let k1x = (k1 * k1 - ky * ky).sqrt();
        let k2 = w / soft.vs();
        let k2x = (k2 * k2 - ky * ky).sqrt();
        let r = soil().mu_pa * k1x / (soft.mu_pa * k2x);
        let rr = r + 1.0 / r;
        let want =
            1.0 / ((k2x * d).cos().powi(2) + 0.25 * rr * rr * (k2x * d).sin().powi(2)).sqrt();
        let got = b.solve(Incident::Sh, f, &opts).expect("solve").transmission.sqrt();
        eprintln!("30° SH {f} Hz: |T| FE {got:.5}, analytic {want:.5}");
        assert!((got - want).abs() < 0.005 * want, "{f} Hz: {got} vs {want}");
    }
}
