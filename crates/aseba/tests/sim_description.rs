//! A node description assembled from the messages the playground's simulated Thymio sends.
//!
//! `fixtures/sim_description.json` is a copy of `shared/reference/aseba/sim_description.json`,
//! the description read from a live playground by the reference client. It lists each
//! variable's size and the address the client computed, the local events and the natives'
//! parameter sizes (as unsigned 16-bit values: 65535 is the template size -1). Here it is turned
//! back into the wire messages, sent through the frame codec in small chunks, and assembled.

use hpl_aseba::{
    BuildStatus, DescriptionBuilder, DescriptionHeader, FrameDecoder, Message, NativeFunction,
    NativeParameter, NodeDescription,
};
use serde_json::Value;

const THYMIO_NODE: u16 = 1;

fn fixture() -> Value {
    serde_json::from_str(include_str!("fixtures/sim_description.json")).unwrap()
}

fn as_u16(v: &Value) -> u16 {
    u16::try_from(v.as_u64().unwrap()).unwrap()
}

/// The messages a node sends in answer to GetNodeDescription.
fn messages(json: &Value) -> Vec<Message> {
    let variables = json["variables"].as_array().unwrap();
    let events = json["local_events"].as_array().unwrap();
    let natives = json["native_functions"].as_array().unwrap();
    let mut out = vec![Message::Description(DescriptionHeader {
        name: json["name"].as_str().unwrap().to_owned(),
        protocol_version: as_u16(&json["protocol_version"]),
        bytecode_size: as_u16(&json["bytecode_size"]),
        stack_size: as_u16(&json["stack_size"]),
        variables_size: as_u16(&json["max_var_size"]),
        named_variable_count: variables.len() as u16,
        local_event_count: events.len() as u16,
        native_function_count: natives.len() as u16,
    })];
    for v in variables {
        out.push(Message::NamedVariableDescription {
            size: as_u16(&v[2]),
            name: v[0].as_str().unwrap().to_owned(),
        });
    }
    for e in events {
        out.push(Message::LocalEventDescription {
            name: e.as_str().unwrap().to_owned(),
            description: format!("the {} event", e.as_str().unwrap()),
        });
    }
    for f in natives {
        let parameters = f[1]
            .as_array()
            .unwrap()
            .iter()
            .enumerate()
            .map(|(i, size)| NativeParameter {
                size: as_u16(size) as i16,
                name: format!("arg{i}"),
            })
            .collect();
        out.push(Message::NativeFunctionDescription(NativeFunction {
            name: f[0].as_str().unwrap().to_owned(),
            description: String::new(),
            parameters,
        }));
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
