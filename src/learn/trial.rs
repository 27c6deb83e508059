//! A trial: a robot run in the simulator under a gait (or the default travelling wave) for a
//! primitive, with its failures present from the start or scheduled. [`evaluate`] is the fitness
//! evaluation of A3 (nothing per step but the simulator's own bookkeeping), [`simulate`] the
//! same run with a full report and a trajectory hash, [`LiveRun`] the run a viewer steps.

use crate::cpg::{Gait, GaitFile, Primitive, SineCpg};
use crate::failure::FailureSet;
use crate::robot::Robot;
use crate::sim::{Accuracy, Divergence, HingeState, SimParams, Simulation, POSE_FLOATS};
use crate::Result;
use serde::Serialize;

/// What to simulate.
#[derive(Debug, Clone)]
pub struct SimulateRequest {
    /// The robot.
    pub robot: Robot,
    /// The gait to run; `None` runs [`Gait::travelling_wave`] for the primitive.
    pub gait: Option<Gait>,
    /// The primitive whose direction the progress is measured along.
    pub primitive: Primitive,
    /// Simulated time, in seconds. Default 15 s (T_sim of A3).
    pub seconds: f64,
    /// Broken modules.
    pub failures: FailureSet,
    /// When the failures happen, in seconds (0: present from the start).
    pub fail_at_s: f64,
    /// Simulation parameters.
    pub params: SimParams,
}

impl SimulateRequest {
    /// A 15 s healthy run of `robot` with the default gait, forward.
    pub fn new(robot: Robot) -> SimulateRequest {
        SimulateRequest {
            robot,
            gait: None,
            primitive: Primitive::Forward,
            seconds: 15.0,
            failures: FailureSet::healthy(),
            fail_at_s: 0.0,
            params: SimParams::default(),
        }
    }

    /// Use the gait of `primitive` from a gait file, at the physics the file was learned with
    /// ([`recorded_physics`]), so its recorded fitness replays bit for bit.
    pub fn with_gait_file(mut self, file: &GaitFile, primitive: Primitive) -> Result<Self> {
        self.gait = Some(file.gait(primitive, self.robot.len())?);
        self.primitive = primitive;
        self.params = recorded_physics(file, "gait file")?;
        Ok(self)
    }
}

/// The physics a gait file's gaits were learned with: the recorded physics when there is one,
/// else the recorded step and solver iterations over today's defaults, else the defaults. A
/// recorded physics that is not valid is an error naming the file.
pub fn recorded_physics(file: &GaitFile, what: &str) -> Result<SimParams> {
    let Some(l) = &file.learning else {
        return Ok(SimParams::default());
    };
    let params = match &l.physics {
        Some(v) => crate::json::read_value::<SimParams>(v, what, "learning.physics")?,
        None => SimParams::recorded_before_physics(l.dt_s, l.solver_iterations),
    };
    params.validate()?;
    Ok(params)
}

/// The outcome of a simulation.
#[derive(Debug, Clone, Serialize)]
pub struct SimulationReport {
    /// The robot's name.
    pub robot: String,
    /// The primitive the progress is measured for.
    pub primitive: Primitive,
    /// Whether the default travelling-wave gait ran (no gait given).
    pub default_gait: bool,
    /// The gait vector that ran.
    pub gait: Vec<f64>,
    /// Broken modules, as "3:fix,5:free".
    pub failures: String,
    /// When they happened, in seconds.
    pub fail_at_s: f64,
    /// Simulated seconds.
    pub seconds: f64,
    /// Steps taken.
    pub steps: u64,
    /// Step size, in seconds.
    pub dt_s: f64,
    /// Start position (units, method §1).
    pub start: [f64; 2],
    /// End position (units).
    pub position: [f64; 2],
    /// End − start, in units.
    pub displacement: [f64; 2],
    /// Signed displacement along the primitive's direction, in units (the fitness of A3).
    pub progress: f64,
    /// Whether the simulation diverged.
    pub diverged: bool,
    /// When and why, if it did.
    pub divergence: Option<Divergence>,
    /// Accuracy figures of the run.
    pub accuracy: Accuracy,
    /// Rigid bodies of the robot (docked halves merged).
    pub bodies: usize,
    /// Hinges that can move.
    pub hinges: usize,
    /// Each module's hinge state at the end.
    pub hinge_states: Vec<HingeState>,
    /// FNV-1a hash of the bits of every body pose at every step: equal hashes mean equal
    /// trajectories, bit for bit (method §10).
    pub trajectory_hash: String,
}

/// Validate a request and build its simulation and controller: the gait (or the default wave)
/// checked against the robot, the duration checked, the failures present from the start or
/// scheduled at `fail_at_s`.
fn prepare(req: &SimulateRequest) -> Result<(Simulation, SineCpg)> {
    let gait = match &req.gait {
        // Re-validate against this robot so a gait for another robot is a clear error.
        Some(g) => Gait::new(g.params().to_vec(), req.robot.len())?,
        None => Gait::travelling_wave(&req.robot, req.primitive),
    };
    crate::limits::SIMULATE_SECONDS.check("seconds", req.seconds)?;
    let sim = if req.fail_at_s != 0.0 {
        let mut s = Simulation::new(&req.robot, &FailureSet::healthy(), &req.params)?;
        s.schedule_failures(&req.failures, req.fail_at_s)?;
        s
    } else {
        Simulation::new(&req.robot, &req.failures, &req.params)?
    };
    Ok((sim, SineCpg::new(gait)))
}

/// Run a simulation to the end (or to its divergence).
pub fn simulate(req: &SimulateRequest) -> Result<SimulationReport> {
    let (mut sim, mut cpg) = prepare(req)?;
    let default_gait = req.gait.is_none();
    let gait = cpg.gait().clone();
    let start = sim.position();
    let steps = libm::round(req.seconds / req.params.dt_s) as u64;
    let mut poses = vec![0f32; sim.body_count() * POSE_FLOATS];
    let mut hash = crate::fnv::Fnv::new();
    for _ in 0..steps {
        if sim.step(&mut cpg).is_err() {
            break;
        }
        sim.body_poses(&mut poses);
        hash.write_f32s(&poses);
    }
    let position = sim.position();
    let displacement = [position[0] - start[0], position[1] - start[1]];
    Ok(SimulationReport {
        robot: req.robot.name.clone(),
        primitive: req.primitive,
        default_gait,
        gait: gait.params().to_vec(),
        failures: req.failures.to_string(),
        fail_at_s: req.fail_at_s,
        seconds: sim.time_s(),
        steps: sim.steps(),
        dt_s: req.params.dt_s,
        start,
        position,
        displacement,
        progress: req.primitive.progress(displacement),
        diverged: sim.divergence().is_some(),
        divergence: sim.divergence().cloned(),
        accuracy: sim.accuracy().clone(),
        bodies: sim.body_count(),
        hinges: sim.hinge_count(),
        hinge_states: sim.hinge_states().collect(),
        trajectory_hash: hash.hex(),
    })
}

/// A simulation run step by step for a viewer: the request's robot, gait and failures, its
/// halves' poses read after each batch of steps (the browser renders them as they come).
pub struct LiveRun {
    robot: Robot,
    sim: Simulation,
    cpg: SineCpg,
    primitive: Primitive,
    start: [f64; 2],
}

impl LiveRun {
    /// Build the run of `req` (its `seconds` is ignored: a live run goes on until dropped).
    pub fn new(req: &SimulateRequest) -> Result<LiveRun> {
        let mut r = req.clone();
        r.seconds = 0.0;
        let (sim, cpg) = prepare(&r)?;
        let start = sim.position();
        Ok(LiveRun {
            robot: req.robot.clone(),
            sim,
            cpg,
            primitive: req.primitive,
            start,
        })
    }

    /// Advance `steps` steps; stops at a divergence and returns it.
    pub fn advance(&mut self, steps: u32) -> std::result::Result<(), Divergence> {
        for _ in 0..steps {
            self.sim.step(&mut self.cpg)?;
        }
        Ok(())
    }

    /// Switch to `gait` (checked against the robot), measuring progress along `primitive`
    /// from here. The CPG is a function of the simulation's clock, so the new gait picks up at
    /// the current time; the speed-limited servos smooth the change.
    pub fn set_gait(&mut self, gait: Option<Gait>, primitive: Primitive) -> Result<()> {
        let n = self.sim.modules();
        let robot_len_gait = match gait {
            Some(g) => Gait::new(g.params().to_vec(), n)?,
            None => self.default_wave(primitive),
        };
        self.cpg = SineCpg::new(robot_len_gait);
        self.primitive = primitive;
        self.start = self.sim.position();
        Ok(())
    }

    /// Break module `m` as `failure` or mend it (`None`) now, the robot going on from where it
    /// is ([`Simulation::set_hinge`]; a live view's click, not part of the method).
    pub fn set_failure(&mut self, m: usize, failure: Option<crate::failure::FailureKind>) {
        self.sim.set_hinge(m, failure);
    }

    fn default_wave(&self, primitive: Primitive) -> Gait {
        Gait::travelling_wave(&self.robot, primitive)
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The simulation.
    pub fn sim(&self) -> &Simulation {
        &self.sim
    }

    /// Floats [`LiveRun::half_poses`] writes: [`POSE_FLOATS`] per half, two halves per module.
    pub fn pose_floats(&self) -> usize {
        2 * self.sim.modules() * POSE_FLOATS
    }

    /// Every half's pose (see [`Simulation::half_poses`]) into `out`.
    pub fn half_poses(&self, out: &mut [f32]) {
        self.sim.half_poses(out);
    }

    /// Signed progress along the primitive since the start, in units (A3).
    pub fn progress(&self) -> f64 {
        let p = self.sim.position();
        self.primitive
            .progress([p[0] - self.start[0], p[1] - self.start[1]])
    }
}

/// The outcome of a lean evaluation (no per-step bookkeeping beyond the simulator's own).
#[derive(Debug, Clone, Serialize)]
pub struct Evaluation {
    /// Signed displacement along the primitive, in units (A3).
    pub progress: f64,
    /// End − start, in units.
    pub displacement: [f64; 2],
    /// Steps taken.
    pub steps: u64,
    /// Whether the run diverged.
    pub diverged: bool,
    /// Accuracy figures.
    pub accuracy: Accuracy,
}

/// Run a request as a fitness evaluation does: build, run, measure progress; nothing else per
/// step. This is what `cosmo bench` times.
pub fn evaluate(req: &SimulateRequest) -> Result<Evaluation> {
    let (mut sim, mut cpg) = prepare(req)?;
    let start = sim.position();
    sim.run(&mut cpg, req.seconds);
    let end = sim.position();
    let displacement = [end[0] - start[0], end[1] - start[1]];
    Ok(Evaluation {
        progress: req.primitive.progress(displacement),
        displacement,
        steps: sim.steps(),
        diverged: sim.divergence().is_some(),
        accuracy: sim.accuracy().clone(),
    })
}

/// Mean contact statistics per step over a run of `req` (for the benchmark's report).
pub fn contact_profile(req: &SimulateRequest) -> Result<[f64; 4]> {
    let (mut sim, mut cpg) = prepare(req)?;
    let steps = libm::round(req.seconds / req.params.dt_s) as u64;
    let mut sum = [0.0; 4];
    for _ in 0..steps {
        if sim.step(&mut cpg).is_err() {
            break;
        }
        let c = sim.contact_stats();
        for (s, v) in sum
            .iter_mut()
            .zip([c.pairs, c.touching_pairs, c.manifolds, c.points])
        {
            *s += v as f64;
        }
    }
    Ok(sum.map(|s| s / sim.steps().max(1) as f64))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::assets::{shipped_gaits, shipped_robot};

    #[test]
    fn a_live_run_is_the_simulation_a_report_runs_and_switches_gaits() {
        let robot = shipped_robot("cross").unwrap().unwrap();
        let gaits = shipped_gaits("cross").unwrap().unwrap();
        let mut req = SimulateRequest::new(robot)
            .with_gait_file(&gaits, Primitive::Forward)
            .unwrap();
        req.seconds = 1.0;
        let report = simulate(&req).unwrap();
        let mut live = LiveRun::new(&req).unwrap();
        live.advance(report.steps as u32).unwrap();
        assert_eq!(live.sim().position(), report.position, "bit for bit");
        assert_eq!(live.progress().to_bits(), report.progress.to_bits());
        let mut poses = vec![0.0; live.pose_floats()];
        live.half_poses(&mut poses);
        assert_eq!(poses.len(), 2 * 9 * POSE_FLOATS);
        assert!(poses.iter().all(|p| p.is_finite()));
        // Switching to backward: progress restarts and then grows backward.
        let back = gaits.gait(Primitive::Backward, 9).unwrap();
        live.set_gait(Some(back), Primitive::Backward).unwrap();
        assert_eq!(live.progress(), 0.0);
        live.advance(report.steps as u32 * 4).unwrap();
        assert!(live.progress() > 0.1, "{}", live.progress());
        // A gait for another robot is an error, and the run goes on with the old one.
        let snake = shipped_robot("snake").unwrap().unwrap();
        let wrong = Gait::travelling_wave(&snake, Primitive::Forward);
        assert!(live.set_gait(Some(wrong), Primitive::Forward).is_err());
    }
}
