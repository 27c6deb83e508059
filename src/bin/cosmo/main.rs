//! `cosmo`: the command-line adapter over the core (arguments, files, output formats), one file
//! per command over the helpers of `common`; `cli` holds the subcommands and the dispatch.
//! Native only: in the browser the same core is driven through the bindings of `src/wasm/`.

/// `print!` to standard output where a closed pipe ends the program quietly with status 0, as
/// Unix tools do (`cosmo failures lizard --list | head -1`), and any other write error (a full
/// disk) with a message and status 1: never a panic.
#[cfg(not(target_arch = "wasm32"))]
macro_rules! out {
    ($($t:tt)*) => { crate::write_stdout(format_args!($($t)*)) };
}

/// `println!` as [`out!`].
#[cfg(not(target_arch = "wasm32"))]
macro_rules! outln {
    () => { crate::write_stdout(format_args!("\n")) };
    ($($t:tt)*) => { crate::write_stdout(format_args!("{}\n", format_args!($($t)*))) };
}

/// Write to standard output and flush (so a full disk is seen here, not lost at exit).
#[cfg(not(target_arch = "wasm32"))]
fn write_stdout(args: std::fmt::Arguments<'_>) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_fmt(args).and_then(|()| out.flush()) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("cannot write the output: {e}");
        std::process::exit(1);
    }
}

#[cfg(not(target_arch = "wasm32"))]
mod bench;
#[cfg(not(target_arch = "wasm32"))]
mod check;
#[cfg(not(target_arch = "wasm32"))]
mod cli;
#[cfg(not(target_arch = "wasm32"))]
mod common;
#[cfg(not(target_arch = "wasm32"))]
mod convergence;
#[cfg(not(target_arch = "wasm32"))]
mod detach;
#[cfg(not(target_arch = "wasm32"))]
mod detect;
#[cfg(not(target_arch = "wasm32"))]
mod experiment;
#[cfg(not(target_arch = "wasm32"))]
mod export;
#[cfg(not(target_arch = "wasm32"))]
mod failures;
#[cfg(not(target_arch = "wasm32"))]
mod learn;
#[cfg(not(target_arch = "wasm32"))]
mod merge;
#[cfg(not(target_arch = "wasm32"))]
mod optimize_bench;
#[cfg(not(target_arch = "wasm32"))]
mod plan;
#[cfg(not(target_arch = "wasm32"))]
mod plan_diff;
#[cfg(not(target_arch = "wasm32"))]
mod recover;
#[cfg(not(target_arch = "wasm32"))]
mod replay;
#[cfg(not(target_arch = "wasm32"))]
mod route;
#[cfg(not(target_arch = "wasm32"))]
mod route_study;
#[cfg(not(target_arch = "wasm32"))]
mod route_summary;
#[cfg(not(target_arch = "wasm32"))]
mod scene;
#[cfg(not(target_arch = "wasm32"))]
mod simulate;
#[cfg(not(target_arch = "wasm32"))]
mod svg;

/// The heap, counted: mimalloc plus a running total of live bytes, so `cosmo plan` can report
/// what a tree vertex costs (rapier's state is not introspectable otherwise). One relaxed
/// atomic add per allocation. Allocation never changes a result (tests compare the CLI's bits
/// with the library's and with WebAssembly's).
#[cfg(not(target_arch = "wasm32"))]
mod heap {
    use mimalloc::MiMalloc as System;
    use std::alloc::{GlobalAlloc, Layout};
    use std::sync::atomic::{AtomicUsize, Ordering};

    pub static LIVE: AtomicUsize = AtomicUsize::new(0);

    pub struct Counting;

    unsafe impl GlobalAlloc for Counting {
        unsafe fn alloc(&self, l: Layout) -> *mut u8 {
            LIVE.fetch_add(l.size(), Ordering::Relaxed);
            unsafe { System.alloc(l) }
        }
        unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
            LIVE.fetch_sub(l.size(), Ordering::Relaxed);
            unsafe { System.dealloc(p, l) }
        }
        unsafe fn alloc_zeroed(&self, l: Layout) -> *mut u8 {
            LIVE.fetch_add(l.size(), Ordering::Relaxed);
            unsafe { System.alloc_zeroed(l) }
        }
        unsafe fn realloc(&self, p: *mut u8, l: Layout, new: usize) -> *mut u8 {
            LIVE.fetch_add(new, Ordering::Relaxed);
            LIVE.fetch_sub(l.size(), Ordering::Relaxed);
            unsafe { System.realloc(p, l, new) }
        }
    }
}

#[cfg(not(target_arch = "wasm32"))]
#[global_allocator]
static HEAP: heap::Counting = heap::Counting;

/// Live heap bytes.
#[cfg(not(target_arch = "wasm32"))]
fn heap_bytes() -> usize {
    heap::LIVE.load(std::sync::atomic::Ordering::Relaxed)
}

#[cfg(not(target_arch = "wasm32"))]
fn main() -> std::process::ExitCode {
    cli::main()
}

#[cfg(target_arch = "wasm32")]
fn main() {}
