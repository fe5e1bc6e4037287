//! The calibration core on a synthetic problem with known θ: Jacobians against finite
//! differences, batch recovery (identifiable) and confounding detection, the recursive filter
//! (agreement with the batch, step tracking, outlier gating), drift detection and the snapshot
//! round trip.

use crate::calibrate_common;
use calibrate_common as c;
use metrovib::calibrate::*;

fn fd_check(m: &ForwardModel, u: &[f64], speed: f64, tube: usize) {
    let n = m.n_params();
    let mut jac = Vec::new();
    let base = m.spectrum(u, speed, tube, Some(&mut jac)).expect("spectrum");
    let nb = m.tables.bands.len();
    for k in 0..n {
        let h = 1e-6;
        let mut up = u.to_vec();
        up[k] += h;
        let mut dn = u.to_vec();
        dn[k] -= h;
        let a = m.spectrum(&up, speed, tube, None).expect("up");
        let b = m.spectrum(&dn, speed, tube, None).expect("dn");
        for j in 0..base.len() {
            for bd in 0..nb {
                let fd = (a[j][bd] - b[j][bd]) / (2.0 * h);
                let an = jac[(j * nb + bd) * n + k];
                assert!(
                    (fd - an).abs() < 1e-5 * (1.0 + an.abs()),
                    "{}: receiver {j} band {bd}: analytic {an} vs FD {fd} at u = {u:?}",
                    m.params.params[k].name
                );
            }
        }
    }
}

#[test]
fn jacobian_matches_finite_differences_on_a_grid_of_theta() {
    let speeds = [11.0, 17.0];
    let m = c::model(&[5.0, 25.0, 45.0], c::band_params(&speeds, true, true, true));
    let mp = c::model(&[5.0, 25.0], |_| {
        default_params(
            &RoughnessSpec::Parametric {
                switch_wavelength_m: 0.6,
                prior_std_db: 10.0,
                slope_prior_std_db: 5.0,
            },
            &c::nominal(),
            true,
            true,
            true,
        )
    });
    // points inside the table cells (the tables are piecewise linear in ln c)
    for (i, (eta, cf, cr)) in
        [(0.03, 2.1e4, 2.3e4), (0.08, 3.7e4, 9.0e4), (0.15, 6.5e4, 1.1e5)].into_iter().enumerate()
    {
        for model in [&m, &mp] {
            let mut u = c::truth(model, eta, cf, cr);
            for (k, x) in u.iter_mut().enumerate() {
                if matches!(model.params.params[k].kind, ParamKind::RoughnessNode { .. }) {
                    *x += 0.7 * ((k * 7 + i) % 5) as f64 - 1.4;
                }
            }
            for &v in &speeds {
                fd_check(model, &u, v, i % 2);
            }
        }
    }
}

#[test]
fn attenuation_term_is_the_reference_formula() {
    // ground-and-piles §3.3: r = 39 m, c = 290 m/s, η = 0.06: −1.8 dB at 8 Hz, −13.9 dB at 63 Hz
    assert!((eta_attenuation_db(8.0, 0.06, 0.0, 39.0, 290.0) + 1.76).abs() < 0.01);
    assert!((eta_attenuation_db(63.0, 0.06, 0.0, 39.0, 290.0) + 13.87).abs() < 0.01);
}

fn check_recovery(m: &ForwardModel, fit: &FitResult, truth: &[f64]) {
    for (k, p) in m.params.params.iter().enumerate() {
        let err = fit.u[k] - truth[k];
        let s = fit.diagnostics.std_internal[k];
        assert!(err.abs() < 3.5 * s, "{}: error {err:.3} vs posterior std {s:.3}", p.name);
        match p.kind {
            ParamKind::RoughnessNode { .. } => assert!(err.abs() < 1.0, "{}: {err:.2} dB", p.name),
            ParamKind::SoilLossFactor => {
                let rel = fit.values[k] / truth[k].exp() - 1.0;
                assert!(
                    rel.abs() < 0.2,
                    "η {} vs {} ({:+.0} %)",
                    fit.values[k],
                    truth[k].exp(),
                    100.0 * rel
                );
            }
            _ => {}
        }
    }
}

#[test]
fn batch_recovers_theta_with_several_receivers_and_speeds() {
    let speeds = [12.0, 15.0, 18.0];
    let m = c::model(&[5.0, 25.0, 45.0], c::band_params(&speeds, true, true, false));
    let truth = c::truth(&m, 0.09, 4.5e4, c::C_R0);
    let data = c::passages(&m, &truth, 60, &speeds, 2.0, 1.5, 7);
    let noise = NoiseModel::uniform(m.tables.bands.len(), 2.0, 1.5);
    let fit = fit_batch(&m, &data, &noise, None, &FitOptions::default()).expect("fit");
    assert!(fit.converged, "{} iterations", fit.iterations);
    assert!(fit.diagnostics.identifiable, "{:?}", fit.diagnostics.warnings);
    assert!(
        fit.misfit_db_after < fit.misfit_db_before,
        "{} → {}",
        fit.misfit_db_before,
        fit.misfit_db_after
    );
    assert!(
        (fit.misfit_db_after - 2.0).abs() < 0.3,
        "misfit {} dB for 2 dB noise",
        fit.misfit_db_after
    );
    check_recovery(&m, &fit, &truth);
}

#[test]
fn one_receiver_one_speed_with_free_roughness_and_damping_is_reported_confounded() {
    let speeds = [15.0];
    let m = c::model(&[25.0], c::band_params(&speeds, true, false, false));
    let truth = c::truth(&m, 0.09, c::C_FST0, c::C_R0);
    let data: Vec<_> = c::passages(&m, &truth, 40, &speeds, 2.0, 1.5, 3)
        .into_iter()
        .filter(|p| p.tube == 0)
        .collect();
    let noise = NoiseModel::uniform(m.tables.bands.len(), 2.0, 1.5);
    let fit = fit_batch(&m, &data, &noise, None, &FitOptions::default()).expect("fit");
    let d = &fit.diagnostics;
    assert!(!d.identifiable, "cond {:.3e}", d.condition_number);
    assert!(d.condition_number > 1e6, "cond {:.3e}", d.condition_number);
    assert!(
        d.confounded.iter().any(|g| g.iter().any(|n| n == "soil_loss_factor")
            && g.iter().any(|n| n.starts_with("roughness["))),
        "{:?}",
        d.warnings
    );
    assert!(
        d.warnings.iter().any(|w| w.contains("not identifiable") && w.contains("soil_loss_factor")),
        "{:?}",
        d.warnings
    );
    // two receivers at different distances resolve it
    let m2 = c::model(&[5.0, 45.0], c::band_params(&speeds, true, false, false));
    let truth2 = c::truth(&m2, 0.09, c::C_FST0, c::C_R0);
    let data2: Vec<_> = c::passages(&m2, &truth2, 40, &speeds, 2.0, 1.5, 3)
        .into_iter()
        .filter(|p| p.tube == 0)
        .collect();
    let fit2 = fit_batch(&m2, &data2, &noise, None, &FitOptions::default()).expect("fit");
    assert!(fit2.diagnostics.condition_number < fit.diagnostics.condition_number / 1e3);
    assert!(fit2.diagnostics.identifiable, "{:?}", fit2.diagnostics.warnings);
}

#[test]
fn one_speed_with_free_roughness_and_slab_damping_is_confounded_several_speeds_are_not() {
    let m = c::model(&[5.0, 25.0, 45.0], c::band_params(&[15.0], false, true, false));
    let truth = c::truth(&m, c::ETA0, 4.5e4, c::C_R0);
    let data = c::passages(&m, &truth, 40, &[15.0], 2.0, 1.5, 5);
    let noise = NoiseModel::uniform(m.tables.bands.len(), 2.0, 1.5);
    let fit = fit_batch(&m, &data, &noise, None, &FitOptions::default()).expect("fit");
    assert!(
        !fit.diagnostics.identifiable,
        "cond {:.3e}: {:?}",
        fit.diagnostics.condition_number, fit.diagnostics.warnings
    );
    assert!(
        fit.diagnostics.warnings.iter().any(|w| w.contains("fst_spring_damping")),
        "{:?}",
        fit.diagnostics.warnings
    );
    let speeds = [10.0, 15.0, 20.0];
    let m3 = c::model(&[5.0, 25.0, 45.0], c::band_params(&speeds, false, true, false));
    let truth3 = c::truth(&m3, c::ETA0, 4.5e4, c::C_R0);
    let data3 = c::passages(&m3, &truth3, 60, &speeds, 2.0, 1.5, 5);
    let fit3 = fit_batch(&m3, &data3, &noise, None, &FitOptions::default()).expect("fit");
    assert!(fit3.diagnostics.identifiable, "{:?}", fit3.diagnostics.warnings);
    check_recovery(&m3, &fit3, &truth3);
}

#[test]
fn recursive_filter_agrees_with_the_batch_fit_without_process_noise() {
    let speeds = [12.0, 15.0, 18.0];
    let m = c::model(&[5.0, 25.0, 45.0], c::band_params(&speeds, true, true, false));
    let truth = c::truth(&m, 0.09, 4.5e4, c::C_R0);
    let data = c::passages(&m, &truth, 60, &speeds, 2.0, 1.5, 11);
    let noise = NoiseModel::uniform(m.tables.bands.len(), 2.0, 1.5);
    let fit = fit_batch(&m, &data, &noise, None, &FitOptions::default()).expect("fit");
    let opts = KalmanOptions {
        q_roughness_db2: 0.0,
        q_soil: 0.0,
        q_damping: 0.0,
        ..KalmanOptions::default()
    };
    let mut kf = Kalman::new(&m, None, opts);
    for p in &data {
        let o = kf.update(&m, p, &noise).expect("update");
        assert!(matches!(o, UpdateOutcome::Accepted { .. }), "{o:?}");
    }
    let s = kf.std_internal();
    for (k, p) in m.params.params.iter().enumerate() {
        let d = kf.state[k] - fit.u[k];
        assert!(
            d.abs() < 0.5 * fit.diagnostics.std_internal[k],
            "{}: filter {} batch {} (std {})",
            p.name,
            kf.state[k],
            fit.u[k],
            fit.diagnostics.std_internal[k]
        );
        assert!(
            (s[k] / fit.diagnostics.std_internal[k] - 1.0).abs() < 0.25,
            "{}: std {} vs {}",
            p.name,
            s[k],
            fit.diagnostics.std_internal[k]
        );
    }
}

/// Passages after which every short-wave node is within 1 dB of a +5 dB step in short-wave
/// roughness (λ < 0.5 m), with the default process noise.
#[test]
fn recursive_filter_tracks_a_roughness_step_within_25_passages() {
    let speeds = [12.0, 15.0, 18.0];
    let m = c::model(&[5.0, 25.0, 45.0], c::band_params(&speeds, true, false, false));
    let before = c::truth(&m, 0.06, c::C_FST0, c::C_R0);
    let mut after = before.clone();
    let short = c::short_wave_nodes(&m);
    for &k in &short {
        after[k] += 5.0;
    }
    let noise = NoiseModel::uniform(m.tables.bands.len(), 2.0, 1.5);
    let mut kf = Kalman::new(&m, None, KalmanOptions::default());
    for p in c::passages(&m, &before, 60, &speeds, 2.0, 1.5, 21) {
        kf.update(&m, &p, &noise).expect("update");
    }
    let mut tracked_at = None;
    for (i, p) in c::passages(&m, &after, 60, &speeds, 2.0, 1.5, 22).iter().enumerate() {
        kf.update(&m, p, &noise).expect("update");
        if tracked_at.is_none() && short.iter().all(|&k| (kf.state[k] - after[k]).abs() < 1.0) {
            tracked_at = Some(i + 1);
        }
    }
    let n = tracked_at.expect("never tracked the step");
    eprintln!("roughness step tracked within 1 dB after {n} passages");
    assert!(n <= 25, "tracked after {n} passages");
    assert!(short.iter().all(|&k| (kf.state[k] - after[k]).abs() < 1.0));
}

#[test]
fn outlier_passages_are_rejected_with_their_reason() {
    let speeds = [12.0, 15.0, 18.0];
    let m = c::model(&[5.0, 25.0, 45.0], c::band_params(&speeds, true, false, false));
    let truth = c::truth(&m, 0.06, c::C_FST0, c::C_R0);
    let noise = NoiseModel::uniform(m.tables.bands.len(), 2.0, 1.5);
    let mut kf = Kalman::new(&m, None, KalmanOptions::default());
    let data = c::passages(&m, &truth, 50, &speeds, 2.0, 1.5, 31);
    // good passages: the χ² gate at 0.9999 rejects one in 10⁴ on average (this seed has a
    // 1-in-20 000 passage, p4, d² = 86.2 for m = 42), so allow one
    let mut false_rejections = 0;
    for p in &data[..40] {
        if let UpdateOutcome::Rejected { reason, .. } = kf.update(&m, p, &noise).expect("update") {
            eprintln!("{}: {reason}", p.id);
            false_rejections += 1;
        }
    }
    assert!(false_rejections <= 1);
    let state = kf.state.clone();
    // a sensor fault: receiver 1 reads 15 dB high in every band
    let mut fault = data[40].clone();
    for o in fault.obs.iter_mut().filter(|o| o.receiver == 1) {
        o.level_db += 15.0;
    }
    match kf.update(&m, &fault, &noise).expect("update") {
        UpdateOutcome::Rejected { reason, .. } => {
            assert!(reason.contains("Mahalanobis") && reason.contains("s1"), "{reason}")
        }
        o => panic!("sensor fault accepted: {o:?}"),
    }
    assert_eq!(kf.state, state, "a rejected passage must not move the state");
    assert!(matches!(
        kf.update(&m, &data[41], &noise).expect("update"),
        UpdateOutcome::Accepted { .. }
    ));
    // a different train: 12 dB heavier in every band (beyond the offset prior)
    let mut heavy = data[42].clone();
    for o in heavy.obs.iter_mut() {
        o.level_db += 12.0;
    }
    match kf.update(&m, &heavy, &noise).expect("update") {
        UpdateOutcome::Rejected { reason, .. } => {
            assert!(reason.contains("offset") || reason.contains("Mahalanobis"), "{reason}")
        }
        o => panic!("different train accepted: {o:?}"),
    }
    assert!(matches!(
        kf.update(&m, &data[43], &noise).expect("update"),
        UpdateOutcome::Accepted { .. }
    ));
    // a different train type: another spectrum shape (+10 dB below 16 Hz, −6 dB above)
    let mut other = data[44].clone();
    for o in other.obs.iter_mut() {
        o.level_db += if m.tables.bands[o.band].center_hz < 16.0 { 10.0 } else { -6.0 };
    }
    let o = kf.update(&m, &other, &noise).expect("update");
    assert!(matches!(o, UpdateOutcome::Rejected { .. }), "{o:?}");
    for p in &data[45..50] {
        let o = kf.update(&m, p, &noise).expect("update");
        assert!(matches!(o, UpdateOutcome::Accepted { .. }), "{} {o:?}", p.id);
    }
    assert_eq!(kf.rejected, 3 + false_rejections);
    // a persistent sensor fault (receiver 2 dead: 40 dB low) stays rejected, also after the
    // change rule raised the irregularity covariance
    let more = c::passages(&m, &truth, 8, &speeds, 2.0, 1.5, 32);
    let mut raised = 0;
    for (i, p) in more.iter().enumerate() {
        let mut f = p.clone();
        for o in f.obs.iter_mut().filter(|o| o.receiver == 2) {
            o.level_db -= 40.0;
        }
        match kf.update(&m, &f, &noise).expect("update") {
            UpdateOutcome::Rejected { reason, .. } => {
                raised += usize::from(reason.contains("no track change"))
            }
            o => panic!("faulty passage {i} accepted: {o:?}"),
        }
    }
    assert_eq!(raised, 2, "the change rule ran after the 3rd and 6th faulty passage");
}

#[test]
fn drift_detector_raises_on_a_rising_band_and_a_growing_misfit() {
    let mut d = DriftDetector::new(
        DriftOptions {
            window_s: 3600.0,
            rise_db: 3.0,
            misfit_rise_db: 2.0,
            baseline_passages: 5,
            recent_passages: 3,
        },
        vec![8.0, 16.0],
    );
    let mut first_active = None;
    for i in 0..40 {
        let t = i as i64 * 60_000_000_000; // one passage per minute
        let lvl = [10.0, 10.0 + 0.2 * i as f64];
        let misfit = if i < 30 { 2.0 } else { 5.0 };
        let st = d.observe(t, &lvl, misfit);
        assert!(!st[0].active);
        if st[1].active && first_active.is_none() {
            first_active = Some(i);
        }
        assert_eq!(st[2].active, i >= 32, "misfit at {i}: {:?}", st[2]);
    }
    // warm-up: the first 5 passages are not used; 0.2 dB per passage: > 3 dB above passage 5 at 21
    assert_eq!(first_active, Some(21));
    // outside the window the reference moves on: a slow rise does not alarm
    let mut slow =
        DriftDetector::new(DriftOptions { window_s: 600.0, ..DriftOptions::default() }, vec![8.0]);
    for i in 0..100 {
        let st = slow.observe(i * 60_000_000_000, &[0.2 * i as f64], 1.0);
        assert!(!st[0].active, "passage {i}: {:?}", st[0]);
    }
}

#[test]
fn snapshot_round_trip_gives_an_identical_prediction() {
    let speeds = [12.0, 18.0];
    let m = c::model(&[5.0, 45.0], c::band_params(&speeds, true, true, true));
    let truth = c::truth(&m, 0.09, 4.5e4, 7.0e4);
    let data = c::passages(&m, &truth, 30, &speeds, 2.0, 1.5, 41);
    let noise = NoiseModel::uniform(m.tables.bands.len(), 2.0, 1.5);
    let fit = fit_batch(&m, &data, &noise, None, &FitOptions::default()).expect("fit");
    let snap = Snapshot::of(
        &m,
        &fit.u,
        &fit.diagnostics.covariance,
        "test",
        "batch",
        "abc123",
        "2026-12-14T00:00:00Z",
        fit.misfit_db_after,
        fit.diagnostics.condition_number,
        DataWindow {
            first_utc: "a".into(),
            last_utc: "b".into(),
            passages: 30,
            rejected: 0,
            train_log_passages: 0,
        },
    );
    let text = snap.to_toml().expect("toml");
    let back = Snapshot::from_toml(&text).expect("parse");
    assert_eq!(back, snap);
    let (u, p) = back.state_for(&m).expect("state");
    assert_eq!(u, fit.u);
    assert_eq!(p, fit.diagnostics.covariance);
    for pass in &data {
        assert_eq!(
            m.predict(&u, pass, None).expect("a"),
            m.predict(&fit.u, pass, None).expect("b")
        );
    }
    assert!(Snapshot::from_toml(&text.replace(SNAPSHOT_SCHEMA, "metrovib.calibration-snapshot/0"))
        .is_err());
}

/// Bands near the background (the bias found on the simulated recordings, README
/// "Calibration"): the measured mean square is the train's plus the background's, and the
/// background is known only from a noisy stretch before the event. With the background in the
/// forward model (`BackgroundMode::Model`) the fit recovers the irregularity; subtracting it and
/// dropping the bands less than 6 dB above it (`Subtract`) keeps the passages that happened to
/// be loud in those bands and reads high.
#[test]
fn background_in_the_model_is_unbiased_where_subtraction_reads_high() {
    use metrovib::monitor::calibration_passages::{observations, select_bands, BackgroundMode};
    use rand::SeedableRng;
    let speeds = [12.0, 15.0, 18.0];
    let m = c::model(&[5.0, 25.0, 45.0], c::band_params(&speeds, false, false, false));
    let truth = c::truth(&m, c::ETA0, c::C_FST0, c::C_R0);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let c_t = 4.0;
    // (measured, background) per passage and receiver
    let mut raw = Vec::new();
    for i in 0..60 {
        let v = speeds[i % 3];
        let tube = (i / 3) % 2;
        let spec = m.spectrum(&truth, v, tube, None).expect("spectrum");
        let o = 1.5 * c::normal(&mut rng);
        let mut per_receiver = Vec::new();
        for row in &spec {
            let mut measured = Vec::new();
            let mut background = Vec::new();
            for (b, l) in row.iter().enumerate() {
                // signal-to-background ratios from −3 to +12 dB across the bands
                let snr = -3.0 + 3.0 * (b % 6) as f64;
                let bg = l + c_t - snr;
                let train = l + c_t + o + 2.0 * c::normal(&mut rng);
                let bg_event = bg + c::normal(&mut rng);
                let total = 10.0 * (10f64.powf(train / 10.0) + 10f64.powf(bg_event / 10.0)).log10();
                let nominal = m.tables.bands[b].nominal_hz;
                measured.push((nominal, total, true));
                background.push((nominal, bg + c::normal(&mut rng)));
            }
            per_receiver.push((measured, background));
        }
        raw.push((i, v, tube, per_receiver));
    }
    let data = |mode: BackgroundMode| -> Vec<PassageObs> {
        raw.iter()
            .map(|(i, v, tube, per_receiver)| PassageObs {
                id: format!("p{i}"),
                time_ns: *i as i64 * 600_000_000_000,
                speed_m_s: *v,
                speed_source: SpeedSource::TrainsTopic,
                tube: *tube,
                event_correction_db: c_t,
                obs: per_receiver
                    .iter()
                    .enumerate()
                    .flat_map(|(j, (measured, background))| {
                        let readings = select_bands(measured, Some(background), 6.0, mode);
                        observations(&readings, &m.tables.bands, j, 0.0)
                    })
                    .collect(),
            })
            .collect()
    };
    let noise = NoiseModel::uniform(m.tables.bands.len(), 2.0, 1.5);
    let mean_error = |fit: &FitResult| {
        let e: Vec<f64> = fit.u.iter().zip(&truth).map(|(a, b)| a - b).collect();
        (e.iter().sum::<f64>() / e.len() as f64, e)
    };
    let model_data = data(BackgroundMode::Model);
    let fit = fit_batch(&m, &model_data, &noise, None, &FitOptions::default()).expect("fit");
    let (bias_model, errors) = mean_error(&fit);
    let sub_data = data(BackgroundMode::Subtract);
    let kept: usize = sub_data.iter().map(|p| p.obs.len()).sum();
    let all: usize = model_data.iter().map(|p| p.obs.len()).sum();
    let fit_sub = fit_batch(&m, &sub_data, &noise, None, &FitOptions::default()).expect("fit");
    let (bias_sub, _) = mean_error(&fit_sub);
    eprintln!(
        "mean node error: background in the model {bias_model:+.2} dB ({all} bands), \
         subtracted with a 6 dB margin {bias_sub:+.2} dB ({kept} bands kept)"
    );
    assert!(bias_model.abs() < 0.3, "model: mean error {bias_model:+.2} dB");
    for (k, e) in errors.iter().enumerate() {
        let s = fit.diagnostics.std_internal[k];
        assert!(e.abs() < 3.5 * s, "{}: {e:+.2} dB (σ {s:.2})", m.params.params[k].name);
    }
    assert!(bias_sub > bias_model + 0.5, "subtraction {bias_sub:+.2} vs model {bias_model:+.2} dB");
}

/// The observation Jacobian with the background in the model (each row scaled by the train's
/// share of the mean square) against finite differences of `predict`.
#[test]
fn predict_jacobian_with_a_background_matches_finite_differences() {
    let speeds = [11.0, 17.0];
    let m = c::model(&[5.0, 25.0, 45.0], c::band_params(&speeds, true, true, true));
    let u = c::truth(&m, 0.08, 3.7e4, 9.0e4);
    let spec = m.spectrum(&u, 17.0, 1, None).expect("spectrum");
    let mut obs = Vec::new();
    for (j, row) in spec.iter().enumerate() {
        for (b, l) in row.iter().enumerate() {
            // backgrounds from 8 dB below to 4 dB above the train, and none
            let background_db = (b % 4 != 3).then(|| l + 4.0 - 4.0 * (b % 4) as f64);
            obs.push(Obs { receiver: j, band: b, level_db: *l, background_db });
        }
    }
    let p = PassageObs {
        id: "p".into(),
        time_ns: 0,
        speed_m_s: 17.0,
        speed_source: SpeedSource::TrainsTopic,
        tube: 1,
        event_correction_db: 4.0,
        obs,
    };
    let n = m.n_params();
    let mut jac = Vec::new();
    let base = m.predict(&u, &p, Some(&mut jac)).expect("predict");
    for (i, o) in p.obs.iter().enumerate() {
        // the prediction is never below the background, and the loading is the train's share
        if let Some(b) = o.background_db {
            assert!(base[i] >= b);
            let a = o.offset_loading(base[i]);
            assert!(a > 0.0 && a < 1.0, "loading {a}");
        }
    }
    for k in 0..n {
        let h = 1e-6;
        let (mut up, mut dn) = (u.clone(), u.clone());
        up[k] += h;
        dn[k] -= h;
        let a = m.predict(&up, &p, None).expect("up");
        let b = m.predict(&dn, &p, None).expect("dn");
        for i in 0..base.len() {
            let fd = (a[i] - b[i]) / (2.0 * h);
            let an = jac[i * n + k];
            assert!(
                (fd - an).abs() < 1e-5 * (1.0 + an.abs()),
                "{} obs {i}: analytic {an} vs FD {fd}",
                m.params.params[k].name
            );
        }
    }
}
