//! A cancellation token for the long batch loops.
//!
//! A [`Cancel`] is a shared flag: clones see the same flag, so one clone can be handed to a
//! batch call running on other threads and another kept to call [`Cancel::cancel`] from
//! anywhere (a signal handler, a scheduler, a Python thread). The batch loops poll it once per
//! chunk of a few hundred samples, a relaxed atomic load, so polling costs nothing measurable;
//! a cancelled call returns [`Error::Cancelled`] and no partial result.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use crate::error::{Error, Result};

/// A cheap-to-clone cancellation flag (an `Arc<AtomicBool>`); see the module docs.
#[derive(Debug, Clone, Default)]
pub struct Cancel(Arc<AtomicBool>);

impl Cancel {
    /// A token that is not cancelled.
    pub fn new() -> Self {
        Cancel::default()
    }

    /// Requests cancellation; every clone sees it. Idempotent.
    pub fn cancel(&self) {
        // Relaxed is enough: the flag carries no data, and a loop that sees it one chunk late
        // only does one chunk more work.
        self.0.store(true, Ordering::Relaxed);
    }

    /// Whether [`Cancel::cancel`] was called on this token or a clone.
    pub fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }

    /// `Err(Error::Cancelled)` once cancelled: the poll of the batch loops.
    #[inline]
    pub fn check(&self) -> Result<()> {
        if self.is_cancelled() {
            Err(Error::Cancelled)
        } else {
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clones_share_the_flag() {
        let a = Cancel::new();
        let b = a.clone();
        assert!(!b.is_cancelled());
        assert_eq!(b.check(), Ok(()));
        a.cancel();
        assert!(b.is_cancelled());
        assert_eq!(b.check(), Err(Error::Cancelled));
    }
}
