//! Numbers as the tables print them.

/// A time for a table: three significant digits or so.
pub fn ms(x: f64) -> String {
    if !x.is_finite() {
        "–".into()
    } else if x < 10.0 {
        format!("{x:.2}")
    } else if x < 100.0 {
        format!("{x:.1}")
    } else {
        format!("{x:.0}")
    }
}

/// Fragments per second for a table: `12.3 M`.
pub fn rate(x: f64) -> String {
    if x >= 1e9 {
        format!("{:.2} G", x / 1e9)
    } else if x >= 1e6 {
        format!("{:.1} M", x / 1e6)
    } else {
        format!("{:.0} k", x / 1e3)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_keep_about_three_digits() {
        assert_eq!(ms(1.23456), "1.23");
        assert_eq!(ms(12.345), "12.3");
        assert_eq!(ms(123.45), "123");
        assert_eq!(ms(f64::NAN), "–");
    }
}
