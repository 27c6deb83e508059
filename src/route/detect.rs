//! Finding a broken hinge from what the servos report (method §11.3), never from the
//! simulator's failure flag.
//!
//! **What a servo reports** ([`Servos`]), as a hobby or Dynamixel servo's registers do: the
//! setpoint it was sent (the speed-limited target), the angle its encoder measures, and the
//! effort (torque) its motor spends. The effort is the servo's own PD law on what it measures,
//! `kp·(setpoint − angle) + kd·(setpoint rate − angle rate)` with the rates differenced over one
//! step, limited to its maximum torque; the servo is *saturated* where the law asks for more. A
//! fix-joint's motor still pushes against its stuck gear, so it reports that law; a free-joint's
//! motor gives nothing and reports 0.
//!
//! **The rule** ([`Detector`]), per module, each step:
//! - *stuck evidence*: behind its setpoint by more than `min_error_rad`, at full effort (at least
//!   `full_effort` of the maximum torque) and not moving (its angle stayed within `still_rad`
//!   over the last `still_window_s`): the angle does not follow under full effort. A healthy
//!   servo too weak for its load creeps and is pushed back; a stuck gear does not move at all;
//! - *limp evidence*: behind by more than `min_error_rad` while spending at most `no_effort` of
//!   the maximum torque: the angle goes where the motor does not push it.
//!
//! Evidence of a kind adds the step's duration to that kind's count, a step without it takes
//! the same away (never below 0); a count reaching `confirm_s` raises the alarm for that module
//! and kind, once. A healthy servo behind its setpoint spends effort in proportion (40 N·m/rad:
//! 4 N·m at 0.1 rad), and one at full effort is moving unless something holds it; the
//! confirmation time is what keeps a hinge pressed against the ground for a moment from
//! counting. The thresholds are [`DetectorParams`]' defaults, measured in docs/results.md ("On
//! the move").

use crate::failure::FailureKind;
use crate::sim::{HingeState, Simulation};
use serde::Serialize;

/// One servo's report at one step.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct ServoReading {
    /// The setpoint it was sent (rad).
    pub setpoint_rad: f64,
    /// The angle it measures (rad).
    pub angle_rad: f64,
    /// The torque its motor spends (N·m), signed.
    pub effort_nm: f64,
    /// Whether its PD law asks for more than its maximum torque.
    pub saturated: bool,
}

/// The servos of a walking robot as their firmware sees them: reads the simulation after each
/// step.
#[derive(Debug, Clone)]
pub struct Servos {
    kp: f64,
    kd: f64,
    max_torque: f64,
    dt: f64,
    last: Vec<ServoReading>,
    readings: Vec<ServoReading>,
    started: bool,
}

impl Servos {
    /// The servos of `sim`'s robot, with its servo law (gains, maximum torque).
    pub fn new(sim: &Simulation) -> Servos {
        let s = &sim.params().servo;
        Servos {
            kp: s.stiffness_nm_per_rad,
            kd: s.damping_nms_per_rad,
            max_torque: s.max_torque_nm,
            dt: sim.params().dt_s,
            last: vec![ServoReading::default(); sim.modules()],
            readings: vec![ServoReading::default(); sim.modules()],
            started: false,
        }
    }

    /// Their reports after the step `sim` just took (the first call has no rates yet: zero).
    pub fn read(&mut self, sim: &Simulation) -> &[ServoReading] {
        std::mem::swap(&mut self.last, &mut self.readings);
        for (m, state) in sim.hinge_states().enumerate() {
            let (setpoint, angle) = (sim.setpoint(m), sim.hinge_angle(m));
            let (sp_rate, rate) = if self.started {
                let l = &self.last[m];
                (
                    (setpoint - l.setpoint_rad) / self.dt,
                    (angle - l.angle_rad) / self.dt,
                )
            } else {
                (0.0, 0.0)
            };
            let law = self.kp * (setpoint - angle) + self.kd * (sp_rate - rate);
            let (effort, saturated) = match state {
                HingeState::Healthy | HingeState::Fixed { .. } => (
                    law.clamp(-self.max_torque, self.max_torque),
                    law.abs() > self.max_torque,
                ),
                HingeState::Free | HingeState::Locked => (0.0, false),
            };
            self.readings[m] = ServoReading {
                setpoint_rad: setpoint,
                angle_rad: angle,
                effort_nm: effort,
                saturated,
            };
        }
        self.started = true;
        &self.readings
    }

    /// The maximum torque of the servos (N·m).
    pub fn max_torque_nm(&self) -> f64 {
        self.max_torque
    }
}

/// The detector's thresholds. The defaults are the ones docs/results.md measures.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DetectorParams {
    /// Tracking error (rad) past which a servo is behind its setpoint. Default 0.1.
    pub min_error_rad: f64,
    /// Share of the maximum torque at or above which a servo is at full effort. Default 0.95.
    pub full_effort: f64,
    /// Share of the maximum torque at or below which a servo spends no effort. Default 0.05.
    pub no_effort: f64,
    /// Range of the angle (rad) over the last `still_window_s` within which it is not moving.
    /// Default 0.01 (seven steps of a 12-bit encoder).
    pub still_rad: f64,
    /// Seconds the "not moving" test looks back. Default 0.5.
    pub still_window_s: f64,
    /// Seconds of net evidence that raise an alarm. Default 0.5.
    pub confirm_s: f64,
}

impl Default for DetectorParams {
    fn default() -> Self {
        DetectorParams {
            min_error_rad: 0.1,
            full_effort: 0.95,
            no_effort: 0.05,
            still_rad: 0.01,
            still_window_s: 0.5,
            confirm_s: 0.5,
        }
    }
}

/// An alarm: the module and kind the detector named, and when.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Detection {
    /// The module.
    pub module: usize,
    /// The kind of failure.
    pub kind: FailureKind,
    /// Simulated time of the alarm (s, from the start of the walk).
    pub time_s: f64,
}

/// Per module: the evidence counts (stuck, limp), the angles of the last 0.1 s, and whether it
/// has raised its alarm.
#[derive(Debug, Clone)]
struct Watch {
    stuck_s: f64,
    limp_s: f64,
    angles: Vec<f64>,
    next: usize,
    filled: bool,
    alarmed: bool,
}

/// The detector (the rule in the module's docs) over the reports of every watched servo.
#[derive(Debug, Clone)]
pub struct Detector {
    params: DetectorParams,
    dt: f64,
    max_torque: f64,
    watches: Vec<Option<Watch>>,
}

impl Detector {
    /// A detector for `sim`'s robot, watching every module whose hinge can move (a hinge locked
    /// by a loop of docks is part of the robot's structure, known beforehand).
    pub fn new(sim: &Simulation, params: DetectorParams) -> Detector {
        let dt = sim.params().dt_s;
        let window = (libm::round(params.still_window_s / dt) as usize).max(1);
        Detector {
            max_torque: sim.params().servo.max_torque_nm,
            watches: sim
                .hinge_states()
                .map(|s| {
                    (s != HingeState::Locked).then(|| Watch {
                        stuck_s: 0.0,
                        limp_s: 0.0,
                        angles: vec![0.0; window],
                        next: 0,
                        filled: false,
                        alarmed: false,
                    })
                })
                .collect(),
            params,
            dt,
        }
    }

    /// Take one step's reports (at simulated time `time_s`); returns the alarms it raises.
    pub fn observe(&mut self, time_s: f64, readings: &[ServoReading]) -> Vec<Detection> {
        let p = &self.params;
        let mut alarms = Vec::new();
        for (m, (w, r)) in self.watches.iter_mut().zip(readings).enumerate() {
            let Some(w) = w else { continue };
            w.angles[w.next] = r.angle_rad;
            w.next = (w.next + 1) % w.angles.len();
            if w.next == 0 {
                w.filled = true;
            }
            if w.alarmed {
                continue;
            }
            let behind = (r.setpoint_rad - r.angle_rad).abs() > p.min_error_rad;
            let effort = r.effort_nm.abs() / self.max_torque;
            let still = w.filled && {
                let (lo, hi) = w
                    .angles
                    .iter()
                    .fold((f64::MAX, f64::MIN), |(lo, hi), &a| (lo.min(a), hi.max(a)));
                hi - lo < p.still_rad
            };
            let stuck = behind && effort >= p.full_effort && still;
            let limp = behind && effort <= p.no_effort;
            let count = |c: &mut f64, evidence: bool, dt: f64| {
                *c = if evidence {
                    *c + dt
                } else {
                    (*c - dt).max(0.0)
                };
            };
            count(&mut w.stuck_s, stuck, self.dt);
            count(&mut w.limp_s, limp, self.dt);
            let kind = if w.stuck_s >= p.confirm_s {
                Some(FailureKind::Fix)
            } else if w.limp_s >= p.confirm_s {
                Some(FailureKind::Free)
            } else {
                None
            };
            if let Some(kind) = kind {
                w.alarmed = true;
                alarms.push(Detection {
                    module: m,
                    kind,
                    time_s,
                });
            }
        }
        alarms
    }
}
