//! The derived 9-state `F` against the book's hand derivation and the course-notes
//! exercises: entry by entry against `explicit.rs`, the 7th row (Segment 3 exercise 2) and
//! the first three rows (Segment 4 exercise) in closed form, and the generated LaTeX
//! against the matrix printed in `book/src/nine-state-filter.md`.

use ins_models::error_model::*;
use ins_models::generated::{psi9_dynamics_matrix, psi15_dynamics_matrix};
use nalgebra::{Matrix3, Vector3};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;

prop_compose! {
    fn nav_point()(
        lat in -1.4f64..1.4, h in -100.0f64..12_000.0,
        v in prop::array::uniform3(-300.0f64..300.0),
        e in prop::array::uniform3(-3.0f64..3.0),
        f in prop::array::uniform3(-30.0f64..30.0),
        w in prop::array::uniform3(-1.0f64..1.0),
    ) -> NavPoint<f64> {
        let c: Matrix3<f64> = *nalgebra::Rotation3::from_euler_angles(e[0], e[1], e[2]).matrix();
        NavPoint::wgs84(lat, h, Vector3::from(v), c, Vector3::from(f), Vector3::from(w))
    }
}

fn config() -> ProptestConfig {
    ProptestConfig {
        cases: 512,
        rng_seed: RngSeed::Fixed(0x0e7e_5c15),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(config())]

    /// Generated F equals the independently hand-written F (`explicit.rs`) to round-off.
    #[test]
    fn generated_equals_hand_written(nav in nav_point()) {
        let g = psi9_dynamics_matrix(&nav);
        let hand = nine_state_dynamics_matrix(&nav);
        prop_assert!((g - hand).amax() <= 1e-15 * hand.amax().max(1.0), "{}", g - hand);
    }

    /// Segment 3 exercise 2: row 7 is `[0 … 0, α_z + ρ_z, −(α_y + ρ_y)]` and `−(C_B^L)_{1·}`
    /// in the gyro-bias columns.
    #[test]
    fn seventh_row(nav in nav_point()) {
        let f = psi15_dynamics_matrix(&nav, &[0.0, 0.0]);
        let (a, r) = (nav.earth_rate_l(), nav.transport_rate_l());
        let mut expected = [0.0; 15];
        expected[7] = a[2] + r[2];
        expected[8] = -(a[1] + r[1]);
        for j in 0..3 {
            expected[9 + j] = -nav.c_b_l[(0, j)];
        }
        for (j, e) in expected.iter().enumerate() {
            prop_assert!((f[(6, j)] - e).abs() <= 1e-15 * e.abs().max(1e-5), "column {j}");
        }
    }

    /// Segment 4 exercise: rows 1–3 are `[−[ρ×] | I | 0]`, ρ the geographic transport rate
    /// `(−v_N/(R_M+h), v_E/(R_N+h), v_E tan φ/(R_N+h))`.
    #[test]
    fn first_three_rows(nav in nav_point()) {
        let f = psi9_dynamics_matrix(&nav);
        let (rm, rn) = (nav.earth.meridian_radius + nav.height, nav.earth.transverse_radius + nav.height);
        let (ve, vn) = (nav.velocity_l[0], nav.velocity_l[1]);
        let rho = [-vn / rm, ve / rn, ve * nav.latitude.tan() / rn];
        let expected = [
            [0.0, rho[2], -rho[1], 1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [-rho[2], 0.0, rho[0], 0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
            [rho[1], -rho[0], 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
        ];
        for (i, row) in expected.iter().enumerate() {
            for (j, e) in row.iter().enumerate() {
                prop_assert!((f[(i, j)] - e).abs() <= 1e-15 * e.abs().max(1.0), "({i}, {j})");
            }
        }
    }
}

/// The rows of the first `F = \left[\begin{array}…` matrix in a markdown file, with
/// spaces, `\,`, row ends and `\hline` removed.
fn latex_rows(markdown: &str) -> Vec<String> {
    let start = markdown.find("F = \\left[\\begin{array}").unwrap();
    let body = &markdown[start..];
    let end = body.find("\\end{array}").unwrap();
    body[..end]
        .lines()
        .skip(1)
        .map(|l| {
            l.replace("\\hline", "")
                .replace("\\\\", "")
                .replace("\\,", "")
                .replace(' ', "")
        })
        .filter(|l| !l.is_empty())
        .collect()
}

/// The generated LaTeX of the 9-state F is the book's hand-derived matrix, row by row,
/// once the book's `c_x` and `w_x` are written as `ρ_x` (they are equal: `α_x = 0` in ENU,
/// and the generator simplifies `2·0 + ρ_x` to `ρ_x`).
#[test]
fn generated_latex_is_the_books_matrix() {
    let root = codegen::workspace_root();
    let book = std::fs::read_to_string(root.join("book/src/nine-state-filter.md")).unwrap();
    let book_rows: Vec<String> = latex_rows(&book)
        .into_iter()
        .map(|r| r.replace("c_x", "\\rho_x").replace("w_x", "\\rho_x"))
        .collect();
    let generated = std::fs::read_to_string(root.join("codegen/derivations/psi9.md")).unwrap();
    let generated_rows = latex_rows(&generated);
    assert_eq!(book_rows.len(), 9);
    assert_eq!(generated_rows, book_rows);
}
