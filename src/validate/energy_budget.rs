//! Where a Rayleigh mode's energy goes. The fluid's kinetic energy is split into the part of
//! the best affine velocity field u + A(x − c) (least squares over the particles) and the rest:
//! the l = 2 mode's potential flow of a drop is linear in x (so is any rigid motion), so the
//! affine part holds the mode and the rest is the particle-scale motion no continuum mode of
//! the drop carries. Beside it the potential energy E_p = Σᵢ m e(ρᵢ) + Σ_{i<j} U(rᵢⱼ), whose
//! gradient is every force on the fluid but viscosity ([`surface_energy`]). With ν → 0 the
//! leapfrog scheme conserves E_k + E_p, so a mode that decays while the total holds has passed
//! its energy into particle-scale motion instead of dissipating it (docs/physics.md, finding 19).

use super::*;
use crate::sph::eos::Tait;

/// One reading of the budget (J; J/m per unit depth in 2D).
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct EnergySample {
    /// time since the kick (s)
    pub t: f64,
    /// the kinetic energy of the best affine velocity field
    pub kinetic_affine: f64,
    /// the kinetic energy of the particles' velocities about it
    pub kinetic_rest: f64,
    /// Σ m e(ρ) + Σ_{i<j} U(r)
    pub potential: f64,
}

impl EnergySample {
    pub fn total(&self) -> f64 {
        self.kinetic_affine + self.kinetic_rest + self.potential
    }
}

/// A Rayleigh run's budget: the reading just before the kick and one per deformation sample
/// from just after it.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct EnergyBudget {
    /// the kick's own energy ½ m Σ |δvᵢ|² (J): what the kick's flow alone would carry
    pub kick: f64,
    pub before_kick: EnergySample,
    pub series: Vec<EnergySample>,
}

/// The budget's figures, each a fraction of the kick's own energy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BudgetSummary {
    /// the kick's energy (J)
    pub kick: f64,
    /// the change of the total energy from just after the kick to the end (negative: lost)
    pub total_change: f64,
    /// the rise of the particle-scale kinetic energy, its mean over the last fifth of the run
    /// against its value before the kick
    pub rest_rise: f64,
}

impl EnergyBudget {
    /// Its figures; None without samples or with a kick that added no energy.
    pub fn summary(&self) -> Option<BudgetSummary> {
        let first = self.series.first()?;
        let last = self.series.last()?;
        let kick = self.kick;
        if kick.is_nan() || kick <= 0.0 {
            return None;
        }
        let tail = &self.series[self.series.len() - self.series.len().div_ceil(5)..];
        let rest = tail.iter().map(|s| s.kinetic_rest).sum::<f64>() / tail.len() as f64;
        Some(BudgetSummary {
            kick,
            total_change: (last.total() - first.total()) / kick,
            rest_rise: (rest - self.before_kick.kinetic_rest) / kick,
        })
    }
}

/// The kinetic energy of particles of mass `m` at `pos` moving at `vel`, split into the best
/// affine field's part and the rest (J). The fit's normal equations are A G = H with
/// G = Σ (x − c)(x − c)ᵀ and H = Σ (v − u)(x − c)ᵀ, c and u the means; by the fit's
/// orthogonality the two parts add up to the whole.
pub fn affine_split<const D: usize>(pos: &[Vector<D>], vel: &[Vector<D>], m: f64) -> (f64, f64) {
    let n = pos.len();
    if n == 0 {
        return (0.0, 0.0);
    }
    let c = com(pos);
    let u = com(vel);
    let mut g = nalgebra::DMatrix::<f64>::zeros(D, D);
    let mut h = nalgebra::DMatrix::<f64>::zeros(D, D);
    for (x, v) in pos.iter().zip(vel) {
        for a in 0..D {
            for b in 0..D {
                g[(a, b)] += (x[a] - c[a]) * (x[b] - c[b]);
                h[(a, b)] += (v[a] - u[a]) * (x[b] - c[b]);
            }
        }
    }
    let a = g
        .try_inverse()
        .map_or_else(|| nalgebra::DMatrix::<f64>::zeros(D, D), |gi| &h * gi);
    let (mut smooth, mut rest) = (0.0, 0.0);
    for (x, v) in pos.iter().zip(vel) {
        for r in 0..D {
            let mut w = u[r];
            for b in 0..D {
                w += a[(r, b)] * (x[b] - c[b]);
            }
            smooth += w * w;
            rest += (v[r] - w) * (v[r] - w);
        }
    }
    (0.5 * m * smooth, 0.5 * m * rest)
}

/// The potential energy Σᵢ m e(ρᵢ) + Σ_{i<j} U(rᵢⱼ) (J) of particles of mass `m` at `pos`
/// with densities `rho`.
pub fn potential_energy<const D: usize>(
    pos: &[Vector<D>],
    rho: &[f64],
    m: f64,
    pair: &PairPotential,
    eos: &Tait,
) -> f64 {
    energy_shares(pos, rho, m, pair, eos).iter().sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::pairwise::{Core, PairProfile};

    /// A velocity field that is affine (a strain, a rotation and a drift) is all in the affine
    /// part; one that alternates from particle to particle has no affine part; their sum splits
    /// into the two, and the parts add up to ½ m Σ |v|².
    #[test]
    fn an_affine_flow_and_a_checkerboard_split_apart() {
        let (mut pos, mut parity) = (Vec::new(), Vec::new());
        for i in 0..6 {
            for j in 0..6 {
                for k in 0..6 {
                    pos.push([
                        i as f64 * 0.1,
                        j as f64 * 0.1 + 0.02 * i as f64,
                        k as f64 * 0.1,
                    ]);
                    parity.push(if (i + j + k) % 2 == 0 { 1.0 } else { -1.0 });
                }
            }
        }
        let affine: Vec<[f64; 3]> = pos
            .iter()
            .map(|x| {
                [
                    0.3 - 2.0 * x[0] + x[1],
                    1.0 * x[0] - 0.5 * x[1],
                    2.5 * x[2] - 0.1,
                ]
            })
            .collect();
        let check: Vec<[f64; 3]> = parity.iter().map(|s| [0.0, 0.0, 0.7 * s]).collect();
        let m = 2.0;
        let ke = |v: &[[f64; 3]]| 0.5 * m * v.iter().flatten().map(|c| c * c).sum::<f64>();
        let (s, r) = affine_split(&pos, &affine, m);
        assert!(
            (s - ke(&affine)).abs() < 1e-12 * ke(&affine) && r < 1e-12 * s,
            "{s} {r}"
        );
        let sum: Vec<[f64; 3]> = affine
            .iter()
            .zip(&check)
            .map(|(a, b)| [a[0] + b[0], a[1] + b[1], a[2] + b[2]])
            .collect();
        let (s2, r2) = affine_split(&pos, &sum, m);
        assert!((s2 + r2 - ke(&sum)).abs() < 1e-12 * ke(&sum));
        // on an even lattice the checkerboard has zero mean and is orthogonal to every affine
        // field: the fit takes none of it
        let (sc, rc) = affine_split(&pos, &check, m);
        assert!(
            sc < 1e-12 * rc && (rc - ke(&check)).abs() < 1e-12 * rc,
            "{sc} {rc}"
        );
        assert!(
            (s2 - s).abs() < 1e-10 * s && (r2 - rc).abs() < 1e-10 * rc,
            "{s2} {s} {r2} {rc}"
        );
    }

    /// Two particles at rest density: the potential is their Tait energies (zero at ρ₀) and
    /// their one pair's U; moved apart beyond the support only the Tait part is left.
    #[test]
    fn the_potential_is_the_tait_energies_and_each_pair_once() {
        let pair = PairPotential {
            s: 1e-3,
            profile: PairProfile::Core(Core::new(0.3333)),
            h: 1.0,
        };
        let eos = Tait::new(10.0, 1000.0, 7);
        let m = 0.5;
        let near = [[0.0, 0.0], [0.6, 0.0]];
        let e = potential_energy(&near, &[1000.0, 1000.0], m, &pair, &eos);
        assert!((e - pair.u(0.6)).abs() < 1e-15, "{e} {}", pair.u(0.6));
        let far = [[0.0, 0.0], [1.6, 0.0]];
        let rho = [1010.0, 990.0];
        let e = potential_energy(&far, &rho, m, &pair, &eos);
        let want = m * (eos.internal_energy(1010.0) + eos.internal_energy(990.0));
        assert!(
            (e - want).abs() < 1e-12 * want.abs().max(1e-12),
            "{e} {want}"
        );
    }
}
