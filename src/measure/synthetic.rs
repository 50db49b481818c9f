//! Droplets that physics produces, on particle lattices, with their exact contact angles: the
//! test shapes of the angle readers.
//!
//! **2D**: the Young–Laplace profile of a droplet on a vertical wall under gravity (curvature
//! κ = κ₀ − Bo·u in units of the contact length L, u the height above the lower contact
//! point, Bo = ρ g L²/σ). For given θA and θR the first integral fixes κ₀ = sin θA + sin θR +
//! Bo/2 (the curve's tangent turns from θA to θR between heights 0 and L), and the Bond number
//! is found by shooting so that the curve meets the wall again exactly at height L. A 2D
//! droplet on a vertical wall has one Bond number per angle pair (its weight is balanced by
//! σ(cos θR − cos θA) exactly), so [`YoungLaplace::bond`] is an output.
//!
//! **3D**: the 2D profile swept laterally: the section at lateral offset y is the mid-plane
//! profile scaled by √(1 − (2y/L)²) about the contact line's midpoint, so the footprint is a
//! disc of diameter L and the mid-plane section (the side view the angles are defined in) is
//! the Young–Laplace profile exactly. And, without gravity, the spherical cap.
//!
//! Lattices have spacing 1 (lengths are in particle spacings), the wall plane at x = 0, the
//! first layer at x = ½ as in the solver's scene, a seeded sub-lattice offset along the wall
//! (so contact points fall anywhere between rows) and a seeded uniform jitter of ±`jitter` per
//! coordinate (the solver's `scene.jitter`).

use super::young_laplace::Profile;
use crate::rng::SplitMix64;

/// A 2D Young–Laplace droplet of unit contact length on the wall x = 0, contact points at
/// heights ∓½.
#[derive(Clone, Debug)]
pub struct YoungLaplace {
    /// advancing and receding angles (degrees)
    pub theta_a_deg: f64,
    pub theta_r_deg: f64,
    /// Bond number on the contact length, ρ g L²/σ
    pub bond: f64,
    /// the profile (contact length 1)
    pub profile: Profile,
    /// the interface from the lower to the upper contact point, finely sampled
    pub outline: Vec<[f64; 2]>,
}

/// Integration step of the generator (in contact lengths).
const STEP: f64 = 1e-3;

impl YoungLaplace {
    /// The profile with angles θA > θR (degrees, each in (0°, 180°)), or why there is none.
    pub fn solve(theta_a_deg: f64, theta_r_deg: f64) -> Result<Self, String> {
        if !(theta_a_deg > theta_r_deg && theta_r_deg > 0.0 && theta_a_deg < 180.0) {
            return Err(format!(
                "need 0° < θR < θA < 180° (got θA {theta_a_deg}°, θR {theta_r_deg}°)"
            ));
        }
        let (ta, tr) = (theta_a_deg.to_radians(), theta_r_deg.to_radians());
        let profile = |bo: f64| Profile {
            wall_x: 0.0,
            z_a: -0.5,
            theta_a: ta,
            k: [ta.sin() + tr.sin() + 0.5 * bo, -bo, 0.0],
            ell: 1.0,
        };
        // the curve's return height minus one, as a function of the Bond number
        let miss = |bo: f64| profile(bo).trace(16, STEP, 20.0).ok().map(|t| t.z_r - 0.5);
        // The first integral makes the angle at a return at height 1 either θR or 180° − θR:
        // scan for brackets of the return height and keep the first root with the angle θR.
        let bisect = |mut a: f64, mut b: f64, mut fa: f64| {
            for _ in 0..100 {
                let m = 0.5 * (a + b);
                let fm = miss(m)?;
                if fm * fa <= 0.0 {
                    b = m;
                } else {
                    a = m;
                    fa = fm;
                }
                if b - a < 1e-13 {
                    break;
                }
            }
            Some(0.5 * (a + b))
        };
        let mut lo = 0.0;
        let mut f_lo = miss(lo);
        let mut found = None;
        for i in 1..=800 {
            let bo = i as f64 * 0.025;
            let f = miss(bo);
            if let (Some(a), Some(b)) = (f_lo, f)
                && a * b <= 0.0
                && let Some(root) = bisect(lo, bo, a)
                && let Ok(t) = profile(root).trace(16, STEP, 20.0)
                && (t.theta_r - tr).abs() < 1e-6
            {
                found = Some(root);
                break;
            }
            lo = bo;
            f_lo = f;
        }
        let bond = found.ok_or_else(|| {
            format!("no Young–Laplace droplet with θA {theta_a_deg}° and θR {theta_r_deg}° for Bond numbers 0–20")
        })?;
        let p = profile(bond);
        let traced = p.trace(4000, STEP, 20.0).map_err(|e| e.to_string())?;
        Ok(Self {
            theta_a_deg,
            theta_r_deg,
            bond,
            profile: p,
            outline: traced.nodes,
        })
    }

    /// Where the horizontal line at height `z` (contact lengths) crosses the droplet's outline
    /// ([`crossings`]).
    pub fn crossings(&self, z: f64) -> Vec<f64> {
        crossings(&self.outline, z)
    }

    /// Whether (x, z) (contact lengths) lies in the liquid.
    pub fn inside(&self, x: f64, z: f64) -> bool {
        inside_crossings(&self.crossings(z), x)
    }

    /// The 2D droplet with `spacings` particle spacings along its contact length on a lattice
    /// of spacing 1 (see the module doc). The wall is x = 0.
    pub fn lattice_2d(&self, spacings: f64, jitter: f64, seed: u64) -> Vec<[f64; 2]> {
        let mut rng = SplitMix64::new(seed);
        let off = rng.uniform();
        let (x1, z0, z1) = self.extent();
        let mut pts = Vec::new();
        let k0 = (z0 * spacings - off).floor() as i64 - 1;
        let k1 = (z1 * spacings - off).ceil() as i64 + 1;
        for k in k0..=k1 {
            let z = k as f64 + off;
            let xs = self.crossings(z / spacings);
            let imax = (x1 * spacings).ceil() as i64 + 1;
            for i in 0..imax {
                let x = i as f64 + 0.5;
                if inside_crossings(&xs, x / spacings) {
                    pts.push([
                        x + jitter * (2.0 * rng.uniform() - 1.0),
                        z + jitter * (2.0 * rng.uniform() - 1.0),
                    ]);
                }
            }
        }
        pts
    }

    /// The droplet swept laterally (module doc) with `spacings` spacings along the contact
    /// length, on a cubic lattice of spacing 1 with seeded offsets along the wall.
    pub fn lattice_3d(&self, spacings: f64, jitter: f64, seed: u64) -> Vec<[f64; 3]> {
        let mut rng = SplitMix64::new(seed);
        let (offy, offz) = (rng.uniform(), rng.uniform());
        let (x1, z0, z1) = self.extent();
        let half = 0.5 * spacings;
        let mut pts = Vec::new();
        let jmax = half.ceil() as i64 + 1;
        for j in -jmax..=jmax {
            let y = j as f64 + offy;
            let scale2 = 1.0 - (y / half).powi(2);
            if scale2 <= 0.0 {
                continue;
            }
            let sc = scale2.sqrt();
            let k0 = (z0 * spacings - offz).floor() as i64 - 1;
            let k1 = (z1 * spacings - offz).ceil() as i64 + 1;
            for k in k0..=k1 {
                let z = k as f64 + offz;
                // the section at y is the mid-plane one scaled by sc about the midpoint z = 0
                let xs = self.crossings(z / spacings / sc);
                let imax = (x1 * spacings).ceil() as i64 + 1;
                for i in 0..imax {
                    let x = i as f64 + 0.5;
                    if inside_crossings(&xs, x / spacings / sc) {
                        pts.push([
                            x + jitter * (2.0 * rng.uniform() - 1.0),
                            y + jitter * (2.0 * rng.uniform() - 1.0),
                            z + jitter * (2.0 * rng.uniform() - 1.0),
                        ]);
                    }
                }
            }
        }
        pts
    }

    /// Largest x and the lowest and highest z of the outline (contact lengths).
    fn extent(&self) -> (f64, f64, f64) {
        let mut e = (0.0f64, f64::INFINITY, f64::NEG_INFINITY);
        for p in &self.outline {
            e = (e.0.max(p[0]), e.1.min(p[1]), e.2.max(p[1]));
        }
        e
    }
}

/// Where the horizontal line at height `z` crosses an outline running from the lower to the
/// upper contact point (closed along the wall), sorted: the liquid lies between the 1st and
/// 2nd, the 3rd and 4th, ….
pub fn crossings(outline: &[[f64; 2]], z: f64) -> Vec<f64> {
    let n = outline.len();
    let mut xs = Vec::new();
    for k in 0..n {
        // the closing edge runs down the wall from the last node to the first
        let (a, b) = (outline[k], outline[(k + 1) % n]);
        if (a[1] <= z) != (b[1] <= z) {
            let t = (z - a[1]) / (b[1] - a[1]);
            xs.push(a[0] + t * (b[0] - a[0]));
        }
    }
    xs.sort_by(f64::total_cmp);
    xs
}

/// Whether `x` lies in the liquid on a line with these [`crossings`].
pub fn inside_crossings(xs: &[f64], x: f64) -> bool {
    xs.iter().filter(|&&c| c > x).count() % 2 == 1
}

/// A spherical cap of contact angle `theta_deg` (the shape without gravity) whose footprint
/// has `spacings` particle spacings across, on the wall x = 0 (lattice as in the module doc).
pub fn spherical_cap_3d(theta_deg: f64, spacings: f64, jitter: f64, seed: u64) -> Vec<[f64; 3]> {
    let t = theta_deg.to_radians();
    let r = 0.5 * spacings / t.sin();
    let cx = -r * t.cos();
    let mut rng = SplitMix64::new(seed);
    let (offy, offz) = (rng.uniform(), rng.uniform());
    let m = (r + cx.abs()).ceil() as i64 + 2;
    let mut pts = Vec::new();
    for i in 0..m {
        for j in -m..=m {
            for k in -m..=m {
                let (x, y, z) = (i as f64 + 0.5, j as f64 + offy, k as f64 + offz);
                if (x - cx).powi(2) + y * y + z * z <= r * r {
                    pts.push([
                        x + jitter * (2.0 * rng.uniform() - 1.0),
                        y + jitter * (2.0 * rng.uniform() - 1.0),
                        z + jitter * (2.0 * rng.uniform() - 1.0),
                    ]);
                }
            }
        }
    }
    pts
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn young_laplace_droplets_have_their_angles_and_a_balanced_weight() {
        for (ta, tr) in [(80.0, 45.0), (120.0, 60.0), (79.7, 68.6), (110.0, 30.0)] {
            let d = YoungLaplace::solve(ta, tr).unwrap();
            let t = d.profile.trace(2000, 1e-3, 20.0).unwrap();
            assert!((t.z_r - 0.5).abs() < 1e-9, "{ta}/{tr}: z_R {}", t.z_r);
            assert!(
                (t.theta_r.to_degrees() - tr).abs() < 1e-6,
                "{ta}/{tr}: θR {} at Bo {}",
                t.theta_r.to_degrees(),
                d.bond
            );
            // 2D force balance: Bo·A = cos θR − cos θA, A the area in contact lengths²
            let o = &d.outline;
            let area: f64 = (0..o.len())
                .map(|k| {
                    let (a, b) = (o[k], o[(k + 1) % o.len()]);
                    0.5 * (a[0] * b[1] - b[0] * a[1])
                })
                .sum();
            let balance = tr.to_radians().cos() - ta.to_radians().cos();
            assert!(
                (d.bond * area - balance).abs() < 1e-5,
                "{ta}/{tr}: Bo {} A {area} vs {balance}",
                d.bond
            );
        }
        assert!(YoungLaplace::solve(60.0, 70.0).is_err());
    }

    #[test]
    fn lattices_hold_the_droplets_area_and_volume() {
        let d = YoungLaplace::solve(90.0, 50.0).unwrap();
        let o = &d.outline;
        let area: f64 = (0..o.len())
            .map(|k| {
                let (a, b) = (o[k], o[(k + 1) % o.len()]);
                0.5 * (a[0] * b[1] - b[0] * a[1])
            })
            .sum();
        for n in [15.0, 30.0] {
            let p2 = d.lattice_2d(n, 0.1, 7);
            let rel = p2.len() as f64 / (area * n * n) - 1.0;
            assert!(rel.abs() < 0.05, "2D n={n}: {} particles, {rel}", p2.len());
            assert!(p2.iter().all(|p| p[0] > 0.0));
        }
        // the swept volume: ∫ A s(y)² dy over |y| < L/2 = A L (2/3)
        let p3 = d.lattice_3d(20.0, 0.0, 3);
        let vol = area * 20f64.powi(3) * 2.0 / 3.0;
        assert!(
            (p3.len() as f64 / vol - 1.0).abs() < 0.05,
            "{} vs {vol}",
            p3.len()
        );
        let cap = spherical_cap_3d(90.0, 20.0, 0.0, 1);
        let half_ball = 2.0 / 3.0 * std::f64::consts::PI * 10f64.powi(3);
        assert!((cap.len() as f64 / half_ball - 1.0).abs() < 0.05);
    }
}
