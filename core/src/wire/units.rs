//! Conversions between the drivers' `f32` SI values and the wire's scaled
//! integers.
//!
//! Positions travel as `i32` micro-units (micro-radians for a revolute
//! joint, micro-metres for a prismatic one): ±2147 rad or ±2147 m at 1 µ
//! resolution. Speed limits travel as `u16` milli-units per second: 0 to
//! 65.535 rad/s (or m/s) at 1 m-unit/s resolution.
//!
//! Every function rounds in `f64`, so that no precision of the `f32` input
//! is lost before rounding: to the nearest integer, halves away from zero,
//! except the joint-limit conversions, which round inwards so that a target
//! clamped to a converted limit lies within the `f32` limit.
//! None of them panics: a NaN or an infinity is [`Error::NotFinite`]; a
//! finite value that does not fit is [`Error::OutOfRange`] for the strict
//! position conversion and is clamped by the saturating ones.

use super::Error;

/// Wire position units per SI unit (µrad per rad, µm per m).
pub const POSITION_SCALE: f64 = 1.0e6;
/// Wire speed units per SI unit (mrad/s per rad/s, mm/s per m/s).
pub const SPEED_SCALE: f64 = 1.0e3;

/// Largest speed limit the wire can carry, in rad/s or m/s.
pub const MAX_SPEED: f32 = u16::MAX as f32 / SPEED_SCALE as f32;

fn round_half_away(x: f64) -> f64 {
    if x >= 0.0 { x + 0.5 } else { x - 0.5 }
}

/// A position in radians (or metres) as micro-units.
///
/// Errors: [`Error::NotFinite`] for NaN and ±∞; [`Error::OutOfRange`] when
/// the rounded value does not fit an `i32` (|value| ≳ 2147.48). Use this for
/// targets, where a clamped value would be a silent lie.
pub fn position_to_micro(value: f32) -> Result<i32, Error> {
    if !value.is_finite() {
        return Err(Error::NotFinite);
    }
    let scaled = f64::from(value) * POSITION_SCALE;
    let lo = f64::from(i32::MIN) - 0.5;
    let hi = f64::from(i32::MAX) + 0.5;
    if !(scaled > lo && scaled < hi) {
        return Err(Error::OutOfRange);
    }
    // In range, so the truncating cast is exact; `try_from` is belt and braces.
    i32::try_from(round_half_away(scaled) as i64).map_err(|_| Error::OutOfRange)
}

/// A position in radians (or metres) as micro-units, clamped to the `i32`
/// range. Errors only with [`Error::NotFinite`], for NaN and ±∞.
pub fn position_to_micro_saturating(value: f32) -> Result<i32, Error> {
    if !value.is_finite() {
        return Err(Error::NotFinite);
    }
    // `as` saturates at the i32 bounds.
    Ok(round_half_away(f64::from(value) * POSITION_SCALE) as i32)
}

/// A lower joint limit as micro-units, rounded up (inwards).
///
/// Errors: [`Error::NotFinite`] for NaN and ±∞; [`Error::OutOfRange`] when
/// the rounded value does not fit an `i32`.
pub fn lower_limit_to_micro(value: f32) -> Result<i32, Error> {
    limit_to_micro(value, libm::ceil)
}

/// An upper joint limit as micro-units, rounded down (inwards). Errors as
/// [`lower_limit_to_micro`].
pub fn upper_limit_to_micro(value: f32) -> Result<i32, Error> {
    limit_to_micro(value, libm::floor)
}

fn limit_to_micro(value: f32, round: fn(f64) -> f64) -> Result<i32, Error> {
    if !value.is_finite() {
        return Err(Error::NotFinite);
    }
    let rounded = round(f64::from(value) * POSITION_SCALE);
    if !(rounded >= f64::from(i32::MIN) && rounded <= f64::from(i32::MAX)) {
        return Err(Error::OutOfRange);
    }
    // In range and integral, so the cast is exact.
    Ok(rounded as i32)
}

/// Micro-units back to radians (or metres): the nearest `f32`. Never fails.
pub fn position_from_micro(micro: i32) -> f32 {
    (f64::from(micro) / POSITION_SCALE) as f32
}

/// A speed limit in rad/s (or m/s) as milli-units per second, clamped to
/// [`MAX_SPEED`] (a smaller limit is the safe side).
///
/// Errors: [`Error::NotFinite`] for NaN and ±∞, [`Error::OutOfRange`] for a
/// negative value (a limit is a magnitude; `-0.0` is zero). Positive values
/// under 0.5 mrad/s round to 0, which tells the module not to move.
pub fn speed_to_milli(value: f32) -> Result<u16, Error> {
    if !value.is_finite() {
        return Err(Error::NotFinite);
    }
    if value < 0.0 {
        return Err(Error::OutOfRange);
    }
    // `as` saturates at u16::MAX.
    Ok(round_half_away(f64::from(value) * SPEED_SCALE) as u16)
}

/// Milli-units per second back to rad/s (or m/s). Never fails.
pub fn speed_from_milli(milli: u16) -> f32 {
    (f64::from(milli) / SPEED_SCALE) as f32
}

#[cfg(test)]
mod tests;
