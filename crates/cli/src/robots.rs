//! Reaching the class's robots: what `--robot` names (an address, `ADDR#N`, or a robot of the
//! robots file), the nodes behind an address, each robot's own profile, the claim that keeps
//! one program per robot, and the signals that stop a run. The robot commands
//! ([`crate::robot`]) present what these return.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use anyhow::{Context, Result, anyhow, bail};
use hpl_core::RobotProfile;
use hpl_robot::runner::running_program;
use hpl_robot::{Claim, Error as RobotError, Link, Node, NodeAddress, RobotAddress, Roster};

use crate::args::{ProfileArg, TimeoutArg};

/// Where `asebaswitch` (in front of the playground or a robot) listens by default.
pub const DEFAULT_ROBOT: &str = "tcp:127.0.0.1:33334";

/// A robot as `--robot` named it.
pub struct Chosen {
    /// Where it is; the node is the one named, if any.
    pub address: NodeAddress,
    /// Its name in the robots file, if it has one.
    pub name: Option<String>,
    /// Its profile file in the robots file's folder, if it has a name.
    pub profile_path: Option<std::path::PathBuf>,
    /// The text given, for messages.
    pub given: String,
}

/// The robots file; its errors are the user's to fix.
pub fn roster() -> Result<Roster> {
    Roster::load_default().map_err(|e| anyhow!("{e}"))
}

/// What `--robot TEXT [--node N]` names, with the robots file's help.
pub fn choose(roster: &Roster, text: &str, node: Option<u16>) -> Result<Chosen> {
    let (mut address, robot) = roster.resolve(text).map_err(|e| anyhow!("--robot: {e}"))?;
    if let Some(n) = node {
        if address.node.is_some_and(|m| m != n) {
            bail!("--node {n} disagrees with the node in {address}");
        }
        address.node = Some(n);
    }
    Ok(Chosen {
        address,
        name: robot.map(|r| r.name.clone()),
        profile_path: robot.map(|r| roster.profile_path(r)),
        given: text.to_owned(),
    })
}

/// The profile to run `chosen` with: `--profile`, else the robot's own (kept by name next to
/// the robots file, written by `hpl calibrate`), else the default.
pub fn profile(arg: &ProfileArg, chosen: &Chosen) -> Result<RobotProfile> {
    if arg.profile.is_some() {
        return arg.load();
    }
    match (&chosen.name, &chosen.profile_path) {
        (Some(name), Some(path)) if path.exists() => {
            note!("using robot {name}'s profile {}", path.display());
            ProfileArg {
                profile: Some(path.clone()),
            }
            .load()
        }
        _ => arg.load(),
    }
}

/// Connects to the robot chosen, saying what to do when none answers or several do.
pub fn connect(chosen: &Chosen, timeout: &TimeoutArg) -> Result<Node> {
    let timeout = timeout.duration()?;
    let default = if chosen.given == DEFAULT_ROBOT {
        " (the default address; give another with --robot ADDR)"
    } else {
        ""
    };
    Node::connect_to(&chosen.address, timeout).map_err(|e| match e {
        RobotError::SeveralNodes { .. } | RobotError::NoSuchNode { .. } => anyhow!("{e}"),
        e => anyhow!("no robot answers at {}{default}: {e}", chosen.address),
    })
}

/// Takes the robot for `doing` (`"hpl run"`): refused, saying who holds it, when another
/// process of this computer holds it or a run is under way on the robot itself.
pub fn claim(node: &mut Node, doing: &str) -> Result<Claim> {
    hpl_robot::runner::claim(node, doing).map_err(|e| match e {
        RobotError::Busy { .. } | RobotError::Claim { .. } => anyhow!("{e}"),
        e => anyhow!("cannot read the robot's state: {e}"),
    })
}

/// Who holds the robot `node`, if anyone does: a process of this computer (its claim), or a
/// run under way on the robot. Only reads.
pub fn holder(node: &mut Node) -> Result<Option<String>> {
    if let Some(address) = node.address() {
        let key = hpl_robot::claim::claim_key(&address.link, node.id());
        if let Some(holder) = Claim::holder(&key).map_err(|e| anyhow!("{e}"))? {
            return Ok(Some(holder));
        }
    }
    Ok(match running_program(node) {
        Ok(Some(p)) => Some(format!(
            "a run is under way on it (step {} of {})",
            p.step, p.steps
        )),
        Ok(None) | Err(RobotError::StepProgram(_)) => None,
        Err(e) => return Err(anyhow!("cannot read the robot's state: {e}")),
    })
}

/// The links to look at when no address is given, each once and without a node (every node
/// behind each counts): every serial port, every robot's link in the robots file, and the
/// default address (the playground's switch).
pub fn every_address(roster: &Roster) -> Vec<NodeAddress> {
    let default: RobotAddress = DEFAULT_ROBOT.parse().expect("a valid address");
    let mut links: Vec<RobotAddress> = hpl_robot::serial_ports();
    for link in roster
        .robots
        .values()
        .map(|r| r.address.link.clone())
        .chain([default])
    {
        if !links.contains(&link) {
            links.push(link);
        }
    }
    links.into_iter().map(NodeAddress::from).collect()
}

/// The node ids that answer behind `link`.
pub fn nodes_behind(link: &RobotAddress, timeout: Duration) -> Result<Vec<u16>, RobotError> {
    let mut open = Link::open(link, timeout)?;
    let present = hpl_robot::discover(&mut open, timeout, None)?;
    Ok(present.into_iter().map(|n| n.id).collect())
}

/// A flag that Ctrl-C, SIGTERM and SIGHUP (a closed terminal) set, for a robot's run loop to
/// stop on: the run then writes 0 to the motors before `hpl` exits.
pub fn cancel_on_signals() -> Result<Arc<AtomicBool>> {
    let cancel = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&cancel);
    ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst))
        .context("cannot install the handler of Ctrl-C, SIGTERM and SIGHUP")?;
    Ok(cancel)
}

/// What to say after a run on `node` failed with `e`, truthfully: whether the motors are at 0
/// (read back now), or the link is gone and the robot's watchdog stops it.
pub fn after_failure(node: &mut Node, context: &str, e: RobotError) -> anyhow::Error {
    const WATCHDOG: &str =
        "the robot stops by itself within 0.6 s of the last message it got (its watchdog)";
    if e.is_link_lost() {
        return anyhow!(
            "{context}: {e}; the link to the robot is lost, so nothing more could be sent: {WATCHDOG}"
        );
    }
    node.set_timeout(node.timeout().min(Duration::from_secs(1)));
    match node.stop_motors() {
        Ok(()) => anyhow!("{context}: {e} (the motors are at 0, read back)"),
        Err(again) => {
            anyhow!("{context}: {e}; the motors could not be confirmed at 0 ({again}): {WATCHDOG}")
        }
    }
}
