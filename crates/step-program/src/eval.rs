//! The tree evaluated directly, on a node's variable memory: what a program of [`crate::tree`]
//! means, independently of both renderings. The tests below run the standalone program (the
//! `.aesl` export's tree) this way and the hosted program's bytecode on the reference VM, on
//! the same steps, and compare them word by word after every tick.

use hpl_aseba::NodeDescription;

use crate::bytecode::BinaryOp;
use crate::tree::{Cond, Expr, Place, Program, STOP_MOTORS, Stmt};

/// A program of the tree running on one node's variable memory.
pub struct Machine<'p> {
    program: &'p Program,
    d: &'p NodeDescription,
    base: u16,
    /// The node's variable memory.
    pub memory: Vec<i16>,
}

enum Flow {
    Next,
    Return,
}

impl<'p> Machine<'p> {
    /// `program` loaded on the node: memory zeroed, then the declared starting values.
    pub fn new(program: &'p Program, d: &'p NodeDescription) -> Machine<'p> {
        let mut m = Machine {
            program,
            d,
            base: d.user_variables_start(),
            memory: vec![0; usize::from(d.variables_size())],
        };
        for decl in &program.declarations {
            assert!(decl.init.is_empty() || decl.init.len() == usize::from(decl.size));
            let at = usize::from(m.base + decl.offset);
            m.memory[at..at + decl.init.len()].copy_from_slice(&decl.init);
        }
        m
    }

    /// Runs the start code.
    pub fn start(&mut self) {
        let init = &self.program.init;
        self.block(init, None);
    }

    /// Runs the handler of the event called `name`, if there is one.
    pub fn event(&mut self, name: &str) {
        if let Some(h) = self.program.handlers.iter().find(|h| h.event == name) {
            self.block(&h.body, None);
        }
    }

    /// The address of a place.
    pub fn address(&self, p: Place) -> usize {
        usize::from(match p {
            Place::Var(o) => self.base + o,
            Place::Node(name, index) => {
                let (a, size) = self.d.variable(name).expect("a node variable");
                let i = index.unwrap_or(0);
                assert!(i < size);
                a + i
            }
        })
    }

    /// Writes words from a place on.
    pub fn write(&mut self, p: Place, values: &[i16]) {
        let at = self.address(p);
        self.memory[at..at + values.len()].copy_from_slice(values);
    }

    fn element(&self, array: u16, index: i16) -> usize {
        let size = self
            .program
            .declarations
            .iter()
            .find(|d| d.offset == array)
            .expect("a declared array")
            .size;
        assert!(
            (0..size as i16).contains(&index),
            "index {index} outside the {size} words at offset {array}"
        );
        usize::from(self.base + array) + index as usize
    }

    fn eval(&self, e: &Expr, arg: Option<Place>) -> i16 {
        match e {
            Expr::Const(v) => *v,
            Expr::Get(p) => self.memory[self.address(*p)],
            Expr::Element(array, index) => self.memory[self.element(*array, self.eval(index, arg))],
            Expr::Abs(x) => self.eval(x, arg).wrapping_abs(),
            Expr::Arg => self.memory[self.address(arg.expect("a subroutine's argument"))],
            Expr::Binary(op, a, b) => {
                let (a, b) = (self.eval(a, arg), self.eval(b, arg));
                match op {
                    BinaryOp::Add => a.wrapping_add(b),
                    BinaryOp::Sub => a.wrapping_sub(b),
                    BinaryOp::Mul => a.wrapping_mul(b),
                    BinaryOp::Div => {
                        assert_ne!(b, 0, "division by zero");
                        a.wrapping_div(b)
                    }
                    BinaryOp::Mod => {
                        assert_ne!(b, 0, "division by zero");
                        a.wrapping_rem(b)
                    }
                    other => panic!("{other:?} is not an arithmetic operator of the tree"),
                }
            }
        }
    }

    fn holds(&self, c: &Cond, arg: Option<Place>) -> bool {
        let (a, b) = (self.eval(&c.lhs, arg), self.eval(&c.rhs, arg));
        match c.op {
            BinaryOp::Eq => a == b,
            BinaryOp::Ne => a != b,
            BinaryOp::Lt => a < b,
            BinaryOp::Le => a <= b,
            BinaryOp::Gt => a > b,
            BinaryOp::Ge => a >= b,
            other => panic!("{other:?} is not a comparison"),
        }
    }

    fn call(&mut self, name: &str) {
        let program = self.program;
        let sub = program.sub(name).expect("a subroutine of the program");
        self.block(&sub.body, sub.arg);
    }

    fn block(&mut self, stmts: &[Stmt], arg: Option<Place>) -> Flow {
        for s in stmts {
            if let Flow::Return = self.stmt(s, arg) {
                return Flow::Return;
            }
        }
        Flow::Next
    }

    fn stmt(&mut self, s: &Stmt, arg: Option<Place>) -> Flow {
        match s {
            Stmt::Note(_) | Stmt::Native { .. } => {}
            Stmt::Set(p, value) => {
                let v = self.eval(value, arg);
                let at = self.address(*p);
                self.memory[at] = v;
            }
            Stmt::SetElement {
                array,
                index,
                value,
            } => {
                let v = self.eval(value, arg);
                let at = self.element(*array, self.eval(index, arg));
                self.memory[at] = v;
            }
            Stmt::Fill { array, values } => self.write(Place::Var(*array), values),
            Stmt::If {
                cond,
                then,
                otherwise,
            } => {
                let branch = if self.holds(cond, arg) {
                    then
                } else {
                    otherwise
                };
                return self.block(branch, arg);
            }
            Stmt::Call { sub, arg: value } => {
                if let Some(value) = value {
                    let v = self.eval(value, arg);
                    let program = self.program;
                    let target = program.sub(sub).and_then(|s| s.arg).expect("an argument");
                    let at = self.address(target);
                    self.memory[at] = v;
                }
                self.call(sub);
            }
            Stmt::Halt(state) => {
                let at = self.address(Place::Var(crate::host::offset::STATE));
                self.memory[at] = *state as i16;
                self.call(STOP_MOTORS);
                return Flow::Return;
            }
            Stmt::Return => return Flow::Return,
        }
        Flow::Next
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bytecode::INIT_EVENT;
    use crate::definition::{self, MOTOR_LEFT, MOTOR_RIGHT};
    use crate::host::{RobotState, offset, rule_words, start_header, table_words};
    use hpl_core::{EnergyRule, Program as Text, RobotProfile, Segment, motion};
    use hpl_robot_testkit::{Vm, playground_description};
    use proptest::prelude::*;

    /// What happens in a run, tick by tick.
    struct Run {
        segments: Vec<Segment>,
        rule: EnergyRule,
        /// The ground readings at each tick (the last one holds after the end).
        ground: Vec<[i16; 2]>,
        /// The tick at which the run is stopped from outside: the host's stop request for the
        /// hosted program, the centre button for the standalone one.
        stop_at: Option<usize>,
    }

    /// The words both programs must agree on: every program variable but the scratch words
    /// (the standalone program passes the edge log's argument in one), and the motor targets.
    fn observed(memory: &[i16], base: u16, d: &NodeDescription, n_steps: usize) -> Vec<i16> {
        let at = |o: u16| usize::from(base + o);
        let mut words = memory[at(0)..at(offset::TMP)].to_vec();
        words.extend_from_slice(&memory[at(offset::TOP)..at(offset::TABLE)]);
        words.extend_from_slice(&memory[at(offset::TABLE)..at(offset::TABLE) + 3 * n_steps]);
        for name in ["motor.left.target", "motor.right.target"] {
            words.push(memory[usize::from(d.variable(name).unwrap().0)]);
        }
        words
    }

    /// Runs the hosted bytecode on the reference VM and the standalone tree directly, on the
    /// same steps and ground, and asserts that they agree after every tick. Returns the ticks
    /// run and the final state.
    fn compare(run: &Run) -> (usize, i16) {
        let d = playground_description();
        let (words, layout) = crate::assemble(&d).unwrap();
        let n = run.segments.len();
        // The hosted program, started as the runner starts it (watchdog off).
        let mut vm = Vm::new(&d, &words);
        vm.run_event(INIT_EVENT);
        vm.write(layout.at(offset::STATE), &[RobotState::Idle as i16]);
        if n > 0 {
            vm.write(layout.at(offset::TABLE), &table_words(&run.segments));
        }
        vm.write(layout.at(offset::WHITE), &rule_words(&run.rule, false));
        vm.write(layout.at(offset::N_EDGES), &[0]);
        vm.write(layout.at(offset::DARK), &[0, 0]);
        vm.write(
            layout.at(offset::STATE),
            &start_header(&run.rule, n as u16, 0),
        );
        // The standalone program, as the `.aesl` file declares and starts it.
        let program = definition::standalone(&run.segments, &run.rule);
        let mut m = Machine::new(&program, &d);
        m.start();

        let base = layout.base;
        let agree = |vm: &Vm, m: &Machine<'_>, when: &str| {
            assert_eq!(
                observed(&vm.variables, base, &d, n),
                observed(&m.memory, base, &d, n),
                "{when}"
            );
        };
        agree(&vm, &m, "at the start");
        let motor = d.local_event("motor").unwrap();
        let ground = d.variable("prox.ground.delta").unwrap().0;
        let state = usize::from(layout.at(offset::STATE));
        let mut after_end = 0;
        let mut tick = 0;
        while after_end < 3 {
            let g = run.ground[tick.min(run.ground.len() - 1)];
            vm.write(ground, &g);
            m.write(Place::Node("prox.ground.delta", Some(0)), &g);
            if run.stop_at == Some(tick) {
                vm.write(layout.at(offset::STATE), &[RobotState::Stopped as i16]);
                m.write(Place::Node("button.center", None), &[1]);
                m.event("button.center");
            }
            vm.run_event(motor);
            m.event("motor");
            agree(&vm, &m, &format!("after tick {tick}"));
            if vm.variables[state] != RobotState::Running as i16 {
                after_end += 1;
                // Stopped, the motors stay at 0 on every tick.
                assert_eq!(m.memory[m.address(MOTOR_LEFT)], 0);
                assert_eq!(m.memory[m.address(MOTOR_RIGHT)], 0);
            }
            tick += 1;
            assert!(tick < 100_000, "the run does not end");
        }
        (tick, vm.variables[state])
    }

    fn segments(text: &str) -> Vec<Segment> {
        let p: Text = text.parse().unwrap();
        motion::segments(&p.symbols, &RobotProfile::default())
    }

    /// White ground with a black band under the left sensor at ticks 100..160 and under the
    /// right one at 300..330.
    fn banded(ticks: usize) -> Vec<[i16; 2]> {
        (0..ticks)
            .map(|t| {
                [
                    if (100..160).contains(&t) { 80 } else { 930 },
                    if (300..330).contains(&t) { 120 } else { 940 },
                ]
            })
            .collect()
    }

    #[test]
    fn both_renderings_agree_on_a_program_with_arcs_rotations_and_edges() {
        let run = Run {
            segments: segments("up forward_right rotate_left down forward_left rotate_right up up"),
            rule: EnergyRule::default(),
            ground: banded(2000),
            stop_at: None,
        };
        let total: u32 = run.segments.iter().map(|s| u32::from(s.ticks)).sum();
        let (ticks, state) = compare(&run);
        assert_eq!(state, RobotState::Done as i16);
        // Each segment lasts its ticks; one more tick finds the table's end.
        assert_eq!(ticks as u32, total + 1 + 2);
    }

    #[test]
    fn both_renderings_agree_when_the_energy_runs_out() {
        let run = Run {
            segments: segments("up up up up up"),
            rule: EnergyRule {
                capacity: 2000,
                ..EnergyRule::default()
            },
            ground: vec![[77, 77]],
            stop_at: None,
        };
        assert_eq!(compare(&run).1, RobotState::OutOfEnergy as i16);
    }

    #[test]
    fn both_renderings_agree_when_stopped_from_outside() {
        let run = Run {
            segments: segments("up rotate_left up"),
            rule: EnergyRule::default(),
            ground: banded(400),
            stop_at: Some(120),
        };
        assert_eq!(compare(&run), (123, RobotState::Stopped as i16));
        // Stopped before the first tick: both show the full energy on the lights.
        for segments in [segments("up"), Vec::new()] {
            let run = Run {
                segments,
                rule: EnergyRule::default(),
                ground: banded(10),
                stop_at: Some(0),
            };
            assert_eq!(compare(&run), (3, RobotState::Stopped as i16));
        }
    }

    #[test]
    fn both_renderings_agree_on_an_empty_table_and_short_steps() {
        for segments in [
            Vec::new(),
            vec![
                Segment {
                    left: 500,
                    right: -500,
                    ticks: 0,
                },
                Segment {
                    left: -7,
                    right: 13,
                    ticks: 1,
                },
            ],
        ] {
            let run = Run {
                segments,
                rule: EnergyRule {
                    capacity: 8000,
                    white: 900,
                    black: 100,
                    dark_extra: 1,
                    cost_per_energy: 32,
                },
                ground: banded(10),
                stop_at: None,
            };
            assert_eq!(compare(&run).1, RobotState::Done as i16);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]

        /// Random tables, rules, ground readings and stops.
        #[test]
        fn both_renderings_agree_on_random_runs(
            table in prop::collection::vec((-500i16..=500, -500i16..=500, 0u16..40), 0..24),
            ground in prop::collection::vec((0i16..1024, 0i16..1024), 1..400),
            capacity in 500i16..16_000,
            dark_extra in 0i16..=3,
            stop_at in prop::option::of(0usize..500),
        ) {
            let segments = table
                .into_iter()
                .map(|(left, right, ticks)| Segment { left, right, ticks })
                .collect();
            let rule = EnergyRule {
                capacity,
                dark_extra,
                ..EnergyRule::default()
            };
            prop_assume!(rule.validate().is_ok());
            let run = Run {
                segments,
                rule,
                ground: ground.into_iter().map(|(a, b)| [a, b]).collect(),
                stop_at,
            };
            compare(&run);
        }
    }
}
