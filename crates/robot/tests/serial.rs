//! The serial transport, with a pseudo-terminal standing in for a Thymio's USB port: the same
//! fake node as in `node.rs`, on the master side of a pty, and the client opening the slave side
//! as `serial:/dev/pts/N`. It shows that TCP and serial share one code path above the byte
//! streams.

#![cfg(unix)]

mod support;

use std::time::{Duration, Instant};

use hpl_robot::{Error, Node, RobotAddress};
use support::{FakeConfig, FakeNode};

const TIMEOUT: Duration = Duration::from_secs(5);

#[test]
fn a_node_on_a_serial_port() {
    let (fake, path) = FakeNode::start_serial(FakeConfig::default());
    let address: RobotAddress = format!("serial:{path}").parse().unwrap();
    {
        let mut node = Node::connect(&address, TIMEOUT).expect("connect over the pty");
        assert_eq!(node.id(), 42);
        assert_eq!(node.link().peer(), format!("serial:{path}"));
        node.set_motors(250, -250).unwrap();
        assert_eq!(node.get_variable("motor.right.target").unwrap(), [-250]);
        let program: Vec<u16> = (0..300).collect();
        node.upload_bytecode(&program).unwrap();
        node.run().unwrap();
        // Dropped while a program runs and the motors are set.
    }
    assert_eq!(fake.var("motor.left.target"), 0);
    assert_eq!(fake.var("motor.right.target"), 0);
    assert!(!fake.state.lock().unwrap().running);
    assert_eq!(
        fake.state.lock().unwrap().bytecode[..300],
        (0..300).collect::<Vec<u16>>()
    );
}

#[test]
fn a_serial_peer_that_goes_away() {
    let config = FakeConfig {
        close_after: Some(2),
        ..FakeConfig::default()
    };
    let (fake, path) = FakeNode::start_serial(config);
    let address: RobotAddress = format!("serial:{path}").parse().unwrap();
    let mut node = Node::connect(&address, TIMEOUT).unwrap();
    // The fake closes the master on the next message: the slave then reads EIO or hangs up.
    let err = node.get_variable("motor.left.target").unwrap_err();
    assert!(matches!(err, Error::Disconnected { .. }), "{err}");
    eprintln!("{err}");
    let t = Instant::now();
    drop(node);
    assert!(t.elapsed() < Duration::from_secs(2));
    drop(fake);
}
