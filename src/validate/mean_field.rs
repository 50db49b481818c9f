//! The mean-field (Kirkwood–Buff) surface tension of a pair-force profile and the pair virial.

use super::*;
use crate::sph::kernel::KernelChoice;

/// The fluid–fluid profile of a configuration (its form, or the repulsive core).
pub fn ff_profile(cfg: &Config) -> PairProfile {
    PairProfile::new(cfg.surface.profile, cfg.surface.core_ff)
}

/// The fluid–wall profile of a configuration.
pub fn fw_profile(cfg: &Config) -> PairProfile {
    PairProfile::new(cfg.surface.profile, cfg.surface.core_fw)
}

/// The fluid–wall profile's moment ∫₀¹ qᵏ f(q/β) dq = β^(k+1) ∫₀¹ uᵏ f(u) du, β the pair
/// force's support over h (`surface.fw_support`): the wall's mean-field adhesion against the
/// fluid's own at the same h (k = 4 in 3D, 3 in 2D, as [`kirkwood_buff_sigma`]).
pub fn fw_moment(cfg: &Config, k: i32) -> f64 {
    cfg.surface.fw_support.powi(k + 1) * profile_moment(fw_profile(cfg), k)
}

/// ∫₀¹ qᵏ f(q) dq by the midpoint rule (f is smooth; 2000 points give 1e-7 relative).
pub fn profile_moment(profile: PairProfile, k: i32) -> f64 {
    let n = 2000;
    (0..n)
        .map(|i| {
            let q = (i as f64 + 0.5) / n as f64;
            q.powi(k) * profile.f(q)
        })
        .sum::<f64>()
        / n as f64
}

/// Mean-field (Kirkwood–Buff) surface tension (N/m) of pair strength `s_si` (N in 3D, N/m in
/// 2D) at support `h` and lattice spacing `dx` (see the module docs).
pub fn kirkwood_buff_sigma(dim: usize, profile: PairProfile, s_si: f64, h: f64, dx: f64) -> f64 {
    if dim == 3 {
        let n = dx.powi(-3);
        std::f64::consts::PI * n * n / 8.0 * s_si * h.powi(5) * profile_moment(profile, 4)
    } else {
        let n = dx.powi(-2);
        n * n / 3.0 * s_si * h.powi(4) * profile_moment(profile, 3)
    }
}

/// The mean-field σ (N/m) of a configuration's fluid–fluid strength ([`kirkwood_buff_sigma`]),
/// None if the strengths have no SI reading.
pub fn mean_field_sigma(cfg: &Config) -> Option<f64> {
    s_ff_si(cfg)
        .map(|s| kirkwood_buff_sigma(cfg.scene.dim, ff_profile(cfg), s, cfg.sph.h, cfg.dx()))
}

/// The virial pressure (Pa) of the SPH pressure force (thesis eq. 3.22) at each particle in
/// `at`: (ρᵢ/m)/(2D) · Σⱼ rᵢⱼ·Fᵢⱼ with Fᵢⱼ = −m² (Pᵢ/ρᵢ² + Pⱼ/ρⱼ²) W′(r) rᵢⱼ/r, i.e.
/// −(ρᵢ m/2D) Σⱼ (Pᵢ/ρᵢ² + Pⱼ/ρⱼ²) r W′(r). It equals Pᵢ only where the discrete kernel
/// identity −Σⱼ Vⱼ rᵢⱼ·∇Wᵢⱼ = D holds; in a drop whose cohesion compresses the bulk to
/// P ≈ 1–2 kPa, a 5 % error of that sum is a Laplace jump, which is why the mechanical pressure
/// reads the force's virial and not P. `grid` is a cell grid over `pos` with cells of at least
/// the support (one grid serves both virials of a sample).
pub fn pressure_virial_pressure<const D: usize>(
    grid: &CellGrid<D>,
    pos: &[Vector<D>],
    rho: &[f64],
    p: &[f64],
    m: f64,
    kernel: &KernelChoice<D>,
    at: &[usize],
) -> Vec<f64> {
    let h = kernel.h();
    at.iter()
        .map(|&i| {
            let ci = p[i] / (rho[i] * rho[i]);
            let mut sum = 0.0;
            grid.for_each_within(&pos[i], h, |j, r| {
                let j = j as usize;
                if j != i && r > 0.0 {
                    sum += (ci + p[j] / (rho[j] * rho[j])) * r * kernel.dw_dr(r);
                }
            });
            -rho[i] * m / (2.0 * D as f64) * sum
        })
        .collect()
}

/// The pair-force virial pressure (Pa) at each particle in `at`: (ρᵢ/m)/(2D) · Σⱼ rᵢⱼ·Fᵢⱼ with
/// Fᵢⱼ = −m k f(r/h) rᵢⱼ/r the force on i (attraction for f > 0) and k the per-pair acceleration
/// coefficient, i.e. −(ρᵢ/2D) k Σⱼ r f(r/h). `grid` as for [`pressure_virial_pressure`].
pub fn pair_virial_pressure<const D: usize>(
    grid: &CellGrid<D>,
    pos: &[Vector<D>],
    rho: &[f64],
    k: f64,
    profile: PairProfile,
    h: f64,
    at: &[usize],
) -> Vec<f64> {
    at.iter()
        .map(|&i| {
            let mut sum = 0.0;
            grid.for_each_within(&pos[i], h, |j, r| {
                if j as usize != i && r > 0.0 {
                    sum += r * profile.f(r / h);
                }
            });
            -rho[i] / (2.0 * D as f64) * k * sum
        })
        .collect()
}
