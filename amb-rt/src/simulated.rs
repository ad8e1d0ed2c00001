//! The in-process implementation of [`PeriodIo`]: the simulated plant
//! itself, one controller period of plant time per write, on the virtual
//! clock ([`crate::control_loop::Clock::Virtual`]).

use amb_core::traits::{Plant, PlantStatus};
use nalgebra::DVector;

use crate::io::{LinkCounters, PeriodIo, Sample, MAX_IO};
use crate::packet::FLAG_TOUCHDOWN;

/// A [`Plant`] behind [`PeriodIo`]: `read` measures it at its time,
/// `write` holds the currents over one period `ts` \[s\] (the order of
/// `amb_core::closed_loop`). The commanded position comes from
/// `reference(t, r)` (t \[s\], r \[m\]).
pub struct SimulatedIo<P: Plant, R: FnMut(f64, &mut [f64])> {
    plant: P,
    reference: R,
    ts: f64,
    y: DVector<f64>,
    u: DVector<f64>,
    last: PlantStatus,
    touchdowns: u64,
    counters: LinkCounters,
}

impl<P: Plant, R: FnMut(f64, &mut [f64])> SimulatedIo<P, R> {
    /// The plant, its reference and the period `ts` \[s\].
    pub fn new(plant: P, ts: f64, reference: R) -> Self {
        Self {
            y: DVector::zeros(plant.ny()),
            u: DVector::zeros(plant.nu()),
            plant,
            reference,
            ts,
            last: PlantStatus::default(),
            touchdowns: 0,
            counters: LinkCounters::default(),
        }
    }

    /// The plant.
    pub fn plant(&self) -> &P {
        &self.plant
    }

    /// Steps that ended in contact with a backup bearing.
    pub fn touchdowns(&self) -> u64 {
        self.touchdowns
    }
}

impl<P: Plant, R: FnMut(f64, &mut [f64])> PeriodIo for SimulatedIo<P, R> {
    fn read(&mut self, k: u64, _wait_until_ns: i64, out: &mut Sample) {
        self.plant.measure(&mut self.y);
        let ny = self.y.len().min(MAX_IO);
        out.ny = ny;
        for (o, &y) in out.y.iter_mut().zip(self.y.iter()) {
            *o = y;
        }
        let t = self.plant.time();
        (self.reference)(t, out.r.get_mut(..ny).unwrap_or(&mut []));
        out.fresh = true;
        out.seq = k as u32;
        out.t_sample_ns = (t * 1e9).round() as i64;
        out.t_read_ns = out.t_sample_ns;
        out.speed = f64::NAN;
        out.flags = if self.last.touchdown {
            FLAG_TOUCHDOWN
        } else {
            0
        };
        self.counters.received += 1;
    }

    fn write(&mut self, _sample: &Sample, u: &[f64], _diagnostics: &[f64], _flags: u16) {
        for (d, &s) in self.u.iter_mut().zip(u) {
            *d = s;
        }
        self.last = self.plant.step(&self.u, self.ts);
        if self.last.touchdown {
            self.touchdowns += 1;
        }
        self.counters.sent += 1;
    }

    fn counters(&self) -> LinkCounters {
        self.counters
    }
}
