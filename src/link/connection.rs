//! Connection URLs and opening them through the `mavlink` crate.
//!
//! mavplan accepts `udpin:HOST:PORT` (listen; the vehicle sends first), `udpout:HOST:PORT`,
//! `tcpin:HOST:PORT` (wait for the vehicle to connect), `tcpout:HOST:PORT` and
//! `serial:PATH:BAUD`. The URL is checked here first so that a typo gets a message that says
//! what a URL looks like, instead of the crate's bare "Protocol unsupported".

use std::time::Duration;

use mavlink::dialects::common::MavMessage;
use mavlink::{AsyncConnection, AsyncMavConnection};

use super::error::LinkError;
use super::signing;

/// The transport of a connection URL.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scheme {
    /// Listen for UDP; replies go to whoever sent last.
    UdpIn,
    /// Send UDP to a fixed address.
    UdpOut,
    /// Listen for one TCP client.
    TcpIn,
    /// Connect to a TCP server.
    TcpOut,
    /// A serial port.
    Serial,
}

/// A checked connection URL.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Endpoint {
    /// The transport.
    pub scheme: Scheme,
    /// The URL as given.
    pub url: String,
}

impl Endpoint {
    /// Whether nothing can be sent before the vehicle has sent something (UDP listening learns
    /// the vehicle's address from its first packet).
    pub fn must_hear_first(&self) -> bool {
        self.scheme == Scheme::UdpIn
    }
}

/// Check a connection URL.
pub fn parse_url(url: &str) -> Result<Endpoint, LinkError> {
    let bad = |reason: &str| LinkError::BadUrl {
        url: url.to_string(),
        reason: reason.to_string(),
    };
    let (scheme_text, address) = url
        .split_once(':')
        .ok_or_else(|| bad("it has no `scheme:` prefix"))?;
    let scheme = match scheme_text {
        "udpin" => Scheme::UdpIn,
        "udpout" => Scheme::UdpOut,
        "tcpin" => Scheme::TcpIn,
        "tcpout" => Scheme::TcpOut,
        "serial" => Scheme::Serial,
        _ => {
            return Err(bad(&format!(
                "`{scheme_text}` is not a transport mavplan knows"
            )))
        }
    };
    let (head, tail) = address.rsplit_once(':').ok_or_else(|| {
        bad(if scheme == Scheme::Serial {
            "it lacks `:BAUD`"
        } else {
            "it lacks `:PORT`"
        })
    })?;
    if head.is_empty() {
        return Err(bad(if scheme == Scheme::Serial {
            "the serial port path is empty"
        } else {
            "the host is empty"
        }));
    }
    if scheme == Scheme::Serial {
        match tail.parse::<u32>() {
            Ok(b) if b > 0 => {}
            _ => return Err(bad(&format!("`{tail}` is not a baud rate"))),
        }
    } else {
        let port = tail
            .parse::<u16>()
            .map_err(|_| bad(&format!("`{tail}` is not a port number (0-65535)")))?;
        if port == 0 && matches!(scheme, Scheme::UdpOut | Scheme::TcpOut) {
            return Err(bad("port 0 cannot be sent to"));
        }
    }
    Ok(Endpoint {
        scheme,
        url: url.to_string(),
    })
}

/// Open `endpoint`, waiting at most `wait` for a TCP connection (either way round), with
/// signing set up when `key` is given.
pub(crate) async fn open(
    endpoint: &Endpoint,
    wait: Duration,
    key: Option<[u8; 32]>,
) -> Result<AsyncConnection<MavMessage>, LinkError> {
    let connecting = mavlink::connect_async::<MavMessage>(&endpoint.url);
    let mut conn = match tokio::time::timeout(wait, connecting).await {
        Ok(Ok(conn)) => conn,
        Ok(Err(source)) => {
            return Err(LinkError::Connect {
                url: endpoint.url.clone(),
                source,
            })
        }
        Err(_) => {
            return Err(LinkError::NoVehicle {
                url: endpoint.url.clone(),
                waited: wait,
                what: if endpoint.scheme == Scheme::TcpIn {
                    "no TCP client connected"
                } else {
                    "the connection did not open"
                },
                hint: "check that the vehicle is running and uses this address",
            })
        }
    };
    match key {
        Some(key) => conn.setup_signing(Some(signing::config(key))),
        // Unsigned links also take MAVLink 1 vehicles; signing needs MAVLink 2 throughout.
        None => conn.set_allow_recv_any_version(true),
    }
    Ok(conn)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn good_urls_parse() {
        for (url, scheme) in [
            ("udpin:127.0.0.1:14550", Scheme::UdpIn),
            ("udpout:localhost:14550", Scheme::UdpOut),
            ("tcpin:0.0.0.0:5760", Scheme::TcpIn),
            ("tcpout:[::1]:5760", Scheme::TcpOut),
            ("serial:/dev/ttyUSB0:57600", Scheme::Serial),
            ("serial:COM3:115200", Scheme::Serial),
        ] {
            let e = parse_url(url).unwrap();
            assert_eq!(e.scheme, scheme, "{url}");
            assert_eq!(e.url, url);
        }
        assert!(parse_url("udpin:127.0.0.1:14550")
            .unwrap()
            .must_hear_first());
        assert!(!parse_url("udpout:127.0.0.1:14550")
            .unwrap()
            .must_hear_first());
    }

    #[test]
    fn bad_urls_say_what_is_wrong_and_what_a_url_looks_like() {
        for (url, says) in [
            ("127.0.0.1:14550", "not a transport"),
            ("udp:127.0.0.1:14550", "`udp` is not a transport"),
            ("udpin", "no `scheme:`"),
            ("udpout:127.0.0.1", "lacks `:PORT`"),
            ("tcpout:127.0.0.1:70000", "not a port number"),
            ("udpout:127.0.0.1:0", "port 0"),
            ("tcpout::5760", "host is empty"),
            ("serial:/dev/ttyUSB0", "lacks `:BAUD`"),
            ("serial:/dev/ttyUSB0:fast", "not a baud rate"),
        ] {
            let text = parse_url(url).unwrap_err().to_string();
            assert!(text.contains(says), "{url}: {text}");
            assert!(text.contains("udpin:HOST:PORT"), "{url}: {text}");
        }
    }
}
