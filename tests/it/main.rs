//! The integration tests, one binary: each module is one area (the module names say which:
//! `dsp_*`, `model_*`, `calibrate_*`, `serve_*`, `sink_*`, `source_*`, …), and the `*_common`
//! modules are the helpers they share. One binary links the crate and its dependencies once
//! instead of once per file. Run one area with `cargo test --test it serve_` (a name filter).

// Test helpers are not #[test] fns, so allow-unwrap-in-tests does not reach them: in test code
// a panic is a test failure.
#![allow(clippy::unwrap_used)]

mod alertmanager_common;
mod calibrate_common;
mod chain_common;
mod serve_common;
mod tools;

mod alert_engine;
mod calibrate_core;
mod calibrate_daemon;
mod calibrate_serve;
mod calibrate_site;
mod cli;
mod config_site;
mod criteria_assess;
mod dsp_interval;
mod dsp_scipy_oracle;
mod dsp_sweep;
mod dsp_weighting_table;
mod golden_documents;
mod model_bandgap;
mod model_barrier;
mod model_chain;
mod model_chain_100hz;
mod model_cli;
mod model_ground;
mod model_irregularity;
mod model_passage;
mod model_passage_reduced;
mod model_piles_design;
mod model_source_term;
mod model_track;
mod model_vehicle;
mod monitoring_site;
mod predict_ground;
mod rolling_recorder;
mod run_anywhere;
mod serve_config;
mod serve_crash;
mod serve_http;
mod serve_live;
mod serve_notify;
mod serve_pacing;
mod serve_perf;
mod serve_pipeline;
mod serve_recorder;
mod serve_replay;
mod simulate;
mod sink_alertmanager;
mod sink_dispatch;
mod sink_mcap_events;
mod sink_zenoh;
mod source_conformance;
mod source_csv;
mod source_mcap;
mod source_python;
mod status_page;
mod systemd;
mod zenoh_source;
