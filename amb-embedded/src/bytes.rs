//! A design read from bytes (`amb-rig export --format bin`), for firmware
//! that loads its design at start-up rather than compiling it in.
//!
//! Layout (little-endian): the magic `AMBD`, then `u32`s `version`, `nx`,
//! `nd`, `nu`, `ny`, `nz`, `flags` (bit 0 filter form, 1 bounded target,
//! 2 least-squares target, 3 disturbance in the prediction, 4 fallback,
//! 5 harmonic states),
//! `max_iterations`, `saturation max_iterations`; then `f64`s `ts`,
//! `max_abs_measurement`, the corrected and the open-loop estimator blocks
//! (`zz zu zy ze ez eu ey ee` each), `t_xr t_xd t_ur t_ud u_min u_max a b
//! bd hinv_f hinv_f_c h_inv h lq_gain`, and with a bounded target its
//! `h_inv h g_t_qs g_d s_u s_d`, and with harmonic states their
//! `fundamental_hz`, `order` (`nd` numbers, each an integer), `rotation`
//! (`nd x 2`), `t_xh t_uh bound_shift c_d m_c_d` ([`Harmonics`]). Version 1
//! (before harmonic states) is read too. Every matrix is row-major (`hinv_f` and
//! `hinv_f_c` are read into the columns the design holds). From version 3
//! on, a CRC-32 ([`crc32`](crate::crc32), IEEE) of every byte before it
//! closes the layout, and a design whose bytes do not match it is refused
//! ([`LoadError::Checksum`]): a corrupted byte anywhere is caught before
//! the values are. Versions 1 and 2 (no checksum) are read too. `amb-mpc`'s
//! `DesignArtefact::to_bytes` writes version 3.

use crate::design::{Design, Fused, Harmonics, Saturation};
use crate::real::Real;

/// The first four bytes.
pub const MAGIC: [u8; 4] = *b"AMBD";
/// The newest layout version this crate reads (and `amb-mpc` writes).
pub const FORMAT_VERSION: u32 = 3;

/// Why bytes are not a design of this shape.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoadError {
    /// Not an amb design (wrong magic).
    Magic,
    /// Another layout version.
    Version(u32),
    /// The design's sizes are not the type's `(NX, ND, NU, NY, NZ)`.
    Sizes,
    /// Fewer bytes than the layout needs, or more.
    Length,
    /// The bytes do not match their CRC-32 (version 3 on): corrupted.
    Checksum,
}

struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
    short: bool,
}

impl Reader<'_> {
    fn take<const K: usize>(&mut self) -> [u8; K] {
        let mut out = [0u8; K];
        match self.bytes.get(self.pos..self.pos + K) {
            Some(s) => {
                out.copy_from_slice(s);
                self.pos += K;
            }
            None => self.short = true,
        }
        out
    }

    fn u32(&mut self) -> u32 {
        u32::from_le_bytes(self.take::<4>())
    }

    /// An `f64` of the layout, rounded to `T` (once).
    fn f64<T: Real>(&mut self) -> T {
        T::from_f64(f64::from_le_bytes(self.take::<8>()))
    }

    fn mat<T: Real, const R: usize, const C: usize>(&mut self, m: &mut [[T; C]; R]) {
        for row in m.iter_mut() {
            for v in row.iter_mut() {
                *v = self.f64();
            }
        }
    }

    /// A row-major `R x C` matrix into its columns (`cols[j][i]` is row
    /// `i`, column `j`).
    fn mat_by_columns<T: Real, const R: usize, const C: usize>(&mut self, cols: &mut [[T; R]; C]) {
        for i in 0..R {
            for col in cols.iter_mut() {
                if let Some(v) = col.get_mut(i) {
                    *v = self.f64();
                }
            }
        }
    }

    fn vec<T: Real, const N: usize>(&mut self, v: &mut [T; N]) {
        for x in v.iter_mut() {
            *x = self.f64();
        }
    }

    fn fused<T: Real, const NA: usize, const NU: usize, const NY: usize>(
        &mut self,
        f: &mut Fused<NA, NU, NY, T>,
    ) {
        self.mat(&mut f.zz);
        self.mat(&mut f.zu);
        self.mat(&mut f.zy);
        self.mat(&mut f.ze);
        self.mat(&mut f.ez);
        self.mat(&mut f.eu);
        self.mat(&mut f.ey);
        self.mat(&mut f.ee);
    }
}

impl<const NA: usize, const NU: usize, const NY: usize, T: Real> Fused<NA, NU, NY, T> {
    /// All zeros.
    pub const ZERO: Self = Self {
        zz: [[T::ZERO; NA]; NA],
        zu: [[T::ZERO; NU]; NA],
        zy: [[T::ZERO; NY]; NA],
        ze: [[T::ZERO; NY]; NA],
        ez: [[T::ZERO; NA]; NY],
        eu: [[T::ZERO; NU]; NY],
        ey: [[T::ZERO; NY]; NY],
        ee: [[T::ZERO; NY]; NY],
    };
}

impl<
        const NX: usize,
        const ND: usize,
        const NA: usize,
        const NU: usize,
        const NY: usize,
        const NZ: usize,
        T: Real,
    > Design<NX, ND, NA, NU, NY, NZ, T>
{
    /// All zeros (fill it in, or read one with [`from_bytes`](Self::from_bytes)).
    pub const ZERO: Self = Self {
        ts: T::ZERO,
        filter: false,
        max_abs_measurement: T::INFINITY,
        corrected: Fused::ZERO,
        open_loop: Fused::ZERO,
        t_xr: [[T::ZERO; NY]; NX],
        t_xd: [[T::ZERO; ND]; NX],
        t_ur: [[T::ZERO; NY]; NU],
        t_ud: [[T::ZERO; ND]; NU],
        least_squares: false,
        saturation: None,
        u_min: [T::ZERO; NU],
        u_max: [T::ZERO; NU],
        a: [[T::ZERO; NX]; NX],
        b: [[T::ZERO; NU]; NX],
        bd: [[T::ZERO; ND]; NX],
        disturbance_in_prediction: false,
        hinv_f_cols: [[T::ZERO; NZ]; NX],
        hinv_f_c_cols: [[T::ZERO; NZ]; NX],
        h_inv: [[T::ZERO; NZ]; NZ],
        h: [[T::ZERO; NZ]; NZ],
        max_iterations: 0,
        lq_gain: [[T::ZERO; NX]; NU],
        has_fallback: false,
        harmonics: None,
    };

    /// Reads a design from `bytes` into `self` (which must be large enough
    /// to be a `static` rather than a stack value on a small board; the
    /// values are checked by [`Design::check`] when a controller starts).
    pub fn read_bytes(&mut self, bytes: &[u8]) -> Result<(), LoadError> {
        if bytes.get(..4) != Some(&MAGIC[..]) {
            return Err(LoadError::Magic);
        }
        let version = match bytes.get(4..8) {
            Some(&[a, b, c, d]) => u32::from_le_bytes([a, b, c, d]),
            _ => return Err(LoadError::Length),
        };
        if !(1..=FORMAT_VERSION).contains(&version) {
            return Err(LoadError::Version(version));
        }
        // from version 3 on, the last four bytes are the CRC-32 of the rest
        let bytes = if version >= 3 {
            let Some((body, tail)) = bytes.split_last_chunk::<4>() else {
                return Err(LoadError::Length);
            };
            if crate::crc::crc32(body) != u32::from_le_bytes(*tail) {
                return Err(LoadError::Checksum);
            }
            body
        } else {
            bytes
        };
        let mut r = Reader {
            bytes,
            pos: 8,
            short: false,
        };
        let sizes = [r.u32(), r.u32(), r.u32(), r.u32(), r.u32()];
        let want = [NX, ND, NU, NY, NZ].map(|s| s as u32);
        if sizes != want {
            return Err(LoadError::Sizes);
        }
        let flags = r.u32();
        self.filter = flags & 1 != 0;
        let bounded = flags & 2 != 0;
        self.least_squares = flags & 4 != 0;
        self.disturbance_in_prediction = flags & 8 != 0;
        self.has_fallback = flags & 16 != 0;
        let harmonic = flags & 32 != 0;
        if harmonic && version < 2 {
            return Err(LoadError::Version(version));
        }
        self.max_iterations = r.u32();
        let sat_iterations = r.u32();
        self.ts = r.f64();
        self.max_abs_measurement = r.f64();
        r.fused(&mut self.corrected);
        r.fused(&mut self.open_loop);
        r.mat(&mut self.t_xr);
        r.mat(&mut self.t_xd);
        r.mat(&mut self.t_ur);
        r.mat(&mut self.t_ud);
        r.vec(&mut self.u_min);
        r.vec(&mut self.u_max);
        r.mat(&mut self.a);
        r.mat(&mut self.b);
        r.mat(&mut self.bd);
        r.mat_by_columns(&mut self.hinv_f_cols);
        r.mat_by_columns(&mut self.hinv_f_c_cols);
        r.mat(&mut self.h_inv);
        r.mat(&mut self.h);
        r.mat(&mut self.lq_gain);
        self.saturation = if bounded {
            let mut s = Saturation {
                h_inv: [[T::ZERO; NU]; NU],
                h: [[T::ZERO; NU]; NU],
                g_t_qs: [[T::ZERO; NY]; NU],
                g_d: [[T::ZERO; ND]; NY],
                s_u: [[T::ZERO; NU]; NX],
                s_d: [[T::ZERO; ND]; NX],
                max_iterations: sat_iterations,
            };
            r.mat(&mut s.h_inv);
            r.mat(&mut s.h);
            r.mat(&mut s.g_t_qs);
            r.mat(&mut s.g_d);
            r.mat(&mut s.s_u);
            r.mat(&mut s.s_d);
            Some(s)
        } else {
            None
        };
        self.harmonics = if harmonic {
            let mut h = Harmonics {
                fundamental_hz: r.f64(),
                order: [0; ND],
                rotation: [[T::ZERO; 2]; ND],
                t_xh: [[T::ZERO; ND]; NX],
                t_uh: [[T::ZERO; ND]; NU],
                bound_shift: [[T::ZERO; ND]; NZ],
                c_d: [[T::ZERO; ND]; NY],
                m_c_d: [[T::ZERO; ND]; NA],
            };
            for o in h.order.iter_mut() {
                let v: f64 = r.f64();
                // an order is a small integer; anything else fails the check
                *o = if (0.0..=16.0).contains(&v) && (v as u32) as f64 == v {
                    v as u32
                } else {
                    u32::MAX
                };
            }
            r.mat(&mut h.rotation);
            r.mat(&mut h.t_xh);
            r.mat(&mut h.t_uh);
            r.mat(&mut h.bound_shift);
            r.mat(&mut h.c_d);
            r.mat(&mut h.m_c_d);
            Some(h)
        } else {
            None
        };
        if r.short || r.pos != bytes.len() {
            return Err(LoadError::Length);
        }
        Ok(())
    }

    /// A design read from `bytes` (see [`read_bytes`](Self::read_bytes)).
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, LoadError> {
        let mut d = Self::ZERO;
        d.read_bytes(bytes)?;
        Ok(d)
    }
}
