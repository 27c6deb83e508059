//! `cosmo optimize-bench`: PSO against CMA-ES on the benchmark functions (E2.8, the
//! 32-dimensional Ackley function of the thesis), over seeds, printing each one's figures.

use anyhow::{bail, Result};
use cosmo::learn::OptimizerChoice;

#[derive(clap::Args)]
pub struct OptimizeArgs {
    /// ackley, sphere or rastrigin.
    #[arg(long, default_value = "ackley", value_parser = ["ackley", "sphere", "rastrigin"])]
    function: String,
    /// Dimensions.
    #[arg(long, default_value_t = 32)]
    dim: usize,
    /// Evaluations per run (20 per iteration for both).
    #[arg(long, default_value_t = 4000)]
    evaluations: usize,
    /// Runs (seeds 0..N) per optimiser.
    #[arg(long, default_value_t = 10)]
    runs: u64,
}

pub fn optimize(a: OptimizeArgs) -> Result<()> {
    let OptimizeArgs {
        function,
        dim,
        evaluations,
        runs,
    } = a;
    optimize_bench(&function, dim, evaluations, runs)
}

/// The most dimensions `optimize-bench` takes: the thesis's benchmark has 32, and CMA-ES keeps a
/// dim × dim covariance (8 MB at 1000).
const MAX_BENCH_DIM: usize = cosmo::limits::BENCH_DIM.hi as usize;

fn optimize_bench(function: &str, dim: usize, evaluations: usize, runs: u64) -> Result<()> {
    use cosmo::optimize::functions::{ackley, rastrigin, sphere};
    if !(1..=MAX_BENCH_DIM).contains(&dim) {
        bail!("--dim {dim}: expected 1 to {MAX_BENCH_DIM} dimensions");
    }
    if evaluations < 20 {
        bail!("--evaluations {evaluations}: at least 20 (one iteration of 20 candidates)");
    }
    if !(1..=10_000).contains(&runs) {
        bail!("--runs {runs}: expected 1 to 10000 seeds");
    }
    let (f, r): (fn(&[f64]) -> f64, f64) = match function {
        "sphere" => (sphere, 5.12),
        "rastrigin" => (rastrigin, 5.12),
        _ => (ackley, 32.768),
    };
    let iterations = evaluations / 20;
    outln!(
        "{function} in {dim} dimensions on [-{r}, {r}], {} evaluations per run (20 per iteration), {runs} seeds",
        iterations * 20
    );
    for choice in [
        OptimizerChoice::Pso(cosmo::optimize::PsoParams::default()),
        OptimizerChoice::Cmaes(cosmo::optimize::CmaesParams {
            population: 20,
            ..Default::default()
        }),
    ] {
        let mut finals = Vec::new();
        for seed in 0..runs {
            let mut o = choice.build(vec![-r; dim], vec![r; dim], seed, None)?;
            for _ in 0..iterations {
                let fit: Vec<f64> = o.ask()?.iter().map(|x| -f(x)).collect();
                o.tell(&fit)?;
            }
            finals.push(-o.best().map_or(f64::INFINITY, |b| b.fitness));
        }
        finals.sort_by(f64::total_cmp);
        let mean = finals.iter().sum::<f64>() / finals.len() as f64;
        outln!(
            "  {:<6} best value: median {:.3e}, mean {:.3e}, best {:.3e}, worst {:.3e}",
            choice.name(),
            finals[finals.len() / 2],
            mean,
            finals[0],
            finals[finals.len() - 1]
        );
    }
    Ok(())
}
