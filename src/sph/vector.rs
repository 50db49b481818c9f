//! Small fixed-size vector helpers over `[f64; D]`, so the dimension stays a const generic.

/// A point or vector in `D` dimensions.
pub type Vector<const D: usize> = [f64; D];

#[inline(always)]
pub fn sub<const D: usize>(a: &Vector<D>, b: &Vector<D>) -> Vector<D> {
    std::array::from_fn(|k| a[k] - b[k])
}

#[inline(always)]
pub fn dot<const D: usize>(a: &Vector<D>, b: &Vector<D>) -> f64 {
    let mut s = 0.0;
    for k in 0..D {
        s += a[k] * b[k];
    }
    s
}

#[inline(always)]
pub fn norm2<const D: usize>(a: &Vector<D>) -> f64 {
    dot(a, a)
}

/// `a += s * b`
#[inline(always)]
pub fn axpy<const D: usize>(a: &mut Vector<D>, s: f64, b: &Vector<D>) {
    for k in 0..D {
        a[k] += s * b[k];
    }
}

#[inline(always)]
pub fn is_finite<const D: usize>(a: &Vector<D>) -> bool {
    a.iter().all(|x| x.is_finite())
}

/// The axis-aligned bounding box (lowest and highest coordinate on each axis) of a point set;
/// infinite and empty for no points.
pub fn bounds<const D: usize>(pts: &[Vector<D>]) -> (Vector<D>, Vector<D>) {
    let mut lo = [f64::INFINITY; D];
    let mut hi = [f64::NEG_INFINITY; D];
    for p in pts {
        for d in 0..D {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    }
    (lo, hi)
}
