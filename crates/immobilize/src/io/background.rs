//! A sink that writes on its own thread, so that rendering records and the system calls
//! that write them overlap.
//!
//! Bytes are gathered into blocks of [`BLOCK`] bytes and handed over a bounded channel
//! (at most [`IN_FLIGHT`] blocks wait), so memory stays flat however much is written:
//! when the disk is slower than the producer, the producer waits. Blocks are recycled.
//! The first error of the writing thread (a full disk, a closed pipe) is returned by the
//! next `write` or by [`BackgroundWriter::finish`].

use std::io::{self, Write};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use std::thread::JoinHandle;

/// Bytes per block handed to the writing thread.
pub const BLOCK: usize = 1 << 20;
/// Blocks that may wait for the writing thread.
pub const IN_FLIGHT: usize = 4;

enum Message {
    Data(Vec<u8>),
    Flush,
}

pub struct BackgroundWriter {
    buf: Vec<u8>,
    tx: Option<SyncSender<Message>>,
    spare: Receiver<Vec<u8>>,
    handle: Option<JoinHandle<io::Result<()>>>,
}

impl BackgroundWriter {
    pub fn new<W: Write + Send + 'static>(mut sink: W) -> BackgroundWriter {
        let (tx, rx) = sync_channel::<Message>(IN_FLIGHT);
        let (back, spare) = sync_channel::<Vec<u8>>(IN_FLIGHT + 1);
        let handle = std::thread::Builder::new()
            .name("immobilize-writer".into())
            .spawn(move || -> io::Result<()> {
                for m in rx {
                    match m {
                        Message::Data(mut block) => {
                            sink.write_all(&block)?;
                            block.clear();
                            let _ = back.try_send(block);
                        }
                        Message::Flush => sink.flush()?,
                    }
                }
                sink.flush()
            })
            .expect("spawn the writing thread");
        BackgroundWriter { buf: Vec::with_capacity(BLOCK), tx: Some(tx), spare, handle: Some(handle) }
    }

    /// The writing thread's error, once it has stopped (the channel is closed).
    fn stopped(&mut self) -> io::Error {
        self.tx = None;
        match self.handle.take().map(|h| h.join()) {
            Some(Ok(Err(e))) => e,
            Some(Err(_)) => io::Error::other("the writing thread panicked"),
            _ => io::Error::new(io::ErrorKind::BrokenPipe, "the writing thread has stopped"),
        }
    }

    fn send(&mut self, m: Message) -> io::Result<()> {
        match &self.tx {
            Some(tx) if tx.send(m).is_ok() => Ok(()),
            _ => Err(self.stopped()),
        }
    }

    fn hand_over(&mut self) -> io::Result<()> {
        if self.buf.is_empty() {
            return Ok(());
        }
        let next = self.spare.try_recv().unwrap_or_else(|_| Vec::with_capacity(BLOCK));
        let block = std::mem::replace(&mut self.buf, next);
        self.send(Message::Data(block))
    }

    /// Writes what is left, waits for the writing thread and returns its first error.
    pub fn finish(mut self) -> io::Result<()> {
        self.hand_over()?;
        self.tx = None;
        match self.handle.take().map(|h| h.join()) {
            Some(Ok(r)) => r,
            Some(Err(_)) => Err(io::Error::other("the writing thread panicked")),
            None => Ok(()),
        }
    }
}

impl Write for BackgroundWriter {
    fn write(&mut self, data: &[u8]) -> io::Result<usize> {
        if self.tx.is_none() {
            return Err(self.stopped());
        }
        self.buf.extend_from_slice(data);
        if self.buf.len() >= BLOCK {
            self.hand_over()?;
        }
        Ok(data.len())
    }

    /// Hands the gathered bytes over and asks the thread to flush its sink (without
    /// waiting for it: [`BackgroundWriter::finish`] waits).
    fn flush(&mut self) -> io::Result<()> {
        self.hand_over()?;
        self.send(Message::Flush)
    }
}

impl Drop for BackgroundWriter {
    fn drop(&mut self) {
        let _ = self.hand_over();
        self.tx = None;
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::{Arc, Mutex};

    struct Shared(Arc<Mutex<Vec<u8>>>);
    impl Write for Shared {
        fn write(&mut self, d: &[u8]) -> io::Result<usize> {
            self.0.lock().unwrap().extend_from_slice(d);
            Ok(d.len())
        }
        fn flush(&mut self) -> io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn writes_every_byte_in_order() {
        let seen = Arc::new(Mutex::new(Vec::new()));
        let mut w = BackgroundWriter::new(Shared(seen.clone()));
        let mut want = Vec::new();
        for i in 0..300_000u32 {
            let line = format!("{i} {}\n", i.wrapping_mul(2_654_435_761));
            w.write_all(line.as_bytes()).unwrap();
            want.extend_from_slice(line.as_bytes());
            if i % 100_000 == 0 {
                w.flush().unwrap();
            }
        }
        w.finish().unwrap();
        assert!(want.len() > 3 * BLOCK);
        assert_eq!(*seen.lock().unwrap(), want);
    }

    struct Failing(usize);
    impl Write for Failing {
        fn write(&mut self, d: &[u8]) -> io::Result<usize> {
            if self.0 < d.len() {
                return Err(io::Error::new(io::ErrorKind::BrokenPipe, "closed"));
            }
            self.0 -= d.len();
            Ok(d.len())
        }
        fn flush(&mut self) -> io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn the_threads_error_reaches_the_producer() {
        let mut w = BackgroundWriter::new(Failing(2 * BLOCK));
        let block = vec![b'x'; 4096];
        let mut err = None;
        for _ in 0..10 * BLOCK / 4096 {
            if let Err(e) = w.write_all(&block) {
                err = Some(e);
                break;
            }
        }
        let e = match err {
            Some(e) => e,
            None => w.finish().unwrap_err(),
        };
        assert_eq!(e.kind(), io::ErrorKind::BrokenPipe);
    }

    #[test]
    fn a_short_write_fails_at_finish() {
        let mut w = BackgroundWriter::new(Failing(10));
        w.write_all(b"more than ten bytes").unwrap();
        assert_eq!(w.finish().unwrap_err().kind(), io::ErrorKind::BrokenPipe);
    }
}
