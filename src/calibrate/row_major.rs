//! How a square matrix is written in the calibration documents: one flat row-major array of
//! n² numbers (the form the documents have always had), read back into a `DMatrix` with its
//! size checked. Used as `#[serde(with = "row_major")]`.

use nalgebra::DMatrix;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// Writes `m` row by row.
pub fn serialize<S: Serializer>(m: &DMatrix<f64>, s: S) -> Result<S::Ok, S::Error> {
    let flat: Vec<f64> = m.row_iter().flat_map(|r| r.iter().copied().collect::<Vec<_>>()).collect();
    flat.serialize(s)
}

/// Reads n² numbers row by row; any other count is an error naming it.
pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<DMatrix<f64>, D::Error> {
    let flat = Vec::<f64>::deserialize(d)?;
    let n = flat.len().isqrt();
    if n * n != flat.len() {
        return Err(serde::de::Error::custom(format!(
            "a square matrix needs n² numbers, found {}",
            flat.len()
        )));
    }
    Ok(DMatrix::from_row_slice(n, n, &flat))
}

#[cfg(test)]
mod tests {
    #[derive(serde::Serialize, serde::Deserialize, PartialEq, Debug)]
    struct Doc {
        #[serde(with = "super")]
        m: nalgebra::DMatrix<f64>,
    }

    #[test]
    fn round_trip_is_row_major_and_size_checked() {
        let d = Doc { m: nalgebra::DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 3.0, 4.0]) };
        let text = serde_json::to_string(&d).unwrap();
        assert_eq!(text, r#"{"m":[1.0,2.0,3.0,4.0]}"#);
        assert_eq!(serde_json::from_str::<Doc>(&text).unwrap(), d);
        let e = serde_json::from_str::<Doc>(r#"{"m":[1.0,2.0,3.0]}"#).unwrap_err().to_string();
        assert!(e.contains("found 3"), "{e}");
    }
}
