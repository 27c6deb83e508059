//! An experiment's results: the healthy runs and every case's runs, sealed by digests; the
//! merge of shards into the unsharded result, the checks that a results file is whole and
//! unedited, and the CSV.

use super::*;

/// One healthy run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HealthyRun {
    /// Run index.
    pub run: usize,
    /// Its plan's seed.
    pub seed: u64,
    /// Coverage, percent.
    pub coverage_percent: f64,
    /// Its digest ([`seal`]); empty until the results are sealed, absent in files written
    /// before digests.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub digest: String,
}

/// One recovery run of a case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunResult {
    /// Run index.
    pub run: usize,
    /// Its seed.
    pub seed: u64,
    /// The broken robot's coverage with the healthy gaits, percent.
    pub initial_percent: f64,
    /// The best coverage keeping the broken modules (after re-learning), percent.
    pub before_detaching_percent: f64,
    /// The best coverage after detaching them (and re-learning), percent.
    pub after_detaching_percent: Option<f64>,
    /// A5's outcome.
    pub outcome: RecoveryOutcome,
    /// Modules left after detaching.
    pub modules_after_detaching: Option<usize>,
    /// Every step's coverage, in order (percent).
    pub step_coverages: Vec<f64>,
    /// Its digest ([`seal`]); empty until the results are sealed, absent in files written
    /// before digests.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub digest: String,
}

/// One case's runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseResult {
    /// The case's name.
    pub name: String,
    /// Its failures.
    pub failures: String,
    /// Its runs (this shard's), by run index.
    pub runs: Vec<RunResult>,
}

/// An experiment's results (or one shard's).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentResults {
    /// The experiment as run (runs and seed after command-line overrides).
    pub experiment: Experiment,
    /// The robot's name and module count.
    pub robot: String,
    /// Modules.
    pub modules: usize,
    /// The threshold used, percent.
    pub threshold_percent: f64,
    /// The healthy runs (every shard runs them all: the threshold depends on them).
    pub healthy: Vec<HealthyRun>,
    /// Per case.
    pub cases: Vec<CaseResult>,
    /// The shard this is, `None` for a whole (or merged) experiment.
    pub shard: Option<Shard>,
    /// The physics every plan and re-learning ran with (absent in results written before it
    /// was recorded).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub physics: Option<SimParams>,
    /// The healthy gaits every plan and re-learning started from, as their fingerprint
    /// ([`GaitFile::fingerprint`]; absent in results written before it was recorded).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gaits: Option<String>,
}

/// Join shard results into the result of the unsharded run: the same experiment, every shard
/// of one split exactly once, runs back in order.
pub fn merge(parts: &[ExperimentResults]) -> std::result::Result<ExperimentResults, String> {
    let first = parts.first().ok_or("nothing to merge")?;
    for (i, p) in parts.iter().enumerate() {
        check_whole(p).map_err(|e| format!("part {}: {e}", i + 1))?;
    }
    let count = first.shard.map_or(1, |s| s.count);
    let mut seen = vec![false; count];
    for p in parts {
        let s = p.shard.unwrap_or(Shard::ALL);
        let what = |field: &str| {
            format!(
                "shard {}/{} is of another experiment than shard {}: its {field} differs",
                s.index,
                s.count,
                first
                    .shard
                    .map_or("0/1".into(), |f| format!("{}/{}", f.index, f.count))
            )
        };
        if p.experiment != first.experiment {
            return Err(what("experiment"));
        }
        if p.robot != first.robot || p.modules != first.modules {
            return Err(what("robot"));
        }
        if p.physics != first.physics {
            return Err(what("physics"));
        }
        if p.gaits != first.gaits {
            return Err(what("healthy gaits"));
        }
        if p.threshold_percent.to_bits() != first.threshold_percent.to_bits()
            || p.healthy != first.healthy
        {
            return Err(what("healthy runs or threshold"));
        }
        if s.count != count {
            return Err(format!("shards of {} and {} parts mixed", count, s.count));
        }
        if std::mem::replace(&mut seen[s.index], true) {
            return Err(format!("shard {}/{} given twice", s.index, s.count));
        }
    }
    if let Some(i) = seen.iter().position(|s| !s) {
        return Err(format!("shard {i}/{count} is missing"));
    }
    let mut merged = first.clone();
    merged.shard = None;
    for (c, case) in merged.cases.iter_mut().enumerate() {
        case.runs = parts.iter().flat_map(|p| p.cases[c].runs.clone()).collect();
        case.runs.sort_by_key(|r| r.run);
    }
    check_whole(&merged).map_err(|e| format!("merged: {e}"))?;
    Ok(merged)
}

impl ExperimentResults {
    /// Read a results file (whole, merged or one shard) strictly: unknown fields refused,
    /// errors naming the file and the JSON path, then [`check_whole`] (the message naming the
    /// unit). Says whether its units carry digests.
    pub fn from_json(text: &str, file: &str) -> Result<(ExperimentResults, Sealed)> {
        let r: ExperimentResults = crate::json::read(text, file)?;
        let sealed = check_whole(&r).map_err(|m| crate::json::JsonError::at(file, "", m))?;
        Ok((r, sealed))
    }
}

/// Whether a results file's units carry digests (see [`seal`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sealed {
    /// Every unit has its digest, and each matches the unit's content.
    Yes,
    /// No unit has one: a file written before digests. Everything else is checked; its
    /// numbers cannot be checked against hand edits.
    BeforeDigests,
}

/// What a unit's digest covers beside the unit itself: everything that says what it is a
/// result of, so a run moved to another case or experiment no longer matches.
#[derive(Serialize)]
struct DigestInput<'a, T> {
    format: &'static str,
    experiment: &'a Experiment,
    robot: &'a str,
    modules: usize,
    physics: &'a Option<SimParams>,
    // Left out where absent, so the digests of files written before it still match.
    #[serde(skip_serializing_if = "Option::is_none")]
    gaits: &'a Option<String>,
    case: Option<(&'a str, &'a str)>,
    unit: &'a T,
}

/// The digest of a unit (its `digest` field emptied) of results `r`, for case `case` (name
/// and failures; `None` for a healthy run): SHA-256 over the JSON of the unit and its context,
/// the first 16 bytes in hex. It is not a signature (anyone can compute it); it catches a
/// number edited by hand, a run moved between cases, a unit of another experiment.
fn unit_digest<T: Serialize>(
    r: &ExperimentResults,
    case: Option<(&str, &str)>,
    unit: &T,
) -> String {
    use sha2::Digest;
    let input = DigestInput {
        format: "cosmo-lab results unit 1",
        experiment: &r.experiment,
        robot: &r.robot,
        modules: r.modules,
        physics: &r.physics,
        gaits: &r.gaits,
        case,
        unit,
    };
    let json = serde_json::to_vec(&input).expect("results serialise");
    sha2::Sha256::digest(&json)[..16]
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

fn healthy_digest(r: &ExperimentResults, h: &HealthyRun) -> String {
    let unit = HealthyRun {
        digest: String::new(),
        ..h.clone()
    };
    unit_digest(r, None, &unit)
}

fn run_digest(r: &ExperimentResults, case: &CaseResult, run: &RunResult) -> String {
    let unit = RunResult {
        digest: String::new(),
        ..run.clone()
    };
    unit_digest(r, Some((&case.name, &case.failures)), &unit)
}

/// Give every unit of `r` its digest (what [`check_whole`] checks). Results are sealed where
/// they are made ([`run_experiment`], [`ExperimentRun::results`]); merging keeps the shards'
/// digests and never seals, so a file written before digests stays one.
pub fn seal(r: &mut ExperimentResults) {
    let healthy: Vec<String> = r.healthy.iter().map(|h| healthy_digest(r, h)).collect();
    let runs: Vec<Vec<String>> = r
        .cases
        .iter()
        .map(|c| c.runs.iter().map(|x| run_digest(r, c, x)).collect())
        .collect();
    for (h, d) in r.healthy.iter_mut().zip(healthy) {
        h.digest = d;
    }
    for (c, ds) in r.cases.iter_mut().zip(runs) {
        for (x, d) in c.runs.iter_mut().zip(ds) {
            x.digest = d;
        }
    }
}

/// Check the units' digests: all present and matching, or none present (a file written before
/// digests). The message names the unit.
fn check_digests(r: &ExperimentResults) -> std::result::Result<Sealed, String> {
    let mut units: Vec<(String, &str, String)> = r
        .healthy
        .iter()
        .map(|h| {
            (
                format!("healthy run {}", h.run),
                h.digest.as_str(),
                healthy_digest(r, h),
            )
        })
        .collect();
    for c in &r.cases {
        for x in &c.runs {
            units.push((
                format!("case '{}' run {}", c.name, x.run),
                x.digest.as_str(),
                run_digest(r, c, x),
            ));
        }
    }
    if units.iter().all(|(_, d, _)| d.is_empty()) {
        return Ok(Sealed::BeforeDigests);
    }
    for (what, got, want) in &units {
        if got.is_empty() {
            return Err(format!(
                "{what}: no digest, though the file's other units have one (a unit added by hand?)"
            ));
        }
        if got != want {
            return Err(format!(
                "{what}: digest {got} does not match its content ({want}): the unit was edited \
                 after it was written, or belongs to another case or experiment"
            ));
        }
    }
    Ok(Sealed::Yes)
}

/// The most shards an experiment may be split into (a cluster's job array is far smaller).
pub const MAX_SHARDS: usize = limits::SHARDS.hi as usize;

/// Check that a results file (whole, merged or one shard) is exactly what its experiment says it
/// holds: a valid shard, every case of the experiment in order with its failures, every healthy
/// run once, every run of this shard once and no other (by run index and seed), coverages within
/// 0–100 %, module counts within the robot's, the threshold the one the experiment and its
/// healthy runs give, and every unit's digest its content's (or none: a file written before
/// digests, which the answer says). The message names the unit that is wrong.
pub fn check_whole(r: &ExperimentResults) -> std::result::Result<Sealed, String> {
    let e = &r.experiment;
    let shard = r.shard.unwrap_or(Shard::ALL);
    if shard.count == 0 || shard.count > MAX_SHARDS || shard.index >= shard.count {
        return Err(format!(
            "shard {}/{}: expected I/N with 1 ≤ N ≤ {MAX_SHARDS} and I < N",
            shard.index, shard.count
        ));
    }
    e.validate().map_err(|err| format!("experiment: {err}"))?;
    for (what, p) in [("physics", &r.physics), ("experiment.physics", &e.physics)] {
        if let Some(p) = p {
            p.validate().map_err(|err| format!("{what}: {err}"))?;
        }
    }
    let percent = |what: String, p: f64| {
        if (0.0..=100.0).contains(&p) {
            Ok(())
        } else {
            Err(format!("{what}: {p} %, expected 0–100"))
        }
    };
    percent("threshold_percent".into(), r.threshold_percent)?;
    if r.modules == 0 {
        return Err("modules: 0".into());
    }
    if r.healthy.len() != e.runs {
        return Err(format!(
            "healthy: {} runs, the experiment has {}",
            r.healthy.len(),
            e.runs
        ));
    }
    for (i, h) in r.healthy.iter().enumerate() {
        if h.run != i || h.seed != e.seed.wrapping_add(i as u64) {
            return Err(format!(
                "healthy run {i}: holds run {} with seed {}, expected run {i} with seed {}",
                h.run,
                h.seed,
                e.seed.wrapping_add(i as u64)
            ));
        }
        percent(format!("healthy run {i}"), h.coverage_percent)?;
    }
    if r.cases.len() != e.cases.len() {
        return Err(format!(
            "cases: {} cases, the experiment has {}",
            r.cases.len(),
            e.cases.len()
        ));
    }
    for (c, (got, want)) in r.cases.iter().zip(&e.cases).enumerate() {
        if got.name != want.name || got.failures != want.failures {
            return Err(format!(
                "case {c}: '{}' ({}), the experiment's is '{}' ({})",
                got.name, got.failures, want.name, want.failures
            ));
        }
        let owned: Vec<usize> = (0..e.runs)
            .filter(|&run| shard.owns(c * e.runs + run))
            .collect();
        let held: Vec<usize> = got.runs.iter().map(|x| x.run).collect();
        if held != owned {
            let missing: Vec<_> = owned.iter().filter(|r| !held.contains(r)).collect();
            let extra: Vec<_> = held.iter().filter(|r| !owned.contains(r)).collect();
            return Err(format!(
                "case '{}': runs {held:?}, expected {owned:?} (missing {missing:?}, extra or \
                 repeated {extra:?})",
                got.name
            ));
        }
        for run in &got.runs {
            let at = |what: &str| format!("case '{}' run {}: {what}", got.name, run.run);
            if run.seed != e.seed.wrapping_add(run.run as u64) {
                return Err(at(&format!(
                    "seed {}, expected {}",
                    run.seed,
                    e.seed.wrapping_add(run.run as u64)
                )));
            }
            percent(at("initial_percent"), run.initial_percent)?;
            percent(at("before_detaching_percent"), run.before_detaching_percent)?;
            if let Some(p) = run.after_detaching_percent {
                percent(at("after_detaching_percent"), p)?;
            }
            for (k, &p) in run.step_coverages.iter().enumerate() {
                percent(at(&format!("step_coverages[{k}]")), p)?;
            }
            if let Some(m) = run.modules_after_detaching {
                if m == 0 || m > r.modules {
                    return Err(at(&format!(
                        "modules_after_detaching {m}, the robot has {}",
                        r.modules
                    )));
                }
            }
        }
    }
    // The threshold is the experiment's, or follows from the healthy runs.
    match threshold_of(e, &r.healthy) {
        Ok(t) if t.to_bits() == r.threshold_percent.to_bits() => {}
        Ok(t) => {
            return Err(format!(
                "threshold_percent: {} %, but the experiment and its healthy runs give {t} %",
                r.threshold_percent
            ))
        }
        Err(err) => return Err(format!("threshold_percent: {err}")),
    }
    check_digests(r)
}

/// The results as CSV: one row per run (healthy runs first, case "healthy").
pub fn to_csv(r: &ExperimentResults) -> String {
    let mut s = String::from(
        "experiment,robot,case,failures,run,seed,threshold_percent,initial_percent,before_detaching_percent,after_detaching_percent,modules_after_detaching,outcome\n",
    );
    let e = &r.experiment.name;
    for h in &r.healthy {
        s.push_str(&format!(
            "{e},{},healthy,,{},{},{},{},,,,\n",
            r.robot, h.run, h.seed, r.threshold_percent, h.coverage_percent
        ));
    }
    for c in &r.cases {
        for run in &c.runs {
            let outcome = serde_json::to_value(run.outcome)
                .ok()
                .and_then(|v| v.as_str().map(str::to_string))
                .unwrap_or_default();
            s.push_str(&format!(
                "{e},{},{},\"{}\",{},{},{},{},{},{},{},{}\n",
                r.robot,
                c.name,
                c.failures,
                run.run,
                run.seed,
                r.threshold_percent,
                run.initial_percent,
                run.before_detaching_percent,
                run.after_detaching_percent
                    .map_or(String::new(), |v| v.to_string()),
                run.modules_after_detaching
                    .map_or(String::new(), |v| v.to_string()),
                outcome
            ));
        }
    }
    s
}

/// Quartiles by linear interpolation between order statistics, with the whiskers at the
/// smallest and largest value: [min, q1, median, q3, max]. (plotters' `Quartiles` puts the
/// whiskers at 1.5 interquartile ranges, past the data for a handful of runs.) The CLI's box
/// plots and the browser's (`fiveNumbers`) both draw these.
pub fn five_numbers(values: &[f64]) -> Option<[f64; 5]> {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let at = |p: f64| {
        let i = p * (n - 1) as f64;
        let lo = i.floor() as usize;
        let hi = (lo + 1).min(n - 1);
        v[lo] + (v[hi] - v[lo]) * (i - lo as f64)
    };
    (n > 0).then(|| [v[0], at(0.25), at(0.5), at(0.75), v[n - 1]])
}
