//! The supervisor's state machine (see the [module](super) docs for its
//! diagram and the fault table).

use super::buffer::{PreFaultBuffer, Record};
use super::config::{SafetyConfig, SafetyConfigError};
use super::events::{EventKind, EventLog};

/// The supervisor's state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SafetyState {
    /// Not levitated; currents zero; waiting for [`Command::Levitate`].
    Idle,
    /// The reference ramps from rest to the commanded position.
    Levitating,
    /// In operation: the commanded reference goes to the controller.
    Levitated,
    /// The reference ramps down to rest; then the currents are cut.
    Landing,
    /// At rest on the backup bearing; currents zero.
    Landed,
    /// After a fault: currents zero until [`Command::Acknowledge`].
    Fault,
}

impl SafetyState {
    /// The state's name in lower case (`"levitated"`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Idle => "idle",
            Self::Levitating => "levitating",
            Self::Levitated => "levitated",
            Self::Landing => "landing",
            Self::Landed => "landed",
            Self::Fault => "fault",
        }
    }
}

/// A fault the supervisor detects (the [module](super) docs' table).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fault {
    /// No fresh sample for `stale_periods` periods.
    StaleMeasurement,
    /// Samples out of range or non-finite for `out_of_range_periods`.
    MeasurementOutOfRange,
    /// No MPC input for `fallback_streak` periods in a row.
    SolverFallbacks,
    /// A commanded current above `max_abs_current` or non-finite.
    Overcurrent,
    /// No finite speed for `speed_timeout_periods`.
    SpeedLost,
    /// The link reports its peer gone (e.g. the I/O process died: the
    /// socket was refused), in the period it says so.
    LinkLost,
}

/// What a fault makes the supervisor do.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FaultAction {
    /// Ramp the reference to rest, then cut the currents.
    Land,
    /// Cut the currents in this period (the rotor drops on its bearing).
    ZeroCurrent,
}

impl Fault {
    /// The documented action.
    pub fn action(self) -> FaultAction {
        match self {
            Self::SolverFallbacks | Self::SpeedLost => FaultAction::Land,
            Self::StaleMeasurement
            | Self::MeasurementOutOfRange
            | Self::Overcurrent
            | Self::LinkLost => FaultAction::ZeroCurrent,
        }
    }

    /// The fault's name (`"stale-measurement"`).
    pub fn name(self) -> &'static str {
        match self {
            Self::StaleMeasurement => "stale-measurement",
            Self::MeasurementOutOfRange => "measurement-out-of-range",
            Self::SolverFallbacks => "solver-fallbacks",
            Self::Overcurrent => "overcurrent",
            Self::SpeedLost => "speed-lost",
            Self::LinkLost => "link-lost",
        }
    }
}

/// An operator's command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Command {
    /// Lift off (from `Idle` or `Landed`).
    Levitate,
    /// Put the rotor down (from `Levitating` or `Levitated`).
    Land,
    /// Clear a fault (from `Fault`, to `Idle`).
    Acknowledge,
}

/// One period's sample as the loop received it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorSample<const NY: usize> {
    /// Time of the period's start \[s\].
    pub t: f64,
    /// A new sample arrived for this period (not a repeat of the last).
    pub fresh: bool,
    /// The measured positions \[m\] (ignored when not fresh).
    pub y: [f64; NY],
    /// The rotor's speed \[rad/s\]; NaN when the signal is absent.
    pub speed: f64,
    /// The commanded (operator's) position \[m\].
    pub r_cmd: [f64; NY],
    /// The link says its peer is gone ([`Fault::LinkLost`]).
    pub link_lost: bool,
}

/// What the loop does in this period, from [`Supervisor::plan`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plan<const NY: usize> {
    /// Run the controller this period (otherwise write zero currents).
    pub step_controller: bool,
    /// Reset the controller's estimate to rest (at rest, zero velocity,
    /// no disturbance) before stepping it: the lift-off starts.
    pub reset_to_rest: bool,
    /// The reference for the controller \[m\].
    pub r: [f64; NY],
}

/// The safety supervisor for `NY` positions and `NU` currents, with a
/// pre-fault buffer of `CAP` periods and an event log of `EV` events.
#[derive(Debug, Clone)]
pub struct Supervisor<const NY: usize, const NU: usize, const CAP: usize, const EV: usize> {
    cfg: SafetyConfig<NY>,
    state: SafetyState,
    fault: Option<Fault>,
    /// The ramping reference \[m\].
    ramp: [f64; NY],
    arrived: u32,
    /// The lift-off of this levitation has started (the estimate reset).
    lift_started: bool,
    stale: u32,
    out_of_range: u32,
    fallbacks: u32,
    no_speed: u32,
    /// Time the landing ramp reached rest \[s\].
    ramp_done_at: Option<f64>,
    last_r: [f64; NY],
    drops: u32,
    landings: u32,
    buffer: PreFaultBuffer<NY, NU, CAP>,
    events: EventLog<EV>,
}

impl<const NY: usize, const NU: usize, const CAP: usize, const EV: usize>
    Supervisor<NY, NU, CAP, EV>
{
    /// A supervisor in [`SafetyState::Idle`]; the configuration checked.
    pub fn new(cfg: SafetyConfig<NY>) -> Result<Self, SafetyConfigError> {
        cfg.check()?;
        Ok(Self {
            ramp: cfg.rest,
            last_r: cfg.rest,
            cfg,
            state: SafetyState::Idle,
            fault: None,
            arrived: 0,
            lift_started: false,
            stale: 0,
            out_of_range: 0,
            fallbacks: 0,
            no_speed: 0,
            ramp_done_at: None,
            drops: 0,
            landings: 0,
            buffer: PreFaultBuffer::new(),
            events: EventLog::new(),
        })
    }

    /// The state.
    pub fn state(&self) -> SafetyState {
        self.state
    }

    /// The fault that ended operation, until acknowledged.
    pub fn fault(&self) -> Option<Fault> {
        self.fault
    }

    /// Times the currents were cut while the rotor was off its bearing
    /// (a drop onto the backup bearing).
    pub fn drops(&self) -> u32 {
        self.drops
    }

    /// Controlled landings completed.
    pub fn landings(&self) -> u32 {
        self.landings
    }

    /// The pre-fault buffer.
    pub fn buffer(&self) -> &PreFaultBuffer<NY, NU, CAP> {
        &self.buffer
    }

    /// The event log.
    pub fn events(&self) -> &EventLog<EV> {
        &self.events
    }

    /// The configuration.
    pub fn config(&self) -> &SafetyConfig<NY> {
        &self.cfg
    }

    fn go(&mut self, t: f64, to: SafetyState) {
        if to != self.state {
            self.events.log(
                t,
                EventKind::State {
                    from: self.state,
                    to,
                },
            );
            self.state = to;
        }
    }

    fn airborne(&self) -> bool {
        matches!(
            self.state,
            SafetyState::Levitating | SafetyState::Levitated | SafetyState::Landing
        )
    }

    /// Takes the rotor as levitated already at `t` \[s\] (a simulation
    /// that starts in operation, or a hand-over from another controller):
    /// from `Idle` to `Levitated`; `false` in any other state.
    pub fn assume_levitated(&mut self, t: f64) -> bool {
        if self.state != SafetyState::Idle {
            return false;
        }
        self.lift_started = true;
        self.go(t, SafetyState::Levitated);
        true
    }

    /// Takes an operator's command at `t` \[s\]; `false` (and a
    /// [`EventKind::Refused`] event) when the state does not allow it.
    pub fn command(&mut self, t: f64, command: Command) -> bool {
        let ok = match (command, self.state) {
            (Command::Levitate, SafetyState::Idle | SafetyState::Landed) => {
                self.ramp = self.cfg.rest;
                self.arrived = 0;
                self.lift_started = false;
                self.go(t, SafetyState::Levitating);
                true
            }
            (Command::Land, SafetyState::Levitating | SafetyState::Levitated) => {
                self.start_landing(t);
                true
            }
            (Command::Acknowledge, SafetyState::Fault) => {
                self.fault = None;
                self.buffer.rearm();
                self.go(t, SafetyState::Idle);
                true
            }
            _ => false,
        };
        self.events.log(
            t,
            if ok {
                EventKind::Command(command)
            } else {
                EventKind::Refused(command)
            },
        );
        ok
    }

    fn start_landing(&mut self, t: f64) {
        self.ramp = self.last_r;
        self.arrived = 0;
        self.ramp_done_at = None;
        self.go(t, SafetyState::Landing);
    }

    /// Takes `fault` at `t` \[s\]: logs it, freezes the buffer and acts.
    fn trip(&mut self, t: f64, fault: Fault) {
        if self.fault.is_some() || !self.airborne() {
            return;
        }
        self.fault = Some(fault);
        self.events.log(t, EventKind::Fault(fault));
        self.buffer.freeze(t);
        match fault.action() {
            FaultAction::ZeroCurrent => {
                self.drops += 1;
                self.go(t, SafetyState::Fault);
            }
            FaultAction::Land => {
                if self.state != SafetyState::Landing {
                    self.start_landing(t);
                }
            }
        }
    }

    /// Moves `ramp` toward `goal` by at most `speed ts`; `true` when there.
    fn ramp_toward(&mut self, goal: &[f64; NY], speed: f64) -> bool {
        let step = speed * self.cfg.ts;
        let mut there = true;
        for (r, &g) in self.ramp.iter_mut().zip(goal) {
            let d = g - *r;
            if !d.is_finite() || libm::fabs(d) <= step {
                if g.is_finite() {
                    *r = g;
                }
            } else {
                *r += step.copysign(d);
                there = false;
            }
        }
        there
    }

    fn near(&self, y: &[f64; NY], goal: &[f64; NY]) -> bool {
        y.iter()
            .zip(goal)
            .all(|(&y, &g)| libm::fabs(y - g) <= self.cfg.arrive_tolerance)
    }

    /// The period's plan, from its sample: detects the measurement
    /// faults (stale, out of range, speed lost) and acts on them in this
    /// period, advances the ramps, and says whether to run the controller
    /// and on which reference.
    pub fn plan(&mut self, s: &SensorSample<NY>) -> Plan<NY> {
        let in_range = s.fresh
            && s.y
                .iter()
                .all(|&y| y.is_finite() && libm::fabs(y) <= self.cfg.max_abs_measurement);
        self.stale = if s.fresh {
            0
        } else {
            self.stale.saturating_add(1)
        };
        self.out_of_range = if !s.fresh || in_range {
            0
        } else {
            self.out_of_range.saturating_add(1)
        };
        self.no_speed = if s.speed.is_finite() {
            0
        } else {
            self.no_speed.saturating_add(1)
        };
        if s.link_lost {
            self.trip(s.t, Fault::LinkLost);
        }
        if self.stale >= self.cfg.stale_periods {
            self.trip(s.t, Fault::StaleMeasurement);
        }
        if self.out_of_range >= self.cfg.out_of_range_periods {
            self.trip(s.t, Fault::MeasurementOutOfRange);
        }
        if self.cfg.speed_timeout_periods > 0 && self.no_speed >= self.cfg.speed_timeout_periods {
            self.trip(s.t, Fault::SpeedLost);
        }
        let mut reset_to_rest = false;
        match self.state {
            SafetyState::Idle | SafetyState::Landed | SafetyState::Fault => {
                self.ramp = self.cfg.rest;
            }
            SafetyState::Levitating => {
                reset_to_rest = !self.lift_started;
                self.lift_started = true;
                let goal = s.r_cmd;
                let there = self.ramp_toward(&goal, self.cfg.lift_speed);
                let ramp = self.ramp;
                self.arrived = if !there {
                    0
                } else if in_range && self.near(&s.y, &ramp) {
                    self.arrived.saturating_add(1)
                } else {
                    0
                };
                if self.arrived >= self.cfg.arrive_periods {
                    self.go(s.t, SafetyState::Levitated);
                }
            }
            SafetyState::Levitated => {
                self.ramp = s.r_cmd;
            }
            SafetyState::Landing => {
                let rest = self.cfg.rest;
                if self.ramp_toward(&rest, self.cfg.land_speed) {
                    let done = *self.ramp_done_at.get_or_insert(s.t);
                    if in_range && self.near(&s.y, &rest) {
                        self.arrived = self.arrived.saturating_add(1);
                    }
                    if self.arrived >= self.cfg.arrive_periods
                        || s.t - done >= self.cfg.land_timeout
                    {
                        self.landings += 1;
                        let to = if self.fault.is_some() {
                            SafetyState::Fault
                        } else {
                            SafetyState::Landed
                        };
                        self.go(s.t, to);
                    }
                }
            }
        }
        let step_controller = self.airborne();
        if step_controller {
            self.last_r = self.ramp;
        }
        Plan {
            step_controller,
            reset_to_rest: reset_to_rest && step_controller,
            r: self.ramp,
        }
    }

    /// The current to write after the controller ran (`u`, and whether the
    /// MPC gave no input this period: its fallback law or the held input),
    /// or zero when the plan did not run it: detects an overcurrent (and
    /// cuts the current in this period) and a streak of fallbacks, and
    /// records the period in the pre-fault buffer.
    pub fn output(
        &mut self,
        s: &SensorSample<NY>,
        plan: &Plan<NY>,
        u: &[f64; NU],
        no_mpc_input: bool,
    ) -> [f64; NU] {
        let mut out = [0.0; NU];
        if plan.step_controller && self.airborne() {
            self.fallbacks = if no_mpc_input {
                self.fallbacks.saturating_add(1)
            } else {
                0
            };
            if u.iter()
                .any(|&u| !(u.is_finite() && libm::fabs(u) <= self.cfg.max_abs_current))
            {
                self.trip(s.t, Fault::Overcurrent);
            } else if self.fallbacks >= self.cfg.fallback_streak {
                self.trip(s.t, Fault::SolverFallbacks);
            }
            if self.airborne() {
                out = *u;
            }
        } else {
            self.fallbacks = 0;
        }
        let y = if s.fresh { s.y } else { [f64::NAN; NY] };
        self.buffer.push(Record {
            t: s.t,
            y,
            r: plan.r,
            u: out,
        });
        out
    }
}
