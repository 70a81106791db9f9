//! Empirical exponents: least-squares fit of log y = a + b log n.

/// The slope `b` of the least-squares line through `(ln n, ln y)`, or `None` with
/// fewer than two usable points (positive `n` and `y`) or a single distinct `n`.
pub fn exponent(points: &[(f64, f64)]) -> Option<f64> {
    let pts: Vec<(f64, f64)> = points
        .iter()
        .filter(|(n, y)| *n > 0.0 && *y > 0.0 && n.is_finite() && y.is_finite())
        .map(|(n, y)| (n.ln(), y.ln()))
        .collect();
    if pts.len() < 2 {
        return None;
    }
    let m = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / m;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / m;
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    if sxx <= 0.0 {
        return None;
    }
    Some(sxy / sxx)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_power_laws() {
        let p: Vec<(f64, f64)> = [100.0, 200.0, 400.0, 1000.0]
            .iter()
            .map(|&n: &f64| (n, 3.0 * n.powf(4.0 / 3.0)))
            .collect();
        assert!((exponent(&p).unwrap() - 4.0 / 3.0).abs() < 1e-12);
        let q: Vec<(f64, f64)> = [10.0, 20.0].iter().map(|&n: &f64| (n, n * n)).collect();
        assert!((exponent(&q).unwrap() - 2.0).abs() < 1e-12);
    }

    #[test]
    fn degenerate_inputs() {
        assert_eq!(exponent(&[]), None);
        assert_eq!(exponent(&[(10.0, 1.0)]), None);
        assert_eq!(exponent(&[(10.0, 1.0), (10.0, 2.0)]), None);
        assert_eq!(exponent(&[(10.0, 0.0), (20.0, 0.0)]), None);
    }
}
