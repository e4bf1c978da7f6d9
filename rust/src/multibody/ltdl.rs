//! The sparse `L^T D L` factorization of the mass matrix and its solves.
//!
//! Featherstone, Rigid Body Dynamics Algorithms (2008), §6.5 and Table 6.3: numbering
//! the velocities so that each one's tree parent `λ(k)` (the preceding velocity of the
//! same joint, or the last velocity of the parent joint) has a smaller index, the
//! factorization `M = L^T D L` with `L` unit lower triangular keeps the sparsity of `M`:
//! `L_kj` is nonzero only when `j` is an ancestor of `k`. Factoring and solving cost
//! `O(n d)` per right-hand side (`d` the depth of the tree) instead of `O(n^2)`:
//! `M^-1 b = L^-1 D^-1 L^-T b` (Table 6.4's back and forward substitutions, run here on
//! the rows of a row-major block of right-hand sides, so that every step is one row
//! update).
//!
//! `parent[k]` is the velocity parent of velocity `k`, [`NO_PARENT`] at the root.
//!
//! The factorization and the solves are always inlined in release builds, with plain
//! loops and no closures: the lane batches of the forward-dynamics derivatives
//! ([`super::batch`]) compile them into their SIMD-dispatch clones
//! ([`crate::simd_dispatch`]).

use super::num::Num;

/// "No parent": the velocity parent of the root's first velocity.
pub const NO_PARENT: usize = usize::MAX;

/// Factor the symmetric positive definite `h` (row-major `n x n`, only its lower triangle
/// and diagonal read) in place: afterwards its strict lower triangle holds `L` and its
/// diagonal `D`, on the sparsity of the tree (Table 6.3). `Err(k)` names the velocity
/// whose pivot `D_kk` is not positive.
#[cfg_attr(not(debug_assertions), inline(always))]
#[cfg_attr(debug_assertions, inline)]
pub fn factor<T: Num>(parent: &[usize], h: &mut [T], n: usize) -> std::result::Result<(), usize> {
    for k in (0..n).rev() {
        let hkk = h[k * n + k];
        if !hkk.positive() {
            return Err(k);
        }
        let mut i = parent[k];
        while i != NO_PARENT {
            let a = h[k * n + i] / hkk;
            let mut j = i;
            while j != NO_PARENT {
                let hkj = h[k * n + j];
                h[i * n + j] -= hkj * a;
                j = parent[j];
            }
            h[k * n + i] = a;
            i = parent[i];
        }
    }
    Ok(())
}

/// `x <- -M^-1 x` for an `n x n` block `x` (row-major, one row per velocity) whose column
/// `c` is zero outside the branch of velocity `c` (its ancestors, itself and its
/// descendants), as the derivatives of RNEA with respect to `q` and `v` are; `fac` from
/// [`factor`], `last` from [`subtree_last`].
///
/// Table 6.4's substitutions: `L^-T` from the leaves, `-D^-1`, `L^-1` from the root, each
/// step one row update. In the first, row `i` is still zero outside the branch of `i`
/// when it is used (only its descendants have updated it, and their branches lie in
/// `i`'s); the branch lies in the columns `0..=last[i]` (the ancestors have smaller
/// indices, the subtree ends at `last[i]`), so only those are updated. On a floating base
/// with several limbs this pass does about 70 % of the work of a dense one, with
/// no per-value indexing (a walk over each row's ancestors for the exact branch was
/// slower over `f64`). The sign rides on the diagonal step.
#[cfg_attr(not(debug_assertions), inline(always))]
#[cfg_attr(debug_assertions, inline)]
pub fn solve_neg_branches<T: Num>(
    parent: &[usize],
    last: &[usize],
    fac: &[T],
    n: usize,
    x: &mut [T],
) {
    // L^-T: from the leaves, row_j -= L_ij row_i for the ancestors j of i.
    for i in (0..n).rev() {
        let c1 = last[i] + 1;
        let mut j = parent[i];
        while j != NO_PARENT {
            let l = -fac[i * n + j];
            let (lo, hi) = x.split_at_mut(i * n);
            axpy(&mut lo[j * n..j * n + c1], l, &hi[..c1]);
            j = parent[j];
        }
    }
    // -D^-1
    for i in 0..n {
        let d = -(T::one() / fac[i * n + i]);
        for e in &mut x[i * n..(i + 1) * n] {
            *e *= d;
        }
    }
    // L^-1: from the root, row_i -= L_ij row_j for the ancestors j of i.
    for i in 0..n {
        let mut j = parent[i];
        while j != NO_PARENT {
            let l = fac[i * n + j];
            let (lo, hi) = x.split_at_mut(i * n);
            axpy(&mut hi[..n], -l, &lo[j * n..(j + 1) * n]);
            j = parent[j];
        }
    }
}

/// `M^-1` into `out` (row-major `n x n`, both triangles) with `fac` from [`factor`];
/// `last[k]` is the largest velocity index in the subtree of `k` (`k` itself for a leaf).
/// The substitutions of [`solve_neg_branches`] (without its sign) on the identity,
/// skipping what stays zero:
/// `L^-T e_k` is nonzero only at `k` and its ancestors, so row `i` of `L^-T` is nonzero only
/// in the columns `i..=last[i]`; and the upper triangle of `L^-1 (D^-1 L^-T)` needs only
/// the upper triangles of the ancestors' rows, so only it is computed, then mirrored.
#[cfg_attr(not(debug_assertions), inline(always))]
#[cfg_attr(debug_assertions, inline)]
pub fn inverse<T: Num>(parent: &[usize], last: &[usize], fac: &[T], n: usize, out: &mut [T]) {
    // the upper triangle starts as the identity's (the lower one is mirrored at the end)
    for i in 0..n {
        out[i * n + i] = T::one();
        for e in &mut out[i * n + i + 1..(i + 1) * n] {
            *e = T::zero();
        }
    }
    for i in (0..n).rev() {
        let (c0, c1) = (i, last[i] + 1);
        let mut j = parent[i];
        while j != NO_PARENT {
            let l = fac[i * n + j];
            let (lo, hi) = out.split_at_mut(i * n);
            axpy(&mut lo[j * n + c0..j * n + c1], -l, &hi[c0..c1]);
            j = parent[j];
        }
    }
    for i in 0..n {
        let d = T::one() / fac[i * n + i];
        for e in &mut out[i * n + i..i * n + last[i] + 1] {
            *e *= d;
        }
    }
    for i in 0..n {
        let mut j = parent[i];
        while j != NO_PARENT {
            let l = fac[i * n + j];
            let (lo, hi) = out.split_at_mut(i * n);
            axpy(&mut hi[i..n], -l, &lo[j * n + i..j * n + n]);
            j = parent[j];
        }
    }
    for r in 0..n {
        for c in 0..r {
            out[r * n + c] = out[c * n + r];
        }
    }
}

/// The largest velocity index in the subtree of each velocity (for [`inverse`]).
pub fn subtree_last(parent: &[usize], last: &mut [usize]) {
    for (k, l) in last.iter_mut().enumerate() {
        *l = k;
    }
    for k in (0..parent.len()).rev() {
        if parent[k] != NO_PARENT {
            last[parent[k]] = last[parent[k]].max(last[k]);
        }
    }
}

/// `y += a x`.
#[inline(always)]
fn axpy<T: Num>(y: &mut [T], a: T, x: &[T]) {
    for (u, w) in y.iter_mut().zip(x) {
        *u += a * *w;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn factor_and_solve_a_tree_matrix() {
        // velocities 0 - 1 - 2 and 1 - 3 (a branch): M has zeros at (2, 3) and (3, 2)
        let parent = [NO_PARENT, 0, 1, 1];
        let n = 4;
        // M = L^T D L with a chosen L on the tree's sparsity
        let l = [
            [1.0, 0.0, 0.0, 0.0],
            [0.5, 1.0, 0.0, 0.0],
            [-0.3, 0.2, 1.0, 0.0],
            [0.7, -0.4, 0.0, 1.0],
        ];
        let d = [2.0, 1.5, 0.7, 3.0];
        let mut m = vec![0.0f64; n * n];
        for r in 0..n {
            for c in 0..n {
                m[r * n + c] = (0..n).map(|k| l[k][r] * d[k] * l[k][c]).sum();
            }
        }
        assert!(m[2 * n + 3].abs() < 1e-15);
        let mut f = m.clone();
        factor(&parent, &mut f, n).unwrap();
        for r in 0..n {
            assert!((f[r * n + r] - d[r]).abs() < 1e-14);
            for c in 0..r {
                assert!((f[r * n + c] - l[r][c]).abs() < 1e-14, "{r} {c}");
            }
        }
        let mut last = [0; 4];
        subtree_last(&parent, &mut last);
        assert_eq!(last, [3, 3, 2, 3]);
        // -M^-1 M = -1 (M is zero off the branches, as the solve needs)
        let mut x = m.clone();
        solve_neg_branches(&parent, &last, &f, n, &mut x);
        for r in 0..n {
            for c in 0..n {
                let want = if r == c { -1.0 } else { 0.0 };
                assert!((x[r * n + c] - want).abs() < 1e-13, "{r} {c}");
            }
        }
        // the inverse: M^-1 M = 1
        let mut inv = vec![0.0; n * n];
        inverse(&parent, &last, &f, n, &mut inv);
        for r in 0..n {
            for c in 0..n {
                let p: f64 = (0..n).map(|k| inv[r * n + k] * m[k * n + c]).sum();
                let want = if r == c { 1.0 } else { 0.0 };
                assert!((p - want).abs() < 1e-13, "{r} {c}");
            }
        }
        // not positive definite: the pivot is named
        let mut bad = m.clone();
        bad[3 * n + 3] = -1.0;
        assert_eq!(factor(&parent, &mut bad, n), Err(3));
    }

    /// A tree whose numbering is not depth-first (velocity 2 hangs from 0, 3 from 1: the
    /// subtree of 1 is {1, 3}, not contiguous), a dense-looking M on its sparsity, and a
    /// right-hand side zero off the branches: the solve equals `-M^-1 x` computed densely.
    #[test]
    fn the_branch_solve_equals_a_dense_one_in_any_numbering() {
        let parent = [NO_PARENT, 0, 0, 1, 3];
        let n = parent.len();
        let anc = |mut k: usize, a: usize| loop {
            if k == a {
                break true;
            }
            if parent[k] == NO_PARENT {
                break false;
            }
            k = parent[k];
        };
        let branch = |r: usize, c: usize| anc(r, c) || anc(c, r);
        // M = L^T D L with L on the tree's sparsity
        let mut l = vec![0.0f64; n * n];
        for k in 0..n {
            l[k * n + k] = 1.0;
            let mut j = parent[k];
            while j != NO_PARENT {
                l[k * n + j] = 0.3 - 0.17 * (k + 2 * j) as f64 % 0.5;
                j = parent[j];
            }
        }
        let d = [2.0, 1.1, 0.8, 3.0, 1.7];
        let mut m = vec![0.0; n * n];
        for r in 0..n {
            for c in 0..n {
                m[r * n + c] = (0..n).map(|k| l[k * n + r] * d[k] * l[k * n + c]).sum();
                if !branch(r, c) {
                    assert!(m[r * n + c].abs() < 1e-15);
                    m[r * n + c] = 0.0;
                }
            }
        }
        let mut f = m.clone();
        factor(&parent, &mut f, n).unwrap();
        let mut last = [0; 5];
        subtree_last(&parent, &mut last);
        assert_eq!(last, [4, 4, 2, 4, 4]);
        let mut inv = vec![0.0; n * n];
        inverse(&parent, &last, &f, n, &mut inv);
        let mut x = vec![0.0; n * n];
        for r in 0..n {
            for c in 0..n {
                if branch(r, c) {
                    x[r * n + c] = 1.0 + (3 * r + 5 * c) as f64 % 7.0 - 3.5;
                }
            }
        }
        let mut got = x.clone();
        solve_neg_branches(&parent, &last, &f, n, &mut got);
        for r in 0..n {
            for c in 0..n {
                let want: f64 = -(0..n).map(|k| inv[r * n + k] * x[k * n + c]).sum::<f64>();
                assert!((got[r * n + c] - want).abs() < 1e-12, "{r} {c}");
            }
        }
        // and M^-1 M = 1 for the inverse of this numbering
        for r in 0..n {
            for c in 0..n {
                let p: f64 = (0..n).map(|k| inv[r * n + k] * m[k * n + c]).sum();
                assert!((p - if r == c { 1.0 } else { 0.0 }).abs() < 1e-13);
            }
        }
    }
}
