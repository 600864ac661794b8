//! Tests of the whole layer through `embedded_can::Frame`: golden layouts,
//! round trips, rejections and a seeded random-frame property test.

extern crate std;

use std::format;
use std::string::ToString;

use embedded_can::{ExtendedId, Frame, Id, StandardId};
use rand_core::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

use super::*;

/// A classic CAN frame: standard or extended id, data or remote, 0..=8 bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct TestFrame {
    id: Id,
    remote: bool,
    dlc: usize,
    data: [u8; 8],
}

impl Frame for TestFrame {
    fn new(id: impl Into<Id>, data: &[u8]) -> Option<Self> {
        let mut buf = [0u8; 8];
        buf.get_mut(..data.len())?.copy_from_slice(data);
        Some(TestFrame {
            id: id.into(),
            remote: false,
            dlc: data.len(),
            data: buf,
        })
    }

    fn new_remote(id: impl Into<Id>, dlc: usize) -> Option<Self> {
        (dlc <= 8).then(|| TestFrame {
            id: id.into(),
            remote: true,
            dlc,
            data: [0; 8],
        })
    }

    fn is_extended(&self) -> bool {
        matches!(self.id, Id::Extended(_))
    }

    fn is_remote_frame(&self) -> bool {
        self.remote
    }

    fn id(&self) -> Id {
        self.id
    }

    fn dlc(&self) -> usize {
        self.dlc
    }

    fn data(&self) -> &[u8] {
        if self.remote {
            &[]
        } else {
            self.data.get(..self.dlc).unwrap_or(&[])
        }
    }
}

/// A frame type whose constructors refuse everything.
#[derive(Debug)]
struct Refuser;

impl Frame for Refuser {
    fn new(_: impl Into<Id>, _: &[u8]) -> Option<Self> {
        None
    }
    fn new_remote(_: impl Into<Id>, _: usize) -> Option<Self> {
        None
    }
    fn is_extended(&self) -> bool {
        false
    }
    fn is_remote_frame(&self) -> bool {
        false
    }
    fn id(&self) -> Id {
        Id::Standard(StandardId::ZERO)
    }
    fn dlc(&self) -> usize {
        0
    }
    fn data(&self) -> &[u8] {
        &[]
    }
}

fn node(raw: u8) -> NodeId {
    NodeId::new(raw).unwrap()
}

fn std_frame(raw_id: u16, data: &[u8]) -> TestFrame {
    TestFrame::new(StandardId::new(raw_id).unwrap(), data).unwrap()
}

fn encode(m: &Message) -> TestFrame {
    m.encode::<TestFrame>().unwrap()
}

fn assert_round_trip(m: Message) {
    let frame = encode(&m);
    assert!(frame.is_standard() && frame.is_data_frame(), "{m:?}");
    assert_eq!(frame.id(), Id::Standard(m.id()), "{m:?}");
    assert_eq!(frame.dlc(), m.command().payload_len(), "{m:?}");
    assert_eq!(Message::decode(&frame), Ok(m));
}

const POSITIONS: [i32; 6] = [0, 1, -1, 3_141_593, i32::MAX, i32::MIN];
const STATES: [NodeState; 6] = [
    NodeState::Booting,
    NodeState::Idle,
    NodeState::Tracking,
    NodeState::Holding,
    NodeState::Fault,
    NodeState::Stopped,
];
const KINDS: [ModuleKind; 2] = [ModuleKind::Revolute, ModuleKind::Prismatic];
const FAULTS: [Faults; 4] = [
    Faults::NONE,
    Faults::WATCHDOG,
    Faults::from_bits(Faults::EMERGENCY_STOP.bits() | Faults::POSITION_LIMIT.bits()),
    Faults::from_bits(0xff),
];

fn nodes() -> [NodeId; 3] {
    [NodeId::MIN, node(31), NodeId::MAX]
}

fn targets() -> [Target; 3] {
    [
        Target::All,
        Target::Node(NodeId::MIN),
        Target::Node(NodeId::MAX),
    ]
}

#[test]
fn wire_round_trip_emergency_stop() {
    assert_round_trip(Message::EmergencyStop);
    assert_eq!(
        encode(&Message::EmergencyStop).id(),
        Id::Standard(StandardId::ZERO)
    );
}

#[test]
fn wire_round_trip_heartbeat() {
    for node in nodes() {
        for position in POSITIONS {
            for state in STATES {
                for kind in KINDS {
                    for faults in FAULTS {
                        for collision in [false, true] {
                            assert_round_trip(Message::Heartbeat(Heartbeat {
                                node,
                                position,
                                state,
                                kind,
                                faults,
                                collision,
                            }));
                        }
                    }
                }
            }
        }
    }
}

#[test]
fn wire_round_trip_setpoint() {
    for node in nodes() {
        for position in POSITIONS {
            for speed_limit in [0, 1, 500, u16::MAX] {
                for sequence in [0, 1, 0x8000, u16::MAX] {
                    assert_round_trip(Message::Setpoint(Setpoint {
                        node,
                        position,
                        speed_limit,
                        sequence,
                    }));
                }
            }
        }
    }
}

#[test]
fn wire_round_trip_state() {
    for node in nodes() {
        for position in POSITIONS {
            for sequence in [0, 1, u16::MAX] {
                for faults in FAULTS {
                    for collision in [false, true] {
                        assert_round_trip(Message::State(State {
                            node,
                            position,
                            sequence,
                            faults,
                            collision,
                        }));
                    }
                }
            }
        }
    }
}

#[test]
fn wire_round_trip_clear_fault_and_info_request() {
    for target in targets() {
        assert_round_trip(Message::ClearFault { target });
        assert_round_trip(Message::InfoRequest { target });
    }
}

#[test]
fn wire_round_trip_info() {
    for node in nodes() {
        for serial in [0, 1, 0xdead_beef, u32::MAX] {
            for kind in KINDS {
                for protocol in [0, PROTOCOL_VERSION, u8::MAX] {
                    for firmware in [
                        FirmwareVersion { major: 0, minor: 0 },
                        FirmwareVersion { major: 1, minor: 2 },
                        FirmwareVersion {
                            major: 255,
                            minor: 255,
                        },
                    ] {
                        assert_round_trip(Message::Info(Info {
                            node,
                            serial,
                            kind,
                            protocol,
                            firmware,
                        }));
                    }
                }
            }
        }
    }
}

/// The byte layouts of docs/protocol.md, by example, for node 1.
#[test]
fn wire_golden_layouts() {
    let n1 = NodeId::MIN;
    let cases: [(Message, u16, &[u8]); 9] = [
        (Message::EmergencyStop, 0x000, &[]),
        (
            Message::Setpoint(Setpoint {
                node: n1,
                position: 1_000_000,
                speed_limit: 500,
                sequence: 0x0102,
            }),
            0x021,
            &[0x40, 0x42, 0x0f, 0x00, 0xf4, 0x01, 0x02, 0x01],
        ),
        (
            Message::State(State {
                node: n1,
                position: -1,
                sequence: 0x0102,
                faults: Faults::WATCHDOG,
                collision: true,
            }),
            0x022,
            &[0xff, 0xff, 0xff, 0xff, 0x02, 0x01, 0x01, 0x01],
        ),
        (
            Message::ClearFault {
                target: Target::Node(n1),
            },
            0x023,
            &[],
        ),
        (
            Message::ClearFault {
                target: Target::All,
            },
            0x003,
            &[],
        ),
        (
            Message::Heartbeat(Heartbeat {
                node: n1,
                position: 0x0403_0201,
                state: NodeState::Tracking,
                kind: ModuleKind::Prismatic,
                faults: Faults::EMERGENCY_STOP,
                collision: false,
            }),
            0x024,
            &[0x01, 0x02, 0x03, 0x04, 0x02, 0x01, 0x02, 0x00],
        ),
        (
            Message::InfoRequest {
                target: Target::Node(n1),
            },
            0x025,
            &[],
        ),
        (
            Message::InfoRequest {
                target: Target::All,
            },
            0x005,
            &[],
        ),
        (
            Message::Info(Info {
                node: n1,
                serial: 0x1234_5678,
                kind: ModuleKind::Revolute,
                protocol: PROTOCOL_VERSION,
                firmware: FirmwareVersion { major: 2, minor: 7 },
            }),
            0x026,
            &[0x78, 0x56, 0x34, 0x12, 0x00, 0x01, 0x02, 0x07],
        ),
    ];
    for (m, id, bytes) in cases {
        let frame = encode(&m);
        assert_eq!(
            frame.id(),
            Id::Standard(StandardId::new(id).unwrap()),
            "{m:?}"
        );
        assert_eq!(frame.data(), bytes, "{m:?}");
        assert_eq!(Message::decode(&std_frame(id, bytes)), Ok(m));
    }
}

/// Lower identifiers win arbitration: the emergency stop beats everything,
/// and within one node setpoint < state < clear fault < heartbeat < info.
#[test]
fn wire_priorities() {
    let n1 = NodeId::MIN;
    let order = [
        Message::EmergencyStop,
        Message::ClearFault {
            target: Target::All,
        },
        Message::InfoRequest {
            target: Target::All,
        },
        Message::Setpoint(Setpoint {
            node: n1,
            position: 0,
            speed_limit: 0,
            sequence: 0,
        }),
        Message::State(State {
            node: n1,
            position: 0,
            sequence: 0,
            faults: Faults::NONE,
            collision: false,
        }),
        Message::ClearFault {
            target: Target::Node(n1),
        },
        Message::Heartbeat(Heartbeat {
            node: n1,
            position: 0,
            state: NodeState::Idle,
            kind: ModuleKind::Revolute,
            faults: Faults::NONE,
            collision: false,
        }),
        Message::InfoRequest {
            target: Target::Node(n1),
        },
        Message::Info(Info {
            node: n1,
            serial: 0,
            kind: ModuleKind::Revolute,
            protocol: 1,
            firmware: FirmwareVersion { major: 0, minor: 0 },
        }),
    ];
    for pair in order.windows(2) {
        let [a, b] = pair else { unreachable!() };
        assert!(
            Id::Standard(a.id()) < Id::Standard(b.id()),
            "{a:?} !< {b:?}"
        );
    }
    for m in order {
        assert!(m.id() > StandardId::ZERO || m == Message::EmergencyStop);
    }
}

#[test]
fn wire_target_and_source() {
    let n = node(7);
    assert_eq!(Message::EmergencyStop.target(), Some(Target::All));
    assert_eq!(Message::EmergencyStop.source(), None);
    let sp = Message::Setpoint(Setpoint {
        node: n,
        position: 0,
        speed_limit: 0,
        sequence: 0,
    });
    assert_eq!(sp.target(), Some(Target::Node(n)));
    let st = Message::State(State {
        node: n,
        position: 0,
        sequence: 0,
        faults: Faults::NONE,
        collision: false,
    });
    assert_eq!(st.source(), Some(n));
    assert_eq!(st.target(), None);
    assert_eq!(
        Message::ClearFault {
            target: Target::All
        }
        .target(),
        Some(Target::All)
    );
}

#[test]
fn wire_rejects_extended_id() {
    for raw in [0, 0x21, 0x7ff, 0x1fff_ffff] {
        let f = TestFrame::new(ExtendedId::new(raw).unwrap(), &[]).unwrap();
        assert_eq!(Message::decode(&f), Err(Error::ExtendedId));
        let f = TestFrame::new_remote(ExtendedId::new(raw).unwrap(), 8).unwrap();
        assert_eq!(Message::decode(&f), Err(Error::ExtendedId));
    }
}

#[test]
fn wire_rejects_remote_frames() {
    for raw in [0x000, 0x021, 0x025, 0x005, 0x026] {
        for dlc in [0, 8] {
            let f = TestFrame::new_remote(StandardId::new(raw).unwrap(), dlc).unwrap();
            assert_eq!(Message::decode(&f), Err(Error::RemoteFrame));
        }
    }
}

#[test]
fn wire_rejects_reserved_node() {
    for command in 0..32u16 {
        for len in [0, 8] {
            let f = std_frame(63 << 5 | command, &[0; 8][..len]);
            assert_eq!(Message::decode(&f), Err(Error::InvalidNode { node: 63 }));
        }
    }
}

#[test]
fn wire_rejects_unknown_commands() {
    for n in [0u16, 1, 62] {
        for command in 7..32u16 {
            for len in 0..=8 {
                let f = std_frame(n << 5 | command, &[0; 8][..len]);
                assert_eq!(
                    Message::decode(&f),
                    Err(Error::UnknownCommand {
                        command: command as u8
                    })
                );
            }
        }
    }
}

#[test]
fn wire_rejects_wrong_addressing() {
    for command in [
        Command::Setpoint,
        Command::State,
        Command::Heartbeat,
        Command::Info,
    ] {
        let f = std_frame(can_id(0, command).as_raw(), &[0; 8]);
        assert_eq!(
            Message::decode(&f),
            Err(Error::BroadcastNotAllowed { command })
        );
    }
    for n in [1u8, 62] {
        let f = std_frame(can_id(n, Command::EmergencyStop).as_raw(), &[]);
        assert_eq!(
            Message::decode(&f),
            Err(Error::BroadcastOnly {
                command: Command::EmergencyStop,
                node: n
            })
        );
    }
}

#[test]
fn wire_rejects_wrong_length() {
    for command in Command::ALL {
        let expected = command.payload_len();
        let n = if command == Command::EmergencyStop {
            0
        } else {
            1
        };
        let id = can_id(n, command).as_raw();
        for actual in 0..=8 {
            let f = std_frame(id, &[0; 8][..actual]);
            let got = Message::decode(&f);
            if actual == expected {
                assert!(got.is_ok(), "{command:?} {actual}: {got:?}");
            } else {
                assert_eq!(
                    got,
                    Err(Error::BadLength {
                        command,
                        expected,
                        actual
                    })
                );
            }
        }
    }
}

#[test]
fn wire_rejects_bad_values() {
    // Heartbeat: node state 6, module kind 2, reserved flag bits.
    let hb =
        |state: u8, kind: u8, flags: u8| std_frame(0x024, &[0, 0, 0, 0, state, kind, 0, flags]);
    assert!(Message::decode(&hb(5, 1, 1)).is_ok());
    for state in 6..=255 {
        assert_eq!(
            Message::decode(&hb(state, 0, 0)),
            Err(Error::InvalidValue {
                field: Field::NodeState,
                value: state
            })
        );
    }
    for kind in 2..=255 {
        assert_eq!(
            Message::decode(&hb(0, kind, 0)),
            Err(Error::InvalidValue {
                field: Field::ModuleKind,
                value: kind
            })
        );
    }
    for flags in 2..=255 {
        assert_eq!(
            Message::decode(&hb(0, 0, flags)),
            Err(Error::InvalidValue {
                field: Field::Flags,
                value: flags
            })
        );
        let st = std_frame(0x022, &[0, 0, 0, 0, 0, 0, 0, flags]);
        assert_eq!(
            Message::decode(&st),
            Err(Error::InvalidValue {
                field: Field::Flags,
                value: flags
            })
        );
    }
    let info = std_frame(0x026, &[0, 0, 0, 0, 2, 1, 0, 0]);
    assert_eq!(
        Message::decode(&info),
        Err(Error::InvalidValue {
            field: Field::ModuleKind,
            value: 2
        })
    );
}

#[test]
fn wire_encode_reports_refused_frames() {
    assert_eq!(
        Message::EmergencyStop.encode::<Refuser>().err(),
        Some(Error::Unencodable)
    );
}

#[test]
fn wire_errors_display() {
    let errors = [
        Error::ExtendedId,
        Error::RemoteFrame,
        Error::InvalidNode { node: 63 },
        Error::UnknownCommand { command: 9 },
        Error::BroadcastNotAllowed {
            command: Command::Setpoint,
        },
        Error::BroadcastOnly {
            command: Command::EmergencyStop,
            node: 3,
        },
        Error::BadLength {
            command: Command::State,
            expected: 8,
            actual: 7,
        },
        Error::InvalidValue {
            field: Field::Flags,
            value: 0x80,
        },
        Error::Unencodable,
        Error::NotFinite,
        Error::OutOfRange,
    ];
    for e in errors {
        assert!(!e.to_string().is_empty());
    }
    assert_eq!(
        format!(
            "{}",
            Error::BadLength {
                command: Command::State,
                expected: 8,
                actual: 7
            }
        ),
        "state needs 8 data bytes, got 7"
    );
}

/// Decode, and if the frame is valid, check it re-encodes to the same id and
/// bytes. Returns the command of a valid frame.
fn check_frame(frame: &TestFrame) -> Result<Command, Error> {
    let m = Message::decode(frame)?;
    let again = encode(&m);
    assert_eq!(again.id(), frame.id(), "{frame:?}");
    assert_eq!(again.data(), frame.data(), "{frame:?}");
    assert!(again.is_data_frame() && again.is_standard());
    assert_eq!(Message::decode(&again), Ok(m));
    Ok(m.command())
}

/// Every standard id with every length of zeros and of 0x01 bytes.
#[test]
fn wire_all_standard_ids() {
    let mut valid = 0;
    for raw in 0..=0x7ffu16 {
        for len in 0..=8 {
            for fill in [0u8, 1] {
                if check_frame(&std_frame(raw, &[fill; 8][..len])).is_ok() {
                    valid += 1;
                }
            }
        }
    }
    // Empty payloads (counted once per fill): 0x000, and clear fault and
    // info request for node 0 and the 62 modules. Eight-byte payloads, all
    // zeros and all 0x01: setpoint, state, heartbeat and info of 62 modules.
    assert_eq!(valid, 2 * (1 + 2 * 63) + 2 * 62 * 4);
}

/// One million random frames from a seeded PRNG: decoding never panics, and
/// every frame that decodes re-encodes to the same id and bytes.
#[test]
fn wire_random_frames_round_trip() {
    const FRAMES: u32 = 1_000_000;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(0x626f_6479_7363_6865);
    let mut valid = [0u32; 7];
    let mut invalid = 0u32;
    let mut seen = [false; 9];
    for _ in 0..FRAMES {
        let r = rng.next_u64();
        let extended = r & 0xf == 0; // 1 in 16
        let remote = (r >> 4) & 0xf == 0; // 1 in 16
        let id = if extended {
            Id::Extended(ExtendedId::new((r >> 8) as u32 & 0x1fff_ffff).unwrap())
        } else if (r >> 8) & 1 == 0 {
            // Any 11-bit id.
            Id::Standard(StandardId::new((r >> 9) as u16 & 0x7ff).unwrap())
        } else {
            // Any node field, a command near the assigned ones.
            let node = (r >> 9) as u16 & 0x3f;
            let command = ((r >> 15) & 0x7) as u16;
            Id::Standard(StandardId::new(node << 5 | command).unwrap())
        };
        let command_len = match id {
            Id::Standard(s) => Command::from_raw(split_id(s).1).map(Command::payload_len),
            Id::Extended(_) => None,
        };
        let len = match command_len {
            Some(l) if (r >> 20) & 1 == 0 => l,
            _ => ((r >> 21) % 9) as usize,
        };
        let mut data = rng.next_u64().to_le_bytes();
        let small = rng.next_u64();
        for (i, byte) in data.iter_mut().enumerate() {
            // Each byte is small (0..8) with probability 1/2, so enum and
            // flag bytes are valid often enough.
            if (small >> (8 * i)) & 1 == 0 {
                *byte = (small >> (8 * i + 1)) as u8 & 0x7;
            }
        }
        let frame = if remote {
            TestFrame::new_remote(id, len).unwrap()
        } else {
            TestFrame::new(id, &data[..len]).unwrap()
        };
        match check_frame(&frame) {
            Ok(c) => valid[c.raw() as usize] += 1,
            Err(e) => {
                invalid += 1;
                let kind = match e {
                    Error::ExtendedId => 0,
                    Error::RemoteFrame => 1,
                    Error::InvalidNode { .. } => 2,
                    Error::UnknownCommand { .. } => 3,
                    Error::BroadcastNotAllowed { .. } => 4,
                    Error::BroadcastOnly { .. } => 5,
                    Error::BadLength { .. } => 6,
                    Error::InvalidValue { .. } => 7,
                    Error::Unencodable | Error::NotFinite | Error::OutOfRange => {
                        panic!("decode returned {e:?}")
                    }
                };
                seen[kind] = true;
                seen[8] = true;
            }
        }
    }
    let total_valid: u32 = valid.iter().sum();
    std::println!("random frames: {total_valid} valid {valid:?}, {invalid} invalid");
    assert_eq!(total_valid + invalid, FRAMES);
    assert!(invalid > 0 && total_valid > 0);
    assert!(
        valid.iter().all(|&v| v > 0),
        "some command never decoded: {valid:?}"
    );
    assert!(
        seen.iter().all(|&s| s),
        "some error never produced: {seen:?}"
    );
}

#[test]
fn error_kinds_are_stable_names() {
    let cases = [
        (Error::ExtendedId, "extended_id"),
        (Error::RemoteFrame, "remote_frame"),
        (Error::InvalidNode { node: 63 }, "invalid_node"),
        (Error::UnknownCommand { command: 31 }, "unknown_command"),
        (
            Error::BroadcastNotAllowed {
                command: Command::Setpoint,
            },
            "broadcast_not_allowed",
        ),
        (
            Error::BroadcastOnly {
                command: Command::EmergencyStop,
                node: 3,
            },
            "broadcast_only",
        ),
        (
            Error::BadLength {
                command: Command::Setpoint,
                expected: 8,
                actual: 3,
            },
            "bad_length",
        ),
        (
            Error::InvalidValue {
                field: Field::Flags,
                value: 2,
            },
            "invalid_value",
        ),
        (Error::Unencodable, "other"),
        (Error::NotFinite, "other"),
        (Error::OutOfRange, "other"),
    ];
    for (error, kind) in cases {
        assert_eq!(error.kind(), kind, "{error}");
    }
}

#[test]
fn faults_display_their_names() {
    assert_eq!(Faults::NONE.to_string(), "none");
    assert_eq!(
        (Faults::EMERGENCY_STOP | Faults::WATCHDOG).to_string(),
        "watchdog, emergency stop"
    );
    assert_eq!(
        Faults::from_bits(0xff).to_string(),
        "watchdog, emergency stop, position limit, following error, encoder, \
         over temperature, supply, internal"
    );
    let all = Faults::NAMED
        .iter()
        .fold(Faults::NONE, |set, (bit, _)| set | *bit);
    assert_eq!(all.bits(), 0xff);
}

#[test]
fn joint_limits_round_inwards() {
    assert_eq!(lower_limit_to_micro(0.000_001_5), Ok(2));
    assert_eq!(upper_limit_to_micro(0.000_001_5), Ok(1));
    assert_eq!(lower_limit_to_micro(-0.000_001_5), Ok(-1));
    assert_eq!(upper_limit_to_micro(-0.000_001_5), Ok(-2));
    assert_eq!(lower_limit_to_micro(0.000_000_4), Ok(1));
    assert_eq!(upper_limit_to_micro(0.000_000_4), Ok(0));
    for limit in [-3.05_f32, -0.5, 0.0, 0.25, 2.618] {
        let lower = lower_limit_to_micro(limit).unwrap();
        let upper = upper_limit_to_micro(limit).unwrap();
        assert!(
            f64::from(lower) / POSITION_SCALE >= f64::from(limit),
            "{limit}"
        );
        assert!(
            f64::from(upper) / POSITION_SCALE <= f64::from(limit),
            "{limit}"
        );
    }
    assert_eq!(lower_limit_to_micro(f32::NAN), Err(Error::NotFinite));
    assert_eq!(upper_limit_to_micro(f32::INFINITY), Err(Error::NotFinite));
    assert_eq!(lower_limit_to_micro(3000.0), Err(Error::OutOfRange));
    assert_eq!(upper_limit_to_micro(-3000.0), Err(Error::OutOfRange));
}

#[test]
fn module_kinds_are_joint_kinds() {
    use crate::kinematics::JointKind;
    for kind in [JointKind::Revolute, JointKind::Prismatic] {
        assert_eq!(JointKind::from(ModuleKind::from(kind)), kind);
    }
    assert_eq!(
        ModuleKind::from(JointKind::Prismatic),
        ModuleKind::Prismatic
    );
}
