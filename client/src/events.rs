//! A live stream of a scene's (or every scene's) events.

use rummage_schemas::Encoding;
use rummage_schemas::bus::Event;
use zenoh::handlers::FifoChannelHandler;
use zenoh::pubsub::Subscriber;
use zenoh::sample::Sample;

use crate::error::ClientError;

/// Events as they are published; [`EventStream::next`] waits for the next one.
pub struct EventStream {
    pub(crate) subscriber: Subscriber<FifoChannelHandler<Sample>>,
}

impl std::fmt::Debug for EventStream {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("EventStream")
            .field("key", &self.subscriber.key_expr().as_str())
            .finish()
    }
}

impl EventStream {
    /// The next event; `None` once the session closed. A payload that does not decode is
    /// an error, and the stream goes on.
    pub async fn next(&mut self) -> Option<Result<Event, ClientError>> {
        let sample = self.subscriber.recv_async().await.ok()?;
        let encoding = Encoding::from_mime(&sample.encoding().to_string()).unwrap_or(Encoding::Json);
        Some(
            rummage_schemas::decode(&sample.payload().to_bytes(), encoding)
                .map_err(|e| ClientError::Codec(e.to_string())),
        )
    }
}
