//! The one place where nalgebra matrices meet faer.
//!
//! nalgebra carries matrices in every public API; faer does the heavy dense decompositions
//! (SVD, QR, symmetric eigenvalues). nalgebra stores contiguous matrices column-major, which
//! is exactly what [`faer::MatRef::from_column_major_slice`] expects, so the way in is a
//! zero-copy view; the way out is a copy (faer owns its storage with its own column stride).

use faer::{Mat, MatRef};
use nalgebra::{DMatrix, Dim, IsContiguous, Matrix, RawStorage};

/// A zero-copy faer view of a contiguous (column-major) nalgebra matrix, static or dynamic.
pub fn faer_view<T, R: Dim, C: Dim, S>(m: &Matrix<T, R, C, S>) -> MatRef<'_, T>
where
    S: RawStorage<T, R, C> + IsContiguous,
{
    let (rows, cols) = m.shape();
    MatRef::from_column_major_slice(m.as_slice(), rows, cols)
}

/// Copies a faer matrix (view) into a new nalgebra `DMatrix`.
pub fn to_dmatrix<T: nalgebra::Scalar + Copy>(m: MatRef<'_, T>) -> DMatrix<T> {
    DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)])
}

/// Copies a nalgebra matrix into a new owned faer `Mat`.
pub fn to_faer<T: Copy, R: Dim, C: Dim, S: RawStorage<T, R, C>>(m: &Matrix<T, R, C, S>) -> Mat<T> {
    Mat::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)])
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix2x3;

    #[test]
    fn round_trip_keeps_every_element_in_place() {
        let a = Matrix2x3::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0);
        let v = faer_view(&a);
        assert_eq!((v.nrows(), v.ncols()), (2, 3));
        assert_eq!(v[(1, 2)], 6.0);
        assert_eq!(v[(0, 1)], 2.0);
        let back = to_dmatrix(v);
        assert_eq!(back.as_slice(), a.as_slice());
        let owned = to_faer(&a);
        assert_eq!(to_dmatrix(owned.as_ref()), back);
    }
}
