use super::*;

#[test]
fn enums_round_trip_and_reject_unknown() {
    for raw in 0..=255u8 {
        match ModuleKind::from_raw(raw) {
            Some(k) => assert_eq!(k.raw(), raw),
            None => assert!(raw > 1),
        }
        match NodeState::from_raw(raw) {
            Some(s) => assert_eq!(s.raw(), raw),
            None => assert!(raw > 5),
        }
        assert_eq!(Faults::from_bits(raw).bits(), raw);
    }
}

#[test]
fn fault_set_operations() {
    let f = Faults::WATCHDOG | Faults::ENCODER;
    assert!(f.contains(Faults::WATCHDOG));
    assert!(!f.contains(Faults::EMERGENCY_STOP));
    assert!(!f.is_empty());
    assert_eq!(f.difference(Faults::WATCHDOG), Faults::ENCODER);
    assert!(Faults::NONE.is_empty());
    let all = [
        Faults::WATCHDOG,
        Faults::EMERGENCY_STOP,
        Faults::POSITION_LIMIT,
        Faults::FOLLOWING_ERROR,
        Faults::ENCODER,
        Faults::OVER_TEMPERATURE,
        Faults::SUPPLY,
        Faults::INTERNAL,
    ]
    .into_iter()
    .fold(Faults::NONE, Faults::union);
    assert_eq!(all.bits(), 0xff);
}
