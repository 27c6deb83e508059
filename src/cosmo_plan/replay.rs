//! Replaying a planned path (method §6.3): its primitives re-run from the start in one
//! simulation, without snapshots, ending on the planned vertex bit for bit; with the robot's
//! poses along the way for a viewer.

use super::*;

/// Where a replayed path ends.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReplayReport {
    /// The primitives run, in order.
    pub primitives: Vec<Primitive>,
    /// The end position, units.
    pub position: [f64; 2],
    /// The end pose hash (16 hex digits).
    pub pose_hash: String,
    /// Whether the simulation diverged on the way.
    pub diverged: bool,
}

/// Re-run `primitives` from the start, as the planner chained them (each for T_prim, the CPG
/// clock restarted at each), in one simulation without snapshots.
pub fn replay(
    robot: &Robot,
    gaits: &GaitFile,
    failures: &FailureSet,
    config: &CosmoPlanConfig,
    primitives: &[Primitive],
) -> Result<ReplayReport> {
    let mut sim = Simulation::new(robot, failures, &config.params)?;
    let mut diverged = false;
    for &p in primitives {
        let mut cpg = SineCpg::new(gaits.gait(p, robot.len())?);
        sim.restart_clock();
        if sim.run(&mut cpg, config.primitive_seconds).is_some() {
            diverged = true;
            break;
        }
    }
    let s = state_of(&sim);
    Ok(ReplayReport {
        primitives: primitives.to_vec(),
        position: s.position,
        pose_hash: format!("{:016x}", s.pose_hash),
        diverged,
    })
}

/// A replayed path with the robot's poses along it, for watching it.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplayFrames {
    /// Every half's pose ([`Simulation::half_poses`]) at each frame, frame after frame.
    pub poses: Vec<f32>,
    /// Floats per frame.
    pub pose_floats: usize,
    /// The time of each frame, seconds from the start (0 first).
    pub times: Vec<f64>,
    /// Where each primitive starts: its first frame.
    pub primitive_starts: Vec<usize>,
    /// Where it ends.
    pub end: ReplayReport,
}

/// [`replay`], recording the poses every `frame_s` seconds of simulated time, rounded to whole
/// steps (and at the start and the end of each primitive). The end is the same state bit for bit: the recording only reads.
pub fn replay_frames(
    robot: &Robot,
    gaits: &GaitFile,
    failures: &FailureSet,
    config: &CosmoPlanConfig,
    primitives: &[Primitive],
    frame_s: f64,
) -> Result<ReplayFrames> {
    config.validate()?;
    crate::limits::FRAME_SECONDS.check("frame_s", frame_s)?;
    // A frame every `frame_s` of simulated time, rounded to whole steps (at least one).
    let every = (libm::round(frame_s / config.params.dt_s) as usize).max(1);
    let mut sim = Simulation::new(robot, failures, &config.params)?;
    let pose_floats = 2 * sim.modules() * POSE_FLOATS;
    let mut frame = vec![0f32; pose_floats];
    let mut out = ReplayFrames {
        poses: Vec::new(),
        pose_floats,
        times: Vec::new(),
        primitive_starts: Vec::new(),
        end: ReplayReport {
            primitives: primitives.to_vec(),
            position: [0.0; 2],
            pose_hash: String::new(),
            diverged: false,
        },
    };
    let dt = config.params.dt_s;
    let mut record = |sim: &Simulation, out: &mut ReplayFrames| {
        sim.half_poses(&mut frame);
        out.poses.extend_from_slice(&frame);
        out.times.push(sim.steps() as f64 * dt);
    };
    record(&sim, &mut out);
    let every = every.max(1) as u64;
    // As `Simulation::run` counts them.
    let steps = libm::round(config.primitive_seconds / dt) as u64;
    'path: for &p in primitives {
        let mut cpg = SineCpg::new(gaits.gait(p, robot.len())?);
        sim.restart_clock();
        out.primitive_starts.push(out.times.len() - 1);
        for k in 1..=steps {
            if sim.step(&mut cpg).is_err() {
                out.end.diverged = true;
                record(&sim, &mut out);
                break 'path;
            }
            if k % every == 0 || k == steps {
                record(&sim, &mut out);
            }
        }
    }
    let s = state_of(&sim);
    out.end.position = s.position;
    out.end.pose_hash = format!("{:016x}", s.pose_hash);
    Ok(out)
}
