//! The droplet-on-wall scene: a rectangular block of fluid particles on a lattice of spacing
//! Δx against a wall of fixed particles (thesis §4.1–4.2).
//!
//! Axes (SPEC conventions): axis 0 is the wall normal, the wall's liquid-side surface is the
//! plane x = 0 with liquid at x > 0; the last axis is "up" (gravity points down it); in 3D
//! axis 1 runs laterally along the wall. The block's first layer sits at x = Δx/2 and the
//! wall's layers at x = −Δx/2, −3Δx/2, …, so the fluid–wall gap equals the lattice spacing.
//! The block is centred on the origin laterally and vertically.

use crate::config::{Config, ConfigError};
use crate::sph::sim::Limits;
use crate::sph::vector::Vector;

/// The thesis's particle counts for 10, 15, 20, 25 and 30 mg (§4.1, §4.2).
pub const THESIS_COUNTS: [(f64, usize, usize); 5] = [
    (10.0, 440, 1320),
    (15.0, 576, 2016),
    (20.0, 729, 2730),
    (25.0, 840, 3360),
    (30.0, 930, 4032),
];

/// 2D counts follow the cross-section, n ≈ K₂·M^(2/3): K₂ = 97.0 is the least-squares fit to the
/// thesis's five 2D counts (it reproduces them within 2.5 %).
pub const K2_CROSS_SECTION: f64 = 97.0;

/// Fluid particles for a droplet of `mass_mg`: the thesis's count at its five masses, otherwise
/// round(M/m) in 3D and round(K₂·M^(2/3)) in 2D (a 2D run models a cross-section only).
pub fn particle_count(dim: usize, mass_mg: f64, particle_mass_kg: f64) -> usize {
    for (m, n2, n3) in THESIS_COUNTS {
        if (mass_mg - m).abs() < 1e-9 {
            return if dim == 2 { n2 } else { n3 };
        }
    }
    if dim == 2 {
        (K2_CROSS_SECTION * mass_mg.powf(2.0 / 3.0)).round() as usize
    } else {
        (mass_mg * 1e-6 / particle_mass_kg).round() as usize
    }
}

/// Block sides (normal, [lateral,] up) for `n` particles: an exact factorisation with sides
/// within a ratio 1.5 when one exists (all the thesis counts have one), sorted so the normal
/// side is the shortest and the vertical the longest; otherwise a near-cube whose top layer is
/// only partly filled.
pub fn block_sides<const D: usize>(n: usize) -> [usize; D] {
    let mut best: Option<([usize; D], f64)> = None;
    let root = (n as f64).powf(1.0 / D as f64);
    let lo = ((root / 1.5).floor() as usize).max(1);
    let hi = (root * 1.5).ceil() as usize;
    let mut consider = |s: [usize; D]| {
        let mn = *s.iter().min().unwrap() as f64;
        let mx = *s.iter().max().unwrap() as f64;
        let ratio = mx / mn;
        if ratio <= 1.5 && best.is_none_or(|(_, r)| ratio < r) {
            best = Some((s, ratio));
        }
    };
    for a in lo..=hi {
        if D == 2 {
            if n.is_multiple_of(a) {
                let mut s = [0; D];
                s[0] = a;
                s[D - 1] = n / a;
                consider(s);
            }
        } else {
            for b in a..=hi {
                if n.is_multiple_of(a * b) && n / (a * b) >= b {
                    let mut s = [0; D];
                    s[0] = a;
                    s[1] = b;
                    s[2] = n / (a * b);
                    consider(s);
                }
            }
        }
    }
    if let Some((mut s, _)) = best {
        s.sort();
        return s;
    }
    let side = (root.round() as usize).max(1);
    let mut s = [side; D];
    s[D - 1] = n.div_ceil(side.pow(D as u32 - 1));
    s
}

/// Particles and limits of one scene.
#[derive(Clone, Debug)]
pub struct Scene<const D: usize> {
    pub fluid: Vec<Vector<D>>,
    pub wall: Vec<Vector<D>>,
    /// block sides in particles
    pub sides: [usize; D],
    pub dx: f64,
    pub limits: Limits<D>,
}

/// SplitMix64: a tiny, fixed, seedable generator, so a seed means the same jitter in every
/// version of every dependency.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Build the scene of a validated configuration.
pub fn build<const D: usize>(cfg: &Config) -> Result<Scene<D>, ConfigError> {
    assert_eq!(cfg.scene.dim, D, "scene built for the wrong dimension");
    let dx = cfg.dx();
    let h = cfg.sph.h;
    let n = if cfg.scene.n_particles > 0 {
        cfg.scene.n_particles
    } else {
        particle_count(D, cfg.scene.mass_mg, cfg.scene.particle_mass_kg)
    };
    if n < 2 {
        return Err(ConfigError::Invalid(format!(
            "scene: {} mg gives {n} particle(s); at least 2 are needed",
            cfg.scene.mass_mg
        )));
    }
    if n > 5_000_000 {
        return Err(ConfigError::Invalid(format!(
            "scene: {n} particles is more than this tool handles (5e6)"
        )));
    }
    let sides = block_sides::<D>(n);
    // lattice coordinate of side index k along axis d: centred on 0, except the normal axis
    let coord = |d: usize, k: usize| -> f64 {
        if d == 0 {
            (k as f64 + 0.5) * dx
        } else {
            (k as f64 - 0.5 * (sides[d] as f64 - 1.0)) * dx
        }
    };
    let mut rng = SplitMix64(cfg.scene.seed);
    let jitter = cfg.scene.jitter * dx;
    let mut fluid = Vec::with_capacity(n);
    let mut idx = [0usize; D];
    'fill: loop {
        // fill order: normal axis fastest, up axis slowest, so a partial top layer is the last
        let p: Vector<D> = std::array::from_fn(|d| coord(d, idx[d]));
        fluid.push(p);
        if fluid.len() == n {
            break 'fill;
        }
        for d in 0..D {
            idx[d] += 1;
            if idx[d] < sides[d] {
                break;
            }
            idx[d] = 0;
        }
    }
    if jitter > 0.0 {
        for p in &mut fluid {
            for x in p.iter_mut() {
                *x += jitter * (2.0 * rng.next_f64() - 1.0);
            }
        }
    }
    let (lo, hi) = crate::sph::vector::bounds(&fluid);
    let margin = cfg.run.domain_margin_m;
    let w = &cfg.wall;
    let (wall, limits) = if w.enabled {
        // wall rows on the fluid's lattice, from below_m under the block to above_m over it
        let up = D - 1;
        let k_of = |z: f64, d: usize| ((z - coord(d, 0)) / dx).round() as i64;
        let z_lo = k_of(coord(up, 0) - w.below_m, up);
        let z_hi = k_of(coord(up, sides[up] - 1) + w.above_m, up);
        let (y_lo, y_hi) = if D == 3 {
            (
                k_of(coord(1, 0) - w.lateral_margin_m, 1),
                k_of(coord(1, sides[1] - 1) + w.lateral_margin_m, 1),
            )
        } else {
            (0, 0)
        };
        let at = |d: usize, k: i64| coord(d, 0) + k as f64 * dx;
        let mut wall = Vec::new();
        for kz in z_lo..=z_hi {
            for ky in y_lo..=y_hi {
                for layer in 0..w.layers {
                    let mut p = [0.0; D];
                    p[0] = -(layer as f64 + 0.5) * dx;
                    if D == 3 {
                        p[1] = at(1, ky);
                    }
                    p[up] = at(up, kz);
                    wall.push(p);
                }
            }
        }
        let mut dlo = [0.0; D];
        let mut dhi = [0.0; D];
        dlo[0] = -(w.layers as f64) * dx;
        dhi[0] = hi[0] + margin;
        if D == 3 {
            dlo[1] = at(1, y_lo) - margin;
            dhi[1] = at(1, y_hi) + margin;
        }
        dlo[up] = at(up, z_lo) - margin;
        dhi[up] = at(up, z_hi) + margin;
        let limits = Limits {
            max_compression: cfg.run.max_compression,
            domain_lo: dlo,
            domain_hi: dhi,
            wall_cross_x: Some(-0.5 * dx),
            wall_end: Some(at(up, z_lo)),
        };
        (wall, limits)
    } else {
        let limits = Limits {
            max_compression: cfg.run.max_compression,
            domain_lo: std::array::from_fn(|d| lo[d] - margin - h),
            domain_hi: std::array::from_fn(|d| hi[d] + margin + h),
            wall_cross_x: None,
            wall_end: None,
        };
        (Vec::new(), limits)
    };
    Ok(Scene {
        fluid,
        wall,
        sides,
        dx,
        limits,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thesis_counts_and_exact_blocks() {
        for (m, n2, n3) in THESIS_COUNTS {
            assert_eq!(particle_count(2, m, 9.75693e-6), n2);
            assert_eq!(particle_count(3, m, 7.65031e-9), n3);
            let s2 = block_sides::<2>(n2);
            assert_eq!(s2.iter().product::<usize>(), n2, "{s2:?}");
            let s3 = block_sides::<3>(n3);
            assert_eq!(s3.iter().product::<usize>(), n3, "{s3:?}");
        }
        assert_eq!(block_sides::<3>(1320), [10, 11, 12]);
        assert_eq!(block_sides::<2>(576), [24, 24]);
        // a prime count falls back to a near-cube with a partial top
        let s = block_sides::<3>(1307);
        assert!(s.iter().product::<usize>() >= 1307);
        assert_eq!(particle_count(3, 12.5, 7.65031e-9), 1634);
        assert_eq!(
            particle_count(2, 12.5, 9.75693e-6),
            (97.0f64 * 12.5f64.powf(2.0 / 3.0)).round() as usize
        );
    }

    #[test]
    fn scene_geometry() {
        let mut cfg = Config::defaults(3).unwrap();
        cfg.scene.jitter = 0.0;
        let s = build::<3>(&cfg).unwrap();
        assert_eq!(s.fluid.len(), 1320);
        let dx = cfg.dx();
        let xmin = s.fluid.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min);
        assert!((xmin - 0.5 * dx).abs() < 1e-15);
        let wmax = s
            .wall
            .iter()
            .map(|p| p[0])
            .fold(f64::NEG_INFINITY, f64::max);
        assert!((wmax + 0.5 * dx).abs() < 1e-15);
        // the wall is on the fluid's lattice in the tangential directions
        let p = s.fluid[0];
        assert!(
            s.wall
                .iter()
                .any(|w| (w[1] - p[1]).abs() < 1e-12 && (w[2] - p[2]).abs() < 1e-12)
        );
        let wall_lo = s.wall.iter().map(|p| p[2]).fold(f64::INFINITY, f64::min);
        let fluid_lo = s.fluid.iter().map(|p| p[2]).fold(f64::INFINITY, f64::min);
        assert!((fluid_lo - wall_lo - cfg.wall.below_m).abs() < dx);
        // same seed, same jitter
        cfg.scene.jitter = 0.1;
        let a = build::<3>(&cfg).unwrap();
        let b = build::<3>(&cfg).unwrap();
        assert_eq!(a.fluid, b.fluid);
        assert!(
            a.fluid
                .iter()
                .zip(&s.fluid)
                .all(|(p, q)| (0..3).all(|d| (p[d] - q[d]).abs() <= 0.1 * dx))
        );
    }
}
