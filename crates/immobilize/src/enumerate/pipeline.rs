//! Streaming an enumeration: grasps in batches, and the pipeline in which the calling
//! thread enumerates while the workers of the current rayon pool prepare each batch
//! (build its witnesses) and finish it (render its records), the batches coming back in
//! order.
//!
//! Both take the enumeration as a closure that pushes its grasps one at a time into a
//! sink ([`Batches`], [`Pipe`]): the enumeration stays on the calling thread (so its
//! progress reports and Ctrl-C checks run there), and the sink is a concrete type, so the
//! push is inlined into the enumerator's loop.

use std::collections::VecDeque;
use std::io;
use std::sync::mpsc::{sync_channel, Receiver, TryRecvError};

/// Grasps per batch of the batched and pipelined enumerations.
pub const BATCH: usize = 4096;
/// Batches of the pipeline that may be in work at once (memory stays flat: the
/// enumeration waits for the oldest when there are more).
pub const IN_FLIGHT: usize = 4;

/// A sink that hands grasps to `emit` a batch of [`BATCH`] at a time, in order.
pub struct Batches<'e, G, E> {
    pending: Vec<G>,
    emit: &'e mut E,
}

impl<G, E: FnMut(&[G]) -> io::Result<()>> Batches<'_, G, E> {
    #[inline]
    pub fn push(&mut self, g: G) -> io::Result<()> {
        self.pending.push(g);
        if self.pending.len() >= BATCH {
            (self.emit)(&self.pending)?;
            self.pending.clear();
        }
        Ok(())
    }
}

/// Runs `produce`, which pushes its grasps into the [`Batches`] it is given, and calls
/// `emit` with them in order, [`BATCH`] at a time (the last batch may be shorter).
pub fn batched<G, E: FnMut(&[G]) -> io::Result<()>>(
    produce: impl FnOnce(&mut Batches<'_, G, E>) -> io::Result<()>,
    mut emit: E,
) -> io::Result<()> {
    let mut b = Batches { pending: Vec::with_capacity(BATCH), emit: &mut emit };
    produce(&mut b)?;
    if !b.pending.is_empty() {
        (b.emit)(&b.pending)?;
    }
    Ok(())
}

/// The sink of [`pipelined`]: each full batch becomes one job of the scope.
pub struct Pipe<'a, 'scope, G, T, P, F, E> {
    scope: &'a rayon::Scope<'scope>,
    pending: Vec<G>,
    flight: VecDeque<Receiver<T>>,
    prepare: &'scope P,
    finish: &'scope F,
    emit: &'a mut E,
}

impl<'scope, G, T, P, F, E> Pipe<'_, 'scope, G, T, P, F, E>
where
    G: Send + 'scope,
    T: Send + 'scope,
    P: Fn(&mut [G]) + Sync,
    F: Fn(Vec<G>) -> T + Sync,
    E: FnMut(T) -> io::Result<()>,
{
    #[inline]
    pub fn push(&mut self, g: G) -> io::Result<()> {
        self.pending.push(g);
        if self.pending.len() >= BATCH {
            if self.flight.len() >= IN_FLIGHT {
                (self.emit)(wait_for(self.flight.pop_front().expect("in flight"))?)?;
            }
            let batch = std::mem::replace(&mut self.pending, Vec::with_capacity(BATCH));
            self.launch(batch);
        }
        Ok(())
    }

    fn launch(&mut self, batch: Vec<G>) {
        let (tx, rx) = sync_channel::<T>(1);
        let (prepare, finish) = (self.prepare, self.finish);
        self.scope.spawn(move |_| {
            let mut batch = batch;
            prepare(&mut batch);
            let _ = tx.send(finish(batch));
        });
        self.flight.push_back(rx);
    }
}

/// The enumeration `produce` as a pipeline. `produce` runs on the calling thread and
/// pushes its grasps into the [`Pipe`]; each batch of [`BATCH`] grasps gets `prepare`
/// (its witnesses, say) and then `finish` (its records rendered, say) on a worker thread
/// of the current rayon pool while the enumeration goes on; `emit` receives the finished
/// batches on the calling thread, in order. After an error of `produce` or `emit` the
/// batches in work are finished (the scope waits for them) but not emitted.
pub fn pipelined<G, T, P, F, E>(
    produce: impl FnOnce(&mut Pipe<'_, '_, G, T, P, F, E>) -> io::Result<()>,
    prepare: &P,
    finish: &F,
    mut emit: E,
) -> io::Result<()>
where
    G: Send,
    T: Send,
    P: Fn(&mut [G]) + Sync,
    F: Fn(Vec<G>) -> T + Sync,
    E: FnMut(T) -> io::Result<()>,
{
    rayon::in_place_scope(|s| {
        let mut pipe = Pipe {
            scope: s,
            pending: Vec::with_capacity(BATCH),
            flight: VecDeque::new(),
            prepare,
            finish,
            emit: &mut emit,
        };
        let r = produce(&mut pipe);
        if r.is_ok() && !pipe.pending.is_empty() {
            let last = std::mem::take(&mut pipe.pending);
            pipe.launch(last);
        }
        r?;
        while let Some(rx) = pipe.flight.pop_front() {
            (pipe.emit)(wait_for(rx)?)?;
        }
        Ok(())
    })
}

/// The result of a batch in work. On a worker thread, pending jobs of the pool run
/// meanwhile (the batch may wait in this thread's own queue); elsewhere it blocks.
fn wait_for<T>(rx: Receiver<T>) -> io::Result<T> {
    let lost = || io::Error::other("a batch of witnesses was lost (a bug: please report it)");
    loop {
        match rx.try_recv() {
            Ok(t) => return Ok(t),
            Err(TryRecvError::Disconnected) => return Err(lost()),
            Err(TryRecvError::Empty) => {}
        }
        match rayon::yield_now() {
            Some(rayon::Yield::Executed) => continue,
            // Nothing else is pending: the batch is in work on another thread.
            _ => return rx.recv().map_err(|_| lost()),
        }
    }
}
