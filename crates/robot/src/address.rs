//! Where a robot is: `tcp:HOST:PORT` or `serial:PATH`.
//!
//! The syntax is this project's own, chosen to read like a URL scheme and to be easy to type on
//! a command line. Aseba's tools use Dashel targets (`tcp:host;port`, `ser:device=...`): they are
//! refused with a hint instead of being guessed at, so that a typo never opens the wrong thing.
//! An IPv6 host goes in brackets (`tcp:[::1]:33334`), as in URLs.

use std::fmt;
use std::str::FromStr;

use crate::error::Error;

/// The address of a robot's Aseba link.
///
/// ```
/// use hpl_robot::RobotAddress;
///
/// let a: RobotAddress = "tcp:127.0.0.1:33334".parse().unwrap();
/// assert_eq!(a, RobotAddress::Tcp { host: "127.0.0.1".into(), port: 33334 });
/// let s: RobotAddress = "serial:/dev/ttyACM0".parse().unwrap();
/// assert_eq!(s.to_string(), "serial:/dev/ttyACM0");
/// assert!("tcp:localhost;33333".parse::<RobotAddress>().is_err());
/// ```
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum RobotAddress {
    /// A TCP server speaking Aseba: the playground, `asebaswitch`, or a Thymio Device Manager
    /// port.
    Tcp {
        /// Host name or IP address (without brackets).
        host: String,
        /// TCP port.
        port: u16,
    },
    /// A serial device, such as a Thymio II on USB (`/dev/ttyACM0`).
    Serial {
        /// The device path.
        path: String,
    },
}

impl FromStr for RobotAddress {
    type Err = Error;

    fn from_str(input: &str) -> Result<Self, Error> {
        let bad = |reason: &str| Error::InvalidAddress {
            input: input.to_owned(),
            reason: reason.to_owned(),
        };
        if let Some(rest) = input.strip_prefix("tcp:") {
            if rest.contains(';') {
                return Err(bad(
                    "the Dashel form HOST;PORT is not accepted, write tcp:HOST:PORT",
                ));
            }
            let (host, port) = if let Some(after) = rest.strip_prefix('[') {
                let (host, tail) = after
                    .split_once(']')
                    .ok_or_else(|| bad("missing ']' after the IPv6 host"))?;
                let port = tail
                    .strip_prefix(':')
                    .ok_or_else(|| bad("missing ':PORT' after the host"))?;
                (host, port)
            } else {
                let (host, port) = rest
                    .rsplit_once(':')
                    .ok_or_else(|| bad("missing ':PORT' after the host"))?;
                if host.contains(':') {
                    return Err(bad("an IPv6 host must be written in brackets, [::1]"));
                }
                (host, port)
            };
            if host.is_empty() {
                return Err(bad("empty host"));
            }
            if host.chars().any(char::is_whitespace) {
                return Err(bad("the host contains white space"));
            }
            let port: u16 = port
                .parse()
                .map_err(|_| bad(&format!("port {port:?} is not a number from 1 to 65535")))?;
            if port == 0 {
                return Err(bad("port 0 is not a port one can connect to"));
            }
            Ok(RobotAddress::Tcp {
                host: host.to_owned(),
                port,
            })
        } else if let Some(path) = input.strip_prefix("serial:") {
            if path.is_empty() {
                return Err(bad("empty serial device path"));
            }
            Ok(RobotAddress::Serial {
                path: path.to_owned(),
            })
        } else if input.starts_with("ser:") {
            Err(bad(
                "the Dashel form ser:device=... is not accepted, write serial:PATH",
            ))
        } else {
            Err(bad("unknown scheme"))
        }
    }
}

impl fmt::Display for RobotAddress {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RobotAddress::Tcp { host, port } if host.contains(':') => {
                write!(f, "tcp:[{host}]:{port}")
            }
            RobotAddress::Tcp { host, port } => write!(f, "tcp:{host}:{port}"),
            RobotAddress::Serial { path } => write!(f, "serial:{path}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tcp(host: &str, port: u16) -> RobotAddress {
        RobotAddress::Tcp {
            host: host.into(),
            port,
        }
    }

    #[test]
    fn parses_and_round_trips() {
        for (text, want) in [
            ("tcp:127.0.0.1:33334", tcp("127.0.0.1", 33334)),
            ("tcp:localhost:1", tcp("localhost", 1)),
            ("tcp:[::1]:33333", tcp("::1", 33333)),
            (
                "serial:/dev/ttyACM0",
                RobotAddress::Serial {
                    path: "/dev/ttyACM0".into(),
                },
            ),
            (
                "serial:COM3",
                RobotAddress::Serial {
                    path: "COM3".into(),
                },
            ),
        ] {
            let got: RobotAddress = text.parse().unwrap();
            assert_eq!(got, want, "{text}");
            assert_eq!(got.to_string(), text);
        }
    }

    #[test]
    fn refuses_everything_else_with_a_reason() {
        for (text, reason) in [
            ("", "unknown scheme"),
            ("127.0.0.1:33333", "unknown scheme"),
            ("udp:host:1", "unknown scheme"),
            ("TCP:host:1", "unknown scheme"),
            ("tcp:", "missing ':PORT'"),
            ("tcp:host", "missing ':PORT'"),
            ("tcp::33333", "empty host"),
            ("tcp:host:", "is not a number"),
            ("tcp:host:0", "port 0"),
            ("tcp:host:65536", "is not a number"),
            ("tcp:host:-1", "is not a number"),
            ("tcp:host:12ab", "is not a number"),
            ("tcp:a b:1", "white space"),
            ("tcp:::1:5", "brackets"),
            ("tcp:[::1:5", "missing ']'"),
            ("tcp:[::1]5", "missing ':PORT'"),
            ("tcp:localhost;33333", "Dashel"),
            ("ser:device=/dev/ttyACM0", "Dashel"),
            ("serial:", "empty serial"),
        ] {
            let err = text.parse::<RobotAddress>().unwrap_err();
            let msg = err.to_string();
            assert!(msg.contains(reason), "{text:?}: {msg}");
            assert!(msg.contains("tcp:HOST:PORT or serial:PATH"), "{msg}");
        }
    }
}
