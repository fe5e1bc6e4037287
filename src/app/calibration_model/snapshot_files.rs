//! Snapshot files: `<dir>/<UTC>.toml` (UTC as `YYYYMMDDTHHMMSSZ`, so names sort by time),
//! written atomically (temporary file in the same directory, fsync, rename, fsync of the
//! directory), listed, the latest loaded, and the history printed as a table and plotted as SVG
//! (`metrovib calibrate history`). The daemon writes into `<state_dir>/snapshots/` (never into
//! the site, which may be read-only); the batch `calibrate` writes into `<site>/snapshots/`;
//! the latest of a site is the newest across both.

use crate::calibrate::Snapshot;
use crate::report::plot::{line_chart_svg, Scale, Series};
use anyhow::{Context, Result};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The snapshot directory of a site directory.
pub fn snapshot_dir(site_dir: &Path) -> PathBuf {
    site_dir.join("snapshots")
}

/// File name of a snapshot created at `utc` (RFC 3339, e.g. `2026-12-14T02:30:00.123Z`).
pub fn file_name(utc: &str) -> String {
    let compact: String = utc.chars().filter(|c| c.is_ascii_digit()).take(14).collect();
    if compact.len() == 14 {
        format!("{}T{}Z.toml", &compact[..8], &compact[8..])
    } else {
        format!("{compact}.toml")
    }
}

/// Writes `snap` into the site's snapshot directory (see [`write_to`]).
pub fn write(site_dir: &Path, snap: &Snapshot) -> Result<PathBuf> {
    write_to(&snapshot_dir(site_dir), snap)
}

/// Writes `snap` atomically into `dir`; an existing file of the same second gets a `-N`
/// suffix.
pub fn write_to(dir: &Path, snap: &Snapshot) -> Result<PathBuf> {
    let dir = dir.to_path_buf();
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let text = snap.to_toml()?;
    let base = file_name(&snap.created_utc);
    let mut path = dir.join(&base);
    let mut k = 1;
    while path.exists() {
        path = dir.join(base.replace(".toml", &format!("-{k}.toml")));
        k += 1;
    }
    let tmp = dir
        .join(format!(".{}.tmp", path.file_name().and_then(|s| s.to_str()).unwrap_or("snapshot")));
    {
        let mut f =
            std::fs::File::create(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
        f.write_all(text.as_bytes())?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, &path)
        .with_context(|| format!("renaming {} to {}", tmp.display(), path.display()))?;
    if let Ok(d) = std::fs::File::open(&dir) {
        let _ = d.sync_all();
    }
    Ok(path)
}

/// The order of snapshot files: the UTC second, then the `-N` suffix of later files of the
/// same second (the unsuffixed file is the first: plain name order would put `Z.toml` after
/// `Z-1.toml`, and `-10` before `-2`).
fn order_key(p: &Path) -> (String, u64) {
    let stem = p.file_stem().and_then(|s| s.to_str()).unwrap_or_default();
    match stem.rsplit_once('-') {
        Some((base, k)) if !k.is_empty() && k.bytes().all(|b| b.is_ascii_digit()) => {
            (base.to_string(), k.parse().unwrap_or(u64::MAX))
        }
        _ => (stem.to_string(), 0),
    }
}

/// Snapshot files of a site, oldest first (by time, then by write order within a second).
pub fn list(site_dir: &Path) -> Result<Vec<PathBuf>> {
    list_in(&snapshot_dir(site_dir))
}

/// Snapshot files in `dir`, oldest first.
pub fn list_in(dir: &Path) -> Result<Vec<PathBuf>> {
    let dir = dir.to_path_buf();
    if !dir.exists() {
        return Ok(Vec::new());
    }
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .with_context(|| format!("reading {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.extension().is_some_and(|e| e == "toml")
                && !p.file_name().and_then(|n| n.to_str()).unwrap_or(".").starts_with('.')
        })
        .collect();
    v.sort_by_cached_key(|p| order_key(p));
    Ok(v)
}

pub fn read(path: &Path) -> Result<Snapshot> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    Snapshot::from_toml(&text).with_context(|| format!("snapshot {}", path.display()))
}

/// The latest snapshot of a site, if any (unreadable ones are skipped with a warning).
pub fn latest(site_dir: &Path) -> Result<Option<(PathBuf, Snapshot)>> {
    latest_in(&[snapshot_dir(site_dir)])
}

/// The latest snapshot across `dirs` (by the time in the file name), if any; unreadable ones
/// are skipped with a warning.
pub fn latest_in(dirs: &[PathBuf]) -> Result<Option<(PathBuf, Snapshot)>> {
    let mut all = Vec::new();
    for d in dirs {
        all.extend(list_in(d)?);
    }
    all.sort_by_cached_key(|p| order_key(p));
    for p in all.into_iter().rev() {
        match read(&p) {
            Ok(s) => return Ok(Some((p, s))),
            Err(e) => {
                tracing::warn!(file = %p.display(), error = %format!("{e:#}"), "skipping unreadable snapshot")
            }
        }
    }
    Ok(None)
}

/// The history: a terminal table and an SVG plot of every parameter (one series each; dB
/// parameters in dB, the others as 20·lg(x/x_first) so they share an axis).
pub fn history(site_dir: &Path) -> Result<(String, String)> {
    // Every snapshot file must read: a corrupt one is an error naming it, not a gap in the
    // history.
    let snaps: Vec<(PathBuf, Snapshot)> =
        list(site_dir)?.into_iter().map(|p| read(&p).map(|s| (p, s))).collect::<Result<_>>()?;
    let mut names: Vec<String> = Vec::new();
    for (_, s) in &snaps {
        for p in &s.parameters {
            if !names.contains(&p.name) {
                names.push(p.name.clone());
            }
        }
    }
    let mut table =
        format!("{:<22} {:<9} {:>9} {:>8}", "created (UTC)", "estimator", "misfit dB", "passages");
    for n in &names {
        table.push_str(&format!(" {n:>20}"));
    }
    table.push('\n');
    let mut series: Vec<Series> =
        names.iter().map(|n| Series { label: n.clone(), points: Vec::new() }).collect();
    for (i, (_, s)) in snaps.iter().enumerate() {
        table.push_str(&format!(
            "{:<22} {:<9} {:>9.2} {:>8}",
            s.created_utc.chars().take(22).collect::<String>(),
            s.estimator,
            s.misfit_db,
            s.window.passages
        ));
        for (k, n) in names.iter().enumerate() {
            match s.parameters.iter().find(|p| &p.name == n) {
                Some(p) => {
                    table.push_str(&format!(" {:>11.4} ±{:>7.4}", p.value, p.std));
                    let first = snaps
                        .iter()
                        .find_map(|(_, s)| s.parameters.iter().find(|q| &q.name == n))
                        .map(|q| q.value)
                        .unwrap_or(1.0);
                    let y = if p.unit == "dB" || p.unit == "dB/octave" {
                        p.value
                    } else {
                        20.0 * (p.value / first).log10()
                    };
                    series[k].points.push((i as f64, y));
                }
                None => table.push_str(&format!(" {:>20}", "–")),
            }
        }
        table.push('\n');
    }
    if snaps.is_empty() {
        table.push_str("(no snapshots)\n");
    }
    let svg = line_chart_svg(
        "Calibration history",
        "snapshot (oldest = 0)",
        "dB (ratio parameters: 20·lg(x/x₀))",
        &series,
        Scale::Linear,
        Scale::Linear,
    )?;
    Ok((table, svg))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn files_of_one_second_sort_in_write_order() {
        let names = [
            "20261214T053727Z-10",
            "20261214T053728Z",
            "20261214T053727Z-2",
            "20261214T053727Z",
            "20261214T053727Z-1",
        ];
        let mut v: Vec<PathBuf> =
            names.iter().map(|n| PathBuf::from(format!("{n}.toml"))).collect();
        v.sort_by_cached_key(|p| order_key(p));
        let got: Vec<&str> = v.iter().map(|p| p.file_stem().unwrap().to_str().unwrap()).collect();
        assert_eq!(
            got,
            [
                "20261214T053727Z",
                "20261214T053727Z-1",
                "20261214T053727Z-2",
                "20261214T053727Z-10",
                "20261214T053728Z"
            ]
        );
    }
}
