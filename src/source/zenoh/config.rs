//! The configuration of the live zenoh source: [`ZenohSourceConfig`], its defaults (with units
//! and the reason for each), its validation (every problem at once, each naming its key) and its
//! translation into a `zenoh::Config`.
//!
//! Only the TCP transport is compiled into zenoh (`transport_tcp`), so endpoints must be
//! `tcp/<host>:<port>`. Multicast scouting is off by default: a daemon at a site talks to the
//! peers it is told about, and tests on one machine must not discover each other.

use serde::{Deserialize, Serialize};

/// zenoh session mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ZenohMode {
    /// A peer: listens and/or connects; `connect` endpoints are retried for ever (1 s, 2 s, then
    /// every 4 s), also after the remote end restarts. The default: sensors' gateways and the
    /// daemon talk directly, no router needed.
    #[default]
    Peer,
    /// A client of a zenoh router: `connect` must name the router; `open` fails if no router is
    /// reachable (zenoh's client default), and a lost router is reconnected.
    Client,
}

impl ZenohMode {
    fn as_str(self) -> &'static str {
        match self {
            ZenohMode::Peer => "peer",
            ZenohMode::Client => "client",
        }
    }
}

/// Default ring capacity in samples (zenoh messages): 4096 holds 4 s of 64 sensors sending
/// 10 blocks/s, enough to ride out a pause of the analysis without losing data, while bounding
/// memory to a few MB.
pub const DEFAULT_RING_CAPACITY: usize = 4096;

/// Default block length for assembling single-sample `sensor_msgs/msg/Imu` streams, s: 1 s
/// matches the replay assembler (`source::assembler`) so live and replayed Imu data analyse alike.
pub const DEFAULT_IMU_BLOCK_S: f64 = 1.0;

/// Upper bound accepted for `ring_capacity` (memory guard: 2^20 samples).
pub const MAX_RING_CAPACITY: usize = 1 << 20;

/// The live zenoh source's configuration (a TOML table; unknown keys are errors).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ZenohSourceConfig {
    /// `peer` (default) or `client`.
    #[serde(default)]
    pub mode: ZenohMode,
    /// Endpoints to listen on, e.g. `["tcp/127.0.0.1:7447"]`. Default none: the daemon connects
    /// out (firewall-friendly); publishers that connect to the daemon need one.
    #[serde(default)]
    pub listen: Vec<String>,
    /// Endpoints to connect to (retried until reachable). Default none.
    #[serde(default)]
    pub connect: Vec<String>,
    /// Key expression of the data subscription. Default `vib/<site>/*/accel` (the site is filled
    /// in at `open`). Use `vib/<site>/*/*` to also receive `…/imu` streams.
    #[serde(default)]
    pub key_expr: Option<String>,
    /// Key expression of the liveliness subscription (sensor presence). Default
    /// `vib/alive/<site>/*`.
    #[serde(default)]
    pub liveliness_key_expr: Option<String>,
    /// Key expression of the operator's train log (`source::trains`: JSON per passage with
    /// its time, tube and speed, for continuous calibration). Default `vib/<site>/trains`.
    #[serde(default)]
    pub trains_key_expr: Option<String>,
    /// Samples buffered between zenoh and the pipeline. Default [`DEFAULT_RING_CAPACITY`]. When
    /// full the oldest sample is dropped and counted (the subscriber never blocks zenoh).
    #[serde(default = "default_ring_capacity")]
    pub ring_capacity: usize,
    /// zenoh multicast scouting (UDP 224.0.0.224:7446). Default false: explicit endpoints only.
    #[serde(default)]
    pub multicast_scouting: bool,
    /// Block length for Imu streams, s. Default [`DEFAULT_IMU_BLOCK_S`].
    #[serde(default = "default_imu_block_s")]
    pub imu_block_s: f64,
}

fn default_ring_capacity() -> usize {
    DEFAULT_RING_CAPACITY
}

fn default_imu_block_s() -> f64 {
    DEFAULT_IMU_BLOCK_S
}

impl Default for ZenohSourceConfig {
    fn default() -> Self {
        ZenohSourceConfig {
            mode: ZenohMode::Peer,
            listen: Vec::new(),
            connect: Vec::new(),
            key_expr: None,
            liveliness_key_expr: None,
            trains_key_expr: None,
            ring_capacity: DEFAULT_RING_CAPACITY,
            multicast_scouting: false,
            imu_block_s: DEFAULT_IMU_BLOCK_S,
        }
    }
}

/// Checks one endpoint: `tcp/<host>:<port>` with an optional `#…` config suffix.
fn endpoint_problem(e: &str) -> Option<String> {
    let Some((proto, rest)) = e.split_once('/') else {
        return Some(format!("{e:?} is not an endpoint (expected tcp/<host>:<port>)"));
    };
    if proto != "tcp" {
        return Some(format!(
            "{e:?}: protocol {proto:?} is not compiled in (only tcp; expected tcp/<host>:<port>)"
        ));
    }
    let addr = rest.split(['#', '?']).next().unwrap_or("");
    let port = addr.rsplit_once(':').map(|(_, p)| p);
    match port.map(str::parse::<u16>) {
        Some(Ok(_)) => None,
        _ => Some(format!("{e:?}: missing or invalid port (expected tcp/<host>:<port>)")),
    }
}

fn key_expr_problem(k: &str) -> Option<String> {
    match ::zenoh::key_expr::KeyExpr::try_from(k.to_string()) {
        Ok(_) => None,
        Err(e) => Some(format!("{k:?} is not a valid key expression: {e}")),
    }
}

impl ZenohSourceConfig {
    /// Every problem of the configuration, each prefixed with its key (`listen[0]: …`). Empty
    /// when the configuration is usable.
    pub fn validate(&self) -> Vec<String> {
        self.validate_at("")
    }

    /// As [`validate`](Self::validate), with `prefix` (e.g. `sources.zenoh.`) before each key.
    pub fn validate_at(&self, prefix: &str) -> Vec<String> {
        let mut out = Vec::new();
        for (name, list) in [("listen", &self.listen), ("connect", &self.connect)] {
            for (i, e) in list.iter().enumerate() {
                if let Some(p) = endpoint_problem(e) {
                    out.push(format!("{prefix}{name}[{i}]: {p}"));
                }
            }
        }
        if self.mode == ZenohMode::Client && self.connect.is_empty() {
            out.push(format!(
                "{prefix}connect: mode \"client\" needs at least one router endpoint"
            ));
        }
        if self.mode == ZenohMode::Peer
            && self.listen.is_empty()
            && self.connect.is_empty()
            && !self.multicast_scouting
        {
            out.push(format!(
                "{prefix}listen: a peer with no listen, no connect endpoint and multicast scouting \
                 off can reach nobody; set listen or connect"
            ));
        }
        for (name, k) in [
            ("key_expr", &self.key_expr),
            ("liveliness_key_expr", &self.liveliness_key_expr),
            ("trains_key_expr", &self.trains_key_expr),
        ] {
            if let Some(p) = k.as_deref().and_then(key_expr_problem) {
                out.push(format!("{prefix}{name}: {p}"));
            }
        }
        if self.ring_capacity == 0 || self.ring_capacity > MAX_RING_CAPACITY {
            out.push(format!(
                "{prefix}ring_capacity: {} is outside 1..={MAX_RING_CAPACITY}",
                self.ring_capacity
            ));
        }
        if !(self.imu_block_s.is_finite() && self.imu_block_s > 0.0 && self.imu_block_s <= 60.0) {
            out.push(format!("{prefix}imu_block_s: {} is outside (0, 60] s", self.imu_block_s));
        }
        out
    }

    /// The data key expression for `site`.
    pub fn data_key_expr(&self, site: &str) -> String {
        self.key_expr.clone().unwrap_or_else(|| format!("vib/{site}/*/accel"))
    }

    /// The liveliness key expression for `site`.
    pub fn liveliness_key(&self, site: &str) -> String {
        self.liveliness_key_expr.clone().unwrap_or_else(|| format!("vib/alive/{site}/*"))
    }

    /// The train-log key expression for `site`.
    pub fn trains_key(&self, site: &str) -> String {
        self.trains_key_expr.clone().unwrap_or_else(|| format!("vib/{site}/trains"))
    }

    /// The zenoh configuration (mode, endpoints, scouting). Errors name the key that zenoh
    /// rejected.
    pub fn to_zenoh_config(&self) -> Result<::zenoh::Config, ZenohConfigError> {
        let mut c = ::zenoh::Config::default();
        let mut set = |key: &'static str, value: String| {
            c.insert_json5(key, &value).map_err(|e| ZenohConfigError {
                key,
                value: value.clone(),
                reason: e.to_string(),
            })
        };
        set("mode", format!("{:?}", self.mode.as_str()))?;
        set("listen/endpoints", json_list(&self.listen))?;
        set("connect/endpoints", json_list(&self.connect))?;
        set("scouting/multicast/enabled", self.multicast_scouting.to_string())?;
        Ok(c)
    }
}

/// A setting that zenoh rejected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("zenoh config {key} = {value}: {reason}")]
pub struct ZenohConfigError {
    /// The zenoh configuration key.
    pub key: &'static str,
    /// The value (JSON5) metrovib set.
    pub value: String,
    /// zenoh's reason.
    pub reason: String,
}

fn json_list(v: &[String]) -> String {
    let items: Vec<String> = v.iter().map(|s| format!("{s:?}")).collect();
    format!("[{}]", items.join(","))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_from_empty_toml_and_unknown_keys() {
        let c: ZenohSourceConfig = toml::from_str("listen = [\"tcp/127.0.0.1:7447\"]").unwrap();
        assert_eq!(c.mode, ZenohMode::Peer);
        assert_eq!(c.ring_capacity, DEFAULT_RING_CAPACITY);
        assert!(!c.multicast_scouting);
        assert_eq!(c.data_key_expr("s1"), "vib/s1/*/accel");
        assert_eq!(c.liveliness_key("s1"), "vib/alive/s1/*");
        assert!(c.validate().is_empty(), "{:?}", c.validate());
        assert!(c.to_zenoh_config().is_ok());
        let e = toml::from_str::<ZenohSourceConfig>("mode = \"client\"\nlisten_on = []")
            .unwrap_err()
            .to_string();
        assert!(e.contains("listen_on"), "{e}");
    }

    #[test]
    fn validate_reports_every_problem_with_its_key() {
        let c = ZenohSourceConfig {
            mode: ZenohMode::Client,
            listen: vec!["udp/127.0.0.1:7447".into(), "tcp/127.0.0.1".into()],
            connect: vec![],
            key_expr: Some("vib//x".into()),
            liveliness_key_expr: None,
            trains_key_expr: None,
            ring_capacity: 0,
            multicast_scouting: false,
            imu_block_s: -1.0,
        };
        let p = c.validate_at("zenoh.");
        let keys: Vec<&str> = p.iter().map(|s| s.split(':').next().unwrap()).collect();
        assert_eq!(
            keys,
            [
                "zenoh.listen[0]",
                "zenoh.listen[1]",
                "zenoh.connect",
                "zenoh.key_expr",
                "zenoh.ring_capacity",
                "zenoh.imu_block_s"
            ],
            "{p:?}"
        );
        assert!(p[0].contains("only tcp"), "{}", p[0]);
    }
}
