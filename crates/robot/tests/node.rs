//! The link and node layers against scripted peers on the loopback: a fake Aseba node with a
//! layout unlike the playground's, and peers that send malformed or truncated frames or hang
//! up. These need no simulator and always run.

mod support;

use std::time::{Duration, Instant};

use hpl_aseba::Message;
use hpl_robot::{Error, Link, Node, RobotAddress};
use support::{BadPeer, FakeConfig, FakeNode, frame};

const TIMEOUT: Duration = Duration::from_secs(5);

fn connect(fake: &FakeNode) -> Node {
    Node::connect(&fake.address(), TIMEOUT).expect("connect to the fake node")
}

#[test]
fn connect_discovers_the_node_and_its_layout() {
    let fake = FakeNode::start(FakeConfig::default());
    let node = connect(&fake);
    assert_eq!(node.id(), 42);
    let d = node.description();
    assert_eq!(d.name(), "fake-thymio");
    assert_eq!(d.variable("motor.left.target"), Some((38, 1)));
    assert_eq!(d.variable("motor.right.target"), Some((34, 1)));
    assert_eq!(d.user_variables_start(), 40);
    assert_eq!(node.link().malformed_frames(), 0);
}

#[test]
fn variables_use_the_description_addresses() {
    let fake = FakeNode::start(FakeConfig::default());
    let mut node = connect(&fake);
    node.set_variable("leds.top", &[1, 2, 3]).unwrap();
    assert_eq!(node.get_variable("leds.top").unwrap(), [1, 2, 3]);
    assert_eq!(fake.var("leds.top"), 1);
    fake.set_var("motor.left.speed", -77);
    assert_eq!(node.get_variable("motor.left.speed").unwrap(), [-77]);

    // Refused before sending.
    fake.clear_received();
    assert!(matches!(
        node.set_variable("leds.top", &[1]),
        Err(Error::WrongLength {
            expected: 3,
            got: 1,
            ..
        })
    ));
    assert!(matches!(
        node.get_variable("no.such.variable"),
        Err(Error::UnknownVariable { .. })
    ));
    assert!(matches!(
        node.read_memory(90, 11),
        Err(Error::OutOfMemory {
            start: 90,
            end: 101,
            size: 100
        })
    ));
    assert!(matches!(
        node.write_memory(100, &[1]),
        Err(Error::OutOfMemory { .. })
    ));
    assert!(fake.received().is_empty());

    // Program variables, past the named ones.
    node.write_memory(40, &[5, 6]).unwrap();
    assert_eq!(node.read_memory(40, 2).unwrap(), [5, 6]);
}

#[test]
fn motors_are_set_and_stopped_at_their_own_addresses() {
    let fake = FakeNode::start(FakeConfig::default());
    let mut node = connect(&fake);
    node.set_motors(200, -150).unwrap();
    assert_eq!(node.get_variable("motor.left.target").unwrap(), [200]);
    assert_eq!(fake.var("motor.left.target"), 200);
    assert_eq!(fake.var("motor.right.target"), -150);
    node.stop_motors().unwrap();
    assert_eq!(fake.var("motor.left.target"), 0);
    assert_eq!(fake.var("motor.right.target"), 0);

    fake.clear_received();
    for bad in [501, -501, i16::MAX, i16::MIN] {
        assert!(matches!(
            node.set_motors(bad, 0),
            Err(Error::SpeedOutOfRange { value, max: 500 }) if value == bad
        ));
        assert!(node.set_motors(0, bad).is_err());
    }
    assert!(fake.received().is_empty(), "nothing sent for a bad speed");
    node.set_motors(500, -500).unwrap();
}

#[test]
fn adjacent_motor_targets_are_written_in_one_message() {
    let config = FakeConfig {
        variables: vec![
            ("_id", 1),
            ("motor.left.target", 1),
            ("motor.right.target", 1),
        ],
        ..FakeConfig::default()
    };
    let fake = FakeNode::start(config);
    let mut node = connect(&fake);
    fake.clear_received();
    node.set_motors(10, 20).unwrap();
    node.stop_motors().unwrap(); // also a round trip, so the write has arrived
    let received = fake.received();
    assert_eq!(
        received[0],
        Message::SetVariables {
            dest: 42,
            start: 1,
            values: vec![10, 20]
        }
    );
}

#[test]
fn upload_run_stop() {
    let fake = FakeNode::start(FakeConfig::default());
    let mut node = connect(&fake);
    let program: Vec<u16> = (0..600).map(|i| i as u16 ^ 0x1234).collect();
    fake.clear_received();
    let state = node.upload_bytecode(&program).unwrap();
    assert!(state.flags.step_by_step());
    let uploads = fake
        .received()
        .iter()
        .filter(|m| matches!(m, Message::SetBytecode { .. }))
        .count();
    assert_eq!(uploads, 3, "600 words in chunks of at most 256");
    assert_eq!(fake.state.lock().unwrap().bytecode, program);

    assert!(matches!(
        node.upload_bytecode(&vec![0; 601]),
        Err(Error::BytecodeSize { len: 601, max: 600 })
    ));
    assert!(matches!(
        node.upload_bytecode(&[]),
        Err(Error::BytecodeSize { len: 0, .. })
    ));

    let state = node.run().unwrap();
    assert!(state.flags.event_active());
    assert!(fake.state.lock().unwrap().running);
    // The fake "program" sets the motors on every message, as a motor handler would: zeroing
    // them without stopping the program is seen to fail.
    let err = node.stop_motors().unwrap_err();
    assert!(
        matches!(err, Error::MotorsNotStopped { left: 123, .. }),
        "{err}"
    );
    let state = node.stop().unwrap();
    assert!(!state.flags.event_active());
    assert!(!fake.state.lock().unwrap().running);
    assert_eq!(fake.var("motor.left.target"), 0);
    assert_eq!(fake.var("motor.right.target"), 0);
}

#[test]
fn dropping_a_node_stops_its_program_and_zeroes_the_motors() {
    let fake = FakeNode::start(FakeConfig::default());
    {
        let mut node = connect(&fake);
        node.upload_bytecode(&[1]).unwrap();
        node.run().unwrap();
        node.set_motors(300, 300).unwrap();
        node.get_variable("motor.left.speed").unwrap(); // a round trip: the writes arrived
        fake.clear_received();
    }
    let received = fake.received();
    assert_eq!(received.first(), Some(&Message::Stop { dest: 42 }));
    assert_eq!(fake.var("motor.left.target"), 0);
    assert_eq!(fake.var("motor.right.target"), 0);
    assert!(!fake.state.lock().unwrap().running);

    // A node that did not start a program does not stop one, but still zeroes the motors.
    {
        let mut node = connect(&fake);
        node.set_motors(100, 100).unwrap();
        assert_eq!(node.get_variable("motor.left.target").unwrap(), [100]);
        fake.clear_received();
    }
    assert!(!fake.received().contains(&Message::Stop { dest: 42 }));
    assert_eq!(fake.var("motor.left.target"), 0);

    // close() does the same, and reports.
    let mut node = connect(&fake);
    node.set_motors(100, 100).unwrap();
    node.close().unwrap();
    assert_eq!(fake.var("motor.right.target"), 0);
    assert_eq!(fake.state.lock().unwrap().connections, 3);
}

#[test]
fn another_clients_stale_reply_is_never_taken_for_a_read() {
    // The reply to another client's read, handled just before this client's write, reaches
    // this client too: it holds the values from before the write.
    let fake = FakeNode::start(FakeConfig {
        stale_reply_before_writes: true,
        ..FakeConfig::default()
    });
    let mut node = connect(&fake);
    for speed in [200, -150, 0, 321] {
        node.set_motors(speed, speed).unwrap();
        assert_eq!(node.get_variable("motor.left.target").unwrap(), [speed]);
        assert_eq!(node.get_variable("motor.right.target").unwrap(), [speed]);
    }
    // Stopping reads the targets back after writing 0: the stale 321 must not count.
    node.stop_motors().unwrap();
    node.close().unwrap();
    // The fence: every read asks for a marker range first, then the wanted one.
    let reads: Vec<(u16, u16)> = fake
        .received()
        .iter()
        .filter_map(|m| match m {
            Message::GetVariables { start, length, .. } => Some((*start, *length)),
            _ => None,
        })
        .collect();
    assert!(
        reads.len() >= 2 && reads.len().is_multiple_of(2),
        "{reads:?}"
    );
}

#[test]
fn a_read_only_handle_writes_nothing() {
    let fake = FakeNode::start(FakeConfig::default());
    fake.set_var("motor.left.target", 123);
    let mut node = connect(&fake);
    fake.clear_received();
    assert_eq!(node.get_variable("motor.left.target").unwrap(), [123]);
    node.close().unwrap();
    let mut again = connect(&fake);
    assert_eq!(again.get_variable("motor.left.target").unwrap(), [123]);
    drop(again);
    assert!(
        fake.received()
            .iter()
            .all(|m| !matches!(m, Message::SetVariables { .. } | Message::Stop { .. })),
        "{:?}",
        fake.received()
    );
    assert_eq!(fake.var("motor.left.target"), 123);
}

#[test]
fn noise_and_other_sources_are_skipped() {
    let noise = vec![
        // A NodePresent with a one-byte payload: a malformed frame, skipped and counted.
        vec![0x01, 0x00, 42, 0x00, 0x0c, 0x90, 0x05],
        // A description part from another node before ours.
        frame(
            7,
            &Message::NamedVariableDescription {
                size: 3,
                name: "x".into(),
            },
        ),
        // A user event and an unknown system message: fine, ignored.
        frame(
            7,
            &Message::UserEvent {
                id: 3,
                args: vec![1],
            },
        ),
        vec![0x00, 0x00, 0x07, 0x00, 0x0b, 0x90],
    ];
    let fake = FakeNode::start(FakeConfig {
        noise_before_present: noise,
        ..FakeConfig::default()
    });
    let mut node = connect(&fake);
    assert_eq!(node.id(), 42);
    assert_eq!(node.link().malformed_frames(), 1);
    node.set_motors(1, 2).unwrap();
    node.stop_motors().unwrap();
}

#[test]
fn peer_closing_mid_conversation_is_a_clear_error() {
    // Closes on the first GetVariables (after ListNodes and GetNodeDescription).
    let config = FakeConfig {
        close_after: Some(2),
        ..FakeConfig::default()
    };
    let fake = FakeNode::start(config);
    let mut node = connect(&fake);
    let err = node.get_variable("motor.left.target").unwrap_err();
    assert!(matches!(err, Error::Disconnected { .. }), "{err}");
    assert!(err.to_string().contains("closed the connection"), "{err}");
    // Later calls say the same; dropping the node does not hang or panic.
    assert!(matches!(
        node.set_motors(0, 0),
        Err(Error::Disconnected { .. }) | Err(Error::Io { .. })
    ));
    let t = Instant::now();
    drop(node);
    assert!(t.elapsed() < Duration::from_secs(2));
}

#[test]
fn peer_closing_during_discovery() {
    let present = frame(3, &Message::NodePresent { version: 5 });
    let peer = BadPeer::start(vec![present], true, false);
    let err = Node::connect(&peer.address(), TIMEOUT).unwrap_err();
    assert!(matches!(err, Error::Disconnected { .. }), "{err}");
}

#[test]
fn peer_closing_inside_a_frame() {
    let mut present = frame(3, &Message::NodePresent { version: 5 });
    present.truncate(5);
    let peer = BadPeer::start(vec![present], true, false);
    let err = Node::connect(&peer.address(), TIMEOUT).unwrap_err();
    assert!(
        err.to_string()
            .contains("in the middle of a frame (5 bytes of it received)"),
        "{err}"
    );
}

#[test]
fn oversized_frame_header_is_a_corrupt_stream() {
    // Announces a payload of 0x1000 bytes (over 516).
    let peer = BadPeer::start(vec![vec![0x00, 0x10, 0x01, 0x00, 0x0c, 0x90]], true, true);
    let err = Node::connect(&peer.address(), TIMEOUT).unwrap_err();
    assert!(matches!(err, Error::CorruptStream { .. }), "{err}");
}

#[test]
fn truncated_description_times_out() {
    // A node that announces 3 variables and sends 1, then stays silent.
    let header = Message::Description(hpl_aseba::DescriptionHeader {
        name: "half".into(),
        protocol_version: 5,
        bytecode_size: 10,
        stack_size: 4,
        variables_size: 10,
        named_variable_count: 3,
        local_event_count: 0,
        native_function_count: 0,
    });
    let script = vec![
        frame(5, &Message::NodePresent { version: 5 }),
        frame(5, &header),
        frame(
            5,
            &Message::NamedVariableDescription {
                size: 1,
                name: "a".into(),
            },
        ),
    ];
    let peer = BadPeer::start(script, true, true);
    let t = Instant::now();
    let err = Node::connect(&peer.address(), Duration::from_millis(700)).unwrap_err();
    assert!(matches!(err, Error::Timeout { .. }), "{err}");
    assert!(err.to_string().contains("description of node 5"), "{err}");
    assert!(t.elapsed() < Duration::from_secs(3));
}

#[test]
fn too_many_description_parts_is_an_error() {
    let header = Message::Description(hpl_aseba::DescriptionHeader {
        name: "odd".into(),
        protocol_version: 5,
        bytecode_size: 10,
        stack_size: 4,
        variables_size: 10,
        named_variable_count: 1,
        local_event_count: 0,
        native_function_count: 0,
    });
    let event = Message::LocalEventDescription {
        name: "e".into(),
        description: String::new(),
    };
    let script = vec![
        frame(5, &Message::NodePresent { version: 5 }),
        frame(5, &header),
        frame(5, &event),
    ];
    let peer = BadPeer::start(script, true, true);
    let err = Node::connect(&peer.address(), TIMEOUT).unwrap_err();
    assert!(matches!(err, Error::Description(_)), "{err}");
}

#[test]
fn node_saying_disconnected_is_an_error() {
    let script = vec![
        frame(5, &Message::NodePresent { version: 5 }),
        frame(5, &Message::Disconnected),
    ];
    let peer = BadPeer::start(script, true, true);
    let err = Node::connect(&peer.address(), TIMEOUT).unwrap_err();
    assert!(
        err.to_string().contains("node 5 sent Disconnected"),
        "{err}"
    );
}

#[test]
fn silent_peer_times_out() {
    let peer = BadPeer::start(vec![], false, true);
    let t = Instant::now();
    let err = Node::connect(&peer.address(), Duration::from_millis(600)).unwrap_err();
    assert!(matches!(err, Error::Timeout { .. }), "{err}");
    assert!(err.to_string().contains("answer ListNodes"), "{err}");
    let took = t.elapsed();
    assert!(
        took >= Duration::from_millis(600) && took < Duration::from_secs(3),
        "{took:?}"
    );
}

#[test]
fn garbage_from_a_tcp_peer_never_panics() {
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    for round in 0..20 {
        let chunks: Vec<Vec<u8>> = (0..10)
            .map(|_| {
                (0..30)
                    .map(|_| {
                        state ^= state << 13;
                        state ^= state >> 7;
                        state ^= state << 17;
                        if round % 2 == 0 {
                            (state % 5) as u8
                        } else {
                            state as u8
                        }
                    })
                    .collect()
            })
            .collect();
        let peer = BadPeer::start(chunks, false, false);
        let mut link = Link::open(&peer.address(), TIMEOUT).unwrap();
        let end = Instant::now() + Duration::from_secs(5);
        loop {
            match link.recv(Duration::from_millis(500)) {
                Ok(_) if Instant::now() < end => {}
                Ok(_) => panic!("the peer closes; the link must say so"),
                Err(Error::Disconnected { .. } | Error::CorruptStream { .. }) => break,
                Err(e) => panic!("unexpected error {e}"),
            }
        }
    }
}

#[test]
fn refused_connection_is_a_connect_error() {
    // Bind, then close, to get a port nobody listens on.
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let address: RobotAddress = format!("tcp:127.0.0.1:{port}").parse().unwrap();
    let err = Node::connect(&address, TIMEOUT).unwrap_err();
    assert!(matches!(err, Error::Connect { .. }), "{err}");
    assert!(err.to_string().contains(&format!("tcp:127.0.0.1:{port}")));
}

#[test]
fn missing_serial_device_is_a_serial_error() {
    let address: RobotAddress = "serial:/dev/hpl-no-such-tty".parse().unwrap();
    let err = Node::connect(&address, TIMEOUT).unwrap_err();
    assert!(matches!(err, Error::Serial { .. }), "{err}");
    assert!(err.to_string().contains("/dev/hpl-no-such-tty"), "{err}");
}
