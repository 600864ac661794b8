use super::*;

#[test]
fn node_id_range() {
    assert_eq!(NodeId::new(0), None);
    assert_eq!(NodeId::new(1).map(NodeId::get), Some(1));
    assert_eq!(NodeId::new(62).map(NodeId::get), Some(62));
    assert_eq!(NodeId::new(63), None);
    assert_eq!(NodeId::new(255), None);
}

#[test]
fn ids_split_back() {
    for node in 0..64u8 {
        for command in Command::ALL {
            let id = can_id(node, command);
            assert_eq!(split_id(id), (node, command.raw()));
        }
    }
}

#[test]
fn command_numbers_round_trip() {
    for raw in 0..=255u8 {
        if let Some(c) = Command::from_raw(raw) {
            assert_eq!(c.raw(), raw);
        } else {
            assert!(raw >= 7);
        }
    }
}

#[test]
fn concrete_ids_of_node_1() {
    let n1 = 1;
    assert_eq!(can_id(0, Command::EmergencyStop).as_raw(), 0x000);
    assert_eq!(can_id(n1, Command::Setpoint).as_raw(), 0x021);
    assert_eq!(can_id(n1, Command::State).as_raw(), 0x022);
    assert_eq!(can_id(n1, Command::ClearFault).as_raw(), 0x023);
    assert_eq!(can_id(n1, Command::Heartbeat).as_raw(), 0x024);
    assert_eq!(can_id(n1, Command::InfoRequest).as_raw(), 0x025);
    assert_eq!(can_id(n1, Command::Info).as_raw(), 0x026);
    assert_eq!(can_id(0, Command::ClearFault).as_raw(), 0x003);
    assert_eq!(can_id(0, Command::InfoRequest).as_raw(), 0x005);
    assert_eq!(can_id(62, Command::Info).as_raw(), 0x7c6);
}

#[test]
fn target_includes() {
    let (Some(a), Some(b)) = (NodeId::new(3), NodeId::new(4)) else {
        unreachable!()
    };
    assert!(Target::All.includes(a));
    assert!(Target::Node(a).includes(a));
    assert!(!Target::Node(a).includes(b));
    assert_eq!(Target::All.raw(), 0);
    assert_eq!(Target::from(b).raw(), 4);
}
