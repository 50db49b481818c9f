//! Leapfrog time integration (thesis eqs. 3.23–3.24) and the CFL limits (thesis §3.4.6).
//!
//! v(t + Δt/2) = v(t − Δt/2) + a(t)Δt, r(t + Δt) = r(t) + v(t + Δt/2)Δt, started by the
//! Euler-backward v(−Δt/2) = v₀ − a₀Δt/2. With a variable step the kick uses the mean of the
//! two half steps, (Δtₙ₋₁ + Δtₙ)/2, which is the same thing for a fixed Δt.

use super::vector::{Vector, axpy};

/// The staggered start: v(−Δt/2) = v₀ − a₀Δt/2.
pub fn start<const D: usize>(
    vel_half: &mut [Vector<D>],
    vel0: &[Vector<D>],
    acc0: &[Vector<D>],
    dt: f64,
) {
    for ((vh, v0), a0) in vel_half.iter_mut().zip(vel0).zip(acc0) {
        *vh = *v0;
        axpy(vh, -0.5 * dt, a0);
    }
}

/// The damped start's decay of the velocities: v ← f·v (f = exp(−Δt/τ) per step), so the
/// kinetic energy falls by f² a step while the forces still act.
pub fn damp<const D: usize>(v: &mut [Vector<D>], f: f64) {
    for vi in v {
        for x in vi.iter_mut() {
            *x *= f;
        }
    }
}

/// One kick-drift: v_half += a·kick, r += v_half·dt.
pub fn kick_drift<const D: usize>(
    pos: &mut [Vector<D>],
    vel_half: &mut [Vector<D>],
    acc: &[Vector<D>],
    kick: f64,
    dt: f64,
) {
    for ((r, vh), a) in pos.iter_mut().zip(vel_half.iter_mut()).zip(acc) {
        axpy(vh, kick, a);
        axpy(r, dt, vh);
    }
}

/// v(t) ≈ v(t − Δt/2) + a(t − Δt)·Δt/2, the synchronous velocity the viscosity needs.
pub fn synchronise<const D: usize>(
    vel: &mut [Vector<D>],
    vel_half: &[Vector<D>],
    acc_prev: &[Vector<D>],
    dt: f64,
) {
    for ((v, vh), a) in vel.iter_mut().zip(vel_half).zip(acc_prev) {
        *v = *vh;
        axpy(v, 0.5 * dt, a);
    }
}

/// Acoustic limit Δt ≤ C·h/c (thesis: C = 0.25).
pub fn dt_sound(h: f64, c: f64, coeff: f64) -> f64 {
    coeff * h / c
}

/// Force limit Δt ≤ C·min(h/|aᵢ|)^½ (thesis: C = 0.25); infinite when nothing accelerates.
pub fn dt_force(h: f64, max_acc: f64, coeff: f64) -> f64 {
    if max_acc > 0.0 {
        coeff * (h / max_acc).sqrt()
    } else {
        f64::INFINITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn damping_scales_every_velocity_and_the_kinetic_energy_by_its_square() {
        let mut v = vec![[1.0, -2.0, 0.5], [0.0, 3.0, -1.0]];
        let ke = |v: &[[f64; 3]]| v.iter().flatten().map(|x| x * x).sum::<f64>();
        let (ke0, f) = (ke(&v), (-0.1f64).exp());
        damp(&mut v, f);
        assert_eq!(v[0], [f, -2.0 * f, 0.5 * f]);
        assert!((ke(&v) - f * f * ke0).abs() < 1e-12 * ke0);
        // no damping is no change, to the bit
        let before = v.clone();
        damp(&mut v, 1.0);
        assert_eq!(v, before);
    }

    #[test]
    fn leapfrog_is_exact_for_constant_acceleration() {
        let a = [[0.3, -9.8]];
        let v0 = [[1.5, 2.0]];
        let r0 = [0.1, -0.2];
        let dt = 1e-3;
        let mut pos = vec![r0];
        let mut vh = vec![[0.0; 2]];
        start(&mut vh, &v0, &a, dt);
        let n = 1000;
        for _ in 0..n {
            kick_drift(&mut pos, &mut vh, &a, dt, dt);
        }
        let t = n as f64 * dt;
        for d in 0..2 {
            let exact = r0[d] + v0[0][d] * t + 0.5 * a[0][d] * t * t;
            assert!(
                (pos[0][d] - exact).abs() < 1e-12,
                "axis {d}: {} vs {exact}",
                pos[0][d]
            );
        }
        // the half-step velocity is v(t − Δt/2); synchronising gives v(t) = v₀ + a t
        let mut v = vec![[0.0; 2]];
        synchronise(&mut v, &vh, &a, dt);
        for d in 0..2 {
            assert!((v[0][d] - (v0[0][d] + a[0][d] * t)).abs() < 1e-12);
        }
    }

    #[test]
    fn cfl_limits() {
        assert!((dt_sound(4e-4, 8.0, 0.25) - 1.25e-5).abs() < 1e-18);
        assert!((dt_force(4e-4, 4e-4 * 1e10, 0.25) - 0.25e-5).abs() < 1e-18);
        assert_eq!(dt_force(4e-4, 0.0, 0.25), f64::INFINITY);
    }
}
