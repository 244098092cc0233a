//! The linear error models against the nonlinear strapdown equations themselves.
//!
//! A true and a computed whole state (ECEF position, velocity, `C_B^E`) are integrated
//! with the same nonlinear equations (the ECEF form of eqs. (7)–(11)) on a spherical earth
//! with radial point-mass gravity (the textbook setting of eqs. (23)–(27)); the computed one
//! uses the errored IMU. Their difference, expressed as psi-angle (or phi-angle) states, is
//! compared with the linear model integrated along the true trajectory. The residual is
//! second order: it shrinks ~100× when the errors shrink 10×. The notes' eq. (26) as
//! printed (with the extra `−(δω_EL − 2e×ω_IE)×v` term) and eqs. (25), (27) with the notes'
//! printed cross-product matrix do not converge: evidence for the errata.

use ins_models::earth::{EARTH_RATE, GM, SEMI_MAJOR_AXIS, c_enu_to_ecef};
use ins_models::error_model::cross::skew_symmetric;
use ins_models::error_model::*;
use nalgebra::{Matrix3, Rotation3, SVector, Vector3};

const R: f64 = SEMI_MAJOR_AXIS;

#[derive(Clone, Copy)]
struct Whole {
    r: Vector3<f64>,
    v: Vector3<f64>,
    c: Matrix3<f64>, // C_B^E
}

fn w_ie() -> Vector3<f64> {
    Vector3::new(0.0, 0.0, EARTH_RATE)
}

fn deriv(s: &Whole, f_b: &Vector3<f64>, w_b: &Vector3<f64>) -> Whole {
    let rn = s.r.norm();
    let g = -s.r * (GM / (rn * rn * rn));
    Whole {
        r: s.v,
        v: s.c * f_b + g - 2.0 * w_ie().cross(&s.v),
        c: s.c * skew_symmetric(w_b) - skew_symmetric(&w_ie()) * s.c,
    }
}

fn axpy(s: &Whole, k: &Whole, h: f64) -> Whole {
    Whole {
        r: s.r + k.r * h,
        v: s.v + k.v * h,
        c: s.c + k.c * h,
    }
}

fn rk4(s: &Whole, f_b: &Vector3<f64>, w_b: &Vector3<f64>, h: f64) -> Whole {
    let k1 = deriv(s, f_b, w_b);
    let k2 = deriv(&axpy(s, &k1, h / 2.0), f_b, w_b);
    let k3 = deriv(&axpy(s, &k2, h / 2.0), f_b, w_b);
    let k4 = deriv(&axpy(s, &k3, h), f_b, w_b);
    Whole {
        r: s.r + (k1.r + k2.r * 2.0 + k3.r * 2.0 + k4.r) * (h / 6.0),
        v: s.v + (k1.v + k2.v * 2.0 + k3.v * 2.0 + k4.v) * (h / 6.0),
        c: s.c + (k1.c + k2.c * 2.0 + k3.c * 2.0 + k4.c) * (h / 6.0),
    }
}

/// `C_E^L` (ENU) at an ECEF position on the sphere, and the geocentric latitude.
fn c_e_l(r: &Vector3<f64>) -> (Matrix3<f64>, f64) {
    let lat = (r[2] / r.norm()).asin();
    let lon = r[1].atan2(r[0]);
    (c_enu_to_ecef(lat, lon).transpose(), lat)
}

fn nav_at(s: &Whole, f_b: &Vector3<f64>, w_b: &Vector3<f64>) -> NavPoint<f64> {
    let (cel, lat) = c_e_l(&s.r);
    NavPoint::sphere(
        R,
        GM,
        EARTH_RATE,
        lat,
        s.r.norm() - R,
        cel * s.v,
        cel * s.c,
        *f_b,
        *w_b,
    )
}

/// Psi-angle errors (computer frame) of `est` against `truth`.
fn psi_errors(truth: &Whole, est: &Whole) -> SVector<f64, 9> {
    let (cec, _) = c_e_l(&est.r);
    let dr = cec * (est.r - truth.r);
    let dv = cec * (est.v - truth.v);
    // Ĉ_B^c = (I − [ψ×]) C_B^c  →  ψ = −log(Ĉ_B^c C_c^B)
    let m = cec * est.c * truth.c.transpose() * cec.transpose();
    let psi = -Rotation3::from_matrix(&m).scaled_axis();
    SVector::<f64, 9>::from_iterator(dr.iter().chain(dv.iter()).chain(psi.iter()).copied())
}

/// Phi-angle errors (true frame, components compared) of `est` against `truth`.
fn phi_errors(truth: &Whole, est: &Whole) -> SVector<f64, 9> {
    let (cec, _) = c_e_l(&est.r);
    let (cet, _) = c_e_l(&truth.r);
    let dr = cet * (est.r - truth.r);
    let dv = cec * est.v - cet * truth.v;
    let m = cec * est.c * truth.c.transpose() * cet.transpose();
    let phi = -Rotation3::from_matrix(&m).scaled_axis();
    SVector::<f64, 9>::from_iterator(dr.iter().chain(dv.iter()).chain(phi.iter()).copied())
}

#[derive(Clone, Copy, PartialEq)]
enum Variant {
    Psi,
    Phi,
    NotesEq26AsPrinted,
    NotesPrintedCrossMatrix,
    NotesBodySpecificForce,
}

fn linear_rates(
    variant: Variant,
    x: &SVector<f64, 9>,
    nav: &NavPoint<f64>,
    err: &InstrumentErrors<f64>,
) -> SVector<f64, 9> {
    match variant {
        Variant::Psi => psi_rates(x, nav, err),
        Variant::Phi => phi_rates(x, nav, err),
        Variant::NotesEq26AsPrinted => {
            // eq. (26) as printed adds −(δω_EL − 2 e × ω_IE) × v to the psi form
            let mut out = psi_rates(x, nav, err);
            let dr = Vector3::new(x[0], x[1], x[2]);
            let dv = Vector3::new(x[3], x[4], x[5]);
            let e = nav.position_angle(&dr);
            let extra = -(transport_rate_error(nav, &dr, &dv) - e.cross(&nav.earth_rate_l()) * 2.0)
                .cross(&nav.velocity_l);
            for i in 0..3 {
                out[3 + i] += extra[i];
            }
            out
        }
        Variant::NotesBodySpecificForce => {
            // eqs. (23′), (26) as printed: a_sf^B × ψ instead of a_sf^L × ψ
            let mut out = psi_rates(x, nav, err);
            let psi = Vector3::new(x[6], x[7], x[8]);
            let d = (nav.specific_force_b - nav.specific_force_l()).cross(&psi);
            for i in 0..3 {
                out[3 + i] += d[i];
            }
            out
        }
        Variant::NotesPrintedCrossMatrix => {
            // eqs. (25) and (27) with Ω = the printed matrix = −[ω×]
            let mut out = psi_rates(x, nav, err);
            let dr = Vector3::new(x[0], x[1], x[2]);
            let psi = Vector3::new(x[6], x[7], x[8]);
            let rho = nav.transport_rate_l();
            let w = nav.earth_rate_l() + rho;
            let a = rho.cross(&dr) * 2.0;
            let b = w.cross(&psi) * 2.0;
            for i in 0..3 {
                out[i] += a[i];
                out[6 + i] += b[i];
            }
            out
        }
    }
}

struct Run {
    nonlinear: SVector<f64, 9>,
    linear: SVector<f64, 9>,
    nav_end: NavPoint<f64>,
}

/// Flies `duration` seconds with RK4 (step `h`), initial psi errors `scale · x0`.
fn fly(variant: Variant, scale: f64, duration: f64) -> Run {
    let h = 0.5;
    let lat0 = 40f64.to_radians();
    let lon0 = 10f64.to_radians();
    let r0 =
        Vector3::new(lat0.cos() * lon0.cos(), lat0.cos() * lon0.sin(), lat0.sin()) * (R + 1000.0);
    let (cel, _) = c_e_l(&r0);
    let c_b_l = *Rotation3::from_euler_angles(0.03, -0.02, 1.1).matrix();
    let v_l = Vector3::new(150.0, 100.0, 0.0);
    let g0 = GM / (R + 1000.0f64).powi(2);
    let truth0 = Whole {
        r: r0,
        v: cel.transpose() * v_l,
        c: cel.transpose() * c_b_l,
    };
    let nav0 = nav_at(&truth0, &Vector3::zeros(), &Vector3::zeros());
    // approximately level flight with a slow turn and a forward push
    let f_b = c_b_l.transpose() * Vector3::new(0.0, 0.0, g0) + Vector3::new(0.3, 0.0, 0.0);
    let w_b = c_b_l.transpose() * (nav0.earth_rate_l() + nav0.transport_rate_l())
        + Vector3::new(0.0, 0.0, 0.004);
    let da = Vector3::new(5e-4, -3e-4, 8e-4) * scale;
    let dw = Vector3::new(2e-6, -1e-6, 3e-6) * scale;
    let err = InstrumentErrors {
        accel_b: da,
        gyro_b: dw,
        gravity_l: Vector3::zeros(),
    };
    // computed initial state from psi errors
    let dr = Vector3::new(20.0, -15.0, 3.0) * scale;
    let dv = Vector3::new(0.2, -0.1, 0.02) * scale;
    let psi = Vector3::new(2e-4, -1e-4, 1e-3) * scale;
    let c_l_e = cel.transpose();
    let r_hat = r0 + c_l_e * dr;
    let (cec, _) = c_e_l(&r_hat);
    let est0 = Whole {
        r: r_hat,
        v: truth0.v + cec.transpose() * dv,
        c: cec.transpose() * Rotation3::from_scaled_axis(-psi).matrix() * cec * truth0.c,
    };
    let mut x = match variant {
        Variant::Phi => phi_errors(&truth0, &est0),
        _ => psi_errors(&truth0, &est0),
    };
    let (f_hat, w_hat) = (f_b + da, w_b + dw);
    let (mut truth, mut est) = (truth0, est0);
    let steps = (duration / h).round() as usize;
    for _ in 0..steps {
        let mid = rk4(&truth, &f_b, &w_b, h / 2.0);
        let end = rk4(&mid, &f_b, &w_b, h / 2.0);
        let (n0, n1, n2) = (
            nav_at(&truth, &f_b, &w_b),
            nav_at(&mid, &f_b, &w_b),
            nav_at(&end, &f_b, &w_b),
        );
        let k1 = linear_rates(variant, &x, &n0, &err);
        let k2 = linear_rates(variant, &(x + k1 * (h / 2.0)), &n1, &err);
        let k3 = linear_rates(variant, &(x + k2 * (h / 2.0)), &n1, &err);
        let k4 = linear_rates(variant, &(x + k3 * h), &n2, &err);
        x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
        est = rk4(&rk4(&est, &f_hat, &w_hat, h / 2.0), &f_hat, &w_hat, h / 2.0);
        truth = end;
    }
    let nonlinear = match variant {
        Variant::Phi => phi_errors(&truth, &est),
        _ => psi_errors(&truth, &est),
    };
    Run {
        nonlinear,
        linear: x,
        nav_end: nav_at(&truth, &f_b, &w_b),
    }
}

/// Largest relative block error (position, velocity, attitude) of the linear prediction.
fn misfit(run: &Run) -> f64 {
    (0..3)
        .map(|b| {
            let nl = run.nonlinear.fixed_rows::<3>(3 * b);
            let li = run.linear.fixed_rows::<3>(3 * b);
            (nl - li).norm() / nl.norm()
        })
        .fold(0.0, f64::max)
}

#[test]
fn psi_model_matches_nonlinear_strapdown_to_second_order() {
    for duration in [60.0, 600.0] {
        let big = misfit(&fly(Variant::Psi, 1.0, duration));
        let small = misfit(&fly(Variant::Psi, 0.1, duration));
        println!("psi, {duration} s: misfit {big:.3e} (errors ×1), {small:.3e} (×0.1)");
        assert!(big < 2e-2, "{big}");
        // second-order residual: ×0.1 errors give ≈ ×0.1 relative misfit
        assert!(small < 0.2 * big, "{small} vs {big}");
    }
}

#[test]
fn phi_model_matches_nonlinear_strapdown_to_second_order() {
    for duration in [60.0, 600.0] {
        let big = misfit(&fly(Variant::Phi, 1.0, duration));
        let small = misfit(&fly(Variant::Phi, 0.1, duration));
        println!("phi, {duration} s: misfit {big:.3e} (errors ×1), {small:.3e} (×0.1)");
        assert!(small < 0.2 * big, "{small} vs {big}");
    }
}

/// Erratum evidence: eq. (26) as printed keeps a first-order misfit that does not shrink
/// with the errors; the printed cross-product matrix in (25), (27) is wrong outright.
#[test]
fn notes_as_printed_do_not_match() {
    let duration = 600.0;
    let psi = misfit(&fly(Variant::Psi, 0.1, duration));
    let eq26 = misfit(&fly(Variant::NotesEq26AsPrinted, 0.1, duration));
    let eq26_small = misfit(&fly(Variant::NotesEq26AsPrinted, 0.01, duration));
    let printed = misfit(&fly(Variant::NotesPrintedCrossMatrix, 0.1, duration));
    let body_force = misfit(&fly(Variant::NotesBodySpecificForce, 0.1, duration));
    println!(
        "600 s, ×0.1 errors: psi {psi:.3e}, eq. (26) as printed {eq26:.3e} (×0.01: {eq26_small:.3e}), printed Ω {printed:.3e}, a_sf^B × ψ {body_force:.3e}"
    );
    assert!(body_force > 10.0 * psi);
    assert!(eq26 > 10.0 * psi);
    assert!(
        eq26_small > 0.5 * eq26,
        "first-order misfit must not shrink"
    );
    assert!(printed > 10.0 * psi);
}

/// The transformation ψ = φ − e, δv_ψ = δv_φ + e × v maps the phi-form linear solution
/// onto the psi-form linear solution (both started from the same pair of whole states).
#[test]
fn phi_and_psi_solutions_are_related_by_the_position_angle() {
    let duration = 300.0;
    let psi_run = fly(Variant::Psi, 0.1, duration);
    let phi_run = fly(Variant::Phi, 0.1, duration);
    let mapped = phi_to_psi(&phi_run.linear, &phi_run.nav_end);
    let r = (mapped - psi_run.linear).norm() / psi_run.linear.norm();
    let back = psi_to_phi(&mapped, &phi_run.nav_end);
    println!("300 s: |phi_to_psi(x_φ) − x_ψ| / |x_ψ| = {r:.2e}");
    assert!(r < 1e-3, "{r}");
    assert!((back - phi_run.linear).norm() < 1e-12 * phi_run.linear.norm());
    // without the transformation the two differ at first order
    let raw = (phi_run.linear - psi_run.linear).norm() / psi_run.linear.norm();
    assert!(raw > 10.0 * r, "{raw} vs {r}");
}
