//! Numbers for people: a fixed number of significant digits, no negative zero, no round-off
//! noise (issue 15: 4–6 significant digits in tables, never more than 7).

/// Significant digits of the numbers in table output.
pub const DIGITS: usize = 5;

/// Magnitudes below this print as 0: round-off noise such as `y1_min = -4.56e-13` (a lift that
/// is zero up to the integrator's tolerance), and −0.0.
pub const NOISE: f64 = 1e-12;

/// `x` with [`DIGITS`] significant digits: see [`significant`].
pub fn num(x: f64) -> String {
    significant(x, DIGITS)
}

/// `x` with `digits` significant digits (1 ≤ digits ≤ 7): fixed notation for
/// 10⁻³ ≤ |x| < 10⁶ (`4.5244`, `0.0012346`; the integer part whole, so at most 6 digits before
/// the point: `123457`), scientific otherwise (`3.2959e-4`, `1.2346e6`);
/// trailing zeros dropped (`6`, not `6.0000`); |x| < [`NOISE`] and −0.0 print as `0`;
/// non-finite values as `nan`, `inf`, `-inf`.
pub fn significant(x: f64, digits: usize) -> String {
    let digits = digits.clamp(1, 7);
    if x.is_nan() {
        return "nan".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf".into() } else { "-inf".into() };
    }
    if x.abs() < NOISE {
        return "0".into();
    }
    let exponent = x.abs().log10().floor() as i32;
    if (-3..6).contains(&exponent) {
        let decimals = (digits as i32 - 1 - exponent).max(0) as usize;
        trim_zeros(&format!("{x:.decimals$}"))
    } else {
        let text = format!("{:.*e}", digits - 1, x);
        match text.split_once('e') {
            Some((mantissa, power)) => format!("{}e{power}", trim_zeros(mantissa)),
            None => text,
        }
    }
}

/// An optional number: `—` when absent.
pub fn num_or_dash(x: Option<f64>) -> String {
    x.map_or_else(|| "—".into(), num)
}

/// Drops the trailing zeros of a decimal fraction and a bare point (`6.000` → `6`).
fn trim_zeros(text: &str) -> String {
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn significant_digits_and_notation() {
        assert_eq!(num(4.524446629445667), "4.5244");
        assert_eq!(num(0.0003295858888177545), "3.2959e-4");
        assert_eq!(num(12.0), "12");
        assert_eq!(num(0.39), "0.39");
        assert_eq!(num(123456.7), "123457");
        assert_eq!(num(1234567.8), "1.2346e6");
        assert_eq!(num(99999.96), "100000");
        assert_eq!(num(-0.979217831870741), "-0.97922");
        assert_eq!(num(0.0012345678), "0.0012346");
        assert_eq!(significant(2.0 / 3.0, 7), "0.6666667");
    }

    #[test]
    fn zero_noise_and_non_finite() {
        assert_eq!(num(-0.0), "0");
        assert_eq!(num(-4.56e-13), "0");
        assert_eq!(num(2e-12), "2e-12");
        assert_eq!(num(f64::NAN), "nan");
        assert_eq!(num(f64::NEG_INFINITY), "-inf");
        assert_eq!(num_or_dash(None), "—");
    }
}
