//! Rayon's pool across `fork`.

use std::sync::OnceLock;

/// The process that first used rayon's global pool. A child forked after that (Python's
/// `multiprocessing` with the fork start method) inherits the pool's bookkeeping but
/// not its threads, and would wait on it forever; it gets a pool of its own instead.
static POOL_OWNER: OnceLock<u32> = OnceLock::new();

pub fn in_fork_safe_pool<R: Send>(work: impl FnOnce() -> R + Send) -> R {
    let me = std::process::id();
    if *POOL_OWNER.get_or_init(|| me) == me {
        return work();
    }
    match rayon::ThreadPoolBuilder::new().build() {
        Ok(pool) => pool.install(work),
        Err(_) => work(),
    }
}
