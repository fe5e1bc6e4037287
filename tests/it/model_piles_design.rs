//! The row-pile design search (`model::bandgap::pile_search`, `metrovib design piles`): the paper's
//! cell is found for 7–9 Hz, the constraints hold for every candidate, the pile-length rule
//! reproduces the paper's numbers, and an unreachable target is an error with a message.

use metrovib::model::bandgap::pile_search::{
    pile_length, search, DesignOptions, DesignSpace, SleeveMaterial,
};
use metrovib::model::bandgap::Elastic;

fn soil() -> Elastic {
    Elastic::from_e_nu(458e6, 0.45, 1880.0)
}
fn concrete() -> Elastic {
    Elastic::from_e_nu(35e9, 0.25, 2500.0)
}
fn space() -> DesignSpace {
    DesignSpace {
        lattice_constants_m: vec![1.25, 1.5, 1.75],
        pile_diameters_m: vec![0.8, 0.9, 1.0, 1.1],
        sleeve_thicknesses_m: vec![0.025, 0.05, 0.1, 0.15],
        sleeves: vec![
            SleeveMaterial {
                name: "paper-rubber".into(),
                elastic: Elastic::from_e_nu(0.3e6, 0.463, 1300.0),
                relative_cost: 8.0,
            },
            SleeveMaterial {
                name: "rubber-1mpa".into(),
                elastic: Elastic::from_e_nu(1.0e6, 0.47, 1100.0),
                relative_cost: 8.0,
            },
        ],
        min_sleeve_thickness_m: 0.05,
        clearance_m: 0.2,
        rows: 3,
    }
}

#[test]
fn pile_length_rule_reproduces_the_paper() {
    // 1.6 × 130/8 = 26.0 m > the 21 m invert (crown 15 m + 6 m): the wavelength governs.
    let l = pile_length(130.0, 8.0, 21.0);
    assert!((l.one_point_six_lambda_m - 26.0).abs() < 1e-12 && l.required_m == 26.0);
    assert_eq!(l.governs, "1.6·λ_sv");
    let l = pile_length(130.0, 12.0, 21.0);
    assert!(l.one_point_six_lambda_m < 21.0 && l.required_m == 21.0);
    assert_eq!(l.governs, "tunnel invert");
}

#[test]
fn the_paper_cell_is_found_for_7_to_9_hz_within_the_constraints() {
    let sp = space();
    let mut opts = DesignOptions::new((7.0, 9.0), 130.0, 21.0);
    opts.fe_candidates = 20;
    let t0 = std::time::Instant::now();
    let res = search(&sp, concrete(), soil(), &opts).expect("search");
    eprintln!(
        "{} points, {} rejected, {} FE in {:.1} s",
        res.grid_points,
        res.rejected_by_constraints,
        res.fe_solved,
        t0.elapsed().as_secs_f64()
    );
    assert_eq!(res.grid_points, 3 * 4 * 4 * 2);
    assert!(res.rejected_by_constraints > 0);
    for c in &res.candidates {
        eprintln!("{c:?}");
        let t = c.sleeve_outer_radius_m - c.core_radius_m;
        assert!(t >= sp.min_sleeve_thickness_m - 1e-12, "{c:?}");
        assert!(c.sleeve_outer_radius_m <= c.lattice_constant_m / 2.0 - sp.clearance_m + 1e-12);
        assert!(sp.lattice_constants_m.contains(&c.lattice_constant_m));
        assert!(sp
            .pile_diameters_m
            .iter()
            .any(|d| (d - 2.0 * c.sleeve_outer_radius_m).abs() < 1e-12));
        assert!(c.coverage >= opts.min_coverage && c.gap.is_some());
        assert!(
            c.length.required_m >= 21.0 && c.length.required_m >= c.length.one_point_six_lambda_m
        );
    }
    // Ranked: coverage (to 1 %) descending, then cost ascending.
    for w in res.candidates.windows(2) {
        let (p, q) = (&w[0], &w[1]);
        let (cp, cq) = ((p.coverage * 100.0).round(), (q.coverage * 100.0).round());
        assert!(cp > cq || (cp == cq && p.cost_proxy <= q.cost_proxy), "{p:?} before {q:?}");
    }
    let paper = res
        .candidates
        .iter()
        .find(|c| {
            c.lattice_constant_m == 1.5
                && (c.core_radius_m - 0.4).abs() < 1e-9
                && (c.sleeve_outer_radius_m - 0.5).abs() < 1e-9
                && c.sleeve == "paper-rubber"
        })
        .expect("the paper's cell among the candidates");
    let g = paper.gap.expect("gap");
    assert!(g.lower_hz > 7.0 && g.lower_hz < 7.6 && g.upper_hz > 8.8 && g.upper_hz < 9.2, "{g:?}");
    // The stiff rubber needs a heavier core than the space allows at 7–9 Hz: the soft one wins.
    assert!(res.candidates.iter().take(3).all(|c| c.sleeve == "paper-rubber"));
}

#[test]
fn an_unreachable_target_is_reported_not_an_empty_success() {
    let sp = space();
    let opts = DesignOptions { fe_candidates: 6, ..DesignOptions::new((1.0, 2.0), 130.0, 21.0) };
    let res = search(&sp, concrete(), soil(), &opts).expect("search");
    assert!(res.candidates.is_empty());
    // The CLI turns this into an error naming the target and the best coverage.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_metrovib"))
        .args(["design", "piles", "--target-hz", "1-2", "--spacing", "1.5,1.75,0.25"])
        .args(["--diameter", "0.9,1.0,0.1", "--fe-candidates", "4"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(stderr.contains("no candidate covers at least 80 % of 1.00–2.00 Hz"), "{stderr}");
}

#[test]
fn cli_design_piles_default_target_from_the_track_model() {
    let dir = tempfile::tempdir().expect("tmp");
    let json = dir.path().join("d.json");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_metrovib"))
        .args(["design", "piles", "--site", "calibration/tianjin-line3", "--fst", "sfst"])
        .args(["--margin", "0.05", "--spacing", "1.25,2.0,0.25", "--diameter", "0.8,1.4,0.1"])
        .args(["--fe-candidates", "12", "--json", json.to_str().expect("utf8")])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("sfst natural frequency"), "{stdout}");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).expect("json")).expect("parse");
    assert_eq!(doc["schema"], "metrovib.design-piles/1");
    let [lo, hi] =
        [doc["target_hz"][0].as_f64().expect("lo"), doc["target_hz"][1].as_f64().expect("hi")];
    // SFST f0 ≈ 7.57 Hz (site readings) ± 5 %.
    let f0 = 0.5 * (lo + hi);
    assert!((f0 - 7.57).abs() < 0.3, "target centre {f0}");
    let c = &doc["candidates"][0];
    assert!(c["coverage"].as_f64().expect("cov") >= 0.8);
    assert!(c["pile_length"]["governs"].is_string());
    assert!(c["pile_length"]["one_point_six_lambda_m"].as_f64().expect("l") > 20.0);
}
