//! Between the thread that drains the bus and the one that logs to rerun: the bus side never
//! waits, so a slow viewer cannot fill a subscriber buffer and stall the loop (the bus's
//! publishers wait on a full buffer). With `keep_all` (an .rrd file) every frame is kept; for a
//! live viewer only the newest car frame waits, the older ones are dropped and counted. Texts
//! (the coach's words, trial starts) are never dropped while the logging thread runs. When it
//! fails (its sink broke), the mailbox is closed: what it held and everything put after is
//! dropped and counted, so that a broken view does not grow the process's memory until the
//! session ends.

use std::collections::VecDeque;
use std::sync::{Condvar, Mutex};

/// What the logging thread is given: the car's frames (the ones a live viewer may skip) and
/// notes (never skipped).
#[derive(Debug, Clone, PartialEq)]
pub enum Item<F, T> {
    Frame(F),
    Note(T),
    End,
}

struct State<F, T> {
    items: VecDeque<Item<F, T>>,
    skipped: u64,
    closed: bool,
    dropped: u64,
}

pub struct Mailbox<F, T> {
    queue: Mutex<State<F, T>>,
    ready: Condvar,
    keep_all: bool,
}

impl<F, T> Mailbox<F, T> {
    pub fn new(keep_all: bool) -> Self {
        Self {
            queue: Mutex::new(State {
                items: VecDeque::new(),
                skipped: 0,
                closed: false,
                dropped: 0,
            }),
            ready: Condvar::new(),
            keep_all,
        }
    }

    /// Adds an item; a frame replaces the frames not yet taken unless every frame is kept.
    pub fn put(&self, item: Item<F, T>) {
        let mut q = self.queue.lock().unwrap_or_else(|e| e.into_inner());
        if q.closed {
            q.dropped += 1;
            return;
        }
        if !self.keep_all && matches!(item, Item::Frame(_)) {
            let before = q.items.len();
            q.items.retain(|i| !matches!(i, Item::Frame(_)));
            q.skipped += (before - q.items.len()) as u64;
        }
        q.items.push_back(item);
        self.ready.notify_one();
    }

    /// The next item, waiting for one.
    pub fn take(&self) -> Item<F, T> {
        let mut q = self.queue.lock().unwrap_or_else(|e| e.into_inner());
        loop {
            if let Some(item) = q.items.pop_front() {
                return item;
            }
            q = self.ready.wait(q).unwrap_or_else(|e| e.into_inner());
        }
    }

    /// Frames dropped so far.
    pub fn skipped(&self) -> u64 {
        self.queue.lock().unwrap_or_else(|e| e.into_inner()).skipped
    }

    /// The logging thread has stopped: drop what waits and whatever comes.
    pub fn close(&self) {
        let mut q = self.queue.lock().unwrap_or_else(|e| e.into_inner());
        q.closed = true;
        q.dropped += q.items.len() as u64;
        q.items = VecDeque::new();
    }

    /// Items dropped because the mailbox was closed.
    pub fn dropped(&self) -> u64 {
        self.queue.lock().unwrap_or_else(|e| e.into_inner()).dropped
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_live_mailbox_keeps_the_newest_frame_and_every_note() {
        let m: Mailbox<u32, &str> = Mailbox::new(false);
        m.put(Item::Frame(1));
        m.put(Item::Note("a"));
        m.put(Item::Frame(2));
        m.put(Item::Frame(3));
        assert_eq!(m.skipped(), 2);
        assert_eq!(m.take(), Item::Note("a"));
        assert_eq!(m.take(), Item::Frame(3));
    }

    #[test]
    fn a_closed_mailbox_holds_nothing_and_counts_what_it_dropped() {
        let m: Mailbox<u32, &str> = Mailbox::new(true);
        m.put(Item::Frame(1));
        m.put(Item::Note("a"));
        m.close();
        for i in 0..1000 {
            m.put(Item::Frame(i));
        }
        m.put(Item::End);
        assert_eq!(m.dropped(), 2 + 1000 + 1);
        assert!(m.queue.lock().unwrap().items.is_empty());
    }

    #[test]
    fn a_file_mailbox_keeps_every_frame_in_order() {
        let m: Mailbox<u32, &str> = Mailbox::new(true);
        for i in 0..5 {
            m.put(Item::Frame(i));
        }
        m.put(Item::End);
        assert_eq!(m.skipped(), 0);
        for i in 0..5 {
            assert_eq!(m.take(), Item::Frame(i));
        }
        assert_eq!(m.take(), Item::End);
    }
}
