//! How many threads motioncore's batched calls use.
//!
//! By default every batch (rollouts, dynamics batches, samplers) runs on rayon's global
//! pool, one thread per core (or `RAYON_NUM_THREADS`). [`set_num_threads`] replaces it by
//! a pool of a given size for every later call, at any time, which a process needs when
//! it shares the machine with others: each Dask worker of a `LocalCluster` limits its
//! batches to its own threads, so that two workers do not run four threads on two cores.
//!
//! The workspaces of the batched calls stay with the threads between calls ([`Cached`]):
//! a pool thread keeps the last few it used, so that a batch does not make (and the
//! kernel fault in) a workspace per task on every call. A lane workspace of a large robot
//! is megabytes (the 8-lane derivatives workspace of Talos on a free flyer takes longer to
//! make than a few hundred of its rows take to compute).

use crate::error::{Error, Result};
use rayon::ThreadPool;
use std::any::{Any, TypeId};
use std::cell::RefCell;
use std::ops::{Deref, DerefMut};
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

/// One kept workspace: its key, its type and itself.
type Kept = (u64, TypeId, Box<dyn Any>);

thread_local! {
    static KEPT: RefCell<Vec<Kept>> = const { RefCell::new(Vec::new()) };
}

/// Workspaces kept per thread (the least recently used is dropped first).
const KEPT_PER_THREAD: usize = 16;

/// A workspace of type `W` taken from this thread's cache under a key, given back as the
/// most recently used when dropped: the workspaces of batched calls outlive the calls.
/// The key says which workspaces may be reused for which work (a model's identity, or
/// its sizes when the taker checks the workspace's fit itself). A nested take of the same
/// key and type finds none (it is taken) and makes its own; a workspace dropped by a
/// panic is not kept.
pub struct Cached<W: 'static> {
    key: u64,
    w: Option<Box<W>>,
}

impl<W: 'static> Cached<W> {
    /// The workspace kept under `key`, or `make()` when this thread keeps none (then it
    /// is kept from the drop on).
    #[inline(always)]
    pub fn take_or(key: u64, make: impl FnOnce() -> W) -> Self {
        let tid = TypeId::of::<W>();
        let found = KEPT.with(|cell| {
            let mut kept = cell.borrow_mut();
            let k = kept.iter().rposition(|(k, t, _)| *k == key && *t == tid)?;
            kept.remove(k).2.downcast::<W>().ok()
        });
        Self {
            key,
            w: Some(found.unwrap_or_else(|| Box::new(make()))),
        }
    }
}

impl<W: 'static> Deref for Cached<W> {
    type Target = W;
    #[inline(always)]
    fn deref(&self) -> &W {
        self.w.as_deref().expect("a cached workspace until dropped")
    }
}

impl<W: 'static> DerefMut for Cached<W> {
    #[inline(always)]
    fn deref_mut(&mut self) -> &mut W {
        self.w
            .as_deref_mut()
            .expect("a cached workspace until dropped")
    }
}

impl<W: 'static> Drop for Cached<W> {
    fn drop(&mut self) {
        // a workspace left by a panic may be half-written: it is not kept
        if std::thread::panicking() {
            return;
        }
        if let Some(w) = self.w.take() {
            let entry: Kept = (self.key, TypeId::of::<W>(), w);
            // a thread being torn down keeps nothing
            let _ = KEPT.try_with(|cell| {
                let mut kept = cell.borrow_mut();
                if kept.len() >= KEPT_PER_THREAD {
                    kept.remove(0);
                }
                kept.push(entry);
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rayon::prelude::*;

    #[test]
    fn a_cached_workspace_comes_back_under_its_key_and_type() {
        let made = std::cell::Cell::new(0);
        let make = || {
            made.set(made.get() + 1);
            vec![0.0f64; 4]
        };
        {
            let mut w = Cached::take_or(7001, make);
            w[0] = 3.0;
            // nested: the first is taken, so the second is made
            let w2 = Cached::take_or(7001, make);
            assert_eq!(w2[0], 0.0);
        }
        assert_eq!(made.get(), 2);
        let w = Cached::take_or(7001, make);
        assert_eq!(made.get(), 2);
        // the most recently given back: the outer one, dropped last
        assert_eq!(w[0], 3.0);
        // another key or another type is another workspace
        let other = Cached::take_or(7002, make);
        assert_eq!((made.get(), other[0]), (3, 0.0));
        let typed = Cached::take_or(7001, || vec![1u8]);
        assert_eq!(typed[0], 1);
        drop((w, other, typed));
        // at most KEPT_PER_THREAD are kept: the oldest goes first
        for k in 0..KEPT_PER_THREAD as u64 + 4 {
            drop(Cached::take_or(8000 + k, Vec::<f64>::new));
        }
        let n = KEPT.with(|c| c.borrow().len());
        assert_eq!(n, KEPT_PER_THREAD);
        made.set(0);
        drop(Cached::take_or(7001, make));
        assert_eq!(made.get(), 1, "the oldest key was dropped from the cache");
        // a panic while a workspace is taken: it is not given back
        let r = std::panic::catch_unwind(|| {
            let _w = Cached::take_or(7001, Vec::<f64>::new);
            panic!("in a kernel");
        });
        assert!(r.is_err());
        made.set(0);
        drop(Cached::take_or(7001, make));
        assert_eq!(made.get(), 1, "the workspace of the panic was kept");
    }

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
