//! The BLAS and LAPACK behind clarabel's positive-semidefinite cones (feature `sdp`): the
//! system OpenBLAS (`libopenblas-dev`), whose `libopenblas` holds both.
//!
//! clarabel declares the Fortran routines (`dsyevr_`, `dgemm_`, …) through the `blas` and
//! `lapack` crates, with no provider chosen; this empty block links the library that
//! defines them into every program that uses this crate with the feature. rustc places the
//! native libraries of all crates after all Rust crates on the link line, so the library
//! is linked even under `--as-needed`.

#[link(name = "openblas")]
unsafe extern "C" {}
