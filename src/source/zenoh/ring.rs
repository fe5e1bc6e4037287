//! The bounded hand-over between zenoh's receive threads and the pipeline: a drop-oldest ring.
//!
//! This file owns [`DropOldestRing`]. `push` never blocks and never waits on the consumer (zenoh
//! calls it from its RX task; blocking there would stall the whole session): when the ring is
//! full the **oldest** item is discarded and counted in [`DropOldestRing::dropped`], so the
//! pipeline always sees the freshest data and the loss is visible as a metric. `pop` is async and
//! wakes on the next push or on close. The lock is held only for a `VecDeque` push/pop.

use std::collections::VecDeque;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Mutex, PoisonError};
use tokio::sync::Notify;

/// A bounded multi-producer ring; full → drop oldest, counted. See the file documentation.
#[derive(Debug)]
pub struct DropOldestRing<T> {
    items: Mutex<VecDeque<T>>,
    capacity: usize,
    pushed: AtomicU64,
    dropped: AtomicU64,
    closed: AtomicBool,
    notify: Notify,
}

impl<T> DropOldestRing<T> {
    /// A ring holding at most `capacity` items (at least 1).
    pub fn new(capacity: usize) -> DropOldestRing<T> {
        let capacity = capacity.max(1);
        DropOldestRing {
            items: Mutex::new(VecDeque::with_capacity(capacity.min(4096))),
            capacity,
            pushed: AtomicU64::new(0),
            dropped: AtomicU64::new(0),
            closed: AtomicBool::new(false),
            notify: Notify::new(),
        }
    }

    /// Adds an item without blocking; if the ring is full the oldest item is dropped (counted).
    /// Returns `true` if an item was dropped.
    pub fn push(&self, item: T) -> bool {
        let dropped = {
            // A poisoned lock only means another thread panicked mid push/pop of a VecDeque,
            // which leaves it consistent: keep using it.
            let mut q = self.items.lock().unwrap_or_else(PoisonError::into_inner);
            let dropped = if q.len() >= self.capacity { q.pop_front().is_some() } else { false };
            q.push_back(item);
            dropped
        };
        self.pushed.fetch_add(1, Ordering::Relaxed);
        if dropped {
            self.dropped.fetch_add(1, Ordering::Relaxed);
        }
        self.notify.notify_one();
        dropped
    }

    /// Takes the oldest item if there is one.
    pub fn try_pop(&self) -> Option<T> {
        self.items.lock().unwrap_or_else(PoisonError::into_inner).pop_front()
    }

    /// Waits for the next item; `None` once the ring is closed and empty.
    pub async fn pop(&self) -> Option<T> {
        loop {
            let notified = self.notify.notified();
            if let Some(item) = self.try_pop() {
                return Some(item);
            }
            if self.closed.load(Ordering::Acquire) {
                return self.try_pop();
            }
            notified.await;
        }
    }

    /// Marks the ring closed (no more pushes expected) and wakes the consumer.
    pub fn close(&self) {
        self.closed.store(true, Ordering::Release);
        self.notify.notify_waiters();
        self.notify.notify_one();
    }

    pub fn is_closed(&self) -> bool {
        self.closed.load(Ordering::Acquire)
    }

    /// Items pushed so far (including those later dropped).
    pub fn pushed(&self) -> u64 {
        self.pushed.load(Ordering::Relaxed)
    }

    /// Items dropped by overflow so far.
    pub fn dropped(&self) -> u64 {
        self.dropped.load(Ordering::Relaxed)
    }

    /// Items waiting.
    pub fn len(&self) -> usize {
        self.items.lock().unwrap_or_else(PoisonError::into_inner).len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn capacity(&self) -> usize {
        self.capacity
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn full_ring_drops_oldest_and_counts() {
        let r = DropOldestRing::new(3);
        for i in 0..10 {
            r.push(i);
        }
        assert_eq!((r.pushed(), r.dropped(), r.len()), (10, 7, 3));
        assert_eq!(
            [r.try_pop(), r.try_pop(), r.try_pop(), r.try_pop()],
            [Some(7), Some(8), Some(9), None]
        );
    }

    #[tokio::test]
    async fn pop_wakes_on_push_and_ends_on_close() {
        let r = std::sync::Arc::new(DropOldestRing::new(2));
        let r2 = r.clone();
        let h = tokio::spawn(async move {
            let a = r2.pop().await;
            let b = r2.pop().await;
            (a, b)
        });
        tokio::task::yield_now().await;
        r.push(5);
        r.close();
        assert_eq!(h.await.unwrap(), (Some(5), None));
    }
}
