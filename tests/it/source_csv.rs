//! CSV import: the real Munich bridge load test (MIT, `tests/data/munich-bridge`) and synthetic
//! exports for the error paths.

#![allow(clippy::unwrap_used)] // test helpers: a panic is a test failure

use metrovib::source::accel_unit::AccelUnit;
use metrovib::source::csv_import::{import_csv, CsvImportOptions};
use metrovib::source::mcap_read::read_recording;
use metrovib::source::quality::{check_series, clean_segments};
use std::io::Read;
use std::path::Path;

const MUNICH: &str =
    "tests/data/munich-bridge/UniBw_2022-04-11_ref_support_load_01AllM100Hz.csv.zip";

#[test]
fn munich_bridge_import_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let input = Path::new(env!("CARGO_MANIFEST_DIR")).join(MUNICH);
    let out = dir.path().join("munich.mcap");
    let opts = CsvImportOptions::new(&input, &out, "unibw", "acc01");
    let sum = import_csv(&opts).unwrap();
    println!(
        "munich: {} rows, {} Hz ({}), time column {:?}, {} blocks, {:.1} s, jitter std {:.3e} s, \
         max |dev| {:.3e} s, gaps {}, notes {:?}",
        sum.rows,
        sum.rate_hz,
        sum.rate_source,
        sum.time_column,
        sum.blocks,
        sum.duration_s,
        sum.timing.jitter_std_s,
        sum.timing.max_abs_deviation_s,
        sum.timing.gaps,
        sum.notes
    );
    assert_eq!(sum.rows, 72_000);
    assert!((sum.rate_hz - 100.0).abs() < 1e-6);
    assert_eq!(sum.time_column.as_deref(), Some("Time (-)"));
    assert_eq!(sum.axes.len(), 1);
    assert_eq!(sum.axes[0].column, "ACC01_z [g]");
    assert_eq!(sum.axes[0].unit, AccelUnit::StandardGravity);
    assert_eq!(sum.t0.unwrap().to_utc_string(), "2022-11-04T08:36:24.897Z");

    // Values straight from the CSV, for the comparison.
    let mut z = zip::ZipArchive::new(std::fs::File::open(&input).unwrap()).unwrap();
    let mut text = String::new();
    z.by_index(0).unwrap().read_to_string(&mut text).unwrap();
    let want: Vec<f32> = text
        .lines()
        .skip(1)
        .map(|l| (l.split(',').nth(1).unwrap().parse::<f64>().unwrap() * 9.80665) as f32)
        .collect();
    assert_eq!(want.len(), 72_000);

    let (rec, errors) = read_recording(&out);
    assert!(errors.is_empty(), "{errors:?}");
    let s = rec.sensor("unibw/acc01").unwrap();
    assert_eq!(s.channel, "/vib/unibw/acc01/accel");
    let got: Vec<f32> = s.blocks.iter().flat_map(|b| b.z.iter().copied()).collect();
    assert_eq!(got.len(), want.len());
    assert_eq!(got, want);
    assert!(s.blocks.iter().all(|b| b.x.is_empty() && b.y.is_empty() && b.sample_rate_hz == 100.0));
    let q = check_series(&s.sensor_id, &s.blocks);
    println!("munich quality: {} issues", q.issues.len());
    assert!(q.is_clean(), "{:?}", q.issues);
    let segs = clean_segments(&s.blocks);
    assert_eq!(segs.len(), 1);
    assert_eq!(segs[0].samples(), 72_000);
}

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn rate_option_units_flag_and_errors() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o.mcap");
    // No time column, semicolons, explicit columns and unit.
    let p = write(dir.path(), "a.csv", "a;b;c\n1;2;3\n4;5;6\n7;8;9\n");
    let mut o = CsvImportOptions::new(&p, &out, "s", "x1");
    o.rate_hz = Some(200.0);
    o.unit = Some(AccelUnit::MillimetrePerSecondSquared);
    o.x_column = Some("a".into());
    o.z_column = Some("c".into());
    let sum = import_csv(&o).unwrap();
    assert_eq!((sum.rows, sum.rate_hz, sum.rate_source.as_str()), (3, 200.0, "rate option"));
    let (rec, _) = read_recording(&out);
    let b = &rec.sensor("s/x1").unwrap().blocks[0];
    assert_eq!(b.x, vec![0.001f32, 0.004, 0.007]);
    assert_eq!(b.z, vec![0.003f32, 0.006, 0.009]);
    assert!(b.y.is_empty());

    // No rate and no time column.
    o.rate_hz = None;
    let e = import_csv(&o).unwrap_err().to_string();
    assert!(e.contains("no time column") && e.contains("a.csv"), "{e}");

    // A bad number names the line and column.
    let p = write(dir.path(), "b.csv", "Time [s],ACC_x [m/s^2]\n0.0,1\n0.01,oops\n");
    let e = import_csv(&CsvImportOptions::new(&p, &out, "s", "x")).unwrap_err().to_string();
    assert!(e.contains("b.csv") && e.contains("line 3") && e.contains("ACC_x [m/s^2]"), "{e}");

    // Header unit contradicting the option.
    let p = write(dir.path(), "c.csv", "t,ACC_z [g]\n0,1\n0.01,1\n");
    let mut o = CsvImportOptions::new(&p, &out, "s", "x");
    o.unit = Some(AccelUnit::MetrePerSecondSquared);
    let e = import_csv(&o).unwrap_err().to_string();
    assert!(e.contains("line 1") && e.contains("ACC_z [g]"), "{e}");

    // Unknown header unit.
    let p = write(dir.path(), "d.csv", "t,ACC_z [ft/s^2]\n0,1\n");
    let e = import_csv(&CsvImportOptions::new(&p, &out, "s", "x")).unwrap_err().to_string();
    assert!(e.contains("ft/s^2"), "{e}");

    // Non-uniform time column: a gap and jitter are reported.
    let mut text = "time,ACC_x [m/s²]\n".to_string();
    for i in 0..300 {
        if (100..110).contains(&i) {
            continue;
        }
        let jitter = if i >= 200 && i % 2 == 0 { 0.003 } else { 0.0 };
        text.push_str(&format!("{},{}\n", i as f64 * 0.01 + jitter, i));
    }
    let p = write(dir.path(), "e.csv", &text);
    let sum = import_csv(&CsvImportOptions::new(&p, &out, "s", "x")).unwrap();
    assert_eq!(sum.timing.gaps, 1);
    assert!(sum.timing.irregular_blocks >= 1, "{:?}", sum.timing);
    assert!(sum.notes.iter().any(|n| n.contains("not uniform")), "{:?}", sum.notes);
    let (rec, _) = read_recording(&out);
    let q = check_series("s/x", &rec.sensor("s/x").unwrap().blocks);
    assert!(q
        .issues
        .iter()
        .any(|i| i.kind == metrovib::source::quality::IssueKind::Gap && i.count == 10));
}

/// Columns named `x`, `y`, `z` with units, the strong-motion units, date-times with offsets and
/// in a local zone (`--tz`), and error messages that name real flags: through the binary, as
/// a user types it.
#[test]
fn plain_axis_names_gal_time_zones_and_errors_that_name_real_flags() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o.mcap");
    let run = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_metrovib"))
            .arg("import")
            .arg("csv")
            .args(args)
            .current_dir("/")
            .output()
            .unwrap()
    };
    let o_s = out.to_str().unwrap();
    // Local Tianjin time (UTC+8), gal on z and mg on x.
    let p = write(
        dir.path(),
        "tj.csv",
        "time,x [mg],z [gal]\n2026-12-25 08:00:00.000,1,2\n2026-12-25 08:00:00.010,1,2\n\
         2026-12-25 08:00:00.020,1,2\n",
    );
    let o = run(&[p.to_str().unwrap(), "--out", o_s, "--tz", "Asia/Shanghai"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout).to_string();
    assert!(stdout.contains("x = \"x [mg]\" (mg)"), "{stdout}");
    let notes = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(notes.contains("local time in Asia/Shanghai"), "{notes}");
    let (rec, _) = read_recording(&out);
    let b = &rec.sensor("import/acc1").unwrap().blocks[0];
    // 08:00 in Tianjin is 00:00 UTC.
    assert_eq!(b.t0.to_utc_string(), "2026-12-25T00:00:00.000Z");
    assert!((b.z[0] as f64 - 0.02).abs() < 1e-7, "2 gal = 0.02 m/s², got {}", b.z[0]);
    assert!((b.x[0] as f64 - 9.80665e-3).abs() < 1e-8, "1 mg, got {}", b.x[0]);
    assert!(b.y.is_empty());

    // The same instant written with its offset needs no --tz (and --tz does not move it).
    let p = write(
        dir.path(),
        "off.csv",
        "time,z [um/s^2]\n2026-12-25T08:00:00+08:00,5\n2026-12-25T08:00:00.01+08:00,5\n",
    );
    let o = run(&[p.to_str().unwrap(), "--out", o_s, "--tz", "Europe/Berlin"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (rec, _) = read_recording(&out);
    let b = &rec.sensor("import/acc1").unwrap().blocks[0];
    assert_eq!(b.t0.to_utc_string(), "2026-12-25T00:00:00.000Z");
    assert!((b.z[0] as f64 - 5e-6).abs() < 1e-12);

    // No axis column: the message names --columns, not flags that do not exist.
    let p = write(dir.path(), "none.csv", "time,speed\n0,1\n0.01,2\n");
    let o = run(&[p.to_str().unwrap(), "--out", o_s]);
    let e = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(!o.status.success() && e.contains("--columns x=NAME"), "{e}");
    assert!(!e.contains("--x/--y/--z"), "{e}");
    // An unknown zone and an unknown unit are named.
    let p = write(dir.path(), "u.csv", "t,z\n0,1\n0.01,1\n");
    let o = run(&[p.to_str().unwrap(), "--out", o_s, "--unit", "furlong"]);
    let e = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(e.contains("furlong") && e.contains("gal"), "{e}");
    let o = run(&[p.to_str().unwrap(), "--out", o_s, "--tz", "Mars/Olympus"]);
    let e = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(!o.status.success() && e.contains("Mars/Olympus"), "{e}");
}
