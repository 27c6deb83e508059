//! The experiment file (robots/experiments/README.md): its reader, with line-numbered errors,
//! its checks against [`crate::limits`], and the overrides the CLI and the bindings apply to it.

use super::*;
pub use crate::error::ExperimentError;

/// An experiment, as read from its file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Experiment {
    /// Its name.
    pub name: String,
    /// The robot: a shipped robot's name or a robot file's path (relative to the experiment).
    pub robot: String,
    /// Runs per case, and healthy runs. Default 10.
    pub runs: usize,
    /// Base seed: run r uses seed + r. Default 0.
    pub seed: u64,
    /// Budgets.
    pub budget: Budget,
    /// The threshold (percent), or `None` to compute it from the healthy runs.
    pub threshold_percent: Option<f64>,
    /// Percentage points under the healthy minimum. Default 2.
    pub margin_percent: f64,
    /// The failure cases.
    pub cases: Vec<Case>,
    /// The physics to plan and re-learn with, overriding what the gaits were learned with (set
    /// by the command line's physics flags; experiment files have no such statement).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub physics: Option<SimParams>,
    /// The line of the file that names the robot (errors about the robot name it); not kept in
    /// results files.
    #[serde(skip)]
    pub robot_line: usize,
}

/// What every run may spend.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Budget {
    /// RRT iterations per plan. Default 300.
    pub plan_iterations: usize,
    /// Chained expansions per RRT iteration. Default 10.
    pub max_expansions: usize,
    /// T_prim and T_sim, seconds. Default 15.
    pub primitive_seconds: f64,
    /// PSO iterations per primitive per re-learning. Default 200.
    pub learn_iterations: usize,
    /// PSO swarm size. Default 20.
    pub particles: usize,
    /// Re-learning rounds per phase at most. Default 3.
    pub rounds: usize,
}

impl Default for Budget {
    fn default() -> Self {
        Budget {
            plan_iterations: 300,
            max_expansions: 10,
            primitive_seconds: 15.0,
            learn_iterations: 200,
            particles: 20,
            rounds: 3,
        }
    }
}

/// A failure case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Its name.
    pub name: String,
    /// Its failures, "0:fix,4:free".
    pub failures: String,
    /// The line that declared it.
    pub line: usize,
}

/// Read an experiment file; `file` names it in errors.
pub fn parse_experiment(text: &str, file: &str) -> Result<Experiment, ExperimentError> {
    let err = |line: usize, message: String| ExperimentError {
        file: file.to_string(),
        line,
        message,
    };
    let mut e = Experiment {
        name: String::new(),
        robot: String::new(),
        runs: 10,
        seed: 0,
        budget: Budget::default(),
        threshold_percent: None,
        margin_percent: 2.0,
        cases: Vec::new(),
        physics: None,
        robot_line: 0,
    };
    let mut last = 1;
    // The line each single statement was first given on: a statement given twice is an error
    // (the last one winning silently hid typos).
    let mut given: Vec<(&str, usize)> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        last = line;
        let words: Vec<&str> = raw
            .split('#')
            .next()
            .unwrap_or("")
            .split_whitespace()
            .collect();
        let Some((&key, args)) = words.split_first() else {
            continue;
        };
        let one = |what: &str| -> Result<&str, ExperimentError> {
            match args {
                [v] => Ok(*v),
                _ => Err(err(
                    line,
                    format!("{key} takes one {what}, found {} words", args.len()),
                )),
            }
        };
        let count = |l: Limit| -> Result<usize, ExperimentError> {
            let v = one("number")?;
            v.parse::<usize>()
                .ok()
                .filter(|n| l.contains(*n as f64))
                .ok_or_else(|| {
                    err(
                        line,
                        format!("{key} must be a whole number, {l}, not '{v}'"),
                    )
                })
        };
        let real = |l: Limit| -> Result<f64, ExperimentError> {
            let v = one("number")?;
            v.parse::<f64>()
                .ok()
                .filter(|x| l.contains(*x))
                .ok_or_else(|| err(line, format!("{key} must be a number, {l}, not '{v}'")))
        };
        if key != "case" {
            if let Some(&(_, first)) = given.iter().find(|(k, _)| *k == key) {
                return Err(err(
                    line,
                    format!("{key} is given twice (first on line {first})"),
                ));
            }
            given.push((key, line));
        }
        match key {
            "name" => e.name = one("word")?.to_string(),
            "robot" => {
                e.robot = one("robot name or file")?.to_string();
                e.robot_line = line;
            }
            "runs" => e.runs = count(limits::RUNS)?,
            "seed" => {
                let v = one("number")?;
                e.seed = v
                    .parse()
                    .map_err(|_| err(line, format!("seed must be a whole number, not '{v}'")))?;
            }
            "plan-iterations" => e.budget.plan_iterations = count(limits::PLAN_ITERATIONS)?,
            "max-expansions" => e.budget.max_expansions = count(limits::MAX_EXPANSIONS)?,
            "primitive-seconds" => e.budget.primitive_seconds = real(limits::PRIMITIVE_SECONDS)?,
            "learn-iterations" => e.budget.learn_iterations = count(limits::LEARN_ITERATIONS)?,
            "particles" => e.budget.particles = count(limits::PARTICLES)?,
            "rounds" => e.budget.rounds = count(limits::ROUNDS)?,
            "margin" => e.margin_percent = real(limits::PERCENT)?,
            "threshold" => e.threshold_percent = Some(real(limits::PERCENT)?),
            "case" => {
                let [name, failures] = args else {
                    return Err(err(
                        line,
                        format!("case takes a name and failures (e.g. 'case centre-fix 0:fix'), found {} words", args.len()),
                    ));
                };
                if e.cases.iter().any(|c| c.name == *name) {
                    return Err(err(line, format!("case '{name}' is given twice")));
                }
                e.cases.push(Case {
                    name: name.to_string(),
                    failures: failures.to_string(),
                    line,
                });
            }
            other => {
                return Err(err(
                    line,
                    format!("unknown statement '{other}': expected name, robot, runs, seed, plan-iterations, max-expansions, primitive-seconds, learn-iterations, particles, rounds, margin, threshold or case"),
                ))
            }
        }
    }
    if e.robot.is_empty() {
        return Err(err(last, "the experiment names no robot".into()));
    }
    if e.cases.is_empty() {
        return Err(err(last, "the experiment has no case".into()));
    }
    if e.name.is_empty() {
        e.name = file
            .rsplit('/')
            .next()
            .unwrap_or(file)
            .trim_end_matches(".experiment")
            .to_string();
    }
    Ok(e)
}

/// Command-line and binding overrides of an experiment file's runs, seed and budget (`cosmo
/// experiment --runs ...`, the browser's `ExperimentRunner` options); `None` keeps the file's.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, rename_all = "camelCase", deny_unknown_fields)]
pub struct ExperimentOverrides {
    /// Runs per case (and healthy runs).
    pub runs: Option<usize>,
    /// Base seed.
    pub seed: Option<u64>,
    /// RRT iterations per plan.
    pub plan_iterations: Option<usize>,
    /// Chained expansions per RRT iteration.
    pub max_expansions: Option<usize>,
    /// T_prim and T_sim, seconds.
    pub primitive_seconds: Option<f64>,
    /// PSO iterations per primitive per re-learning.
    pub learn_iterations: Option<usize>,
    /// PSO swarm size.
    pub particles: Option<usize>,
    /// Re-learning rounds per phase at most.
    pub rounds: Option<usize>,
}

impl ExperimentOverrides {
    /// Apply to `exp`, then check it against [`crate::limits`] as its file is checked.
    pub fn apply(&self, exp: &mut Experiment) -> std::result::Result<(), limits::OutOfRange> {
        let b = &mut exp.budget;
        let set = |v: Option<usize>, field: &mut usize| {
            if let Some(v) = v {
                *field = v;
            }
        };
        set(self.runs, &mut exp.runs);
        set(self.plan_iterations, &mut b.plan_iterations);
        set(self.max_expansions, &mut b.max_expansions);
        set(self.learn_iterations, &mut b.learn_iterations);
        set(self.particles, &mut b.particles);
        set(self.rounds, &mut b.rounds);
        if let Some(t) = self.primitive_seconds {
            b.primitive_seconds = t;
        }
        if let Some(s) = self.seed {
            exp.seed = s;
        }
        exp.validate()
    }
}

impl Experiment {
    /// Check the runs and budget against [`crate::limits`] (the file's statements are checked as
    /// they are read; overrides and results files come here). Errors name the statement.
    pub fn validate(&self) -> std::result::Result<(), limits::OutOfRange> {
        let b = &self.budget;
        limits::RUNS.check_count("runs", self.runs)?;
        limits::PLAN_ITERATIONS.check_count("plan-iterations", b.plan_iterations)?;
        limits::MAX_EXPANSIONS.check_count("max-expansions", b.max_expansions)?;
        limits::PRIMITIVE_SECONDS.check("primitive-seconds", b.primitive_seconds)?;
        limits::LEARN_ITERATIONS.check_count("learn-iterations", b.learn_iterations)?;
        limits::PARTICLES.check_count("particles", b.particles)?;
        limits::ROUNDS.check_count("rounds", b.rounds)?;
        limits::PERCENT.check("margin", self.margin_percent)?;
        if let Some(t) = self.threshold_percent {
            limits::PERCENT.check("threshold", t)?;
        }
        Ok(())
    }

    /// The robot the experiment names and the healthy gaits it starts from: `given` when the
    /// caller found a robot file for it (beside the experiment file, or loaded with it in the
    /// browser), else the shipped robot of that name; the gaits are the robot's shipped ones.
    /// Errors name the file and the robot's line.
    pub fn robot_and_gaits(&self, file: &str, given: Option<Robot>) -> Result<(Robot, GaitFile)> {
        let err = |message: String| ExperimentError {
            file: file.to_string(),
            line: self.robot_line,
            message,
        };
        let robot = match given {
            Some(r) => r,
            None => crate::assets::shipped_robot(&self.robot).ok_or_else(|| {
                err(format!(
                    "robot '{}' is neither a shipped robot nor a robot file with the experiment \
                     (beside its file, or loaded with it)",
                    self.robot
                ))
            })??,
        };
        let gaits = crate::assets::shipped_gaits(&robot.name).ok_or_else(|| {
            err(format!(
                "robot '{}' has no shipped gaits to start from",
                robot.name
            ))
        })??;
        Ok((robot, gaits))
    }

    /// Check every case's failures against the robot; the error names the case's line.
    pub fn check_cases(&self, robot: &Robot, file: &str) -> Result<Vec<FailureSet>> {
        self.cases
            .iter()
            .map(|c| {
                FailureSet::parse(&c.failures, robot).map_err(|e| {
                    ExperimentError {
                        file: file.to_string(),
                        line: c.line,
                        message: format!("case {}: {e}", c.name),
                    }
                    .into()
                })
            })
            .collect()
    }
}
