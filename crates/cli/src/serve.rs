//! `hpl serve`: the classroom app on the teacher's laptop (see `hpl_classroom`). This command
//! chooses the robots, the data folder and the address, prints the URLs, and serves until
//! Ctrl-C or SIGTERM, when every robot is stopped.

use std::net::{IpAddr, Ipv4Addr, SocketAddr, UdpSocket};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use anyhow::{Context, Result, anyhow};
use clap::Args;
use hpl_classroom::{App, Config, RobotKind, RobotSpec};
use hpl_core::RobotProfile;
use hpl_robot::{NodeAddress, Roster};

use crate::args::{LangArg, ModelArg, ProfileArg};
use crate::robots;

/// How long discovery may take per address at start.
const DISCOVERY: Duration = Duration::from_millis(1500);

/// Serve the classroom app: phones photograph the drawing, see what was read, correct it,
/// try it on the map and run their group's robot; the teacher's board
#[derive(Args)]
pub struct ServeArgs {
    /// Where to listen; all addresses by default, so the class's phones reach it
    #[arg(long, value_name = "HOST:PORT", default_value = "0.0.0.0:8080")]
    addr: String,
    /// The data folder: the class's database and photos (default: ~/.local/share/hpl/classroom)
    #[arg(long, value_name = "DIR")]
    data: Option<PathBuf>,
    /// A robot to drive: an address (tcp:HOST:PORT, serial:PATH, with #N for one node) or a
    /// name of the robots file; repeat for several (default: the robots file's robots and
    /// every USB robot; none with --demo)
    #[arg(long = "robot", value_name = "ADDR")]
    robots: Vec<String>,
    /// A demo class of N groups, each with a simulated robot
    #[arg(long, value_name = "N", num_args = 0..=1, default_missing_value = "6",
          value_parser = clap::value_parser!(u16).range(1..=40))]
    demo: Option<u16>,
    /// The start of the URLs the phones use (default: http://THIS-COMPUTER'S-ADDRESS:PORT)
    #[arg(long, value_name = "URL")]
    public_url: Option<String>,
    #[command(flatten)]
    lang: LangArg,
    #[command(flatten)]
    model: ModelArg,
}

impl ServeArgs {
    /// Serves until Ctrl-C or SIGTERM.
    pub fn run(self) -> Result<ExitCode> {
        let reader = self.model.reader()?;
        let data = match &self.data {
            Some(d) => d.clone(),
            None => default_data_dir()?,
        };
        let specs = self.robot_specs()?;
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .enable_all()
            .build()
            .context("cannot start the server's runtime")?;
        runtime.block_on(async move {
            let listener = tokio::net::TcpListener::bind(&self.addr)
                .await
                .with_context(|| format!("cannot listen on {}", self.addr))?;
            let local = listener.local_addr()?;
            let public_url = self
                .public_url
                .clone()
                .unwrap_or_else(|| format!("http://{}", public_address(local)));
            let mut config = Config::new(data.clone(), public_url);
            config.demo_groups = self.demo.map(usize::from);
            config.robots = specs;
            config.language = self.lang.language();
            let app = App::start(config, reader).map_err(|e| anyhow!("{e}"))?;
            note!("hpl serve: the class's data is in {}", data.display());
            for robot in app.state().fleet.statuses() {
                note!("hpl serve: robot {} ({})", robot.label, robot.key);
            }
            out!("teacher: {}", app.teacher_url())?;
            for (group, url) in app.groups()? {
                out!("group {} {} {url}", group.name, group.code)?;
            }
            app.serve(listener, shutdown_signal())
                .await
                .context("the server stopped")?;
            note!("hpl serve: stopped; every robot was told to stop");
            Ok(ExitCode::SUCCESS)
        })
    }

    /// The robots to drive: those named, else (without --demo) the robots file's and every
    /// USB robot; each address with several nodes gives one robot per node.
    fn robot_specs(&self) -> Result<Vec<RobotSpec>> {
        let roster = robots::roster()?;
        let mut specs = Vec::new();
        if !self.robots.is_empty() {
            for text in &self.robots {
                let chosen = robots::choose(&roster, text, None)?;
                specs.extend(specs_at(&roster, chosen.address, chosen.name.as_deref())?);
            }
        } else if self.demo.is_none() {
            for robot in roster.robots.values() {
                specs.extend(specs_at(&roster, robot.address.clone(), Some(&robot.name))?);
            }
            for link in hpl_robot::serial_ports() {
                let address = NodeAddress::from(link);
                if roster.at(&address).is_none() {
                    specs.extend(specs_at(&roster, address, None)?);
                }
            }
        }
        let mut seen = std::collections::HashSet::new();
        specs.retain(|s| seen.insert(s.key.clone()));
        Ok(specs)
    }
}

/// One robot per node behind `address` (the node given, or those that answer now; the
/// address itself when none answers, to be picked up when it comes).
fn specs_at(roster: &Roster, address: NodeAddress, name: Option<&str>) -> Result<Vec<RobotSpec>> {
    let nodes = match address.node {
        Some(n) => vec![Some(n)],
        None => match robots::nodes_behind(&address.link, DISCOVERY) {
            Ok(nodes) if nodes.len() > 1 => nodes.into_iter().map(Some).collect(),
            _ => vec![None],
        },
    };
    let several = nodes.len() > 1;
    nodes
        .into_iter()
        .map(|node| {
            let at = NodeAddress {
                link: address.link.clone(),
                node,
            };
            let robot = roster.at(&at);
            let label = match (name.or(robot.map(|r| r.name.as_str())), node) {
                (Some(n), Some(id)) if several => format!("{n} #{id}"),
                (Some(n), _) => n.to_owned(),
                (None, _) => at.to_string(),
            };
            let profile = match robot.map(|r| roster.profile_path(r)) {
                Some(path) if path.exists() => ProfileArg {
                    profile: Some(path),
                }
                .load()?,
                _ => RobotProfile::default(),
            };
            Ok(RobotSpec {
                key: at.to_string(),
                label,
                kind: RobotKind::Thymio {
                    address: at,
                    profile: Box::new(profile),
                },
            })
        })
        .collect()
}

/// `$XDG_DATA_HOME/hpl/classroom`, else `~/.local/share/hpl/classroom`.
fn default_data_dir() -> Result<PathBuf> {
    if let Some(dir) = std::env::var_os("XDG_DATA_HOME").filter(|d| !d.is_empty()) {
        return Ok(PathBuf::from(dir).join("hpl").join("classroom"));
    }
    let home = std::env::var_os("HOME")
        .filter(|h| !h.is_empty())
        .ok_or_else(|| anyhow!("no HOME: give the data folder with --data DIR"))?;
    Ok(PathBuf::from(home).join(".local/share/hpl/classroom"))
}

/// The address the phones reach this computer at: the one it listens on, or when that is all
/// addresses, the address of the interface that leads out (found by connecting a UDP socket,
/// which sends nothing), else the loopback.
fn public_address(local: SocketAddr) -> SocketAddr {
    if !local.ip().is_unspecified() {
        return local;
    }
    let outward = UdpSocket::bind((Ipv4Addr::UNSPECIFIED, 0))
        .and_then(|s| s.connect((Ipv4Addr::new(192, 0, 2, 1), 9)).map(|()| s))
        .and_then(|s| s.local_addr())
        .map(|a| a.ip())
        .unwrap_or(IpAddr::V4(Ipv4Addr::LOCALHOST));
    SocketAddr::new(outward, local.port())
}

/// Ctrl-C, SIGTERM (a service manager) or SIGHUP (a closed terminal).
async fn shutdown_signal() {
    let ctrl_c = async {
        let _ = tokio::signal::ctrl_c().await;
    };
    #[cfg(unix)]
    let other = async {
        use tokio::signal::unix::{SignalKind, signal};
        match (
            signal(SignalKind::terminate()),
            signal(SignalKind::hangup()),
        ) {
            (Ok(mut term), Ok(mut hup)) => {
                tokio::select! {
                    _ = term.recv() => {}
                    _ = hup.recv() => {}
                }
            }
            _ => std::future::pending::<()>().await,
        }
    };
    #[cfg(not(unix))]
    let other = std::future::pending::<()>();
    tokio::select! {
        () = ctrl_c => {}
        () = other => {}
    }
}

/// Write the glyphs a class confirmed (by running them) or corrected in `hpl serve` as a
/// labelled glyph folder (OUT/<id>/*.png), to train on with synthetic glyphs
#[derive(Args)]
pub struct ExportGlyphsArgs {
    /// The glyph folder to write (files already there are kept)
    out: PathBuf,
    /// The server's data folder (default: ~/.local/share/hpl/classroom)
    #[arg(long, value_name = "DIR")]
    data: Option<PathBuf>,
}

impl ExportGlyphsArgs {
    /// Writes the folder and says how many glyphs of each symbol.
    pub fn run(self) -> Result<ExitCode> {
        let data = match self.data {
            Some(d) => d,
            None => default_data_dir()?,
        };
        if !data.join("classroom.sqlite").exists() {
            anyhow::bail!("{} holds no class (no classroom.sqlite)", data.display());
        }
        let store = hpl_classroom::store::Store::open(&data).map_err(|e| anyhow!("{e}"))?;
        let exported =
            hpl_classroom::export::glyphs(&store, &self.out).map_err(|e| anyhow!("{e}"))?;
        let total: usize = exported.written.values().sum();
        for (symbol, n) in &exported.written {
            out!("{symbol}: {n}")?;
        }
        note!(
            "{total} glyphs written to {} ({} corrected by the children); {} already there were kept",
            self.out.display(),
            exported.corrected,
            exported.kept
        );
        Ok(ExitCode::SUCCESS)
    }
}
