//! Fixed-size matrix helpers without index panics: matrices are arrays of
//! rows, products run over iterators.

/// `out += m x` (row by row, columns in order).
#[inline]
pub(crate) fn mul_add<const R: usize, const C: usize>(
    m: &[[f64; C]; R],
    x: &[f64; C],
    out: &mut [f64; R],
) {
    for (o, row) in out.iter_mut().zip(m) {
        let mut acc = *o;
        for (a, b) in row.iter().zip(x) {
            acc += a * b;
        }
        *o = acc;
    }
}

/// `out = m x`.
#[inline]
pub(crate) fn mul<const R: usize, const C: usize>(
    m: &[[f64; C]; R],
    x: &[f64; C],
    out: &mut [f64; R],
) {
    *out = [0.0; R];
    mul_add(m, x, out);
}

/// `out -= m x`.
#[inline]
pub(crate) fn mul_sub<const R: usize, const C: usize>(
    m: &[[f64; C]; R],
    x: &[f64; C],
    out: &mut [f64; R],
) {
    for (o, row) in out.iter_mut().zip(m) {
        let mut acc = 0.0;
        for (a, b) in row.iter().zip(x) {
            acc += a * b;
        }
        *o -= acc;
    }
}

/// Whether every entry is finite.
#[inline]
pub(crate) fn finite<const N: usize>(v: &[f64; N]) -> bool {
    v.iter().all(|x| x.is_finite())
}
