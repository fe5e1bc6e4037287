//! Integration test of `model::vehicle` from the configured site: the Tianjin line 3 train
//! converts to the paper's car, gives 48 wheels with P0 ≈ 70 kN and the Table 3 contact
//! stiffness, and its modal summary matches the reference frequencies.

use metrovib::config::Site;
use metrovib::model::vehicle::{
    hertz_stiffness, CarParams, InertiaLabelReading, TrainModel, GRAVITY_M_S2,
};
use std::path::Path;

fn site() -> Site {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    Site::load(&root.join("calibration/tianjin-line3")).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn configured_train_is_the_paper_train() {
    let site = site();
    let (train_cfg, track_cfg) = (&site.model().unwrap().train, &site.model().unwrap().track);
    let car = CarParams::from((train_cfg, track_cfg));
    assert_eq!(car, CarParams::paper(InertiaLabelReading::AxisWords));
    let train = TrainModel::from_site(train_cfg, track_cfg).expect("valid train");
    assert_eq!(train.n_wheels(), 48);
    let p0 = train.static_wheel_loads_n(GRAVITY_M_S2).expect("g > 0");
    assert!(p0.iter().all(|&p| (p - train_cfg.static_wheel_load_n).abs() < 0.002 * 7.0e4));
    let k_h =
        hertz_stiffness(train_cfg.static_wheel_load_n, train_cfg.wheel_rail_contact_constant_m_n23);
    assert!((k_h - train_cfg.hertz_stiffness_n_m()).abs() < 1e-6 * k_h);
    assert!((k_h / 1.20107e9 - 1.0).abs() < 5e-6);

    let modal = train.cars()[0].modal_summary().expect("evd");
    println!("P0 per wheel = {} N, k_H = {k_h} N/m", p0[0]);
    println!("free car (rigid {}):", modal.n_rigid_body);
    for m in &modal.free {
        println!("  {:>10.4} Hz  {:?}", m.frequency_hz, m.dominant);
    }
    println!("clamped wheels:");
    for m in &modal.clamped {
        println!("  {:>10.4} Hz  {:?}", m.frequency_hz, m.dominant);
    }
    assert_eq!(modal.n_rigid_body, 5);
    let body_bounce =
        modal.clamped.iter().find(|m| m.dominant == metrovib::model::vehicle::CarDof::BodyBounce);
    let f = body_bounce.map(|m| m.frequency_hz).unwrap_or(f64::NAN);
    assert!((f - 1.061).abs() < 1e-3, "body bounce {f} Hz");
}
