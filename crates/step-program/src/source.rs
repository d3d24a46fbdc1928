//! A program of [`crate::tree`] as Aseba source text: the code that runs at the start, the
//! subroutines and the event handlers (the `.aesl` export, [`crate::aesl`], adds the
//! declarations and the comments around them).
//!
//! The text is written as a person would write it: one statement per line, indented with
//! tabs, `elseif` for an `else` that holds only an `if`, no parentheses the operators' order
//! does not need, `x` for `x + 0`, `x - 1` for `x + -1`, and `v + …` for a sum that ends with
//! the variable `v`. A subroutine's argument is written to its variable before `callsub`.

use std::fmt::Write as _;

use crate::bytecode::BinaryOp;
use crate::definition::variable;
use crate::tree::{Cond, Expr, Place, Program, STOP_MOTORS, Stmt};

/// The code of `program`: the start code, the subroutines and the event handlers.
///
/// # Panics
/// If a statement calls a subroutine the program does not have.
pub fn code(program: &Program) -> String {
    let mut w = Writer {
        program,
        arg: None,
        out: String::new(),
    };
    let _ = writeln!(w.out, "# ---- {} ----", program.init_about);
    w.block(&program.init, 0);
    for sub in &program.subs {
        let _ = write!(w.out, "\n# {}\nsub {}\n", sub.about, sub.name);
        w.arg = sub.arg;
        w.block(&sub.body, 1);
        w.arg = None;
    }
    w.out.push_str("\n# ---- Events ----\n");
    for (i, h) in program.handlers.iter().enumerate() {
        if i > 0 {
            w.out.push('\n');
        }
        let _ = write!(w.out, "# {}\nonevent {}\n", h.about, h.event);
        w.block(&h.body, 1);
    }
    w.out
}

/// A variable word's name in the source: `clock`, `scratch[1]`, `prox.ground.delta[0]`.
pub fn place(p: Place) -> String {
    match p {
        Place::Var(o) => {
            let (name, start, size) = variable(o);
            if size == Some(1) {
                name.to_owned()
            } else {
                format!("{name}[{}]", o - start)
            }
        }
        Place::Node(name, None) => name.to_owned(),
        Place::Node(name, Some(i)) => format!("{name}[{i}]"),
    }
}

struct Writer<'p> {
    program: &'p Program,
    /// The argument variable of the subroutine being written.
    arg: Option<Place>,
    out: String,
}

/// How tightly an operator binds (Aseba's order: `* / %` before `+ -`).
fn precedence(op: BinaryOp) -> u8 {
    match op {
        BinaryOp::Add | BinaryOp::Sub => 5,
        BinaryOp::Mul | BinaryOp::Div | BinaryOp::Mod => 6,
        other => unreachable!("{other:?} is not an arithmetic operator of the tree"),
    }
}

fn symbol(op: BinaryOp) -> &'static str {
    match op {
        BinaryOp::Add => "+",
        BinaryOp::Sub => "-",
        BinaryOp::Mul => "*",
        BinaryOp::Div => "/",
        BinaryOp::Mod => "%",
        BinaryOp::Eq => "==",
        BinaryOp::Ne => "!=",
        BinaryOp::Lt => "<",
        BinaryOp::Le => "<=",
        BinaryOp::Gt => ">",
        BinaryOp::Ge => ">=",
        other => unreachable!("{other:?} is not an operator of the tree"),
    }
}

/// Precedence of an atom (a constant, a variable, a call-like form).
const ATOM: u8 = u8::MAX;

impl Writer<'_> {
    fn line(&mut self, depth: usize, text: &str) {
        for _ in 0..depth {
            self.out.push('\t');
        }
        self.out.push_str(text);
        self.out.push('\n');
    }

    /// The text of an expression and its precedence.
    fn expr(&self, e: &Expr) -> (String, u8) {
        match e {
            Expr::Const(v) => (v.to_string(), ATOM),
            Expr::Get(p) => (place(*p), ATOM),
            Expr::Element(array, index) => {
                let (name, _, _) = variable(*array);
                (format!("{name}[{}]", self.expr(index).0), ATOM)
            }
            Expr::Abs(x) => (format!("abs({})", self.expr(x).0), ATOM),
            Expr::Arg => (
                place(
                    self.arg
                        .expect("an argument is read only in a subroutine that has one"),
                ),
                ATOM,
            ),
            Expr::Binary(BinaryOp::Add, a, b) => match (&**a, &**b) {
                (a, Expr::Const(0)) => self.expr(a),
                (a, Expr::Const(k)) if *k < 0 && *k != i16::MIN => {
                    self.binary(BinaryOp::Sub, a, &Expr::Const(-k))
                }
                (a @ (Expr::Binary(..) | Expr::Abs(_) | Expr::Element(..)), v @ Expr::Get(_)) => {
                    self.binary(BinaryOp::Add, v, a)
                }
                (a, b) => self.binary(BinaryOp::Add, a, b),
            },
            Expr::Binary(op, a, b) => self.binary(*op, a, b),
        }
    }

    fn binary(&self, op: BinaryOp, a: &Expr, b: &Expr) -> (String, u8) {
        let p = precedence(op);
        let (left, lp) = self.expr(a);
        let (right, rp) = self.expr(b);
        let left = if lp < p { format!("({left})") } else { left };
        let right = if rp <= p { format!("({right})") } else { right };
        (format!("{left} {} {right}", symbol(op)), p)
    }

    fn cond(&self, c: &Cond) -> String {
        format!(
            "{} {} {}",
            self.expr(&c.lhs).0,
            symbol(c.op),
            self.expr(&c.rhs).0
        )
    }

    fn block(&mut self, stmts: &[Stmt], depth: usize) {
        for s in stmts {
            self.stmt(s, depth);
        }
    }

    fn stmt(&mut self, s: &Stmt, depth: usize) {
        match s {
            Stmt::Note(text) => self.line(depth, &format!("# {text}")),
            Stmt::Set(p, value) => {
                let text = format!("{} = {}", place(*p), self.expr(value).0);
                self.line(depth, &text);
            }
            Stmt::SetElement {
                array,
                index,
                value,
            } => {
                let (name, _, _) = variable(*array);
                let text = format!("{name}[{}] = {}", self.expr(index).0, self.expr(value).0);
                self.line(depth, &text);
            }
            Stmt::Fill { array, values } => {
                let (name, _, _) = variable(*array);
                let values: Vec<String> = values.iter().map(i16::to_string).collect();
                self.line(depth, &format!("{name} = [{}]", values.join(", ")));
            }
            Stmt::If {
                cond,
                then,
                otherwise,
            } => {
                let text = format!("if {} then", self.cond(cond));
                self.line(depth, &text);
                self.block(then, depth + 1);
                let mut otherwise = otherwise;
                // An else that holds only an if is an elseif.
                while let [
                    Stmt::If {
                        cond,
                        then,
                        otherwise: rest,
                    },
                ] = otherwise.as_slice()
                {
                    let text = format!("elseif {} then", self.cond(cond));
                    self.line(depth, &text);
                    self.block(then, depth + 1);
                    otherwise = rest;
                }
                if !otherwise.is_empty() {
                    self.line(depth, "else");
                    self.block(otherwise, depth + 1);
                }
                self.line(depth, "end");
            }
            Stmt::Native { name, args } => {
                let args: Vec<String> = args.iter().map(|p| place(*p)).collect();
                self.line(depth, &format!("call {name}({})", args.join(", ")));
            }
            Stmt::Call { sub, arg } => {
                let program = self.program;
                let target = program
                    .sub(sub)
                    .unwrap_or_else(|| panic!("no subroutine {sub}"));
                if let (Some(value), Some(p)) = (arg, target.arg) {
                    let text = format!("{} = {}", place(p), self.expr(value).0);
                    self.line(depth, &text);
                }
                self.line(depth, &format!("callsub {sub}"));
            }
            Stmt::Halt(state) => {
                let text = format!(
                    "{} = {}",
                    place(Place::Var(crate::host::offset::STATE)),
                    *state as i16
                );
                self.line(depth, &text);
                self.line(depth, &format!("callsub {STOP_MOTORS}"));
                self.line(depth, "return");
            }
            Stmt::Return => self.line(depth, "return"),
        }
    }
}
