//! One-dimensional minimisation: golden-section search, for the closest point of a curve to a
//! point once a bracket around it is known (sewing, the gaps between open edges).

/// The minimum of `f` on [a, b] by golden-section search (f taken unimodal there), stopped when
/// the bracket is below 1e-15 of the parameter or after 80 steps. Returns (t, f(t)).
pub fn golden_section(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> (f64, f64) {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..80 {
        if (b - a).abs() <= 1e-15 * (1.0 + a.abs()) {
            break;
        }
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = f(d);
        }
    }
    let t = 0.5 * (a + b);
    (t, f(t))
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_minimum_of_a_parabola_is_found_to_round_off() {
        let (t, v) = super::golden_section(|t| (t - 0.3).powi(2) + 2.0, -1.0, 4.0);
        assert!((t - 0.3).abs() < 1e-7 && (v - 2.0).abs() < 1e-14, "{t} {v}");
    }
}
