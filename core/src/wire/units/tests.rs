use super::*;

#[test]
fn position_rounds_to_nearest() {
    assert_eq!(position_to_micro(0.0), Ok(0));
    assert_eq!(position_to_micro(-0.0), Ok(0));
    assert_eq!(position_to_micro(1.0), Ok(1_000_000));
    assert_eq!(position_to_micro(-1.0), Ok(-1_000_000));
    assert_eq!(position_to_micro(core::f32::consts::PI), Ok(3_141_593));
    assert_eq!(position_to_micro(-core::f32::consts::PI), Ok(-3_141_593));
    assert_eq!(position_to_micro(0.1), Ok(100_000));
    assert_eq!(position_to_micro(1.0e-6), Ok(1));
    assert_eq!(position_to_micro(0.4e-6), Ok(0));
    assert_eq!(position_to_micro(-0.6e-6), Ok(-1));
}

#[test]
fn position_rejects_non_finite_and_out_of_range() {
    assert_eq!(position_to_micro(f32::NAN), Err(Error::NotFinite));
    assert_eq!(position_to_micro(f32::INFINITY), Err(Error::NotFinite));
    assert_eq!(position_to_micro(f32::NEG_INFINITY), Err(Error::NotFinite));
    assert_eq!(position_to_micro(2148.0), Err(Error::OutOfRange));
    assert_eq!(position_to_micro(-2148.0), Err(Error::OutOfRange));
    assert_eq!(position_to_micro(f32::MAX), Err(Error::OutOfRange));
    assert_eq!(position_to_micro(f32::MIN), Err(Error::OutOfRange));
    assert_eq!(position_to_micro(2147.0), Ok(2_147_000_000));
    assert_eq!(position_to_micro(-2147.0), Ok(-2_147_000_000));
}

#[test]
fn position_saturates() {
    assert_eq!(
        position_to_micro_saturating(f32::NAN),
        Err(Error::NotFinite)
    );
    assert_eq!(
        position_to_micro_saturating(f32::INFINITY),
        Err(Error::NotFinite)
    );
    assert_eq!(position_to_micro_saturating(f32::MAX), Ok(i32::MAX));
    assert_eq!(position_to_micro_saturating(f32::MIN), Ok(i32::MIN));
    assert_eq!(position_to_micro_saturating(2148.0), Ok(i32::MAX));
    assert_eq!(position_to_micro_saturating(-2148.0), Ok(i32::MIN));
    assert_eq!(position_to_micro_saturating(0.25), Ok(250_000));
}

#[test]
fn position_back_and_forth() {
    for micro in [0, 1, -1, 1_570_796, -3_141_593, i32::MAX, i32::MIN] {
        let si = position_from_micro(micro);
        assert!(si.is_finite());
        if micro.unsigned_abs() < 1 << 24 {
            // f32 holds these to better than half a micro-unit.
            assert_eq!(position_to_micro(si), Ok(micro));
        }
    }
    assert_eq!(position_from_micro(1_000_000), 1.0);
}

#[test]
fn speed_conversion() {
    assert_eq!(speed_to_milli(0.0), Ok(0));
    assert_eq!(speed_to_milli(-0.0), Ok(0));
    assert_eq!(speed_to_milli(0.0004), Ok(0));
    assert_eq!(speed_to_milli(0.5), Ok(500));
    assert_eq!(speed_to_milli(MAX_SPEED), Ok(u16::MAX));
    assert_eq!(speed_to_milli(1.0e9), Ok(u16::MAX));
    assert_eq!(speed_to_milli(f32::MAX), Ok(u16::MAX));
    assert_eq!(speed_to_milli(-0.001), Err(Error::OutOfRange));
    assert_eq!(speed_to_milli(f32::NAN), Err(Error::NotFinite));
    assert_eq!(speed_to_milli(f32::INFINITY), Err(Error::NotFinite));
    assert_eq!(speed_from_milli(500), 0.5);
    assert_eq!(speed_to_milli(speed_from_milli(u16::MAX)), Ok(u16::MAX));
}
