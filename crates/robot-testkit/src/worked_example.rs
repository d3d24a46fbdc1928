//! BYTECODE.md's worked example (section 10, test A), the compiler's own output for the playground
//! Thymio: hpl-step-program's assembler is checked to reproduce it word for word, and hpl-robot's
//! playground tests run it on the real VM.

/// The program of the worked example, as BYTECODE.md section 10 lists it:
///
/// ```text
/// init:  count = 166; done = 0; motor.left.target = 200; motor.right.target = 200
/// onevent motor: if count > 0 then count = count - 1; if count == 0 then motors = 0; done = 1;
///                call leds.top(0,32,0) end end
/// ```
///
/// with `count` and `done` the first two user variables ([`COUNT`], [`DONE`]), the motor targets
/// at 57 and 58, `leds.top` native 35 and its constants in the last three variable words
/// (583..=585).
#[rustfmt::skip]
pub const WORKED_EXAMPLE: [u16; 43] = [
    0x0005, 0xfff0, 0x0005, 0xffff, 0x0022,
    0x304a, 0x1000, 0xa00c, 0x001a, 0x304a, 0x1001, 0x8003, 0x404a,
    0x304a, 0x1000, 0xa00a, 0x0012, 0x1000, 0x4039, 0x1000, 0x403a, 0x1001, 0x404b,
    0x1000, 0x4247, 0x1247, 0x1020, 0x4248, 0x1248, 0x1000, 0x4249, 0x1249, 0xc023,
    0x0000,
    0x10a6, 0x404a, 0x1000, 0x404b, 0x10c8, 0x4039, 0x10c8, 0x403a, 0x0000,
];

/// The address of the worked example's `count`: the playground Thymio's first user variable.
pub const COUNT: u16 = 74;

/// The address of the worked example's `done`.
pub const DONE: u16 = 75;
