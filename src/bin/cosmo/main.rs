//! `cosmo`: the command-line adapter over the core (arguments, files, output formats).
//! Native only: in the browser the same core is driven through `src/wasm.rs`.

#[cfg(not(target_arch = "wasm32"))]
mod cli;

#[cfg(not(target_arch = "wasm32"))]
fn main() -> std::process::ExitCode {
    cli::main()
}

#[cfg(target_arch = "wasm32")]
fn main() {}
