//! A real, headless Aseba playground with simulated Thymio IIs, for tests.
//!
//! [`Playground::start`] writes a `.playground` world (one `thymio2`, node 1, on a white
//! ground; or several, nodes 1, 2, …, each on its own port) into a fresh temporary folder and
//! starts, each under `timeout` so that nothing outlives a crashed
//! test by long:
//! 1. a private D-Bus session bus (`dbus-daemon --session`) on a unix socket in that folder;
//! 2. `asebaplayground WORLD` with `QT_QPA_PLATFORM=offscreen`, its own `XDG_RUNTIME_DIR` and
//!    `HOME` in the folder, and that bus; it waits (bounded) until the robot's TCP port
//!    listens, reading `/proc/net/tcp` rather than connecting, because the playground crashes
//!    on some connect/disconnect races;
//! 3. `asebaswitch -p SWITCH 'tcp:127.0.0.1;PORT' …` in front of it, because the playground
//!    serves a single client and segfaults when clients come and go, while the switch serves
//!    any number. Clients connect to [`Playground::address`], the switch. With several robots,
//!    one switch leads to all of them by default (as a wireless dongle does), or
//!    [`PlaygroundConfig::switches`] puts them behind several switches
//!    ([`Playground::switch_address`]).
//!
//! The ground-truth pose of each robot ([`Playground::pose`], [`Playground::pose_of`], in cm
//! and radians) is read over D-Bus with `gdbus` (interface `ch.epfl.mobots.EnkiWorld` on
//! `/world`, then the properties `x`, `y`, `angle` of `ch.epfl.mobots.EnkiPhysicalObject`),
//! which keeps a Rust D-Bus library out of the dependencies. The playground lists its robots
//! in no set order, so they are told apart once, at the start, by their start positions.
//!
//! **Safety.** The playground always listens on `0.0.0.0` (its `tcpin:port=N` is hard-coded).
//! [`Playground::start`] therefore refuses to run unless the process is in a private network
//! namespace whose only interface is the loopback (`/proc/self/net/dev`), and checks that the
//! loopback is up. `scripts/sim/run-tests.sh` provides such a namespace
//! (`unshare --net --pid --fork --kill-child --mount-proc`, then `ip link set lo up`); the PID
//! namespace also guarantees that every process started inside dies with the test run. The
//! processes are put in their own process groups and stopped by group id on `drop`: SIGTERM,
//! then SIGKILL after a grace period; nothing is stopped by name.
//!
//! Ports are picked free on the loopback for every playground, so consecutive playgrounds never
//! race for a port still in TIME_WAIT.

use std::cell::OnceCell;
use std::fmt::Write as _;
use std::fs::{self, File};
use std::io;
use std::net::{Ipv4Addr, SocketAddr, TcpListener, TcpStream};
use std::os::unix::fs::PermissionsExt;
use std::os::unix::net::UnixStream;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use nix::sys::signal::{Signal, killpg};
use nix::unistd::Pid;

use hpl_robot::RobotAddress;

/// The playground's D-Bus service name.
pub const DBUS_SERVICE: &str = "ch.epfl.mobots.AsebaPlayground";

/// The D-Bus interface of a physical object (properties `x`, `y`, `angle`).
pub const DBUS_OBJECT_INTERFACE: &str = "ch.epfl.mobots.EnkiPhysicalObject";

/// The tools a playground needs on `PATH`.
pub const TOOLS: [&str; 5] = [
    "timeout",
    "dbus-daemon",
    "asebaplayground",
    "asebaswitch",
    "gdbus",
];

/// How long the processes are first asked (SIGTERM) to stop before they are killed.
const STOP_GRACE: Duration = Duration::from_secs(2);

/// A robot's pose in the world: position in cm from the bottom-left corner, heading in
/// radians counter-clockwise from +x.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// x in cm.
    pub x: f64,
    /// y in cm.
    pub y: f64,
    /// Heading in radians (0 = +x, counter-clockwise).
    pub angle: f64,
}

impl Pose {
    /// Distance in cm between two poses' positions.
    pub fn distance(&self, other: &Pose) -> f64 {
        (self.x - other.x).hypot(self.y - other.y)
    }
}

/// The world to simulate: a white arena with one Thymio II, or several.
#[derive(Debug, Clone, PartialEq)]
pub struct World {
    /// Arena width in cm.
    pub width: f64,
    /// Arena height in cm.
    pub height: f64,
    /// The robot's starting pose (node 1).
    pub robot: Pose,
    /// More robots' starting poses (nodes 2, 3, …); at least 15 cm apart from each other.
    pub more_robots: Vec<Pose>,
    /// A ground image (PNG bytes) stretched over the whole arena, row 0 at the top (y = height);
    /// `None` for plain white ground.
    pub ground_png: Option<Vec<u8>>,
}

impl Default for World {
    /// A 160 × 120 cm arena with the robot at (40, 60) facing +x.
    fn default() -> Self {
        World {
            width: 160.0,
            height: 120.0,
            robot: Pose {
                x: 40.0,
                y: 60.0,
                angle: 0.0,
            },
            more_robots: Vec::new(),
            ground_png: None,
        }
    }
}

impl World {
    /// The file name of the ground texture next to the world file.
    pub const GROUND_FILE: &str = "ground.png";

    /// Every robot's starting pose, node 1 first.
    pub fn robots(&self) -> Vec<Pose> {
        std::iter::once(self.robot)
            .chain(self.more_robots.iter().copied())
            .collect()
    }

    /// The `.playground` file for this world, robot `i`'s Aseba port being `ports[i]` and its
    /// node id `i + 1`.
    ///
    /// # Panics
    /// If there are fewer ports than robots.
    pub fn to_playground(&self, ports: &[u16]) -> String {
        let robots: String = self
            .robots()
            .iter()
            .zip(ports)
            .enumerate()
            .map(|(i, (Pose { x, y, angle }, port))| {
                format!(
                    "\t<robot type=\"thymio2\" x=\"{x}\" y=\"{y}\" angle=\"{angle}\" port=\"{port}\" name=\"thymio{n}\" nodeId=\"{n}\" />\n",
                    n = i + 1
                )
            })
            .collect();
        assert!(ports.len() >= self.robots().len(), "one port per robot");
        let texture = if self.ground_png.is_some() {
            format!(" groundTexture=\"{}\"", Self::GROUND_FILE)
        } else {
            String::new()
        };
        format!(
            "<!DOCTYPE aseba-playground>\n\
             <!-- Written by hpl-robot-testkit. Units: cm, radians. -->\n\
             <aseba-playground>\n\
             \t<color name=\"white\" r=\"1.0\" g=\"1.0\" b=\"1.0\" />\n\
             \t<world w=\"{w}\" h=\"{h}\" color=\"white\"{texture} />\n\
             {robots}\
             </aseba-playground>\n",
            w = self.width,
            h = self.height,
        )
    }
}

/// How to run a playground.
#[derive(Debug, Clone, PartialEq)]
pub struct PlaygroundConfig {
    /// The world.
    pub world: World,
    /// Upper bound on every process's life (passed to `timeout`).
    pub max_lifetime: Duration,
    /// How long to wait for the bus, the playground and the switch to come up.
    pub startup_timeout: Duration,
    /// Which robots (indices into [`World::robots`]) each switch leads to; empty: one switch
    /// for every robot.
    pub switches: Vec<Vec<usize>>,
}

impl Default for PlaygroundConfig {
    fn default() -> Self {
        PlaygroundConfig {
            world: World::default(),
            max_lifetime: Duration::from_secs(600),
            startup_timeout: Duration::from_secs(20),
            switches: Vec::new(),
        }
    }
}

/// What can go wrong with the playground.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlaygroundError {
    /// The process is not in a private network namespace.
    #[error(
        "refusing to start asebaplayground (it listens on 0.0.0.0) outside a private network namespace: \
         interfaces {interfaces:?} are visible; run scripts/sim/run-tests.sh"
    )]
    NotIsolated {
        /// The interfaces seen besides `lo`.
        interfaces: Vec<String>,
    },

    /// The loopback interface does not work.
    #[error("the loopback interface is down ({0}); run `ip link set lo up` in the namespace")]
    LoopbackDown(#[source] io::Error),

    /// A tool is not on `PATH`.
    #[error("{0} is not on PATH; run scripts/sim/install.sh")]
    MissingTool(String),

    /// A file or process operation failed.
    #[error("{what}: {source}")]
    Io {
        /// What was being done.
        what: String,
        /// The underlying error.
        #[source]
        source: io::Error,
    },

    /// A process ended while it should be running.
    #[error("{what} exited ({status}); its log ends with:\n{log}")]
    Exited {
        /// Which process.
        what: String,
        /// Its exit status.
        status: ExitStatus,
        /// The end of its log.
        log: String,
    },

    /// A process did not come up in time.
    #[error("{what} did not come up within {after:?}; its log ends with:\n{log}")]
    StartTimeout {
        /// Which process.
        what: String,
        /// How long it was given.
        after: Duration,
        /// The end of its log.
        log: String,
    },

    /// A D-Bus call failed or gave an answer that could not be read.
    #[error("D-Bus call {call} failed: {detail}")]
    DBus {
        /// The method called.
        call: String,
        /// What went wrong, with gdbus's output.
        detail: String,
    },
}

fn io_err(what: impl Into<String>) -> impl FnOnce(io::Error) -> PlaygroundError {
    let what = what.into();
    move |source| PlaygroundError::Io { what, source }
}

/// One process started under `timeout`, in its own process group.
#[derive(Debug)]
struct Process {
    name: &'static str,
    child: Child,
    log: PathBuf,
}

impl Process {
    /// The process's log, last 40 lines.
    fn log_tail(&self) -> String {
        log_tail(&self.log)
    }

    fn check_running(&mut self) -> Result<(), PlaygroundError> {
        match self.child.try_wait() {
            Ok(None) => Ok(()),
            Ok(Some(status)) => Err(PlaygroundError::Exited {
                what: self.name.to_owned(),
                status,
                log: self.log_tail(),
            }),
            Err(e) => Err(io_err(format!("checking {}", self.name))(e)),
        }
    }

    /// SIGTERM to the group, a grace period, then SIGKILL; always reaps the child.
    ///
    /// The group is signalled only while its leader (the `timeout` process, our child) has not
    /// been reaped, so its id cannot have been reused. `timeout` exits only after the program
    /// it runs has exited, so once the child is reaped the program is gone too.
    fn stop(&mut self) {
        if matches!(self.child.try_wait(), Ok(Some(_))) {
            return;
        }
        let Ok(raw) = i32::try_from(self.child.id()) else {
            let _ = self.child.kill();
            let _ = self.child.wait();
            return;
        };
        let group = Pid::from_raw(raw);
        let _ = killpg(group, Signal::SIGTERM);
        let deadline = Instant::now() + STOP_GRACE;
        while Instant::now() < deadline {
            // try_wait reaps on exit, after which the group is not signalled again.
            if !matches!(self.child.try_wait(), Ok(None)) {
                return;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = killpg(group, Signal::SIGKILL);
        let _ = self.child.wait();
    }
}

/// A running playground with one Thymio II behind an `asebaswitch`. See the
/// [module docs](self). Everything is stopped and the folder removed on drop.
#[derive(Debug)]
pub struct Playground {
    /// Processes in start order (bus, playground, switch); stopped in reverse.
    processes: Vec<Process>,
    dbus_address: String,
    /// Each robot's own port, node 1 first.
    robot_ports: Vec<u16>,
    switch_ports: Vec<u16>,
    /// Each switch's command line, to start it again.
    switch_argv: Vec<Vec<String>>,
    /// How long a process may run before `timeout` ends it.
    max_lifetime: Duration,
    /// Each robot's D-Bus object, node 1 first, told apart by start position.
    robot_objects: OnceCell<Vec<String>>,
    world: World,
    // Last, so that it is removed after the processes have stopped.
    dir: tempfile::TempDir,
}

impl Playground {
    /// Starts a playground for `world` with the default limits.
    ///
    /// # Errors
    /// As [`start_with`](Self::start_with).
    pub fn start(world: &World) -> Result<Playground, PlaygroundError> {
        Playground::start_with(&PlaygroundConfig {
            world: world.clone(),
            ..PlaygroundConfig::default()
        })
    }

    /// Starts a playground.
    ///
    /// # Errors
    /// [`PlaygroundError::NotIsolated`] outside a private network namespace,
    /// [`PlaygroundError::LoopbackDown`], [`PlaygroundError::MissingTool`], and
    /// [`PlaygroundError::Exited`] or [`PlaygroundError::StartTimeout`] (with the process's log)
    /// if a process does not come up. Whatever was started is stopped again.
    pub fn start_with(config: &PlaygroundConfig) -> Result<Playground, PlaygroundError> {
        ensure_isolated()?;
        for tool in TOOLS {
            if find_on_path(tool).is_none() {
                return Err(PlaygroundError::MissingTool(tool.to_owned()));
            }
        }
        let dir = tempfile::Builder::new()
            .prefix("hpl-sim-")
            .tempdir()
            .map_err(io_err("creating the playground's folder"))?;
        let root = dir.path().to_owned();
        for sub in ["xdg", "home"] {
            let path = root.join(sub);
            fs::create_dir(&path).map_err(io_err(format!("creating {}", path.display())))?;
            fs::set_permissions(&path, fs::Permissions::from_mode(0o700))
                .map_err(io_err(format!("setting the mode of {}", path.display())))?;
        }
        let robots = config.world.robots();
        let switches: Vec<Vec<usize>> = if config.switches.is_empty() {
            vec![(0..robots.len()).collect()]
        } else {
            config.switches.clone()
        };
        if let Some(bad) = switches.iter().flatten().find(|&&i| i >= robots.len()) {
            return Err(PlaygroundError::Io {
                what: "configuring the switches".into(),
                source: io::Error::other(format!("robot {bad} is not in the world")),
            });
        }
        let mut ports: Vec<u16> = Vec::new();
        while ports.len() < robots.len() + switches.len() {
            let port = free_port()?;
            if !ports.contains(&port) {
                ports.push(port);
            }
        }
        let switch_ports = ports.split_off(robots.len());
        let robot_ports = ports;
        let bus = root.join("bus");
        let mut sim = Playground {
            processes: Vec::new(),
            dbus_address: format!("unix:path={}", bus.display()),
            robot_ports: robot_ports.clone(),
            switch_ports: switch_ports.clone(),
            switch_argv: Vec::new(),
            max_lifetime: config.max_lifetime,
            robot_objects: OnceCell::new(),
            world: config.world.clone(),
            dir,
        };
        // On any error below, dropping `sim` stops what was started.
        let deadline = Instant::now() + config.startup_timeout;

        let address_arg = format!("--address={}", sim.dbus_address);
        sim.spawn(
            "dbus-daemon",
            config.max_lifetime,
            &["dbus-daemon", "--session", "--nofork", &address_arg],
        )?;
        sim.wait_until("dbus-daemon", deadline, config.startup_timeout, |_| {
            UnixStream::connect(&bus).is_ok()
        })?;

        if let Some(png) = &config.world.ground_png {
            let ground = root.join(World::GROUND_FILE);
            fs::write(&ground, png).map_err(io_err(format!("writing {}", ground.display())))?;
        }
        let world_file = root.join("world.playground");
        fs::write(&world_file, config.world.to_playground(&robot_ports))
            .map_err(io_err(format!("writing {}", world_file.display())))?;
        let world_arg = world_file.display().to_string();
        sim.spawn(
            "asebaplayground",
            config.max_lifetime,
            &["asebaplayground", &world_arg],
        )?;
        sim.wait_until("asebaplayground", deadline, config.startup_timeout, |_| {
            robot_ports.iter().all(|&p| is_listening(p))
        })?;

        for (robots_behind, port) in switches.iter().zip(&switch_ports) {
            let port_arg = port.to_string();
            let targets: Vec<String> = robots_behind
                .iter()
                .map(|&i| format!("tcp:127.0.0.1;{}", robot_ports[i]))
                .collect();
            let mut argv = vec!["asebaswitch", "-p", &port_arg];
            argv.extend(targets.iter().map(String::as_str));
            sim.spawn("asebaswitch", config.max_lifetime, &argv)?;
            sim.switch_argv
                .push(argv.iter().map(|a| (*a).to_owned()).collect());
            sim.wait_until("asebaswitch", deadline, config.startup_timeout, |_| {
                is_listening(*port)
            })?;
        }
        sim.robot_objects()?;
        Ok(sim)
    }

    /// Where clients connect: the (first) switch, `tcp:127.0.0.1:SWITCH_PORT`.
    pub fn address(&self) -> RobotAddress {
        self.switch_address(0)
    }

    /// Where switch `k` (of [`PlaygroundConfig::switches`]) listens.
    ///
    /// # Panics
    /// If there is no switch `k`.
    pub fn switch_address(&self, k: usize) -> RobotAddress {
        RobotAddress::Tcp {
            host: "127.0.0.1".to_owned(),
            port: self.switch_ports[k],
        }
    }

    /// The first robot's own port on the playground (connect to the switch instead).
    pub fn playground_port(&self) -> u16 {
        self.robot_ports[0]
    }

    /// The first switch's port.
    pub fn switch_port(&self) -> u16 {
        self.switch_ports[0]
    }

    /// The private bus's address, for `DBUS_SESSION_BUS_ADDRESS`.
    pub fn dbus_address(&self) -> &str {
        &self.dbus_address
    }

    /// The playground's folder (world file, logs, runtime dirs).
    pub fn dir(&self) -> &Path {
        self.dir.path()
    }

    /// The world being simulated.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Checks that the bus, the playground and the switch are all still running (the
    /// playground aborts on a VM assertion, for example).
    ///
    /// # Errors
    /// [`PlaygroundError::Exited`] with the log of the first one that ended.
    pub fn check_running(&mut self) -> Result<(), PlaygroundError> {
        self.processes
            .iter_mut()
            .try_for_each(Process::check_running)
    }

    /// Stops switch `k` (SIGTERM, then SIGKILL): its clients lose their link at once, as when
    /// a cable is pulled; the robots behind it keep their last motor targets.
    ///
    /// # Panics
    /// If there is no switch `k`.
    pub fn stop_switch(&mut self, k: usize) {
        let process = self
            .processes
            .iter_mut()
            .filter(|p| p.name == "asebaswitch")
            .nth(k)
            .expect("a switch of that number");
        process.stop();
    }

    /// Starts switch `k` again on its port after [`stop_switch`](Self::stop_switch), as when a
    /// cable is plugged back in, and waits until it listens.
    ///
    /// # Errors
    /// [`PlaygroundError::Exited`] or [`PlaygroundError::StartTimeout`] if it does not come up
    /// within the start-up limit.
    ///
    /// # Panics
    /// If there is no switch `k`.
    pub fn restart_switch(&mut self, k: usize) -> Result<(), PlaygroundError> {
        let index = self
            .processes
            .iter()
            .enumerate()
            .filter(|(_, p)| p.name == "asebaswitch")
            .nth(k)
            .map(|(i, _)| i)
            .expect("a switch of that number");
        self.processes[index].stop();
        let argv = self.switch_argv[k].clone();
        let argv: Vec<&str> = argv.iter().map(String::as_str).collect();
        self.spawn("asebaswitch", self.max_lifetime, &argv)?;
        let port = self.switch_ports[k];
        let after = PlaygroundConfig::default().startup_timeout;
        let deadline = Instant::now() + after;
        // While it starts it is the last process, the one `wait_until` watches.
        let up = self.wait_until("asebaswitch", deadline, after, |_| is_listening(port));
        // Then it takes the old one's place, so that switch `k` stays the k-th.
        let started = self.processes.pop().expect("the switch just started");
        self.processes[index] = started;
        up
    }

    /// The end of a process's log (`"dbus-daemon"`, `"asebaplayground"` or `"asebaswitch"`).
    pub fn log(&self, name: &str) -> Option<String> {
        self.processes
            .iter()
            .find(|p| p.name == name)
            .map(Process::log_tail)
    }

    /// The (first) robot's ground-truth pose, read over D-Bus.
    ///
    /// # Errors
    /// [`PlaygroundError::DBus`] if the playground does not answer or the answer cannot be read.
    pub fn pose(&self) -> Result<Pose, PlaygroundError> {
        self.pose_of(0)
    }

    /// Robot `i`'s ground-truth pose (node `i + 1`), read over D-Bus.
    ///
    /// # Errors
    /// As [`pose`](Self::pose).
    ///
    /// # Panics
    /// If there is no robot `i`.
    pub fn pose_of(&self, i: usize) -> Result<Pose, PlaygroundError> {
        let object = self.robot_objects()?[i].clone();
        self.object_pose(&object)
    }

    fn object_pose(&self, object: &str) -> Result<Pose, PlaygroundError> {
        let method = "org.freedesktop.DBus.Properties.GetAll";
        let out = self.gdbus(object, method, &[DBUS_OBJECT_INTERFACE])?;
        let field = |name: &str| {
            variant_double(&out, name).ok_or_else(|| PlaygroundError::DBus {
                call: method.to_owned(),
                detail: format!("no double {name:?} in {out:?}"),
            })
        };
        Ok(Pose {
            x: field("x")?,
            y: field("y")?,
            angle: field("angle")?,
        })
    }

    /// Moves the robot (teleports it; its wheels keep their speeds).
    ///
    /// # Errors
    /// [`PlaygroundError::DBus`] if the playground does not answer.
    pub fn set_pose(&self, pose: Pose) -> Result<(), PlaygroundError> {
        let object = self.robot_objects()?[0].clone();
        for (name, value) in [("x", pose.x), ("y", pose.y), ("angle", pose.angle)] {
            self.gdbus(
                &object,
                "org.freedesktop.DBus.Properties.Set",
                &[DBUS_OBJECT_INTERFACE, name, &format!("<double {value:?}>")],
            )?;
        }
        Ok(())
    }

    /// The D-Bus object paths of the Thymios, node 1 first, looked up once (at the start,
    /// before anything moves). The playground registers its D-Bus objects around the time its
    /// ports open, so the lookup is retried for up to 5 s; the objects come in no set order,
    /// so each is matched to the nearest start pose.
    fn robot_objects(&self) -> Result<Vec<String>, PlaygroundError> {
        if let Some(paths) = self.robot_objects.get() {
            return Ok(paths.clone());
        }
        let starts = self.world.robots();
        let deadline = Instant::now() + Duration::from_secs(5);
        let ids = loop {
            let call = self.gdbus(
                "/world",
                "ch.epfl.mobots.EnkiWorld.PhysicalObjectsByType",
                &["Thymio2"],
            );
            match call.map(|out| (all_quoted(&out), out)) {
                Ok((ids, _)) if ids.len() == starts.len() => break ids,
                Ok(_) | Err(_) if Instant::now() < deadline => {
                    std::thread::sleep(Duration::from_millis(100));
                }
                Ok((_, out)) => {
                    return Err(PlaygroundError::DBus {
                        call: "PhysicalObjectsByType(\"Thymio2\")".to_owned(),
                        detail: format!("not {} Thymio2 in the world: {out:?}", starts.len()),
                    });
                }
                Err(e) => return Err(e),
            }
        };
        let mut found: Vec<(String, Pose)> = Vec::new();
        for id in &ids {
            let out = self.gdbus("/world", "ch.epfl.mobots.EnkiWorld.PhysicalObject", &[id])?;
            let path = first_quoted(&out).ok_or_else(|| PlaygroundError::DBus {
                call: format!("PhysicalObject({id:?})"),
                detail: format!("no object path in {out:?}"),
            })?;
            let pose = self.object_pose(&path)?;
            found.push((path, pose));
        }
        let mut paths = Vec::new();
        for start in &starts {
            let nearest = found
                .iter()
                .enumerate()
                .min_by(|(_, a), (_, b)| a.1.distance(start).total_cmp(&b.1.distance(start)))
                .map(|(i, _)| i)
                .expect("as many objects as robots");
            paths.push(found.remove(nearest).0);
        }
        Ok(self.robot_objects.get_or_init(|| paths).clone())
    }

    /// `gdbus call` on the private bus, bounded by `timeout 10`.
    fn gdbus(&self, object: &str, method: &str, args: &[&str]) -> Result<String, PlaygroundError> {
        let output = Command::new("timeout")
            .args(["10", "gdbus", "call", "--session", "--dest", DBUS_SERVICE])
            .args(["--object-path", object, "--method", method])
            .args(args)
            .env("DBUS_SESSION_BUS_ADDRESS", &self.dbus_address)
            .stdin(Stdio::null())
            .output()
            .map_err(|e| PlaygroundError::DBus {
                call: method.to_owned(),
                detail: format!("cannot run gdbus: {e}"),
            })?;
        if !output.status.success() {
            return Err(PlaygroundError::DBus {
                call: method.to_owned(),
                detail: format!(
                    "gdbus {}: {}",
                    output.status,
                    String::from_utf8_lossy(&output.stderr).trim()
                ),
            });
        }
        Ok(String::from_utf8_lossy(&output.stdout).into_owned())
    }

    /// Starts `argv` under `timeout` in its own process group, output to `NAME.log`.
    fn spawn(
        &mut self,
        name: &'static str,
        lifetime: Duration,
        argv: &[&str],
    ) -> Result<(), PlaygroundError> {
        let root = self.dir.path();
        let log = root.join(format!("{name}.log"));
        let out = File::create(&log).map_err(io_err(format!("creating {}", log.display())))?;
        let err = out
            .try_clone()
            .map_err(io_err(format!("opening {}", log.display())))?;
        let child = Command::new("timeout")
            .arg("--kill-after=5")
            .arg(lifetime.as_secs().max(1).to_string())
            .args(argv)
            .current_dir(root)
            .env("QT_QPA_PLATFORM", "offscreen")
            .env("XDG_RUNTIME_DIR", root.join("xdg"))
            .env("HOME", root.join("home"))
            .env("XDG_CONFIG_HOME", root.join("home/.config"))
            .env("XDG_DATA_HOME", root.join("home/.local/share"))
            .env("XDG_CACHE_HOME", root.join("home/.cache"))
            .env("DBUS_SESSION_BUS_ADDRESS", &self.dbus_address)
            .stdin(Stdio::null())
            .stdout(out)
            .stderr(err)
            .process_group(0)
            .spawn()
            .map_err(io_err(format!("starting {name}")))?;
        self.processes.push(Process { name, child, log });
        Ok(())
    }

    /// Polls `ready` every 20 ms until it holds, the last process exits or `deadline` passes.
    fn wait_until(
        &mut self,
        name: &str,
        deadline: Instant,
        after: Duration,
        mut ready: impl FnMut(&Playground) -> bool,
    ) -> Result<(), PlaygroundError> {
        loop {
            if ready(self) {
                return Ok(());
            }
            if let Some(last) = self.processes.last_mut() {
                last.check_running()?;
            }
            if Instant::now() >= deadline {
                return Err(PlaygroundError::StartTimeout {
                    what: name.to_owned(),
                    after,
                    log: self.log(name).unwrap_or_default(),
                });
            }
            std::thread::sleep(Duration::from_millis(20));
        }
    }
}

impl Drop for Playground {
    fn drop(&mut self) {
        while let Some(mut process) = self.processes.pop() {
            process.stop();
        }
    }
}

/// Refuses to go on unless the only network interface is the loopback, and the loopback works.
fn ensure_isolated() -> Result<(), PlaygroundError> {
    let dev =
        fs::read_to_string("/proc/self/net/dev").map_err(io_err("reading /proc/self/net/dev"))?;
    let interfaces: Vec<String> = dev
        .lines()
        .skip(2)
        .filter_map(|line| line.split_once(':'))
        .map(|(name, _)| name.trim().to_owned())
        .filter(|name| name != "lo")
        .collect();
    if !interfaces.is_empty() {
        return Err(PlaygroundError::NotIsolated { interfaces });
    }
    let probe = || -> io::Result<()> {
        let listener = TcpListener::bind((Ipv4Addr::LOCALHOST, 0))?;
        let addr = listener.local_addr()?;
        TcpStream::connect_timeout(&addr, Duration::from_secs(1))?;
        Ok(())
    };
    probe().map_err(PlaygroundError::LoopbackDown)
}

/// A TCP port free on the loopback right now.
fn free_port() -> Result<u16, PlaygroundError> {
    TcpListener::bind(SocketAddr::from((Ipv4Addr::LOCALHOST, 0)))
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .map_err(io_err("finding a free port"))
}

/// Whether some socket listens on TCP `port` (any address), from `/proc/net/tcp{,6}`.
fn is_listening(port: u16) -> bool {
    const LISTEN: &str = "0A";
    ["/proc/self/net/tcp", "/proc/self/net/tcp6"]
        .iter()
        .filter_map(|path| fs::read_to_string(path).ok())
        .any(|table| {
            table.lines().skip(1).any(|line| {
                let mut fields = line.split_whitespace();
                let local = fields.nth(1);
                let state = fields.nth(1);
                state == Some(LISTEN)
                    && local
                        .and_then(|l| l.rsplit_once(':'))
                        .and_then(|(_, p)| u16::from_str_radix(p, 16).ok())
                        == Some(port)
            })
        })
}

fn find_on_path(tool: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|dir| dir.join(tool))
        .find(|candidate| candidate.is_file())
}

fn log_tail(path: &Path) -> String {
    let text = fs::read_to_string(path).unwrap_or_default();
    let lines: Vec<&str> = text.lines().collect();
    let mut out = String::new();
    for line in &lines[lines.len().saturating_sub(40)..] {
        let _ = writeln!(out, "  {line}");
    }
    out
}

/// The first `'...'` string in gdbus output (`(['0000562e5a19b460'],)`,
/// `(objectpath '/world/objects/…',)`).
fn first_quoted(text: &str) -> Option<String> {
    let (_, rest) = text.split_once('\'')?;
    let (value, _) = rest.split_once('\'')?;
    Some(value.to_owned())
}

/// Every `'...'` string in gdbus output, in order.
fn all_quoted(text: &str) -> Vec<String> {
    text.split('\'')
        .skip(1)
        .step_by(2)
        .map(str::to_owned)
        .collect()
}

/// The double `<…>` after `'name': ` in gdbus output (`({'angle': <0.0>, 'x': <50.0>},)`).
fn variant_double(text: &str, name: &str) -> Option<f64> {
    let key = format!("'{name}': <");
    let start = text.find(&key)? + key.len();
    let rest = &text[start..];
    let value = &rest[..rest.find('>')?];
    value.trim().trim_start_matches("double ").parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_gdbus_output() {
        let all = "({'angle': <-0.0012>, 'x': <50.25>, 'y': <1e-05>},)\n";
        assert_eq!(variant_double(all, "x"), Some(50.25));
        assert_eq!(variant_double(all, "y"), Some(1e-05));
        assert_eq!(variant_double(all, "angle"), Some(-0.0012));
        assert_eq!(variant_double(all, "z"), None);
        assert_eq!(
            first_quoted("(['0000562e5a19b460'],)\n").as_deref(),
            Some("0000562e5a19b460")
        );
        assert_eq!(
            first_quoted("(objectpath '/world/objects/0000562e5a19b460',)").as_deref(),
            Some("/world/objects/0000562e5a19b460")
        );
        assert_eq!(first_quoted("([],)"), None);
        assert_eq!(all_quoted("(['a', 'b'],)"), ["a", "b"]);
        assert!(all_quoted("([],)").is_empty());
    }

    #[test]
    fn world_file_has_one_thymio_on_white() {
        let text = World::default().to_playground(&[40001]);
        assert!(
            text.contains("<world w=\"160\" h=\"120\" color=\"white\" />"),
            "{text}"
        );
        assert!(text.contains("type=\"thymio2\" x=\"40\" y=\"60\" angle=\"0\" port=\"40001\""));
        assert_eq!(text.matches("<robot").count(), 1);
        let two = World {
            more_robots: vec![Pose {
                x: 80.0,
                y: 60.0,
                angle: 1.0,
            }],
            ..World::default()
        };
        let text = two.to_playground(&[40001, 40003]);
        assert!(
            text.contains(
                "x=\"80\" y=\"60\" angle=\"1\" port=\"40003\" name=\"thymio2\" nodeId=\"2\""
            ),
            "{text}"
        );
    }

    #[test]
    fn refuses_to_start_outside_a_private_namespace() {
        // This test process normally runs with the machine's interfaces visible; inside the
        // namespace of scripts/sim/run-tests.sh only `lo` is, and then there is nothing to
        // check here.
        let dev = fs::read_to_string("/proc/self/net/dev").unwrap();
        let only_lo = dev
            .lines()
            .skip(2)
            .filter_map(|l| l.split_once(':'))
            .all(|(name, _)| name.trim() == "lo");
        if !only_lo {
            let err = Playground::start(&World::default()).unwrap_err();
            assert!(matches!(err, PlaygroundError::NotIsolated { .. }), "{err}");
            assert!(err.to_string().contains("scripts/sim/run-tests.sh"));
        }
    }

    #[test]
    fn sees_a_listening_port() {
        let listener = TcpListener::bind((Ipv4Addr::LOCALHOST, 0)).unwrap();
        let port = listener.local_addr().unwrap().port();
        assert!(is_listening(port));
        drop(listener);
        assert!(!is_listening(port));
    }
}
