//! How much smaller than the frame the gather and the indirect shadow run.
//!
//! The talk runs both "at 1/4 size" and keeps them apart "so you can use different buffer sizes
//! based on performance needs" (Yang & McKee, SIGGRAPH 2010). Indirect light varies slowly over
//! a surface, so the receivers it needs grow with the scene's detail, not with the frame's
//! pixels: [`Divisor::Auto`] keeps a quarter of the pixels (divisor 2) up to a 640 × 400 frame
//! and above it keeps the low-resolution pass at least [`AUTO_TARGET`] pixels, so its cost stops
//! growing with the frame (the upsample, at full resolution, still does).

use std::fmt;

/// The low-resolution size [`Divisor::Auto`] keeps at least, width × height.
pub const AUTO_TARGET: (u32, u32) = (320, 200);
/// The smallest divisor [`Divisor::Auto`] picks: the talk's quarter of the pixels.
pub const AUTO_MIN: u32 = 2;
/// The largest divisor accepted.
pub const MAX_DIVISOR: u32 = 16;

/// A low-resolution pass's divisor per axis.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Divisor {
    /// [`AUTO_MIN`], or for a larger frame the largest divisor that keeps the pass at least
    /// [`AUTO_TARGET`] (1280 × 800: 4; 1920 × 1080: 5), at most [`MAX_DIVISOR`].
    #[default]
    Auto,
    /// This divisor at every frame size, 1 to [`MAX_DIVISOR`].
    Fixed(u32),
}

impl Divisor {
    /// The divisor at a `width × height` frame.
    pub fn at(self, (width, height): (u32, u32)) -> u32 {
        match self {
            Divisor::Fixed(d) => d,
            Divisor::Auto => (width / AUTO_TARGET.0)
                .min(height / AUTO_TARGET.1)
                .clamp(AUTO_MIN, MAX_DIVISOR),
        }
    }

    /// Parses a CLI or TOML value: `auto` or a divisor 1 to [`MAX_DIVISOR`].
    pub fn from_name(name: &str) -> Result<Self, String> {
        if name == "auto" {
            return Ok(Divisor::Auto);
        }
        let d: u32 = name
            .parse()
            .map_err(|_| format!("`{name}`: expected auto or a divisor 1 to {MAX_DIVISOR}"))?;
        let divisor = Divisor::Fixed(d);
        divisor.check("divisor")?;
        Ok(divisor)
    }

    /// Checks a fixed divisor's range; `name` names the setting in the message.
    pub fn check(self, name: &str) -> Result<(), String> {
        match self {
            Divisor::Fixed(d) if d == 0 || d > MAX_DIVISOR => Err(format!(
                "GI setting {name} = {d} is out of range 1..={MAX_DIVISOR} (or auto)"
            )),
            _ => Ok(()),
        }
    }
}

impl fmt::Display for Divisor {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Divisor::Auto => f.write_str("auto"),
            Divisor::Fixed(d) => write!(f, "{d}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn auto_keeps_a_quarter_of_small_frames_and_bounds_the_pass_of_large_ones() {
        for (frame, expected) in [
            ((64, 64), 2),
            ((640, 400), 2),
            ((959, 600), 2),
            ((960, 600), 3),
            ((1280, 800), 4),
            ((1280, 720), 3),
            ((1920, 1080), 5),
            ((3840, 2160), 10),
            ((100_000, 100_000), MAX_DIVISOR),
        ] {
            assert_eq!(Divisor::Auto.at(frame), expected, "{frame:?}");
        }
        assert_eq!(Divisor::Fixed(3).at((1280, 800)), 3);
    }

    #[test]
    fn divisors_parse_and_refuse_out_of_range_values_by_name() {
        assert_eq!(Divisor::from_name("auto"), Ok(Divisor::Auto));
        assert_eq!(Divisor::from_name("16"), Ok(Divisor::Fixed(16)));
        for bad in ["0", "17", "-1", "two", ""] {
            let e = Divisor::from_name(bad).unwrap_err();
            assert!(e.contains("auto"), "{bad}: {e}");
        }
        assert_eq!(Divisor::Fixed(4).to_string(), "4");
        assert_eq!(Divisor::Auto.to_string(), "auto");
    }
}
