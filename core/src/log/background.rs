//! A [`Sink`] that runs another sink on a thread of its own (BENCHMARKS.md, the log's cost): the
//! closed loop copies each record into a batch, hands the batch over when it is full and goes
//! on, while the MCAP's own work (zstd compression of the chunks, their indexes and CRCs, the
//! file I/O) runs beside it. Batches, not records, cross the threads: one hand-over (and one
//! wake-up of the thread) per [`BATCH_BYTES`] of messages, not per message. No paper equation:
//! this is plumbing, kept out of the loop's time.
//!
//! - **Same bytes.** Records reach the inner sink in the order they were written, on one
//!   thread, so the file is byte for byte what the inner sink writes when called directly
//!   (`tests/mcap_log.rs` compares the two files of one run).
//! - **No allocation per record**: a fixed set of batches, made with room for
//!   [`BATCH_BYTES`] and more when the sink starts, goes to the thread and comes back. The
//!   queue's bound ([`IN_FLIGHT`]) is the back-pressure: the loop waits on it when the thread is
//!   that far behind, and the ring then still holds at least two batches.
//! - **Waits that allocate nothing**: the loop and the thread meet only on [`Queue`]s made when
//!   the sink starts (not std's channels, which allocate when an end first waits), so the
//!   loop's allocations do not depend on whether the thread happened to be behind.
//! - **Errors.** The first error of the inner sink (which names the file) is returned by the
//!   next call on this side, so the run stops there; later calls repeat its text. Later records
//!   are dropped, and `finish` (or `Drop`) still finalizes the inner sink with what it has,
//!   then returns that first error if no call returned it yet, else the finalization's own
//!   result.

use super::sink::Sink;
use crate::error::{Error, Result};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use super::queue::Queue;
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

/// Batches in flight at most; the loop waits when the thread is this far behind.
pub const IN_FLIGHT: usize = 4;
/// The batches that exist: in flight, in the thread's hands, and at least two in the ring.
const BATCHES: usize = IN_FLIGHT + 3;
/// A batch is handed over once it holds this many bytes of messages (or before any other
/// record, and at `finish`).
pub const BATCH_BYTES: usize = 64 * 1024;

/// Messages written one after the other: their bytes end to end, and per message its channel,
/// sequence, log time and end offset in `data`.
#[derive(Default)]
struct Batch {
    data: Vec<u8>,
    messages: Vec<(u16, u32, u64, usize)>,
}

impl Batch {
    /// A batch that holds a full batch of messages without growing (twice the bytes, and the
    /// count of 16-byte messages: the smallest the log writes are about 100 bytes).
    fn with_room() -> Self {
        Batch { data: Vec::with_capacity(2 * BATCH_BYTES), messages: Vec::with_capacity(BATCH_BYTES / 16) }
    }
}

/// What the thread is asked to do, in order.
enum Op {
    AddChannel {
        topic: String,
        schema_name: String,
        schema_encoding: String,
        schema_data: Vec<u8>,
        message_encoding: String,
    },
    Write(Batch),
    Metadata { name: String, entries: BTreeMap<String, String> },
    Attach { name: String, media_type: String, log_time: u64, data: Vec<u8> },
    Finish,
}

/// The thread's answers to `AddChannel` and `Finish`, one at a time.
enum Reply {
    Channel(Result<u16>),
    Finished(Result<()>),
}

/// The thread's state shared with the loop's side: whether a record failed, and the error.
#[derive(Default)]
struct Failure {
    flag: AtomicBool,
    error: Mutex<Option<Error>>,
}

impl Failure {
    fn set(&self, e: Error) {
        let mut slot = self.error.lock().unwrap_or_else(|p| p.into_inner());
        if slot.is_none() {
            *slot = Some(e);
        }
        self.flag.store(true, Ordering::Release);
    }

    fn take(&self) -> Option<Error> {
        self.error.lock().unwrap_or_else(|p| p.into_inner()).take()
    }
}

/// A sink on a thread of its own.
pub struct BackgroundSink {
    ops: Option<Arc<Queue<Op>>>,
    /// The batch being filled, and the ring of empty ones coming back.
    batch: Batch,
    free: Arc<Queue<Batch>>,
    replies: Arc<Queue<Reply>>,
    failure: Arc<Failure>,
    /// The first error's text, once it was returned (later calls repeat it).
    reported: Option<String>,
    thread: Option<JoinHandle<()>>,
    label: PathBuf,
}

impl BackgroundSink {
    /// Starts `inner` on a thread named `armlab-log`; `label` names the log in this side's own
    /// errors (a thread that could not start or stopped).
    pub fn spawn(inner: Box<dyn Sink + Send>, label: &Path) -> Result<Self> {
        let ops = Arc::new(Queue::new(IN_FLIGHT));
        // Room for every buffer that can exist: in flight, in the thread's hand, and free.
        let free = Arc::new(Queue::new(BATCHES));
        for _ in 1..BATCHES {
            let _ = free.try_send(Batch::with_room());
        }
        let replies = Arc::new(Queue::new(1));
        let failure = Arc::new(Failure::default());
        let (o, f, r, shared) = (Arc::clone(&ops), Arc::clone(&free), Arc::clone(&replies), Arc::clone(&failure));
        let thread = std::thread::Builder::new()
            .name("armlab-log".into())
            .spawn(move || {
                // However the thread ends (a panic included), the loop's side stops waiting.
                let _closes = CloseOnDrop(&o, &f, &r);
                serve(inner, &o, &f, &r, &shared)
            })
            .map_err(|e| log_err(label, format!("cannot start the log thread: {e}")))?;
        Ok(BackgroundSink { ops: Some(ops), batch: Batch::with_room(), free, replies, failure, reported: None, thread: Some(thread), label: label.to_path_buf() })
    }

    /// The inner sink's first error, once; afterwards an error saying the log stopped at it.
    fn check(&mut self) -> Result<()> {
        if !self.failure.flag.load(Ordering::Acquire) {
            return Ok(());
        }
        if let Some(first) = &self.reported {
            return Err(log_err(&self.label, format!("the log stopped at an earlier error ({first})")));
        }
        let e = self.failure.take().unwrap_or_else(|| log_err(&self.label, "the log thread stopped"));
        self.reported = Some(e.to_string());
        Err(e)
    }

    /// Hands the batch being filled over (if it holds anything), with an empty one from the
    /// ring in its place (the ring is not empty while the thread lives: see [`BATCHES`]).
    fn flush(&mut self) -> Result<()> {
        if self.batch.messages.is_empty() {
            return Ok(());
        }
        // On a known error the batch stays here. (One that the thread reports between this check
        // and the send drops the batch; six are left, and the run stops at that error.)
        self.check()?;
        let full = std::mem::take(&mut self.batch);
        let sent = self.send_now(Op::Write(full));
        // The thread gone (its end of the ring dropped): a new batch, and the error above.
        let mut next = self.free.try_recv().or_else(|| self.free.recv()).unwrap_or_else(Batch::with_room);
        next.data.clear();
        next.messages.clear();
        self.batch = next;
        sent
    }

    /// Sends `op` after the messages written before it.
    fn send(&mut self, op: Op) -> Result<()> {
        self.flush()?;
        self.send_now(op)
    }

    fn send_now(&mut self, op: Op) -> Result<()> {
        self.check()?;
        let sent = self.ops.as_ref().map(|tx| tx.send(op).is_ok());
        match sent {
            Some(true) => Ok(()),
            Some(false) => {
                // The thread is gone (it panicked): later calls say so too.
                let e = self.stopped();
                self.failure.set(e);
                self.check()
            }
            None => Err(log_err(&self.label, "write after finish")),
        }
    }

    /// The error for a thread that is gone: its own error if it left one.
    fn stopped(&mut self) -> Error {
        self.failure.take().unwrap_or_else(|| log_err(&self.label, "the log thread stopped"))
    }
}

fn log_err(path: &Path, reason: impl Into<String>) -> Error {
    Error::Log { path: path.to_path_buf(), reason: reason.into() }
}

/// The thread: applies the records in order until `Finish` (or until the loop's side is
/// dropped), then finalizes the inner sink.
/// Closes the loop's queues from the thread when it ends.
struct CloseOnDrop<'a>(&'a Queue<Op>, &'a Queue<Batch>, &'a Queue<Reply>);

impl Drop for CloseOnDrop<'_> {
    fn drop(&mut self) {
        self.0.close();
        self.1.close();
        self.2.close();
    }
}

fn serve(mut inner: Box<dyn Sink + Send>, ops: &Queue<Op>, free: &Queue<Batch>, replies: &Queue<Reply>, failure: &Failure) {
    let mut failed = false;
    let record = |r: Result<()>, failed: &mut bool| {
        if let Err(e) = r {
            *failed = true;
            failure.set(e);
        }
    };
    while let Some(op) = ops.recv() {
        match op {
            Op::AddChannel { topic, schema_name, schema_encoding, schema_data, message_encoding } => {
                let r = inner.add_channel(&topic, &schema_name, &schema_encoding, &schema_data, &message_encoding);
                let _ = replies.send(Reply::Channel(r));
            }
            Op::Write(batch) => {
                let mut start = 0;
                for &(channel, sequence, log_time, end) in &batch.messages {
                    if failed {
                        break;
                    }
                    record(inner.write(channel, sequence, log_time, &batch.data[start..end]), &mut failed);
                    start = end;
                }
                // Back to the ring (it has room for every batch; if not, the batch is dropped).
                let _ = free.try_send(batch);
            }
            Op::Metadata { name, entries } => {
                if !failed {
                    record(inner.metadata(&name, &entries), &mut failed);
                }
            }
            Op::Attach { name, media_type, log_time, data } => {
                if !failed {
                    record(inner.attach(&name, &media_type, log_time, &data), &mut failed);
                }
            }
            Op::Finish => {
                // Finalized with what it has, even after a failed record; the first error wins.
                let finished = inner.finish();
                let r = match failure.take() {
                    Some(e) => Err(e),
                    None => finished,
                };
                let _ = replies.send(Reply::Finished(r));
                return;
            }
        }
    }
    // The loop's side was dropped without `finish`: finalize anyway.
    let _ = inner.finish();
}

impl Sink for BackgroundSink {
    fn add_channel(&mut self, topic: &str, schema_name: &str, schema_encoding: &str, schema_data: &[u8], message_encoding: &str) -> Result<u16> {
        self.send(Op::AddChannel {
            topic: topic.into(),
            schema_name: schema_name.into(),
            schema_encoding: schema_encoding.into(),
            schema_data: schema_data.to_vec(),
            message_encoding: message_encoding.into(),
        })?;
        match self.replies.recv() {
            Some(Reply::Channel(r)) => r,
            _ => Err(self.stopped()),
        }
    }

    fn write(&mut self, channel: u16, sequence: u32, log_time: u64, data: &[u8]) -> Result<()> {
        self.check()?;
        if self.ops.is_none() {
            return Err(log_err(&self.label, "write after finish"));
        }
        // A batch never grows past the room it was made with: which of the ring's buffers is in
        // hand is a matter of the log thread's timing, so a buffer that grew on its first fill
        // would make the loop's allocations depend on how busy the machine is. A message that
        // would not fit goes into the next batch (one larger than a whole batch, at the start
        // of a run, grows the buffer in hand once).
        let full = self.batch.data.len() + data.len() > self.batch.data.capacity() || self.batch.messages.len() == self.batch.messages.capacity();
        if full && !self.batch.messages.is_empty() {
            self.flush()?;
        }
        self.batch.data.extend_from_slice(data);
        self.batch.messages.push((channel, sequence, log_time, self.batch.data.len()));
        if self.batch.data.len() >= BATCH_BYTES {
            self.flush()?;
        }
        Ok(())
    }

    fn metadata(&mut self, name: &str, entries: &BTreeMap<String, String>) -> Result<()> {
        self.send(Op::Metadata { name: name.into(), entries: entries.clone() })
    }

    fn attach(&mut self, name: &str, media_type: &str, log_time: u64, data: &[u8]) -> Result<()> {
        self.send(Op::Attach { name: name.into(), media_type: media_type.into(), log_time, data: data.to_vec() })
    }

    fn finish(&mut self) -> Result<()> {
        let Some(ops) = self.ops.take() else {
            return Ok(());
        };
        // The last batch, unchecked: an error of the thread's comes out of `Finish` below.
        if !self.batch.messages.is_empty() {
            let _ = ops.send(Op::Write(std::mem::take(&mut self.batch)));
        }
        let r = match ops.send(Op::Finish) {
            Ok(()) => match self.replies.recv() {
                Some(Reply::Finished(r)) => r,
                _ => Err(self.stopped()),
            },
            Err(_) => Err(self.stopped()),
        };
        ops.close();
        if self.thread.take().is_some_and(|t| t.join().is_err()) {
            return Err(log_err(&self.label, "the log thread panicked"));
        }
        // The first error, if no write returned it yet; else the finalization's own result (an
        // error already returned is not returned twice, a new one is).
        r
    }
}

impl Drop for BackgroundSink {
    fn drop(&mut self) {
        // Last resort when a caller returned early: the inner sink still gets finalized.
        let _ = self.finish();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sink that records what it is given (channel, sequence, time, length, first byte), and
    /// fails its `fail_at`-th write.
    struct Recording {
        seen: Arc<Mutex<Vec<String>>>,
        fail_at: Option<u32>,
    }

    impl Sink for Recording {
        fn add_channel(&mut self, topic: &str, _: &str, _: &str, _: &[u8], _: &str) -> Result<u16> {
            let mut s = self.seen.lock().unwrap();
            s.push(format!("channel {topic}"));
            Ok(s.len() as u16)
        }
        fn write(&mut self, channel: u16, sequence: u32, log_time: u64, data: &[u8]) -> Result<()> {
            if Some(sequence) == self.fail_at {
                return Err(log_err(Path::new("inner.mcap"), format!("disk full at record {sequence}")));
            }
            self.seen.lock().unwrap().push(record(channel, sequence, log_time, data));
            Ok(())
        }
        fn metadata(&mut self, name: &str, _: &BTreeMap<String, String>) -> Result<()> {
            self.seen.lock().unwrap().push(format!("metadata {name}"));
            Ok(())
        }
        fn finish(&mut self) -> Result<()> {
            self.seen.lock().unwrap().push("finish".into());
            Ok(())
        }
    }

    fn record(channel: u16, sequence: u32, log_time: u64, data: &[u8]) -> String {
        format!("{channel} {sequence} {log_time} {} {:?}", data.len(), data.first())
    }

    /// Message `i`: its length varies from 0 to 6 kB, so that batches hold different counts.
    fn message(i: u32) -> Vec<u8> {
        vec![(i % 251) as u8; (i % 7) as usize * 1000]
    }

    fn sink(fail_at: Option<u32>) -> (BackgroundSink, Arc<Mutex<Vec<String>>>) {
        let seen = Arc::new(Mutex::new(Vec::new()));
        let inner = Recording { seen: Arc::clone(&seen), fail_at };
        (BackgroundSink::spawn(Box::new(inner), Path::new("bg.mcap")).unwrap(), seen)
    }

    #[test]
    fn records_arrive_in_order_and_the_ids_come_back() {
        let (mut s, seen) = sink(None);
        assert_eq!(s.add_channel("/a", "", "", &[], "json").unwrap(), 1);
        assert_eq!(s.add_channel("/b", "", "", &[], "json").unwrap(), 2);
        // 3 MB: about 46 batches, more than are in flight and in the ring, so batches are
        // reused; a metadata record in the middle keeps its place.
        let mut expected = Vec::new();
        for i in 1..=1000u32 {
            let (ch, t, m) = ((1 + i % 2) as u16, 10 * u64::from(i), message(i));
            s.write(ch, i, t, &m).unwrap();
            expected.push(record(ch, i, t, &m));
            if i == 500 {
                s.metadata("middle", &BTreeMap::new()).unwrap();
                expected.push("metadata middle".into());
            }
        }
        s.finish().unwrap();
        let seen = seen.lock().unwrap();
        assert_eq!(&seen[..2], ["channel /a", "channel /b"]);
        assert_eq!(&seen[2..seen.len() - 1], &expected[..]);
        assert_eq!(seen.last().map(String::as_str), Some("finish"));
    }

    #[test]
    fn the_inner_error_is_returned_once_and_the_sink_is_still_finished() {
        let (mut s, seen) = sink(Some(3));
        let ch = s.add_channel("/a", "", "", &[], "json").unwrap();
        let mut first_err = None;
        for i in 1..=2000u32 {
            if let Err(e) = s.write(ch, i, u64::from(i), &[1u8; BATCH_BYTES / 4]) {
                first_err = Some((i, e.to_string()));
                break;
            }
        }
        let (at, msg) = first_err.expect("the failed record is reported");
        assert!(msg.contains("inner.mcap") && msg.contains("disk full at record 3"), "{msg}");
        assert!(at > 3, "reported after the record that failed, not before: {at}");
        // The next call says the log stopped; finish does not repeat the error, and finalizes.
        let again = s.write(ch, at + 1, 0, b"m").unwrap_err().to_string();
        assert!(again.contains("bg.mcap") && again.contains("earlier error") && again.contains("disk full at record 3"), "{again}");
        s.finish().unwrap();
        let seen = seen.lock().unwrap();
        assert_eq!(seen.last().map(String::as_str), Some("finish"));
        assert_eq!(seen.iter().filter(|l| l.starts_with("1 ")).count(), 2, "records 1 and 2 only: {seen:?}");
    }

    #[test]
    fn an_error_not_yet_seen_by_a_write_comes_out_of_finish() {
        let (mut s, seen) = sink(Some(1));
        let ch = s.add_channel("/a", "", "", &[], "json").unwrap();
        // The write is handed over before the thread tries it: it returns Ok.
        s.write(ch, 1, 0, b"m").unwrap();
        let e = s.finish().unwrap_err().to_string();
        assert!(e.contains("disk full at record 1"), "{e}");
        assert_eq!(seen.lock().unwrap().last().map(String::as_str), Some("finish"));
    }

    #[test]
    fn dropping_without_finish_finalizes_the_inner_sink_with_every_record() {
        let (mut s, seen) = sink(None);
        let ch = s.add_channel("/a", "", "", &[], "json").unwrap();
        s.write(ch, 1, 0, b"m").unwrap();
        drop(s);
        let seen = seen.lock().unwrap();
        assert_eq!(&seen[1..], [record(1, 1, 0, b"m"), "finish".into()]);
    }
}
