//! Placing passages into the continuous signal of one receiver axis: where a record starts on
//! the sensor's sample grid, adding the overlapping part of a record to a block, and the ADC
//! quantisation of the final samples.

/// The sensor sample at or after a record's start and the sub-sample advance to apply, for a
/// record starting `record_start_s` after sample 0 of the recording (rate `fs_hz`):
/// sample `start` is at record time `advance_s` ∈ [0, 1/fs).
pub fn placement(record_start_s: f64, fs_hz: f64) -> (i64, f64) {
    let start = (record_start_s * fs_hz).ceil() as i64;
    let advance_s = start as f64 / fs_hz - record_start_s;
    (start, advance_s.max(0.0))
}

/// Adds the part of `record` (whose sample 0 is recording sample `record_start`) that overlaps
/// `out` (recording samples `n0 ..`).
pub fn add_overlap(out: &mut [f64], n0: i64, record: &[f64], record_start: i64) {
    let lo = n0.max(record_start);
    let hi = (n0 + out.len() as i64).min(record_start + record.len() as i64);
    for n in lo..hi {
        out[(n - n0) as usize] += record[(n - record_start) as usize];
    }
}

/// Rounds to the ADC step `quantum` (None: plain f32), m/s².
pub fn quantise(v: f64, quantum: Option<f64>) -> f32 {
    match quantum {
        Some(q) if q > 0.0 => ((v / q).round() * q) as f32,
        _ => v as f32,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn placement_and_overlap() {
        let (s, a) = placement(1.2345, 100.0);
        assert_eq!(s, 124);
        assert!((a - 0.0055).abs() < 1e-12);
        assert_eq!(placement(2.0, 100.0), (200, 0.0));
        let mut out = vec![0.0; 5];
        add_overlap(&mut out, 10, &[1.0, 2.0, 3.0], 13);
        assert_eq!(out, vec![0.0, 0.0, 0.0, 1.0, 2.0]);
        add_overlap(&mut out, 10, &[1.0, 2.0, 3.0], 8);
        assert_eq!(out, vec![3.0, 0.0, 0.0, 1.0, 2.0]);
        let q = 2f64.powi(-23);
        let v = quantise(0.123_456_7, Some(q));
        assert_eq!(f64::from(v) / q, (f64::from(v) / q).round());
    }
}
