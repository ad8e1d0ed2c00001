//! Unbalance compensation on the centralised rotor design: harmonic
//! disturbance states at `h x Omega` on each bearing force
//! ([`amb_core::harmonic`]), scheduled on the speed grid and turning at the
//! measured speed ([`Control::follow`]),
//! with one of three objectives ([`SynchronousMode`]):
//!
//! | mode | the 1x part that goes to zero | regulated output |
//! |---|---|---|
//! | current-free | the control currents (the rotor spins about its inertia axis) | `u` |
//! | force-free | the bearing forces `k_q s + k_i i` | `[k_q I, 0, k_i I] x` |
//! | centring | the orbit at the sensors | `C x` |
//!
//! Below [`SynchronousSpec::min_speed_rpm`] the oscillators are designed
//! for that speed and hold it (a disturbance at a few hertz is left to the
//! constant state); below [`SynchronousSpec::engage_rpm`] (the fade-in
//! band) every mode centres the rotor, and the mode's own objective takes
//! over at the first grid speed at or above it.

use amb_core::controller::PeriodStatus;
use amb_core::harmonic::{Harmonic, HarmonicSide};
use amb_core::traits::Control;
use amb_core::Dims;
use amb_mpc::{
    ActiveSetOfMpc, HarmonicObjective, HarmonicSpec, MpcError, OfMpcDesign, OfMpcSpec, Scheduled,
};
use nalgebra::{DMatrix, DVector};

use crate::compose::CoupledModel;
use crate::spec::RotorControlSpec;
use crate::speed::rpm_to_rad_s;

/// What the unbalance compensation keeps free of the harmonic.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum SynchronousMode {
    /// No harmonic states: the centralised design of before.
    #[default]
    Off,
    /// No 1x in the control currents.
    CurrentFree,
    /// No 1x in the bearing forces.
    ForceFree,
    /// No 1x orbit at the sensors.
    Centring,
}

impl SynchronousMode {
    /// Every mode with harmonic states, in report order.
    pub const ACTIVE: [Self; 3] = [Self::CurrentFree, Self::ForceFree, Self::Centring];

    /// `off`, `current-free`, `force-free` or `centring`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Off => "off",
            Self::CurrentFree => "current-free",
            Self::ForceFree => "force-free",
            Self::Centring => "centring",
        }
    }
}

/// What the loop does with the sensor runout it estimates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum RunoutMode {
    /// No runout states: the loop treats the runout as rotor motion and
    /// follows it.
    #[default]
    Off,
    /// Output-side harmonic states on every sensor at the
    /// [`runout_orders`](SynchronousSpec::runout_orders): the estimated
    /// runout is taken out of the measurement before the loop acts on it.
    Reject,
}

impl RunoutMode {
    /// `off` or `reject`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Off => "off",
            Self::Reject => "reject",
        }
    }
}

/// The unbalance compensation of the centralised design (`[rotor.synchronous]`).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields, default)
)]
pub struct SynchronousSpec {
    /// The objective (`off`: no harmonic states).
    pub mode: SynchronousMode,
    /// Orders `h` of the harmonics on the bearing forces (default `[1]`).
    pub orders: Vec<u32>,
    /// Process-noise variance of each oscillator state at
    /// [`w_reference_rpm`](Self::w_reference_rpm) \[N^2\], scaled with the
    /// speed by [`w_at`](Self::w_at) (default 100 at 5000 rpm). Scaled as
    /// `Omega^4`, the oscillators' closed-loop poles keep one damping ratio
    /// at every speed (given at 10,000 rpm: 30 N^2 gives about 5 %, 300 N^2
    /// 15 %, the default's 1600 N^2 there about 20 %); a constant 300 N^2
    /// gives 38 % at 5000 rpm but 1.6 % at 30,000. On
    /// the 3 s run-up to 30,000 rpm the default leaves at most 6.7 %
    /// (current-free), 8.8 % (force-free) and 7.4 % (centring) of the
    /// baseline's 1x in a speed bin: slower states lag the unbalance force,
    /// faster ones let the sensor noise in.
    pub w: f64,
    /// The speed at which the oscillators' process noise is
    /// [`w`](Self::w) \[rpm\] (default 5000; [`w_at`](Self::w_at)).
    pub w_reference_rpm: f64,
    /// Lowest speed the oscillators follow \[rpm\] (default 1000): below
    /// it they are designed for this speed and hold it.
    pub min_speed_rpm: f64,
    /// The mode's objective holds from this speed up \[rpm\] (default
    /// 3000); below it (the fade-in band) every mode centres the rotor at
    /// 1x, which keeps the loop's stiffness at low frequency: a
    /// current-free or force-free notch near the open-loop unstable poles
    /// of the bearings would remove the stiffness that holds the rotor.
    pub engage_rpm: f64,
    /// Sensor-runout rejection (default off).
    pub runout: RunoutMode,
    /// Orders `h` of the runout states on every sensor (default `[1,
    /// 2]`). One sensor cannot tell a 1x runout from the 1x orbit an
    /// unbalance force causes (the PBH test at `e^{j Omega Ts}` fails), so
    /// an order may carry a force ([`orders`](Self::orders), with a mode)
    /// or a runout, not both: the design refuses the pair with
    /// [`CoreError::Harmonic`](amb_core::CoreError::Harmonic). A 1x runout
    /// state takes the whole 1x of the measurement for runout: the loop
    /// then leaves the rotor to spin about its inertia axis, as
    /// current-free does.
    pub runout_orders: Vec<u32>,
    /// Process-noise variance of each runout state \[m^2\] (default
    /// 1e-11), the same at every speed: a runout does not grow with the
    /// speed, and the damping ratio of its states' closed-loop poles falls
    /// only slowly with their frequency (the 2x states, the lighter damped,
    /// have about 7 % at 30,000 rpm and 20 % at 1000 rpm with the
    /// default; a hundredth of it gives a tenth of those, and a narrower
    /// notch with less sensor noise in the estimate).
    pub w_runout: f64,
    /// Speed bands `[low, high]` \[rpm\] in which the mode's objective is
    /// off (default none): a design whose grid speed lies in a band is
    /// made as below [`engage_rpm`](Self::engage_rpm), its oscillators at
    /// [`min_speed_rpm`](Self::min_speed_rpm) and centring, and they stay
    /// there while it is active ([`oscillator_hz`](Self::oscillator_hz)).
    /// A band covers speeds where the bearing forces' 1x transfer to the
    /// sensors (nearly) vanishes, a transmission zero of the
    /// finite-element rotor with outboard sensors: there the 1x states are
    /// not detectable (the PBH test fails) or their estimator poles are
    /// too lightly damped to run on, and the sensors barely see the
    /// unbalance the states would compensate. Put the edges at the
    /// midpoints between grid speeds, where the schedule switches. Not a
    /// configuration key of its own: the flexible design's band is
    /// [`FlexibleSpec::synchronous_bypass_rpm`](crate::FlexibleSpec::synchronous_bypass_rpm).
    #[cfg_attr(feature = "serde", serde(skip))]
    pub bypass_rpm: Vec<[f64; 2]>,
    /// Upper bound on [`w_at`](Self::w_at) \[N^2\] (default none): above
    /// the speed where `w (Omega / Omega_ref)^4` reaches it the process
    /// noise stays there, and the oscillators' damping falls with the
    /// speed instead of holding. A bound keeps the sensor noise the
    /// estimate lets into the currents from growing with the speed as
    /// well (on the finite-element rotor the default's currents at
    /// 30,000 rpm saturate the coils' 24 V H-bridges). Not a configuration
    /// key of its own: the flexible design's bound is
    /// [`FlexibleSpec::synchronous_w_max`](crate::FlexibleSpec::synchronous_w_max).
    #[cfg_attr(feature = "serde", serde(skip))]
    pub w_max: Option<f64>,
}

impl Default for SynchronousSpec {
    fn default() -> Self {
        Self {
            mode: SynchronousMode::Off,
            orders: vec![1],
            w: 100.0,
            w_reference_rpm: 5000.0,
            min_speed_rpm: 1000.0,
            engage_rpm: 3000.0,
            runout: RunoutMode::Off,
            runout_orders: vec![1, 2],
            w_runout: 1e-11,
            bypass_rpm: Vec::new(),
            w_max: None,
        }
    }
}

impl SynchronousSpec {
    /// The spin frequency the oscillators use at `omega` \[rad/s\]: `omega /
    /// 2 pi`, at least that of [`min_speed_rpm`](Self::min_speed_rpm) \[Hz\].
    pub fn followed_hz(&self, omega: f64) -> f64 {
        omega.abs().max(rpm_to_rad_s(self.min_speed_rpm)) / core::f64::consts::TAU
    }

    /// Whether `omega` \[rad/s\] lies strictly inside a
    /// [`bypass_rpm`](Self::bypass_rpm) band.
    pub fn bypassed(&self, omega: f64) -> bool {
        let rpm = omega.abs() * 60.0 / core::f64::consts::TAU;
        self.bypass_rpm
            .iter()
            .any(|&[low, high]| rpm > low && rpm < high)
    }

    /// The frequency of a design's oscillators when the measured speed is
    /// `omega` \[rad/s\]: [`followed_hz`](Self::followed_hz)`(omega)`, or
    /// that of [`min_speed_rpm`](Self::min_speed_rpm) for a design made in
    /// a bypass band (`design_bypassed`: [`bypassed`](Self::bypassed) of
    /// its grid speed) \[Hz\].
    pub fn oscillator_hz(&self, design_bypassed: bool, omega: f64) -> f64 {
        if design_bypassed {
            self.followed_hz(0.0)
        } else {
            self.followed_hz(omega)
        }
    }

    /// How many harmonic states a design of this spec has with `channels`
    /// force channels and as many sensors: a pair per channel and order.
    pub fn harmonic_states(&self, channels: usize) -> usize {
        let forces = if self.mode == SynchronousMode::Off {
            0
        } else {
            self.orders.len()
        };
        let runouts = if self.runout == RunoutMode::Off {
            0
        } else {
            self.runout_orders.len()
        };
        2 * channels * (forces + runouts)
    }

    /// The bypass bands' checks: finite, `0 <= low < high`; the error
    /// names the band.
    pub fn check_bypass(&self) -> Result<(), MpcError> {
        match self
            .bypass_rpm
            .iter()
            .find(|b| !(b[0].is_finite() && b[1].is_finite() && b[0] >= 0.0 && b[0] < b[1]))
        {
            Some(b) => Err(amb_core::CoreError::InvalidParameter {
                what: "synchronous bypass band low edge [rpm]",
                value: b[0],
                rule: "a bypass band [low, high] must be finite with 0 <= low < high",
            }
            .into()),
            None => Ok(()),
        }
    }

    /// The process noise of the oscillator states at `omega` \[rad/s\]
    /// \[N^2\]: [`w`](Self::w) at [`w_reference_rpm`](Self::w_reference_rpm),
    /// scaled by `(Omega / Omega_ref)^4` (from
    /// [`min_speed_rpm`](Self::min_speed_rpm) down, the value there): the
    /// unbalance force grows as `Omega^2`, its variance as `Omega^4`.
    pub fn w_at(&self, omega: f64) -> f64 {
        let ratio =
            self.followed_hz(omega) * core::f64::consts::TAU / rpm_to_rad_s(self.w_reference_rpm);
        let w = self.w * ratio.powi(4);
        self.w_max.map_or(w, |m| w.min(m))
    }

    /// Refuses an order that carries both a force state (a mode is on)
    /// and a runout state (`runout = reject`), with
    /// [`CoreError::Harmonic`](amb_core::CoreError::Harmonic) naming it.
    pub fn check_orders(&self, omega: f64) -> Result<(), MpcError> {
        if self.mode == SynchronousMode::Off || self.runout == RunoutMode::Off {
            return Ok(());
        }
        match self.orders.iter().find(|h| self.runout_orders.contains(h)) {
            Some(&order) => Err(amb_core::CoreError::Harmonic {
                order,
                side: "output",
                frequency_hz: order as f64 * self.followed_hz(omega),
                rule: "carries an unbalance mode's force state and a runout state: one sensor cannot \
                       tell the orbit of a force from a runout at one frequency (PBH); take the order \
                       out of orders or of runout_orders",
            }
            .into()),
            None => Ok(()),
        }
    }

    /// The harmonic states of a design at `omega` \[rad/s\] for
    /// `rotor`'s coupled model: the mode's force states, then the runout
    /// states (`None` when both are off).
    pub fn harmonic(&self, rotor: &RotorControlSpec, omega: f64) -> Option<HarmonicSpec> {
        let engaged = omega.abs() >= rpm_to_rad_s(self.engage_rpm) && !self.bypassed(omega);
        let objective = match self.mode {
            SynchronousMode::Off if self.runout == RunoutMode::Off => return None,
            // runout states only: no force states for an objective to act on
            SynchronousMode::Off => HarmonicObjective::Centring,
            _ if !engaged => HarmonicObjective::Centring,
            SynchronousMode::CurrentFree => HarmonicObjective::InputFree,
            SynchronousMode::Centring => HarmonicObjective::Centring,
            SynchronousMode::ForceFree => {
                let (c_z, d_z) = bearing_force(rotor);
                HarmonicObjective::Output { c_z, d_z }
            }
        };
        let forces: &[u32] = if self.mode == SynchronousMode::Off {
            &[]
        } else {
            &self.orders
        };
        let runouts: &[u32] = if self.runout == RunoutMode::Off {
            &[]
        } else {
            &self.runout_orders
        };
        let harmonic = |order, side| Harmonic { order, side };
        // a bypassed design is a low-speed one: its noise too
        let w_force = self.w_at(if self.bypassed(omega) { 0.0 } else { omega });
        Some(HarmonicSpec {
            fundamental_hz: self.oscillator_hz(self.bypassed(omega), omega),
            harmonics: forces
                .iter()
                .map(|&h| harmonic(h, HarmonicSide::Input))
                .chain(runouts.iter().map(|&h| harmonic(h, HarmonicSide::Output)))
                .collect(),
            w: std::iter::repeat_n(w_force, forces.len())
                .chain(std::iter::repeat_n(self.w_runout, runouts.len()))
                .collect(),
            objective,
        })
    }
}

/// The bearing forces `k_q s + k_i i` as `C_z x + D_z u` of the coupled
/// model (`x = [s; ds/dt]` or `[s; ds/dt; i]` with the current loops),
/// linearised at the levitated operating point: eq (2)'s differential pair
/// carrying the static current `i_s` (gravity's share over `k_i`) has the
/// same `k_i` and the stiffness `k_q (1 + (i_s / i0)^2)`. With the coils'
/// back-EMF (`+-k_m v / 2`, which the current-loop model of the design
/// leaves out) the PI loops let the true control current fall behind the
/// model's by `k_m v / (2 K_p)`, so the force carries `-k_i k_m / (2 K_p)`
/// on the velocity (force-free leaves 8.8 % of the baseline's 1x force with
/// it, 10.2 % without).
fn bearing_force(rotor: &RotorControlSpec) -> (DMatrix<f64>, DMatrix<f64>) {
    let p = rotor.plant.axis_params();
    let gravity = rotor.plant.gravity_shares();
    let lags = rotor.centralised.model() == CoupledModel::WithCurrentLoops;
    let nx = if lags { 12 } else { 8 };
    let mut c_z = DMatrix::zeros(4, nx);
    let mut d_z = DMatrix::zeros(4, 4);
    for (k, a) in p.iter().enumerate() {
        // axes [x_A, x_B, y_A, y_B]: gravity acts along y
        let load = if k >= 2 { gravity[k - 2] } else { 0.0 };
        let i_s = load / a.force_current_factor;
        c_z[(k, k)] = a.negative_stiffness * (1.0 + (i_s / a.bias_current).powi(2));
        if lags {
            c_z[(k, 8 + k)] = a.force_current_factor;
            if rotor.plant.back_emf {
                // the coils' back-EMF +-k_m v / 2 against the PI loops' gain:
                // the true control current lags the model's by k_m v / (2 K_p)
                c_z[(k, 4 + k)] = -a.force_current_factor * a.back_emf_factor
                    / (2.0 * rotor.plant.current_loop.kp);
            }
        } else {
            d_z[(k, k)] = a.force_current_factor;
        }
    }
    (c_z, d_z)
}

impl RotorControlSpec {
    /// The coupled design at `omega` \[rad/s\] with the harmonic states of
    /// `synchronous` (the centralised design when its mode is off).
    pub fn synchronous_design(
        &self,
        synchronous: &SynchronousSpec,
        omega: f64,
    ) -> Result<OfMpcDesign, MpcError> {
        synchronous.check_orders(omega)?;
        synchronous.check_bypass()?;
        let spec = OfMpcSpec {
            harmonic: synchronous.harmonic(self, omega),
            ..self.centralised.spec(&self.axis)
        };
        crate::compose::coupled_design(&self.plant, &spec, omega, self.centralised.model())
    }

    /// The centralised controller with the unbalance compensation of
    /// `synchronous`: one design per grid speed (each with its oscillators
    /// at that speed, [`SynchronousSpec::followed_hz`]); at run time the
    /// nearest design is active and the oscillators turn at the measured
    /// speed (the runner's `follow`).
    pub fn synchronous(
        &self,
        synchronous: &SynchronousSpec,
    ) -> Result<SpeedFollowing<Scheduled<ActiveSetOfMpc>>, MpcError> {
        let speeds = self.speed_grid();
        let designs = speeds
            .iter()
            .map(|&w| self.synchronous_design(synchronous, w)?.controller())
            .collect::<Result<Vec<_>, _>>()?;
        Ok(SpeedFollowing::new(
            Scheduled::new(speeds.clone(), designs)?,
            synchronous.clone(),
            &speeds,
        ))
    }
}

/// A speed-scheduled controller whose harmonic states follow the
/// scheduling speed: [`Control::schedule`] with the measured spin speed
/// `omega` \[rad/s\] picks the design and tells its oscillators
/// [`SynchronousSpec::oscillator_hz`]`(design bypassed, omega)`
/// ([`Control::follow`]). On a switch into or out of a design in a
/// [`bypass_rpm`](SynchronousSpec::bypass_rpm) band the harmonic states
/// are set to zero (the estimate of a 1x force is no estimate of the
/// low-frequency one the bypassed design's oscillators stand for), from
/// buffers made here: no allocation. Everything else is the inner
/// controller's.
pub struct SpeedFollowing<C> {
    inner: C,
    spec: SynchronousSpec,
    /// Whether the design of each of the inner controller's schedule
    /// indices was made in a bypass band (from its grid speed, once).
    bypassed_designs: Vec<bool>,
    /// Index of the first harmonic state in `d_hat`.
    first_harmonic: usize,
    /// Whether the active design is a bypassed one.
    bypassed: bool,
    x: DVector<f64>,
    d: DVector<f64>,
}

impl<C: Control> SpeedFollowing<C> {
    /// `inner`, its harmonic states following the speed by `spec`;
    /// `grid` \[rad/s\] is the speed each of its designs was made at
    /// (by [`Control::schedule_index`]; an index beyond it is taken as
    /// made at the measured speed). The harmonic states are the last of
    /// `d_hat`, a pair per output and order ([`SynchronousSpec::harmonic`]
    /// on the rotor: one force channel per sensor axis).
    pub fn new(inner: C, spec: SynchronousSpec, grid: &[f64]) -> Self {
        let dims = inner.dims();
        let first_harmonic = dims.nd.saturating_sub(spec.harmonic_states(dims.ny));
        let bypassed_designs = grid.iter().map(|&w| spec.bypassed(w)).collect();
        Self {
            inner,
            spec,
            bypassed_designs,
            first_harmonic,
            bypassed: false,
            x: DVector::zeros(dims.nx),
            d: DVector::zeros(dims.nd),
        }
    }
}

impl<C> SpeedFollowing<C> {
    /// The inner controller.
    pub fn inner(&self) -> &C {
        &self.inner
    }
}

impl<C: Control> Control for SpeedFollowing<C> {
    fn dims(&self) -> Dims {
        self.inner.dims()
    }
    fn sample_time(&self) -> Option<f64> {
        self.inner.sample_time()
    }
    fn step(&mut self, r: &DVector<f64>, y: &DVector<f64>, u: &mut DVector<f64>) -> PeriodStatus {
        self.inner.step(r, y, u)
    }
    fn x_hat(&self) -> &DVector<f64> {
        self.inner.x_hat()
    }
    fn d_hat(&self) -> &DVector<f64> {
        self.inner.d_hat()
    }
    fn reset(&mut self, x_hat: &DVector<f64>, d_hat: &DVector<f64>) -> amb_core::Result<()> {
        self.inner.reset(x_hat, d_hat)
    }
    fn last_input(&self) -> &DVector<f64> {
        self.inner.last_input()
    }
    fn set_last_input(&mut self, u: &DVector<f64>) -> amb_core::Result<()> {
        self.inner.set_last_input(u)
    }
    fn schedule(&mut self, omega: f64) {
        self.inner.schedule(omega);
        if omega.is_finite() {
            let bypassed = self
                .bypassed_designs
                .get(self.inner.schedule_index())
                .copied()
                .unwrap_or_else(|| self.spec.bypassed(omega));
            if bypassed != self.bypassed {
                self.bypassed = bypassed;
                self.x.copy_from(self.inner.x_hat());
                self.d.copy_from(self.inner.d_hat());
                self.d
                    .rows_mut(self.first_harmonic, self.d.len() - self.first_harmonic)
                    .fill(0.0);
                // same lengths as the inner controller's: cannot fail
                let _ = self.inner.reset(&self.x, &self.d);
            }
            // a refused frequency (beyond Nyquist) keeps the last one
            let _ = self.inner.follow(self.spec.oscillator_hz(bypassed, omega));
        }
    }
    fn schedule_index(&self) -> usize {
        self.inner.schedule_index()
    }
    fn follow(&mut self, f_hz: f64) -> bool {
        self.inner.follow(f_hz)
    }
}
