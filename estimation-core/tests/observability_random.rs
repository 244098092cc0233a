//! Random systems with a known unobservable subspace of every dimension `0 … n−1`,
//! expressed in state units spanning 10⁻⁶ … 10⁶: the analysis with the state scaling
//! recovers the dimension exactly and the subspace to an angle below 1e-8.

use estimation_core::StateLayout;
use estimation_core::observability::{Analyzer, StateScaling, largest_principal_angle};
use nalgebra::{DMatrix, DVector};

use estimation_core::random::SplitMix64;

/// An `r × c` matrix of uniforms in `[−1, 1)`, drawn row by row (numpy's order).
fn matrix(g: &mut SplitMix64, r: usize, c: usize) -> DMatrix<f64> {
    g.matrix(nalgebra::Dyn(r), nalgebra::Dyn(c))
}

/// A random system in scaled coordinates whose unobservable subspace is `span(Q₂)`:
/// in `y = Qᵀx̃`, `A = [[A₁₁, 0], [A₂₁, A₂₂]]`, `H_y = [H₁, 0]` with `(A₁₁, H₁)` observable,
/// so the last `k` coordinates never reach the measurements. Then the physical system
/// `x = S x̃`: `Φ = S Q A Qᵀ S⁻¹`, `H = H_y Qᵀ S⁻¹`.
struct Case {
    phi: DMatrix<f64>,
    h: DMatrix<f64>,
    units: Vec<f64>,
    null_scaled: DMatrix<f64>,
}

fn case(g: &mut SplitMix64, n: usize, k: usize, m: usize) -> Case {
    let q = matrix(g, n, n).qr().q();
    let r = n - k;
    // A₁₁ orthogonal (a rotation-like, well-conditioned observable part), the rest random
    let a11 = matrix(g, r.max(1), r.max(1)).qr().q();
    let mut a = 0.5 * matrix(g, n, n);
    for i in 0..r {
        for j in 0..n {
            a[(i, j)] = if j < r { a11[(i, j)] } else { 0.0 };
        }
    }
    let mut hy = matrix(g, m, n);
    for i in 0..m {
        for j in r..n {
            hy[(i, j)] = 0.0;
        }
    }
    let units: Vec<f64> = (0..n).map(|_| 10f64.powf(6.0 * g.uniform())).collect();
    // make sure the extremes 1e-6 and 1e6 both occur
    let mut units = units;
    units[0] = 1e-6;
    if n > 1 {
        units[n - 1] = 1e6;
    }
    let s = DVector::from_vec(units.clone());
    let phi_scaled = &q * a * q.transpose();
    let h_scaled = hy * q.transpose();
    let phi = DMatrix::from_fn(n, n, |i, j| s[i] * phi_scaled[(i, j)] / s[j]);
    let h = DMatrix::from_fn(m, n, |i, j| h_scaled[(i, j)] / s[j]);
    Case {
        phi,
        h,
        units,
        null_scaled: q.columns(r, k).into_owned(),
    }
}

#[test]
fn known_null_spaces_recovered_across_scalings() {
    let mut g = SplitMix64::new(20_260_509);
    let mut worst: f64 = 0.0;
    let mut cases = 0;
    for n in 2..=9 {
        for k in 0..n {
            for m in 1..=3 {
                for _rep in 0..2 {
                    let c = case(&mut g, n, k, m);
                    let analyzer = Analyzer::new(StateLayout::numbered(n))
                        .with_scaling(StateScaling::from_units(&c.units).unwrap())
                        .unwrap();
                    let report = analyzer.analyze_pair(&c.phi, &c.h).unwrap();
                    assert_eq!(
                        report.rank(),
                        n - k,
                        "n={n} k={k} m={m}: σ = {:?}",
                        report.singular_values()
                    );
                    let angle =
                        largest_principal_angle(&report.null_space_scaled(), &c.null_scaled)
                            .unwrap();
                    assert!(angle < 1e-8, "n={n} k={k} m={m}: angle {angle:e}");
                    // in state units it is S·(the scaled basis): measured in the scaled
                    // metric the angle is the one above, so only check the mapping
                    let phys = report.null_space();
                    for i in 0..n {
                        for j in 0..k {
                            let expected = c.units[i] * report.null_space_scaled()[(i, j)];
                            assert!((phys[(i, j)] - expected).abs() <= 1e-15 * expected.abs());
                        }
                    }
                    // and the readable basis spans it too
                    if k > 0 {
                        let readable = DMatrix::from_columns(
                            &report
                                .unobservable
                                .iter()
                                .map(|d| d.coefficients.clone())
                                .collect::<Vec<_>>(),
                        );
                        let a = largest_principal_angle(&readable, &c.null_scaled).unwrap();
                        assert!(a < 1e-8, "readable basis angle {a:e}");
                    }
                    worst = worst.max(angle);
                    cases += 1;
                }
            }
        }
    }
    assert_eq!(cases, 2 * 3 * (2..=9).sum::<usize>());
    eprintln!("{cases} cases, worst subspace angle {worst:e}");
}

/// Why scaling matters: the same systems analysed in raw state units (no scaling) get
/// the rank or the subspace wrong in some cases, since columns then differ by up to 10¹².
#[test]
fn without_scaling_the_same_systems_fail() {
    let mut g = SplitMix64::new(7);
    let mut failures = 0;
    let mut total = 0;
    for n in 4..=9 {
        for k in 1..n {
            let c = case(&mut g, n, k, 1);
            let report = Analyzer::new(StateLayout::numbered(n))
                .analyze_pair(&c.phi, &c.h)
                .unwrap();
            let s = DVector::from_vec(c.units.clone());
            let mut phys = c.null_scaled.clone();
            for (i, mut row) in phys.row_iter_mut().enumerate() {
                row *= s[i];
            }
            let wrong = report.rank() != n - k
                || largest_principal_angle(&report.null_space(), &phys).unwrap() > 1e-8;
            failures += usize::from(wrong);
            total += 1;
        }
    }
    eprintln!("unscaled: {failures} of {total} cases wrong");
    assert!(
        failures > total / 4,
        "only {failures} of {total} unscaled cases failed"
    );
}
