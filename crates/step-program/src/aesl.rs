//! Export of a step table as an Aseba Studio program (`.aesl`) that runs on the robot by
//! itself, without a computer.
//!
//! [`export`] writes the standalone form of the step program ([`definition::standalone`]) in
//! the Aseba language: the step table ([`Segment`]s from [`hpl_core::motion`]), timed by the
//! robot's 100 Hz `motor` event, the energy rule of [`hpl_core::energy`] in the same integer
//! arithmetic, the energy on the LEDs, and the ground-edge log. A teacher opens the file in
//! Aseba Studio (or loads it with `asebamassloader`) and the robot drives the program at once;
//! hpl is not needed on that computer. [`source`] gives the Aseba source alone.
//!
//! # Design choices
//!
//! - **The same variables in the same order as the hosted program.** The Aseba compiler gives
//!   user variables consecutive addresses from the node's first free one, in declaration order.
//!   The exported program declares its variables in the order of [`offset`], with the
//!   table last, so a host (a test, or `hpl` later) reads `state`, `energy`, the LED arguments
//!   and the edge log at `description.user_variables_start() + offset::…`, exactly as for the
//!   hosted program. The table holds `3 · N` words for `N` steps (not [`MAX_STEPS`]), so
//!   nothing after it is relied on.
//! - **The table is constant data in the program** (`var steps[3N] = [...]`, one commented line
//!   per step), and the rule's constants are initialised variables: a teacher can read them,
//!   and change a speed or the energy by hand. The Aseba compiler turns the initialiser into
//!   one immediate and one store per word, so the init event executes about `6 N + 55`
//!   instructions (counted from the compiler's code templates): within the playground's budget
//!   of 1000 per event for the largest table of [`MAX_STEPS`] steps (the real Thymio's
//!   firmware lets an event finish instead of killing it). The `motor` handler executes at most
//!   about 210 instructions per tick, like the hosted one.
//! - **Behaviour as the hosted program, tick by tick** (both are built from the same blocks of
//!   [`definition`]): the next segment starts in the tick after the last one ended (both motor
//!   targets at once), energy is accounted in that same tick from the current targets and
//!   `prox.ground.delta`, and stopping (end of the table, zero energy) writes 0 to both motor
//!   targets. Differences: there is no host, so there is no watchdog (`watchdog_on` is 0 and the
//!   word is kept only for the layout); the program starts in the init event; the centre button
//!   stops it (state [`RobotState::Stopped`], motors 0) and the forward button starts it again
//!   from the first step with full energy (the playground fires button events only on mouse
//!   clicks, so the simulator tests cannot press them; the handlers are compiled there but not
//!   run). The init event does not show the LEDs: the first `motor` tick, 10 ms later, does.
//!   As in the hosted program, a segment of 0 ticks lasts one tick, and durations beyond
//!   `i16::MAX` ticks are cut to it ([`table_words`](crate::host::table_words)).
//! - **Aseba compiler pitfalls avoided.** `step` is a keyword (the counter is `current_step`);
//!   `abs` is a unary operator, written `abs(x)`; the compiler turns a division by a constant
//!   power of two into an arithmetic shift, which rounds negative values down where C division
//!   truncates. The two such divisions here divide values that are never negative
//!   (`abs(l) + abs(r)`), or whose rounding the clamp to 0..=16 hides (the mean of the ground
//!   readings: at or below 0 the darkness is 16 either way). Every native is called with
//!   variables, so the compiler needs no temporaries. Values stay far from the range
//!   −24576..−20481 that the VM's when-flag walk can corrupt (BYTECODE.md gotcha 1).
//! - **The file format is Aseba Studio's** (`MainWindow::saveFile`): `<!DOCTYPE aesl-source>`,
//!   a `network` root holding the (empty) event and constant lists, `<keywords flag="true"/>`
//!   and one `<node nodeId="1" name="thymio-II">` whose only child is the source text, with
//!   `&`, `<` and `>` escaped. `asebamassloader` reads the text with
//!   `element.firstChild().toText()`, so the source is one text node (no CDATA, no comments
//!   inside the element).
//! - **Plain words for teachers.** The source starts with a comment holding the program text
//!   and a paragraph on what the robot does; each step of the table is commented with its
//!   symbol, wheel speeds and duration.
//!
//! [`RobotState::Stopped`]: crate::host::RobotState::Stopped

use std::fmt::Write as _;

use hpl_core::motion::MAX_MOTOR_UNITS;
use hpl_core::{EnergyMeter, EnergyRule, Program, Segment};

use crate::definition;
use crate::host::{MAX_STEPS, offset};
use crate::tree;

/// The node name Aseba Studio uses for a Thymio II.
pub const NODE_NAME: &str = "thymio-II";

/// Why a program cannot be exported.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum AeslError {
    /// The table is longer than the robot's memory and event budget allow.
    #[error("the program has {steps} steps; a program on the robot holds at most {max}")]
    TooManySteps {
        /// Steps in the program.
        steps: usize,
        /// The most the robot holds ([`MAX_STEPS`]).
        max: u16,
    },
    /// A motor target beyond the Thymio's ±500.
    #[error("step {step} asks for wheel speeds {left}, {right}; the Thymio accepts -{max}..={max}")]
    SpeedOutOfRange {
        /// The step (1 = the first).
        step: usize,
        /// Its left motor target.
        left: i16,
        /// Its right motor target.
        right: i16,
        /// The limit.
        max: i32,
    },
    /// The energy rule does not fit the robot's 16-bit arithmetic.
    #[error("invalid energy rule: {0}")]
    InvalidRule(String),
}

/// The `.aesl` file (Aseba Studio's XML) of a program that drives `segments` on a Thymio II by
/// itself, with the energy rule `rule`. `program_text` (for example `"up up rotate_left"`) goes
/// into the comment at the top of the source.
///
/// # Errors
/// [`AeslError::TooManySteps`] beyond [`MAX_STEPS`] segments,
/// [`AeslError::SpeedOutOfRange`] for a motor target beyond ±500, and
/// [`AeslError::InvalidRule`] when [`EnergyRule::validate`] refuses the rule.
pub fn export(
    segments: &[Segment],
    rule: &EnergyRule,
    program_text: &str,
) -> Result<String, AeslError> {
    let source = source(segments, rule, program_text)?;
    Ok(document(&source))
}

/// The Aseba-language source that [`export`] wraps in the `.aesl` file.
///
/// # Errors
/// As [`export`].
pub fn source(
    segments: &[Segment],
    rule: &EnergyRule,
    program_text: &str,
) -> Result<String, AeslError> {
    if segments.len() > usize::from(MAX_STEPS) {
        return Err(AeslError::TooManySteps {
            steps: segments.len(),
            max: MAX_STEPS,
        });
    }
    for (i, s) in segments.iter().enumerate() {
        if i32::from(s.left).abs() > MAX_MOTOR_UNITS || i32::from(s.right).abs() > MAX_MOTOR_UNITS {
            return Err(AeslError::SpeedOutOfRange {
                step: i + 1,
                left: s.left,
                right: s.right,
                max: MAX_MOTOR_UNITS,
            });
        }
    }
    rule.validate().map_err(AeslError::InvalidRule)?;

    let program = definition::standalone(segments, rule);
    let mut out = String::new();
    header(&mut out, segments, rule, program_text);
    declarations(&mut out, &program, segments, program_text);
    out.push_str(&crate::source::code(&program));
    Ok(out)
}

/// Escapes text for an XML text node or attribute, and drops the characters XML 1.0 forbids.
fn escape_xml(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\t' | '\n' => out.push(c),
            c if (c as u32) < 0x20 || c == '\u{FFFE}' || c == '\u{FFFF}' => {}
            c => out.push(c),
        }
    }
    out
}

/// The `.aesl` document around one Thymio's source, as Aseba Studio writes it.
fn document(source: &str) -> String {
    format!(
        "<!DOCTYPE aesl-source>\n<network>\n\n\n<!--list of global events-->\n\n\n\
         <!--list of constants-->\n\n\n<!--show keywords state-->\n<keywords flag=\"true\"/>\n\n\n\
         <!--node {NODE_NAME}-->\n<node nodeId=\"1\" name=\"{NODE_NAME}\">{}</node>\n\n\n</network>\n",
        escape_xml(source)
    )
}

/// One line of user text, safe inside an Aseba `#` comment.
fn comment_safe(line: &str) -> String {
    line.chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect::<String>()
        .trim_end()
        .to_owned()
}

fn seconds(ticks: u32) -> String {
    format!("{:.2}", f64::from(ticks) / 100.0)
}

/// The comment at the top: the program and, in plain words, what the robot will do.
fn header(out: &mut String, segments: &[Segment], rule: &EnergyRule, program_text: &str) {
    let n = segments.len();
    let ticks: u32 = segments.iter().map(|s| u32::from(s.ticks)).sum();
    // The energy the program uses on white paper, as the robot counts it.
    let mut meter = EnergyMeter::new(rule.clone());
    let mut white_ticks = 0u32;
    'run: for s in segments {
        for _ in 0..s.ticks {
            meter.tick(s.left, s.right, [rule.white, rule.white]);
            white_ticks += 1;
            if meter.is_empty() {
                break 'run;
            }
        }
    }
    let dearer = match rule.dark_extra {
        0 => "the same on black ground as on white".to_owned(),
        1 => "twice as much on black ground as on white".to_owned(),
        k => format!("{} times as much on black ground as on white", k + 1),
    };
    let on_white = if meter.is_empty() {
        format!(
            "On white paper the energy runs out after about {} seconds, before the end.",
            seconds(white_ticks)
        )
    } else {
        format!(
            "On white paper the program uses about {} of the {} units.",
            meter.used(),
            rule.capacity
        )
    };

    out.push_str(
        "# HPL program for the Thymio II, written by hpl (handwriting programming language).\n#\n",
    );
    let lines: Vec<String> = program_text.lines().map(comment_safe).collect();
    match lines.as_slice() {
        [] => out.push_str("# Program: (empty)\n"),
        [one] => {
            let _ = writeln!(out, "# Program: {one}");
        }
        many => {
            out.push_str("# Program:\n");
            for l in many {
                let _ = writeln!(out, "#   {l}");
            }
        }
    }
    if let Ok(p) = Program::parse(program_text)
        && !p.symbols.is_empty()
    {
        let _ = writeln!(out, "# Arrows:  {}", p.to_arrows());
    }
    if n == 0 {
        out.push_str(
            "#\n# What it does: nothing; the program has no steps. The robot stays where it is.\n\n",
        );
        return;
    }
    let what = format!(
        "What it does: as soon as the program is loaded, the robot drives its {n} step{s} by \
         itself, one after the other, in about {secs:.1} seconds, and then stops. Driving uses \
         energy, {dearer}. The robot starts with {cap} units of energy; the ring of lights \
         shows what is left (one light per eighth) and the top light is green above half, \
         yellow above a fifth, then red. When the energy runs out the robot stops where it is. \
         {on_white} Press the centre button to stop the robot. Press the forward button to \
         start the program again from the beginning with full energy.",
        s = if n == 1 { "" } else { "s" },
        secs = f64::from(ticks) / 100.0,
        cap = rule.capacity,
    );
    out.push_str("#\n");
    wrap_comment(out, &what);
    out.push_str("#\n");
    wrap_comment(
        out,
        "Units: wheel speeds in motor units (200 is about 6.6 cm/s), durations in ticks of the \
         100 Hz motor event (100 ticks = 1 second).",
    );
    out.push('\n');
}

/// Writes `text` as `#` comment lines of at most about 90 characters.
fn wrap_comment(out: &mut String, text: &str) {
    let mut line = String::from("#");
    for word in text.split_whitespace() {
        if line.len() + 1 + word.len() > 90 && line.len() > 1 {
            out.push_str(&line);
            out.push('\n');
            line = String::from("#");
        }
        line.push(' ');
        line.push_str(word);
    }
    out.push_str(&line);
    out.push('\n');
}

/// The variables, in the order of [`offset`], and the step table.
fn declarations(
    out: &mut String,
    program: &tree::Program,
    segments: &[Segment],
    program_text: &str,
) {
    let (table, rest) = program
        .declarations
        .split_last()
        .expect("the program has variables");
    debug_assert_eq!(table.offset, offset::TABLE);
    let lines: Vec<(String, &str)> = rest
        .iter()
        .map(|d| {
            let (name, _, _) = definition::variable(d.offset);
            let mut decl = format!("var {name}");
            if d.size > 1 {
                let _ = write!(decl, "[{}]", d.size);
            }
            if let [v] = d.init.as_slice() {
                let _ = write!(decl, " = {v}");
            }
            (decl, d.about.as_str())
        })
        .collect();
    out.push_str("# ---- Variables ----\n");
    let width = lines.iter().map(|(d, _)| d.len()).max().unwrap_or(0);
    for (decl, about) in &lines {
        let _ = writeln!(out, "{decl:width$}  # {about}");
    }

    // The step table: (left, right, ticks) per step, one commented line each, with the
    // step's symbol when the program text names one per step.
    let n = segments.len();
    if n == 0 {
        out.push_str("var steps[3] = [0, 0, 0]  # no steps: the program has nothing to drive\n\n");
        return;
    }
    let names: Option<Vec<&'static str>> = Program::parse(program_text)
        .ok()
        .filter(|p| p.symbols.len() == n)
        .map(|p| p.symbols.iter().map(|s| s.id()).collect());
    let _ = writeln!(
        out,
        "\n# The steps: left wheel speed, right wheel speed, duration in ticks.\nvar steps[{}] = [",
        table.size
    );
    for (i, t) in table.init.chunks(3).enumerate() {
        let sep = if i + 1 == n { " " } else { "," };
        let name = names
            .as_ref()
            .map_or(String::new(), |n| format!(" {}", n[i]));
        let _ = writeln!(
            out,
            "\t{}, {}, {}{sep}  # step {}{name}: {} s",
            t[0],
            t[1],
            t[2],
            i + 1,
            seconds(t[2] as u32)
        );
    }
    out.push_str("]\n\n");
}

#[cfg(test)]
mod tests {
    use super::*;
    use hpl_core::{RobotProfile, Symbol, motion};

    /// A small well-formedness check of the XML that `export` writes: balanced elements under
    /// one root, valid entities, quoted attributes, and comments without `--`. Returns the root
    /// element's name and the unescaped text of each `node` element.
    fn check_xml(doc: &str) -> Result<(String, Vec<String>), String> {
        let body = doc
            .strip_prefix("<!DOCTYPE aesl-source>")
            .ok_or("no aesl-source doctype")?;
        let mut stack: Vec<String> = Vec::new();
        let mut root = None;
        let mut nodes = Vec::new();
        let mut text = String::new();
        let mut rest = body;
        while !rest.is_empty() {
            if let Some(after) = rest.strip_prefix("<!--") {
                let end = after.find("-->").ok_or("unterminated comment")?;
                if after[..end].contains("--") {
                    return Err("`--` inside a comment".into());
                }
                rest = &after[end + 3..];
            } else if let Some(after) = rest.strip_prefix("</") {
                let end = after.find('>').ok_or("unterminated end tag")?;
                let name = after[..end].trim();
                let open = stack.pop().ok_or(format!("</{name}> closes nothing"))?;
                if open != name {
                    return Err(format!("</{name}> closes <{open}>"));
                }
                if name == "node" {
                    nodes.push(unescape(&text)?);
                }
                rest = &after[end + 1..];
            } else if let Some(after) = rest.strip_prefix('<') {
                let end = after.find('>').ok_or("unterminated tag")?;
                let mut tag = &after[..end];
                let empty = tag.ends_with('/');
                if empty {
                    tag = &tag[..tag.len() - 1];
                }
                let name_end = tag.find(char::is_whitespace).unwrap_or(tag.len());
                let name = &tag[..name_end];
                if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric()) {
                    return Err(format!("bad element name {name:?}"));
                }
                let mut attrs = tag[name_end..].trim();
                while !attrs.is_empty() {
                    let eq = attrs
                        .find("=\"")
                        .ok_or(format!("bad attribute in <{tag}>"))?;
                    let close = attrs[eq + 2..]
                        .find('"')
                        .ok_or(format!("unterminated attribute in <{tag}>"))?;
                    let value = &attrs[eq + 2..eq + 2 + close];
                    if value.contains('<') {
                        return Err(format!("`<` in an attribute of <{tag}>"));
                    }
                    unescape(value)?;
                    attrs = attrs[eq + 3 + close..].trim_start();
                }
                if stack.is_empty() {
                    if root.is_some() {
                        return Err("two root elements".into());
                    }
                    root = Some(name.to_owned());
                }
                if !empty {
                    stack.push(name.to_owned());
                }
                text.clear();
                rest = &after[end + 1..];
            } else {
                let end = rest.find('<').unwrap_or(rest.len());
                let chunk = &rest[..end];
                if stack.is_empty() && !chunk.trim().is_empty() {
                    return Err(format!("text outside the root: {chunk:?}"));
                }
                text.push_str(chunk);
                rest = &rest[end..];
            }
        }
        if let Some(open) = stack.pop() {
            return Err(format!("<{open}> is not closed"));
        }
        Ok((root.ok_or("no root element")?, nodes))
    }

    fn unescape(text: &str) -> Result<String, String> {
        let mut out = String::new();
        let mut rest = text;
        while let Some(i) = rest.find('&') {
            out.push_str(&rest[..i]);
            let end = rest[i..].find(';').ok_or("unterminated entity")?;
            out.push(match &rest[i + 1..i + end] {
                "amp" => '&',
                "lt" => '<',
                "gt" => '>',
                "quot" => '"',
                "apos" => '\'',
                other => return Err(format!("unknown entity &{other};")),
            });
            rest = &rest[i + end + 1..];
        }
        if rest.contains('>') {
            return Err("unescaped `>`".into());
        }
        out.push_str(rest);
        Ok(out)
    }

    fn program(text: &str) -> (Vec<Segment>, String) {
        let p: Program = text.parse().unwrap();
        (
            motion::segments(&p.symbols, &RobotProfile::default()),
            p.to_string(),
        )
    }

    #[test]
    fn the_file_is_well_formed_and_holds_the_escaped_source() {
        let (segments, text) = program("up forward_left rotate_right down");
        let rule = EnergyRule::default();
        let doc = export(&segments, &rule, &text).unwrap();
        let (root, nodes) = check_xml(&doc).unwrap_or_else(|e| panic!("{e}\n{doc}"));
        assert_eq!(root, "network");
        assert_eq!(nodes, [source(&segments, &rule, &text).unwrap()]);
        assert!(doc.contains("<keywords flag=\"true\"/>"));
        assert!(doc.contains("<node nodeId=\"1\" name=\"thymio-II\"># HPL program"));
        // The comparisons of the source are escaped.
        assert!(nodes[0].contains("if n_edges < 32 then"));
        assert!(doc.contains("if n_edges &lt; 32 then"));
        assert!(!doc.contains("n_edges < 32"));
        assert!(doc.contains("prox.ground.delta[0] &gt; light_above"));
    }

    #[test]
    fn program_text_is_escaped_and_kept_on_comment_lines() {
        let (segments, _) = program("up");
        let text = "up <b> & \"x\"\u{7}\nsecond\tline\r\n]]>";
        let doc = export(&segments, &EnergyRule::default(), text).unwrap();
        let (_, nodes) = check_xml(&doc).unwrap_or_else(|e| panic!("{e}\n{doc}"));
        let src = &nodes[0];
        assert!(src.contains("#   up <b> & \"x\"\n"), "{src}");
        assert!(src.contains("#   second line\n"), "{src}");
        assert!(src.contains("#   ]]>\n"), "{src}");
        assert!(doc.contains("up &lt;b&gt; &amp; &quot;x&quot;"));
        assert!(!doc.contains('\u{7}') && !doc.contains('\r'));
        // Every line of the header is a comment, up to the first declaration.
        for line in src
            .lines()
            .take_while(|l| !l.starts_with("# ---- Variables"))
        {
            assert!(line.is_empty() || line.starts_with('#'), "{line:?}");
        }
    }

    #[test]
    fn the_table_values_appear_with_their_steps() {
        let (segments, text) = program("up rotate_left forward_right down");
        let src = source(&segments, &EnergyRule::default(), &text).unwrap();
        assert!(src.contains("var n_steps = 4 "), "{src}");
        assert!(src.contains("var steps[12] = [\n"), "{src}");
        let names = ["up", "rotate_left", "forward_right", "down"];
        for (i, s) in segments.iter().enumerate() {
            let line = format!("\t{}, {}, {}", s.left, s.right, s.ticks);
            let at = src
                .find(&line)
                .unwrap_or_else(|| panic!("{line:?} in\n{src}"));
            let rest = &src[at + line.len()..];
            let comment = format!("  # step {} {}: ", i + 1, names[i]);
            assert!(
                rest.split('\n').next().unwrap().contains(&comment),
                "{rest}"
            );
        }
        // The last element has no trailing comma; the array is closed.
        let s = segments[3];
        assert!(src.contains(&format!(
            "\t{}, {}, {}   # step 4",
            s.left, s.right, s.ticks
        )));
        assert!(src.contains("\n]\n"));
        assert!(src.contains("# Arrows:  "));
    }

    /// The header's comment lines as one line of words.
    fn prose(src: &str) -> String {
        let words: Vec<&str> = src
            .lines()
            .take_while(|l| l.starts_with('#') || l.is_empty())
            .flat_map(|l| l.trim_start_matches('#').split_whitespace())
            .collect();
        words.join(" ")
    }

    #[test]
    fn the_rule_constants_appear() {
        let (segments, text) = program("up up");
        let rule = EnergyRule::default();
        let src = source(&segments, &rule, &text).unwrap();
        for needle in [
            "var ground_white = 938 ",
            "var ground_range = 861 ",
            "var dark_extra = 3 ",
            "var cost_per_energy = 64 ",
            "var energy_eighth = 2000 ",
            "var green_above = 8000 ",
            "var yellow_above = 3200 ",
            "var watchdog_on = 0 ",
            "\tenergy = 16000\n",
        ] {
            assert!(src.contains(needle), "{needle:?} in\n{src}");
        }
        assert!(prose(&src).contains("4 times as much on black ground as on white"));
        let other = EnergyRule {
            capacity: 8000,
            white: 900,
            black: 100,
            dark_extra: 1,
            cost_per_energy: 32,
        };
        let src = source(&segments, &other, &text).unwrap();
        let words = crate::host::rule_words(&other, false);
        for needle in [
            "var ground_white = 900 ".to_owned(),
            "var ground_range = 800 ".to_owned(),
            "var dark_extra = 1 ".to_owned(),
            "var cost_per_energy = 32 ".to_owned(),
            format!("var energy_eighth = {} ", other.capacity_eighth()),
            format!("var green_above = {} ", other.green_above()),
            format!("var yellow_above = {} ", other.yellow_above()),
            format!("var dark_below = {} ", words[7]),
            format!("var light_above = {} ", words[8]),
            "\tenergy = 8000\n".to_owned(),
        ] {
            assert!(src.contains(&needle), "{needle:?} in\n{src}");
        }
        assert!(prose(&src).contains("twice as much on black ground as on white"));
        assert!(prose(&src).contains("starts with 8000 units of energy"));
    }

    /// Words a `var` line declares.
    fn declared_size(decl: &str) -> u16 {
        match (decl.find('['), decl.find(']')) {
            (Some(a), Some(b)) => decl[a + 1..b].parse().expect("a literal size"),
            _ => 1,
        }
    }

    /// The compiler allocates user variables in declaration order: the declarations must put
    /// every variable at its offset in the hosted program's layout.
    #[test]
    fn the_variables_follow_the_step_program_layout() {
        let (segments, text) = program("up down up");
        let src = source(&segments, &EnergyRule::default(), &text).unwrap();
        let mut at = 0u16;
        let mut offsets = std::collections::HashMap::new();
        for line in src.lines().filter(|l| l.starts_with("var ")) {
            let decl = line.split('=').next().unwrap().split('#').next().unwrap();
            let name = decl[4..].split(['[', ' ']).next().unwrap().to_owned();
            offsets.insert(name, at);
            at += declared_size(decl);
        }
        for (name, o) in [
            ("state", offset::STATE),
            ("current_step", offset::STEP),
            ("ticks_left", offset::REMAINING),
            ("energy", offset::ENERGY),
            ("carry", offset::CARRY),
            ("clock", offset::CLOCK),
            ("n_steps", offset::N_STEPS),
            ("speed_left", offset::LEFT),
            ("speed_right", offset::RIGHT),
            ("ground_white", offset::WHITE),
            ("watchdog_on", offset::WATCHDOG_ON),
            ("top_light", offset::TOP),
            ("ring_lights", offset::CIRCLE),
            ("on_dark", offset::DARK),
            ("n_edges", offset::N_EDGES),
            ("edges", offset::EDGES),
            ("steps", offset::TABLE),
        ] {
            assert_eq!(offsets.get(name), Some(&o), "{name}");
        }
        assert_eq!(at, offset::TABLE + 9);
        // The largest table still fits the playground Thymio's user memory.
        let d = hpl_robot_testkit::playground_description();
        let free = d.variables_size() - d.user_variables_start();
        assert!(offset::TABLE + 3 * MAX_STEPS <= free);
    }

    #[test]
    fn the_source_is_balanced_and_avoids_keywords_as_names() {
        let (segments, text) = program("up forward_left rotate_right");
        let src = source(&segments, &EnergyRule::default(), &text).unwrap();
        let code: Vec<&str> = src
            .lines()
            .map(|l| l.split('#').next().unwrap().trim())
            .filter(|l| !l.is_empty())
            .collect();
        let opens = code
            .iter()
            .filter(|l| l.starts_with("if ") || l.starts_with("while ") || l.starts_with("for "))
            .count();
        let ends = code.iter().filter(|l| **l == "end").count();
        assert_eq!(opens, ends);
        let subs: Vec<&str> = code.iter().filter_map(|l| l.strip_prefix("sub ")).collect();
        for called in code.iter().filter_map(|l| l.strip_prefix("callsub ")) {
            assert!(subs.contains(&called), "callsub {called}");
        }
        for keyword in ["step", "in", "do", "end", "abs", "when", "emit", "call"] {
            assert!(
                !code
                    .iter()
                    .any(|l| l.starts_with(&format!("var {keyword} "))
                        || l.starts_with(&format!("var {keyword}["))),
                "{keyword}"
            );
        }
        // Every declaration comes before the first statement.
        let first_statement = code.iter().position(|l| !l.starts_with("var ")).unwrap();
        assert!(
            code[first_statement..]
                .iter()
                .all(|l| !l.starts_with("var "))
        );
        for event in [
            "onevent motor",
            "onevent button.center",
            "onevent button.forward",
        ] {
            assert!(code.contains(&event), "{event}");
        }
    }

    #[test]
    fn too_many_steps_bad_speeds_and_bad_rules_are_refused() {
        let rule = EnergyRule::default();
        let up = motion::segment_for(Symbol::Up, &RobotProfile::default());
        let max = vec![up; usize::from(MAX_STEPS)];
        assert!(export(&max, &rule, "").is_ok());
        let over = vec![up; usize::from(MAX_STEPS) + 1];
        assert_eq!(
            export(&over, &rule, ""),
            Err(AeslError::TooManySteps {
                steps: 129,
                max: 128
            })
        );
        let fast = [
            up,
            Segment {
                left: 501,
                right: 0,
                ticks: 3,
            },
        ];
        assert!(matches!(
            export(&fast, &rule, ""),
            Err(AeslError::SpeedOutOfRange {
                step: 2,
                left: 501,
                ..
            })
        ));
        let bad = EnergyRule {
            dark_extra: 40,
            ..EnergyRule::default()
        };
        let err = export(&[up], &bad, "").unwrap_err();
        assert!(matches!(err, AeslError::InvalidRule(_)), "{err}");
        assert!(err.to_string().contains("dark_extra"));
    }

    #[test]
    fn an_empty_program_exports_a_table_of_nothing() {
        let src = source(&[], &EnergyRule::default(), "").unwrap();
        assert!(src.contains("var n_steps = 0 "));
        assert!(src.contains("var steps[3] = [0, 0, 0]"));
        assert!(src.contains("# Program: (empty)"));
        check_xml(&export(&[], &EnergyRule::default(), "").unwrap()).unwrap();
    }
}
