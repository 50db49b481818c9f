//! The particles' motion split into the best affine velocity field u + A(x − c) and the rest:
//! a drop's continuum motions at its own scale (translation, rotation, the l = 2 mode's
//! potential flow, a uniform shear) are linear in x, so the rest is the particle-scale motion
//! no such mode carries, the "temperature" of the particle arrangement (docs/physics.md,
//! finding 19).

use crate::sph::vector::Vector;

/// The mean of a set of vectors: the centre of equal-mass particles, or their mean velocity.
pub fn mean<const D: usize>(v: &[Vector<D>]) -> Vector<D> {
    let mut c = [0.0; D];
    for p in v {
        for d in 0..D {
            c[d] += p[d];
        }
    }
    c.map(|x| x / v.len() as f64)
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
    let c = mean(pos);
    let u = mean(vel);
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

#[cfg(test)]
mod tests {
    use super::*;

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
}
