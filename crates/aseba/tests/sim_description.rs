//! A node description assembled from the messages the playground's simulated Thymio sends
//! (`fixtures/sim_description.json`, read by `fixtures/sim_description.rs`): the messages are
//! sent through the frame codec in small chunks, and assembled.

use hpl_aseba::{BuildStatus, DescriptionBuilder, FrameDecoder, Message, NodeDescription};
use serde_json::Value;

#[path = "fixtures/sim_description.rs"]
mod playground;

use playground::{as_u16, fixture};

const THYMIO_NODE: u16 = 1;

/// The messages a node sends in answer to GetNodeDescription, each local event with a
/// description, so that the codec carries text in those too.
fn messages(json: &Value) -> Vec<Message> {
    let mut out = playground::messages(json);
    for m in &mut out {
        if let Message::LocalEventDescription { name, description } = m {
            *description = format!("the {name} event");
        }
    }
    out
}

/// Encodes `messages` as frames from the Thymio, decodes them from 7-byte chunks, and assembles
/// the description, checking that it is complete exactly at the last message.
fn assemble(messages: &[Message]) -> NodeDescription {
    let mut stream = Vec::new();
    for m in messages {
        stream.extend(m.encode(THYMIO_NODE).unwrap());
    }
    let mut decoder = FrameDecoder::new();
    let mut builder = DescriptionBuilder::new();
    let mut received = 0;
    for chunk in stream.chunks(7) {
        decoder.push(chunk);
        while let Some(frame) = decoder.next_frame().unwrap() {
            assert_eq!(frame.source(), THYMIO_NODE);
            let message = Message::from_frame(&frame).unwrap();
            assert_eq!(message, messages[received]);
            received += 1;
            let status = builder.push(&message).unwrap();
            let want = if received == messages.len() {
                BuildStatus::Complete
            } else {
                BuildStatus::NeedMore
            };
            assert_eq!(status, want, "after message {received}");
        }
    }
    assert_eq!(received, messages.len());
    assert_eq!(decoder.buffered(), 0);
    builder.finish().unwrap()
}

#[test]
fn playground_thymio_description() {
    let json = fixture();
    let d = assemble(&messages(&json));

    assert_eq!(d.name(), "thymio-II");
    assert_eq!(d.protocol_version(), 5);
    assert_eq!(
        (d.bytecode_size(), d.stack_size(), d.variables_size()),
        (1534, 32, 586)
    );
    assert_eq!(d.variables().len(), 30);
    assert_eq!(d.local_events().len(), 17);
    assert_eq!(d.natives().len(), 52);

    // Every address computed by the running sum equals the one in the JSON.
    for v in json["variables"].as_array().unwrap() {
        let name = v[0].as_str().unwrap();
        assert_eq!(
            d.variable(name),
            Some((as_u16(&v[1]), as_u16(&v[2]))),
            "{name}"
        );
    }
    assert_eq!(d.variable("_id"), Some((0, 1)));
    assert_eq!(d.variable("event.args"), Some((2, 32)));
    assert_eq!(d.variable("prox.ground.delta"), Some((55, 2)));
    assert_eq!(d.variable("motor.left.target"), Some((57, 1)));
    assert_eq!(d.variable("motor.right.target"), Some((58, 1)));
    assert_eq!(d.variable("motor.left.speed"), Some((59, 1)));
    assert_eq!(d.variable("sd.present"), Some((73, 1)));
    // In the simulator leds.top is a native, not a variable.
    assert_eq!(d.variable("leds.top"), None);

    // The README: user variables start at 74 on the playground Thymio.
    assert_eq!(d.user_variables_start(), 74);

    // BYTECODE.md: motor is local event 14, id 0xFFF0; leds.top is native 35.
    assert_eq!(d.local_event_index("motor"), Some(14));
    assert_eq!(d.local_event("motor"), Some(0xFFF0));
    assert_eq!(d.local_event("button.backward"), Some(0xFFFE));
    assert_eq!(d.local_event("timer1"), Some(0xFFEE));
    assert_eq!(d.native("leds.top"), Some(35));
    assert_eq!(d.native("leds.circle"), Some(34));
    assert_eq!(d.native("math.copy"), Some(0));
    assert_eq!(d.native("no.such"), None);
    let sizes: Vec<i16> = d
        .native_function("deque.get")
        .unwrap()
        .parameters
        .iter()
        .map(|p| p.size)
        .collect();
    assert_eq!(sizes, [-1, -2, 1]);
}

#[test]
fn description_parts_may_arrive_out_of_kind_order() {
    // The builder only needs the header first; the parts of different kinds may interleave.
    let mut msgs = messages(&fixture());
    let header = msgs.remove(0);
    let (vars, rest): (Vec<_>, Vec<_>) = msgs
        .into_iter()
        .partition(|m| matches!(m, Message::NamedVariableDescription { .. }));
    let mut shuffled = vec![header];
    let mut rest = rest.into_iter();
    for v in vars {
        shuffled.push(v);
        shuffled.extend(rest.next());
    }
    shuffled.extend(rest);
    let d = NodeDescription::from_messages(&shuffled).unwrap();
    assert_eq!(d.variable("motor.left.target"), Some((57, 1)));
    assert_eq!(d.user_variables_start(), 74);
    assert_eq!(d.native("leds.top"), Some(35));
}
