//! How many threads motioncore's batched calls use.
//!
//! By default every batch (rollouts, dynamics batches, samplers) runs on rayon's global
//! pool, one thread per core (or `RAYON_NUM_THREADS`). [`set_num_threads`] replaces it by
//! a pool of a given size for every later call, at any time, which a process needs when
//! it shares the machine with others: each Dask worker of a `LocalCluster` limits its
//! batches to its own threads, so that two workers do not run four threads on two cores.

use crate::error::{Error, Result};
use rayon::ThreadPool;
use std::sync::{Arc, RwLock};

static POOL: RwLock<Option<Arc<ThreadPool>>> = RwLock::new(None);

/// Run later batches on `n` threads; `0` goes back to rayon's global pool. Errors if the
/// pool cannot be created (e.g. threads cannot be spawned).
pub fn set_num_threads(n: usize) -> Result<()> {
    let pool = if n == 0 {
        None
    } else {
        let p = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .thread_name(|i| format!("motioncore-{i}"))
            .build()
            .map_err(|e| Error::invalid("n", format!("cannot start {n} threads: {e}")))?;
        Some(Arc::new(p))
    };
    *POOL.write().unwrap_or_else(|e| e.into_inner()) = pool;
    Ok(())
}

/// The number of threads later batches run on.
pub fn num_threads() -> usize {
    match &*POOL.read().unwrap_or_else(|e| e.into_inner()) {
        Some(p) => p.current_num_threads(),
        None => rayon::current_num_threads(),
    }
}

/// Run `f` (which may use rayon's parallel iterators) on the pool chosen by
/// [`set_num_threads`], or on the calling thread's pool if none was chosen.
pub fn install<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    let pool = POOL.read().unwrap_or_else(|e| e.into_inner()).clone();
    match pool {
        Some(p) => p.install(f),
        None => f(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rayon::prelude::*;

    #[test]
    fn pool_size_is_honoured_and_reset() {
        set_num_threads(3).unwrap();
        assert_eq!(num_threads(), 3);
        let seen = install(|| {
            (0..64)
                .into_par_iter()
                .map(|_| rayon::current_thread_index().unwrap_or(usize::MAX))
                .max()
                .unwrap()
        });
        assert!(seen < 3, "thread index {seen}");
        assert_eq!(install(rayon::current_num_threads), 3);
        set_num_threads(0).unwrap();
        // back on the caller's pool: no motioncore pool left, and `install` runs `f` on
        // the calling (test) thread, which belongs to no rayon pool
        assert!(POOL.read().unwrap().is_none());
        assert_eq!(install(rayon::current_thread_index), None);
        assert_eq!(num_threads(), rayon::current_num_threads());
    }
}
