//! A simulated GNSS constellation: Keplerian orbits (no ephemeris decoding), satellite ECEF
//! position and velocity, visibility by an elevation mask, and windows in which only a
//! chosen subset of satellites is tracked.
//!
//! Each satellite moves on a Kepler ellipse `(a, e, i, Ω₀, ω, M₀)` (Misra & Enge 2011, §4.2;
//! IS-GPS-200, Table 20-IV without the perturbation terms). With the mean motion
//! `n = √(GM/a³)`, `M = M₀ + n t`, Kepler's equation `E − e sin E = M` (Newton), the
//! argument of latitude `u = ω + ν` and the radius `r = a(1 − e cos E)`, the earth rotation
//! enters through the longitude of the node in ECEF, `Ω = Ω₀ − ω_ie t` (the ECEF and the
//! inertial frame coincide at `t = 0`):
//!
//! $$ r^E = r\,[\cos u\cos\Omega - \sin u\cos i\sin\Omega,\ \cos u\sin\Omega + \sin u\cos i\cos\Omega,\ \sin u\sin i] $$
//!
//! The ECEF velocity is the time derivative of that expression, taken by num-dual from the
//! same generic code (so it includes `−ω_ie × r^E` exactly).

use estimation_core::Scalar;
use ins_models::earth::{EARTH_RATE, GM, c_enu_to_ecef, ecef_to_geodetic};
use nalgebra::Vector3;
use num_dual::Dual64;

/// The shape of a Walker-delta constellation `T/P/F` (total, planes, phasing).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstellationDesign {
    /// Number of orbital planes `P`.
    pub planes: usize,
    /// Satellites per plane (`T/P`).
    pub per_plane: usize,
    /// Walker phasing factor `F` (the in-plane offset between neighbouring planes is
    /// `F · 360°/T`).
    pub phasing: usize,
    /// Semi-major axis \[m\].
    pub semi_major_axis: f64,
    /// Eccentricity \[–\] (< 1).
    pub eccentricity: f64,
    /// Inclination \[rad\].
    pub inclination: f64,
    /// Longitude of the first plane's ascending node at `t = 0` \[rad\].
    pub first_node: f64,
}

impl ConstellationDesign {
    /// A GPS-like constellation: 24 satellites in 6 planes at 55°, `a = 26,561.76 km`
    /// (a period of half a sidereal day), circular, Walker phasing 1.
    pub const GPS: Self = Self {
        planes: 6,
        per_plane: 4,
        phasing: 1,
        semi_major_axis: 26_561_760.0,
        eccentricity: 0.0,
        inclination: 55.0 * std::f64::consts::PI / 180.0,
        first_node: 0.0,
    };
}

/// The Keplerian elements of one satellite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Orbit {
    /// Semi-major axis `a` \[m\].
    pub semi_major_axis: f64,
    /// Eccentricity `e`.
    pub eccentricity: f64,
    /// Inclination `i` \[rad\].
    pub inclination: f64,
    /// Longitude of the ascending node at `t = 0`, `Ω₀` \[rad\].
    pub node: f64,
    /// Argument of perigee `ω` \[rad\].
    pub perigee: f64,
    /// Mean anomaly at `t = 0`, `M₀` \[rad\].
    pub mean_anomaly: f64,
}

impl Orbit {
    /// ECEF position at time `t` \[s\] (generic: duals of `t` give the velocity).
    pub fn position<S: Scalar>(&self, t: S) -> Vector3<S> {
        let c = S::from_f64;
        let (a, e) = (c(self.semi_major_axis), c(self.eccentricity));
        let n = c((GM / self.semi_major_axis.powi(3)).sqrt());
        let m = c(self.mean_anomaly) + n * t;
        // Kepler's equation by Newton from E = M (quadratic convergence, e < 1)
        let mut big_e = m;
        for _ in 0..8 {
            big_e -= (big_e - e * big_e.sin() - m) / (S::one() - e * big_e.cos());
        }
        let nu = (c((1.0 - self.eccentricity.powi(2)).sqrt()) * big_e.sin()).atan2(big_e.cos() - e);
        let r = a * (S::one() - e * big_e.cos());
        let u = c(self.perigee) + nu;
        let node = c(self.node) - c(EARTH_RATE) * t;
        let (cu, su) = (u.cos(), u.sin());
        let (cn, sn) = (node.cos(), node.sin());
        let (ci, si) = (c(self.inclination.cos()), c(self.inclination.sin()));
        Vector3::new(
            r * (cu * cn - su * ci * sn),
            r * (cu * sn + su * ci * cn),
            r * su * si,
        )
    }

    /// ECEF position and velocity (earth-relative) at `t` \[s\].
    pub fn state(&self, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        let p = self.position(Dual64::new(t, 1.0));
        (p.map(|x| x.re), p.map(|x| x.eps))
    }
}

/// A satellite's ECEF position and velocity at the time it transmitted the signal received
/// at `t_rx`, and the signal travel time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transmission {
    /// Satellite number (index into the constellation).
    pub satellite: usize,
    /// ECEF position at transmission, in the ECEF frame of the transmission time \[m\].
    pub position: Vector3<f64>,
    /// ECEF velocity at transmission \[m/s\].
    pub velocity: Vector3<f64>,
    /// Travel time `τ = t_rx − t_tx` \[s\].
    pub travel_time: f64,
}

/// A simulated constellation.
#[derive(Debug, Clone, PartialEq)]
pub struct Constellation {
    /// The satellites' orbits.
    pub orbits: Vec<Orbit>,
}

impl Constellation {
    /// The Walker-delta constellation of `design`.
    pub fn walker(design: &ConstellationDesign) -> Self {
        let total = design.planes * design.per_plane;
        let two_pi = 2.0 * std::f64::consts::PI;
        let orbits = (0..design.planes)
            .flat_map(|p| {
                (0..design.per_plane).map(move |k| Orbit {
                    semi_major_axis: design.semi_major_axis,
                    eccentricity: design.eccentricity,
                    inclination: design.inclination,
                    node: design.first_node + two_pi * p as f64 / design.planes as f64,
                    perigee: 0.0,
                    mean_anomaly: two_pi * k as f64 / design.per_plane as f64
                        + two_pi * (design.phasing * p) as f64 / total as f64,
                })
            })
            .collect();
        Self { orbits }
    }

    /// The transmission of satellite `satellite` received at `t_rx` by a receiver at
    /// `receiver_ecef`: the light-time equation `τ = |R₃(ω_ie τ) r^E(t_rx − τ) − r_rx|/c`
    /// by fixed-point iteration (converges by a factor `|v_sat|/c` per step). `None` for an
    /// unknown satellite.
    pub fn transmission(
        &self,
        satellite: usize,
        t_rx: f64,
        receiver_ecef: &Vector3<f64>,
    ) -> Option<Transmission> {
        let orbit = self.orbits.get(satellite)?;
        let mut tau = 0.07;
        for _ in 0..4 {
            let (p, _) = orbit.state(t_rx - tau);
            tau = (earth_rotation(tau) * p - receiver_ecef).norm() / crate::SPEED_OF_LIGHT;
        }
        let (position, velocity) = orbit.state(t_rx - tau);
        Some(Transmission {
            satellite,
            position,
            velocity,
            travel_time: tau,
        })
    }

    /// Elevation of satellite position `sat_ecef` above the local horizon of `receiver_ecef`
    /// \[rad\].
    pub fn elevation(receiver_ecef: &Vector3<f64>, sat_ecef: &Vector3<f64>) -> f64 {
        let (lat, lon, _) = ecef_to_geodetic(receiver_ecef);
        let los = c_enu_to_ecef(lat, lon).transpose() * (sat_ecef - receiver_ecef);
        (los[2] / los.norm()).asin()
    }
}

/// `R₃(θ)`: the coordinates, in the ECEF frame of the reception, of a vector given in the
/// ECEF frame of a time `θ/ω_ie` earlier (the frame turned by `θ` about z).
pub fn earth_rotation(travel_time: f64) -> nalgebra::Matrix3<f64> {
    let theta = EARTH_RATE * travel_time;
    let (s, c) = theta.sin_cos();
    nalgebra::Matrix3::new(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0)
}

/// From `t_start` (inclusive) to `t_end` (exclusive), only `satellites` are tracked (those
/// of them above the mask).
#[derive(Debug, Clone, PartialEq)]
pub struct SubsetWindow {
    /// Start \[s\].
    pub t_start: f64,
    /// End \[s\].
    pub t_end: f64,
    /// The satellites tracked in the window.
    pub satellites: Vec<usize>,
}

/// Which satellites a receiver tracks: those above an elevation mask, restricted to a
/// subset inside the windows.
#[derive(Debug, Clone, PartialEq)]
pub struct Visibility {
    /// Elevation mask \[rad\].
    pub mask: f64,
    /// Windows of restricted tracking.
    pub windows: Vec<SubsetWindow>,
}

impl Visibility {
    /// The satellites tracked at `t_rx` by a receiver at `receiver_ecef`, in constellation
    /// order, with their transmissions.
    pub fn tracked(
        &self,
        constellation: &Constellation,
        t_rx: f64,
        receiver_ecef: &Vector3<f64>,
    ) -> Vec<Transmission> {
        let window = self
            .windows
            .iter()
            .find(|w| t_rx >= w.t_start && t_rx < w.t_end);
        (0..constellation.orbits.len())
            .filter(|k| window.is_none_or(|w| w.satellites.contains(k)))
            .filter_map(|k| constellation.transmission(k, t_rx, receiver_ecef))
            .filter(|tx| Constellation::elevation(receiver_ecef, &tx.position) >= self.mask)
            .collect()
    }

    /// The `count` highest satellites above the mask at `t_rx` (for choosing a window's
    /// subset), highest first.
    pub fn highest(
        &self,
        constellation: &Constellation,
        t_rx: f64,
        receiver_ecef: &Vector3<f64>,
        count: usize,
    ) -> Vec<usize> {
        let mut all: Vec<(f64, usize)> = (0..constellation.orbits.len())
            .filter_map(|k| constellation.transmission(k, t_rx, receiver_ecef))
            .map(|tx| {
                (
                    Constellation::elevation(receiver_ecef, &tx.position),
                    tx.satellite,
                )
            })
            .filter(|(el, _)| *el >= self.mask)
            .collect();
        all.sort_by(|a, b| b.0.total_cmp(&a.0));
        all.into_iter().take(count).map(|(_, k)| k).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ins_models::earth::geodetic_to_ecef;

    #[test]
    fn gps_orbits_have_the_radius_period_and_speed_of_gps() {
        let c = Constellation::walker(&ConstellationDesign::GPS);
        assert_eq!(c.orbits.len(), 24);
        let sidereal_half_day = 86_164.090_5 / 2.0;
        for orbit in &c.orbits {
            let (p0, v0) = orbit.state(0.0);
            let a = ConstellationDesign::GPS.semi_major_axis;
            assert!((p0.norm() - a).abs() < 1e-3);
            // inertial speed √(GM/a) ≈ 3.874 km/s; ECEF adds −ω×r (up to 1.94 km/s)
            let v_inertial = v0 + Vector3::new(0.0, 0.0, EARTH_RATE).cross(&p0);
            assert!((v_inertial.norm() - (GM / a).sqrt()).abs() < 1e-6);
            // after one orbital period the satellite is back in inertial space: in ECEF it
            // has turned by ω_ie T about z
            let period = 2.0 * std::f64::consts::PI * (a.powi(3) / GM).sqrt();
            assert!((period - sidereal_half_day).abs() < 0.1, "{period}");
            let back = earth_rotation(-period) * orbit.state(period).0;
            assert!((back - p0).norm() < 1e-4 * p0.norm() / 1e3);
        }
    }

    #[test]
    fn velocity_is_the_derivative_of_position_for_an_ellipse() {
        let orbit = Orbit {
            semi_major_axis: 26_559_700.0,
            eccentricity: 0.02,
            inclination: 0.96,
            node: 1.0,
            perigee: 0.4,
            mean_anomaly: 2.0,
        };
        for t in [0.0, 1234.5, 40_000.0] {
            let (_, v) = orbit.state(t);
            let h = 0.5;
            let fd = (orbit.position(t + h) - orbit.position(t - h)) / (2.0 * h);
            assert!((v - fd).norm() < 1e-4, "{}", (v - fd).norm());
        }
    }

    #[test]
    fn light_time_solves_its_equation_and_the_mask_and_windows_select() {
        let c = Constellation::walker(&ConstellationDesign::GPS);
        let rx = geodetic_to_ecef(0.8, 0.2, 300.0);
        let vis = Visibility {
            mask: 10f64.to_radians(),
            windows: vec![],
        };
        let tracked = vis.tracked(&c, 500.0, &rx);
        assert!(tracked.len() >= 5, "{}", tracked.len());
        for tx in &tracked {
            let range = (earth_rotation(tx.travel_time) * tx.position - rx).norm();
            let residual = range / crate::SPEED_OF_LIGHT - tx.travel_time;
            assert!(residual.abs() < 1e-15, "{residual}");
            assert!((0.066..0.09).contains(&tx.travel_time));
        }
        let best = vis.highest(&c, 500.0, &rx, 3);
        let window = Visibility {
            windows: vec![SubsetWindow {
                t_start: 400.0,
                t_end: 600.0,
                satellites: best.clone(),
            }],
            ..vis.clone()
        };
        let inside: Vec<usize> = window
            .tracked(&c, 500.0, &rx)
            .iter()
            .map(|t| t.satellite)
            .collect();
        let mut sorted = best;
        sorted.sort();
        assert_eq!(inside, sorted);
        assert_eq!(
            window.tracked(&c, 600.0, &rx).len(),
            vis.tracked(&c, 600.0, &rx).len()
        );
    }
}
