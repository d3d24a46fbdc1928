//! The description of the Aseba playground's Thymio II, from the fixture captured from a real
//! playground (`crates/aseba/tests/fixtures/sim_description.json`), for tests that assemble or
//! check programs without a simulator.

use hpl_aseba::NodeDescription;

/// The fixture and its reader, shared with hpl-aseba's own test of the codec on it.
#[path = "../../aseba/tests/fixtures/sim_description.rs"]
mod fixture;

/// The description of the playground's Thymio II, from the captured fixture.
pub fn playground_description() -> NodeDescription {
    NodeDescription::from_messages(&fixture::messages(&fixture::fixture()))
        .expect("the fixture is a complete description")
}
