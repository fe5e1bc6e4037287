//! The zenoh alert sink: every [`Notification`] is published as JSON on `vib/<site>/alerts`.
//!
//! This file owns that transport. The payload is `serde_json` of the [`Notification`] exactly
//! (field names as in `alert::Notification`, `severity`/`status` in snake_case), encoding
//! `application/json`, congestion control **Block** (an alert must not be dropped by zenoh's
//! queue under load; the dispatcher runs this sink on its own thread, so blocking here never
//! stalls the pipeline) and priority `DataHigh`. The publisher is declared once on the session
//! shared with the live source ([`crate::source::zenoh::ZenohSource::session`]); `deliver`
//! blocks via [`zenoh::Wait`]. Subscribers see the same bytes for a retried `seq` (idempotent by
//! `seq` on their side).

use super::{AlertSink, SinkError};
use crate::alert::Notification;
use zenoh::bytes::Encoding;
use zenoh::pubsub::Publisher;
use zenoh::qos::{CongestionControl, Priority};
use zenoh::{Session, Wait};

const NAME: &str = "zenoh";

/// Publishes notifications on `vib/<site>/alerts`; see the file documentation.
pub struct ZenohAlertSink {
    session: Session,
    publisher: Publisher<'static>,
    key: String,
}

/// The alert key of a site.
pub fn alerts_key(site: &str) -> String {
    format!("vib/{site}/alerts")
}

impl ZenohAlertSink {
    /// Declares the publisher on `vib/<site>/alerts`. Blocking (call it outside async code or in
    /// `spawn_blocking`). Errors: an invalid site (not a key chunk) or a closed session.
    pub fn new(session: Session, site: &str) -> Result<Self, SinkError> {
        if site.is_empty() || site.contains(['/', '*', '$', '?', '#']) {
            return Err(SinkError::Permanent {
                sink: NAME.into(),
                reason: format!("site {site:?} cannot be a key-expression chunk"),
            });
        }
        let key = alerts_key(site);
        let publisher = session
            .declare_publisher(key.clone())
            .encoding(Encoding::APPLICATION_JSON)
            .congestion_control(CongestionControl::Block)
            .priority(Priority::DataHigh)
            .wait()
            .map_err(|e| SinkError::Permanent {
                sink: NAME.into(),
                reason: format!("declaring the publisher on {key}: {e}"),
            })?;
        Ok(ZenohAlertSink { session, publisher, key })
    }

    /// The key notifications are published on.
    pub fn key(&self) -> &str {
        &self.key
    }

    /// Whether any subscriber currently matches the key (blocking; `false` on error). Useful for
    /// a health page: publishing to nobody is not an error in zenoh.
    pub fn has_subscribers(&self) -> bool {
        self.publisher.matching_status().wait().map(|m| m.matching()).unwrap_or(false)
    }
}

impl AlertSink for ZenohAlertSink {
    fn name(&self) -> &str {
        NAME
    }

    /// Publishes the JSON. A closed session is permanent (nothing will ever be delivered through
    /// it); any other zenoh error is transient.
    fn deliver(&mut self, n: &Notification) -> Result<(), SinkError> {
        let json = serde_json::to_vec(n).map_err(|e| SinkError::Permanent {
            sink: NAME.into(),
            reason: format!("notification seq {} not serialisable: {e}", n.seq),
        })?;
        if self.session.is_closed() {
            return Err(SinkError::Permanent {
                sink: NAME.into(),
                reason: format!("session closed; notification seq {} not published", n.seq),
            });
        }
        self.publisher.put(json).wait().map_err(|e| SinkError::Transient {
            sink: NAME.into(),
            reason: format!("publishing seq {} on {}: {e}", n.seq, self.key),
        })
    }
}
