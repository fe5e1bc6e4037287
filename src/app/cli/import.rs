//! `metrovib import csv`: arguments, options and the import summary.

use super::output::stdout_write;
use crate::source::accel_unit::AccelUnit;
use crate::source::csv_import::{import_csv, CsvImportOptions};
use crate::source::csv_time::LocalTime;
use crate::source::mcap_write::CompressionChoice;
use anyhow::{Context, Result};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct CsvArgs {
    /// The CSV file (header row first; `.zip` archives with one CSV are read directly).
    pub file: PathBuf,
    /// Output MCAP file.
    #[arg(long)]
    pub out: PathBuf,
    /// Sample rate in Hz (required when there is no time column).
    #[arg(long)]
    pub rate: Option<f64>,
    /// Unit of the axis columns when the header does not say: g, gal (cm/s²), mg, m/s^2,
    /// mm/s^2 or um/s^2.
    #[arg(long)]
    pub unit: Option<String>,
    /// Axis columns: `x=COL,y=COL,z=COL` (any subset) or `COL1,COL2,COL3` (x, y, z).
    /// Default: the columns named x, y, z (a unit in brackets allowed) or containing ACC.
    #[arg(long)]
    pub columns: Option<String>,
    /// Name of the time column (default: auto-detect).
    #[arg(long)]
    pub time_column: Option<String>,
    /// Time zone of date-times without a UTC offset (IANA name, e.g. Asia/Shanghai);
    /// default UTC. Offsets in the values (`+08:00`, `Z`) are always honoured.
    #[arg(long)]
    pub tz: Option<String>,
    /// Ignore any time column and use --rate.
    #[arg(long)]
    pub no_time_column: bool,
    /// Site id used in the topic /vib/<site>/<sensor>/accel.
    #[arg(long, default_value = "import")]
    pub site: String,
    /// Sensor id used in the topic.
    #[arg(long, default_value = "acc1")]
    pub sensor: String,
    /// Chunk compression: zstd, lz4 or none.
    #[arg(long, default_value = "zstd")]
    pub compression: String,
}

pub fn run_csv(a: CsvArgs) -> Result<()> {
    let mut o = CsvImportOptions::new(&a.file, &a.out, &a.site, &a.sensor);
    o.rate_hz = a.rate;
    o.unit = match a.unit {
        Some(u) => Some(
            AccelUnit::parse(&u)
                .with_context(|| format!("--unit {u:?}: expected one of {}", AccelUnit::names()))?,
        ),
        None => None,
    };
    if let Some(c) = a.columns {
        o.set_columns(&c)?;
    }
    o.time_column = a.time_column;
    if let Some(z) = &a.tz {
        o.local_time = LocalTime::zone(z).map_err(|e| anyhow::anyhow!("--tz: {e}"))?;
    }
    o.ignore_time_column = a.no_time_column;
    let compression = a.compression;
    o.writer.compression = CompressionChoice::parse(&compression)
        .with_context(|| format!("--compression {compression:?}: expected zstd, lz4 or none"))?;
    let s = import_csv(&o)?;
    let axes: Vec<String> = s
        .axes
        .iter()
        .map(|a| format!("{} = {:?} ({})", a.axis.name(), a.column, a.unit.wire_name()))
        .collect();
    stdout_write(&format!(
        "imported {} rows at {:.4} Hz ({}) from {} into {} as {}: {} blocks, {:.1} s\n  axes: {}\n",
        s.rows,
        s.rate_hz,
        s.rate_source,
        s.input,
        s.output,
        s.topic,
        s.blocks,
        s.duration_s,
        axes.join("; ")
    ))?;
    for n in &s.notes {
        eprintln!("note: {n}");
    }
    Ok(())
}
