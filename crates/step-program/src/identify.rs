//! The identify program: it lights the robot up in purple (top and circle LEDs) and plays a
//! system sound at once, then puts the lights out after [`IDENTIFY_TICKS`] ticks of its
//! `motor` event, so that a class sees which robot an address leads to. It does not move.
//!
//! It is assembled directly with [`Assembler`] (it is too small for the statement tree of the
//! step program) and uses only the natives it checks for.

use hpl_aseba::NodeDescription;

use crate::bytecode::{Assembler, BinaryOp, INIT_EVENT, Instruction::*};
use crate::host::StepProgramError;

/// How long the lights stay on: 3 s of the 100 Hz `motor` event.
pub const IDENTIFY_TICKS: i16 = 300;

/// The Thymio's system sound played (6: "target friendly").
pub const IDENTIFY_SOUND: i16 = 6;

/// The LEDs' brightness, out of 32.
const BRIGHT: i16 = 32;

/// The identify program's bytecode for the node of `d`.
///
/// # Errors
/// [`StepProgramError::Missing`] when the node lacks the `motor` event or a native it calls,
/// [`StepProgramError::MemoryTooSmall`] when its 25 words of variables do not fit, and
/// [`StepProgramError::Assembly`].
pub fn identify(d: &NodeDescription) -> Result<Vec<u16>, StepProgramError> {
    let missing = |what: &'static str, name: &str| StepProgramError::Missing {
        node: d.name().to_owned(),
        what,
        name: name.to_owned(),
    };
    let motor = d
        .local_event("motor")
        .ok_or_else(|| missing("local event", "motor"))?;
    let native = |name: &str| {
        d.native(name)
            .ok_or_else(|| missing("native function", name))
    };
    let (top, circle, sound) = (
        native("leds.top")?,
        native("leds.circle")?,
        native("sound.system")?,
    );
    // Variables: lit colours (3 + 8), the sound, the countdown, dark colours (3 + 8).
    let base = d.user_variables_start();
    let need = 3 + 8 + 1 + 1 + 3 + 8;
    let have = d.variables_size().saturating_sub(base);
    if have < need {
        return Err(StepProgramError::MemoryTooSmall { have, need });
    }
    let (lit_top, lit_circle, sound_id, countdown) = (base, base + 3, base + 11, base + 12);
    let (dark_top, dark_circle) = (base + 13, base + 16);

    let mut asm = Assembler::new();
    asm.event(INIT_EVENT)?;
    for (i, v) in [BRIGHT, 0, BRIGHT].into_iter().enumerate() {
        asm.set(lit_top + i as u16, v);
    }
    for i in 0..8 {
        asm.set(lit_circle + i, BRIGHT);
    }
    for i in 0..11 {
        asm.set(dark_top + i, 0);
    }
    asm.set(sound_id, IDENTIFY_SOUND);
    asm.set(countdown, IDENTIFY_TICKS);
    asm.call_native(top, &[], &[lit_top, lit_top + 1, lit_top + 2]);
    asm.call_native(
        circle,
        &[],
        &(lit_circle..lit_circle + 8).collect::<Vec<_>>(),
    );
    asm.call_native(sound, &[], &[sound_id]);
    asm.push(Stop);

    // onevent motor: count down while positive; at 0, lights out.
    asm.event(motor)?;
    let end = asm.label();
    asm.push(Load(countdown)).constant(0).push(Branch {
        op: BinaryOp::Gt,
        when: false,
        target: end,
    });
    asm.push(Load(countdown))
        .constant(1)
        .push(Binary(BinaryOp::Sub))
        .push(Store(countdown));
    asm.push(Load(countdown)).constant(0).push(Branch {
        op: BinaryOp::Eq,
        when: false,
        target: end,
    });
    asm.call_native(top, &[], &[dark_top, dark_top + 1, dark_top + 2]);
    asm.call_native(
        circle,
        &[],
        &(dark_circle..dark_circle + 8).collect::<Vec<_>>(),
    );
    asm.bind(end)?;
    asm.push(Stop);
    Ok(asm.assemble_for(d)?.into_words())
}

#[cfg(test)]
mod tests {
    use super::*;
    use hpl_robot_testkit::{Vm, playground_description};

    #[test]
    fn lights_up_then_puts_the_lights_out_after_three_seconds() {
        let d = playground_description();
        let words = identify(&d).unwrap();
        let mut vm = Vm::new(&d, &words);
        vm.run_event(INIT_EVENT);
        let base = d.user_variables_start();
        assert_eq!(vm.read(base)[..3], [32, 0, 32]);
        assert_eq!(vm.read(base + 11)[0], IDENTIFY_SOUND);
        let motor = d.local_event("motor").unwrap();
        for tick in 1..=IDENTIFY_TICKS + 5 {
            vm.run_event(motor);
            let left = vm.read(base + 12)[0];
            assert_eq!(left, (IDENTIFY_TICKS - tick).max(0), "tick {tick}");
        }
        // The motors are never touched.
        for name in ["motor.left.target", "motor.right.target"] {
            let (at, _) = d.variable(name).unwrap();
            assert_eq!(vm.read(at)[0], 0);
        }
    }
}
