//! The shutdown request as the worker's parts see it: a flag that is raised once (SIGTERM,
//! SIGINT, or whatever future the caller of [`crate::run`] passed) and that each part can check
//! or wait for.

use tokio::sync::watch;

/// Raises the flag.
#[derive(Debug)]
pub(crate) struct StopSender(watch::Sender<bool>);

/// Watches the flag.
#[derive(Debug, Clone)]
pub(crate) struct Stop(watch::Receiver<bool>);

/// A new, lowered flag.
pub(crate) fn channel() -> (StopSender, Stop) {
    let (tx, rx) = watch::channel(false);
    (StopSender(tx), Stop(rx))
}

impl StopSender {
    /// Asks every part to stop.
    pub(crate) fn raise(&self) {
        self.0.send_replace(true);
    }
}

impl Stop {
    /// Whether a stop was asked for.
    pub(crate) fn is_requested(&self) -> bool {
        *self.0.borrow()
    }

    /// Resolves once a stop is asked for (at once if it already was); never, if the sender is
    /// gone without asking.
    pub(crate) async fn requested(&mut self) {
        if self.0.wait_for(|stop| *stop).await.is_err() {
            std::future::pending::<()>().await;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[tokio::test]
    async fn a_raised_flag_is_seen_by_every_watcher_and_waits_end() {
        let (tx, mut a) = channel();
        let b = a.clone();
        assert!(!a.is_requested());
        tx.raise();
        a.requested().await;
        assert!(b.is_requested());
    }
}
