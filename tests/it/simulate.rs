//! `metrovib simulate` (issue 5 item 7): the written recording read back with our own reader
//! (channels, rates, sample counts, timestamps, the `metrovib.truth` record, the trains log),
//! passages found where the timetable put them, seeds and reproducibility, the ambient
//! spectrum against its target, the roughness trend through the full chain, and bad input.
//!
//! Most tests use a cheap band-limited stand-in for the model ([`Burst`]) so they run in
//! seconds; `chain_*` tests run the real full chain from the committed transfer cache with
//! `band_hi = 20 Hz`.

#![allow(clippy::unwrap_used)] // test helpers: a panic is a test failure

use metrovib::app::simulate::engine::{PassageModel, ReceiverRecord};
use metrovib::app::simulate::truth::ModelTruth;
use metrovib::app::simulate::truth::{read_truth_bytes, TrainMessage, TRUTH_METADATA_NAME};
use metrovib::app::simulate::{simulate_with_model, ModelContext, SimulateOptions};
use metrovib::config::Site;
use metrovib::dsp::analyze::{analyze_axis, AnalysisConfig, MethodChoice};
use metrovib::model::sim::ambient::AmbientSpec;
use metrovib::model::sim::timetable::PlannedPassage;
use metrovib::source::mcap_read::{raw_messages, read_metadata_records, read_recording_bytes};
use std::f64::consts::PI;
use std::io::Cursor;
use std::path::Path;

const SITE: &str = "calibration/tianjin-line3";

fn site() -> Site {
    Site::load(Path::new(SITE)).unwrap()
}

/// A band-limited stand-in for the full chain: a Gaussian-enveloped multi-tone burst at
/// 10–40 Hz centred on the pass time, amplitude ∝ 10^(offset/20) and 1/x, phases from the seed.
struct Burst {
    amplitude_m_s2: f64,
}

const RECORD_S: f64 = 32.0;
const DT: f64 = 1.0 / 256.0;

impl PassageModel for Burst {
    fn record_s(&self) -> f64 {
        RECORD_S
    }
    fn pass_time_in_record_s(&self, speed_m_s: f64) -> f64 {
        117.5 / speed_m_s
    }
    fn simulate(
        &self,
        p: &PlannedPassage,
        receivers: &[usize],
    ) -> anyhow::Result<Vec<ReceiverRecord>> {
        let tc = self.pass_time_in_record_s(p.speed_m_s);
        let n = (RECORD_S / DT) as usize;
        let scale = 10f64.powf(p.roughness_offset_db / 20.0);
        let phases: Vec<f64> = (0..31)
            .map(|j| ((p.seed >> (j % 60)) as f64 * 0.618 + j as f64) % (2.0 * PI))
            .collect();
        Ok(receivers
            .iter()
            .map(|&r| {
                let a = self.amplitude_m_s2 * scale * 36.0 / x_of(r);
                let z: Vec<f64> = (0..n)
                    .map(|i| {
                        let t = i as f64 * DT;
                        let env = (-((t - tc) / 2.0).powi(2)).exp();
                        env * a
                            * (0..31)
                                .map(|j| (2.0 * PI * (10.0 + j as f64) * t + phases[j]).sin())
                                .sum::<f64>()
                            / 31f64.sqrt()
                    })
                    .collect();
                let x = z.iter().map(|v| 0.5 * v).collect();
                ReceiverRecord { dt_s: DT, z_m_s2: z, x_m_s2: x }
            })
            .collect())
    }
}

fn receivers_x() -> Vec<f64> {
    let mut v: Vec<f64> = (0..11).map(|i| 10.0 + 5.0 * i as f64).collect();
    v.push(36.0);
    v
}

fn x_of(i: usize) -> f64 {
    receivers_x()[i]
}

fn ctx() -> ModelContext {
    ModelContext {
        receivers_x_m: receivers_x(),
        n_tubes: 2,
        nominal_speed_m_s: 15.0,
        variant: "ordinary".into(),
        band: (1.0, 50.0),
        truth: ModelTruth {
            soil_layers: vec![],
            fastener_damping_n_s_m: 3e4,
            rail_loss_factor: 0.01,
            fst: vec![],
            irregularity_spectrum: "fra_vertical".into(),
            fra_class: 6,
            fra_k_site: 0.25,
            transfer_cache_input_hash: "test".into(),
            transfer_cache_band_range_hz: [1.0, 50.0],
            record_s: RECORD_S,
        },
    }
}

fn opts(passages: usize) -> SimulateOptions {
    SimulateOptions {
        out: "test-synthetic.mcap".into(),
        passages,
        headway_s: 90.0,
        ..Default::default()
    }
}

fn run(o: &SimulateOptions) -> (Vec<u8>, metrovib::app::simulate::SimulateOutcome) {
    let (c, out) = simulate_with_model(
        o,
        &site(),
        &Burst { amplitude_m_s2: 0.01 },
        &ctx(),
        Cursor::new(Vec::new()),
    )
    .unwrap();
    (c.into_inner(), out)
}

#[test]
fn axes_option_writes_only_the_vertical_axis_and_rejects_unknown_axes() {
    let mut o = opts(2);
    o.receivers = Some(vec!["p36".into(), "x=20".into()]);
    let (full, _) = run(&o);
    o.axes = Some(vec!["z".into()]);
    let (zonly, _) = run(&o);
    let (rec_full, e1) = read_recording_bytes(&full, "full.mcap");
    let (rec_z, e2) = read_recording_bytes(&zonly, "z.mcap");
    assert!(e1.is_empty() && e2.is_empty(), "{e1:?} {e2:?}");
    for (a, b) in rec_full.sensors.iter().zip(&rec_z.sensors) {
        assert_eq!(a.sensor_id, b.sensor_id);
        assert_eq!(a.blocks.len(), b.blocks.len());
        for (ba, bb) in a.blocks.iter().zip(&b.blocks) {
            assert!(!ba.x.is_empty(), "{}: the default writes x", a.sensor_id);
            assert!(bb.x.is_empty(), "{}: --axes z writes no x", b.sensor_id);
            // the vertical samples are the same realisation
            assert_eq!(ba.z, bb.z);
        }
    }
    let ch = rec_z.channels.iter().find(|c| c.topic == "/vib/tianjin-line3/x20/accel").unwrap();
    assert_eq!(ch.metadata.get("axes").map(String::as_str), Some("z"));
    // the vertical-only file is markedly smaller
    assert!((zonly.len() as f64) < 0.7 * full.len() as f64, "{} vs {}", zonly.len(), full.len());
    let err = |axes: &[&str]| {
        let o =
            SimulateOptions { axes: Some(axes.iter().map(|a| a.to_string()).collect()), ..opts(1) };
        let ctx = ctx();
        let m = Burst { amplitude_m_s2: 0.01 };
        simulate_with_model(&o, &site(), &m, &ctx, Cursor::new(Vec::new())).unwrap_err().to_string()
    };
    for (bad, want) in [(&["y"][..], "not an axis"), (&[""], "not an axis"), (&["z", "z"], "twice")]
    {
        let e = err(bad);
        assert!(e.contains("--axes") && e.contains(want), "{e}");
    }
}

#[test]
fn recording_reads_back_with_truth_and_trains() {
    let mut o = opts(4);
    o.receivers = Some(vec!["p36".into(), "x=20".into()]);
    o.trend_db_per_passage = 0.6;
    o.trend_from_passage = 2;
    let (bytes, out) = run(&o);
    let (rec, errors) = read_recording_bytes(&bytes, "t.mcap");
    // The trains channel is JSON side data: the sample reader skips it without an error.
    assert!(errors.is_empty(), "{errors:?}");
    assert_eq!(rec.sensors.len(), 2);
    let dur = out.stats.samples_per_receiver[0] as f64 / 1024.0;
    for s in &rec.sensors {
        let n: usize = s.blocks.iter().map(|b| b.len()).sum();
        assert_eq!(n as u64, out.stats.samples_per_receiver[0]);
        let mut next = 0u64;
        for b in &s.blocks {
            assert_eq!(b.sample_rate_hz, 1024.0);
            assert_eq!(b.first_sample_index, next, "{}", s.sensor_id);
            let t = out.truth.settings.start_ns.add_seconds(next as f64 / 1024.0);
            assert_eq!(b.t0, t);
            assert_eq!(b.z.len(), b.x.len());
            assert!(b.y.is_empty());
            next += b.len() as u64;
        }
    }
    assert!(rec.sensor("tianjin-line3/p36").is_some() && rec.sensor("tianjin-line3/x20").is_some());
    // Channel metadata: synthetic, sensor constants.
    let ch = rec.channels.iter().find(|c| c.topic == "/vib/tianjin-line3/p36/accel").unwrap();
    assert_eq!(ch.metadata.get("synthetic").map(String::as_str), Some("true"));
    assert_eq!(ch.metadata.get("position_m").map(String::as_str), Some("36,0,0"));
    assert!(ch.metadata["model"].contains("SYNTHETIC"));
    // Truth round trip.
    let truth = read_truth_bytes(&bytes, "t.mcap").unwrap();
    assert_eq!(truth, out.truth);
    assert!(truth.synthetic);
    assert_eq!(truth.passages.len(), 4);
    let offs: Vec<f64> = truth.passages.iter().map(|p| p.roughness_offset_db).collect();
    assert_eq!(offs, vec![0.0, 0.0, 0.6, 1.2]);
    assert_eq!(truth.passages.iter().map(|p| p.tube).collect::<Vec<_>>(), vec![0, 1, 0, 1]);
    assert!(truth.passages.iter().all(|p| (p.speed_m_s / 15.0 - 1.0).abs() <= 0.1));
    let md = read_metadata_records(&bytes, "t").unwrap();
    assert_eq!(md.len(), 1);
    assert_eq!(md[0].name, TRUTH_METADATA_NAME);
    assert_eq!(md[0].metadata["synthetic"], "true");
    // Trains: one message per passage at its pass time.
    let raw = raw_messages(&bytes);
    let trains = rec.channels.iter().find(|c| c.topic == "/vib/tianjin-line3/trains").unwrap();
    assert_eq!(trains.metadata.get("synthetic").map(String::as_str), Some("true"));
    let trains_id = trains.id;
    let msgs: Vec<(u64, TrainMessage)> = raw
        .messages
        .iter()
        .filter(|m| m.channel_id == trains_id)
        .map(|m| (m.log_time, serde_json::from_slice(&m.data).unwrap()))
        .collect();
    assert_eq!(msgs.len(), 4);
    for ((lt, m), p) in msgs.iter().zip(&truth.passages) {
        assert_eq!(*lt as i64, p.time_ns.0);
        assert_eq!(m.time_ns, p.time_ns.0);
        assert_eq!(m.speed_m_s, p.speed_m_s);
        assert_eq!(m.tube, p.tube);
        assert!(m.synthetic);
    }
    assert!(dur > 40.0 + 3.0 * 90.0);
}

/// The truth record names the track solver: "reduced" by default, "full" when asked, and
/// "full" for a record written before the field existed (those files were made with it).
#[test]
fn truth_records_the_track_solver_and_old_records_read_as_full() {
    use metrovib::app::solver_choice::SolverChoice;
    let (_, out) = run(&opts(1));
    assert_eq!(out.truth.settings.solver, "reduced");
    let (_, full) = run(&SimulateOptions { solver: SolverChoice::Full, ..opts(1) });
    assert_eq!(full.truth.settings.solver, "full");
    let mut v = serde_json::to_value(&out.truth.settings).unwrap();
    assert!(v.as_object_mut().unwrap().remove("solver").is_some());
    let old: metrovib::app::simulate::truth::SimSettings = serde_json::from_value(v).unwrap();
    assert_eq!(old.solver, "full");
}

#[test]
fn same_seed_same_bytes_other_seed_other_signal() {
    let o = opts(2);
    let (a, _) = run(&o);
    let (b, _) = run(&o);
    assert!(a == b, "two runs with the same seed differ");
    let (c, out_c) = run(&SimulateOptions { seed: 2, ..o.clone() });
    assert!(a != c);
    let ta = read_truth_bytes(&a, "a").unwrap();
    assert!(ta.passages.iter().zip(&out_c.truth.passages).all(|(p, q)| p.seed != q.seed));
}

#[test]
fn passages_are_detected_at_their_timetable_times() {
    let o = opts(5);
    let (bytes, out) = run(&o);
    let (rec, errors) = read_recording_bytes(&bytes, "t.mcap");
    let errs: Vec<String> = errors.iter().map(|e| e.to_string()).collect();
    let doc = metrovib::monitor::replay::replay_recording(
        &site(),
        &rec,
        &errs,
        Path::new("t.mcap"),
        None,
    )
    .doc;
    let s = doc.sensors.iter().find(|s| s.sensor_id.ends_with("p36")).unwrap();
    assert_eq!(s.events.len(), 5, "{:?}", s.events.iter().map(|e| e.trigger_s).collect::<Vec<_>>());
    for (e, p) in s.events.iter().zip(&out.truth.passages) {
        let t = p.time_ns.seconds_since(out.truth.settings.start_ns);
        assert!(
            e.trigger_s < t && t < e.release_s,
            "event {}..{} s, pass time {t} s",
            e.trigger_s,
            e.release_s
        );
        assert_eq!(e.class, "normal");
    }
}

#[test]
fn ambient_spectrum_matches_its_target() {
    // One passage after 400 s of background: analyse the first 384 s (ambient only).
    let mut o = opts(1);
    o.lead_in_s = 400.0;
    o.receivers = Some(vec!["p36".into()]);
    let (bytes, _) = run(&o);
    let (rec, _) = read_recording_bytes(&bytes, "t");
    let s = rec.sensor("tianjin-line3/p36").unwrap();
    let z: Vec<f32> = s.blocks.iter().take(384).flat_map(|b| b.z.iter().copied()).collect();
    let cfg = AnalysisConfig {
        window_s: 16.0,
        method: MethodChoice::Fft,
        n_lo: 0,
        n_hi: 23,
        ..Default::default()
    };
    let a = analyze_axis(&z, 1024.0, &cfg).unwrap();
    let spec = AmbientSpec::default();
    let mut worst: f64 = 0.0;
    for (b, rms) in a.spectrum.bands.iter().zip(&a.spectrum.accel_rms) {
        let got = 20.0 * (rms / 1e-6).log10();
        let want = 10.0 * (spec.band_mean_square(b.lower_hz, b.upper_hz) / 1e-12).log10();
        // Tolerance: ±1.5 dB below 2 Hz (few Welch degrees of freedom in a 0.23–0.46 Hz band
        // over 384 s), ±1 dB above.
        let tol = if b.center_hz < 2.0 { 1.5 } else { 1.0 };
        assert!(
            (got - want).abs() < tol,
            "band {} Hz: {got:.2} dB vs target {want:.2} dB",
            b.center_hz
        );
        worst = worst.max((got - want).abs());
    }
    println!("ambient: worst band deviation {worst:.2} dB over 1–200 Hz");
}

#[test]
fn bad_input_names_the_option() {
    let err = |o: SimulateOptions| -> String {
        format!(
            "{:#}",
            simulate_with_model(
                &o,
                &site(),
                &Burst { amplitude_m_s2: 0.01 },
                &ctx(),
                Cursor::new(Vec::new())
            )
            .unwrap_err()
        )
    };
    let e = err(SimulateOptions { receivers: Some(vec!["p99".into()]), ..opts(1) });
    assert!(e.contains("--receivers") && e.contains("p99") && e.contains("p36"), "{e}");
    let e = err(SimulateOptions { receivers: Some(vec!["x=37".into()]), ..opts(1) });
    assert!(e.contains("--receivers") && e.contains("not in the transfer cache"), "{e}");
    let e = err(opts(0));
    assert!(e.contains("--passages"), "{e}");
    let e = err(SimulateOptions { headway_s: 30.0, headway_jitter_s: 0.0, ..opts(3) });
    assert!(e.contains("--headway") && e.contains("record"), "{e}");
    let e = err(SimulateOptions { start_utc: "yesterday".into(), ..opts(1) });
    assert!(e.contains("--start"), "{e}");
    let e = err(SimulateOptions { speed_scatter: 0.7, ..opts(1) });
    assert!(e.contains("--speed-scatter"), "{e}");
}

// ---------------------------------------------------------------------------------------------
// The real full chain, from the committed transfer cache, bands up to 20 Hz (fast).
// ---------------------------------------------------------------------------------------------

fn chain_opts(dir: &Path, name: &str, passages: usize) -> SimulateOptions {
    SimulateOptions {
        out: dir.join(name),
        passages,
        headway_s: 70.0,
        headway_jitter_s: 5.0,
        band_hi_hz: Some(20.0),
        progress: false,
        ..Default::default()
    }
}

/// Per passage: the z samples of its record window at p36.
fn record_windows(bytes: &[u8], truth: &metrovib::app::simulate::truth::SimTruth) -> Vec<Vec<f32>> {
    let (rec, _) = read_recording_bytes(bytes, "t");
    let s = rec.sensor("tianjin-line3/p36").unwrap();
    let z: Vec<f32> = s.blocks.iter().flat_map(|b| b.z.iter().copied()).collect();
    truth
        .passages
        .iter()
        .map(|p| {
            let a =
                (p.record_start_ns.seconds_since(truth.settings.start_ns) * 1024.0).ceil() as usize;
            let n = (truth.model.record_s * 1024.0) as usize;
            z[a..a + n].to_vec()
        })
        .collect()
}

fn band_db(x: &[f32]) -> Vec<(f64, f64)> {
    let cfg = AnalysisConfig {
        window_s: 8.0,
        method: MethodChoice::Fft,
        n_lo: 0,
        n_hi: 13,
        ..Default::default()
    };
    let a = analyze_axis(x, 1024.0, &cfg).unwrap();
    a.spectrum
        .bands
        .iter()
        .zip(&a.spectrum.accel_rms)
        .map(|(b, r)| (b.center_hz, 20.0 * (r / 1e-6).log10()))
        .collect()
}

#[test]
fn chain_passages_at_timetable_times_and_detected() {
    let dir = tempfile::tempdir().unwrap();
    // The model's 1–20 Hz passage is ~35 dB VAL at 36 m: a quiet ambient (0 dB at 10 Hz) keeps
    // it above the detector's background + 10 dB.
    let mut o = chain_opts(dir.path(), "chain-synthetic.mcap", 1);
    o.ambient = Some(AmbientSpec { level_10hz_db: 0.0, sensor_noise_m_s2_rt_hz: 1e-8 });
    let run = metrovib::app::simulate::run(&o, None).unwrap();
    let bytes = std::fs::read(&o.out).unwrap();
    let truth = read_truth_bytes(&bytes, "t").unwrap();
    assert_eq!(truth, run.outcome.truth);
    // The pass-time convention: the energy centroid of the vertical response lies within 1 s
    // of the train midpoint's pass time.
    let clean = SimulateOptions {
        ambient: None,
        out: dir.path().join("clean-synthetic.mcap"),
        ..o.clone()
    };
    metrovib::app::simulate::run(&clean, None).unwrap();
    let cb = std::fs::read(&clean.out).unwrap();
    let ct = read_truth_bytes(&cb, "c").unwrap();
    for (w, p) in record_windows(&cb, &ct).iter().zip(&ct.passages) {
        let e: f64 = w.iter().map(|v| f64::from(*v).powi(2)).sum();
        let tc: f64 = w
            .iter()
            .enumerate()
            .map(|(i, v)| i as f64 / 1024.0 * f64::from(*v).powi(2))
            .sum::<f64>()
            / e;
        let want = p.time_ns.seconds_since(p.record_start_ns);
        println!(
            "passage {}: energy centroid {tc:.2} s into the record, pass time {want:.2} s",
            p.index
        );
        assert!(
            (tc - want).abs() < 1.0,
            "passage {}: centroid {tc} s vs pass time {want} s",
            p.index
        );
    }
    // The detector (unchanged) on the recording with ambient.
    let (rec, errors) = read_recording_bytes(&bytes, "t");
    assert!(errors.is_empty(), "{errors:?}");
    let doc = metrovib::monitor::replay::replay_recording(&site(), &rec, &[], &o.out, None).doc;
    let s = doc.sensors.iter().find(|s| s.sensor_id.ends_with("p36")).unwrap();
    for e in &s.events {
        println!(
            "event {:.1}–{:.1} s, max {:.1} dB, background {:.1} dB",
            e.trigger_s, e.release_s, e.max_level_db, e.background_db
        );
    }
    assert_eq!(s.events.len(), 1);
    for (e, p) in s.events.iter().zip(&truth.passages) {
        let t = p.time_ns.seconds_since(truth.settings.start_ns);
        assert!(
            e.start_s < t && t < e.end_s,
            "event {}..{} s, pass time {t} s",
            e.start_s,
            e.end_s
        );
    }
}

#[test]
fn chain_roughness_trend_and_seeds() {
    let dir = tempfile::tempdir().unwrap();
    let base = SimulateOptions {
        ambient: None,
        quantum_m_s2: None,
        ..chain_opts(dir.path(), "flat-synthetic.mcap", 1)
    };
    let trend = SimulateOptions {
        out: dir.path().join("trend-synthetic.mcap"),
        trend_db_per_passage: 3.0,
        trend_from_passage: 0,
        ..base.clone()
    };
    let other =
        SimulateOptions { out: dir.path().join("other-synthetic.mcap"), seed: 99, ..base.clone() };
    for o in [&base, &trend, &other] {
        metrovib::app::simulate::run(o, None).unwrap();
    }
    let read = |o: &SimulateOptions| {
        let b = std::fs::read(&o.out).unwrap();
        let t = read_truth_bytes(&b, "t").unwrap();
        (record_windows(&b, &t), t)
    };
    let (wf, tf) = read(&base);
    let (wt, tt) = read(&trend);
    let (wo, _) = read(&other);
    assert_eq!(tt.passages.iter().map(|p| p.roughness_offset_db).collect::<Vec<_>>(), vec![3.0]);
    for i in 0..1 {
        let (bf, bt) = (band_db(&wf[i]), band_db(&wt[i]));
        // Bands 8–20 Hz: below ~7 Hz the response at 36 m is dominated by the static axle loads
        // (the quasi-static moving load), which do not scale with the irregularity (measured:
        // 1–6.3 Hz rise by −0.2…+1.8 dB for a 3 dB trend step, 8–20 Hz by 3.00 dB each).
        let d: Vec<f64> = bf
            .iter()
            .zip(&bt)
            .filter(|(f, _)| f.0 >= 7.9 && f.0 <= 20.0)
            .map(|(f, t)| t.1 - f.1)
            .collect();
        let mean = d.iter().sum::<f64>() / d.len() as f64;
        let want = tt.passages[i].roughness_offset_db;
        println!("passage {}: band levels rise by {mean:.3} dB on average (asked {want} dB); per band {d:.2?}", i + 1);
        assert!((mean - want).abs() < 0.5, "passage {}: {mean} dB vs {want} dB", i + 1);
    }
    // A different seed is a different irregularity realisation: band levels differ.
    let (bf, bo) = (band_db(&wf[0]), band_db(&wo[0]));
    let diff: f64 =
        bf.iter().zip(&bo).map(|(a, b)| (a.1 - b.1).abs()).sum::<f64>() / bf.len() as f64;
    println!("seed 1 vs seed 99, passage 1: mean |band difference| {diff:.2} dB");
    assert!(diff > 0.3, "{diff}");
    assert_ne!(tf.passages[0].seed, read(&other).1.passages[0].seed);
}

#[test]
fn missing_cache_and_unlabelled_name_are_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let site_dir = dir.path().join("site");
    std::fs::create_dir_all(&site_dir).unwrap();
    std::fs::copy(Path::new(SITE).join("site.toml"), site_dir.join("site.toml")).unwrap();
    let o =
        SimulateOptions { site: site_dir.clone(), ..chain_opts(dir.path(), "x-synthetic.mcap", 1) };
    let e = format!("{:#}", metrovib::app::simulate::run(&o, None).unwrap_err());
    assert!(
        e.contains("missing transfer cache") && e.contains("--cache-band") && e.contains("--site"),
        "{e}"
    );
    let o = SimulateOptions { out: dir.path().join("real.mcap"), ..o };
    let e = format!("{:#}", metrovib::app::simulate::run(&o, None).unwrap_err());
    assert!(e.contains("--out") && e.contains("synthetic"), "{e}");
}
