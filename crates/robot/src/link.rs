//! A link: an Aseba byte stream to one robot (or a switch), with framed, decoded messages.
//!
//! Design choices:
//! - **One code path for every transport.** A [`Link`] is built from a pair of byte streams, a
//!   reader and a writer ([`Link::from_streams`]). TCP ([`TcpStream`] and its clone) and USB
//!   serial (a [`serialport`] port and its clone) only differ in how [`Link::open`] makes that
//!   pair; framing, decoding, timeouts, errors and shutdown are shared.
//! - **A background reader thread** reads the stream, cuts frames with
//!   [`FrameDecoder`], decodes them with
//!   [`Message::from_frame`](hpl_aseba::Message::from_frame) and pushes `(source, message)`
//!   into a bounded channel. [`Link::recv`] is then a channel receive with a timeout, which
//!   works the same way on every transport and never leaves a half-read frame behind. The
//!   channel holds at most [`CHANNEL_CAPACITY`] messages; when it is full the thread stops
//!   reading, so a chatty peer that nobody reads from exerts back-pressure instead of growing
//!   memory.
//! - **Malformed input never panics.** A frame whose payload does not match its type (for
//!   instance a truncated NodePresent) is skipped and counted ([`Link::malformed_frames`]): the
//!   next frame is still correctly aligned, so the stream goes on. A header announcing a payload
//!   over 516 bytes cannot be skipped (Aseba framing has no synchronisation marker), so it ends
//!   the link with [`Error::CorruptStream`]. A peer that closes gives [`Error::Disconnected`],
//!   saying whether it closed in the middle of a frame.
//! - **Shutdown is prompt and leaves nothing behind.** The reader uses a short read timeout
//!   ([`READ_POLL`]) and checks a stop flag between reads; dropping the link sets the flag and
//!   joins the thread, so when `drop` returns the connection is closed.
//! - The host sends with source 0, as Aseba's own tools do.

use std::collections::VecDeque;
use std::io::{self, Read, Write};
use std::net::{SocketAddr, TcpStream, ToSocketAddrs};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, SyncSender};
use std::thread::JoinHandle;
use std::time::Duration;

use hpl_aseba::{FrameDecoder, Message};

use crate::address::RobotAddress;
use crate::error::{Error, Result};

/// How long the reader thread blocks in one read before it checks whether the link is being
/// closed. It bounds the time [`Link`]'s `drop` takes.
pub const READ_POLL: Duration = Duration::from_millis(50);

/// Most decoded messages buffered between the reader thread and [`Link::recv`].
pub const CHANNEL_CAPACITY: usize = 1024;

/// Baud rate set on serial ports. A Thymio II is a USB CDC device and ignores it; it matters
/// only for real UARTs.
pub const SERIAL_BAUD: u32 = 115_200;

/// One message received on a link.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Received {
    /// The frame's source: the sending node's id (0 for a host behind a switch).
    pub source: u16,
    /// The decoded message.
    pub message: Message,
}

/// Why the reader thread stopped.
#[derive(Debug)]
enum Closed {
    /// End of stream; `pending` bytes of an incomplete frame were left over.
    Eof { pending: usize },
    /// The framing broke.
    Corrupt(hpl_aseba::Error),
    /// A read failed.
    Io(io::Error),
}

enum Incoming {
    Message(Received),
    Closed(Closed),
}

/// An open Aseba link to a robot or a switch. See the [module docs](self).
pub struct Link {
    peer: String,
    writer: Box<dyn Write + Send>,
    rx: Option<Receiver<Incoming>>,
    /// Messages taken from the channel while checking for the end of the stream, not yet
    /// returned.
    pending: VecDeque<Received>,
    /// Set once the reader has stopped: the error every later receive returns.
    closed: Option<ClosedState>,
    stop: Arc<AtomicBool>,
    malformed: Arc<AtomicU64>,
    reader: Option<JoinHandle<()>>,
}

/// What the link remembers about its end, to report it again on every later call.
#[derive(Debug, Clone)]
enum ClosedState {
    Disconnected(String),
    Corrupt(hpl_aseba::Error),
}

impl std::fmt::Debug for Link {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Link")
            .field("peer", &self.peer)
            .field("closed", &self.closed)
            .field("malformed_frames", &self.malformed_frames())
            .finish_non_exhaustive()
    }
}

impl Link {
    /// Opens a link to `address`, waiting at most `timeout` for the connection (TCP) and for
    /// each later write.
    ///
    /// A serial port is opened at [`SERIAL_BAUD`], with DTR asserted (best-effort: a
    /// pseudo-terminal, for one, has no DTR line), in exclusive mode.
    ///
    /// # Errors
    /// [`Error::Connect`] or [`Error::Serial`] if the peer cannot be reached or opened.
    pub fn open(address: &RobotAddress, timeout: Duration) -> Result<Link> {
        let peer = address.to_string();
        match address {
            RobotAddress::Tcp { host, port } => {
                let stream =
                    connect_tcp(host, *port, timeout).map_err(|source| Error::Connect {
                        peer: peer.clone(),
                        source,
                    })?;
                let setup = |s: &TcpStream| -> io::Result<()> {
                    s.set_nodelay(true)?;
                    s.set_read_timeout(Some(READ_POLL))?;
                    s.set_write_timeout(Some(timeout.max(Duration::from_millis(1))))
                };
                let reader = stream.try_clone();
                let io_err = |source| Error::Connect {
                    peer: peer.clone(),
                    source,
                };
                setup(&stream).map_err(io_err)?;
                let reader = reader.map_err(io_err)?;
                Ok(Link::from_streams(peer, Box::new(reader), Box::new(stream)))
            }
            RobotAddress::Serial { path } => {
                let serial_err = |source| Error::Serial {
                    path: path.clone(),
                    source,
                };
                // The builder's timeout applies to reads and writes alike; the reader needs a
                // short one to notice shutdown, so the writer's is set separately on its clone.
                let mut writer = serialport::new(path.as_str(), SERIAL_BAUD)
                    .timeout(READ_POLL)
                    .dtr_on_open(true)
                    .open()
                    .map_err(serial_err)?;
                let reader = writer.try_clone().map_err(serial_err)?;
                writer
                    .set_timeout(timeout.max(READ_POLL))
                    .map_err(serial_err)?;
                Ok(Link::from_streams(peer, Box::new(reader), Box::new(writer)))
            }
        }
    }

    /// A link over any pair of byte streams, `peer` naming them in messages.
    ///
    /// `reader` should return from `read` within a short time even when nothing arrives (a
    /// read timeout, giving [`io::ErrorKind::WouldBlock`] or [`io::ErrorKind::TimedOut`]):
    /// dropping the link waits for the reader thread to see its stop flag.
    pub fn from_streams(
        peer: impl Into<String>,
        reader: Box<dyn Read + Send>,
        writer: Box<dyn Write + Send>,
    ) -> Link {
        let peer = peer.into();
        let (tx, rx) = mpsc::sync_channel(CHANNEL_CAPACITY);
        let stop = Arc::new(AtomicBool::new(false));
        let malformed = Arc::new(AtomicU64::new(0));
        let thread = {
            let stop = Arc::clone(&stop);
            let malformed = Arc::clone(&malformed);
            std::thread::Builder::new()
                .name(format!("aseba-reader {peer}"))
                .spawn(move || read_loop(reader, &tx, &stop, &malformed))
        };
        let (reader, closed) = match thread {
            Ok(handle) => (Some(handle), None),
            // Without a thread there is nothing to receive: report it on the first receive.
            Err(e) => (
                None,
                Some(ClosedState::Disconnected(format!(
                    ": cannot start the reader thread: {e}"
                ))),
            ),
        };
        Link {
            peer,
            writer,
            rx: Some(rx),
            pending: VecDeque::new(),
            closed,
            stop,
            malformed,
            reader,
        }
    }

    /// The peer, as written in messages (`tcp:HOST:PORT`, `serial:PATH` or as given to
    /// [`from_streams`](Self::from_streams)).
    pub fn peer(&self) -> &str {
        &self.peer
    }

    /// Number of frames received so far whose payload did not decode and that were skipped.
    pub fn malformed_frames(&self) -> u64 {
        self.malformed.load(Ordering::Relaxed)
    }

    /// Whether the link has seen its peer go away or its stream break.
    pub fn is_closed(&self) -> bool {
        self.closed.is_some()
    }

    /// Sends `message` from source 0 (the host).
    ///
    /// # Errors
    /// [`Error::Encode`] if the message cannot be encoded (nothing is sent), and
    /// [`Error::Disconnected`] or [`Error::Io`] if the write fails.
    pub fn send(&mut self, message: &Message) -> Result<()> {
        let bytes = message.encode(0).map_err(Error::Encode)?;
        let result = self
            .writer
            .write_all(&bytes)
            .and_then(|()| self.writer.flush());
        let Err(source) = result else {
            return Ok(());
        };
        let gone = matches!(
            source.kind(),
            io::ErrorKind::BrokenPipe
                | io::ErrorKind::ConnectionReset
                | io::ErrorKind::ConnectionAborted
                | io::ErrorKind::NotConnected
                | io::ErrorKind::UnexpectedEof
        );
        // A serial device that goes away fails writes with errors of no particular kind (EIO,
        // a failed drain): ask the reader whether it saw the peer go.
        if gone || self.peer_closed_within(2 * READ_POLL) {
            Err(Error::Disconnected {
                peer: self.peer.clone(),
                detail: format!(" (while sending: {source})"),
            })
        } else {
            Err(Error::Io {
                peer: self.peer.clone(),
                source,
            })
        }
    }

    /// Whether the reader reports the end of the stream within `wait`. Messages that arrive
    /// meanwhile are kept for [`recv`](Self::recv).
    fn peer_closed_within(&mut self, wait: Duration) -> bool {
        let deadline = std::time::Instant::now() + wait;
        while self.closed.is_none() {
            let Some(rx) = &self.rx else {
                return true;
            };
            let left = deadline.saturating_duration_since(std::time::Instant::now());
            match rx.recv_timeout(left) {
                Ok(Incoming::Message(m)) => self.pending.push_back(m),
                Ok(Incoming::Closed(why)) => self.closed = Some(closed_state(why)),
                Err(RecvTimeoutError::Disconnected) => {
                    self.closed = Some(closed_state(Closed::Io(io::Error::other(
                        "the reader thread ended",
                    ))));
                }
                Err(RecvTimeoutError::Timeout) => return false,
            }
        }
        true
    }

    /// The next message, waiting at most `timeout`; `Ok(None)` if none came in time.
    ///
    /// # Errors
    /// [`Error::Disconnected`] once the peer has closed the stream (or its read failed), and
    /// [`Error::CorruptStream`] once the framing broke; every later call returns the same
    /// error.
    pub fn recv(&mut self, timeout: Duration) -> Result<Option<Received>> {
        if let Some(received) = self.pending.pop_front() {
            return Ok(Some(received));
        }
        if let Some(closed) = &self.closed {
            return Err(self.closed_error(closed.clone()));
        }
        let Some(rx) = &self.rx else {
            return Err(self.closed_error(ClosedState::Disconnected(String::new())));
        };
        let incoming = match rx.recv_timeout(timeout) {
            Ok(incoming) => incoming,
            Err(RecvTimeoutError::Timeout) => return Ok(None),
            Err(RecvTimeoutError::Disconnected) => {
                Incoming::Closed(Closed::Io(io::Error::other("the reader thread ended")))
            }
        };
        self.take(incoming).map(Some)
    }

    /// The next message if one is already waiting.
    ///
    /// # Errors
    /// As [`recv`](Self::recv).
    pub fn try_recv(&mut self) -> Result<Option<Received>> {
        // A zero timeout is `try_recv`: the channel answers at once, empty or not.
        self.recv(Duration::ZERO)
    }

    fn take(&mut self, incoming: Incoming) -> Result<Received> {
        match incoming {
            Incoming::Message(received) => Ok(received),
            Incoming::Closed(why) => {
                let state = closed_state(why);
                self.closed = Some(state.clone());
                Err(self.closed_error(state))
            }
        }
    }

    fn closed_error(&self, state: ClosedState) -> Error {
        match state {
            ClosedState::Disconnected(detail) => Error::Disconnected {
                peer: self.peer.clone(),
                detail,
            },
            ClosedState::Corrupt(source) => Error::CorruptStream {
                peer: self.peer.clone(),
                source,
            },
        }
    }
}

impl Drop for Link {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        // Dropping the receiver unblocks a reader waiting on a full channel.
        self.rx = None;
        if let Some(handle) = self.reader.take() {
            // The thread cannot panic (it only reads, decodes and sends), and if it did there
            // would be nothing to do about it here.
            let _ = handle.join();
        }
    }
}

fn closed_state(why: Closed) -> ClosedState {
    match why {
        Closed::Eof { pending: 0 } => ClosedState::Disconnected(String::new()),
        Closed::Eof { pending } => ClosedState::Disconnected(format!(
            " in the middle of a frame ({pending} bytes of it received)"
        )),
        Closed::Corrupt(e) => ClosedState::Corrupt(e),
        Closed::Io(e) => ClosedState::Disconnected(format!(" (read failed: {e})")),
    }
}

fn connect_tcp(host: &str, port: u16, timeout: Duration) -> io::Result<TcpStream> {
    let addrs: Vec<SocketAddr> = (host, port).to_socket_addrs()?.collect();
    let mut last = io::Error::new(
        io::ErrorKind::NotFound,
        format!("{host} resolves to no address"),
    );
    for addr in addrs {
        match TcpStream::connect_timeout(&addr, timeout.max(Duration::from_millis(1))) {
            Ok(stream) => return Ok(stream),
            Err(e) => last = e,
        }
    }
    Err(last)
}

fn read_loop(
    mut reader: Box<dyn Read + Send>,
    tx: &SyncSender<Incoming>,
    stop: &AtomicBool,
    malformed: &AtomicU64,
) {
    let mut decoder = FrameDecoder::new();
    let mut buf = [0u8; 1024];
    while !stop.load(Ordering::Relaxed) {
        let n = match reader.read(&mut buf) {
            Ok(0) => {
                let pending = decoder.buffered();
                let _ = tx.send(Incoming::Closed(Closed::Eof { pending }));
                return;
            }
            Ok(n) => n,
            Err(e)
                if matches!(
                    e.kind(),
                    io::ErrorKind::WouldBlock
                        | io::ErrorKind::TimedOut
                        | io::ErrorKind::Interrupted
                ) =>
            {
                continue;
            }
            Err(e) => {
                let _ = tx.send(Incoming::Closed(Closed::Io(e)));
                return;
            }
        };
        decoder.push(&buf[..n]);
        loop {
            match decoder.next_frame() {
                Ok(Some(frame)) => match Message::from_frame(&frame) {
                    Ok(message) => {
                        let received = Received {
                            source: frame.source(),
                            message,
                        };
                        if tx.send(Incoming::Message(received)).is_err() {
                            return; // the link is gone
                        }
                    }
                    Err(_) => {
                        malformed.fetch_add(1, Ordering::Relaxed);
                    }
                },
                Ok(None) => break,
                Err(e) => {
                    let _ = tx.send(Incoming::Closed(Closed::Corrupt(e)));
                    return;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Mutex;

    /// A reader that hands out scripted chunks, then reports end of stream.
    struct Script(VecDeque<Vec<u8>>);

    impl Read for Script {
        fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
            match self.0.pop_front() {
                None => Ok(0),
                Some(chunk) => {
                    let n = chunk.len().min(buf.len());
                    buf[..n].copy_from_slice(&chunk[..n]);
                    if n < chunk.len() {
                        self.0.push_front(chunk[n..].to_vec());
                    }
                    Ok(n)
                }
            }
        }
    }

    /// A writer that keeps what was written.
    #[derive(Clone, Default)]
    struct Sink(Arc<Mutex<Vec<u8>>>);

    impl Write for Sink {
        fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
            self.0.lock().unwrap().extend_from_slice(buf);
            Ok(buf.len())
        }
        fn flush(&mut self) -> io::Result<()> {
            Ok(())
        }
    }

    fn link(chunks: Vec<Vec<u8>>) -> (Link, Sink) {
        let sink = Sink::default();
        let link = Link::from_streams(
            "script",
            Box::new(Script(chunks.into())),
            Box::new(sink.clone()),
        );
        (link, sink)
    }

    const WAIT: Duration = Duration::from_secs(5);

    #[test]
    fn decodes_frames_cut_anywhere() {
        let mut bytes = Message::NodePresent { version: 5 }.encode(7).unwrap();
        bytes.extend(
            Message::Variables {
                start: 57,
                values: vec![0, -3],
            }
            .encode(7)
            .unwrap(),
        );
        let chunks = bytes.iter().map(|b| vec![*b]).collect();
        let (mut link, _) = link(chunks);
        let first = link.recv(WAIT).unwrap().unwrap();
        assert_eq!(first.source, 7);
        assert_eq!(first.message, Message::NodePresent { version: 5 });
        let second = link.recv(WAIT).unwrap().unwrap();
        assert!(matches!(
            second.message,
            Message::Variables { start: 57, .. }
        ));
        let err = link.recv(WAIT).unwrap_err();
        assert!(matches!(&err, Error::Disconnected { detail, .. } if detail.is_empty()));
        // The error is sticky.
        assert!(matches!(link.recv(WAIT), Err(Error::Disconnected { .. })));
        assert!(matches!(link.try_recv(), Err(Error::Disconnected { .. })));
        assert!(link.is_closed());
    }

    #[test]
    fn skips_and_counts_undecodable_payloads() {
        // NodePresent with a one-byte payload: the frame is well formed, the payload is not.
        let bad = vec![0x01, 0x00, 0x01, 0x00, 0x0c, 0x90, 0x05];
        let good = Message::NodePresent { version: 5 }.encode(1).unwrap();
        let (mut link, _) = link(vec![bad.clone(), good, bad]);
        let got = link.recv(WAIT).unwrap().unwrap();
        assert_eq!(got.message, Message::NodePresent { version: 5 });
        assert!(link.recv(WAIT).is_err());
        assert_eq!(link.malformed_frames(), 2);
    }

    #[test]
    fn oversized_header_is_a_corrupt_stream() {
        let (mut link, _) = link(vec![vec![0xff, 0xff, 0, 0, 0, 0]]);
        let err = link.recv(WAIT).unwrap_err();
        assert!(matches!(err, Error::CorruptStream { .. }), "{err}");
        assert!(err.to_string().contains("516"), "{err}");
        assert!(matches!(link.recv(WAIT), Err(Error::CorruptStream { .. })));
    }

    #[test]
    fn eof_inside_a_frame_says_so() {
        let mut bytes = Message::NodePresent { version: 5 }.encode(1).unwrap();
        bytes.pop();
        let (mut link, _) = link(vec![bytes]);
        let err = link.recv(WAIT).unwrap_err();
        assert!(
            err.to_string()
                .contains("in the middle of a frame (7 bytes"),
            "{err}"
        );
    }

    #[test]
    fn sends_host_frames() {
        let (mut link, sink) = link(vec![]);
        link.send(&Message::ListNodes { version: 5 }).unwrap();
        assert_eq!(
            *sink.0.lock().unwrap(),
            [0x02, 0x00, 0x00, 0x00, 0x11, 0xa0, 0x05, 0x00]
        );
        let too_long = Message::UserEvent {
            id: 1,
            args: vec![0; 300],
        };
        assert!(matches!(link.send(&too_long), Err(Error::Encode(_))));
    }

    #[test]
    fn garbage_never_panics() {
        // A deterministic pseudo-random stream: every outcome is a message, a skipped frame
        // or an error.
        let mut state = 0x2545_f491_4f6c_dd1du64;
        for _ in 0..50 {
            let chunks: Vec<Vec<u8>> = (0..20)
                .map(|_| {
                    (0..(state % 40) as usize)
                        .map(|_| {
                            state ^= state << 13;
                            state ^= state >> 7;
                            state ^= state << 17;
                            // Mostly small bytes, so lengths are often plausible.
                            (state % 7) as u8 * ((state >> 8) % 2) as u8
                        })
                        .collect()
                })
                .collect();
            state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let (mut link, _) = link(chunks);
            let mut n = 0;
            while link.recv(WAIT).is_ok() {
                n += 1;
                assert!(n < 10_000);
            }
        }
    }

    #[test]
    fn silent_peer_times_out() {
        struct Silent;
        impl Read for Silent {
            fn read(&mut self, _: &mut [u8]) -> io::Result<usize> {
                std::thread::sleep(Duration::from_millis(5));
                Err(io::ErrorKind::WouldBlock.into())
            }
        }
        let mut link = Link::from_streams("silent", Box::new(Silent), Box::new(io::sink()));
        let t = std::time::Instant::now();
        assert!(link.recv(Duration::from_millis(100)).unwrap().is_none());
        assert!(t.elapsed() >= Duration::from_millis(100));
        assert!(link.try_recv().unwrap().is_none());
        drop(link); // joins the reader promptly
    }
}
