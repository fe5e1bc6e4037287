//! Parser of the SBB Niederwangen rail-roughness table `SRni.csv` (long form, CC0), from its
//! text: columns `sec` (track section), `damp` (rail dampers fitted), `r_id` (record id),
//! `Author`, `messdatum` (date), `rail` (L/R), `wl` (band centre wavelength, **cm**) and `R`
//! (level, dB re 1 µm). Rows are grouped into one [`RoughnessRecord`] per `r_id`, in order of
//! first appearance. The caller reads the file; this function does no IO.

use super::bands::{BandLevel, WavelengthBand};
use super::error::IrregularityError;

/// One measured roughness record (one rail of one section on one date).
#[derive(Debug, Clone, PartialEq)]
pub struct RoughnessRecord {
    /// Record id `r_id` as written (e.g. "1.0").
    pub record_id: String,
    /// Track section (`sec`, e.g. "B5").
    pub section: String,
    /// Rail dampers fitted (`damp`).
    pub damped: bool,
    /// Measuring party (`Author`).
    pub author: String,
    /// Date (`messdatum`, ISO).
    pub date: String,
    /// Rail, "L" or "R".
    pub rail: String,
    /// Band levels in file order, dB re 1 µm.
    pub levels: Vec<BandLevel>,
}

const COLUMNS: [&str; 8] = ["sec", "damp", "r_id", "Author", "messdatum", "rail", "wl", "R"];

/// Parses `SRni.csv` text into records.
pub fn parse_srni_csv(text: &str) -> Result<Vec<RoughnessRecord>, IrregularityError> {
    let mut rdr = csv::ReaderBuilder::new().has_headers(true).from_reader(text.as_bytes());
    let headers = rdr
        .headers()
        .map_err(|e| IrregularityError::Csv {
            line: 1,
            column: String::new(),
            message: e.to_string(),
        })?
        .clone();
    let mut idx = [0usize; 8];
    for (slot, name) in idx.iter_mut().zip(COLUMNS) {
        *slot = headers
            .iter()
            .position(|h| h.trim() == name)
            .ok_or(IrregularityError::MissingColumn { column: name })?;
    }
    let mut records: Vec<RoughnessRecord> = Vec::new();
    for (i, row) in rdr.records().enumerate() {
        let line = i as u64 + 2;
        let row = row.map_err(|e| IrregularityError::Csv {
            line,
            column: String::new(),
            message: e.to_string(),
        })?;
        let field = |k: usize| row.get(idx[k]).unwrap_or("").trim();
        let number = |k: usize| {
            field(k).parse::<f64>().map_err(|e| IrregularityError::Csv {
                line,
                column: COLUMNS[k].to_string(),
                message: format!("`{}`: {e}", field(k)),
            })
        };
        let wl_cm = number(6)?;
        let level_db = number(7)?;
        let band = WavelengthBand::nearest(wl_cm * 1e-2).map_err(|e| IrregularityError::Csv {
            line,
            column: "wl".into(),
            message: e.to_string(),
        })?;
        let damped = match field(1) {
            "True" | "true" | "1" => true,
            "False" | "false" | "0" => false,
            other => {
                return Err(IrregularityError::Csv {
                    line,
                    column: "damp".into(),
                    message: format!("`{other}` is not a boolean"),
                })
            }
        };
        let id = field(2);
        let level = BandLevel { band, level_db };
        match records.iter_mut().find(|r| r.record_id == id) {
            Some(r) => r.levels.push(level),
            None => records.push(RoughnessRecord {
                record_id: id.to_string(),
                section: field(0).to_string(),
                damped,
                author: field(3).to_string(),
                date: field(4).to_string(),
                rail: field(5).to_string(),
                levels: vec![level],
            }),
        }
    }
    Ok(records)
}
