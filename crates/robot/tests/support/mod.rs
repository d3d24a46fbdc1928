//! Scripted peers on the loopback for the link and node tests: a small fake Aseba node, and
//! misbehaving peers that send whatever bytes a test gives them.

#![allow(dead_code)] // each test file uses a part of this module

use std::io::{self, Read, Write};
use std::net::{Ipv4Addr, Shutdown, TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use hpl_aseba::{DescriptionHeader, ExecutionFlags, FrameDecoder, Message};
use hpl_robot::RobotAddress;
use serialport::SerialPort as _;

/// How long any fake peer lives at most, so that a failing test cannot hang.
const PEER_LIFETIME: Duration = Duration::from_secs(30);

/// The fake node's layout and behaviour.
#[derive(Debug, Clone)]
pub struct FakeConfig {
    /// Node id (the source of its frames).
    pub id: u16,
    /// Named variables `(name, size)` in address order.
    pub variables: Vec<(&'static str, u16)>,
    /// Size of the variable memory.
    pub variables_size: u16,
    /// Size of the bytecode memory.
    pub bytecode_size: u16,
    /// While "running", every handled message first sets the motor targets to this value, as
    /// a program with a `motor` handler would.
    pub program_speed: i16,
    /// Frames sent before the NodePresent answer (noise the client must skip).
    pub noise_before_present: Vec<Vec<u8>>,
    /// Close the connection after handling this many messages.
    pub close_after: Option<usize>,
    /// Before each write, answer a read of the same range with the values it overwrites, as a
    /// switch passes on the reply to another client's read handled just before the write.
    pub stale_reply_before_writes: bool,
}

impl Default for FakeConfig {
    /// A layout unlike the playground's: the motor targets are not adjacent and not at the
    /// playground's addresses, so a client that hard-codes addresses fails.
    fn default() -> Self {
        FakeConfig {
            id: 42,
            variables: vec![
                ("_id", 1),
                ("event.source", 1),
                ("event.args", 32),
                ("motor.right.target", 1),
                ("leds.top", 3),
                ("motor.left.target", 1),
                ("motor.left.speed", 1),
            ],
            variables_size: 100,
            bytecode_size: 600,
            program_speed: 123,
            noise_before_present: Vec::new(),
            close_after: None,
            stale_reply_before_writes: false,
        }
    }
}

impl FakeConfig {
    /// Address of a named variable in this layout.
    pub fn address(&self, name: &str) -> u16 {
        let mut at = 0;
        for (n, size) in &self.variables {
            if *n == name {
                return at;
            }
            at += size;
        }
        panic!("no variable {name}");
    }
}

/// What the fake node saw and holds.
#[derive(Debug, Default)]
pub struct FakeState {
    /// Variable memory.
    pub memory: Vec<i16>,
    /// Bytecode memory.
    pub bytecode: Vec<u16>,
    /// Whether a program runs.
    pub running: bool,
    /// Every message received, in order.
    pub received: Vec<Message>,
    /// Connections accepted.
    pub connections: usize,
}

/// A fake Aseba node on a loopback port, serving one connection after another.
pub struct FakeNode {
    pub config: FakeConfig,
    pub state: Arc<Mutex<FakeState>>,
    port: u16,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl FakeNode {
    pub fn start(config: FakeConfig) -> FakeNode {
        let listener = TcpListener::bind((Ipv4Addr::LOCALHOST, 0)).unwrap();
        listener.set_nonblocking(true).unwrap();
        let port = listener.local_addr().unwrap().port();
        let state = Arc::new(Mutex::new(FakeState {
            memory: vec![0; usize::from(config.variables_size)],
            bytecode: vec![0; usize::from(config.bytecode_size)],
            ..FakeState::default()
        }));
        let stop = Arc::new(AtomicBool::new(false));
        let thread = {
            let (config, state, stop) = (config.clone(), state.clone(), stop.clone());
            std::thread::spawn(move || {
                let end = Instant::now() + PEER_LIFETIME;
                while !stop.load(Ordering::Relaxed) && Instant::now() < end {
                    match listener.accept() {
                        Ok((stream, _)) => {
                            state.lock().unwrap().connections += 1;
                            serve_tcp(&config, &state, &stop, stream);
                        }
                        Err(_) => std::thread::sleep(Duration::from_millis(5)),
                    }
                }
            })
        };
        FakeNode {
            config,
            state,
            port,
            stop,
            thread: Some(thread),
        }
    }

    pub fn address(&self) -> RobotAddress {
        RobotAddress::Tcp {
            host: "127.0.0.1".into(),
            port: self.port,
        }
    }

    pub fn var(&self, name: &str) -> i16 {
        self.state.lock().unwrap().memory[usize::from(self.config.address(name))]
    }

    pub fn set_var(&self, name: &str, value: i16) {
        let at = usize::from(self.config.address(name));
        self.state.lock().unwrap().memory[at] = value;
    }

    pub fn received(&self) -> Vec<Message> {
        self.state.lock().unwrap().received.clone()
    }

    pub fn clear_received(&self) {
        self.state.lock().unwrap().received.clear();
    }

    /// A fake node on the master side of a pseudo-terminal; returns it and the path of the
    /// slave side, which a client opens as `serial:PATH`.
    pub fn start_serial(config: FakeConfig) -> (FakeNode, String) {
        let (master, slave) = serialport::TTYPort::pair().expect("a pseudo-terminal pair");
        let path = slave.name().expect("the slave's path");
        // Closed here and opened again by the client; the master keeps the pair alive.
        drop(slave);
        let state = Arc::new(Mutex::new(FakeState {
            memory: vec![0; usize::from(config.variables_size)],
            bytecode: vec![0; usize::from(config.bytecode_size)],
            connections: 1,
            ..FakeState::default()
        }));
        let stop = Arc::new(AtomicBool::new(false));
        let thread = {
            let (config, state, stop) = (config.clone(), state.clone(), stop.clone());
            std::thread::spawn(move || serve(&config, &state, &stop, Pty(master)))
        };
        let node = FakeNode {
            config,
            state,
            port: 0,
            stop,
            thread: Some(thread),
        };
        (node, path)
    }
}

impl Drop for FakeNode {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// The master side of a pseudo-terminal. Until the client opens the slave side (and after it
/// closes it) reads fail with EIO: that reads as "nothing yet".
struct Pty(serialport::TTYPort);

impl Read for Pty {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        match self.0.read(buf) {
            Ok(0) => Err(io::ErrorKind::WouldBlock.into()),
            Err(e)
                if !matches!(
                    e.kind(),
                    io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut
                ) =>
            {
                std::thread::sleep(Duration::from_millis(10));
                Err(io::ErrorKind::WouldBlock.into())
            }
            other => other,
        }
    }
}

impl Write for Pty {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.0.write(buf)
    }
    fn flush(&mut self) -> io::Result<()> {
        self.0.flush()
    }
}

fn send(stream: &mut impl Write, id: u16, message: &Message) -> io::Result<()> {
    stream.write_all(&message.encode(id).unwrap())
}

fn serve_tcp(config: &FakeConfig, state: &Mutex<FakeState>, stop: &AtomicBool, stream: TcpStream) {
    stream.set_nonblocking(false).unwrap();
    stream
        .set_read_timeout(Some(Duration::from_millis(20)))
        .unwrap();
    serve(config, state, stop, stream);
}

/// Serves one connection until it closes, `stop` is set or the peer's lifetime ends. Returning
/// drops (and so closes) the stream.
fn serve(
    config: &FakeConfig,
    state: &Mutex<FakeState>,
    stop: &AtomicBool,
    mut stream: impl Read + Write,
) {
    let mut decoder = FrameDecoder::new();
    let mut buf = [0u8; 1024];
    let mut handled = 0;
    let id = config.id;
    let end = Instant::now() + PEER_LIFETIME;
    while !stop.load(Ordering::Relaxed) && Instant::now() < end {
        let n = match stream.read(&mut buf) {
            Ok(0) => return,
            Ok(n) => n,
            Err(e)
                if matches!(
                    e.kind(),
                    io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut
                ) =>
            {
                continue;
            }
            Err(_) => return,
        };
        decoder.push(&buf[..n]);
        while let Ok(Some(frame)) = decoder.next_frame() {
            let Ok(message) = Message::from_frame(&frame) else {
                continue;
            };
            if config.close_after == Some(handled) {
                return;
            }
            handled += 1;
            let mut st = state.lock().unwrap();
            st.received.push(message.clone());
            if st.running {
                for name in ["motor.left.target", "motor.right.target"] {
                    let at = usize::from(config.address(name));
                    st.memory[at] = config.program_speed;
                }
            }
            let state_msg = |pc, flags| Message::ExecutionStateChanged {
                pc,
                flags: ExecutionFlags(flags),
            };
            let reply: Vec<Message> = match message {
                Message::ListNodes { .. } => {
                    for noise in &config.noise_before_present {
                        let _ = stream.write_all(noise);
                    }
                    vec![Message::NodePresent { version: 5 }]
                }
                Message::GetNodeDescription { dest, .. } if dest == id => {
                    let mut v = vec![Message::Description(DescriptionHeader {
                        name: "fake-thymio".into(),
                        protocol_version: 5,
                        bytecode_size: config.bytecode_size,
                        stack_size: 32,
                        variables_size: config.variables_size,
                        named_variable_count: config.variables.len() as u16,
                        local_event_count: 0,
                        native_function_count: 0,
                    })];
                    v.extend(config.variables.iter().map(|(name, size)| {
                        Message::NamedVariableDescription {
                            size: *size,
                            name: (*name).into(),
                        }
                    }));
                    v
                }
                Message::GetVariables {
                    dest,
                    start,
                    length,
                } if dest == id => {
                    let (s, l) = (usize::from(start), usize::from(length));
                    vec![Message::Variables {
                        start,
                        values: st.memory[s..s + l].to_vec(),
                    }]
                }
                Message::SetVariables {
                    dest,
                    start,
                    values,
                } if dest == id => {
                    let s = usize::from(start);
                    if config.stale_reply_before_writes {
                        let old = Message::Variables {
                            start,
                            values: st.memory[s..s + values.len()].to_vec(),
                        };
                        let _ = send(&mut stream, id, &old);
                    }
                    st.memory[s..s + values.len()].copy_from_slice(&values);
                    vec![]
                }
                Message::SetBytecode { dest, start, words } if dest == id => {
                    let s = usize::from(start);
                    st.bytecode[s..s + words.len()].copy_from_slice(&words);
                    st.running = false;
                    vec![state_msg(0, ExecutionFlags::STEP_BY_STEP)]
                }
                Message::Run { dest } if dest == id => {
                    st.running = true;
                    vec![state_msg(3, ExecutionFlags::EVENT_ACTIVE)]
                }
                Message::Stop { dest } if dest == id => {
                    st.running = false;
                    vec![state_msg(0, 0)]
                }
                Message::GetExecutionState { dest } if dest == id => {
                    let flags = if st.running {
                        0
                    } else {
                        ExecutionFlags::STEP_BY_STEP
                    };
                    vec![state_msg(0, flags)]
                }
                _ => vec![],
            };
            drop(st);
            for m in reply {
                if send(&mut stream, id, &m).is_err() {
                    return;
                }
            }
        }
    }
}

/// A peer that accepts one connection, waits for the client's first bytes (if `wait_first`),
/// writes `script` chunk by chunk and then closes (or, with `hold`, keeps the connection open
/// until the test ends).
pub struct BadPeer {
    port: u16,
    thread: Option<JoinHandle<()>>,
    stop: Arc<AtomicBool>,
}

impl BadPeer {
    pub fn start(script: Vec<Vec<u8>>, wait_first: bool, hold: bool) -> BadPeer {
        let listener = TcpListener::bind((Ipv4Addr::LOCALHOST, 0)).unwrap();
        let port = listener.local_addr().unwrap().port();
        let stop = Arc::new(AtomicBool::new(false));
        let thread = {
            let stop = stop.clone();
            std::thread::spawn(move || {
                listener.set_nonblocking(true).unwrap();
                let end = Instant::now() + PEER_LIFETIME;
                let mut stream = loop {
                    if stop.load(Ordering::Relaxed) || Instant::now() > end {
                        return;
                    }
                    if let Ok((s, _)) = listener.accept() {
                        break s;
                    }
                    std::thread::sleep(Duration::from_millis(5));
                };
                stream.set_nonblocking(false).unwrap();
                stream
                    .set_read_timeout(Some(Duration::from_millis(20)))
                    .unwrap();
                let mut buf = [0u8; 256];
                if wait_first {
                    while !stop.load(Ordering::Relaxed) && Instant::now() < end {
                        match stream.read(&mut buf) {
                            Ok(0) => return,
                            Ok(_) => break,
                            Err(_) => continue,
                        }
                    }
                }
                for chunk in script {
                    if stream.write_all(&chunk).is_err() {
                        return;
                    }
                    std::thread::sleep(Duration::from_millis(2));
                }
                if hold {
                    while !stop.load(Ordering::Relaxed) && Instant::now() < end {
                        if let Ok(0) = stream.read(&mut buf) {
                            return;
                        }
                    }
                }
                let _ = stream.shutdown(Shutdown::Both);
            })
        };
        BadPeer {
            port,
            thread: Some(thread),
            stop,
        }
    }

    pub fn address(&self) -> RobotAddress {
        RobotAddress::Tcp {
            host: "127.0.0.1".into(),
            port: self.port,
        }
    }
}

impl Drop for BadPeer {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// Encodes `message` from `source`.
pub fn frame(source: u16, message: &Message) -> Vec<u8> {
    message.encode(source).unwrap()
}
