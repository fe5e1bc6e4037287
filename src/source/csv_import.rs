//! Import of DAQ CSV exports (plain or inside a `.zip`) into a metrovib MCAP recording.
//!
//! This file owns the CSV conventions metrovib understands:
//! * **Delimiter**: `,`, `;` or tab, sniffed from the header line (or given).
//! * **Time column**: given by name, or the first column whose name without its unit is `time`,
//!   `t`, `timestamp`, `datetime` or starts with `time` (case-insensitive), e.g. `Time [s]`,
//!   `Time (-)`. Values are seconds (ms with a `[ms]` header) or date-times (with their UTC
//!   offset, else in `local_time`, default UTC), see [`super::csv_time`]. Without a time column, `rate_hz` is required and sample *i* is at
//!   `start_time + i / rate`.
//! * **Rate**: `rate_hz` if given, else 1 / median interval of the time column. The uniformity of
//!   the time column is always checked by [`BlockAssembler`] (gaps > 1.5 T, jitter > 10 % of T
//!   sets `FLAG_IRREGULAR_SAMPLING`) and reported in the [`ImportSummary`].
//! * **Axes**: `x_column`/`y_column`/`z_column` by (full or unit-less) name; otherwise every column
//!   whose unit-less name is `x`, `y` or `z` or contains `ACC` (case-insensitive), its axis taken
//!   from a trailing `x`/`y`/`z` of the unit-less name (`z [m/s^2]` → z, `ACC01_z [g]` → z).
//!   Ambiguity is an error that lists the columns and names the `--columns` option.
//! * **Units**: from the header in brackets or parentheses (`[g]`, `[gal]`, `[mg]`, `[m/s^2]`,
//!   `[m/s²]`, `[mm/s^2]`, `[um/s^2]`) or from `unit`; a header unit that contradicts `unit` is
//!   an error. Values are converted to m/s² (g × 9.80665, gal × 0.01). An empty cell is read as NaN (then reported by the quality
//!   checks); a non-number is an error naming the file, line and column.
//! * **Output**: blocks of `block_duration_s` (default 1 s) written through [`RecordingWriter`]
//!   as sensor `<site>/<sensor>`, streamed (the CSV text itself is held in memory).

use super::accel_unit::AccelUnit;
use super::assembler::{AssemblerConfig, BlockAssembler, TimingStats};
use super::csv_time::{detect_format, has_offset, parse_time, LocalTime, TimeFormat};
use super::error::SourceError;
use super::mcap_write::{RecordingWriter, SensorConstants, WriterOptions};
use crate::sample::Axis;
use crate::units::TimestampNs;
use serde::Serialize;
use std::io::Read;
use std::path::{Path, PathBuf};

/// Options of [`import_csv`] (what `metrovib import csv` passes).
#[derive(Debug, Clone, PartialEq)]
pub struct CsvImportOptions {
    pub input: PathBuf,
    pub output: PathBuf,
    /// `--rate`: nominal sample rate; required without a time column.
    pub rate_hz: Option<f64>,
    /// `--unit`: unit of the axis columns (checked against header units).
    pub unit: Option<AccelUnit>,
    /// Axis column names (`--columns`); all `None` = auto (columns named `x`, `y`, `z`, or
    /// containing `ACC`).
    pub x_column: Option<String>,
    pub y_column: Option<String>,
    pub z_column: Option<String>,
    /// Time column name; `None` = auto-detect.
    pub time_column: Option<String>,
    /// Do not use a time column even if one is detected (then `rate_hz` is required).
    pub ignore_time_column: bool,
    /// Time of the first row when there is no time column (default 0 = 1970-01-01).
    pub start_time: TimestampNs,
    /// How date-times without a UTC offset are read (`--tz`; default UTC).
    pub local_time: LocalTime,
    pub site: String,
    pub sensor: String,
    pub block_duration_s: f64,
    pub delimiter: Option<u8>,
    pub writer: WriterOptions,
}

impl CsvImportOptions {
    /// Defaults: auto columns and units, 1 s blocks, zstd.
    pub fn new(input: &Path, output: &Path, site: &str, sensor: &str) -> CsvImportOptions {
        CsvImportOptions {
            input: input.to_path_buf(),
            output: output.to_path_buf(),
            rate_hz: None,
            unit: None,
            x_column: None,
            y_column: None,
            z_column: None,
            time_column: None,
            ignore_time_column: false,
            start_time: TimestampNs(0),
            local_time: LocalTime::Utc,
            site: site.to_string(),
            sensor: sensor.to_string(),
            block_duration_s: 1.0,
            delimiter: None,
            writer: WriterOptions::default(),
        }
    }
}

impl CsvImportOptions {
    /// Applies a `--columns` value: either `x=COL,y=COL,z=COL` (any subset, any order) or a
    /// plain list `COL1,COL2,COL3` taken as x, y, z in that order. Replaces earlier selections.
    pub fn set_columns(&mut self, spec: &str) -> Result<(), ColumnsError> {
        let parts: Vec<&str> = spec.split(',').map(str::trim).filter(|p| !p.is_empty()).collect();
        if parts.is_empty() || parts.len() > 3 {
            return Err(ColumnsError {
                spec: spec.to_string(),
                problem: "give 1 to 3 columns".into(),
            });
        }
        let mut cols: [Option<String>; 3] = [None, None, None];
        let keyed = parts.iter().all(|p| p.split_once('=').is_some_and(|(k, _)| k.len() == 1));
        for (i, p) in parts.iter().enumerate() {
            let (k, name) = if keyed {
                let (k, v) = p.split_once('=').unwrap_or(("", p));
                let k = match k.to_ascii_lowercase().as_str() {
                    "x" => 0,
                    "y" => 1,
                    "z" => 2,
                    other => {
                        return Err(ColumnsError {
                            spec: spec.to_string(),
                            problem: format!("unknown axis {other:?}"),
                        })
                    }
                };
                (k, v)
            } else {
                (i, *p)
            };
            if cols[k].replace(name.to_string()).is_some() {
                return Err(ColumnsError {
                    spec: spec.to_string(),
                    problem: "axis given twice".into(),
                });
            }
        }
        let [x, y, z] = cols;
        (self.x_column, self.y_column, self.z_column) = (x, y, z);
        Ok(())
    }
}

/// A `--columns` value that names no valid selection.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("--columns {spec:?}: {problem}")]
pub struct ColumnsError {
    /// The value given.
    pub spec: String,
    /// What is wrong with it.
    pub problem: String,
}

/// One imported axis.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AxisImport {
    pub axis: Axis,
    pub column: String,
    pub unit: AccelUnit,
}

/// What [`import_csv`] did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ImportSummary {
    pub input: String,
    pub output: String,
    pub sensor_id: String,
    pub topic: String,
    /// Data rows read.
    pub rows: u64,
    pub rate_hz: f64,
    /// `"rate option"` or `"time column"`.
    pub rate_source: String,
    pub time_column: Option<String>,
    pub axes: Vec<AxisImport>,
    pub blocks: u64,
    pub t0: Option<TimestampNs>,
    pub duration_s: f64,
    /// Uniformity of the time column (intervals, jitter, gaps, irregular blocks).
    pub timing: TimingStats,
    /// Assumptions and warnings, e.g. "date-times read as UTC".
    pub notes: Vec<String>,
}

/// Splits `ACC01_z [g]` into (`ACC01_z`, `Some("g")`).
pub fn split_header_unit(h: &str) -> (String, Option<String>) {
    let t = h.trim();
    for (open, close) in [('[', ']'), ('(', ')')] {
        if t.ends_with(close) {
            if let Some(i) = t.rfind(open) {
                let unit = t[i + 1..t.len() - 1].trim().to_string();
                return (t[..i].trim().to_string(), Some(unit));
            }
        }
    }
    (t.to_string(), None)
}

fn is_time_name(base: &str) -> bool {
    let b = base.trim().to_ascii_lowercase();
    matches!(b.as_str(), "time" | "t" | "timestamp" | "datetime" | "date_time")
        || b.starts_with("time")
}

fn read_input(path: &Path) -> Result<Vec<u8>, SourceError> {
    let io = |what| move |source| SourceError::Io { path: path.to_path_buf(), what, source };
    let bytes = std::fs::read(path).map_err(io("reading the CSV file"))?;
    unzip_if_zip(bytes, path, 0)
}

fn unzip_if_zip(bytes: Vec<u8>, path: &Path, depth: u32) -> Result<Vec<u8>, SourceError> {
    if !bytes.starts_with(b"PK\x03\x04") {
        return Ok(bytes);
    }
    let file = path.display().to_string();
    let zerr = |reason: String| SourceError::Import { file: file.clone(), reason };
    if depth >= 2 {
        return Err(zerr("zip nested more than twice".into()));
    }
    let mut z = zip::ZipArchive::new(std::io::Cursor::new(bytes))
        .map_err(|e| zerr(format!("unreadable zip: {e}")))?;
    let names: Vec<String> = z.file_names().map(str::to_string).collect();
    let mut files: Vec<&String> = names.iter().filter(|n| !n.ends_with('/')).collect();
    files.sort();
    let pick = match files.as_slice() {
        [one] => (*one).clone(),
        many => many
            .iter()
            .find(|n| n.to_ascii_lowercase().contains(".csv"))
            .map(|s| (*s).clone())
            .ok_or_else(|| zerr(format!("zip holds no CSV member (members: {names:?})")))?,
    };
    let mut inner = Vec::new();
    z.by_name(&pick)
        .map_err(|e| zerr(format!("zip member {pick:?}: {e}")))?
        .read_to_end(&mut inner)
        .map_err(|e| zerr(format!("zip member {pick:?}: {e}")))?;
    // Some exports name a plain CSV `.csv.zip` inside the zip; a real nested zip is unpacked.
    unzip_if_zip(inner, path, depth + 1)
}

fn sniff_delimiter(text: &[u8]) -> u8 {
    let line = text.split(|&b| b == b'\n').next().unwrap_or_default();
    let count = |d: u8| line.iter().filter(|&&b| b == d).count();
    [b',', b';', b'\t'].into_iter().max_by_key(|&d| count(d)).unwrap_or(b',')
}

/// Whether a header names an acceleration axis: `x`, `y` or `z` (any case, with or without a
/// unit in brackets), or a name containing `ACC`.
fn is_axis_name(header: &str) -> bool {
    let base = split_header_unit(header).0;
    let b = base.trim().to_ascii_lowercase();
    matches!(b.as_str(), "x" | "y" | "z") || b.to_ascii_uppercase().contains("ACC")
}

/// What the import assumed about a date-time column, from its first value.
fn date_time_note(header: &str, first: &str, local: &LocalTime) -> String {
    match local {
        _ if has_offset(first) => {
            format!("time column {header:?}: date-times with their UTC offset")
        }
        LocalTime::Utc => format!(
            "time column {header:?}: date-times without an offset read as UTC (give --tz ZONE \
             for local times)"
        ),
        LocalTime::Zone(tz) => format!(
            "time column {header:?}: date-times without an offset read as local time in {}",
            tz.iana_name().unwrap_or("the given zone")
        ),
    }
}

fn axis_of(base: &str) -> Option<Axis> {
    match base.trim().chars().last()?.to_ascii_lowercase() {
        'x' => Some(Axis::X),
        'y' => Some(Axis::Y),
        'z' => Some(Axis::Z),
        _ => None,
    }
}

/// Imports the CSV and writes the MCAP; see the file documentation.
pub fn import_csv(opts: &CsvImportOptions) -> Result<ImportSummary, SourceError> {
    let file = opts.input.display().to_string();
    let text = read_input(&opts.input)?;
    let delim = opts.delimiter.unwrap_or_else(|| sniff_delimiter(&text));
    let mut rdr = csv::ReaderBuilder::new().delimiter(delim).flexible(false).from_reader(&text[..]);
    let headers: Vec<String> = rdr
        .headers()
        .map_err(|e| SourceError::Csv {
            file: file.clone(),
            line: 1,
            column: String::new(),
            reason: format!("unreadable header: {e}"),
        })?
        .iter()
        .map(|h| h.trim_start_matches('\u{feff}').to_string())
        .collect();
    let ierr = |reason: String| SourceError::Import { file: file.clone(), reason };
    let find = |name: &str| {
        headers
            .iter()
            .position(|h| h == name || split_header_unit(h).0 == name)
            .ok_or_else(|| ierr(format!("no column named {name:?} (columns: {headers:?})")))
    };

    // Time column.
    let time_col = if opts.ignore_time_column {
        None
    } else if let Some(t) = &opts.time_column {
        Some(find(t)?)
    } else {
        headers.iter().position(|h| is_time_name(&split_header_unit(h).0))
    };

    // Axis columns.
    let mut axes: Vec<(Axis, usize)> = vec![];
    let explicit =
        [(Axis::X, &opts.x_column), (Axis::Y, &opts.y_column), (Axis::Z, &opts.z_column)];
    if explicit.iter().any(|(_, c)| c.is_some()) {
        for (a, c) in explicit {
            if let Some(c) = c {
                axes.push((a, find(c)?));
            }
        }
    } else {
        let acc: Vec<usize> = (0..headers.len())
            .filter(|&i| Some(i) != time_col && is_axis_name(&headers[i]))
            .collect();
        if acc.is_empty() {
            return Err(ierr(format!(
                "no acceleration column found (none is named x, y or z and no name contains \
                 \"ACC\"; give --columns x=NAME,y=NAME,z=NAME); columns: {headers:?}"
            )));
        }
        for &i in &acc {
            let base = split_header_unit(&headers[i]).0;
            let Some(a) = axis_of(&base) else {
                return Err(ierr(format!(
                    "column {:?} has no axis suffix x/y/z; select columns with \
                     --columns x=NAME,y=NAME,z=NAME",
                    headers[i]
                )));
            };
            if let Some((_, j)) = axes.iter().find(|(b, _)| *b == a) {
                return Err(ierr(format!(
                    "columns {:?} and {:?} are both axis {}; select one with --columns {}=NAME",
                    headers[*j],
                    headers[i],
                    a.name(),
                    a.name()
                )));
            }
            axes.push((a, i));
        }
    }
    axes.sort();

    // Units.
    let mut axis_imports = vec![];
    for &(a, i) in &axes {
        let h = &headers[i];
        let header_unit = match split_header_unit(h).1 {
            Some(u) => Some(AccelUnit::parse(&u).ok_or_else(|| SourceError::UnknownUnit {
                context: format!("{file}: line 1, column {h:?}"),
                unit: u.clone(),
            })?),
            None => None,
        };
        let unit = match (header_unit, opts.unit) {
            (Some(hu), Some(ou)) if hu != ou => {
                return Err(SourceError::Csv {
                    file: file.clone(),
                    line: 1,
                    column: h.clone(),
                    reason: format!(
                        "header says {:?} but the unit option says {:?}",
                        hu.wire_name(),
                        ou.wire_name()
                    ),
                })
            }
            (Some(u), _) | (None, Some(u)) => u,
            (None, None) => {
                return Err(SourceError::Csv {
                    file: file.clone(),
                    line: 1,
                    column: h.clone(),
                    reason: format!(
                        "no unit in the header (e.g. [g], [gal], [m/s^2]) and no --unit ({})",
                        AccelUnit::names()
                    ),
                })
            }
        };
        axis_imports.push(AxisImport { axis: a, column: h.clone(), unit });
    }

    if time_col.is_none() && opts.rate_hz.is_none() {
        return Err(ierr("no time column found and no rate given (--rate)".into()));
    }
    if let Some(r) = opts.rate_hz {
        if !(r.is_finite() && r > 0.0) {
            return Err(ierr(format!("rate {r} Hz must be finite and > 0")));
        }
    }

    let mut notes = vec![];
    let mut cfg = AssemblerConfig {
        block_duration_s: opts.block_duration_s,
        nominal_rate_hz: opts.rate_hz,
        ..Default::default()
    };
    cfg.axes = [false; 3];
    for (a, _) in &axes {
        let k = match a {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        };
        cfg.axes[k] = true;
    }

    let mut writer = RecordingWriter::create(&opts.output, &opts.writer)?;
    let consts = SensorConstants {
        unit: Some(axis_imports.iter().map(|a| a.unit.wire_name()).collect::<Vec<_>>().join(",")),
        extra: [
            ("source_file".to_string(), file.clone()),
            (
                "source_columns".to_string(),
                axis_imports
                    .iter()
                    .map(|a| format!("{}={}", a.axis.name(), a.column))
                    .collect::<Vec<_>>()
                    .join(";"),
            ),
        ]
        .into_iter()
        .collect(),
        ..Default::default()
    };
    let ch = writer.add_sensor(&opts.site, &opts.sensor, &consts)?;
    let sensor_id = format!("{}/{}", opts.site, opts.sensor);
    let topic =
        RecordingWriter::<std::io::BufWriter<std::fs::File>>::topic(&opts.site, &opts.sensor);
    let mut asm = BlockAssembler::new(&sensor_id, &topic, cfg);

    let mut time_fmt: Option<TimeFormat> = None;
    let mut rows = 0u64;
    let mut blocks = 0u64;
    let mut t_first = None;
    let mut rec = csv::StringRecord::new();
    loop {
        let more = rdr.read_record(&mut rec).map_err(|e| SourceError::Csv {
            file: file.clone(),
            line: e.position().map_or(rows + 2, |p| p.line()),
            column: String::new(),
            reason: e.to_string(),
        })?;
        if !more {
            break;
        }
        let line = rec.position().map_or(rows + 2, |p| p.line());
        let t = match time_col {
            Some(tc) => {
                let v = rec.get(tc).unwrap_or_default();
                let fmt = *time_fmt.get_or_insert_with(|| {
                    let f = detect_format(&headers[tc], v);
                    if f == TimeFormat::DateTime {
                        notes.push(date_time_note(&headers[tc], v, &opts.local_time));
                    }
                    f
                });
                parse_time(v, fmt, &opts.local_time).ok_or_else(|| SourceError::Csv {
                    file: file.clone(),
                    line,
                    column: headers[tc].clone(),
                    reason: format!(
                        "time value {v:?} is not a number or YYYY-MM-DD HH:MM:SS[.f][+HH:MM]"
                    ),
                })?
            }
            None => {
                // rate_hz is Some here (checked above).
                let r = opts.rate_hz.unwrap_or(1.0);
                opts.start_time.add_seconds(rows as f64 / r)
            }
        };
        t_first.get_or_insert(t);
        let mut v = [0.0f64; 3];
        for a in &axis_imports {
            let col = axes.iter().find(|(b, _)| *b == a.axis).map_or(0, |x| x.1);
            let s = rec.get(col).unwrap_or_default().trim();
            let x: f64 = if s.is_empty() {
                f64::NAN
            } else {
                s.parse().map_err(|_| SourceError::Csv {
                    file: file.clone(),
                    line,
                    column: a.column.clone(),
                    reason: format!("{s:?} is not a number"),
                })?
            };
            let k = match a.axis {
                Axis::X => 0,
                Axis::Y => 1,
                Axis::Z => 2,
            };
            v[k] = x * a.unit.to_si_factor();
        }
        rows += 1;
        for b in asm.push(t, v) {
            writer.write_sample_block(ch, &b)?;
            blocks += 1;
        }
    }
    for b in asm.finish() {
        writer.write_sample_block(ch, &b)?;
        blocks += 1;
    }
    writer.finish()?;
    let timing = asm.stats();
    if rows == 0 {
        notes.push("the CSV has no data rows".into());
    }
    if let (Some(r), Some(_)) = (opts.rate_hz, time_col) {
        if timing.mean_interval_s > 0.0 && ((1.0 / timing.mean_interval_s) / r - 1.0).abs() > 0.01 {
            notes.push(format!(
                "the time column's mean rate {:.4} Hz differs from the given rate {r} Hz by more than 1 %",
                1.0 / timing.mean_interval_s
            ));
        }
    }
    if timing.gaps > 0 || timing.irregular_blocks > 0 || timing.overlaps > 0 {
        notes.push(format!(
            "time column not uniform: {} gaps, {} overlaps, {} irregular blocks (jitter std {:.3e} s)",
            timing.gaps, timing.overlaps, timing.irregular_blocks, timing.jitter_std_s
        ));
    }
    let rate_source = if opts.rate_hz.is_some() { "rate option" } else { "time column" };
    Ok(ImportSummary {
        input: file.clone(),
        output: opts.output.display().to_string(),
        sensor_id,
        topic,
        rows,
        rate_hz: timing.nominal_rate_hz,
        rate_source: rate_source.to_string(),
        time_column: time_col.map(|i| headers[i].clone()),
        axes: axis_imports,
        blocks,
        t0: t_first,
        duration_s: if timing.nominal_rate_hz > 0.0 {
            rows as f64 / timing.nominal_rate_hz
        } else {
            0.0
        },
        timing,
        notes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_units_and_time_names() {
        assert_eq!(split_header_unit("ACC01_z [g]"), ("ACC01_z".into(), Some("g".into())));
        assert_eq!(split_header_unit("Time (-)"), ("Time".into(), Some("-".into())));
        assert_eq!(split_header_unit("acc_x"), ("acc_x".into(), None));
        assert!(is_time_name("Time") && is_time_name("t") && is_time_name("timestamp"));
        assert!(!is_time_name("temperature"));
        assert_eq!(axis_of("ACC01_z"), Some(Axis::Z));
        assert_eq!(sniff_delimiter(b"a;b;c\n1;2;3"), b';');
        let mut o = CsvImportOptions::new(Path::new("a"), Path::new("b"), "s", "x");
        o.set_columns("z=ACC01_z [g], x=A").unwrap();
        assert_eq!((o.x_column.as_deref(), o.y_column.as_deref()), (Some("A"), None));
        assert_eq!(o.z_column.as_deref(), Some("ACC01_z [g]"));
        o.set_columns("P,Q").unwrap();
        assert_eq!(
            (o.x_column.as_deref(), o.y_column.as_deref(), o.z_column.as_deref()),
            (Some("P"), Some("Q"), None)
        );
        assert!(o.set_columns("x=A,x=B").is_err());
        assert!(o.set_columns("w=A").is_err());
    }
}
