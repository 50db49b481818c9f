//! The droplet-on-wall scene: a rectangular block of fluid particles on a lattice of spacing
//! Δx against a wall of fixed particles (thesis §4.1–4.2), or (`scene.start = "cap"`) the
//! lattice sites of a half ball on the wall.
//!
//! Axes (SPEC conventions): axis 0 is the wall normal, the wall's liquid-side surface is the
//! plane x = 0 with liquid at x > 0; the last axis is "up" (gravity points down it); in 3D
//! axis 1 runs laterally along the wall. The block's first layer sits at x = Δx/2 and the
//! wall's layers at x = −Δx/2, −3Δx/2, …, so the fluid–wall gap equals the lattice spacing.
//! The block is centred on the origin laterally and vertically.

pub mod packing;

use crate::config::{Config, ConfigError, StartShape};
use crate::sph::kernel::KernelChoice;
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

/// The fluid particles `scene::build` makes for this configuration: `scene.n_particles` where
/// it is set, else [`particle_count`] of `scene.mass_mg`. The one count every measurement that
/// needs a run's particle number (a free drop's radius, a cap's contact radius) asks.
pub fn fluid_count(cfg: &Config) -> usize {
    if cfg.scene.n_particles > 0 {
        cfg.scene.n_particles
    } else {
        mass_count(cfg)
    }
}

/// The count of `scene.mass_mg`: [`particle_count`], scaled by `scene.count_scale` (a refined
/// lattice's f^−D) and rounded where that is not 1.
pub fn mass_count(cfg: &Config) -> usize {
    let n = particle_count(cfg.scene.dim, cfg.scene.mass_mg, cfg.scene.particle_mass_kg);
    if cfg.scene.count_scale == 1.0 {
        n
    } else {
        (n as f64 * cfg.scene.count_scale).round() as usize
    }
}

/// The refusal a job that builds drops of several masses from one configuration starts with:
/// a set `scene.n_particles` would give each of them that one count, whatever its mass (the
/// count [`fluid_count`] reads), so the drops would differ only in their label. `job` says
/// what the job runs ("a validation runs …", "a calibration runs a drop of each mass (10,
/// 30 mg)"); a job of one mass does not call this, as a set count is how a 3D drop gets
/// another mass at a particle mass.
pub fn one_count_per_mass(cfg: &Config, job: &str) -> Result<(), String> {
    if cfg.scene.n_particles > 0 {
        return Err(format!(
            "scene.n_particles = {} gives every drop that count, and {job}; leave it at 0 so \
             that each mass sets its count (scene.particle_mass_kg sets the resolution)",
            cfg.scene.n_particles
        ));
    }
    Ok(())
}

/// The masses of `masses` as a list for a message ("10, 15, 30 mg").
pub fn mass_list(masses: &[f64]) -> String {
    let ms: Vec<String> = masses.iter().map(|m| m.to_string()).collect();
    format!("{} mg", ms.join(", "))
}

/// Whether `masses` holds more than one mass: the jobs that then build drops of several masses
/// from one configuration call [`one_count_per_mass`].
pub fn several(masses: &[f64]) -> bool {
    masses.iter().any(|m| *m != masses[0])
}

/// How far the drop's particles may weigh from `scene.mass_mg` before [`mass_mismatch`] warns:
/// the thesis's own counts sit within 1.5 % of M/m, the named files that change the particle
/// mass within 4.5 %.
pub const MASS_MISMATCH_TOLERANCE: f64 = 0.05;

/// A warning when a 3D drop's particles do not weigh its mass: at the thesis's five masses the
/// count is the thesis's whatever `scene.particle_mass_kg` says, so a particle mass set without
/// `scene.n_particles` changes the drop's mass, not its resolution. None in 2D (a 2D particle
/// mass is per unit depth) and when the count is set.
pub fn mass_mismatch(cfg: &Config) -> Option<String> {
    if cfg.scene.dim != 3 || cfg.scene.n_particles > 0 {
        return None;
    }
    let m = cfg.scene.particle_mass_kg;
    let n = mass_count(cfg);
    let total_mg = n as f64 * m * 1e6;
    ((total_mg / cfg.scene.mass_mg - 1.0).abs() > MASS_MISMATCH_TOLERANCE).then(|| {
        format!(
            "the drop's {n} particles of scene.particle_mass_kg = {m:.4e} weigh {total_mg:.3} mg, not scene.mass_mg = {} mg (the thesis's count is kept at its masses); set scene.n_particles = {} for the mass at this particle mass",
            cfg.scene.mass_mg,
            (cfg.scene.mass_mg * 1e-6 / m).round()
        )
    })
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

/// A start's lattice sites (before jitter), its extent in sites per axis, the lattice's origin
/// (a site's coordinate is origin + k·Δx) and its first and last site coordinates per axis.
type Start<const D: usize> = (Vec<Vector<D>>, [usize; D], Vector<D>, Vector<D>, Vector<D>);

/// The thesis's block: sides from [`block_sides`], its first layer at x = Δx/2, centred on the
/// origin laterally and vertically, filled normal axis fastest and up axis slowest (so a
/// partial top layer is the last).
fn block<const D: usize>(n: usize, dx: f64) -> Start<D> {
    let sides = block_sides::<D>(n);
    // lattice coordinate of side index k along axis d: centred on 0, except the normal axis
    let coord = |d: usize, k: usize| -> f64 {
        if d == 0 {
            (k as f64 + 0.5) * dx
        } else {
            (k as f64 - 0.5 * (sides[d] as f64 - 1.0)) * dx
        }
    };
    let mut fluid = Vec::with_capacity(n);
    let mut idx = [0usize; D];
    'fill: loop {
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
    let origin = std::array::from_fn(|d| coord(d, 0));
    let last = std::array::from_fn(|d| coord(d, sides[d] - 1));
    (fluid, sides, origin, origin, last)
}

/// The radius, in Δx, of a spherical cap (circular segment in 2D) of contact angle `theta`
/// (rad) whose volume (area) is `n` lattice cells: V = πR³(2 − 3cos θ + cos³ θ)/3 in 3D,
/// A = R²(θ − sin θ cos θ) in 2D.
pub fn cap_radius(dim: usize, n: usize, theta: f64) -> f64 {
    let (s, c) = theta.sin_cos();
    if dim == 3 {
        (3.0 * n as f64 / (std::f64::consts::PI * (2.0 - 3.0 * c + c * c * c))).cbrt()
    } else {
        (n as f64 / (theta - s * c)).sqrt()
    }
}

/// A spherical cap (circular segment in 2D) of contact angle `theta` on the wall: the `n`
/// lattice sites (x = (k + ½)Δx, the other axes at whole multiples of Δx) nearest the sphere's
/// centre at x = −R cos θ on the wall's axis, ties in lattice order. At θ = 90° it is a half
/// ball about the wall point at the origin. It has no corners, where a block's summation
/// density is lowest, and its angle can be set on either side of the one a run should reach.
fn cap<const D: usize>(n: usize, dx: f64, theta: f64) -> Start<D> {
    let r = cap_radius(D, n, theta);
    // the centre's offset from the wall plane, in sites; exactly 0 at 90°
    let xc = if (theta - std::f64::consts::FRAC_PI_2).abs() < 1e-12 {
        0.0
    } else {
        -r * theta.cos()
    };
    let m = (r + xc.abs()).ceil() as i64 + 2;
    let mut sites: Vec<(f64, [i64; D])> = Vec::new();
    let mut k = [0i64; D];
    let ranges: [(i64, i64); D] = std::array::from_fn(|d| if d == 0 { (0, m) } else { (-m, m) });
    for d in 0..D {
        k[d] = ranges[d].0;
    }
    loop {
        // squared distance from the centre in units of Δx²: x = k + ½ − xc, the rest k
        let q: f64 = (0..D)
            .map(|d| {
                let c = if d == 0 {
                    k[d] as f64 + 0.5 - xc
                } else {
                    k[d] as f64
                };
                c * c
            })
            .sum();
        sites.push((q, k));
        let mut d = 0;
        loop {
            if d == D {
                break;
            }
            k[d] += 1;
            if k[d] <= ranges[d].1 {
                break;
            }
            k[d] = ranges[d].0;
            d += 1;
        }
        if d == D {
            break;
        }
    }
    // nearest first; equal distances in the lattice order (up axis slowest, as a block fills)
    sites.sort_by(|a, b| {
        a.0.total_cmp(&b.0).then_with(|| {
            let ka: [i64; D] = std::array::from_fn(|d| a.1[D - 1 - d]);
            let kb: [i64; D] = std::array::from_fn(|d| b.1[D - 1 - d]);
            ka.cmp(&kb)
        })
    });
    sites.truncate(n);
    let pos = |k: &[i64; D]| -> Vector<D> {
        std::array::from_fn(|d| {
            if d == 0 {
                (k[d] as f64 + 0.5) * dx
            } else {
                k[d] as f64 * dx
            }
        })
    };
    let fluid: Vec<Vector<D>> = sites.iter().map(|(_, k)| pos(k)).collect();
    let lo: [i64; D] = std::array::from_fn(|d| sites.iter().map(|s| s.1[d]).min().unwrap_or(0));
    let hi: [i64; D] = std::array::from_fn(|d| sites.iter().map(|s| s.1[d]).max().unwrap_or(0));
    let sides = std::array::from_fn(|d| (hi[d] - lo[d] + 1) as usize);
    let origin = std::array::from_fn(|d| if d == 0 { 0.5 * dx } else { 0.0 });
    (fluid, sides, origin, pos(&lo), pos(&hi))
}

/// The region a packed start keeps to: the block's volume of n·Δx^D (its sites ± Δx/2, except
/// on the wall side, where the first sites' plane x = Δx/2 keeps the fluid–wall gap of the
/// lattice and the far side gets the half spacing instead), or the spherical cap of n·Δx^D and
/// contact angle `theta` (rad) on the plane x = Δx/2.
fn start_region<const D: usize>(
    shape: StartShape,
    theta: f64,
    n: usize,
    dx: f64,
    first: Vector<D>,
    last: Vector<D>,
) -> packing::Region<D> {
    match shape {
        StartShape::Block => packing::Region::Box {
            lo: std::array::from_fn(|d| {
                if d == 0 {
                    first[d]
                } else {
                    first[d] - 0.5 * dx
                }
            }),
            hi: std::array::from_fn(|d| {
                if d == 0 {
                    last[d] + dx
                } else {
                    last[d] + 0.5 * dx
                }
            }),
        },
        StartShape::Cap => {
            let r = cap_radius(D, n, theta) * dx;
            let mut centre = [0.0; D];
            centre[0] = 0.5 * dx - r * theta.cos();
            packing::Region::HalfBall {
                centre,
                radius: r,
                x_min: 0.5 * dx,
            }
        }
    }
}

/// The wall's particles: rows on the fluid's lattice from `wall.below_m` under the start to
/// `wall.above_m` over it, `wall.layers` deep; none without a wall.
fn wall_points<const D: usize>(
    cfg: &Config,
    origin: Vector<D>,
    (first, last): (Vector<D>, Vector<D>),
    dx: f64,
) -> Vec<Vector<D>> {
    let w = &cfg.wall;
    if !w.enabled {
        return Vec::new();
    }
    let up = D - 1;
    let k_of = |z: f64, d: usize| ((z - origin[d]) / dx).round() as i64;
    let z_lo = k_of(first[up] - w.below_m, up);
    let z_hi = k_of(last[up] + w.above_m, up);
    let (y_lo, y_hi) = if D == 3 {
        (
            k_of(first[1] - w.lateral_margin_m, 1),
            k_of(last[1] + w.lateral_margin_m, 1),
        )
    } else {
        (0, 0)
    };
    let at = |d: usize, k: i64| origin[d] + k as f64 * dx;
    // a stream of its own, so the fluid's jitter is the same with and without it
    let mut rng = crate::rng::SplitMix64::new(cfg.scene.seed ^ 0x7761_6c6c);
    let jitter = w.jitter * dx;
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
                if jitter > 0.0 {
                    for x in &mut p[1..] {
                        *x += jitter * (2.0 * rng.uniform() - 1.0);
                    }
                }
                wall.push(p);
            }
        }
    }
    wall
}

/// The run's limits for the start `fluid`: with a wall, the domain spans the wall's rows and
/// its depth, and `run.domain_margin_m` beyond them and beyond the fluid off the wall; without
/// one, that margin plus h around the fluid.
fn limits<const D: usize>(
    cfg: &Config,
    fluid: &[Vector<D>],
    wall: &[Vector<D>],
    dx: f64,
) -> Limits<D> {
    let margin = cfg.run.domain_margin_m;
    let (lo, hi) = crate::sph::vector::bounds(fluid);
    if wall.is_empty() {
        let h = cfg.sph.h;
        return Limits {
            max_compression: cfg.run.max_compression,
            domain_lo: std::array::from_fn(|d| lo[d] - margin - h),
            domain_hi: std::array::from_fn(|d| hi[d] + margin + h),
            wall_cross_x: None,
            wall_end: None,
        };
    }
    let up = D - 1;
    let (wlo, whi) = crate::sph::vector::bounds(wall);
    let mut dlo = [0.0; D];
    let mut dhi = [0.0; D];
    dlo[0] = -(cfg.wall.layers as f64) * dx;
    dhi[0] = hi[0] + margin;
    for d in 1..D {
        dlo[d] = wlo[d] - margin;
        dhi[d] = whi[d] + margin;
    }
    Limits {
        max_compression: cfg.run.max_compression,
        domain_lo: dlo,
        domain_hi: dhi,
        wall_cross_x: Some(-0.5 * dx),
        wall_end: Some(wlo[up]),
    }
}

/// Build the scene of a validated configuration.
pub fn build<const D: usize>(cfg: &Config) -> Result<Scene<D>, ConfigError> {
    assert_eq!(cfg.scene.dim, D, "scene built for the wrong dimension");
    let dx = cfg.dx();
    let h = cfg.sph.h;
    let n = fluid_count(cfg);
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
    let (mut fluid, sides, origin, first, last) = match cfg.scene.start {
        StartShape::Block => block::<D>(n, dx),
        StartShape::Cap => cap::<D>(n, dx, cfg.scene.cap_angle_deg.to_radians()),
    };
    let mut rng = crate::rng::SplitMix64::new(cfg.scene.seed);
    let jitter = cfg.scene.jitter * dx;
    if jitter > 0.0 {
        for p in &mut fluid {
            for x in p.iter_mut() {
                *x += jitter * (2.0 * rng.uniform() - 1.0);
            }
        }
    }
    let wall = wall_points::<D>(cfg, origin, (first, last), dx);
    if cfg.scene.pack_iterations > 0 {
        let target = packing::Target {
            n0: cfg.fluid.rho0 / cfg.scene.particle_mass_kg,
            fixed: &wall,
            fixed_weight: cfg.wall.mass_ratio,
        };
        packing::pack(
            &mut fluid,
            &start_region::<D>(
                cfg.scene.start,
                cfg.scene.cap_angle_deg.to_radians(),
                n,
                dx,
                first,
                last,
            ),
            &KernelChoice::new(cfg.sph.kernel, h),
            dx,
            cfg.scene.pack_iterations,
            &target,
        );
    }
    let limits = limits::<D>(cfg, &fluid, &wall, dx);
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
    fn a_set_count_is_refused_for_several_masses_by_name() {
        let mut cfg = Config::defaults(3).unwrap();
        assert_eq!(one_count_per_mass(&cfg, "a job runs 10, 30 mg"), Ok(()));
        cfg.scene.n_particles = 777;
        let e = one_count_per_mass(&cfg, "a job runs 10, 30 mg").unwrap_err();
        assert!(e.starts_with("scene.n_particles = 777 gives every drop that count, and a job runs 10, 30 mg; leave it at 0"), "{e}");
        assert!(!several(&[]) && !several(&[10.0]) && !several(&[10.0, 10.0]));
        assert!(several(&[10.0, 10.0, 12.5]));
        assert_eq!(mass_list(&[10.0, 12.5, 30.0]), "10, 12.5, 30 mg");
    }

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

    /// A cap start of angle θ has the spherical cap's height R(1 − cos θ) and footprint
    /// radius R sin θ (R from [`cap_radius`]) to within a spacing, in 2D and 3D, on both sides
    /// of 90°.
    #[test]
    fn a_cap_start_has_its_contact_angle() {
        for (dim, theta) in [(3, 60.0f64), (3, 130.0), (2, 45.0), (2, 120.0)] {
            let mut cfg = Config::defaults(dim).unwrap();
            cfg.scene.jitter = 0.0;
            cfg.scene.start = StartShape::Cap;
            cfg.scene.cap_angle_deg = theta;
            let (pts, dx): (Vec<Vec<f64>>, f64) = if dim == 3 {
                let sc = build::<3>(&cfg).unwrap();
                (sc.fluid.iter().map(|p| p.to_vec()).collect(), sc.dx)
            } else {
                let sc = build::<2>(&cfg).unwrap();
                (sc.fluid.iter().map(|p| p.to_vec()).collect(), sc.dx)
            };
            let r = cap_radius(dim, pts.len(), theta.to_radians()) * dx;
            let height = pts.iter().map(|p| p[0]).fold(0.0, f64::max) + 0.5 * dx;
            let foot = pts
                .iter()
                .filter(|p| p[0] < dx)
                .map(|p| p[1..].iter().map(|x| x * x).sum::<f64>().sqrt())
                .fold(0.0, f64::max);
            let (h_want, a_want) = (
                r * (1.0 - theta.to_radians().cos()),
                r * theta.to_radians().sin(),
            );
            assert!(
                (height - h_want).abs() < dx,
                "{dim}D {theta}°: height {height} vs {h_want}"
            );
            assert!(
                (foot - a_want).abs() < dx,
                "{dim}D {theta}°: footprint {foot} vs {a_want}"
            );
        }
    }

    /// A packed start keeps the count, stays in its region and off the wall, moves every
    /// particle off the lattice sites, evens the summation density (wall included) and is
    /// A particle mass set without a count warns when the thesis's count then misweighs the
    /// drop (Δx/1.5's particle mass: 10 mg read as 2.99 mg), not at the thesis's own, not with
    /// the count set and not in 2D.
    #[test]
    fn a_particle_mass_that_misweighs_the_drop_warns() {
        let mut cfg = Config::defaults(3).unwrap();
        assert_eq!(mass_mismatch(&cfg), None);
        cfg.scene.particle_mass_kg /= 1.5f64.powi(3);
        let w = mass_mismatch(&cfg).expect("a warning");
        assert!(
            w.contains("1320 particles") && w.contains("2.992 mg"),
            "{w}"
        );
        assert!(w.contains("scene.n_particles = 4412"), "{w}");
        cfg.scene.n_particles = 4455;
        assert_eq!(mass_mismatch(&cfg), None);
        let mut c2 = Config::defaults(2).unwrap();
        c2.scene.particle_mass_kg /= 2.25;
        assert_eq!(mass_mismatch(&c2), None);
        let mut off = Config::defaults(3).unwrap();
        off.scene.mass_mg = 12.0;
        off.scene.particle_mass_kg *= 1.04;
        assert_eq!(mass_mismatch(&off), None, "round(M/m) weighs the drop");
    }

    /// The count measurements ask is the one the scene is built with, with and without a set
    /// `scene.n_particles`, in both dimensions and both starts.
    #[test]
    fn the_fluid_count_is_the_built_count() {
        for dim in [2, 3] {
            for (mass, set) in [(10.0, 0), (12.5, 0), (10.0, 777)] {
                for start in [StartShape::Block, StartShape::Cap] {
                    let mut cfg = Config::defaults(dim).unwrap();
                    (cfg.scene.mass_mg, cfg.scene.n_particles, cfg.scene.start) =
                        (mass, set, start);
                    let n = if dim == 2 {
                        build::<2>(&cfg).unwrap().fluid.len()
                    } else {
                        build::<3>(&cfg).unwrap().fluid.len()
                    };
                    assert_eq!(fluid_count(&cfg), n, "{dim}D {mass} mg, n_particles {set}");
                    if set > 0 {
                        assert_eq!(n, set);
                    }
                }
            }
        }
    }

    /// the same for the same seed.
    #[test]
    fn a_packed_start_stays_in_its_cap_and_evens_the_density() {
        let mut cfg = Config::defaults(3).unwrap();
        cfg.scene.start = StartShape::Cap;
        cfg.scene.jitter = 0.45;
        cfg.scene.pack_iterations = 200;
        let sc = build::<3>(&cfg).unwrap();
        let n = sc.fluid.len();
        assert_eq!(n, particle_count(3, 10.0, cfg.scene.particle_mass_kg));
        let dx = sc.dx;
        let r = cap_radius(3, n, std::f64::consts::FRAC_PI_2) * dx;
        for p in &sc.fluid {
            assert!(p[0] >= 0.5 * dx - 1e-15, "{p:?}");
            let q = [p[0] - 0.5 * dx, p[1], p[2]];
            assert!(q.iter().map(|x| x * x).sum::<f64>().sqrt() <= r * (1.0 + 1e-12));
        }
        let k = KernelChoice::<3>::new(cfg.sph.kernel, cfg.sph.h);
        let rho = |fluid: &[Vector<3>]| -> Vec<f64> {
            let gf = crate::sph::neighbours::CellGrid::build(fluid, k.h());
            let gw = crate::sph::neighbours::CellGrid::build(&sc.wall, k.h());
            fluid
                .iter()
                .map(|p| {
                    let (mut a, mut b) = (0.0, 0.0);
                    gf.for_each_within(p, k.h(), |_, r| a += k.w(r));
                    gw.for_each_within(p, k.h(), |_, r| b += k.w(r));
                    cfg.scene.particle_mass_kg * (a + cfg.wall.mass_ratio * b) / cfg.fluid.rho0
                })
                .collect()
        };
        // interior: more than a support from the cap's surface and the wall's plane
        let inner = |p: &Vector<3>| {
            let q = [p[0] - 0.5 * dx, p[1], p[2]];
            q.iter().map(|x| x * x).sum::<f64>().sqrt() < r - k.h() && p[0] > k.h()
        };
        let worst = |fluid: &[Vector<3>]| {
            rho(fluid)
                .iter()
                .zip(fluid)
                .filter(|(_, p)| inner(p))
                .map(|(e, _)| (e - 1.0).abs())
                .fold(0.0, f64::max)
        };
        cfg.scene.pack_iterations = 0;
        let raw = build::<3>(&cfg).unwrap();
        let (before, after) = (worst(&raw.fluid), worst(&sc.fluid));
        // measured: 0.84 -> 0.0038
        assert!(before > 0.5, "{before}");
        assert!(after < 0.006, "{before} -> {after}");
        cfg.scene.pack_iterations = 200;
        assert_eq!(build::<3>(&cfg).unwrap().fluid, sc.fluid);
    }

    /// The cap start: the mass's particle count on distinct lattice sites in the liquid half,
    /// a half ball (every site within its radius plus one spacing, and the sites of a shell
    /// either all in or the last ones taken), and the wall still covering it.
    fn cap_is_a_half_ball<const D: usize>(mass_mg: f64) {
        let mut cfg = Config::defaults(D).unwrap();
        cfg.scene.jitter = 0.0;
        cfg.scene.mass_mg = mass_mg;
        cfg.scene.start = StartShape::Cap;
        let sc = build::<D>(&cfg).unwrap();
        let n = particle_count(D, mass_mg, cfg.scene.particle_mass_kg);
        assert_eq!(sc.fluid.len(), n);
        let dx = sc.dx;
        let mut keys: Vec<[i64; D]> = sc
            .fluid
            .iter()
            .map(|p| {
                std::array::from_fn(|d| (p[d] / dx - if d == 0 { 0.5 } else { 0.0 }).round() as i64)
            })
            .collect();
        keys.sort();
        keys.dedup();
        assert_eq!(keys.len(), n, "distinct sites");
        let r2 = |p: &Vector<D>| p.iter().map(|x| x * x).sum::<f64>();
        let r = if D == 3 {
            (3.0 * n as f64 / (2.0 * std::f64::consts::PI)).cbrt() * dx
        } else {
            (2.0 * n as f64 / std::f64::consts::PI).sqrt() * dx
        };
        let far = sc.fluid.iter().map(r2).fold(0.0, f64::max).sqrt();
        assert!(far <= r + dx, "{far} vs radius {r}");
        assert!(sc.fluid.iter().all(|p| p[0] >= 0.5 * dx - 1e-15));
        // the block of the same mass reaches further: its corners
        cfg.scene.start = StartShape::Block;
        let b = build::<D>(&cfg).unwrap();
        assert!(b.fluid.iter().map(r2).fold(0.0, f64::max).sqrt() > far);
        // the wall spans the cap's height with the configured margins
        let up = D - 1;
        let (lo, hi) = crate::sph::vector::bounds(&sc.fluid);
        let (wlo, whi) = crate::sph::vector::bounds(&sc.wall);
        assert!((lo[up] - cfg.wall.below_m - wlo[up]).abs() < dx);
        assert!((hi[up] + cfg.wall.above_m - whi[up]).abs() < dx);
    }

    /// A jittered wall keeps its count and its layers' depths, moves its particles along the
    /// face by at most jitter·Δx and by half that on average (uniform offsets: every particle
    /// moved, an amorphous face), and leaves the fluid where it was.
    fn jittered_wall<const D: usize>() {
        let mut cfg = Config::defaults(D).unwrap();
        let lattice = build::<D>(&cfg).unwrap();
        cfg.wall.jitter = 0.3;
        let j = build::<D>(&cfg).unwrap();
        assert_eq!(j.fluid, lattice.fluid);
        assert_eq!(j.wall.len(), lattice.wall.len());
        let dx = lattice.dx;
        let mut moved = 0.0;
        for (a, b) in j.wall.iter().zip(&lattice.wall) {
            assert_eq!(a[0], b[0], "a layer keeps its depth");
            for d in 1..D {
                assert!((a[d] - b[d]).abs() <= 0.3 * dx * (1.0 + 1e-12));
                moved += (a[d] - b[d]).abs();
            }
        }
        let mean = moved / (j.wall.len() * (D - 1)) as f64;
        // uniform in ±0.3Δx: mean |offset| 0.15Δx
        assert!((mean / (0.15 * dx) - 1.0).abs() < 0.05, "{mean}");
    }

    #[test]
    fn a_jittered_wall_is_an_amorphous_face_at_the_lattice_depths() {
        jittered_wall::<3>();
        jittered_wall::<2>();
    }

    #[test]
    fn the_cap_start_is_a_half_ball_on_the_wall() {
        cap_is_a_half_ball::<3>(10.0);
        cap_is_a_half_ball::<3>(30.0);
        cap_is_a_half_ball::<2>(10.0);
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
