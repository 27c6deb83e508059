//! `cosmo`: the command-line adapter over the core (arguments, files, output formats).
//! Native only: in the browser the same core is driven through `src/wasm.rs`.

#[cfg(not(target_arch = "wasm32"))]
mod cli;
#[cfg(not(target_arch = "wasm32"))]
mod convergence;
#[cfg(not(target_arch = "wasm32"))]
mod export;
#[cfg(not(target_arch = "wasm32"))]
mod plan;
#[cfg(not(target_arch = "wasm32"))]
mod study;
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
