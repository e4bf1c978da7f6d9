//! Large result arrays whose memory is reused from one call to the next.
//!
//! glibc's `malloc` serves a request above its largest mmap threshold (32 MiB on 64-bit
//! systems) with fresh pages from the kernel every time, and gives them back on `free`:
//! each such result is faulted in and zeroed by the kernel page by page while the batch
//! writes it (the 1,000-row dynamics derivatives of a 38-velocity robot are 35 MB; the
//! faults cost about a quarter of such a call). Below the threshold, freed memory is reused
//! by the allocator itself. So a result of at least [`POOL_MIN_BYTES`] is a NumPy array
//! over a buffer owned by a [`ResultBuffer`] (the array's `base`): when the last array or
//! view of it is gone, the buffer goes back to a small pool, and the next result of the
//! same length takes it instead of new pages. At most [`POOL_KEEP`] buffers and
//! [`POOL_MAX_BYTES`] are kept; a longer result is never kept.
//!
//! The arrays are ordinary writeable float64 C-contiguous arrays; NumPy cannot resize
//! them in place (`ndarray.resize`), as for any array that does not own its memory.

use numpy::ndarray::{ArrayViewMut, IxDyn};
use numpy::PyArrayDyn;
use pyo3::prelude::*;
use std::sync::Mutex;

/// Results of at least this many bytes come from the pool (glibc's largest mmap
/// threshold: below it the allocator reuses freed memory itself).
pub const POOL_MIN_BYTES: usize = 32 << 20;
/// Buffers kept for reuse, at most.
pub const POOL_KEEP: usize = 2;
/// Bytes kept for reuse, at most (a longer result is freed as usual).
pub const POOL_MAX_BYTES: usize = 256 << 20;

/// The kept buffers, the most recently freed last.
static POOL: Mutex<Vec<Vec<f64>>> = Mutex::new(Vec::new());

/// The owner of a pooled result's memory (the `base` of its array). Dropped when the
/// last array over it is: the buffer goes back to the pool.
#[pyclass(frozen, module = "motioncore._core")]
pub struct ResultBuffer {
    buf: Vec<f64>,
}

impl Drop for ResultBuffer {
    fn drop(&mut self) {
        give_back(std::mem::take(&mut self.buf));
    }
}

/// Keep `buf` for a later result if the pool has room for it.
fn give_back(buf: Vec<f64>) {
    let bytes = buf.len() * 8;
    if bytes > POOL_MAX_BYTES || buf.is_empty() {
        return;
    }
    let mut pool = POOL.lock().unwrap_or_else(|e| e.into_inner());
    pool.push(buf);
    // the oldest go first, until both limits hold
    while pool.len() > POOL_KEEP || pool.iter().map(|b| b.len() * 8).sum::<usize>() > POOL_MAX_BYTES
    {
        pool.remove(0);
    }
}

/// A kept buffer of exactly `len` values (the most recently freed), or a new one of zeros
/// (the allocator's zeroed pages: no pass over them); `None` if the memory is not there.
fn take(len: usize) -> Option<Vec<f64>> {
    {
        let mut pool = POOL.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(k) = pool.iter().rposition(|b| b.len() == len) {
            return Some(pool.remove(k));
        }
    }
    let layout = std::alloc::Layout::array::<f64>(len).ok()?;
    if layout.size() == 0 {
        return Some(Vec::new());
    }
    // SAFETY: the layout has a non-zero size; a non-null block of it is all zero bits,
    // which are the value 0.0 of every element, allocated by the global allocator with
    // the layout of `[f64; len]` (what `Vec::from_raw_parts` requires).
    unsafe {
        let p = std::alloc::alloc_zeroed(layout).cast::<f64>();
        if p.is_null() {
            return None;
        }
        Some(Vec::from_raw_parts(p, len, len))
    }
}

/// A float64 array of `shape` (`len` values, at least [`POOL_MIN_BYTES`]) over a pooled
/// buffer: old values or zeros, which the caller overwrites. `Ok(None)` if the memory is
/// not there.
pub fn pooled_array<'py>(
    py: Python<'py>,
    shape: &[usize],
    len: usize,
) -> PyResult<Option<Bound<'py, PyArrayDyn<f64>>>> {
    let Some(mut buf) = take(len) else {
        return Ok(None);
    };
    // the pointer of the owned buffer (moving the `Vec` into its owner moves no values)
    let ptr = buf.as_mut_ptr();
    let owner = Bound::new(py, ResultBuffer { buf })?;
    // SAFETY: `ptr` points to `len` initialized values (the product of `shape`, checked by
    // the caller) that live in `owner`, which becomes the array's base and is not dropped
    // before the array; the buffer is never reallocated (the owner is frozen and only
    // gives it back on drop), and nothing else reads or writes it meanwhile.
    unsafe {
        let view = ArrayViewMut::from_shape_ptr(IxDyn(shape), ptr);
        Ok(Some(PyArrayDyn::<f64>::borrow_from_array(
            &view,
            owner.into_any(),
        )))
    }
}

/// `(kept buffers, kept bytes)`, for the tests.
#[pyfunction]
pub fn _result_pool() -> (usize, usize) {
    let pool = POOL.lock().unwrap_or_else(|e| e.into_inner());
    (pool.len(), pool.iter().map(|b| b.len() * 8).sum())
}
