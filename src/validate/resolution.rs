//! One parameter set at another lattice spacing: Δx scaled by a factor f with the support in
//! spacings (h/Δx), the drop's mass and its mean-field surface tension kept, so that a reading
//! taken at Δx and at Δx/1.5 or Δx/2 tells the resolution's part of it from the physics'.
//!
//! The particle mass follows the lattice's kernel sum ([`lattice_kernel_sum`]): every spacing
//! starts at the base's summation density, so the particle count of a mass scales as f^−D. The
//! strengths s scale by the ratio of the Kirkwood–Buff factors ([`kirkwood_buff_sigma`]), which
//! keeps the mean-field σ. With `keep_compression` the speed of sound scales as f^−½
//! ([`cohesion_keeping_sound_speed`]), which keeps the cohesive compression σ/h over the Tait
//! stiffness c²ρ₀/γ.

use super::*;

/// The speed of sound at `spacing_factor` × Δx that keeps the droplet's cohesive compression.
/// At a fixed mean-field σ the pair force's bulk (cohesive) pressure grows as σ/h, i.e. as
/// 1/Δx, while the Tait stiffness B = c²ρ₀/γ is fixed by c: at the base's c a 3D droplet at
/// Δx/2 collapses past 20 % compression at step 43 (`data/hand-3d.toml`, 10 mg). Holding
/// P_coh/B fixed gives c ∝ Δx^−½ (and Δt ∝ Δx^{3/2} through the sound CFL).
pub fn cohesion_keeping_sound_speed(c: f64, spacing_factor: f64) -> f64 {
    c / spacing_factor.sqrt()
}

/// Σⱼ W(|rⱼ|) of the kernel `kind` over a square (cubic) lattice of spacing `dx` around one
/// of its points: the summation density per unit particle mass of the interior.
pub fn lattice_kernel_sum(
    dim: usize,
    kind: crate::sph::kernel::KernelKind,
    h: f64,
    dx: f64,
) -> f64 {
    use crate::sph::kernel::KernelChoice;
    let k = (h / dx).ceil() as i64;
    let mut sum = 0.0;
    if dim == 3 {
        let w = KernelChoice::<3>::new(kind, h);
        for i in -k..=k {
            for j in -k..=k {
                for l in -k..=k {
                    sum += w.w(dx * ((i * i + j * j + l * l) as f64).sqrt());
                }
            }
        }
    } else {
        let w = KernelChoice::<2>::new(kind, h);
        for i in -k..=k {
            for j in -k..=k {
                sum += w.w(dx * ((i * i + j * j) as f64).sqrt());
            }
        }
    }
    sum
}

/// `base` at the spacing `spacing_factor` × Δx and the support `h_over_dx` spacings: the
/// lattice, the support, the particle mass (same start density), the strengths (same mean-field
/// σ), enough wall layers to cover the support and, with `keep_compression`, the speed of
/// sound. The time step, the particle count and the seed are the caller's.
pub fn at_spacing(
    base: &Config,
    spacing_factor: f64,
    h_over_dx: f64,
    keep_compression: bool,
) -> Config {
    let mut c = base.clone();
    let dx0 = base.dx();
    let dx = dx0 * spacing_factor;
    let h = h_over_dx * dx;
    c.scene.dx_m = dx;
    c.sph.h = h;
    c.scene.particle_mass_kg = base.scene.particle_mass_kg
        * lattice_kernel_sum(base.scene.dim, base.sph.kernel, base.sph.h, dx0)
        / lattice_kernel_sum(base.scene.dim, base.sph.kernel, h, dx);
    let k0 = kirkwood_buff_sigma(base.scene.dim, ff_profile(base), 1.0, base.sph.h, dx0);
    let k1 = kirkwood_buff_sigma(base.scene.dim, ff_profile(base), 1.0, h, dx);
    let scale = k0 / k1;
    c.surface.s_ff *= scale;
    c.surface.s_fw *= scale;
    c.surface.s_fn *= scale;
    c.wall.layers = ((h / dx).ceil() as usize + 1).max(base.wall.layers);
    if keep_compression {
        c.fluid.c = cohesion_keeping_sound_speed(base.fluid.c, spacing_factor);
    }
    c
}

/// `base` refined to `spacing_factor` × Δx for `validate --spacings`: [`at_spacing`] at the
/// base's h/Δx with the cohesive compression kept, the time step at the base's fraction of the
/// sound CFL limit (Δt ∝ h/c) and every drop's particle count scaled by f^−D: a set
/// `scene.n_particles`, else through `scene.count_scale` (the thesis's counts at its masses do
/// not follow the particle mass). A factor of 1 is the base itself, bit for bit.
pub fn refined(base: &Config, spacing_factor: f64) -> Result<Config, String> {
    if !(spacing_factor.is_finite() && spacing_factor > 0.0 && spacing_factor <= 4.0) {
        return Err(format!(
            "spacing factor {spacing_factor}: Δx is scaled by a factor in (0, 4]"
        ));
    }
    if spacing_factor == 1.0 {
        return Ok(base.clone());
    }
    let mut c = at_spacing(base, spacing_factor, base.sph.h / base.dx(), true);
    c.sph.dt = base.sph.dt * (c.sph.h / base.sph.h) * (base.fluid.c / c.fluid.c);
    let more = spacing_factor.powi(-(base.scene.dim as i32));
    if base.scene.n_particles > 0 {
        c.scene.n_particles = ((base.scene.n_particles as f64) * more).round() as usize;
    } else {
        c.scene.count_scale = base.scene.count_scale * more;
    }
    c.validate().map_err(|e| e.to_string())?;
    Ok(c)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Refined, a parameter set keeps its mean-field σ, its start density, its support in
    /// spacings, its cohesive compression over the Tait stiffness and its Δt over the sound
    /// CFL limit; a drop of the same mass has f^−D times the particles.
    #[test]
    fn a_refined_set_keeps_what_the_resolution_should_not_change() {
        for dim in [2, 3] {
            let mut base = Config::defaults(dim).unwrap();
            base.sph.dt = 3e-6;
            assert_eq!(
                refined(&base, 1.0).unwrap().to_toml(),
                base.to_toml(),
                "a factor of 1 is the base"
            );
            for f in [1.0 / 1.5, 0.5] {
                let c = refined(&base, f).unwrap();
                let sigma = |c: &Config| {
                    kirkwood_buff_sigma(dim, ff_profile(c), c.surface.s_ff, c.sph.h, c.dx())
                };
                assert!((sigma(&c) / sigma(&base) - 1.0).abs() < 1e-12);
                assert!((c.dx() / base.dx() - f).abs() < 1e-12);
                assert!((c.sph.h / c.dx() - base.sph.h / base.dx()).abs() < 1e-12);
                let rho = |c: &Config| {
                    lattice_kernel_sum(dim, c.sph.kernel, c.sph.h, c.dx())
                        * c.scene.particle_mass_kg
                };
                assert!((rho(&c) / rho(&base) - 1.0).abs() < 1e-12);
                let squeeze = |c: &Config| 1.0 / (c.sph.h * c.fluid.c * c.fluid.c);
                assert!((squeeze(&c) / squeeze(&base) - 1.0).abs() < 1e-12);
                let cfl = |c: &Config| c.sph.dt * c.fluid.c / c.sph.h;
                assert!((cfl(&c) / cfl(&base) - 1.0).abs() < 1e-12);
                // the thesis's count at its mass (1320 in 3D, 440 in 2D), times f^−D, and the
                // drop still weighs its mass
                let n = |c: &Config| crate::scene::fluid_count(c) as f64;
                let expect = (n(&base) * f.powi(-(dim as i32))).round();
                assert_eq!(n(&c), expect, "{dim}D at {f}");
                assert_eq!(crate::scene::mass_mismatch(&c), None);
                let mut set = base.clone();
                set.scene.n_particles = 500;
                let n_set = refined(&set, f).unwrap().scene.n_particles as f64;
                assert_eq!(n_set, (500.0 * f.powi(-(dim as i32))).round());
            }
        }
        assert_eq!(cohesion_keeping_sound_speed(12.0, 0.25), 24.0);
    }

    #[test]
    fn a_spacing_factor_out_of_range_is_refused() {
        let base = Config::defaults(3).unwrap();
        for f in [0.0, -0.5, 5.0, f64::NAN] {
            let e = refined(&base, f).unwrap_err();
            assert!(e.contains("spacing factor"), "{e}");
        }
    }
}
