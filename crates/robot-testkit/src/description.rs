//! The description of the Aseba playground's Thymio II, from the fixture captured from a real
//! playground (`crates/aseba/tests/fixtures/sim_description.json`), for tests that assemble or
//! check programs without a simulator.

use hpl_aseba::{
    DescriptionBuilder, DescriptionHeader, Message, NativeFunction, NativeParameter,
    NodeDescription,
};
use serde_json::Value;

/// The description of the playground's Thymio II, from the captured fixture.
pub fn playground_description() -> NodeDescription {
    let json: Value = serde_json::from_str(include_str!(
        "../../aseba/tests/fixtures/sim_description.json"
    ))
    .expect("fixture is JSON");
    let n = |v: &Value| v.as_u64().expect("number") as u16;
    let variables = json["variables"].as_array().expect("variables");
    let events = json["local_events"].as_array().expect("events");
    let natives = json["native_functions"].as_array().expect("natives");
    let mut messages = vec![Message::Description(DescriptionHeader {
        name: json["name"].as_str().expect("name").to_owned(),
        protocol_version: n(&json["protocol_version"]),
        bytecode_size: n(&json["bytecode_size"]),
        stack_size: n(&json["stack_size"]),
        variables_size: n(&json["max_var_size"]),
        named_variable_count: variables.len() as u16,
        local_event_count: events.len() as u16,
        native_function_count: natives.len() as u16,
    })];
    for v in variables {
        messages.push(Message::NamedVariableDescription {
            size: n(&v[2]),
            name: v[0].as_str().expect("name").to_owned(),
        });
    }
    for e in events {
        messages.push(Message::LocalEventDescription {
            name: e.as_str().expect("name").to_owned(),
            description: String::new(),
        });
    }
    for f in natives {
        let parameters = f[1]
            .as_array()
            .expect("params")
            .iter()
            .enumerate()
            .map(|(i, size)| NativeParameter {
                size: n(size) as i16,
                name: format!("arg{i}"),
            })
            .collect();
        messages.push(Message::NativeFunctionDescription(NativeFunction {
            name: f[0].as_str().expect("name").to_owned(),
            description: String::new(),
            parameters,
        }));
    }
    let mut builder = DescriptionBuilder::new();
    for m in &messages {
        builder.push(m).expect("valid description");
    }
    builder.finish().expect("complete description")
}
