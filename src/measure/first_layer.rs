//! Where the liquid's first layer sits against the wall: the mean distance from the wall's face
//! (x = 0, scene conventions) of the fluid particles nearer than [`LAYER_DEPTH_DX`]·Δx, under
//! the inner half of the drop's footprint, in units of Δx. The wall's pressure push and the
//! adhesion set it together; where it moves with the adhesion, the work of adhesion grows
//! faster than s_fw and the angle law is steeper than Young's (docs/physics.md, finding 14).

/// Particles nearer the face than this (in Δx) form the first layer.
pub const LAYER_DEPTH_DX: f64 = 0.8;

/// Particles nearer the face than this (in Δx) make the footprint.
const FOOTPRINT_DEPTH_DX: f64 = 1.0;

/// The first layer's mean distance from the face in Δx, over the particles of the footprint's
/// inner half (their lateral distance from the footprint's centre below half its radius, which
/// leaves out the contact line's region). None with fewer than three such particles or a
/// position that is not finite.
pub fn first_layer_dx<const D: usize>(pos: &[[f64; D]], dx: f64) -> Option<f64> {
    if D < 2 || dx.is_nan() || dx <= 0.0 || pos.iter().flatten().any(|x| !x.is_finite()) {
        return None;
    }
    // the footprint's particles by their coordinates along the face
    let foot: Vec<&[f64]> = pos
        .iter()
        .filter(|p| p[0] < FOOTPRINT_DEPTH_DX * dx)
        .map(|p| &p[1..])
        .collect();
    if foot.len() < 3 {
        return None;
    }
    let centre: Vec<f64> = (0..D - 1)
        .map(|d| {
            let (lo, hi) = foot
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), q| {
                    (l.min(q[d]), h.max(q[d]))
                });
            0.5 * (lo + hi)
        })
        .collect();
    let dist = |q: &[f64]| -> f64 {
        q.iter()
            .zip(&centre)
            .map(|(a, c)| (a - c) * (a - c))
            .sum::<f64>()
            .sqrt()
    };
    let radius = foot.iter().map(|q| dist(q)).fold(0.0, f64::max);
    let layer: Vec<f64> = pos
        .iter()
        .filter(|p| p[0] < LAYER_DEPTH_DX * dx && dist(&p[1..]) < 0.5 * radius)
        .map(|p| p[0] / dx)
        .collect();
    (layer.len() >= 3).then(|| layer.iter().sum::<f64>() / layer.len() as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A slab of lattice layers at x = (k + s)Δx: the first layer reads s, wherever the slab
    /// lies laterally; a drop off the wall has none.
    #[test]
    fn a_lattice_slab_reads_its_first_layers_offset() {
        let dx = 2e-4;
        for s in [0.45, 0.5, 0.65] {
            let mut pts = Vec::new();
            for i in 0..4 {
                for j in -6..=6 {
                    for l in -6..=6 {
                        pts.push([(i as f64 + s) * dx, 3e-3 + j as f64 * dx, l as f64 * dx]);
                    }
                }
            }
            let got = first_layer_dx(&pts, dx).unwrap();
            assert!((got - s).abs() < 1e-12, "{s}: {got}");
            let off: Vec<[f64; 3]> = pts.iter().map(|p| [p[0] + 2.0 * dx, p[1], p[2]]).collect();
            assert_eq!(first_layer_dx(&off, dx), None);
        }
        // in 2D, a layer at 0.45Δx under a column, with particles only the footprint's edge
        // would hold at 0.3Δx: the inner half leaves them out
        let mut pts: Vec<[f64; 2]> = (0..11)
            .flat_map(|j| (0..5).map(move |i| [(i as f64 + 0.45) * dx, j as f64 * dx]))
            .collect();
        pts.push([0.3 * dx, -dx]);
        pts.push([0.3 * dx, 11.0 * dx]);
        let got = first_layer_dx(&pts, dx).unwrap();
        assert!((got - 0.45).abs() < 1e-12, "{got}");
        pts.push([f64::NAN, 0.0]);
        assert_eq!(first_layer_dx(&pts, dx), None);
    }
}
