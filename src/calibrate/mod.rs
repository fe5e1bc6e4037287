//! Continuous model calibration (ground-and-piles §5): the parameters θ with priors and
//! bounds, the band-wise forward model in dB with analytic Jacobians, the batch MAP
//! Levenberg–Marquardt fit with its identifiability diagnostics, the recursive (extended Kalman)
//! estimator with innovation gating, drift detection and the versioned snapshot documents.
//!
//! Pure like `model`: no IO, no clock, no async. Time comes in as `TimestampNs` values with the
//! data; snapshots are (de)serialised to and from TOML strings, the app layer writes the files.
//!
//! Files, one concept each:
//! * `params`: [`Param`], [`ParamSet`], transforms (η = exp(p)), priors and bounds.
//! * `grid`: [`GridTable`], a per-band multilinear table with its axis derivatives.
//! * `forward`: [`ForwardModel`] and the measured [`PassageObs`]; predictions and Jacobians.
//! * `normal`: accumulation of the marginalised normal equations (per-passage offset o_p).
//! * `symmetric`: the few dense symmetric operations (faer eigen/Cholesky).
//! * `lm`: the batch MAP Levenberg–Marquardt fit ([`fit_batch`]).
//! * `diagnostics`: posterior covariance, correlations, cond(JᵀWJ), identifiability warnings.
//! * `kalman`: the recursive estimator ([`Kalman`]) with gating and change handling.
//! * `drift`: drift detection on the recursive history ([`DriftDetector`]).
//! * `snapshot`: the versioned snapshot document ([`Snapshot`]).
//!
//! # Forward model
//!
//! Band-wise in dB (`forward`, ground-and-piles §1 and §5), per passage p (speed v_p, tube),
//! receiver j and 1/3-octave band b:
//!
//! ```text
//! L_pred(b, j, p) = T_b(v_p; c_fst, c_r) + L_R,site(b; v_p) + ΔL_R(λ = v_p/f_b; θ_R)
//!                 + Tr(b, j; tube, v_p) − 27.29·f_b·(η − η0)·r_j/c + C_T,p + o_p
//! ```
//!
//! * T_b: the total dynamic support force per unit irregularity (dB re 1 N/µm) from
//!   `model::source_term_swept` on a grid: three speeds (the data's range ±3 %, linear in v) ×
//!   damping nodes c0/2, c0, 2c0 of each free damping (FST spring, fastener), linear in ln c. The
//!   interpolation error against a direct evaluation at the worst point between nodes (c0·√2,
//!   CFST, 15 m/s, 4–20 Hz) is ≤ 0.22 dB per band (`tests/it/calibrate_site.rs`), well below the
//!   2–4 dB pass-by scatter.
//! * L_R,site: the site spectrum's band level at λ_b = v/f_b (dB re 1 µm), 41 nodes in ln v.
//!   ΔL_R: the correction θ_R, one offset per wavelength node (1/3 octave in λ by default, linear
//!   in ln λ between nodes, prior 0 ± 10 dB) or parametric (a level plus a short-wave slope
//!   s·max(0, log2(λ_s/λ)), λ_s = 1 m).
//! * Tr: receiver acceleration per total support force, dB re (1 µm/s²)/N, from the transfer
//!   cache at the site's nominal soil damping, two speeds per tube, as an ensemble:
//!   Tr_eff = 10·lg⟨10^{(T_b,s + Tr_s)/10}⟩_s − T_b(v, c0) over `--ensemble-seeds` (24)
//!   realisations s of the random wheel phases, so T_b + L_R + Tr_eff is the expected level at
//!   nominal damping.
//! * ΔL_η (paper §3.3): r_j = √((x_j − x_tube)² + z_axis²) from the axis of the train's tube
//!   (tube 0 = the near tube, the chain's numbering) to the surface receiver; c = the
//!   thickness-weighted harmonic mean shear-wave speed and η0 = the thickness-weighted mean 2ζ of
//!   the layers above the tube axis. The formula reproduces §3.3 (−1.76 dB at 8 Hz, −13.87 dB at
//!   63 Hz for r = 39 m, c = 290 m/s, η = 0.06). Against one-band transfer tables at ζ = 0.04
//!   instead of 0.03 (η 0.06 → 0.08, ordinary track, 36 m, r = 35.0 m, c = 240.5 m/s): the level
//!   falls by 0.78 dB at 8 Hz and 1.82 dB at 31.5 Hz, where the term says 0.49 and 1.91 dB (×1.05
//!   at 31.5 Hz).
//! * C_T = 10·lg(T_record/T_event): the tables are means over the 32 s model record, the
//!   measurement is the event window's mean square.
//! * o_p ~ N(0, σ_o²), σ_o = 1.5 dB: the per-passage offset (axle load, speed effects),
//!   integrated out exactly: a passage's observations have covariance R = D + σ_o²·aaᵀ,
//!   D = diag(σ_b²), inverted by Sherman–Morrison; ô_p is reported per passage.
//! * Background: an observation carrying the background level L_bg of its band is predicted as
//!   10·lg(10^{L_pred/10} + 10^{L_bg/10}); its Jacobian row and offset loading a are the train's
//!   share w = 10^{L_pred/10}/(10^{L_pred/10} + 10^{L_bg/10}) times the background-free ones
//!   (a = 1 without background).
//!
//! Jacobians are analytic (roughness: interpolation weights; ∂/∂ln η = −27.29·f·η·r/c; damping:
//! the table's slope) and checked against central differences at three θ points, two speeds, both
//! tubes and both roughness parametrisations (1e-5 relative).
//!
//! Why an ensemble: one model passage (random phases per wheel, `phase_model = "independent"`)
//! scatters by ±3–5 dB per band around its expectation at one line per band and still ±2 dB at
//! eight (36 m, 6.3–50 Hz): the band level of 24 random-phase wheel contributions is close to
//! exponentially distributed. The 24-realisation table has a standard error ≈ ±0.9 dB per band
//! and lies within −0.68…+1.32 dB (mean +0.18 dB) of five 2-line passages, their own scatter.
//!
//! Lines per band: a one-line table evaluates source and transfer at one wavelength per band, a
//! three-line passage averages them over three; where the transfer curves within a band the two
//! differ. On the 48-passage three-receiver file, one-line tables left nodes at +0.96 ± 0.29 and
//! −1.02 ± 0.32 dB (3.2–3.4σ), and doubling their realisations moved nodes by at most 0.27 dB;
//! three-line tables brought every node within ±1 dB and η from +5.2 % to −0.2 %. Build the
//! tables with the recordings' lines per band (`--table-lines-per-band`; the default 1 keeps the
//! cache key of existing tables, `one_line_per_band_keeps_the_cache_key_of_older_tables`). How
//! many lines a table needs for real data (a continuous spectrum) is not measured.
//!
//! # Measured data
//!
//! Each sensor's pass-bys are detected as in `replay`; each event window is read as its exact
//! band energy (`ingest::event_bands`: one unwindowed FFT of the window, rectangular band edges,
//! ≥ 3 bins per band), the model's own band definition. A Hann window would weight the middle of
//! the window by up to 1/⟨w²⟩ = 2.67 (a centred pass-by reads high), and the filter bank's skirts
//! read a spectrum rising with frequency +0.08…+0.94 dB high (6.3–50 Hz on the bundled pass-bys),
//! so neither is used here (`dsp::band_energy`). The equally long stretch before the event is
//! read the same way as the background. With `background = "model"` (default) every resolved
//! band is used with its background level in the prediction; with `subtract` a band is used only
//! when it is `margin` (6 dB) above the background and is background-corrected (≤ 1.26 dB at
//! 6 dB), which keeps the passages that happened to be loud in a quiet band and reads high (known
//! θ, signal-to-background −3…+12 dB: mean node error −0.02 dB with the background in the model,
//! +1.91 dB with subtraction). Events of different sensors that overlap form one passage; speed
//! and tube come from the recording's `/vib/<site>/trains` log within 20 s of the passage, else
//! the site speed and tube 0 (`speed_source: site`). Sensors are matched to the cache's receivers
//! by distance from the centreline (±0.5 m). The batch fit starts at 6.3 Hz unless `--band-lo`
//! says otherwise (`DEFAULT_BAND_LO_HZ`): measured passages carry the quasi-static axle loads,
//! which dominate the 1–5 Hz bands at 36 m and are not in the dynamic-only source term (fitting
//! from 1 Hz put +18–21 dB of spurious irregularity at the 1.6–5 Hz wavelengths; a static-load
//! passage is 100 dB below the dynamic level at 6.3–12.5 Hz). A recording must be calibrated as
//! the track it runs on (`--variant`; the bundled one is ordinary track, as `cfst` it gives an
//! 11.6 dB misfit). On ordinary track the FST spring damping is not a free parameter.
//!
//! # Parameters, batch fit, diagnostics
//!
//! θ (`params`): the irregularity correction (per band: nodes on a wavelength grid anchored at the
//! longest measured wavelength v_max/f_lo, three per octave by default, `--nodes-per-octave` 1–6,
//! constant beyond the end nodes; or parametric), the global soil loss factor η, the FST spring
//! damping and the fastener damping, each free or fixed. Positive parameters are estimated as
//! ln x (η ± ln 2, damping ± ln 3 a priori; bounds η from 0.002 to 0.5, damping within ×/÷ 30).
//!
//! Batch fit (`lm`): MAP Levenberg–Marquardt on faer; cost Σ_p e_pᵀW_pe_p + Σ((u − u0)/σ)², step
//! (H + μ·diag H)δ = −g (Cholesky), Marquardt's gain-ratio update of μ, projection into the
//! bounds, stop on relative cost change 1e-10 or step 1e-7. The CLI fits twice, the second pass
//! with the per-band scatter σ_b from the first pass's residuals (floor 0.5 dB). Outputs:
//! estimates, posterior covariance (JᵀWJ + P⁻¹)⁻¹ with correlations, cond(JᵀWJ), misfit before
//! and after, per-passage offsets, per-band residual RMS.
//!
//! Diagnostics (`diagnostics`, §5.3): cond(JᵀWJ) on the data part only, scaled by the prior
//! standard deviations (1e16 means singular). `not identifiable: cond … > 1e6; the data do not
//! separate A, B, …` names the eigenvector of the smallest eigenvalue (components ≥ 0.25; the
//! JSON has `identifiable: false` and `confounded`); `confounded: A and B have posterior
//! correlation ±0.9x` for |ρ| > 0.95; `X: posterior std … is N % of the prior's` above 70 %.
//! On the synthetic problem: one receiver and one speed confound η with the roughness nodes; two
//! receivers (5 and 45 m) make η identifiable from their level difference (cond drops by > 10³);
//! FST damping with free roughness needs several speeds (roughness moves with λ = v/f, damping
//! stays at f); 3 receivers × 3 speeds × 60 passages recover every parameter within 3.5σ,
//! nodes ±1 dB, η ±20 %, misfit 2.0 ± 0.3 dB. A per-passage offset is always confounded with a
//! common roughness shift and is therefore integrated out under its prior.
//!
//! # Recursive estimator, drift, snapshots
//!
//! `kalman` (§5.5): an EKF with a random-walk state, one update per passage; process noise per
//! passage irregularity 0.01 dB², soil ln η 1e-6, damping ln c 1e-5; innovation S = HPHᵀ + R
//! (offset integrated out), Joseph-form update. Gating: a passage is rejected, with its reason,
//! when d² = νᵀS⁻¹ν exceeds the χ²_m quantile at 0.9999 (Wilson–Hilferty; the reason names the
//! three largest standardised innovations) or when |ô_p| > 4σ_o. After 3 consecutive rejections
//! the irregularity variances are raised to their priors and the passage is gated again: a real
//! roughness step then passes (`change_assumed`), a sensor fault does not. Tests: without process
//! noise the filter reproduces the batch fit (within 0.5σ, std within 25 %); a +5 dB step of the
//! short-wave roughness is tracked within 1 dB after 6 passages (the test allows 25); a sensor
//! 15 dB high, a 12 dB heavier train, another spectral shape and a dead sensor are rejected and
//! leave the state unchanged.
//!
//! `drift`: per band, the recovered irregularity at the site speed minus its minimum within the
//! window (default 7 days, after `baseline_passages` of warm-up); the misfit of the last 5
//! passages minus that of the first 10; thresholds 3 dB and 2 dB. In the daemon these become
//! alert observations `calibration_drift` (band = nominal Hz) and `calibration_misfit`, sensor
//! `calibration`, margin = threshold − rise. Test: 80 passages, short-wave irregularity +0.25 dB
//! per passage from passage 40, crossing 3 dB at passage 52; the alarm comes at passage 61 (the
//! filter's lag at q = 0.01 dB²; the test accepts 50–62).
//!
//! Snapshots (`snapshot`; written atomically by the app layer under
//! `<site>/snapshots/<YYYYMMDDTHHMMSSZ>.toml`, sorted by second then write order): parameters,
//! covariance, estimator, data window (first/last passage, accepted, rejected), misfit, cond,
//! code version, inputs' hash (site file + transfer cache + table request), variant. The daemon
//! starts from the latest readable snapshot. `predict ground --snapshot` applies a snapshot: its
//! irregularity correction to every scenario's spectrum (dynamic forces follow, quasi-static
//! loads do not), its η through the path term on the receiver spectra, its track damping only to
//! the scenario on the measured track; test: +6 dB and η0 + 0.02 move every 6.3–50 Hz band at
//! 36 m by 6 − 27.29·f·0.02·r/c within 0.05 dB.
//!
//! Forward tables are cached as `<site>/calibration-cache/forward-<variant>-<key>.json`, keyed by
//! the hash of the site file, the transfer cache and the request; the daemon uses the newest of
//! its variant whose site hash matches. Building them costs, per speed node (2) and realisation
//! (24), a fast source term and one chain passage per tube: 96 one-line passages, 31.7 min wall
//! (45 CPU-min) in the dev profile for the bundled site (release ≈ 2× faster);
//! `--cached-tables-only` fails instead, naming the file. The bundled site's committed tables are
//! one-line tables for a two-line recording.
//!
//! # Closed loops on simulated recordings
//!
//! * Bundled recording, daemon (`tests/it/calibrate_serve.rs`, `metrovib serve` on a copy of the
//!   site, the bundled `[calibration]` settings with `q_roughness_db2 = 1.0` and
//!   `baseline_passages = 4` for the file's compressed pace): 16 of 16 passages accepted with
//!   their logged speed and tube, 5 snapshots; the recovered irregularity rises from −0.59 dB
//!   after 4 passages to +2.66 dB at the end (truth 0 → +5.0 dB: the random-walk filter lags a
//!   ramp); `calibration_drift` warnings from passage 10 (12.5 Hz, +2.18 dB), the first alarm with
//!   passage 12 (12.5 Hz, +3.02 dB; the truth reaches 3 dB at passage 12), then 8, 31.5, 16, 25,
//!   10 and 40 Hz. With `background = "subtract"` the first alarm comes with passage 13. The
//!   daemon reads event bands exactly as the batch does, with the equally long stretch before
//!   the event (its sample ring doubles when calibration is on).
//! * Bundled recording, batch level (`--roughness parametric --fixed-soil`, committed tables,
//!   0.3 s): **+1.61 ± 0.40 dB** against the truth's mean +1.72 dB (slope −0.12 ± 0.15 dB/octave
//!   against 0; misfit 1.47 → 1.24 dB); the per-passage offsets rise by 4.01 dB from passages
//!   1–6 to 13–16 (truth 4.25 dB). With `--background subtract`: +2.23 ± 0.40 dB. With per-band
//!   nodes and η free the fit is reported not identifiable (short-wave nodes and η correlate at
//!   0.95–0.985, one receiver, one speed).
//! * Step (`tests/data/sim-step`, 10 passages, +4 dB from passage 5, a snapshot after every
//!   passage): +0.13, +0.11, +0.35, −0.03 dB over passages 1–4 (truth 0), then +0.99, +1.65,
//!   +2.08, +2.46, +2.79, +2.97 dB: within 1.5 dB of the step after 5 passages; every passage
//!   passed the χ² gate; no drift alarm (the recovered rise stays below 3 dB).
//! * Identifiable batch fit (`tests/data/sim-multi`: 48 passages with three lines per band,
//!   13.98–16.29 m/s, receivers at 20, 36 and 50 m, vertical only; forward tables with
//!   `--ensemble-seeds 16 --table-lines-per-band 3`): identifiable (cond 1.23e2), misfit
//!   0.89 → 0.87 dB, **η = 0.0602 ± 0.0013** (truth 0.06); the 11 one-third-octave nodes
//!   (0.26…2.58 m): +0.25, −0.07, −0.04, −0.47, −0.31, −0.12, −0.18, −0.54, −0.80, −0.15,
//!   −0.42 dB (σ 0.26–0.42 dB), mean −0.26 dB, all within ±1 dB, one at 2.8σ (1.63 m), every
//!   other within 2.0σ; octave nodes −0.04 ± 0.31, −0.31 ± 0.25, −0.42 ± 0.24, −0.47 ± 0.29 dB,
//!   all within 1.8σ. The common −0.26 dB is not analysed further.
//! * Data needed: the posterior σ of a one-third-octave node is ≈ 1.4 dB/√(passages × lines per
//!   band / 6) with three receivers (0.7–1.6 dB for 6 × 2, 0.5–0.7 dB for 16 × 3, 0.26–0.42 dB
//!   for 48 × 3); octave nodes reach ±1 dB with 16 passages.
//! * Worker: with the train log, passages at 12 and 18 m/s in both tubes come back within
//!   0.43 dB; without it (site speed, tube 0) up to 6.65 dB off.
//!
//! Bench (`cargo bench --bench calibrate`, release, the 2-core VM under load ≈ 8; 4 receivers ×
//! 14 bands, 3 speeds, 19 parameters): batch MAP-LM fit of 100 passages 21.6 ms (18.3–24.3 ms;
//! target ≤ 10 s); one recursive update 0.55 ms (0.51–0.62 ms; target ≤ 200 ms).

mod diagnostics;
mod drift;
mod forward;
mod grid;
mod kalman;
mod lm;
mod normal;
mod params;
mod row_major;
mod snapshot;
mod symmetric;

pub use diagnostics::{diagnose, Diagnostics, DiagnosticsOptions};
pub use drift::{DriftAlert, DriftDetector, DriftKind, DriftOptions};
pub use forward::{
    eta_attenuation_db, BandInfo, ForwardModel, Obs, PassageObs, SpeedSource, Tables,
    ATTENUATION_DB,
};
pub use grid::GridTable;
pub use kalman::{Kalman, KalmanOptions, UpdateOutcome};
pub use lm::{estimate_noise, fit_batch, FitOptions, FitResult};
pub use normal::{passage_covariance, NoiseModel, Normal, PassageFit};
pub use params::{default_params, Nominal, Param, ParamKind, ParamSet, RoughnessSpec, Transform};
pub use snapshot::{DataWindow, SnapParam, Snapshot, SNAPSHOT_SCHEMA};

/// Errors of the calibration core; each names the field or value at fault.
#[derive(Debug, thiserror::Error)]
pub enum CalibError {
    #[error("{key}: {reason}")]
    Invalid { key: String, reason: String },
    #[error("no usable observations: {0}")]
    NoData(String),
    #[error("linear algebra: {0}")]
    Numerical(String),
    #[error("snapshot: {0}")]
    Snapshot(String),
}

pub(crate) fn invalid(key: impl Into<String>, reason: impl Into<String>) -> CalibError {
    CalibError::Invalid { key: key.into(), reason: reason.into() }
}
