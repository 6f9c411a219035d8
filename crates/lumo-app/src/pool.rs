//! The worker threads a CPU render or bake runs on (rayon). The image does
//! not depend on their number: lumo-cpu's samples are a pure function of
//! (seed, pixel).
//!
//! A browser page (wasm32 without threads) cannot start a pool: there the
//! work runs on the calling thread, through rayon's global registry, which
//! falls back to that thread alone when threads are unsupported.

/// A pool of worker threads, or (wasm32) the calling thread.
pub struct Pool(Option<rayon::ThreadPool>);

impl Pool {
    /// Run `op` on the pool's threads.
    pub fn install<R: Send>(&self, op: impl FnOnce() -> R + Send) -> R {
        match &self.0 {
            Some(p) => p.install(op),
            None => op(),
        }
    }

    /// Threads the work runs on.
    pub fn current_num_threads(&self) -> usize {
        self.0.as_ref().map_or(1, |p| p.current_num_threads())
    }
}

/// A pool of `threads` workers (default: one per core).
pub fn build(threads: Option<usize>) -> Result<Pool, String> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        if n == 0 || n > 1024 {
            return Err(format!("--threads {n} outside 1..1024"));
        }
        b = b.num_threads(n);
    }
    if cfg!(target_arch = "wasm32") {
        return Ok(Pool(None));
    }
    b.build()
        .map(|p| Pool(Some(p)))
        .map_err(|e| format!("cannot start worker threads: {e}"))
}
