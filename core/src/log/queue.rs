//! A bounded queue between two threads whose waits never allocate: a `VecDeque` reserved at
//! its bound behind a mutex, and two condition variables. (std's channels allocate when an
//! end first waits on them, in each new channel: how many allocations the closed loop made
//! then depended on whether the log's thread happened to be behind, so a test of the loop's
//! allocations depended on the machine's load.) Plumbing of the log; no paper equation.

use std::collections::VecDeque;
use std::sync::{Condvar, Mutex, MutexGuard};

/// A queue of at most `bound` items. Either side may close it: then `send` refuses, and `recv`
/// returns what is left, then `None`.
pub struct Queue<T> {
    state: Mutex<State<T>>,
    not_empty: Condvar,
    not_full: Condvar,
    bound: usize,
}

struct State<T> {
    items: VecDeque<T>,
    closed: bool,
}

impl<T> Queue<T> {
    /// An open, empty queue of at most `bound` (>= 1) items, its room reserved now.
    pub fn new(bound: usize) -> Self {
        let bound = bound.max(1);
        Queue { state: Mutex::new(State { items: VecDeque::with_capacity(bound), closed: false }), not_empty: Condvar::new(), not_full: Condvar::new(), bound }
    }

    fn lock(&self) -> MutexGuard<'_, State<T>> {
        // A thread that panicked holding the lock left the queue consistent (every change is
        // one push or pop): go on with it.
        self.state.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// Adds `item`, waiting while the queue is full; gives it back if the queue is closed.
    pub fn send(&self, item: T) -> Result<(), T> {
        let mut s = self.lock();
        while s.items.len() >= self.bound && !s.closed {
            s = self.not_full.wait(s).unwrap_or_else(|p| p.into_inner());
        }
        if s.closed {
            return Err(item);
        }
        s.items.push_back(item);
        self.not_empty.notify_one();
        Ok(())
    }

    /// Adds `item` if there is room and the queue is open; gives it back otherwise.
    pub fn try_send(&self, item: T) -> Result<(), T> {
        let mut s = self.lock();
        if s.closed || s.items.len() >= self.bound {
            return Err(item);
        }
        s.items.push_back(item);
        self.not_empty.notify_one();
        Ok(())
    }

    /// The oldest item, waiting while the queue is empty and open; `None` once it is closed and
    /// empty.
    pub fn recv(&self) -> Option<T> {
        let mut s = self.lock();
        loop {
            if let Some(item) = s.items.pop_front() {
                self.not_full.notify_one();
                return Some(item);
            }
            if s.closed {
                return None;
            }
            s = self.not_empty.wait(s).unwrap_or_else(|p| p.into_inner());
        }
    }

    /// The oldest item, if there is one now.
    pub fn try_recv(&self) -> Option<T> {
        let item = self.lock().items.pop_front();
        if item.is_some() {
            self.not_full.notify_one();
        }
        item
    }

    /// Closes the queue and wakes every waiter.
    pub fn close(&self) {
        self.lock().closed = true;
        self.not_empty.notify_all();
        self.not_full.notify_all();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    #[test]
    fn items_arrive_in_order_across_threads_with_the_bound_as_back_pressure() {
        let q = Arc::new(Queue::new(2));
        let q2 = Arc::clone(&q);
        let reader = std::thread::spawn(move || std::iter::from_fn(|| q2.recv()).collect::<Vec<u32>>());
        for i in 0..1000 {
            q.send(i).unwrap();
            assert!(q.lock().items.len() <= 2, "the bound holds");
        }
        q.close();
        assert_eq!(reader.join().unwrap(), (0..1000).collect::<Vec<_>>());
    }

    #[test]
    fn a_closed_queue_refuses_items_and_drains() {
        let q = Queue::new(3);
        q.send(1).unwrap();
        assert_eq!(q.try_send(2), Ok(()));
        q.close();
        assert_eq!(q.send(3), Err(3));
        assert_eq!(q.try_send(4), Err(4));
        assert_eq!((q.recv(), q.try_recv(), q.recv()), (Some(1), Some(2), None));
        let full = Queue::new(1);
        full.send(1).unwrap();
        assert_eq!(full.try_send(2), Err(2), "no room");
    }
}
