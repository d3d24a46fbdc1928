//! A reference interpreter of the Aseba VM's instruction set (BYTECODE.md §3–5), so that the
//! logic of assembled programs can be checked tick by tick without a simulator. The same
//! programs also run on the real VM in the playground tests; this interpreter makes the fast
//! tests exact.

use hpl_aseba::NodeDescription;

/// A reference interpreter of the Aseba VM: variables, stack, the event vector table and every
/// instruction. Natives pop their arguments and do nothing else (the tests read the argument
/// variables instead). It panics on anything the real VM would assert on.
pub struct Vm {
    bytecode: Vec<u16>,
    /// Variable memory.
    pub variables: Vec<i16>,
    native_arity: Vec<usize>,
    stack_size: usize,
    /// Instructions executed by the last event.
    pub executed: usize,
}

impl Vm {
    /// A VM with the node's memory sizes and `bytecode` loaded.
    pub fn new(d: &NodeDescription, bytecode: &[u16]) -> Vm {
        Vm {
            bytecode: bytecode.to_vec(),
            variables: vec![0; usize::from(d.variables_size())],
            native_arity: d.natives().iter().map(|f| f.parameters.len()).collect(),
            stack_size: usize::from(d.stack_size()),
            executed: 0,
        }
    }

    /// Writes variable memory.
    pub fn write(&mut self, at: u16, values: &[i16]) {
        let at = usize::from(at);
        self.variables[at..at + values.len()].copy_from_slice(values);
    }

    /// Reads variable memory from `at` to the next 64 words (or the end).
    pub fn read(&self, at: u16) -> Vec<i16> {
        let at = usize::from(at);
        self.variables[at..(at + 64).min(self.variables.len())].to_vec()
    }

    /// Runs the handler of `event` to its STOP, if there is one.
    pub fn run_event(&mut self, event: u16) {
        let n = usize::from(self.bytecode[0] - 1) / 2;
        let Some(address) = (0..n)
            .find(|i| self.bytecode[1 + 2 * i] == event)
            .map(|i| usize::from(self.bytecode[2 + 2 * i]))
        else {
            return;
        };
        self.run_from(address);
    }

    fn run_from(&mut self, mut pc: usize) {
        let mut stack: Vec<i16> = Vec::new();
        self.executed = 0;
        loop {
            self.executed += 1;
            assert!(
                self.executed < 1000,
                "over the playground's instruction budget"
            );
            assert!(stack.len() <= self.stack_size, "stack overflow");
            let w = self.bytecode[pc];
            let arg = w & 0x0FFF;
            let sext12 = ((w << 4) as i16) >> 4;
            match w >> 12 {
                0x0 => return,
                0x1 => {
                    stack.push(sext12);
                    pc += 1;
                }
                0x2 => {
                    stack.push(self.bytecode[pc + 1] as i16);
                    pc += 2;
                }
                0x3 => {
                    stack.push(self.variables[usize::from(arg)]);
                    pc += 1;
                }
                0x4 => {
                    self.variables[usize::from(arg)] = stack.pop().expect("stack underflow");
                    pc += 1;
                }
                0x5 => {
                    let i = stack.pop().expect("underflow") as u16;
                    assert!(i < self.bytecode[pc + 1], "array index {i} out of bounds");
                    stack.push(self.variables[usize::from(arg + i)]);
                    pc += 2;
                }
                0x6 => {
                    let i = stack.pop().expect("underflow") as u16;
                    let v = stack.pop().expect("underflow");
                    assert!(i < self.bytecode[pc + 1], "array index {i} out of bounds");
                    self.variables[usize::from(arg + i)] = v;
                    pc += 2;
                }
                0x7 => {
                    let a = stack.pop().expect("underflow");
                    stack.push(match arg & 0xFF {
                        0 => a.wrapping_neg(),
                        1 => a.wrapping_abs(),
                        2 => !a,
                        op => panic!("unknown unary op {op}"),
                    });
                    pc += 1;
                }
                0x8 => {
                    let b = stack.pop().expect("underflow");
                    let a = stack.pop().expect("underflow");
                    stack.push(binary(arg & 0xFF, a, b));
                    pc += 1;
                }
                0x9 => {
                    assert_ne!(sext12, 0, "JUMP 0");
                    pc = (pc as isize + sext12 as isize) as usize;
                }
                0xA => {
                    let b = stack.pop().expect("underflow");
                    let a = stack.pop().expect("underflow");
                    assert_eq!(w & 0x0100, 0, "when is not interpreted here");
                    if binary(arg & 0xFF, a, b) != 0 {
                        pc += 2;
                    } else {
                        pc = (pc as isize + self.bytecode[pc + 1] as i16 as isize) as usize;
                    }
                }
                0xB => pc += 3,
                0xC => {
                    for _ in 0..self.native_arity[usize::from(arg)] {
                        let address = stack.pop().expect("underflow") as u16;
                        assert!(usize::from(address) < self.variables.len());
                    }
                    pc += 1;
                }
                0xD => {
                    stack.push((pc + 1) as i16);
                    pc = usize::from(arg);
                }
                0xE => pc = stack.pop().expect("underflow") as u16 as usize,
                _ => panic!("unknown opcode {w:#06x} at {pc}"),
            }
            assert!(pc < self.bytecode.len(), "pc {pc} outside the code");
        }
    }
}

fn binary(op: u16, a: i16, b: i16) -> i16 {
    let (x, y) = (i32::from(a), i32::from(b));
    let r = match op {
        0 => x << y,
        1 => x >> y,
        2 => x + y,
        3 => x - y,
        4 => x * y,
        5 => {
            assert_ne!(y, 0, "division by zero");
            x / y
        }
        6 => {
            assert_ne!(y, 0, "division by zero");
            x % y
        }
        7 => x | y,
        8 => x ^ y,
        9 => x & y,
        10 => i32::from(x == y),
        11 => i32::from(x != y),
        12 => i32::from(x > y),
        13 => i32::from(x >= y),
        14 => i32::from(x < y),
        15 => i32::from(x <= y),
        16 => i32::from(x != 0 || y != 0),
        17 => i32::from(x != 0 && y != 0),
        _ => panic!("unknown binary op {op}"),
    };
    // The VM wraps; the programs tested here are designed never to need it, so an overflow of
    // + - * is a bug worth a panic rather than a silently wrapped value.
    if matches!(op, 2..=4) {
        i16::try_from(r).unwrap_or_else(|_| panic!("16-bit overflow: {a} op{op} {b} = {r}"))
    } else {
        r as i16
    }
}
