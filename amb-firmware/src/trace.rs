//! The replayed trace (`data/trace.bin`, written by amb-rig's
//! `firmware_trace` test, which documents the layout).

/// The trace, linked into flash.
pub static BYTES: &[u8] = include_bytes!("../data/trace.bin");

const HEADER: usize = 20;
const PERIOD: usize = 6 * 8;
const CORNER: usize = 9 * 8;
/// Decision variables of a certified point's QP (the paper's N = 12).
pub const NZ: usize = 12;
const CERTIFIED: usize = (3 * NZ + 3) * 8;

/// One certified parameter's QP (amb-rig certify): the data of the box QP
/// at the worst parameter or inside one piece of the certificate, the
/// certificate's bound and the x86 `BoxQp`'s iteration counts.
pub struct Certified {
    /// The unconstrained minimiser \[A\].
    pub z_u: [f64; NZ],
    /// Lower bounds \[A\].
    pub lb: [f64; NZ],
    /// Upper bounds \[A\].
    pub ub: [f64; NZ],
    /// The certificate's iteration bound over the region.
    pub bound: f64,
    /// The x86 run time's iterations in `f64`.
    pub iterations64: f64,
    /// The x86 run time's iterations in `f32`.
    pub iterations32: f64,
}

/// One period of the closed loop.
pub struct Period {
    /// Reference \[m\].
    pub r: f64,
    /// Measurement \[m\].
    pub y: f64,
    /// The x86 run time's output in `f64` and in `f32`.
    pub x86: X86,
}

/// The x86 run time's output.
pub struct X86 {
    /// Input in `f64` \[A\].
    pub u64: f64,
    /// Active-set iterations in `f64`.
    pub iterations64: f64,
    /// Input in `f32` \[A\].
    pub u32: f64,
    /// Active-set iterations in `f32`.
    pub iterations32: f64,
}

/// One period from a reset estimate.
pub struct Corner {
    /// Estimated displacement \[m\].
    pub q: f64,
    /// Estimated velocity \[m/s\].
    pub v: f64,
    /// Estimated disturbance force \[N\].
    pub d: f64,
    /// Reference \[m\].
    pub r: f64,
    /// Measurement \[m\].
    pub y: f64,
    /// The x86 run time's output.
    pub x86: X86,
}

/// A checked view of the bytes.
pub struct Trace {
    bytes: &'static [u8],
    periods: usize,
    corners: usize,
    certified: usize,
}

fn u32_at(b: &[u8], at: usize) -> Option<u32> {
    Some(u32::from_le_bytes(b.get(at..at + 4)?.try_into().ok()?))
}

fn f64s<const K: usize>(b: &[u8]) -> [f64; K] {
    let mut out = [0.0; K];
    for (o, c) in out.iter_mut().zip(b.chunks_exact(8)) {
        let mut w = [0u8; 8];
        w.copy_from_slice(c);
        *o = f64::from_le_bytes(w);
    }
    out
}

impl Trace {
    /// The trace in `bytes`, if the magic, version and length agree.
    pub fn parse(bytes: &'static [u8]) -> Option<Self> {
        if bytes.get(..4)? != b"AMBT" || u32_at(bytes, 4)? != 2 {
            return None;
        }
        let periods = u32_at(bytes, 8)? as usize;
        let corners = u32_at(bytes, 12)? as usize;
        let certified = u32_at(bytes, 16)? as usize;
        (bytes.len() == HEADER + periods * PERIOD + corners * CORNER + certified * CERTIFIED)
            .then_some(Self {
                bytes,
                periods,
                corners,
                certified,
            })
    }

    /// Number of closed-loop periods.
    pub fn period_count(&self) -> usize {
        self.periods
    }

    /// Number of corners.
    pub fn corner_count(&self) -> usize {
        self.corners
    }

    /// The closed-loop periods in order.
    pub fn periods(&self) -> impl Iterator<Item = Period> + '_ {
        let body = self.bytes.get(HEADER..HEADER + self.periods * PERIOD);
        body.unwrap_or_default().chunks_exact(PERIOD).map(|c| {
            let [r, y, u64, iterations64, u32, iterations32] = f64s::<6>(c);
            Period {
                r,
                y,
                x86: X86 {
                    u64,
                    iterations64,
                    u32,
                    iterations32,
                },
            }
        })
    }

    /// The corners in order.
    pub fn corners(&self) -> impl Iterator<Item = Corner> + '_ {
        let at = HEADER + self.periods * PERIOD;
        let body = self.bytes.get(at..at + self.corners * CORNER);
        body.unwrap_or_default().chunks_exact(CORNER).map(|c| {
            let [q, v, d, r, y, u64, iterations64, u32, iterations32] = f64s::<9>(c);
            Corner {
                q,
                v,
                d,
                r,
                y,
                x86: X86 {
                    u64,
                    iterations64,
                    u32,
                    iterations32,
                },
            }
        })
    }

    /// Number of certified points.
    pub fn certified_count(&self) -> usize {
        self.certified
    }

    /// The certified points.
    pub fn certified(&self) -> impl Iterator<Item = Certified> + '_ {
        let at = HEADER + self.periods * PERIOD + self.corners * CORNER;
        let body = self.bytes.get(at..at + self.certified * CERTIFIED);
        body.unwrap_or_default().chunks_exact(CERTIFIED).map(|c| {
            let v = f64s::<{ 3 * NZ + 3 }>(c);
            let part = |k: usize| {
                let mut a = [0.0; NZ];
                for (o, x) in a.iter_mut().zip(v.iter().skip(k * NZ)) {
                    *o = *x;
                }
                a
            };
            let tail = |k: usize| v.get(3 * NZ + k).copied().unwrap_or(f64::NAN);
            Certified {
                z_u: part(0),
                lb: part(1),
                ub: part(2),
                bound: tail(0),
                iterations64: tail(1),
                iterations32: tail(2),
            }
        })
    }
}
