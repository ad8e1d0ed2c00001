//! Fixed-size matrix helpers without index panics: matrices are arrays of
//! rows, products run over iterators.

use crate::real::Real;

/// `out += m x` (row by row, columns in order).
#[inline]
pub(crate) fn mul_add<T: Real, const R: usize, const C: usize>(
    m: &[[T; C]; R],
    x: &[T; C],
    out: &mut [T; R],
) {
    for (o, row) in out.iter_mut().zip(m) {
        let mut acc = *o;
        for (&a, &b) in row.iter().zip(x) {
            acc += a * b;
        }
        *o = acc;
    }
}

/// `out = m x`.
#[inline]
pub(crate) fn mul<T: Real, const R: usize, const C: usize>(
    m: &[[T; C]; R],
    x: &[T; C],
    out: &mut [T; R],
) {
    *out = [T::ZERO; R];
    mul_add(m, x, out);
}

/// `out -= m x`.
#[inline]
pub(crate) fn mul_sub<T: Real, const R: usize, const C: usize>(
    m: &[[T; C]; R],
    x: &[T; C],
    out: &mut [T; R],
) {
    for (o, row) in out.iter_mut().zip(m) {
        let mut acc = T::ZERO;
        for (&a, &b) in row.iter().zip(x) {
            acc += a * b;
        }
        *o -= acc;
    }
}

/// Whether every entry is finite.
#[inline]
pub(crate) fn finite<T: Real, const N: usize>(v: &[T; N]) -> bool {
    v.iter().all(|x| x.is_finite())
}
