//! Shapiro-Wilk, as scipy computes it (Royston's AS R94, `swilk`).

use super::distributions::{normal_quantile, normal_sf};

/// The result of a Shapiro-Wilk test.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ShapiroResult {
    #[serde(deserialize_with = "super::json::nan_if_null")]
    pub w: f64,
    #[serde(deserialize_with = "super::json::nan_if_null")]
    pub p: f64,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum StatsError {
    #[error("{what}: {n} values, at least {min} are needed")]
    TooFew { what: String, n: usize, min: usize },
    #[error("{0}")]
    Invalid(String),
}

/// R's `poly`: cc[0] + x (cc[1] + x (cc[2] + ...)).
fn poly(cc: &[f64], x: f64) -> f64 {
    let nord = cc.len();
    let mut ret = cc[0];
    if nord > 1 {
        let mut p = x * cc[nord - 1];
        for j in (1..nord - 1).rev() {
            p = (p + cc[j]) * x;
        }
        ret += p;
    }
    ret
}

/// `scipy.stats.shapiro(x)`: W and its p-value. Like scipy, the sample is shifted by `x[n/2]`
/// (of the input order) before sorting; a constant sample gives W = 1, p = 1.
pub fn shapiro(x: &[f64]) -> Result<ShapiroResult, StatsError> {
    let n = x.len();
    if n < 3 {
        return Err(StatsError::TooFew { what: "Shapiro-Wilk".into(), n, min: 3 });
    }
    let shift = x[n / 2];
    let mut y: Vec<f64> = x.iter().map(|v| v - shift).collect();
    y.sort_by(f64::total_cmp);
    let an = n as f64;
    let nn2 = n / 2;

    // Coefficients a[1..=nn2] (1-based, as swilk).
    let mut a = vec![0.0; nn2 + 1];
    if n == 3 {
        a[1] = 0.5f64.sqrt();
    } else {
        const C1: [f64; 6] = [0.0, 0.221157, -0.147981, -2.07119, 4.434685, -2.706056];
        const C2: [f64; 6] = [0.0, 0.042981, -0.293762, -1.752461, 5.682633, -3.582633];
        let an25 = an + 0.25;
        let mut summ2 = 0.0;
        for (i, ai) in a.iter_mut().enumerate().skip(1) {
            *ai = normal_quantile((i as f64 - 0.375) / an25);
            summ2 += *ai * *ai;
        }
        summ2 *= 2.0;
        let ssumm2 = summ2.sqrt();
        let rsn = 1.0 / an.sqrt();
        let a1 = poly(&C1, rsn) - a[1] / ssumm2;
        let (i1, fac) = if n > 5 {
            let a2 = -a[2] / ssumm2 + poly(&C2, rsn);
            let fac = ((summ2 - 2.0 * (a[1] * a[1]) - 2.0 * (a[2] * a[2]))
                / (1.0 - 2.0 * (a1 * a1) - 2.0 * (a2 * a2)))
                .sqrt();
            a[2] = a2;
            (3, fac)
        } else {
            (2, ((summ2 - 2.0 * (a[1] * a[1])) / (1.0 - 2.0 * (a1 * a1))).sqrt())
        };
        a[1] = a1;
        for ai in a.iter_mut().skip(i1) {
            *ai /= -fac;
        }
    }

    let range = y[n - 1] - y[0];
    if range < 1e-19 {
        // scipy warns "Input data has range zero" and returns W = 1, p = 1.
        return Ok(ShapiroResult { w: 1.0, p: 1.0 });
    }
    // W as the squared correlation of data and coefficients; 1 - W computed directly (w1).
    let sign = |d: i64| -> f64 {
        if d > 0 {
            1.0
        } else if d < 0 {
            -1.0
        } else {
            0.0
        }
    };
    let coefficient = |i: usize| -> f64 {
        let j = n - 1 - i;
        if i != j { sign(i as i64 - j as i64) * a[1 + i.min(j)] } else { 0.0 }
    };
    let mut sa = 0.0;
    let mut sx = 0.0;
    for (i, yi) in y.iter().enumerate() {
        sa += coefficient(i);
        sx += yi / range;
    }
    sa /= an;
    sx /= an;
    let (mut ssa, mut ssx, mut sax) = (0.0, 0.0, 0.0);
    for (i, yi) in y.iter().enumerate() {
        let asa = coefficient(i) - sa;
        let xsx = yi / range - sx;
        ssa += asa * asa;
        ssx += xsx * xsx;
        sax += asa * xsx;
    }
    let ssassx = (ssa * ssx).sqrt();
    let w1 = (ssassx - sax) * (ssassx + sax) / (ssa * ssx);
    let w = 1.0 - w1;

    if n == 3 {
        // Exact; scipy's truncated constants (6/pi and pi/3 to 15 digits) give 7.8e-16 rather
        // than 0 at W = 3/4, so they are kept as scipy has them.
        const PI6: f64 = 1.90985931710274;
        #[allow(clippy::approx_constant)]
        const STQR: f64 = 1.04719755119660;
        let p = (PI6 * (w.sqrt().asin() - STQR)).max(0.0);
        return Ok(ShapiroResult { w, p });
    }
    let y1 = w1.ln();
    let xx = an.ln();
    let (y1, m, s) = if n <= 11 {
        let gamma = poly(&[-2.273, 0.459], an);
        if y1 >= gamma {
            return Ok(ShapiroResult { w, p: 1e-99 });
        }
        let y1 = -(gamma - y1).ln();
        let m = poly(&[0.544, -0.39978, 0.025054, -6.714e-4], an);
        let s = poly(&[1.3822, -0.77857, 0.062767, -0.0020322], an).exp();
        (y1, m, s)
    } else {
        let m = poly(&[-1.5861, -0.31082, -0.083751, 0.0038915], xx);
        let s = poly(&[-0.4803, -0.082676, 0.0030302], xx).exp();
        (y1, m, s)
    };
    Ok(ShapiroResult { w, p: normal_sf((y1 - m) / s) })
}
