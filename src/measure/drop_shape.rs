//! Drop-shape analysis: the contact angles of a fitted physical profile, not of local tangents
//! (the approach of experimental tensiometry, ADSA).
//!
//! # Method
//! 1. **Data.** The smoothed particle indicator φ(p) = Σⱼ W(|p − xⱼ|) (Wendland C2 of support
//!    `smoothing`·Δ, [`super::kernel`]) on a grid of step `grid`·Δ over the side view, the
//!    particles mirrored in the wall plane so the wall is no interface. In 3D φ is the 3D
//!    indicator evaluated on a plane of the section: every particle within the kernel's reach
//!    contributes, several lattice planes instead of one slab.
//! 2. **Model.** One interface for the whole section, [`Profile`]: the Young–Laplace curve with
//!    gravity, curvature κ = k₀ + k₁ u linear in height (exact in 2D; in 3D the in-plane part
//!    of the total curvature, which the data do not resolve further: a quadratic term,
//!    `quadratic`, makes readings worse, see `docs/measurement.md`). Its parameters are θA, k₀,
//!    k₁, the lower contact height z_A and the bulk level ρ of the indicator; θR and the upper
//!    contact point follow from tracing the curve back to the wall.
//! 3. **Forward model of the smoothing.** The data are compared with what the same kernel
//!    makes of the model shape: φ_model(p) = ρ ∫_Ω W̃(|p − y|) dy over the model region and its
//!    mirror image (W̃ the plane kernel). By the divergence theorem this is
//!    ∮ F(r)/r² (y − p)·n dl, F(r) = ∫₀ʳ t W̃ dt, evaluated on the polygon of the traced curve
//!    as the winding number plus a correction from the edges within the support (two Gauss
//!    points and the edge's subtended angle each). So the wedge at a small θR, where the
//!    half level of φ retreats from the contact line, is modelled, not a bias.
//! 4. **Fit.** Least squares over the grid by Levenberg–Marquardt, first with constant
//!    curvature (a circle, robust from the first guess), then with the gravity term. The
//!    Jacobian is the shape derivative ∂φ/∂θ = ρ ∮ W̃(|p − y|) (∂y/∂θ · n) dl, with ∂y/∂θ of
//!    the nodes by forward differences of the traced curve.
//! 5. **Sections and frames.** In 3D the section is read on `planes` planes either side of
//!    the mid-plane as well, 1 Δ apart, each fitted on its own (warm-started from its
//!    neighbour): the off-centre sections see other particles, and their mean halves the
//!    error of the mid-plane alone on Young–Laplace droplets and spherical caps, for a bias of
//!    the mean of about sin 2θ ⟨y²⟩/L² on a spherical cap (0.9° at 15 spacings, 0.2° at 30). A
//!    window's frames (up to `max_frames`, evenly spaced) are read alike; the reading is the
//!    mean over sections and frames.
//! 6. **Contact points and film.** The contact points are where the fitted bulk profile meets
//!    the wall. Particles of the first layer that continue along the wall beyond them (a film
//!    one particle thick) are not part of the profile: their extent is reported separately.
//! 7. **Uncertainty.** A standard uncertainty (1σ) from four parts: the resolution term
//!    σ_res (L/Δ), the discretisation error of one section measured on Young–Laplace droplets
//!    (it falls as (Δ/L)^1.4), divided by the square root of the number of independent
//!    sections; the scatter of the sections' angles about their mean (sections and frames
//!    resampled, in effect); the model-form term, half the difference to the plain
//!    Young–Laplace fit where that was rejected; and, with `bootstrap` replicates, the spread
//!    of refits under Poisson resampling of the particles (measured 4–5× the actual errors,
//!    so off by default). The measured coverage of ±2σ is in `docs/measurement.md`.
//!
//! A single lattice frame holds the angles only to a few degrees at 15 spacings: Young–Laplace
//! droplets whose angles differ by 2–5° can occupy exactly the same lattice sites
//! (`consistent_set` in [`super::accuracy`]), so more sections and frames, not a cleverer fit
//! of one, are what makes the reading better.

use super::kernel::{PlaneKernel, wendland_c2};
use super::young_laplace::{Profile, Traced};
use super::{Angles, ContactAngle, MeasureError};
use crate::sph::neighbours::CellGrid;
use nalgebra::{DMatrix, DVector};

/// The drop-shape reader and its settings.
#[derive(Clone, Debug, PartialEq)]
pub struct DropShape {
    /// the wall's liquid-side plane x = x_w (m)
    pub wall_x: f64,
    /// support of the indicator's kernel, in particle spacings Δ
    pub smoothing: f64,
    /// grid step of the indicator, in Δ
    pub grid: f64,
    /// fit a quadratic curvature term k₂ as well
    pub quadratic: bool,
    /// 3D: sections read on each side of the mid-plane at most, 1 Δ apart
    pub planes: usize,
    /// 3D: how far beside the mid-plane the sections reach, as a fraction of the contact
    /// length: the mean of sections out to ±0.2 L biases a spherical cap by under 1° (its
    /// off-centre sections meet the wall at smaller angles, by about sin 2θ ⟨y²⟩/L²) and
    /// averages 7 sections at 15 spacings, 13 at 30
    pub reach: f64,
    /// a window's frames read at most (evenly spaced, the last included)
    pub max_frames: usize,
    /// bootstrap replicates of each mid-plane section (0: none)
    pub bootstrap: usize,
    /// seed of the bootstrap
    pub seed: u64,
}

impl Default for DropShape {
    fn default() -> Self {
        Self {
            wall_x: 0.0,
            smoothing: 3.0,
            grid: 1.0,
            quadratic: false,
            planes: 6,
            reach: 0.2,
            max_frames: 5,
            bootstrap: 0,
            seed: 1,
        }
    }
}

/// The resolution term of the uncertainty: the standard deviation of one section's angle
/// error (degrees) on Young–Laplace droplets with `spacings` particle spacings along the contact
/// length, a = 5.2° at 15 spacings, falling as (15/n)^1.4 (fitted to the readings at 15–60
/// spacings, `docs/measurement.md`).
pub fn resolution_sigma_deg(spacings: f64) -> f64 {
    5.2 * (15.0 / spacings.max(1.0)).powf(1.4)
}

/// One section's indicator on its grid, in local units (lengths in Δ, the wall at x = 0).
#[derive(Clone, Debug)]
struct Field {
    /// grid: x = i·g (i < nx), z = z0 + k·g (k < nz); index k·nx + i
    nx: usize,
    nz: usize,
    z0: f64,
    g: f64,
    phi: Vec<f64>,
    /// the indicator as a sparse matrix over the particles (for the bootstrap): grid point
    /// `p`'s terms are `terms[start[p]..start[p + 1]]` as (particle, weight)
    start: Vec<u32>,
    terms: Vec<(u32, f64)>,
    n_particles: usize,
    /// first-layer particles (x < 1, in 3D within 1 Δ of the plane) of the section as
    /// (x, lateral offset from the plane, height, particle), sorted by height: the film
    wall_layer: Vec<WallParticle>,
    /// the film: runs of one-particle-thick wall-layer particles at either end of the wall
    /// contact (indices into `wall_layer`), see [`Frame::section`]
    film: Vec<usize>,
    /// 2 or 3
    dim: usize,
    support: f64,
}

/// A first-layer particle of a section (local units).
#[derive(Clone, Copy, Debug)]
struct WallParticle {
    x: f64,
    dy: f64,
    z: f64,
    owner: u32,
}

impl Field {
    #[cfg(test)]
    fn point(&self, idx: usize) -> [f64; 2] {
        let (i, k) = (idx % self.nx, idx / self.nx);
        [i as f64 * self.g, self.z0 + k as f64 * self.g]
    }

    /// The section without the wall-layer particles `gone` (indices into `wall_layer`): their
    /// kernel terms, and their mirror images', taken out of the indicator.
    fn without(&self, gone: &[usize]) -> Field {
        let mut f = self.clone();
        let s = self.support;
        for &k in gone {
            let p = self.wall_layer[k];
            for x in [p.x, -p.x] {
                let i0 = ((x - s) / self.g).ceil().max(0.0) as usize;
                let i1 = (((x + s) / self.g).floor().max(-1.0) + 1.0) as usize;
                let k0 = ((p.z - s - self.z0) / self.g).ceil().max(0.0) as usize;
                let k1 = (((p.z + s - self.z0) / self.g).floor().max(-1.0) + 1.0) as usize;
                for kk in k0..k1.min(self.nz) {
                    for i in i0..i1.min(self.nx) {
                        let dx = i as f64 * self.g - x;
                        let dz = self.z0 + kk as f64 * self.g - p.z;
                        let r = (dx * dx + dz * dz + p.dy * p.dy).sqrt();
                        f.phi[kk * self.nx + i] -= wendland_c2(r, s, self.dim);
                    }
                }
            }
        }
        if !f.terms.is_empty() {
            let owners: Vec<u32> = gone.iter().map(|&k| self.wall_layer[k].owner).collect();
            let mut start = vec![0u32];
            let mut terms = Vec::with_capacity(self.terms.len());
            for p in 0..self.phi.len() {
                terms.extend(
                    self.terms[self.start[p] as usize..self.start[p + 1] as usize]
                        .iter()
                        .filter(|t| !owners.contains(&t.0)),
                );
                start.push(terms.len() as u32);
            }
            f.start = start;
            f.terms = terms;
        }
        f
    }

    /// The indicator with particle `j` counted `weights[j]` times.
    fn reweighted(&self, weights: &[f64]) -> Vec<f64> {
        (0..self.phi.len())
            .map(|p| {
                self.terms[self.start[p] as usize..self.start[p + 1] as usize]
                    .iter()
                    .map(|&(j, w)| weights[j as usize] * w)
                    .sum()
            })
            .collect()
    }
}

/// A frame's particles in local units (lengths in Δ, wall at x = 0, 3D lateral offset from
/// the mean y), their mirror images in the wall appended, on a cell grid: what every section
/// of the frame is computed from.
struct Frame<const D: usize> {
    local: Vec<[f64; D]>,
    owner: Vec<u32>,
    grid: CellGrid<D>,
    n_particles: usize,
    support: f64,
    x_max: f64,
    z_min: f64,
    z_max: f64,
}

impl<const D: usize> Frame<D> {
    fn new(pts: &[[f64; D]], wall_x: f64, delta: f64, support: f64) -> Self {
        let up = D - 1;
        let yc = if D == 3 {
            pts.iter().map(|p| p[1]).sum::<f64>() / pts.len() as f64
        } else {
            0.0
        };
        let mut local: Vec<[f64; D]> = Vec::with_capacity(pts.len() * 5 / 4);
        let mut owner: Vec<u32> = Vec::with_capacity(pts.len() * 5 / 4);
        let (mut x_max, mut z_min, mut z_max) = (0.0f64, f64::INFINITY, f64::NEG_INFINITY);
        for (j, p) in pts.iter().enumerate() {
            let mut q = [0.0; D];
            q[0] = (p[0] - wall_x) / delta;
            q[up] = p[up] / delta;
            if D == 3 {
                q[1] = (p[1] - yc) / delta;
            }
            x_max = x_max.max(q[0]);
            z_min = z_min.min(q[up]);
            z_max = z_max.max(q[up]);
            local.push(q);
            owner.push(j as u32);
            if q[0] < support {
                let mut m = q;
                m[0] = -q[0];
                local.push(m);
                owner.push(j as u32);
            }
        }
        let grid = CellGrid::build(&local, support);
        Self {
            local,
            owner,
            grid,
            n_particles: pts.len(),
            support,
            x_max,
            z_min,
            z_max,
        }
    }

    /// The section on the plane at lateral offset `plane_y` (Δ; 0 in 2D), grid step `g`.
    fn section(&self, plane_y: f64, g: f64, keep_terms: bool) -> Field {
        let up = D - 1;
        let s = self.support;
        let z0 = ((self.z_min - s) / g).floor() * g;
        let nx = ((self.x_max + s) / g).ceil() as usize + 1;
        let nz = ((self.z_max + s - z0) / g).ceil() as usize + 1;
        let mut phi = vec![0.0; nx * nz];
        let (mut start, mut terms) = (Vec::new(), Vec::new());
        if keep_terms {
            start.reserve(nx * nz + 1);
            start.push(0);
        }
        for k in 0..nz {
            for i in 0..nx {
                let mut q = [0.0; D];
                q[0] = i as f64 * g;
                q[up] = z0 + k as f64 * g;
                if D == 3 {
                    q[1] = plane_y;
                }
                let mut sum = 0.0;
                self.grid.for_each_within(&q, s, |j, r| {
                    let w = wendland_c2(r, s, D);
                    sum += w;
                    if keep_terms {
                        terms.push((self.owner[j as usize], w));
                    }
                });
                phi[k * nx + i] = sum;
                if keep_terms {
                    start.push(terms.len() as u32);
                }
            }
        }
        let mut wall_layer: Vec<WallParticle> = self
            .local
            .iter()
            .zip(&self.owner)
            .filter(|(q, _)| q[0] >= 0.0 && q[0] < 1.0 && (D == 2 || (q[1] - plane_y).abs() < 1.0))
            .map(|(q, &owner)| WallParticle {
                x: q[0],
                dy: if D == 3 { q[1] - plane_y } else { 0.0 },
                z: q[up],
                owner,
            })
            .collect();
        wall_layer.sort_by(|a, b| a.z.total_cmp(&b.z));
        // one particle thick: no second-layer particle (1 ≤ x < 2.5) within 0.75 Δ in height
        // (and 1 Δ laterally)
        let single: Vec<bool> = wall_layer
            .iter()
            .map(|w| {
                let mut q = [0.0; D];
                q[0] = 1.75;
                q[up] = w.z;
                if D == 3 {
                    q[1] = plane_y + w.dy;
                }
                let mut thick = false;
                self.grid.for_each_within(&q, 1.8, |j, _| {
                    let p = &self.local[j as usize];
                    if p[0] >= 1.0
                        && p[0] < 2.5
                        && (p[up] - w.z).abs() <= 0.75
                        && (D == 2 || (p[1] - plane_y - w.dy).abs() <= 1.0)
                    {
                        thick = true;
                    }
                });
                !thick
            })
            .collect();
        let film = film_ends(&wall_layer, &single);
        Field {
            nx,
            nz,
            z0,
            g,
            phi,
            start,
            terms,
            n_particles: self.n_particles,
            wall_layer,
            film,
            dim: D,
            support: s,
        }
    }
}

/// atan2 to about 1e-7 rad, several times faster than the library's: octant reduction to
/// |t| ≤ 1, then to |u| ≤ tan(π/8) by atan t = π/4 + atan((t − 1)/(t + 1)), and the Taylor
/// series of atan u to u¹³ (remainder below u¹⁵/15 ≈ 1.2e-7).
fn fast_atan2(y: f64, x: f64) -> f64 {
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};
    if x == 0.0 && y == 0.0 {
        return 0.0;
    }
    let (ax, ay) = (x.abs(), y.abs());
    let (t, swap) = if ay > ax {
        (ax / ay, true)
    } else {
        (ay / ax, false)
    };
    let (u, base) = if t > 0.414_213_562_373_095 {
        ((t - 1.0) / (t + 1.0), FRAC_PI_4)
    } else {
        (t, 0.0)
    };
    let u2 = u * u;
    let poly = u
        * (1.0
            + u2 * (-1.0 / 3.0
                + u2 * (1.0 / 5.0
                    + u2 * (-1.0 / 7.0
                        + u2 * (1.0 / 9.0 + u2 * (-1.0 / 11.0 + u2 * (1.0 / 13.0)))))));
    let mut a = base + poly;
    if swap {
        a = FRAC_PI_2 - a;
    }
    if x < 0.0 {
        a = PI - a;
    }
    if y < 0.0 { -a } else { a }
}

/// The model region's boundary for one frame: the traced curve and its mirror image, closed,
/// counter-clockwise (liquid on the left), in local units.
struct Outline {
    /// the loop's vertices: the curve's nodes 0..=N, then the mirrored nodes N−1..=1
    loop_pts: Vec<[f64; 2]>,
}

impl Outline {
    fn new(curve: &[[f64; 2]]) -> Self {
        let n = curve.len() - 1;
        let mut loop_pts = curve.to_vec();
        for k in (1..n).rev() {
            loop_pts.push([-curve[k][0], curve[k][1]]);
        }
        Self { loop_pts }
    }
}

/// Normal speeds of the curve's nodes under each parameter, with the nodes' arc-length
/// weights: the ingredients of the shape derivative.
struct NodeSpeeds {
    /// per node: arc-length weight
    weight: Vec<f64>,
    /// per node and parameter (z_A, θA, k₀, k₁, k₂): ∂y/∂θ · n
    speed: Vec<[f64; 5]>,
}

/// Index of a section's parameters: θA, k₀, k₁, k₂, z_A, ρ.
const THETA: usize = 0;
const K2: usize = 3;
const ZA: usize = 4;
const RHO: usize = 5;
const NP: usize = 6;

/// The rms residual (over the interface's band, as a fraction of the bulk indicator) above
/// which a section is not described by the Young–Laplace model: lattice droplets read
/// 0.04–0.07 from discretisation alone, rectangular blocks 0.14–0.36.
pub const MISFIT_LIMIT: f64 = 0.10;

/// Weighted rounds of a robust fit at most, the iterations of each round after the first,
/// and the change of θA (rad) and of k₀ (relative) below which the reweighting has settled.
const ROBUST_ROUNDS: usize = 12;
const ROBUST_ITERATIONS: usize = 8;
const ROBUST_TOLERANCE: f64 = 2e-4;

/// A fit has converged when a step moves θA by less than this (rad; 0.0006°).
const ANGLE_TOLERANCE: f64 = 1e-5;

/// The largest fraction of the interface's band a robust Young–Laplace fit may leave out
/// before the section counts as beyond that model.
const OUTLIER_LIMIT: f64 = 0.2;

/// The resolution term's factor for a section fitted with the quadratic term (its angles
/// scatter 2.6 times as much on lattice droplets at 15 spacings).
const QUADRATIC_SIGMA: f64 = 2.6;

/// Particles whose nearest-neighbour distances give the spacing Δ (a strided sample).
const SPACING_SAMPLE: usize = 600;

/// Node spacing of the traced curve (Δ): the polygon's chords cut a curve of radius 10 Δ by
/// κ ℓ²/8 = 0.008 Δ, far below what the data resolve.
const NODE_SPACING: f64 = 0.8;

/// Curve sampling of a fit: `intervals` nodes, `step` for the return search, `max_length`,
/// and the length ℓ of the curvature's height variable.
#[derive(Clone, Copy, Debug)]
struct Sampling {
    intervals: usize,
    step: f64,
    max_length: f64,
    ell: f64,
}

fn profile_at(params: &[f64; NP], s: &Sampling) -> Profile {
    Profile {
        wall_x: 0.0,
        z_a: params[ZA],
        theta_a: params[THETA],
        k: [params[1], params[2], params[3]],
        ell: s.ell,
    }
}

/// Trace the section's curve and, with `speeds` (the shape parameters to differentiate, of
/// θA, k₀, k₁, k₂), the nodes' normal speeds.
fn trace_shape(
    params: &[f64; NP],
    s: &Sampling,
    speeds: Option<&[bool; 4]>,
) -> Option<(Traced, Option<NodeSpeeds>)> {
    let traced = profile_at(params, s)
        .trace(s.intervals, s.step, s.max_length)
        .ok()?;
    let Some(which) = speeds else {
        return Some((traced, None));
    };
    let nodes = &traced.nodes;
    let n = nodes.len();
    let seg = |i: usize, j: usize| {
        ((nodes[j][0] - nodes[i][0]).powi(2) + (nodes[j][1] - nodes[i][1]).powi(2)).sqrt()
    };
    let mut normal = vec![[0.0; 2]; n];
    let mut weight = vec![0.0; n];
    for k in 0..n {
        let (a, b) = (nodes[k.saturating_sub(1)], nodes[(k + 1).min(n - 1)]);
        let t = [b[0] - a[0], b[1] - a[1]];
        let tl = (t[0] * t[0] + t[1] * t[1]).sqrt().max(1e-300);
        normal[k] = [t[1] / tl, -t[0] / tl];
        weight[k] = 0.5
            * (if k > 0 { seg(k - 1, k) } else { 0.0 }
                + if k + 1 < n { seg(k, k + 1) } else { 0.0 });
    }
    let mut speed = vec![[0.0; 5]; n];
    for (k, sp) in speed.iter_mut().enumerate() {
        sp[0] = normal[k][1]; // a translation along the wall
    }
    for j in (0..4).filter(|&j| which[j]) {
        let h = if j == THETA {
            1e-6
        } else {
            1e-6 * (params[1].abs() + 1e-3)
        };
        let mut up = *params;
        up[j] += h;
        let tu = profile_at(&up, s)
            .trace(s.intervals, s.step, s.max_length)
            .ok()?;
        for k in 0..n {
            let v = [
                (tu.nodes[k][0] - nodes[k][0]) / h,
                (tu.nodes[k][1] - nodes[k][1]) / h,
            ];
            speed[k][j + 1] = v[0] * normal[k][0] + v[1] * normal[k][1];
        }
    }
    Some((traced, Some(NodeSpeeds { weight, speed })))
}

/// φ_model (and with `speeds` its Jacobian) of one frame whose curve is `curve` (local units).
fn frame_model(
    field: &Field,
    curve: &[[f64; 2]],
    kern: &PlaneKernel,
    speeds: Option<&NodeSpeeds>,
    phi: &mut Vec<f64>,
    jac: &mut Vec<[f64; 5]>,
) {
    let s = kern.support();
    let np = field.nx * field.nz;
    phi.clear();
    phi.resize(np, 0.0);
    let outline = Outline::new(curve);
    let lp = &outline.loop_pts;
    let m = lp.len();
    // winding number, row by row
    let mut xs: Vec<f64> = Vec::new();
    for k in 0..field.nz {
        let z = field.z0 + k as f64 * field.g;
        xs.clear();
        for e in 0..m {
            let (a, b) = (lp[e], lp[(e + 1) % m]);
            if (a[1] <= z) != (b[1] <= z) {
                xs.push(a[0] + (z - a[1]) / (b[1] - a[1]) * (b[0] - a[0]));
            }
        }
        xs.sort_by(f64::total_cmp);
        let mut ptr = 0;
        for i in 0..field.nx {
            let x = i as f64 * field.g;
            while ptr < xs.len() && xs[ptr] <= x {
                ptr += 1;
            }
            if (xs.len() - ptr) % 2 == 1 {
                phi[k * field.nx + i] = 1.0;
            }
        }
    }
    // the edges within the support: ∫ F(r)/r² (y − p)·n dl − F∞ × subtended angle
    let finf = kern.f_inf();
    let gq = 0.5 / 3f64.sqrt();
    let range = |lo: f64, hi: f64, origin: f64, n: usize| {
        let a = ((lo - origin) / field.g).ceil().max(0.0) as usize;
        let b = ((hi - origin) / field.g).floor();
        if b < 0.0 {
            (1, 0)
        } else {
            (a, (b as usize).min(n - 1))
        }
    };
    for e in 0..m {
        let (a, b) = (lp[e], lp[(e + 1) % m]);
        if a[0].max(b[0]) < -s {
            continue;
        }
        let ex = [b[0] - a[0], b[1] - a[1]];
        let len = (ex[0] * ex[0] + ex[1] * ex[1]).sqrt();
        if len == 0.0 {
            continue;
        }
        let t = [ex[0] / len, ex[1] / len];
        let nrm = [t[1], -t[0]];
        let (i0, i1) = range(a[0].min(b[0]) - s, a[0].max(b[0]) + s, 0.0, field.nx);
        let (k0, k1) = range(a[1].min(b[1]) - s, a[1].max(b[1]) + s, field.z0, field.nz);
        let g1 = [a[0] + (0.5 - gq) * ex[0], a[1] + (0.5 - gq) * ex[1]];
        let g2 = [a[0] + (0.5 + gq) * ex[0], a[1] + (0.5 + gq) * ex[1]];
        for k in k0..=k1 {
            let pz = field.z0 + k as f64 * field.g;
            for i in i0..=i1 {
                let px = i as f64 * field.g;
                let (ax, az) = (a[0] - px, a[1] - pz);
                let along = -(ax * t[0] + az * t[1]);
                let c = along.clamp(0.0, len);
                let (cx, cz) = (ax + c * t[0], az + c * t[1]);
                if cx * cx + cz * cz >= s * s {
                    continue;
                }
                let (bx, bz) = (b[0] - px, b[1] - pz);
                let d = ax * nrm[0] + az * nrm[1];
                let r1 = ((g1[0] - px).powi(2) + (g1[1] - pz).powi(2)).sqrt();
                let r2 = ((g2[0] - px).powi(2) + (g2[1] - pz).powi(2)).sqrt();
                let integral = 0.5 * len * (kern.f_over_r2(r1) + kern.f_over_r2(r2));
                let angle = fast_atan2(ax * bz - az * bx, ax * bx + az * bz);
                phi[k * field.nx + i] += d * integral - finf * angle;
            }
        }
    }
    let Some(sp) = speeds else {
        return;
    };
    jac.clear();
    jac.resize(np, [0.0; 5]);
    for (k, y) in curve.iter().enumerate() {
        let w = sp.weight[k];
        let c = sp.speed[k];
        for mirror in [false, true] {
            if mirror && y[0] >= s {
                continue;
            }
            let yx = if mirror { -y[0] } else { y[0] };
            let (i0, i1) = range(yx - s, yx + s, 0.0, field.nx);
            let (k0, k1) = range(y[1] - s, y[1] + s, field.z0, field.nz);
            for kk in k0..=k1 {
                let pz = field.z0 + kk as f64 * field.g;
                for i in i0..=i1 {
                    let px = i as f64 * field.g;
                    let r = ((yx - px).powi(2) + (y[1] - pz).powi(2)).sqrt();
                    if r >= s {
                        continue;
                    }
                    let f = kern.w(r) * w;
                    let out = &mut jac[kk * field.nx + i];
                    for j in 0..5 {
                        out[j] += f * c[j];
                    }
                }
            }
        }
    }
}

/// The symmetric circular cap (angle θ) of chord `chord` and area `area`: θ by bisection on the
/// segment area R²(θ − sin θ cos θ), R = chord/(2 sin θ).
fn cap_angle(chord: f64, area: f64) -> f64 {
    let seg = |t: f64| (0.5 * chord / t.sin()).powi(2) * (t - t.sin() * t.cos());
    let (mut lo, mut hi) = (0.05, std::f64::consts::PI - 0.05);
    if area <= seg(lo) {
        return lo;
    }
    if area >= seg(hi) {
        return hi;
    }
    for _ in 0..60 {
        let m = 0.5 * (lo + hi);
        if seg(m) < area {
            lo = m;
        } else {
            hi = m;
        }
    }
    0.5 * (lo + hi)
}

/// Shortest extent along the wall (Δ) of a run of one-particle-thick wall-layer particles
/// that counts as a film: a wedge's own one-layer zone is about 1.5 Δ / tan θ long (3.7 Δ on
/// a 30° spherical cap of 15 spacings), so only wedges below about 17° would be taken for
/// one. A shorter film leaves the model's misfit high and is left to the robust fit.
const FILM_LENGTH: f64 = 5.0;

/// The film of a section: at each end of the wall contact, the run of one-particle-thick
/// (`single`) wall-layer particles with gaps of at most 1.5 Δ, if it spans at least
/// [`FILM_LENGTH`] along the wall.
fn film_ends(layer: &[WallParticle], single: &[bool]) -> Vec<usize> {
    let mut out = Vec::new();
    for order in [
        (0..layer.len()).rev().collect::<Vec<_>>(),
        (0..layer.len()).collect::<Vec<_>>(),
    ] {
        let mut run: Vec<usize> = Vec::new();
        for k in order {
            let gap = run
                .last()
                .is_some_and(|&l| (layer[l].z - layer[k].z).abs() > 1.5);
            if !single[k] || gap {
                break;
            }
            run.push(k);
        }
        if let (Some(&a), Some(&b)) = (run.first(), run.last())
            && (layer[a].z - layer[b].z).abs() >= FILM_LENGTH
        {
            out.extend(run);
        }
    }
    out
}

/// The first-layer particles that continue along the wall beyond the contact heights (above
/// `z_hi`, below `z_lo`) with gaps of at most 1.5 Δ: indices into `layer`, the film above and
/// the film below.
fn film_runs(layer: &[WallParticle], z_lo: f64, z_hi: f64) -> (Vec<usize>, Vec<usize>) {
    let mut above = Vec::new();
    let mut top = z_hi;
    for (k, p) in layer.iter().enumerate().filter(|(_, p)| p.z > z_hi) {
        if p.z - top > 1.5 {
            break;
        }
        top = p.z;
        above.push(k);
    }
    let mut below = Vec::new();
    let mut bottom = z_lo;
    for (k, p) in layer.iter().enumerate().rev().filter(|(_, p)| p.z < z_lo) {
        if bottom - p.z > 1.5 {
            break;
        }
        bottom = p.z;
        below.push(k);
    }
    (above, below)
}

/// Extent of a one-particle film beyond the contact heights (Δ): from the contact point to
/// half a spacing beyond the run's last particle ([`film_runs`]), 0 for none.
fn film(layer: &[WallParticle], z_lo: f64, z_hi: f64) -> (f64, f64) {
    let (above, below) = film_runs(layer, z_lo, z_hi);
    let top = above.last().map_or(z_hi, |&k| layer[k].z);
    let bottom = below.last().map_or(z_lo, |&k| layer[k].z);
    (
        if top > z_hi + 0.5 {
            top + 0.5 - z_hi
        } else {
            0.0
        },
        if bottom < z_lo - 0.5 {
            z_lo - bottom + 0.5
        } else {
            0.0
        },
    )
}

/// One section's least-squares problem.
struct Problem<'a> {
    field: &'a Field,
    kern: &'a PlaneKernel,
    sampling: Sampling,
    /// per grid point weights of a robust fit (None: all 1)
    weights: Option<&'a [f64]>,
}

/// The model at one parameter vector.
struct Model {
    traced: Traced,
    phi: Vec<f64>,
    jac: Vec<[f64; 5]>,
}

impl Model {
    /// Whether grid point `i` is in the interface's band, where the model is between 2 % and
    /// 98 %.
    fn in_band(&self, i: usize) -> bool {
        self.phi[i] > 0.02 && self.phi[i] < 0.98
    }

    /// Grid points in the interface's band.
    fn band(&self) -> usize {
        (0..self.phi.len()).filter(|&i| self.in_band(i)).count()
    }
}

/// Tukey's biweights of the residuals `data − ρ model`: (1 − (r/c)²)² within c = 4.685 robust
/// standard deviations (1.4826 × the median absolute residual in the interface's band), 0
/// beyond. None without a band.
fn biweights(data: &[f64], model: &Model, rho: f64) -> Option<Vec<f64>> {
    let residual: Vec<f64> = data
        .iter()
        .zip(&model.phi)
        .map(|(d, m)| d - rho * m)
        .collect();
    let mut abs: Vec<f64> = (0..residual.len())
        .filter(|&i| model.in_band(i))
        .map(|i| residual[i].abs())
        .collect();
    if abs.is_empty() {
        return None;
    }
    abs.sort_by(f64::total_cmp);
    let c = 4.685 * (1.4826 * abs[abs.len() / 2]).max(1e-12);
    Some(
        residual
            .iter()
            .map(|r| {
                let u = r / c;
                if u.abs() < 1.0 {
                    (1.0 - u * u).powi(2)
                } else {
                    0.0
                }
            })
            .collect(),
    )
}

impl Problem<'_> {
    /// The model at `params` (with the Jacobian for the free shape parameters `free`), or
    /// None when the curve has no droplet shape.
    fn model(&self, params: &[f64; NP], free: Option<&[bool; NP]>) -> Option<Model> {
        let which = free.map(|f| [f[0], f[1], f[2], f[3]]);
        let (traced, speeds) = trace_shape(params, &self.sampling, which.as_ref())?;
        let (mut phi, mut jac) = (Vec::new(), Vec::new());
        frame_model(
            self.field,
            &traced.nodes,
            self.kern,
            speeds.as_ref(),
            &mut phi,
            &mut jac,
        );
        Some(Model { traced, phi, jac })
    }

    /// Sum of squared residuals of `data` against `model`.
    fn cost(&self, params: &[f64; NP], model: &Model, data: &[f64]) -> f64 {
        let rho = params[RHO];
        let r2 = data
            .iter()
            .zip(&model.phi)
            .map(|(d, m)| (d - rho * m).powi(2));
        match self.weights {
            None => r2.sum(),
            Some(w) => r2.zip(w).map(|(r, w)| r * w).sum(),
        }
    }

    /// Normal equations JᵀJ and Jᵀr of the residuals r = data − ρ φ_model.
    fn normal_equations(
        &self,
        params: &[f64; NP],
        model: &Model,
        data: &[f64],
    ) -> ([[f64; NP]; NP], [f64; NP]) {
        let rho = params[RHO];
        let mut a = [[0.0; NP]; NP];
        let mut b = [0.0; NP];
        for (i, ((d, m), jm)) in data.iter().zip(&model.phi).zip(&model.jac).enumerate() {
            let w = self.weights.map_or(1.0, |w| w[i]);
            if (*m == 0.0 && *d == 0.0) || w == 0.0 {
                continue;
            }
            let r = d - rho * m;
            // columns θA, k₀, k₁, k₂, z_A, ρ
            let row = [
                -rho * jm[1],
                -rho * jm[2],
                -rho * jm[3],
                -rho * jm[4],
                -rho * jm[0],
                -m,
            ];
            for p in 0..NP {
                b[p] += w * row[p] * r;
                for q in p..NP {
                    a[p][q] += w * row[p] * row[q];
                }
            }
        }
        // the lower triangle mirrors the upper
        for p in 1..NP {
            let (upper, lower) = a.split_at_mut(p);
            for (q, row) in upper.iter().enumerate() {
                lower[0][q] = row[p];
            }
        }
        (a, b)
    }

    /// Levenberg–Marquardt over the parameters with `free[j]`, from `params`: the model at
    /// the end, its cost and the iterations taken.
    fn fit(
        &self,
        params: &mut [f64; NP],
        free: &[bool; NP],
        data: &[f64],
        max_iter: usize,
    ) -> Option<(Model, f64, usize)> {
        let mut model = self.model(params, Some(free))?;
        let mut cost = self.cost(params, &model, data);
        let idx: Vec<usize> = (0..NP).filter(|&j| free[j]).collect();
        let mut lambda = 1e-3;
        let mut iters = 0;
        for _ in 0..max_iter {
            iters += 1;
            let (a, b) = self.normal_equations(params, &model, data);
            let af = DMatrix::from_fn(idx.len(), idx.len(), |p, q| a[idx[p]][idx[q]]);
            let bf = DVector::from_fn(idx.len(), |p, _| b[idx[p]]);
            let mut accepted = false;
            for _ in 0..12 {
                let mut damped = af.clone();
                for p in 0..idx.len() {
                    damped[(p, p)] += lambda * af[(p, p)].max(1e-12);
                }
                let Some(step) = damped.cholesky().map(|c| c.solve(&(-&bf))) else {
                    lambda *= 4.0;
                    continue;
                };
                let mut trial = *params;
                for (p, &j) in idx.iter().enumerate() {
                    trial[j] += step[p];
                }
                if let Some(tm) = self.model(&trial, Some(free)) {
                    let tc = self.cost(&trial, &tm, data);
                    if tc.is_finite() && tc < cost {
                        // converged when the cost and the angle barely move
                        let small = (cost - tc) <= 1e-7 * cost
                            || (trial[THETA] - params[THETA]).abs() < ANGLE_TOLERANCE;
                        *params = trial;
                        model = tm;
                        cost = tc;
                        lambda = (lambda / 3.0).max(1e-9);
                        accepted = true;
                        if small {
                            return Some((model, cost, iters));
                        }
                        break;
                    }
                }
                lambda *= 4.0;
            }
            if !accepted {
                break;
            }
        }
        Some((model, cost, iters))
    }
}

/// First guess of one section: the indicator's bulk level, the contact heights where the
/// wall column crosses half of it, and the area inside the half level.
fn first_guess(field: &Field) -> Option<(f64, f64, f64, f64)> {
    let max = field.phi.iter().cloned().fold(0.0, f64::max);
    if max <= 0.0 {
        return None;
    }
    let mut upper: Vec<f64> = field
        .phi
        .iter()
        .cloned()
        .filter(|&v| v > 0.5 * max)
        .collect();
    upper.sort_by(f64::total_cmp);
    let bulk = upper[upper.len() / 2];
    let half = 0.5 * bulk;
    let col: Vec<f64> = (0..field.nz).map(|k| field.phi[k * field.nx]).collect();
    let z = |k: usize| field.z0 + k as f64 * field.g;
    let mut lo = None;
    let mut hi = None;
    for k in 0..field.nz.saturating_sub(1) {
        if col[k] < half && col[k + 1] >= half && lo.is_none() {
            lo = Some(z(k) + field.g * (half - col[k]) / (col[k + 1] - col[k]));
        }
        if col[k] >= half && col[k + 1] < half {
            hi = Some(z(k) + field.g * (col[k] - half) / (col[k] - col[k + 1]));
        }
    }
    let (lo, hi) = (lo?, hi?);
    if hi <= lo {
        return None;
    }
    let inside = field.phi.iter().filter(|&&v| v > half).count() as f64;
    // points on the wall column stand for half a cell
    let wall = col.iter().filter(|&&v| v > half).count() as f64;
    let area = (inside - 0.5 * wall) * field.g * field.g;
    Some((bulk, lo, hi, area))
}

/// The fits of a frame's sections, from which the next frame's start (see
/// [`DropShape::read_warm`]).
#[derive(Clone, Debug)]
pub struct Warm {
    fits: Vec<(f64, Fit)>,
}

/// What the reading keeps of a frame's mid-plane section.
struct MidPlane {
    fit: Fit,
    /// film above and below (Δ)
    film: (f64, f64),
    /// rms residual over the bulk level
    misfit: f64,
    /// bootstrap standard deviations of θA and θR (rad)
    spread: Option<(f64, f64)>,
}

/// Indices of at most `max` of `n` frames, evenly spaced, the first and the last included.
fn pick_frames(n: usize, max: usize) -> Vec<usize> {
    let k = max.clamp(1, n.max(1));
    if k >= n {
        return (0..n).collect();
    }
    if k == 1 {
        return vec![n - 1];
    }
    (0..k)
        .map(|i| (i * (n - 1) + (k - 1) / 2) / (k - 1))
        .collect()
}

/// A fitted section in local units.
#[derive(Clone, Debug)]
struct Fit {
    params: [f64; NP],
    sampling: Sampling,
    traced: Traced,
    cost: f64,
    /// grid points in the interface's band (weighted in a robust fit)
    band: f64,
    /// fraction of the band a robust fit left out (0 for a plain fit)
    outliers: f64,
    /// |θA|, |θR| differences (rad) to the plain Young–Laplace fit when that was rejected
    form: [f64; 2],
    /// the misfit and the parameters of the plain Young–Laplace fit of the section (the
    /// fit's own when it is that fit): where the next frame's plain fit starts
    plain_misfit: f64,
    plain_params: [f64; NP],
    iterations: usize,
}

impl Fit {
    fn theta_a(&self) -> f64 {
        self.params[THETA]
    }

    fn theta_r(&self) -> f64 {
        self.traced.theta_r
    }

    /// Whether the quadratic curvature term was fitted.
    fn quadratic(&self) -> bool {
        self.params[K2] != 0.0
    }

    /// The rms residual over the interface's band as a fraction of the bulk level.
    fn misfit(&self) -> f64 {
        (self.cost / self.band.max(1.0)).sqrt() / self.params[RHO].abs().max(1e-300)
    }
}

impl DropShape {
    fn free(&self, quadratic: bool) -> [bool; NP] {
        [true, true, true, quadratic, true, true]
    }

    /// Fit one section: from `from` (a neighbouring section's fit) when given, else from the
    /// first guess through the circle. The Young–Laplace model by least squares on the
    /// indicator without the film's particles ([`film_ends`]); refitted robustly when the misfit shows the model does not describe the section
    /// (above [`MISFIT_LIMIT`]; a lattice droplet's misfit from discretisation alone is
    /// 0.04–0.07); and with the quadratic term when even the robust fit misses or leaves out
    /// more than [`OUTLIER_LIMIT`] of the band (or `quadratic` is set).
    fn fit_section(
        &self,
        field: &Field,
        kern: &PlaneKernel,
        from: Option<&Fit>,
    ) -> Result<Fit, MeasureError> {
        // a film is no part of the bulk's profile: out of the data
        let cleaned = (!field.film.is_empty()).then(|| field.without(&field.film));
        let field = cleaned.as_ref().unwrap_or(field);
        let linear = self.fit_linear(field, kern, from)?;
        if !self.quadratic && linear.misfit() <= MISFIT_LIMIT {
            return Ok(linear);
        }
        let plain = linear.misfit();
        // the plain fit's angles stay as the other answer the data allowed
        let against_plain = |mut f: Fit| {
            f.form = [
                (f.theta_a() - linear.theta_a()).abs(),
                (f.theta_r() - linear.theta_r()).abs(),
            ];
            f.plain_misfit = plain;
            f.plain_params = linear.params;
            f
        };
        // from the neighbour's robust fit when it had one
        let start = from
            .filter(|f| f.outliers > 0.0 && !f.quadratic())
            .unwrap_or(&linear);
        let robust = self
            .fit_from(field, kern, start.params, start.sampling, 40, false, true)
            .unwrap_or_else(|_| linear.clone());
        if !self.quadratic && robust.misfit() <= MISFIT_LIMIT && robust.outliers <= OUTLIER_LIMIT {
            return Ok(against_plain(robust));
        }
        let start = from.filter(|f| f.quadratic()).unwrap_or(&robust);
        match self.fit_from(field, kern, start.params, start.sampling, 80, true, true) {
            Ok(q) => Ok(against_plain(q)),
            Err(_) => Ok(against_plain(robust)),
        }
    }

    /// The section's fit without the quadratic term.
    fn fit_linear(
        &self,
        field: &Field,
        kern: &PlaneKernel,
        from: Option<&Fit>,
    ) -> Result<Fit, MeasureError> {
        // a warm start is kept unless it misses the data clearly more than its origin's plain
        // fit did (a jump to another minimum)
        if let Some(f) = from
            && let Ok(fit) =
                self.fit_from(field, kern, f.plain_params, f.sampling, 40, false, false)
            && fit.misfit() <= 1.25 * f.plain_misfit.max(MISFIT_LIMIT)
        {
            return Ok(fit);
        }
        let fail = |why: &str| MeasureError::ProfileFailed(why.to_string());
        let (bulk, lo, hi, area) =
            first_guess(field).ok_or_else(|| fail("the indicator does not meet the wall"))?;
        let chord = hi - lo;
        let theta = cap_angle(chord, area.max(1e-3));
        let k0 = 2.0 * theta.sin() / chord;
        let length = 2.0 * theta / k0;
        let sampling = Sampling {
            intervals: ((length / NODE_SPACING).ceil() as usize).max(16),
            step: 0.5,
            max_length: 4.0 * length + 20.0,
            ell: chord.max(1.0),
        };
        let mut params = [theta, k0, 0.0, 0.0, lo, bulk];
        let problem = Problem {
            field,
            kern,
            sampling,
            weights: None,
        };
        // the circle first
        let mut circle = self.free(false);
        circle[2] = false;
        let (_, _, it) = problem
            .fit(&mut params, &circle, &field.phi, 60)
            .ok_or_else(|| fail("the first guess has no droplet shape"))?;
        let mut fit = self.fit_from(field, kern, params, sampling, 80, false, false)?;
        fit.iterations += it;
        Ok(fit)
    }

    /// Levenberg–Marquardt from `params`; with `robust`, iteratively reweighted: grid points
    /// whose residual is beyond 4.685 robust standard deviations (Tukey's biweight; the
    /// scale from the median absolute residual in the interface's band) stop counting, so a
    /// film or a shoulder the model does not describe does not pull the profile.
    #[allow(clippy::too_many_arguments)]
    fn fit_from(
        &self,
        field: &Field,
        kern: &PlaneKernel,
        mut params: [f64; NP],
        sampling: Sampling,
        max_iter: usize,
        quadratic: bool,
        robust: bool,
    ) -> Result<Fit, MeasureError> {
        if !quadratic {
            params[K2] = 0.0;
        }
        let fail = || MeasureError::ProfileFailed("the profile could not be fitted".into());
        let free = self.free(quadratic);
        let plain = Problem {
            field,
            kern,
            sampling,
            weights: None,
        };
        // a robust fit starts from the biweights of the residuals at its starting point (the
        // plain fit is the unweighted round)
        let mut weights: Option<Vec<f64>> = if robust {
            let m = plain.model(&params, None).ok_or_else(fail)?;
            Some(biweights(&field.phi, &m, params[RHO]).ok_or_else(fail)?)
        } else {
            None
        };
        let mut iterations = 0;
        let rounds = if robust { ROBUST_ROUNDS } else { 1 };
        for round in 0..rounds {
            let problem = Problem {
                weights: weights.as_deref(),
                ..plain
            };
            let before = (params[THETA], profile_at(&params, &sampling).k);
            let iter = if round == 0 {
                max_iter
            } else {
                max_iter.min(ROBUST_ITERATIONS)
            };
            let (model, cost, it) = problem
                .fit(&mut params, &free, &field.phi, iter)
                .ok_or_else(fail)?;
            iterations += it;
            // reweighted until the angles stand still: the fixed point, wherever it started
            let settled = (params[THETA] - before.0).abs() < ROBUST_TOLERANCE
                && (params[1] - before.1[0]).abs() < ROBUST_TOLERANCE * params[1].abs().max(1e-3);
            if robust && !settled && round + 1 < rounds {
                weights = Some(biweights(&field.phi, &model, params[RHO]).ok_or_else(fail)?);
                continue;
            }
            let (band, outliers) = match &weights {
                None => (model.band() as f64, 0.0),
                Some(w) => {
                    let b: Vec<usize> = (0..w.len()).filter(|&i| model.in_band(i)).collect();
                    let kept: f64 = b.iter().map(|&i| w[i]).sum();
                    let out = b.iter().filter(|&&i| w[i] == 0.0).count() as f64;
                    (kept, out / b.len().max(1) as f64)
                }
            };
            let own = (cost / band.max(1.0)).sqrt() / params[RHO].abs().max(1e-300);
            return Ok(Fit {
                params,
                sampling,
                band: band.max(1.0),
                outliers,
                form: [0.0; 2],
                plain_misfit: own,
                plain_params: params,
                traced: model.traced,
                cost,
                iterations,
            });
        }
        Err(fail())
    }

    /// Bootstrap standard deviations of θA and θR (rad) of one section: refits under Poisson
    /// weights of the particles, from the section's fit.
    fn bootstrap_spread(
        &self,
        field: &Field,
        kern: &PlaneKernel,
        fit: &Fit,
        rng: &mut crate::rng::SplitMix64,
    ) -> Option<(f64, f64)> {
        let mut a = Vec::new();
        let mut r = Vec::new();
        for _ in 0..self.bootstrap {
            let w: Vec<f64> = (0..field.n_particles).map(|_| rng.poisson1()).collect();
            let mut replica = field.clone();
            replica.phi = field.reweighted(&w);
            let robust = fit.outliers > 0.0;
            if let Ok(f) = self.fit_from(
                &replica,
                kern,
                fit.params,
                fit.sampling,
                12,
                fit.quadratic(),
                robust,
            ) {
                a.push(f.theta_a());
                r.push(f.theta_r());
            }
        }
        let sd = |v: &[f64]| {
            crate::stats::mean_and_variance(v.iter().copied()).map(|(_, var)| var.sqrt())
        };
        Some((sd(&a)?, sd(&r)?))
    }

    /// The lateral offsets (Δ) of a 3D frame's sections beside the mid-plane, for a contact
    /// length of `spacings` Δ: ±1, ±2, … out to `reach` of the contact length, at most
    /// `planes` either side, outwards alternately (each warm-started from its inner neighbour).
    fn plane_offsets(&self, spacings: f64) -> Vec<f64> {
        let reach = ((self.reach * spacings).round().max(1.0) as usize).min(self.planes);
        (1..=reach).flat_map(|j| [j as f64, -(j as f64)]).collect()
    }

    /// Read the angles of `frames` (fluid positions in metres: one frame, or the frames of an
    /// averaging window).
    pub fn read<const D: usize>(&self, frames: &[&[[f64; D]]]) -> Result<Angles, MeasureError> {
        self.read_warm(frames, &mut None)
    }

    /// [`Self::read`], each section starting from the same section's fit in `warm` (the last
    /// frame read) when there is one, and leaving this reading's last frame in `warm`.
    pub fn read_warm<const D: usize>(
        &self,
        frames: &[&[[f64; D]]],
        warm: &mut Option<Warm>,
    ) -> Result<Angles, MeasureError> {
        let first = frames.first().ok_or(MeasureError::TooFewParticles(0))?;
        for f in frames {
            if f.len() < 20 {
                return Err(MeasureError::TooFewParticles(f.len()));
            }
        }
        let delta = super::spacing_sampled(first, SPACING_SAMPLE);
        let xw = self.wall_x;
        for f in frames {
            if !f.iter().any(|p| p[0] - xw < 1.5 * delta) {
                return Err(MeasureError::NoWallContact(xw));
            }
        }
        let picked = pick_frames(frames.len(), self.max_frames);
        let kern = PlaneKernel::shared(D, self.smoothing);
        let mut rng = crate::rng::SplitMix64::new(self.seed);
        let mut sections: Vec<Fit> = Vec::new();
        let mut mid: Vec<MidPlane> = Vec::new();
        let mut first_error = None;
        for &fi in &picked {
            let frame = Frame::new(frames[fi], xw, delta, self.smoothing);
            // each section starts from the same section of the last frame read, else from its
            // inner neighbour (the mid-plane: cold)
            let mut inner: Vec<(f64, Fit)> = Vec::new();
            let mut offsets = vec![0.0];
            let mut next = 0;
            while next < offsets.len() {
                let y = offsets[next];
                next += 1;
                let boot = y == 0.0 && self.bootstrap > 0;
                let field = frame.section(y, self.grid, boot);
                let neighbour = y - y.signum();
                let previous = warm
                    .as_ref()
                    .and_then(|w| w.fits.iter().find(|(o, _)| *o == y).map(|(_, f)| f));
                let from = previous.or_else(|| {
                    inner
                        .iter()
                        .find(|(o, _)| y != 0.0 && *o == neighbour)
                        .map(|(_, f)| f)
                });
                match self.fit_section(&field, &kern, from) {
                    Ok(fit) => {
                        if y == 0.0 {
                            let spread = if boot {
                                self.bootstrap_spread(&field, &kern, &fit, &mut rng)
                            } else {
                                None
                            };
                            mid.push(MidPlane {
                                film: film(&field.wall_layer, fit.params[ZA], fit.traced.z_r),
                                misfit: fit.misfit(),
                                spread,
                                fit: fit.clone(),
                            });
                        }
                        if y == 0.0 && D == 3 {
                            offsets.extend(self.plane_offsets(fit.traced.z_r - fit.params[ZA]));
                        }
                        inner.push((y, fit.clone()));
                        sections.push(fit);
                    }
                    Err(e) => {
                        first_error.get_or_insert(e);
                    }
                }
            }
            if !inner.is_empty() {
                *warm = Some(Warm { fits: inner });
            }
        }
        if mid.is_empty() {
            return Err(first_error.unwrap_or(MeasureError::TooFewParticles(0)));
        }
        let n = sections.len() as f64;
        let mean = |f: &dyn Fn(&Fit) -> f64| sections.iter().map(f).sum::<f64>() / n;
        let (theta_a, theta_r) = (mean(&|f| f.theta_a()), mean(&|f| f.theta_r()));
        let nm = mid.len() as f64;
        let mean_mid = |f: &dyn Fn(&MidPlane) -> f64| mid.iter().map(f).sum::<f64>() / nm;
        let za = mean_mid(&|m| m.fit.params[ZA]);
        let zr = mean_mid(&|m| m.fit.traced.z_r);
        let spacings = zr - za;
        // the uncertainty: the resolution term over the independent sections (a frame's
        // off-centre planes count a third each: their errors correlate with the mid-plane's),
        // the sections' scatter about their mean, and the mid-planes' bootstrap spread
        let independent = nm + (n - nm) / 3.0;
        let quadratic = sections.iter().filter(|f| f.quadratic()).count();
        let factor = 1.0 + (QUADRATIC_SIGMA - 1.0) * quadratic as f64 / n;
        let res = factor * resolution_sigma_deg(spacings).to_radians() / independent.sqrt();
        let scatter = |f: &dyn Fn(&Fit) -> f64| match sections.len() {
            0 | 1 => 0.0,
            _ => crate::stats::mean_and_variance(sections.iter().map(f))
                .map_or(0.0, |(_, v)| (v / n).sqrt()),
        };
        let boot = |f: &dyn Fn(&(f64, f64)) -> f64| {
            let v: Vec<f64> = mid
                .iter()
                .filter_map(|m| m.spread.as_ref().map(f))
                .collect();
            // the mean of independent frames' spreads, reduced by their number
            match v.len() {
                0 => 0.0,
                k => (v.iter().map(|x| x * x).sum::<f64>() / k as f64 / k as f64).sqrt(),
            }
        };
        // the model-form term: half the mean difference to the rejected plain fits
        let form = |k: usize| 0.5 * sections.iter().map(|f| f.form[k]).sum::<f64>() / n;
        let combine = |sc: f64, bs: f64, fm: f64| {
            (res * res + sc * sc + bs * bs + fm * fm)
                .sqrt()
                .to_degrees()
        };
        let misfit = mean_mid(&|m| m.misfit);
        Ok(Angles {
            receding: ContactAngle {
                deg: theta_r.to_degrees(),
                err_deg: combine(scatter(&|f| f.theta_r()), boot(&|s| s.1), form(1)),
                contact_m: [xw, zr * delta],
                fits: sections.len(),
            },
            advancing: ContactAngle {
                deg: theta_a.to_degrees(),
                err_deg: combine(scatter(&|f| f.theta_a()), boot(&|s| s.0), form(0)),
                contact_m: [xw, za * delta],
                fits: sections.len(),
            },
            contact_length_m: spacings * delta,
            spacing_m: delta,
            n_profile: frames[picked[0]].len(),
            n_surface: sections.len(),
            film_above_m: mean_mid(&|m| m.film.0) * delta,
            film_below_m: mean_mid(&|m| m.film.1) * delta,
            misfit,
            iterations: sections.iter().map(|s| s.iterations).sum(),
            frames: mid.len(),
            quadratic,
            profile_m: mid
                .last()
                .map(|m| {
                    m.fit
                        .traced
                        .nodes
                        .iter()
                        .map(|p| [xw + p[0] * delta, p[1] * delta])
                        .collect()
                })
                .unwrap_or_default(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn square_field(nx: usize, nz: usize, z0: f64, g: f64) -> Field {
        Field {
            nx,
            nz,
            z0,
            g,
            phi: vec![0.0; nx * nz],
            start: Vec::new(),
            terms: Vec::new(),
            n_particles: 0,
            wall_layer: Vec::new(),
            film: Vec::new(),
            dim: 2,
            support: 3.0,
        }
    }

    /// The forward model of a semicircle on the wall (with its mirror: a full disc) equals the
    /// kernel integral over the disc by brute-force quadrature, inside, outside and across the
    /// interface.
    #[test]
    fn the_boundary_integral_is_the_smoothed_indicator_of_the_shape() {
        for dim in [2, 3] {
            let kern = PlaneKernel::new(dim, 3.0);
            let r0 = 6.0;
            let n = 400;
            let curve: Vec<[f64; 2]> = (0..=n)
                .map(|k| {
                    let a = -PI / 2.0 + PI * k as f64 / n as f64;
                    [r0 * a.cos(), r0 * a.sin()]
                })
                .collect();
            let field = square_field(21, 41, -10.0, 0.5);
            let (mut phi, mut jac) = (Vec::new(), Vec::new());
            frame_model(&field, &curve, &kern, None, &mut phi, &mut jac);
            for idx in (0..phi.len()).step_by(7) {
                let p = field.point(idx);
                // brute force: polar quadrature of W̃ around p over the disc
                let mut brute = 0.0;
                let (nr, na) = (300, 720);
                for ir in 0..nr {
                    let r = (ir as f64 + 0.5) * 3.0 / nr as f64;
                    for ia in 0..na {
                        let a = 2.0 * PI * (ia as f64 + 0.5) / na as f64;
                        let (x, z) = (p[0] + r * a.cos(), p[1] + r * a.sin());
                        if x * x + z * z < r0 * r0 {
                            brute += kern.w(r) * r * (3.0 / nr as f64) * (2.0 * PI / na as f64);
                        }
                    }
                }
                assert!(
                    (phi[idx] - brute).abs() < 2e-3,
                    "{dim}D at {p:?}: {} vs {brute}",
                    phi[idx]
                );
            }
        }
    }

    /// The shape derivative agrees with a central difference of the forward model, for every
    /// shape parameter and the translation along the wall.
    #[test]
    fn the_jacobian_is_the_derivative_of_the_forward_model() {
        let kern = PlaneKernel::new(2, 3.0);
        let s = Sampling {
            intervals: 40,
            step: 0.5,
            max_length: 200.0,
            ell: 10.0,
        };
        let params = [1.2, 0.13, -0.03, 0.01, 0.0, 1.0];
        // no grid point on a contact point, where the boundary has a corner
        let field = square_field(40, 60, -12.1, 0.5);
        let all = [true; 4];
        let (t, sp) = trace_shape(&params, &s, Some(&all)).unwrap();
        let (mut phi, mut jac) = (Vec::new(), Vec::new());
        frame_model(&field, &t.nodes, &kern, sp.as_ref(), &mut phi, &mut jac);
        // parameter index, and its column in the Jacobian (z_A first, then θA, k₀, k₁, k₂)
        for (j, col) in [(ZA, 0), (THETA, 1), (1, 2), (2, 3), (K2, 4)] {
            let h = 1e-5;
            let mut up = params;
            up[j] += h;
            let mut dn = params;
            dn[j] -= h;
            let (tu, _) = trace_shape(&up, &s, None).unwrap();
            let (td, _) = trace_shape(&dn, &s, None).unwrap();
            let (mut pu, mut pd, mut dummy) = (Vec::new(), Vec::new(), Vec::new());
            frame_model(&field, &tu.nodes, &kern, None, &mut pu, &mut dummy);
            frame_model(&field, &td.nodes, &kern, None, &mut pd, &mut dummy);
            let scale = jac.iter().map(|x| x[col].abs()).fold(0.0, f64::max);
            let worst = (0..phi.len())
                .map(|i| ((pu[i] - pd[i]) / (2.0 * h) - jac[i][col]).abs())
                .fold(0.0, f64::max);
            assert!(
                worst < 0.03 * scale,
                "parameter {j}: worst {worst} of {scale}"
            );
        }
    }

    #[test]
    fn the_cap_angle_inverts_the_segment_area() {
        for t in [0.3f64, 1.0, std::f64::consts::FRAC_PI_2, 2.2, 2.9] {
            let chord = 10.0;
            let area = (0.5 * chord / t.sin()).powi(2) * (t - t.sin() * t.cos());
            assert!((cap_angle(chord, area) - t).abs() < 1e-9);
        }
    }

    #[test]
    fn a_film_is_measured_from_the_contact_point_along_the_first_layer() {
        let layer = |zs: &[f64]| -> Vec<WallParticle> {
            zs.iter()
                .enumerate()
                .map(|(k, &z)| WallParticle {
                    x: 0.5,
                    dy: 0.0,
                    z,
                    owner: k as u32,
                })
                .collect()
        };
        let l = layer(&[-3.0, 0.0, 1.0, 2.0, 5.2, 6.0, 6.9, 8.0, 12.0]);
        // contact points at 0.5 and 5.5: above, 6.0, 6.9, 8.0 continue (gaps ≤ 1.5)
        let (above, below) = film(&l, 0.5, 5.5);
        assert!((above - 3.0).abs() < 1e-12, "{above}");
        assert_eq!(below, 0.0);
        assert_eq!(film_runs(&l, 0.5, 5.5), (vec![5, 6, 7], vec![1]));
        let (_, below) = film(&layer(&[-1.0, -0.2, 0.3]), 0.5, 5.5);
        assert!((below - 2.0).abs() < 1e-12);
    }

    /// Taking a particle out of a section's indicator is subtracting its kernel terms: the
    /// field of the particles without it, computed afresh.
    #[test]
    fn a_section_without_some_particles_is_their_field_taken_out() {
        let pts: Vec<[f64; 2]> = (0..60)
            .map(|i| [0.5 + (i % 6) as f64, (i / 6) as f64])
            .collect();
        let full = Frame::new(&pts, 0.0, 1.0, 3.0).section(0.0, 0.5, false);
        let gone: Vec<usize> = (0..full.wall_layer.len())
            .filter(|&k| full.wall_layer[k].z > 6.5)
            .collect();
        assert_eq!(gone.len(), 3);
        let kept: Vec<[f64; 2]> = pts
            .iter()
            .filter(|p| !(p[0] < 1.0 && p[1] > 6.5))
            .copied()
            .collect();
        // the same grid: the kept particles span the same box
        let fresh = Frame::new(&kept, 0.0, 1.0, 3.0).section(0.0, 0.5, false);
        let cut = full.without(&gone);
        assert_eq!((fresh.nx, fresh.nz, fresh.z0), (cut.nx, cut.nz, cut.z0));
        for (a, b) in cut.phi.iter().zip(&fresh.phi) {
            assert!((a - b).abs() < 1e-12, "{a} vs {b}");
        }
    }
}

#[cfg(test)]
mod diagnostics6 {
    use super::*;
    use crate::measure::synthetic::YoungLaplace;

    fn compare(name: &str, field: &Field, kern: &PlaneKernel, truth: Option<(f64, f64)>) {
        let lin = DropShape::default();
        let quad = DropShape {
            quadratic: true,
            ..Default::default()
        };
        let a = lin.fit_section(field, kern, None).unwrap();
        let b = quad
            .fit_from(field, kern, a.params, a.sampling, 80, true, false)
            .unwrap();
        let n = field.phi.len() as f64;
        eprintln!(
            "{name}: linear θA {:.1} θR {:.1} cost/n {:.3e} | quadratic θA {:.1} θR {:.1} cost/n {:.3e} k2 {:.4} | drop {:.1}% truth {:?}",
            a.theta_a().to_degrees(),
            a.theta_r().to_degrees(),
            a.cost / n,
            b.theta_a().to_degrees(),
            b.theta_r().to_degrees(),
            b.cost / n,
            b.params[K2],
            100.0 * (1.0 - b.cost / a.cost),
            truth
        );
    }

    #[test]
    #[ignore = "a diagnostic"]
    fn quadratic_term_gain() {
        let kern3 = PlaneKernel::new(3, 3.0);
        let kern2 = PlaneKernel::new(2, 3.0);
        for &(ta, tr) in &crate::measure::accuracy::SHAPES {
            let d = YoungLaplace::solve(ta, tr).unwrap();
            for n in [15.0, 30.0] {
                let pts = d.lattice_2d(n, 0.1, 2);
                let delta = crate::measure::spacing(&pts);
                let f = Frame::new(&pts, 0.0, delta, 3.0).section(0.0, 1.0, false);
                compare(
                    &format!("2D YL {ta}/{tr} n={n}"),
                    &f,
                    &kern2,
                    Some((ta, tr)),
                );
            }
        }
        for f in [
            "/tmp/sph/3d-10/particles_final.csv",
            "/tmp/sph/3d-30/particles_final.csv",
        ] {
            let Ok((_, pts)) = crate::output::read_fluid_positions(std::path::Path::new(f)) else {
                continue;
            };
            let p: Vec<[f64; 3]> = pts.iter().map(|v| [v[0], v[1], v[2]]).collect();
            let delta = crate::measure::spacing(&p);
            let fr = Frame::new(&p, 0.0, delta, 3.0);
            for y in [0.0, 2.0] {
                compare(
                    &format!("{f} y={y}"),
                    &fr.section(y, 1.0, false),
                    &kern3,
                    None,
                );
            }
        }
    }
}
