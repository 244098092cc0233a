//! Copies of short columns between the filter's `n`-long columns and its kernels' padded
//! ones (columns of a multiple of 8 rows).
//!
//! A column of a navigation filter is 9 to 30 numbers long. `copy_from_slice` of such a
//! column is a call of the C library's `memcpy` (its length is known at run time only),
//! which costs more than the copy: at `n = 21` the per-column calls of one UD step were
//! about 8 % of its time. Here a column is moved by fixed blocks of 8 (4, 2) elements,
//! which the compiler keeps as vector moves in line; a length that is not a multiple of
//! the block copies its last block again, overlapping the one before (the same values).

/// Copies `src` into the first `src.len()` elements of `dst` (longer or as long) by
/// fixed-size blocks, without a call of `memcpy` for a short column.
#[inline(always)]
pub(super) fn copy_column<T: Copy>(dst: &mut [T], src: &[T]) {
    let n = src.len();
    let dst = &mut dst[..n];
    if n >= 8 {
        let mut o = 0;
        while o + 8 <= n {
            copy_block::<T, 8>(&mut dst[o..], &src[o..]);
            o += 8;
        }
        if o < n {
            copy_block::<T, 8>(&mut dst[n - 8..], &src[n - 8..]);
        }
    } else if n >= 4 {
        copy_block::<T, 4>(dst, src);
        copy_block::<T, 4>(&mut dst[n - 4..], &src[n - 4..]);
    } else if n >= 2 {
        copy_block::<T, 2>(dst, src);
        copy_block::<T, 2>(&mut dst[n - 2..], &src[n - 2..]);
    } else {
        copy_block::<T, 1>(dst, src);
    }
}

/// The first `B` elements of `src` into `dst` (both at least `B` long).
#[inline(always)]
fn copy_block<T: Copy, const B: usize>(dst: &mut [T], src: &[T]) {
    if let (Some(d), Some(s)) = (dst.first_chunk_mut::<B>(), src.first_chunk::<B>()) {
        *d = *s;
    }
}

/// Copies the column-major matrix `a` (columns `n` long) into `out`, columns `ld` long, as
/// many columns as both hold (the rows `n..ld` of each column are left as they are).
#[inline(always)]
pub(super) fn pad_columns<T: Copy>(out: &mut [T], a: &[T], n: usize, ld: usize) {
    if n == 0 {
        return;
    }
    for (o, c) in out.chunks_exact_mut(ld).zip(a.chunks_exact(n)) {
        copy_column(o, c);
    }
}

/// The inverse of [`pad_columns`]: the first `n` rows of each padded column into `a`.
#[inline(always)]
pub(super) fn unpad_columns<T: Copy>(a: &mut [T], padded: &[T], n: usize, ld: usize) {
    if n == 0 {
        return;
    }
    for (c, p) in a.chunks_exact_mut(n).zip(padded.chunks_exact(ld)) {
        copy_column(c, &p[..n]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_length_copies_exactly_the_column() {
        for n in 0..40 {
            let src: Vec<f64> = (0..n).map(|i| i as f64 + 0.5).collect();
            let mut dst = vec![-1.0; n + 3];
            copy_column(&mut dst, &src);
            assert_eq!(&dst[..n], &src[..], "n = {n}");
            assert!(
                dst[n..].iter().all(|&v| v == -1.0),
                "n = {n}: wrote past the column"
            );
        }
    }

    #[test]
    fn padding_and_unpadding_round_trip_and_keep_the_padding_rows() {
        for n in 1..27usize {
            let ld = n.div_ceil(8) * 8;
            let a: Vec<f64> = (0..n * n).map(|i| i as f64).collect();
            let mut out = vec![7.0; ld * n];
            pad_columns(&mut out, &a, n, ld);
            for (c, col) in out.chunks_exact(ld).enumerate() {
                assert_eq!(&col[..n], &a[c * n..(c + 1) * n]);
                assert!(col[n..].iter().all(|&v| v == 7.0));
            }
            let mut back = vec![0.0; n * n];
            unpad_columns(&mut back, &out, n, ld);
            assert_eq!(back, a);
        }
    }
}
