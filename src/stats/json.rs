//! Reading back what the tests wrote: JSON has no NaN, so serde_json writes a NaN statistic (a
//! test of constant data, as scipy gives) as `null`; these read a `null` number back as NaN.

use serde::{Deserialize, Deserializer};

pub fn nan_if_null<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

pub fn nan_if_null_matrix<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Vec<f64>>, D::Error> {
    let rows = Vec::<Vec<Option<f64>>>::deserialize(d)?;
    Ok(rows.into_iter().map(|r| r.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect()).collect())
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_nan_written_reads_back_as_nan() {
        let r = crate::stats::ShapiroResult { w: f64::NAN, p: 0.5 };
        let back: crate::stats::ShapiroResult =
            serde_json::from_str(&serde_json::to_string(&r).unwrap()).unwrap();
        assert!(back.w.is_nan() && back.p == 0.5);
    }
}
