//! Which Zenoh sessions speak for a daemon: the ones a daemon's session token names
//! (`rummage/@daemons/<id>/session/<zid>`). A reply from any other session is dropped, so
//! that another peer on the bus cannot answer in a daemon's place. The tokens are the trust
//! anchor: the access control must let only daemons hold `rummage/@daemons/**` tokens
//! (`deploy/secure` does).

use std::collections::HashSet;
use std::sync::Mutex;
use std::time::Duration;

use rummage_schemas::keys;
use zenoh::Session;

use crate::error::ClientError;

/// The Zenoh session ids of the daemons seen, as their tokens name them.
#[derive(Debug, Default)]
pub(crate) struct Daemons {
    zids: Mutex<HashSet<String>>,
}

impl Daemons {
    /// Whether a session token named `zid` when last looked.
    pub(crate) fn knows(&self, zid: &str) -> bool {
        self.zids.lock().is_ok_and(|zids| zids.contains(zid))
    }

    /// Looks at the daemons' session tokens alive now, and keeps what they name.
    pub(crate) async fn refresh(&self, session: &Session, timeout: Duration) -> Result<(), ClientError> {
        let replies = session
            .liveliness()
            .get(keys::every_daemon_session())
            .timeout(timeout)
            .await
            .map_err(|e| ClientError::Zenoh(e.to_string()))?;
        let mut seen = HashSet::new();
        while let Ok(reply) = replies.recv_async().await {
            if let Ok(sample) = reply.result()
                && let Some((_, zid)) = keys::session_of_token(sample.key_expr().as_str())
            {
                seen.insert(zid.to_string());
            }
        }
        if let Ok(mut zids) = self.zids.lock() {
            *zids = seen;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_unseen_session_is_not_known() {
        let daemons = Daemons::default();
        assert!(!daemons.knows("a1b2"));
        daemons.zids.lock().unwrap().insert("a1b2".into());
        assert!(daemons.knows("a1b2"));
        assert!(!daemons.knows("a1b3"));
    }
}
