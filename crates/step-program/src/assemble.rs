//! The hosted step program as VM bytecode, for `hpl-robot`'s runner to upload: the blocks of
//! [`crate::definition`] turned into instructions for one node.
//!
//! Addresses, native ids and the `motor` event's id all come from the node's description;
//! the program's variables sit at [`Layout`]'s offsets from the node's first user variable.
//! Every handler runs well under the playground's 1000-instruction budget (about 200
//! instructions per tick).
//!
//! Each statement becomes a fixed, short sequence of instructions: operands are pushed left to
//! right and then combined, a condition is a branch past the code it guards, and an array
//! write pushes the value before the index. Subroutines are written out where they are called
//! (their argument becomes a constant), and an `if` that ends a branch jumps straight to where
//! that branch ends.

use hpl_aseba::NodeDescription;

use crate::bytecode::{Assembler, INIT_EVENT, Instruction::*, Label, UnaryOp};
use crate::definition::{self, variable};
use crate::host::{Layout, RobotState, StepProgramError, offset};
use crate::tree::{Cond, Expr, Place, Stmt, Sub};

/// Assembles the hosted step program for a node: the bytecode words and where its variables
/// are.
///
/// # Errors
/// [`StepProgramError`] when the node lacks a variable, the `motor` event or the LED natives,
/// or when the program does not fit.
pub fn assemble(d: &NodeDescription) -> Result<(Vec<u16>, Layout), StepProgramError> {
    let layout = Layout::for_node(d)?;
    let missing = |what: &'static str, name: &str| StepProgramError::Missing {
        node: d.name().to_owned(),
        what,
        name: name.to_owned(),
    };
    let motor = d
        .local_event("motor")
        .ok_or_else(|| missing("local event", "motor"))?;
    for native in ["leds.top", "leds.circle"] {
        d.native(native)
            .ok_or_else(|| missing("native function", native))?;
    }
    let subs = [definition::log_edge()];
    let mut e = Emitter {
        asm: Assembler::new(),
        d,
        layout: &layout,
        subs: &subs,
        halt: None,
    };
    let top = Frame::default();

    e.asm.event(INIT_EVENT)?;
    e.block(&definition::hosted_init(), None, &top)?;
    e.asm.push(Stop);

    // onevent motor. A stop request is carried out by the robot itself on every tick (motors
    // to 0, LEDs shown), so that it holds even if the host's next message is lost; any state
    // but running or stopped does nothing.
    e.asm.event(motor)?;
    let halt = e.asm.label();
    let show = e.asm.label();
    let end = e.asm.label();
    let not_stopped = e.asm.label();
    e.halt = Some(halt);
    let state = || Expr::Get(Place::Var(offset::STATE));
    e.unless(&state().eq(RobotState::Stopped as i16), not_stopped, &top)?;
    e.asm.push(Jump(halt));
    e.asm.bind(not_stopped)?;
    e.unless(&state().eq(RobotState::Running as i16), end, &top)?;
    e.block(&definition::watchdog(), None, &top)?;
    e.block(&definition::drive(), None, &top)?;
    e.asm.push(Jump(show));
    e.asm.bind(halt)?;
    e.block(&definition::hosted_stop(), None, &top)?;
    e.asm.bind(show)?;
    e.block(&definition::show_energy(), None, &top)?;
    e.asm.bind(end)?;
    e.asm.push(Stop);

    let program = e.asm.assemble_for(d)?;
    Ok((program.into_words(), layout))
}

/// Turns statements into instructions for one node.
struct Emitter<'a> {
    asm: Assembler,
    d: &'a NodeDescription,
    layout: &'a Layout,
    subs: &'a [Sub],
    /// Where [`Stmt::Halt`] jumps: the handler's stop code.
    halt: Option<Label>,
}

/// The subroutine being written out: its argument and where its `return` goes.
#[derive(Default)]
struct Frame<'t> {
    arg: Option<&'t Expr>,
    ret: Option<Label>,
}

impl Emitter<'_> {
    fn address(&self, place: Place) -> Result<u16, StepProgramError> {
        match place {
            Place::Var(o) => Ok(self.layout.at(o)),
            Place::Node(name, index) => {
                let (address, size) =
                    self.d
                        .variable(name)
                        .ok_or_else(|| StepProgramError::Missing {
                            node: self.d.name().to_owned(),
                            what: "variable",
                            name: name.to_owned(),
                        })?;
                let index = index.unwrap_or(0);
                assert!(index < size, "{name}[{index}] is beyond its {size} words");
                Ok(address + index)
            }
        }
    }

    /// The address and size of the program's array at `array`.
    fn array(&self, array: u16) -> (u16, u16) {
        let (_, start, size) = variable(array);
        assert_eq!(start, array, "an array starts at a variable's offset");
        let size = size.unwrap_or(self.layout.max_steps * 3);
        (self.layout.at(array), size)
    }

    fn expr(&mut self, e: &Expr, frame: &Frame<'_>) -> Result<(), StepProgramError> {
        match e {
            Expr::Const(v) => {
                self.asm.constant(*v);
            }
            Expr::Get(p) => {
                let a = self.address(*p)?;
                self.asm.push(Load(a));
            }
            Expr::Element(array, index) => {
                self.expr(index, frame)?;
                let (base, size) = self.array(*array);
                self.asm.push(LoadIndirect { base, size });
            }
            Expr::Abs(x) => {
                self.expr(x, frame)?;
                self.asm.push(Unary(UnaryOp::Abs));
            }
            Expr::Binary(op, a, b) => {
                self.expr(a, frame)?;
                self.expr(b, frame)?;
                self.asm.push(Binary(*op));
            }
            Expr::Arg => {
                let arg = frame
                    .arg
                    .expect("an argument is read only in a subroutine that has one");
                self.expr(arg, &Frame::default())?;
            }
        }
        Ok(())
    }

    /// Branches to `target` unless `cond` holds.
    fn unless(
        &mut self,
        cond: &Cond,
        target: Label,
        frame: &Frame<'_>,
    ) -> Result<(), StepProgramError> {
        self.expr(&cond.lhs, frame)?;
        self.expr(&cond.rhs, frame)?;
        self.asm.push(Branch {
            op: cond.op,
            when: false,
            target,
        });
        Ok(())
    }

    /// Writes `stmts`; `exit`, when given, is where the code after them starts (bound by the
    /// caller), which an `if` at their end jumps to directly.
    fn block(
        &mut self,
        stmts: &[Stmt],
        exit: Option<Label>,
        frame: &Frame<'_>,
    ) -> Result<(), StepProgramError> {
        for (i, s) in stmts.iter().enumerate() {
            let last = i + 1 == stmts.len();
            self.stmt(s, if last { exit } else { None }, frame)?;
        }
        Ok(())
    }

    fn stmt(
        &mut self,
        s: &Stmt,
        exit: Option<Label>,
        frame: &Frame<'_>,
    ) -> Result<(), StepProgramError> {
        match s {
            Stmt::Note(_) => {}
            Stmt::Set(p, value) => {
                self.expr(value, frame)?;
                let a = self.address(*p)?;
                self.asm.push(Store(a));
            }
            Stmt::SetElement {
                array,
                index,
                value,
            } => {
                // The value first, then the index (BYTECODE.md gotcha 4).
                self.expr(value, frame)?;
                self.expr(index, frame)?;
                let (base, size) = self.array(*array);
                self.asm.push(StoreIndirect { base, size });
            }
            Stmt::Fill { array, values } => {
                for (i, v) in values.iter().enumerate() {
                    self.asm.set(self.layout.at(array + i as u16), *v);
                }
            }
            Stmt::If {
                cond,
                then,
                otherwise,
            } => {
                let end = exit.unwrap_or_else(|| self.asm.label());
                if otherwise.is_empty() {
                    self.unless(cond, end, frame)?;
                    self.block(then, Some(end), frame)?;
                } else {
                    let other = self.asm.label();
                    self.unless(cond, other, frame)?;
                    self.block(then, Some(end), frame)?;
                    self.asm.push(Jump(end));
                    self.asm.bind(other)?;
                    self.block(otherwise, Some(end), frame)?;
                }
                if exit.is_none() {
                    self.asm.bind(end)?;
                }
            }
            Stmt::Native { name, args } => {
                let id = self
                    .d
                    .native(name)
                    .ok_or_else(|| StepProgramError::Missing {
                        node: self.d.name().to_owned(),
                        what: "native function",
                        name: (*name).to_owned(),
                    })?;
                let addresses = args
                    .iter()
                    .map(|p| self.address(*p))
                    .collect::<Result<Vec<u16>, _>>()?;
                self.asm.call_native(id, &[], &addresses);
            }
            Stmt::Call { sub, arg } => {
                let subs = self.subs;
                let sub = subs
                    .iter()
                    .find(|s| s.name == *sub)
                    .unwrap_or_else(|| panic!("no subroutine {sub}"));
                let end = self.asm.label();
                let inner = Frame {
                    arg: arg.as_ref(),
                    ret: Some(end),
                };
                self.block(&sub.body, Some(end), &inner)?;
                self.asm.bind(end)?;
            }
            Stmt::Halt(state) => {
                let halt = self
                    .halt
                    .expect("a halt is written in a handler with stop code");
                self.asm.set(self.layout.at(offset::STATE), *state as i16);
                self.asm.push(Jump(halt));
            }
            Stmt::Return => {
                let ret = frame.ret.expect("a return is written in a subroutine");
                self.asm.push(Jump(ret));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::host::{
        Edge, HEADER_WORDS, MAX_STEPS, RobotState, rule_words, start_header, table_words,
    };
    use hpl_core::{EnergyMeter, EnergyRule, RobotProfile, Segment, Symbol, motion};

    fn playground() -> NodeDescription {
        hpl_robot_testkit::playground_description()
    }

    /// The step program's bytecode on the playground Thymio, with the words the host writes
    /// for a fixed program (rule, header, table), against `tests/golden/step-program.txt` at
    /// the top of the workspace (`BLESS=1` writes it anew).
    #[test]
    fn golden_step_program() {
        let d = playground();
        let (words, layout) = assemble(&d).unwrap();
        let profile = RobotProfile::default();
        let program = hpl_core::Program::parse(
            "up forward_right rotate_left down forward_left rotate_right up up",
        )
        .unwrap();
        let segments = motion::segments(&program.symbols, &profile);
        let rule = EnergyRule::default();
        let hex = |ws: &mut dyn Iterator<Item = u16>| {
            let ws: Vec<String> = ws.map(|w| format!("{w:04x}")).collect();
            ws.chunks(16)
                .map(|c| c.join(" "))
                .collect::<Vec<_>>()
                .join("\n")
        };
        let text = format!(
            "layout {layout:?}\nbytecode {} words\n{}\nrule words\n{}\nstart header\n{}\ntable\n{}\n",
            words.len(),
            hex(&mut words.iter().copied()),
            hex(&mut rule_words(&rule, true).into_iter().map(|w| w as u16)),
            hex(&mut start_header(&rule, segments.len() as u16, 60)
                .into_iter()
                .map(|w| w as u16)),
            hex(&mut table_words(&segments).into_iter().map(|w| w as u16)),
        );
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../tests/golden/step-program.txt");
        if std::env::var_os("BLESS").is_some_and(|v| v == "1") {
            std::fs::write(&path, &text).unwrap();
        } else {
            let golden = std::fs::read_to_string(&path)
                .unwrap_or_else(|e| panic!("{}: {e} (BLESS=1 makes it)", path.display()));
            assert_eq!(
                text, golden,
                "the step program differs from its golden file"
            );
        }
    }

    #[test]
    fn the_program_fits_the_playground_thymio() {
        let d = playground();
        let (words, layout) = assemble(&d).unwrap();
        assert_eq!(layout.base, 74);
        assert_eq!(layout.max_steps, MAX_STEPS);
        assert!(
            words.len() < usize::from(d.bytecode_size()),
            "{}",
            words.len()
        );
        assert!(
            layout.at(offset::TABLE) + layout.max_steps * 3 <= d.variables_size(),
            "table overruns memory"
        );
    }

    #[test]
    fn rule_words_match_the_layout() {
        let rule = EnergyRule::default();
        let w = rule_words(&rule, true);
        assert_eq!(
            w.len(),
            usize::from(offset::WATCHDOG_ON - offset::WHITE + 1)
        );
        assert_eq!(w[0], 938);
        assert_eq!(w[1], 861);
        assert_eq!(w[usize::from(offset::WATCHDOG_ON - offset::WHITE)], 1);
        let h = start_header(&rule, 7, 80);
        assert_eq!(h.len(), usize::from(HEADER_WORDS));
        assert_eq!(h[0], RobotState::Running as i16);
        assert_eq!(h[usize::from(offset::ENERGY)], 16_000);
        assert_eq!(h[usize::from(offset::N_STEPS)], 7);
    }

    /// Runs the assembled motor handler in the reference VM interpreter of the test support,
    /// tick by tick, against the Rust energy meter: both must agree exactly.
    #[test]
    fn the_bytecode_agrees_with_the_energy_meter_and_the_table() {
        let d = playground();
        let (words, layout) = assemble(&d).unwrap();
        let profile = RobotProfile::default();
        let program = [Symbol::Up, Symbol::RotateLeft, Symbol::ForwardRight];
        let segments = motion::segments(&program, &profile);
        let rule = EnergyRule::default();
        let mut vm = hpl_robot_testkit::Vm::new(&d, &words);
        vm.run_event(crate::bytecode::INIT_EVENT);
        vm.write(layout.at(offset::TABLE), &table_words(&segments));
        vm.write(layout.at(offset::WHITE), &rule_words(&rule, true));
        vm.write(
            layout.at(offset::STATE),
            &start_header(&rule, segments.len() as u16, 80),
        );
        let mut meter = EnergyMeter::new(rule.clone());
        let motor = d.local_event("motor").unwrap();
        let total: u32 = segments.iter().map(|s| u32::from(s.ticks)).sum();
        let mut ground = [938i16, 938];
        for tick in 0..total {
            // Cross a black band in the middle of the run (ticks 100..160, logged at clocks 101 and
            // 161 because the clock counts from 1).
            ground = if (100..160).contains(&tick) {
                [80, 600]
            } else {
                [930, 940]
            };
            vm.write(layout.ground, &ground);
            vm.write(layout.at(offset::WATCHDOG), &[80]);
            vm.run_event(motor);
            let seg = segments[usize::from(vm.read(layout.at(offset::STEP))[0] as u16) - 1];
            assert_eq!(
                (
                    vm.read(layout.motor_left)[0],
                    vm.read(layout.motor_right)[0]
                ),
                (seg.left, seg.right),
                "tick {tick}"
            );
            meter.tick(seg.left, seg.right, ground);
            assert_eq!(
                i32::from(vm.read(layout.at(offset::ENERGY))[0]),
                meter.energy(),
                "tick {tick}"
            );
        }
        // One more tick ends the table: done, motors off.
        vm.write(layout.ground, &ground);
        vm.run_event(motor);
        assert_eq!(
            vm.read(layout.at(offset::STATE))[0],
            RobotState::Done as i16
        );
        assert_eq!(vm.read(layout.motor_left)[0], 0);
        assert_eq!(vm.read(layout.motor_right)[0], 0);
        assert_eq!(vm.read(layout.at(offset::CLOCK))[0] as u32, total);
        // The black band was logged: left sensor dark at 100, light at 160; right never.
        let n = vm.read(layout.at(offset::N_EDGES))[0];
        let log = vm.read(layout.at(offset::EDGES));
        let edges: Vec<Edge> = (0..n as usize)
            .map(|i| Edge::from_pair(log[2 * i], log[2 * i + 1]))
            .collect();
        assert_eq!(
            edges,
            [
                Edge {
                    clock: 101,
                    sensor: 0,
                    to_dark: true
                },
                Edge {
                    clock: 161,
                    sensor: 0,
                    to_dark: false
                }
            ]
        );
        // The LEDs were shown with the energy left.
        let energy = meter.energy();
        assert_eq!(
            vm.read(layout.at(offset::CIRCLE))[..8],
            rule.circle_leds(energy)
        );
        assert_eq!(
            vm.read(layout.at(offset::TOP))[..3],
            rule.top_colour(energy).rgb()
        );
    }

    /// A reference VM running the step program on the playground Thymio, started on `segments`
    /// with `rule` and a watchdog of `watchdog` ticks (0: off), on white ground.
    struct Started {
        vm: hpl_robot_testkit::Vm,
        layout: Layout,
        motor: u16,
    }

    fn started(segments: &[Segment], rule: &EnergyRule, watchdog: i16) -> Started {
        let d = playground();
        let (words, layout) = assemble(&d).unwrap();
        let mut vm = hpl_robot_testkit::Vm::new(&d, &words);
        vm.run_event(crate::bytecode::INIT_EVENT);
        vm.write(layout.at(offset::TABLE), &table_words(segments));
        vm.write(layout.at(offset::WHITE), &rule_words(rule, watchdog > 0));
        vm.write(
            layout.at(offset::STATE),
            &start_header(rule, segments.len() as u16, watchdog),
        );
        vm.write(layout.ground, &[938, 938]);
        let motor = d.local_event("motor").unwrap();
        Started { vm, layout, motor }
    }

    #[test]
    fn the_watchdog_stops_the_motors_when_not_fed() {
        let segments = motion::segments(&[Symbol::Up; 3], &RobotProfile::default());
        let Started {
            mut vm,
            layout,
            motor,
        } = started(&segments, &EnergyRule::default(), 50);
        for _ in 0..49 {
            vm.run_event(motor);
        }
        assert_eq!(vm.read(layout.motor_left)[0], segments[0].left);
        vm.run_event(motor);
        assert_eq!(
            vm.read(layout.at(offset::STATE))[0],
            RobotState::HostLost as i16
        );
        assert_eq!(vm.read(layout.motor_left)[0], 0);
        assert_eq!(vm.read(layout.motor_right)[0], 0);
    }

    #[test]
    fn a_stop_request_zeroes_the_motors_on_every_tick() {
        let segments = motion::segments(&[Symbol::Up; 3], &RobotProfile::default());
        let Started {
            mut vm,
            layout,
            motor,
        } = started(&segments, &EnergyRule::default(), 60);
        for _ in 0..10 {
            vm.run_event(motor);
        }
        assert_eq!(vm.read(layout.motor_left)[0], segments[0].left);
        // The host's one message: state = stopped. Even if something sets the motors again
        // (or the host's own zeroing never arrives), the next tick zeroes them.
        vm.write(layout.at(offset::STATE), &[RobotState::Stopped as i16]);
        for _ in 0..3 {
            vm.write(layout.motor_left, &[150, 150]);
            vm.run_event(motor);
            assert_eq!(vm.read(layout.motor_left)[..2], [0, 0]);
        }
        assert_eq!(
            vm.read(layout.at(offset::STATE))[0],
            RobotState::Stopped as i16
        );
    }

    #[test]
    fn running_out_of_energy_stops_the_robot() {
        let segments = motion::segments(&[Symbol::Up; 20], &RobotProfile::default());
        let rule = EnergyRule {
            capacity: 2000,
            ..EnergyRule::default()
        };
        let Started {
            mut vm,
            layout,
            motor,
        } = started(&segments, &rule, 0);
        vm.write(layout.ground, &[77, 77]);
        let mut ticks = 0;
        while vm.read(layout.at(offset::STATE))[0] == RobotState::Running as i16 {
            vm.run_event(motor);
            ticks += 1;
            assert!(ticks < 10_000);
        }
        assert_eq!(
            vm.read(layout.at(offset::STATE))[0],
            RobotState::OutOfEnergy as i16
        );
        assert_eq!(vm.read(layout.at(offset::ENERGY))[0], 0);
        assert_eq!(vm.read(layout.motor_left)[0], 0);
        // 2000 energy at 1600 cost (25 travel × 64) per tick and 64 per unit: 25 per tick.
        assert_eq!(ticks, 80);
        assert_eq!(vm.read(layout.at(offset::CIRCLE))[..8], [0; 8]);
        assert_eq!(vm.read(layout.at(offset::TOP))[..3], [32, 0, 0]);
    }
}
