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
//! `hinv_f_c` are read into the columns the design holds). `amb-mpc`'s
//! `DesignArtefact::to_bytes` writes it.

use crate::design::{Design, Fused, Harmonics, Saturation};

/// The first four bytes.
pub const MAGIC: [u8; 4] = *b"AMBD";
/// The layout version this crate reads.
pub const FORMAT_VERSION: u32 = 2;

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

    fn f64(&mut self) -> f64 {
        f64::from_le_bytes(self.take::<8>())
    }

    fn mat<const R: usize, const C: usize>(&mut self, m: &mut [[f64; C]; R]) {
        for row in m.iter_mut() {
            for v in row.iter_mut() {
                *v = self.f64();
            }
        }
    }

    /// A row-major `R x C` matrix into its columns (`cols[j][i]` is row
    /// `i`, column `j`).
    fn mat_by_columns<const R: usize, const C: usize>(&mut self, cols: &mut [[f64; R]; C]) {
        for i in 0..R {
            for col in cols.iter_mut() {
                if let Some(v) = col.get_mut(i) {
                    *v = self.f64();
                }
            }
        }
    }

    fn vec<const N: usize>(&mut self, v: &mut [f64; N]) {
        for x in v.iter_mut() {
            *x = self.f64();
        }
    }

    fn fused<const NA: usize, const NU: usize, const NY: usize>(
        &mut self,
        f: &mut Fused<NA, NU, NY>,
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

impl<const NA: usize, const NU: usize, const NY: usize> Fused<NA, NU, NY> {
    /// All zeros.
    pub const ZERO: Self = Self {
        zz: [[0.0; NA]; NA],
        zu: [[0.0; NU]; NA],
        zy: [[0.0; NY]; NA],
        ze: [[0.0; NY]; NA],
        ez: [[0.0; NA]; NY],
        eu: [[0.0; NU]; NY],
        ey: [[0.0; NY]; NY],
        ee: [[0.0; NY]; NY],
    };
}

impl<
        const NX: usize,
        const ND: usize,
        const NA: usize,
        const NU: usize,
        const NY: usize,
        const NZ: usize,
    > Design<NX, ND, NA, NU, NY, NZ>
{
    /// All zeros (fill it in, or read one with [`from_bytes`](Self::from_bytes)).
    pub const ZERO: Self = Self {
        ts: 0.0,
        filter: false,
        max_abs_measurement: f64::INFINITY,
        corrected: Fused::ZERO,
        open_loop: Fused::ZERO,
        t_xr: [[0.0; NY]; NX],
        t_xd: [[0.0; ND]; NX],
        t_ur: [[0.0; NY]; NU],
        t_ud: [[0.0; ND]; NU],
        least_squares: false,
        saturation: None,
        u_min: [0.0; NU],
        u_max: [0.0; NU],
        a: [[0.0; NX]; NX],
        b: [[0.0; NU]; NX],
        bd: [[0.0; ND]; NX],
        disturbance_in_prediction: false,
        hinv_f_cols: [[0.0; NZ]; NX],
        hinv_f_c_cols: [[0.0; NZ]; NX],
        h_inv: [[0.0; NZ]; NZ],
        h: [[0.0; NZ]; NZ],
        max_iterations: 0,
        lq_gain: [[0.0; NX]; NU],
        has_fallback: false,
        harmonics: None,
    };

    /// Reads a design from `bytes` into `self` (which must be large enough
    /// to be a `static` rather than a stack value on a small board; the
    /// values are checked by [`Design::check`] when a controller starts).
    pub fn read_bytes(&mut self, bytes: &[u8]) -> Result<(), LoadError> {
        let mut r = Reader {
            bytes,
            pos: 0,
            short: false,
        };
        if r.take::<4>() != MAGIC {
            return Err(LoadError::Magic);
        }
        let version = r.u32();
        if version != FORMAT_VERSION && version != 1 {
            return Err(LoadError::Version(version));
        }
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
                h_inv: [[0.0; NU]; NU],
                h: [[0.0; NU]; NU],
                g_t_qs: [[0.0; NY]; NU],
                g_d: [[0.0; ND]; NY],
                s_u: [[0.0; NU]; NX],
                s_d: [[0.0; ND]; NX],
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
                rotation: [[0.0; 2]; ND],
                t_xh: [[0.0; ND]; NX],
                t_uh: [[0.0; ND]; NU],
                bound_shift: [[0.0; ND]; NZ],
                c_d: [[0.0; ND]; NY],
                m_c_d: [[0.0; ND]; NA],
            };
            for o in h.order.iter_mut() {
                let v = r.f64();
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
