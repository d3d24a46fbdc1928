//! Where a robot is: `tcp:HOST:PORT` or `serial:PATH` for the link ([`RobotAddress`]), and
//! `#N` after it for one node behind that link ([`NodeAddress`]).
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

/// The serial ports a Thymio II on USB (or its wireless dongle) shows up as: `/dev/ttyACM*`,
/// in name order. Read from `/dev` rather than through libudev, so that the crate needs no C
/// library; elsewhere than Linux the list is empty.
pub fn serial_ports() -> Vec<RobotAddress> {
    serial_ports_in(std::path::Path::new("/dev"))
}

/// [`serial_ports`] in the folder `dev`.
fn serial_ports_in(dev: &std::path::Path) -> Vec<RobotAddress> {
    let Ok(entries) = std::fs::read_dir(dev) else {
        return Vec::new();
    };
    let mut names: Vec<String> = entries
        .filter_map(|e| e.ok())
        .filter_map(|e| e.file_name().into_string().ok())
        .filter(|n| n.starts_with("ttyACM"))
        .collect();
    names.sort_by_key(|n| (n.len(), n.clone()));
    names
        .into_iter()
        .map(|n| RobotAddress::Serial {
            path: dev.join(n).display().to_string(),
        })
        .collect()
}

/// One node behind a link: `tcp:HOST:PORT#N`, `serial:PATH#N`, or the link alone when it
/// leads to a single robot.
///
/// Several robots behind one address are how Thymio's wireless dongles and Aseba switches
/// present them; each answers with its own node id.
///
/// ```
/// use hpl_robot::NodeAddress;
///
/// let a: NodeAddress = "tcp:127.0.0.1:33334#2".parse().unwrap();
/// assert_eq!(a.node, Some(2));
/// assert_eq!(a.link.to_string(), "tcp:127.0.0.1:33334");
/// assert_eq!(a.to_string(), "tcp:127.0.0.1:33334#2");
/// let s: NodeAddress = "serial:/dev/ttyACM0".parse().unwrap();
/// assert_eq!(s.node, None);
/// assert!("tcp:127.0.0.1:33334#two".parse::<NodeAddress>().is_err());
/// ```
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct NodeAddress {
    /// The link.
    pub link: RobotAddress,
    /// The node id, when one is named.
    pub node: Option<u16>,
}

impl NodeAddress {
    /// The node `node` behind `link`.
    pub fn new(link: RobotAddress, node: Option<u16>) -> NodeAddress {
        NodeAddress { link, node }
    }
}

impl From<RobotAddress> for NodeAddress {
    fn from(link: RobotAddress) -> NodeAddress {
        NodeAddress { link, node: None }
    }
}

impl FromStr for NodeAddress {
    type Err = Error;

    fn from_str(input: &str) -> Result<Self, Error> {
        let Some((link, node)) = input.rsplit_once('#') else {
            return Ok(NodeAddress {
                link: input.parse()?,
                node: None,
            });
        };
        let node =
            node.parse::<u16>()
                .ok()
                .filter(|&n| n > 0)
                .ok_or_else(|| Error::InvalidAddress {
                    input: input.to_owned(),
                    reason: format!("after '#' comes a node id from 1 to 65535, not {node:?}"),
                })?;
        Ok(NodeAddress {
            link: link.parse()?,
            node: Some(node),
        })
    }
}

impl fmt::Display for NodeAddress {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.node {
            Some(node) => write!(f, "{}#{node}", self.link),
            None => write!(f, "{}", self.link),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn serial_ports_are_the_acm_devices_in_number_order() {
        let dev = std::env::temp_dir().join(format!("hpl-dev-test-{}", std::process::id()));
        std::fs::create_dir_all(&dev).unwrap();
        for name in ["ttyACM10", "ttyS0", "ttyACM2", "ttyACM0", "ttyUSB0"] {
            std::fs::write(dev.join(name), "").unwrap();
        }
        let found: Vec<String> = serial_ports_in(&dev)
            .iter()
            .map(ToString::to_string)
            .collect();
        let want: Vec<String> = ["ttyACM0", "ttyACM2", "ttyACM10"]
            .iter()
            .map(|n| format!("serial:{}", dev.join(n).display()))
            .collect();
        assert_eq!(found, want);
        std::fs::remove_dir_all(&dev).unwrap();
        assert!(serial_ports_in(&dev).is_empty());
    }

    #[test]
    fn node_addresses_parse_and_round_trip() {
        for text in [
            "tcp:127.0.0.1:33334#2",
            "tcp:[::1]:33334#65535",
            "serial:/dev/ttyACM0#1",
            "serial:/dev/ttyACM0",
        ] {
            let a: NodeAddress = text.parse().unwrap();
            assert_eq!(a.to_string(), text);
        }
        for (text, reason) in [
            ("tcp:host:1#0", "node id from 1"),
            ("tcp:host:1#", "node id from 1"),
            ("tcp:host:1#x", "node id from 1"),
            ("tcp:host#2", "missing ':PORT'"),
        ] {
            let msg = text.parse::<NodeAddress>().unwrap_err().to_string();
            assert!(msg.contains(reason), "{text:?}: {msg}");
        }
    }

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
